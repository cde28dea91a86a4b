//! A fork–join for work inside one step: helper threads that live as long as their engine,
//! so that a step hands its pair pass to them in well under a microsecond instead of spawning
//! threads (tens of µs on a VM, more than a 400-µs step of 4000 grains can repay: BENCHMARKS).
//!
//! [`crate::parallel`] maps independent runs onto threads; this runs one job on a fixed team
//! of threads, many thousand times a second. Between jobs a helper spins for [`SPIN`], which
//! covers the rest of a step, then sleeps until the next job, so an idle engine costs nothing.
//!
//! The job is a borrowed closure: [`Pool::run`] returns only after every helper has finished
//! it (also when the caller's own share panics), which is what makes lending the borrow sound.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a helper spins for the next job before it sleeps.
pub const SPIN: Duration = Duration::from_millis(2);

/// A job with its lifetime erased; valid while the [`Pool::run`] that lent it waits.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn(usize) + Sync + 'static));

// SAFETY: the closure behind the pointer is `Sync`, and it is only called while `run` keeps
// the borrow it was made from alive.
unsafe impl Send for Job {}

struct Shared {
    /// Bumped (Release) once a new job is in `job`.
    epoch: AtomicU64,
    job: Mutex<Option<Job>>,
    /// Helpers that have not yet finished the current job.
    remaining: AtomicUsize,
    panicked: AtomicBool,
    shutdown: AtomicBool,
    /// Sleeping helpers wait here; the caller locks `job` before it notifies, so a helper
    /// that checked the epoch under the lock cannot miss the wake-up.
    wake: Condvar,
}

/// `threads − 1` helper threads; the caller of [`Pool::run`] is thread 0.
pub struct Pool {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl Pool {
    /// A team of `threads` (the caller and `threads − 1` helpers).
    pub fn new(threads: usize) -> Pool {
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: Mutex::new(None),
            remaining: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            shutdown: AtomicBool::new(false),
            wake: Condvar::new(),
        });
        let helpers = (1..threads.max(1))
            .map(|h| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("pdamp-pair-{h}"))
                    .spawn(move || helper(&shared, h))
                    .expect("cannot start a pair-force thread")
            })
            .collect();
        Pool { shared, helpers }
    }

    /// Threads in the team, the caller included.
    pub fn threads(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Run `job(h)` for every h in 0..threads, h = 0 on the calling thread, and return when
    /// all have finished. A panic in any share is re-raised here, after all have finished.
    pub fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        if self.helpers.is_empty() {
            job(0);
            return;
        }
        // SAFETY: only the lifetime changes; `Wait` below keeps this call from returning (or
        // unwinding) before every helper has finished with the pointer.
        let erased: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(job) };
        s.remaining.store(self.helpers.len(), Ordering::Relaxed);
        {
            let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
            *slot = Some(Job(erased as *const _));
            s.epoch.fetch_add(1, Ordering::Release);
        }
        s.wake.notify_all();
        struct Wait<'a>(&'a Shared);
        impl Drop for Wait<'_> {
            fn drop(&mut self) {
                let mut spins = 0u32;
                while self.0.remaining.load(Ordering::Acquire) != 0 {
                    spins = spins.wrapping_add(1);
                    if spins.is_multiple_of(1024) {
                        std::thread::yield_now();
                    } else {
                        std::hint::spin_loop();
                    }
                }
            }
        }
        let wait = Wait(s);
        job(0);
        drop(wait);
        if s.panicked.swap(false, Ordering::Relaxed) {
            panic!("a pair-force thread panicked");
        }
    }
}

fn helper(s: &Shared, h: usize) {
    let mut seen = 0u64;
    loop {
        let start = Instant::now();
        let mut spins = 0u32;
        while s.epoch.load(Ordering::Acquire) == seen && !s.shutdown.load(Ordering::Relaxed) {
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(256) && start.elapsed() > SPIN {
                let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
                while s.epoch.load(Ordering::Acquire) == seen && !s.shutdown.load(Ordering::Relaxed)
                {
                    slot = s.wake.wait(slot).unwrap_or_else(|e| e.into_inner());
                }
                break;
            }
            std::hint::spin_loop();
        }
        if s.shutdown.load(Ordering::Relaxed) {
            return;
        }
        seen = s.epoch.load(Ordering::Acquire);
        let job = s
            .job
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .expect("a job is set before the epoch moves");
        // SAFETY: `run` waits for `remaining` to reach 0 before the borrow behind `job` ends.
        let f = unsafe { &*job.0 };
        if catch_unwind(AssertUnwindSafe(|| f(h))).is_err() {
            s.panicked.store(true, Ordering::Relaxed);
        }
        s.remaining.fetch_sub(1, Ordering::Release);
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        {
            let _slot = self.shared.job.lock().unwrap_or_else(|e| e.into_inner());
            self.shared.shutdown.store(true, Ordering::Relaxed);
        }
        self.shared.wake.notify_all();
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

//! The one parallel map of pdamp: independent runs (a sweep's frequencies, a gap scan's
//! heights, the chart's tasks, an ensemble of peer runs) on a pool of `jobs` threads.
//!
//! What it guarantees, and the tests check (`tests/sweep.rs`, `tests/parallel.rs`):
//! - results come back in the order of the items, whatever the number of threads and
//!   whichever finished first, so output bytes do not depend on `jobs`;
//! - items are started in order, each exactly once, and none is started after `interrupt`
//!   is set (those come back as `None`);
//! - a panic in one item becomes that item's [`Panicked`], and the others go on.
//!
//! The caller's `on_event` runs on the calling thread (so it may draw progress bars): once per
//! finished item and about every [`TICK`] while items run.
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! let squares = pdamp::parallel::map(&[1, 2, 3], 2, &AtomicBool::new(false), |t| t.item * t.item, |_| {});
//! let squares: Vec<i32> = squares.into_iter().map(|r| r.unwrap().unwrap()).collect();
//! assert_eq!(squares, [1, 4, 9]);
//! ```

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How often `on_event` hears [`Event::Tick`] while items run.
pub const TICK: Duration = Duration::from_millis(500);

/// One item handed to the work function.
pub struct Task<'a, T> {
    /// Position of the item in the input.
    pub index: usize,
    /// Which of the `jobs` threads runs it (0-based): for per-thread progress counters.
    pub worker: usize,
    pub item: &'a T,
}

/// An item whose work panicked; the message is the panic's, when it was a string.
#[derive(Clone, Debug, PartialEq)]
pub struct Panicked(pub String);

impl std::fmt::Display for Panicked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "internal error (a pdamp bug): {}", self.0)
    }
}

/// What the caller hears while the map runs.
pub enum Event<'a, R> {
    Finished {
        index: usize,
        result: &'a Result<R, Panicked>,
    },
    Tick,
}

/// `work` over every item on `jobs` threads (at least 1, at most one per item); see the
/// module's guarantees.
pub fn map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    interrupt: &AtomicBool,
    work: impl Fn(Task<'_, T>) -> R + Sync,
    mut on_event: impl FnMut(Event<'_, R>),
) -> Vec<Option<Result<R, Panicked>>> {
    let mut results: Vec<Option<Result<R, Panicked>>> = (0..items.len()).map(|_| None).collect();
    if items.is_empty() {
        return results;
    }
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Result<R, Panicked>)>();
    std::thread::scope(|scope| {
        for worker in 0..jobs.clamp(1, items.len()) {
            let (tx, next, work) = (tx.clone(), &next, &work);
            scope.spawn(move || loop {
                let index = next.fetch_add(1, Ordering::SeqCst);
                if index >= items.len() || interrupt.load(Ordering::SeqCst) {
                    break;
                }
                let task = Task {
                    index,
                    worker,
                    item: &items[index],
                };
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(task)))
                    .map_err(|payload| Panicked(panic_message(payload.as_ref())));
                if tx.send((index, result)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        loop {
            match rx.recv_timeout(TICK) {
                Ok((index, result)) => {
                    on_event(Event::Finished {
                        index,
                        result: &result,
                    });
                    results[index] = Some(result);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => on_event(Event::Tick),
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
    });
    results
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

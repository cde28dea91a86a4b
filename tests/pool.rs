//! The pair pass's persistent fork–join (`dem::pool`): every run calls each share exactly once
//! and returns only when all have finished, whether the helpers were spinning or asleep, a
//! panic in a helper comes back to the caller (and the pool still works after it), and dropping
//! the pool stops its threads.
//!
//! Catches: a helper that misses a wake-up (the run hangs, or a share is skipped), a share run
//! twice or after `run` returned (its count is off), a lost panic.

use pdamp::dem::pool::{Pool, SPIN};
use std::sync::atomic::{AtomicU64, Ordering};

#[test]
fn each_share_runs_once_per_run_spinning_or_asleep() {
    for threads in 1..=4 {
        let pool = Pool::new(threads);
        assert_eq!(pool.threads(), threads);
        let counts: Vec<AtomicU64> = (0..threads).map(|_| AtomicU64::new(0)).collect();
        for run in 0..2_000u64 {
            pool.run(&|h| {
                counts[h].fetch_add(1, Ordering::Relaxed);
            });
            for (h, c) in counts.iter().enumerate() {
                assert_eq!(c.load(Ordering::Relaxed), run + 1, "share {h} of {threads}");
            }
            // Now and then let the helpers fall asleep, so the wake-up path runs too.
            if run % 500 == 499 {
                std::thread::sleep(SPIN * 3);
            }
        }
    }
}

#[test]
fn a_share_sees_the_borrow_it_was_lent_and_writes_disjoint_parts() {
    let pool = Pool::new(3);
    let mut out = vec![0u64; 3 * 1000];
    for round in 1..=50u64 {
        let cells: Vec<AtomicU64> = out.iter().map(|&v| AtomicU64::new(v)).collect();
        pool.run(&|h| {
            for c in &cells[h * 1000..(h + 1) * 1000] {
                c.fetch_add(round + h as u64, Ordering::Relaxed);
            }
        });
        out = cells.into_iter().map(AtomicU64::into_inner).collect();
    }
    let total = |h: u64| (1..=50u64).map(|r| r + h).sum::<u64>();
    for (k, &v) in out.iter().enumerate() {
        assert_eq!(v, total(k as u64 / 1000), "cell {k}");
    }
}

#[test]
fn a_helper_panic_reaches_the_caller_and_the_pool_goes_on() {
    let pool = Pool::new(2);
    let hit = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.run(&|h| {
            if h == 1 {
                panic!("share 1 fails");
            }
        })
    }));
    assert!(hit.is_err(), "the helper's panic was lost");
    let ran = AtomicU64::new(0);
    pool.run(&|_| {
        ran.fetch_add(1, Ordering::Relaxed);
    });
    assert_eq!(ran.load(Ordering::Relaxed), 2);
    drop(pool); // joins: a helper stuck in its loop would hang the test here
}

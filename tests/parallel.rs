//! The one parallel map (`pdamp::parallel::map`) that every study runs its items through.
//! Invariants: results come back in item order whatever the number of threads; each item runs
//! exactly once; a panic fails only its own item; nothing starts after the interrupt is set.
//! Catches: a pool that returns results in completion order (output bytes that depend on
//! `--jobs`), a panic that takes the whole sweep down, work that ignores Ctrl-C.

use pdamp::parallel::{map, Event};
use proptest::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn results_are_in_item_order_for_any_number_of_jobs(
        items in proptest::collection::vec(0u64..1000, 0..40),
        jobs in 1usize..6,
    ) {
        let calls = AtomicUsize::new(0);
        let out = map(&items, jobs, &AtomicBool::new(false), |t| {
            calls.fetch_add(1, Ordering::SeqCst);
            // Uneven work, so that later items often finish first.
            std::thread::sleep(std::time::Duration::from_micros(1000 - t.item));
            t.item * 3 + t.index as u64
        }, |_| {});
        prop_assert_eq!(calls.load(Ordering::SeqCst), items.len());
        let got: Vec<u64> = out.into_iter().map(|r| r.unwrap().unwrap()).collect();
        let want: Vec<u64> = items.iter().enumerate().map(|(i, x)| x * 3 + i as u64).collect();
        prop_assert_eq!(got, want);
    }
}

#[test]
fn a_panicking_item_fails_alone() {
    let items: Vec<usize> = (0..8).collect();
    let mut finished = 0;
    let out = map(
        &items,
        2,
        &AtomicBool::new(false),
        |t| {
            if *t.item == 3 {
                panic!("item three is broken");
            }
            *t.item
        },
        |e| {
            if let Event::Finished { .. } = e {
                finished += 1;
            }
        },
    );
    assert_eq!(finished, 8, "every item is reported, the broken one too");
    for (k, r) in out.into_iter().enumerate() {
        let r = r.expect("every item ran");
        if k == 3 {
            let e = r.unwrap_err();
            assert!(e.0.contains("item three is broken"), "{e}");
        } else {
            assert_eq!(r.unwrap(), k);
        }
    }
}

#[test]
fn nothing_starts_after_the_interrupt() {
    let items: Vec<usize> = (0..20).collect();
    let interrupt = AtomicBool::new(false);
    let out = map(
        &items,
        1,
        &interrupt,
        |t| {
            if *t.item == 4 {
                interrupt.store(true, Ordering::SeqCst);
            }
            *t.item
        },
        |_| {},
    );
    assert!(
        out[..5].iter().all(|r| r.is_some()),
        "items up to the interrupt ran"
    );
    assert!(
        out[5..].iter().all(|r| r.is_none()),
        "none started after it"
    );
}

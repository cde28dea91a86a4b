//! Invariant (conformance suite: each engine of `support::engines()`, the fast one on one
//! thread): the step loop does not allocate once warm (issue 2): after the first steps have
//! grown the neighbour list's buffers, thousands of steps of a dense, moving bed — neighbour
//! rebuilds included — make no heap allocation.
//! Catches: a Vec built per step or per rebuild, a clone in the force loop, a collect.

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_do_not_allocate() {
    for kind in support::engines() {
        does_not_allocate(kind);
    }
}

fn does_not_allocate(kind: pdamp::scene::EngineKind) {
    let mut scene = support::small_scene(150);
    scene.primary.motion = pdamp::scene::Motion::Coupled;
    scene.excitation.frequency_hz = 15.0;
    let state = pdamp::dem::prepare::start_state(&scene, &pdamp::dem::prepare::fill(&scene));
    let mut e = support::engine(&scene, kind, state);
    for _ in 0..20_000 {
        e.step().unwrap();
    }
    let builds = e.neighbour_builds();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..50_000 {
        e.step().unwrap();
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(
        e.neighbour_builds() > builds,
        "{kind:?}: the measured stretch must include neighbour rebuilds"
    );
    assert_eq!(
        after - before,
        0,
        "{kind:?}: {} allocations in 50 000 steps",
        after - before
    );
}

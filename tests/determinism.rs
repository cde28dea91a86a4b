//! Invariant: the same scene and seed give bit-identical output (issue 2): the time series
//! written by two runs are the same bytes, and the engine state after N steps is identical.
//! Catches: iteration over a hash map, uninitialised buffers, time accumulated in a way that
//! depends on history, threads racing on a sum.

mod support;

use pdamp::study::run::{run, RunOptions};
use std::sync::atomic::AtomicBool;

#[test]
fn same_scene_same_bytes() {
    let mut scene = support::small_scene(80);
    scene.primary.motion = pdamp::scene::Motion::Coupled;
    scene.run.duration_s = 0.01;
    let dirs: Vec<_> = (0..2)
        .map(|k| std::env::temp_dir().join(format!("pdamp-det-{}-{k}", std::process::id())))
        .collect();
    let never = AtomicBool::new(false);
    for d in &dirs {
        let state = pdamp::dem::prepare::start_state(&scene, &pdamp::dem::prepare::fill(&scene));
        let s = run(
            &scene,
            state,
            None,
            &RunOptions {
                out_dir: d.clone(),
                snapshot_interval_s: None,
                ..Default::default()
            },
            &never,
        )
        .unwrap();
        assert!(s.complete, "{:?}", s.stopped_because);
    }
    let a = std::fs::read(dirs[0].join("series.csv")).unwrap();
    let b = std::fs::read(dirs[1].join("series.csv")).unwrap();
    assert!(a.len() > 1000);
    assert!(a == b, "two runs of the same scene wrote different series");
    for d in dirs {
        let _ = std::fs::remove_dir_all(d);
    }
}

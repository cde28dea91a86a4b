//! A grain that goes too deep stops the run with an error that names it and what it went
//! into (SPEC §3's overlap guard), on each engine of the conformance suite: the particle's
//! index, and the wall by the side it closes or the other particle by its index, with the
//! overlap as a fraction of R and the limit it passed.
//!
//! Catches: a wall named for the wrong side (an axis or a sign swapped in the geometry table,
//! `BoxWalls::plane`), an empty or garbled name, the pair's indices swapped or lost, a guard
//! that lets a deep overlap through.

mod support;

use pdamp::dem::{State, Vec3};
use pdamp::scene::Scene;

/// One grain in a 20 R cube, still, without gravity.
fn cube() -> Scene {
    support::weightless_cube(1, 20.0)
}

/// The message with which engine `kind` refuses `state` on `scene` (at the start, or at
/// the first step).
fn refusal(scene: &Scene, kind: pdamp::scene::EngineKind, state: State) -> String {
    match pdamp::dem::select::build(&support::with_engine(scene, kind), state) {
        Err(e) => e.to_string(),
        Ok(mut e) => match e.step() {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{kind:?}: a grain {DEPTH} R deep was not refused"),
        },
    }
}

/// The overlap the grains start with, as a fraction of R: past the scene's limit.
const DEPTH: f64 = 0.5;

#[test]
fn a_grain_too_deep_in_a_wall_is_refused_naming_the_wall() {
    let scene = cube();
    assert!(scene.run.max_overlap_fraction < DEPTH);
    let r = scene.particles.radius_m;
    let (c, near, far) = (10.0 * r, (1.0 - DEPTH) * r, (20.0 - 1.0 + DEPTH) * r);
    // Each wall, and a grain the same depth into it, the others untouched.
    let cases = [
        ("the floor", Vec3::new(c, c, near)),
        ("the ceiling", Vec3::new(c, c, far)),
        ("the x-low wall", Vec3::new(near, c, c)),
        ("the x-high wall", Vec3::new(far, c, c)),
        ("the y-low wall", Vec3::new(c, near, c)),
        ("the y-high wall", Vec3::new(c, far, c)),
    ];
    for kind in support::engines() {
        for (wall, at) in cases {
            let msg = refusal(&scene, kind, State::at_rest(vec![at]));
            assert!(
                msg.contains(&format!(
                    "overlap of particle 0 with {wall} reached 0.500 R"
                )),
                "{kind:?}, {wall}: {msg}"
            );
            assert!(msg.contains("run.max_overlap_fraction"), "{msg}");
        }
    }
}

#[test]
fn two_grains_too_deep_in_each_other_are_refused_naming_both() {
    let mut scene = cube();
    scene.particles.count = 3;
    let r = scene.particles.radius_m;
    let c = 10.0 * r;
    // Grain 0 apart; grains 1 and 2 overlap by DEPTH R.
    let state = State::at_rest(vec![
        Vec3::new(3.0 * r, 3.0 * r, 3.0 * r),
        Vec3::new(c, c, c),
        Vec3::new(c + (2.0 - DEPTH) * r, c, c),
    ]);
    for kind in support::engines() {
        let msg = refusal(&scene, kind, state.clone());
        let one_way = msg.contains("overlap of particle 1 with particle 2 reached 0.500 R");
        let other_way = msg.contains("overlap of particle 2 with particle 1 reached 0.500 R");
        assert!(one_way || other_way, "{kind:?}: {msg}");
    }
}

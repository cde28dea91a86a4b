//! Shared test support: scene builders, the proptest configuration, and running the `pdamp`
//! binary. The independent
//! contact reference is in the library, `pdamp::accuracy::ode`, shared with the chart.
#![allow(dead_code)]

use pdamp::dem::{DemEngine, State};
use pdamp::scene::{EngineKind, Scene};

/// The engines the conformance suite holds to the same claims: every test that calls
/// [`engines`] runs its claim on each (README, "The conformance suite"). A third engine is
/// added here, after it joins `EngineKind` and `pdamp::dem::select::build`.
pub fn engines() -> [EngineKind; 2] {
    [EngineKind::Reference, EngineKind::Fast]
}

/// `scene` run by engine `kind`.
pub fn with_engine(scene: &Scene, kind: EngineKind) -> Scene {
    let mut s = scene.clone();
    s.run.engine = kind;
    s
}

/// Engine `kind` on `scene` from `state`, its forces evaluated.
pub fn engine(scene: &Scene, kind: EngineKind, state: State) -> Box<dyn DemEngine> {
    pdamp::dem::select::build(&with_engine(scene, kind), state).expect("the engine starts")
}

/// The paper scene, made small: `n` particles, fixed box, short run.
pub fn small_scene(n: usize) -> Scene {
    let mut s = Scene::paper();
    s.particles.count = n;
    s.primary.motion = pdamp::scene::Motion::Fixed;
    s.run.duration_s = 0.01;
    s.run.output_interval_s = 1e-3;
    s
}

/// [`small_scene`] with `n` grains, without gravity, in a cube of side `side_radii` R: room
/// for grains placed by hand away from the walls.
pub fn weightless_cube(n: usize, side_radii: f64) -> Scene {
    let mut s = small_scene(n);
    s.physics.gravity_m_s2 = 0.0;
    let r = s.particles.radius_m;
    s.enclosure.lx_m = side_radii * r;
    s.enclosure.ly_m = side_radii * r;
    s.enclosure.lz_m = side_radii * r;
    s
}

// ---- Known systems for the analysis tests (issue 3) live in the library, `pdamp::systems`,
// so the command line can write them too; the expected values are stated in the tests.
#[allow(unused_imports)]
pub use pdamp::systems::*;

/// The one proptest configuration: a fixed seed, so every run (and CI) tries the same cases
/// and a failure reproduces; no persistence files in the tree.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_da3b),
        ..Default::default()
    }
}

/// The `pdamp` binary this test crate was built with, as a command to add arguments to.
pub fn pdamp() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_pdamp"))
}

/// Run `c`, which must succeed (its stderr is the message if not); its output.
pub fn succeeds(c: &mut std::process::Command) -> std::process::Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

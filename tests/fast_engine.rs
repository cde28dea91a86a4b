//! What only a second engine needs (issue 18), beyond the conformance suite's claims that every
//! engine meets (`support::engines()` in restitution, energy, momentum, contact_friction,
//! empty_box and checkpoint):
//! 1. The reference's bytes are unchanged by the fast engine's arrival: `pdamp run` on a pinned
//!    scene writes the series that the last commit before it wrote (tests/data/reference-pin).
//! 2. From the same state the fast engine follows the reference within round-off growth: its
//!    positions stay within a bound set by how fast a one-ulp difference grows between two
//!    reference runs (measured here, stated below).
//! 3. The AVX2 and the portable builds of the step give the same bits, and name the same grain
//!    when a position is not finite.
//! 4. The slot order the fast engine keeps is invisible: the state it reports is in the scene's
//!    numbering, and a carry round trip (resume) continues bit for bit, also where the forces
//!    are split into partitions and the step's second half is left to the next step (what
//!    the engine reports then completes it: `FastEngine::completed`).
//!
//! Catches: a refactor that moves a bit of the reference; a fast kernel that drops a term, a
//! sign or a contact (the difference then grows from the force error, not from round-off);
//! a SIMD lane that differs from the scalar arithmetic; a permutation applied the wrong way;
//! a partition's merge range (`Part::to`) that leaves out a row its pairs wrote.

mod support;

use pdamp::dem::fast::FastEngine;
use pdamp::dem::{DemEngine, State, Vec3};
use pdamp::scene::{EngineKind, Motion, Scene};
use std::path::Path;
use std::process::Command;

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/reference-pin")
        .join(name)
}

/// The physics rows of a series (its first line names the pdamp version and scene hash).
fn rows(text: &str) -> Vec<&str> {
    text.lines().filter(|l| !l.starts_with('#')).collect()
}

#[test]
fn the_reference_engine_writes_the_pinned_bytes() {
    let out = std::env::temp_dir().join(format!("pdamp-pin-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .arg("run")
        .arg(data("scene.toml"))
        .arg("--cache")
        .arg(out.join("cache"))
        .arg("--out")
        .arg(out.join("run"))
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let got = std::fs::read_to_string(out.join("run/series.csv")).unwrap();
    let want = std::fs::read_to_string(data("series.csv")).unwrap();
    let (got, want) = (rows(&got), rows(&want));
    assert_eq!(got.len(), want.len(), "row count");
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(
            g, w,
            "row {k} of the reference's series differs from the pinned bytes"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// A dense bed in motion: 60 grains settled (by the reference) in the paper's box, then
/// coupled at 14.5 Hz from the lumped steady state.
fn bed() -> (Scene, State) {
    let mut scene = support::small_scene(60);
    scene.primary.motion = Motion::Coupled;
    let (settled, _) = pdamp::dem::prepare::settle(&scene, |_, _| true).unwrap();
    (
        scene.clone(),
        pdamp::dem::prepare::start_state(&scene, &settled),
    )
}

/// Largest centre distance between two states, m.
fn distance(a: &State, b: &State) -> f64 {
    a.positions
        .iter()
        .zip(&b.positions)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

/// The largest separation so far, every `every` steps, of two engines stepped together.
fn divergence(
    mut a: Box<dyn DemEngine>,
    mut b: Box<dyn DemEngine>,
    steps: usize,
    every: usize,
) -> Vec<f64> {
    let mut worst: f64 = 0.0;
    let mut out = Vec::new();
    for k in 1..=steps {
        a.step().unwrap();
        b.step().unwrap();
        if k % every == 0 {
            worst = worst.max(distance(&a.state(), &b.state()));
            out.push(worst);
        }
    }
    out
}

/// The bound. Two reference runs whose start differs by one ulp in one coordinate separate as
/// round-off does in any engine: the contacts amplify a difference at every collision.
/// Measured here (60 settled grains, coupled at 14.5 Hz, 40 000 steps = 3.5 ms, printed with
/// `--nocapture`): the one-ulp pair grows from 4e-18 m at 1000 steps to 1e-14 m at 20 000
/// and 3e-14 m at 40 000. The fast engine does each contact in the reference's arithmetic
/// (except n = d · (1/|d|)), so it stays bit-identical to the reference until its first
/// renumbering changes the order of a force sum, and is 4e-17 m away at 40 000 steps. The
/// test asserts that the fast engine never strays more than 100× the one-ulp envelope (with a
/// 1e-15 m floor while both are at round-off) and ends below 1e-9 R. A force error of one
/// part in 1e6 moves a grain by ≈ 1e-6 g t²/2 = 1.5e-11 m in 20 000 steps: 100× over the bound.
#[test]
fn the_fast_engine_follows_the_reference_within_round_off_growth() {
    let (scene, state) = bed();
    let (steps, every) = (40_000, 1000);
    let mut nudged = state.clone();
    let x = &mut nudged.positions[7].x;
    *x = f64::from_bits(x.to_bits() + 1);
    let ulp = divergence(
        support::engine(&scene, EngineKind::Reference, state.clone()),
        support::engine(&scene, EngineKind::Reference, nudged),
        steps,
        every,
    );
    let fast = divergence(
        support::engine(&scene, EngineKind::Reference, state.clone()),
        support::engine(&scene, EngineKind::Fast, state),
        steps,
        every,
    );
    let r = scene.particles.radius_m;
    for (k, (u, f)) in ulp.iter().zip(&fast).enumerate() {
        println!(
            "step {:6}: one-ulp pair {u:.3e} m, fast vs reference {f:.3e} m",
            (k + 1) * every
        );
    }
    for (k, (u, f)) in ulp.iter().zip(&fast).enumerate() {
        assert!(
            *f <= 100.0 * u.max(1e-17) + 1e-15,
            "step {}: fast engine {f:e} m from the reference; round-off growth {u:e} m",
            (k + 1) * every
        );
    }
    let last = *fast.last().unwrap();
    assert!(
        last < 1e-9 * r,
        "fast engine {last:e} m from the reference after {steps} steps"
    );
}

/// A bed settled by the fast engine is cached under a key of its own, so a reference run never
/// starts from it; the reference's key is what it was (no `engine` in it).
#[test]
fn the_fast_engines_beds_are_cached_apart() {
    let paper = Scene::paper();
    let reference = support::with_engine(&paper, EngineKind::Reference);
    let fast = support::with_engine(&paper, EngineKind::Fast);
    assert_eq!(
        pdamp::dem::prepare::preparation_hash(&paper),
        pdamp::dem::prepare::preparation_hash(&reference)
    );
    assert_ne!(
        pdamp::dem::prepare::preparation_hash(&paper),
        pdamp::dem::prepare::preparation_hash(&fast)
    );
}

#[test]
fn the_avx2_and_portable_kernels_give_the_same_bits() {
    let (scene, state) = bed();
    let scene = support::with_engine(&scene, EngineKind::Fast);
    // 60 grains fill the AVX2 per-grain pass's groups of four; 59 leave it a remainder, which
    // the portable pass does.
    for n in [60, 59] {
        let mut state = state.clone();
        state.positions.truncate(n);
        state.velocities.truncate(n);
        state.spins.truncate(n);
        let mut simd = FastEngine::new(&scene, state.clone()).unwrap();
        let mut portable = FastEngine::new(&scene, state).unwrap();
        portable.set_simd(false);
        for _ in 0..20_000 {
            simd.step().unwrap();
            portable.step().unwrap();
        }
        assert!(
            simd.contacts().particle_pairs > 20,
            "the bed must be in contact"
        );
        assert_eq!(simd.state(), portable.state(), "{n} grains");
        assert_eq!(simd.carry(), portable.carry(), "{n} grains");
    }
}

/// A grain sent to infinity stops both builds of the step at its first drift, naming that
/// grain in the scene's numbering (the per-grain pass's flag and its search agree).
#[test]
fn both_builds_name_the_grain_whose_position_is_not_finite() {
    let (scene, state) = bed();
    let scene = support::with_engine(&scene, EngineKind::Fast);
    for bad in [0, 37, 59] {
        for simd in [true, false] {
            let mut state = state.clone();
            // Lifted clear of the bed, so that no contact spreads its infinity to another
            // grain before the drift.
            let n = state.positions.len() as f64;
            let centre = state.positions.iter().sum::<Vec3>() / n;
            let top = state.positions.iter().map(|p| p.z).fold(f64::MIN, f64::max);
            state.positions[bad] = Vec3::new(centre.x, centre.y, top + 0.03);
            state.velocities[bad].z = f64::INFINITY;
            let mut e = FastEngine::new(&scene, state).unwrap();
            e.set_simd(simd);
            match e.step() {
                Err(pdamp::dem::StepError::NonFinite { particle, .. }) => {
                    assert_eq!(particle, bad, "simd = {simd}")
                }
                other => panic!("grain {bad}, simd = {simd}: {other:?}"),
            }
        }
    }
}

#[test]
fn the_slot_order_is_invisible() {
    let (scene, mut state) = bed();
    let scene = support::with_engine(&scene, EngineKind::Fast);
    // Give each grain a distinct spin so that a permutation error shows in the state.
    for (k, w) in state.spins.iter_mut().enumerate() {
        *w = Vec3::new(k as f64, 0.5 * k as f64, -(k as f64));
    }
    let mut e = FastEngine::new(&scene, state.clone()).unwrap();
    // The first evaluation renumbers the grains; the state is still the scene's numbering.
    let first = e.state();
    assert_eq!(first.positions, state.positions);
    assert_eq!(first.velocities, state.velocities);
    assert_eq!(first.spins, state.spins);
    assert_eq!(
        (first.box_z, first.box_v, first.step),
        (state.box_z, state.box_v, state.step)
    );
    for _ in 0..2_500 {
        e.step().unwrap();
    }
    let order = e
        .carry()
        .order
        .expect("the fast engine carries its slot order");
    assert!(
        order.iter().enumerate().any(|(k, &i)| k != i as usize),
        "cell order is not the identity here"
    );
    let mut resumed = FastEngine::resume(&scene, e.state(), e.carry()).unwrap();
    for _ in 0..2_500 {
        e.step().unwrap();
        resumed.step().unwrap();
    }
    assert_eq!(e.state(), resumed.state());
    assert_eq!(e.carry(), resumed.carry());
}

/// 6000 grains, enough for three force partitions (`dem::fast::partitions`), so that the middle
/// one's rows end before the last slot (`Part::to`: a pending merge reads only its range), on a
/// cubic lattice 20 × 20 × 15 pressed 0.1 % closer than touching, so that every neighbour
/// touches (≈ 17 000 pairs), the outer ones also the floor and the sides (in every partition:
/// each partition's grains' wall contacts go to its own buffers), with random velocities of up
/// to 1 cm/s.
fn partitioned_box() -> (Scene, State) {
    let mut scene = support::small_scene(6000);
    let r = scene.particles.radius_m;
    let spacing = 2.0 * r * (1.0 - 1e-3);
    scene.enclosure.lx_m = 20.0 * spacing;
    scene.enclosure.ly_m = 20.0 * spacing;
    let mut state = pdamp::dem::prepare::fill(&scene);
    let mut rng = pdamp::dem::rng::SplitMix64::new(11);
    for (k, (x, v)) in state
        .positions
        .iter_mut()
        .zip(&mut state.velocities)
        .enumerate()
    {
        let (a, b, c) = (k % 20, (k / 20) % 20, k / 400);
        let at = |i: usize| (i as f64 + 0.5) * spacing;
        *x = Vec3::new(at(a), at(b), at(c));
        *v = 0.01 * Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric());
    }
    (scene, state)
}

#[test]
fn threads_do_not_change_the_bits_and_partitions_follow_the_reference() {
    let (scene, state) = partitioned_box();
    assert!(pdamp::dem::fast::partitions(state.positions.len()) > 2);
    let fast_scene = support::with_engine(&scene, EngineKind::Fast);
    let mut one = FastEngine::new(&fast_scene, state.clone()).unwrap();
    let mut two = FastEngine::new(&fast_scene, state.clone()).unwrap();
    two.set_threads(2);
    let mut reference = support::engine(&scene, EngineKind::Reference, state);
    for _ in 0..3_000 {
        one.step().unwrap();
        two.step().unwrap();
        reference.step().unwrap();
    }
    let c = one.contacts();
    assert!(
        c.particle_pairs > 10_000 && c.floor > 0 && c.side > 0,
        "{c:?}"
    );
    assert_eq!(one.state(), two.state());
    assert_eq!(one.carry(), two.carry());
    let d = distance(&one.state(), &reference.state());
    assert!(
        d < 1e-15,
        "partitioned fast engine {d:e} m from the reference after 3000 steps"
    );
    // A carry round trip with the partitions' shares and the second half-kick pending: the
    // resumed engine starts from what `state` and `carry` report.
    let mut resumed = FastEngine::resume(&fast_scene, one.state(), one.carry()).unwrap();
    for _ in 0..300 {
        one.step().unwrap();
        resumed.step().unwrap();
    }
    assert_eq!(one.state(), resumed.state());
    assert_eq!(one.carry(), resumed.carry());
}

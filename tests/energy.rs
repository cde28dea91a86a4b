//! Invariants of the energy ledger (issue 2), each for every engine of the conformance suite
//! (`support::engines()`, issue 18):
//! 1. With the box fixed (no work in), the grains' mechanical energy never rises between
//!    consecutive steps by more than velocity Verlet's energy fluctuation bound, for random
//!    initial states; that bound is far below the energy one collision dissipates.
//! 2. With damping and friction off, energy is conserved to the same bound.
//! 3. In a driven run (coupled and prescribed) the ledger balance closes.
//! 4. Up to the δt `pdamp run` allows, with every integrator of the chart (issue 7), the
//!    undriven dissipative box never gains energy beyond that bound.
//!
//! Catches: a damping force that injects energy, an unpaired action–reaction, a sign error
//! in a ledger flow, a wrong elastic-energy formula, a wall that does work while at rest.
//!
//! The bound. For velocity Verlet on a contact of local frequency ω the discrete energy
//! E_n = KE(v_n) + V(x_n) differs from a conserved shadow energy by at most (ωδt)²/8 of the
//! energy in the contact (exact for a harmonic contact), so two samples differ by at most
//! (ωδt)²/4 of it. ω is largest at the largest overlap: ω² = 1.5 k_n √α_max / m* (SPEC §3).
//! We take ε = (ω_max δt)²/4 · E_motion with E_motion the kinetic + elastic energy at start,
//! a safe upper bound on the energy any contact holds.

mod support;

use pdamp::dem::contact::hertz_stiffness;
use pdamp::dem::{State, Vec3};
use pdamp::scene::{EngineKind, Integrator, Motion, Scene};
use proptest::prelude::*;

/// Random non-overlapping grains on a jittered lattice with random velocities.
fn random_state(scene: &Scene, seed: u64, speed: f64) -> State {
    let mut s = scene.clone();
    s.prepare.seed = seed;
    let mut state = pdamp::dem::prepare::fill(&s);
    let mut rng = pdamp::dem::rng::SplitMix64::new(seed ^ 0xabcdef);
    for v in &mut state.velocities {
        *v = Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * speed;
    }
    for w in &mut state.spins {
        *w = Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric())
            * (speed / s.particles.radius_m);
    }
    state
}

fn omega_max(scene: &Scene, v: f64) -> f64 {
    let m = scene.particle_mass();
    let r = scene.particles.radius_m;
    let k = hertz_stiffness(
        scene.particles.youngs_modulus_pa,
        scene.particles.poisson_ratio,
        0.5 * r,
    );
    let m_star = 0.5 * m;
    let a = (5.0 * m_star * v * v / (4.0 * k)).powf(0.4);
    (1.5 * k * a.sqrt() / m_star).sqrt()
}

/// Grains-only scene: fixed box, no gravity so that collisions are fast and frequent.
fn box_scene(n: usize, gravity: bool, dissipative: bool) -> Scene {
    let mut s = support::small_scene(n);
    s.primary.motion = Motion::Fixed;
    s.enclosure.lz_m = 0.04;
    if !gravity {
        s.physics.gravity_m_s2 = 0.0;
    }
    if !dissipative {
        s.contact.normal_damping = 0.0;
        s.physics.friction = false;
    }
    s
}

fn max_rise(scene: &Scene, kind: EngineKind, state: State, steps: usize) -> (f64, f64, f64) {
    let mut e = support::engine(scene, kind, state);
    let start = e.energies();
    let e0 = start.grains();
    let motion0 = start.kinetic_translational_j + start.kinetic_rotational_j + start.elastic_j;
    let mut prev = e0;
    let mut rise: f64 = 0.0;
    for _ in 0..steps {
        e.step().unwrap();
        let now = e.energies().grains();
        rise = rise.max(now - prev);
        prev = now;
    }
    (rise, motion0, prev - e0)
}

proptest! {
    #![proptest_config(support::proptest_config(6))]

    #[test]
    fn dissipative_energy_never_rises(seed in 0u64..1_000_000, speed in 0.1f64..2.0, gravity in any::<bool>()) {
        let scene = box_scene(40, gravity, true);
        let v_max = 2.0 * 3f64.sqrt() * speed + 1.0;
        let eps_rel = (omega_max(&scene, v_max) * scene.run.dt_s).powi(2) / 4.0;
        for kind in support::engines() {
            let (rise, motion0, change) = max_rise(&scene, kind, random_state(&scene, seed, speed), 40_000);
            let eps = eps_rel * motion0;
            prop_assert!(rise <= eps, "{kind:?}: energy rose by {rise:e} J in one step; bound {eps:e} J");
            // The bound is far below what one collision dissipates: (1 − e²) of its energy
            // with e ≈ 0.9 is ~0.2, against eps_rel ~1e-4.
            prop_assert!(eps_rel < 1e-3);
            prop_assert!(change < 0.0, "{kind:?}: a dissipative box must lose energy: change {change:e}");
        }
    }

    #[test]
    fn elastic_frictionless_energy_is_conserved(seed in 0u64..1_000_000, speed in 0.1f64..2.0) {
        let scene = box_scene(40, true, false);
        let v_max = 2.0 * 3f64.sqrt() * speed + 1.0;
        let eps_rel = (omega_max(&scene, v_max) * scene.run.dt_s).powi(2) / 4.0;
        for kind in support::engines() {
            let mut e = support::engine(&scene, kind, random_state(&scene, seed, speed));
            let start = e.energies();
            let scale = start.kinetic_translational_j + start.kinetic_rotational_j + start.elastic_j;
            let mut worst: f64 = 0.0;
            for _ in 0..40_000 {
                e.step().unwrap();
                worst = worst.max((e.energies().grains() - start.grains()).abs());
            }
            prop_assert!(worst <= eps_rel * scale, "{kind:?}: drift {worst:e} J, bound {:e} J", eps_rel * scale);
        }
    }
}

proptest! {
    #![proptest_config(support::proptest_config(8))]

    /// Issue 7, item 4: at any δt up to the one `pdamp run` allows (SPEC §3), with any of the
    /// chart's integrators, the undriven dissipative box never holds more energy than it
    /// started with, beyond the step's energy fluctuation bound, and ends with less.
    #[test]
    fn below_the_bound_the_undriven_box_never_gains_energy(
        seed in 0u64..1_000_000,
        speed in 0.1f64..2.0,
        fraction in 0.0f64..1.0,
        variant in prop::sample::select(pdamp::accuracy::Variant::ALL.to_vec()),
    ) {
        let mut scene = variant.apply(&box_scene(40, true, true));
        let allowed = pdamp::dem::stability::report(&scene).allowed_dt_s;
        let dt = scene.run.dt_s + fraction * (allowed - scene.run.dt_s);
        scene.run.dt_s = dt;
        let v_max = 2.0 * 3f64.sqrt() * speed + 1.0;
        let eps_rel = (omega_max(&scene, v_max) * dt).powi(2) / 4.0;
        // The fast engine integrates with Verlet only (the scene refuses it with Gear).
        let kinds = support::engines().into_iter().filter(|&k| k == EngineKind::Reference || scene.run.integrator == Integrator::Verlet);
        for kind in kinds {
            let mut e = support::engine(&scene, kind, random_state(&scene, seed, speed));
            let start = e.energies();
            let motion0 = start.kinetic_translational_j + start.kinetic_rotational_j + start.elastic_j;
            let mut gain: f64 = 0.0;
            for _ in 0..(0.01 / dt) as usize {
                e.step().unwrap();
                gain = gain.max(e.energies().grains() - start.grains());
            }
            prop_assert!(
                gain <= eps_rel * motion0,
                "{kind:?} engine, {}: δt = {dt:e} s gained {gain:e} J; bound {:e} J",
                variant.name(),
                eps_rel * motion0
            );
            prop_assert!(e.energies().grains() < start.grains());
        }
    }
}

/// Driven runs: the ledger (dissipated + held − work in) closes at second order in δt. Both
/// sides are second order (Verlet's energy error and the trapezoidal integration of the
/// powers), and the residual arrives in jumps at hard impacts, where the √α onset of the
/// contact force is least smooth. Measured (60 grains falling into a box driven at 15 Hz,
/// 0.04 s): coupled 4.9e-8 at the paper's δt and 1.2e-8 at δt/2; prescribed ±6 mm (walls
/// hitting the grains at up to 0.57 m/s) 4.5e-7 and 1.2e-7. The test asserts the order
/// (ratio 4 ± 1 per halving) and a ceiling of 1e-6 at δt; a sign error in any flow gives
/// O(1), a first-order term a ratio near 2.
fn worst_residual(kind: EngineKind, motion: Motion, dt_factor: f64) -> f64 {
    let mut scene = support::small_scene(60);
    scene.primary.motion = motion;
    scene.primary.prescribed_amplitude_m = 0.006;
    scene.excitation.frequency_hz = 15.0;
    scene.run.dt_s *= dt_factor;
    let state = pdamp::dem::prepare::start_state(&scene, &pdamp::dem::prepare::fill(&scene));
    let mut e = support::engine(&scene, kind, state);
    let start = e.energies();
    let steps = (0.04 / scene.run.dt_s) as usize;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        e.step().unwrap();
        if k % 1000 == 0 {
            worst = worst.max(e.sample(&start).balance.relative.abs());
        }
    }
    let flows = *e.flows();
    assert!(
        flows.normal_dissipated_j > 0.0 && flows.friction_dissipated_j > 0.0,
        "{motion:?}: {flows:?}"
    );
    worst
}

#[test]
fn driven_ledger_closes_at_second_order() {
    for (kind, motion) in support::engines()
        .into_iter()
        .flat_map(|k| [(k, Motion::Coupled), (k, Motion::Prescribed)])
    {
        let coarse = worst_residual(kind, motion, 1.0);
        let fine = worst_residual(kind, motion, 0.5);

        let ratio = coarse / fine;
        println!(
            "{kind:?} {motion:?}: residual {coarse:e} at dt, {fine:e} at dt/2 (ratio {ratio})"
        );
        assert!(
            coarse < 1e-6,
            "{kind:?} {motion:?}: ledger residual {coarse:e} at the paper's dt"
        );
        assert!(
            (3.0..5.0).contains(&ratio),
            "{kind:?} {motion:?}: residual {coarse:e} -> {fine:e} on halving dt (ratio {ratio})"
        );
    }
}

//! Invariant (conformance suite: each engine of `support::engines()`): the empty box (N = 0)
//! in coupled mode reproduces the analytic steady state of
//! paper eq. 4 with M and C.
//! Bound: with the damper seeing a predicted full-step velocity, velocity Verlet is second
//! order; its phase error per period is (ωδt)²/24, ~1e-11 here, so the amplitude error is
//! of order 1e-10 even near resonance (SPEC §3 measured 1e-10). We allow 1e-8. With
//! half-step velocities the damper lags by δt/2, which acts like a mass error of C δt/2
//! (SPEC §3: 2e-6 relative near resonance at the paper's δt); the test checks that this
//! first-order error is visible (> 1e-7) and as large as predicted (< 1e-5).
//! Catches: a wrong sign or factor in eq. 3, time accumulated instead of n·δt, a damper
//! evaluated with the wrong velocity, the box force missing from the kick.

mod support;

use pdamp::dem::State;
use pdamp::scene::{DampingVelocity, EngineKind, Motion, Scene};
use pdamp::sdof::PrimarySystem;

fn relative_error(kind: EngineKind, freq: f64, velocity: DampingVelocity) -> f64 {
    let mut scene = Scene::paper();
    scene.particles.count = 0;
    scene.primary.motion = Motion::Coupled;
    scene.excitation.frequency_hz = freq;
    scene.contact.damping_velocity = velocity;
    let sys = scene.primary_system();
    let mut state = State::at_rest(vec![]);
    (state.box_z, state.box_v) = sys.steady_state(0.0);
    let mut e = support::engine(&scene, kind, state);
    let period_steps = (1.0 / freq / scene.run.dt_s) as u64;
    let total = 10 * period_steps;
    let (mut t, mut z) = (Vec::new(), Vec::new());
    while e.steps() < total {
        e.step().unwrap();
        if e.steps().is_multiple_of(37) {
            t.push(e.time());
            z.push(e.box_motion().0);
        }
    }
    // Fit over a whole number of periods of samples.
    let n = ((t.len() as f64 / 10.0) as usize) * 10;
    let fit = pdamp::analysis::amplitude::amplitude(&t[..n], &z[..n], scene.omega()).unwrap();
    let exact = PrimarySystem::amplitude(
        sys.stiffness_n_m,
        sys.damping_n_s_m,
        sys.mass_kg,
        sys.base_amplitude_m,
        sys.omega_rad_s,
    );
    (fit.first_harmonic - exact).abs() / exact
}

#[test]
fn predicted_velocity_matches_eq4_to_second_order() {
    for kind in support::engines() {
        for f in [5.5, 10.0, 14.5, 21.0] {
            let err = relative_error(kind, f, DampingVelocity::Predicted);
            assert!(
                err < 1e-8,
                "{kind:?}: f = {f} Hz: relative amplitude error {err:e}"
            );
        }
    }
}

#[test]
fn half_step_velocity_shows_its_first_order_error() {
    for kind in support::engines() {
        let err = relative_error(kind, 14.5, DampingVelocity::HalfStep);
        assert!(
            err > 1e-7 && err < 1e-5,
            "{kind:?}: half-step error near resonance {err:e}"
        );
    }
}

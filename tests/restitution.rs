//! Invariant (conformance suite: each engine of `support::engines()`): head-on collisions
//! through the full engine give the coefficient of restitution
//! of paper eq. 1 to within 1e-4 of an independent high-accuracy ODE solution, and the
//! contact duration within one step, from 1 mm/s to 3 m/s, pp and pw, clamp on and off.
//! Catches: a wrong stiffness reading (SPEC §2), a damping term with the wrong velocity or
//! sign, a lost factor of √α, a clamp applied to the wrong quantity, a mass error in m*.

mod support;

use pdamp::accuracy::ode::reference_for;
use pdamp::dem::collide::{collide, Pair};
use pdamp::scene::Clamp;
use pdamp::scene::{DampingVelocity, Scene};

const SPEEDS: [f64; 7] = [1e-3, 1e-2, 0.1, 0.3, 1.0, 2.0, 3.0];

fn check(pair: Pair, clamp: Clamp, velocity: DampingVelocity) {
    let mut scene = Scene::paper();
    scene.contact.clamp = clamp;
    scene.contact.damping_velocity = velocity;
    let dt = scene.run.dt_s;
    for (kind, v) in support::engines()
        .into_iter()
        .flat_map(|k| SPEEDS.map(|v| (k, v)))
    {
        let got = collide(&support::with_engine(&scene, kind), pair, v, dt).unwrap();
        let want = reference_for(&scene, pair == Pair::Pw, clamp == Clamp::On, v);
        assert!(
            (got.e - want.e).abs() < 1e-4,
            "{kind:?} engine, {pair:?} {clamp:?} {velocity:?} v = {v}: e = {} vs reference {}",
            got.e,
            want.e
        );
        assert!(
            (got.contact_time - want.contact_time).abs() < dt,
            "{kind:?} engine, {pair:?} {clamp:?} v = {v}: contact time {} vs reference {} (dt {dt})",
            got.contact_time,
            want.contact_time
        );
    }
}

#[test]
fn pp_clamp_on() {
    check(Pair::Pp, Clamp::On, DampingVelocity::Predicted);
}

#[test]
fn pp_clamp_off() {
    check(Pair::Pp, Clamp::Off, DampingVelocity::Predicted);
}

#[test]
fn pw_clamp_on() {
    check(Pair::Pw, Clamp::On, DampingVelocity::Predicted);
}

#[test]
fn pw_clamp_off() {
    check(Pair::Pw, Clamp::Off, DampingVelocity::Predicted);
}

#[test]
fn half_step_velocities_also_within_bound() {
    check(Pair::Pp, Clamp::On, DampingVelocity::HalfStep);
    check(Pair::Pw, Clamp::On, DampingVelocity::HalfStep);
}

/// The reference itself against SPEC §3's independently computed numbers.
#[test]
fn reference_matches_spec_numbers() {
    let scene = Scene::paper();
    let pp = reference_for(&scene, false, true, 1.0);
    let pw = reference_for(&scene, true, true, 1.0);
    assert!((pp.e - 0.881).abs() < 1e-3, "pp e(1 m/s) = {}", pp.e);
    assert!((pw.e - 0.925).abs() < 1e-3, "pw e(1 m/s) = {}", pw.e);
    assert!(
        (pp.contact_time - 19e-6).abs() < 0.5e-6,
        "pp t_c = {}",
        pp.contact_time
    );
    assert!(
        (pw.contact_time - 21e-6).abs() < 0.6e-6,
        "pw t_c = {}",
        pw.contact_time
    );
    let slow = reference_for(&scene, false, true, 1e-3);
    assert!((slow.e - 0.968).abs() < 1e-3, "pp e(1 mm/s) = {}", slow.e);
    // Clamp on vs off differs by 1e-5 to 1.5e-3 (SPEC §3).
    for v in SPEEDS {
        let on = reference_for(&scene, false, true, v).e;
        let off = reference_for(&scene, false, false, v).e;
        let d = (on - off).abs();
        assert!(d > 5e-6 && d < 2e-3, "v = {v}: clamp on {on} off {off}");
    }
}

/// Prints the measured errors (run with --nocapture); also proves the comparison is live by
/// showing that a 1 % error in γ_n would fail the 1e-4 bound.
#[test]
fn errors_are_far_below_the_bound_and_a_wrong_law_fails() {
    let scene = Scene::paper();
    let dt = scene.run.dt_s;
    let mut worst: f64 = 0.0;
    for v in SPEEDS {
        for pair in [Pair::Pp, Pair::Pw] {
            let got = collide(&scene, pair, v, dt).unwrap();
            let want = reference_for(&scene, pair == Pair::Pw, true, v);
            worst = worst.max((got.e - want.e).abs());
            println!(
                "{pair:?} v={v:<6} e={:.8} ref={:.8} de={:.2e} dtc={:.2e} s",
                got.e,
                want.e,
                got.e - want.e,
                got.contact_time - want.contact_time
            );
        }
    }
    println!("worst |de| = {worst:.2e}");
    let mut wrong = scene.clone();
    wrong.contact.normal_damping *= 1.01;
    let got = collide(&wrong, Pair::Pp, 1.0, dt).unwrap();
    let want = reference_for(&scene, false, true, 1.0);
    assert!(
        (got.e - want.e).abs() > 1e-4,
        "a 1 % error in gamma_n must be detectable"
    );
}

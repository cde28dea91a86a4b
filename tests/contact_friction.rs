//! Invariants of the tangential law (paper eq. 2, SPEC §2–3), through the engine for each
//! engine of the conformance suite (`support::engines()`):
//! - |F_s| ≤ μ_d |F_n| for any contact (property test on the pure law) and at every contact
//!   and step of random oblique impacts through the engine;
//! - a sphere launched sliding on the floor decelerates at μ_d g while it slides and ends
//!   rolling without slipping at exactly 5/7 of its initial speed.
//!
//! - the law written out for an axis-aligned wall (`ContactLaw::evaluate_on_axis`, the fast
//!   engine's walls) gives the general law's values for each of the six walls (property test).
//!
//! Catches: a missing min() cap, a cap on the raw instead of the clamped F_n, torque with the
//! wrong sign or lever arm, a tangential velocity that forgets the spin.

mod support;

use pdamp::dem::contact::{ContactKinematics, ContactLaw};
use pdamp::dem::{State, Vec3};
use pdamp::scene::Clamp;
use pdamp::scene::{EngineKind, Motion, Scene};
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = Vec3> {
    (-5.0f64..5.0, -5.0f64..5.0, -5.0f64..5.0).prop_map(|(a, b, c)| Vec3::new(a, b, c))
}

proptest! {
    #![proptest_config(support::proptest_config(128))]

    #[test]
    fn coulomb_bound_holds_for_any_contact(
        overlap in 1e-12f64..1e-4, n in vec3(), v in vec3(), wi in vec3(), wj in vec3(),
        clamp in any::<bool>(), mu in 0.0f64..1.0,
    ) {
        prop_assume!(n.norm() > 1e-3);
        let law = ContactLaw { k_n: 5.687e9, gamma_n: 3660.0, gamma_s: 10980.0, mu, clamp: if clamp { Clamp::On } else { Clamp::Off } };
        let k = ContactKinematics { overlap, normal: n.normalize(), relative_velocity: v, spin_i: wi * 1e3, spin_j: wj * 1e3, lever_i: 0.003, lever_j: 0.003 };
        let f = law.evaluate(&k);
        prop_assert!(f.tangential.norm() <= mu * f.normal.abs() * (1.0 + 1e-12));
        // Friction opposes the slip and only dissipates.
        prop_assert!(f.friction_dissipation >= 0.0);
        // The tangential force is perpendicular to n.
        prop_assert!(f.tangential.dot(&k.normal).abs() <= 1e-9 * (1.0 + f.tangential.norm()));
    }

    #[test]
    fn the_axis_aligned_wall_law_gives_the_general_laws_values(
        overlap in 1e-12f64..1e-4, v in vec3(), w in vec3(), lever in 0.0f64..0.004,
        axis in 0usize..3, positive in any::<bool>(), clamp in any::<bool>(),
        friction in any::<bool>(), mu in 0.0f64..1.0, slow in any::<bool>(),
    ) {
        let law = ContactLaw { k_n: 1.137e10, gamma_n: 5175.0, gamma_s: 15530.0, mu, clamp: if clamp { Clamp::On } else { Clamp::Off } };
        let sign = if positive { 1.0 } else { -1.0 };
        let mut normal = Vec3::zeros();
        normal[axis] = sign;
        // Slow contacts take the viscous branch of the friction, fast ones the Coulomb cap.
        let v = if slow { v * 1e-4 } else { v };
        let k = ContactKinematics { overlap, normal, relative_velocity: v, spin_i: w * 1e3, spin_j: Vec3::zeros(), lever_i: lever, lever_j: 0.0 };
        let want = if friction { law.evaluate(&k) } else { law.evaluate_normal(&k) };
        let (v3, w3) = (v.into(), (w * 1e3).into());
        let got = match axis {
            0 => law.evaluate_on_axis::<0>(sign, overlap, v3, w3, lever, friction),
            1 => law.evaluate_on_axis::<1>(sign, overlap, v3, w3, lever, friction),
            _ => law.evaluate_on_axis::<2>(sign, overlap, v3, w3, lever, friction),
        };
        // `==` on f64: every value equal, a zero of either sign equal to a zero.
        prop_assert_eq!(got, want);
    }

    #[test]
    fn oblique_impacts_respect_the_bound_at_every_step(
        angle in 0.05f64..1.5, speed in 0.05f64..3.0, spin in -2000.0f64..2000.0, wall in any::<bool>(),
    ) {
        let mut scene = support::weightless_cube(2, 30.0);
        let r = scene.particles.radius_m;
        let c = 15.0 * r;
        let dir = Vec3::new(angle.sin(), 0.0, -angle.cos());
        let state = if wall {
            scene.particles.count = 1;
            // Start 50 steps of normal travel above the floor, so contact comes at any angle.
            let gap = 50.0 * speed * angle.cos() * scene.run.dt_s;
            let mut s = State::at_rest(vec![Vec3::new(c, c, r + gap)]);
            s.velocities = vec![dir * speed];
            s.spins = vec![Vec3::new(0.0, spin, 0.0)];
            s
        } else {
            // Centres 2.001 R apart, offset 0.8 R sideways: an oblique approach for every angle
            // (normal speed at least 0.46 of the speed: 3 µm close in < 1500 steps at 5 cm/s).
            let h = ((2.001f64 * r).powi(2) - (0.8 * r).powi(2)).sqrt();
            let mut s = State::at_rest(vec![Vec3::new(c, c, c + h), Vec3::new(c + 0.8 * r, c, c)]);
            s.velocities = vec![dir * speed, Vec3::zeros()];
            s.spins = vec![Vec3::new(0.0, spin, 0.0), Vec3::zeros()];
            s
        };
        for kind in support::engines() {
            let mut e = support::engine(&scene, kind, state.clone());
            let mut touched = false;
            for _ in 0..3000 {
                e.step().unwrap();
                let c = e.contacts();
                touched |= c.floor + c.particle_pairs > 0;
                prop_assert_eq!(c.coulomb_violations, 0, "{:?}", kind);
            }
            prop_assert!(touched);
        }
    }
}

#[test]
fn sliding_sphere_ends_rolling_at_five_sevenths() {
    for kind in support::engines() {
        rolls_at_five_sevenths(kind);
    }
}

fn rolls_at_five_sevenths(kind: EngineKind) {
    let mut scene: Scene = support::small_scene(1);
    scene.primary.motion = Motion::Fixed;
    scene.enclosure.lx_m = 0.2;
    let r = scene.particles.radius_m;
    let m = scene.particle_mass();
    let g = scene.physics.gravity_m_s2;
    let mu = scene.contact.friction;
    // Start at the static overlap so the normal force is the weight from the first step.
    let k_pw = pdamp::dem::contact::hertz_stiffness(
        scene.particles.youngs_modulus_pa,
        scene.particles.poisson_ratio,
        r,
    );
    let static_overlap = (m * g / k_pw).powf(2.0 / 3.0);
    let v0 = 0.5;
    let mut s = State::at_rest(vec![Vec3::new(
        0.01,
        0.5 * scene.enclosure.ly_m,
        r - static_overlap,
    )]);
    s.velocities = vec![Vec3::new(v0, 0.0, 0.0)];
    let mut e = support::engine(&scene, kind, s);
    let dt = scene.run.dt_s;
    // Coulomb phase: theory gives t_roll = 2 v0 / (7 μ g) = 0.0486 s; measure over 0.02 s.
    let n1 = (0.02 / dt) as usize;
    for _ in 0..n1 {
        e.step().unwrap();
    }
    let decel = (v0 - e.state().velocities[0].x) / e.time();
    assert!(
        (decel - mu * g).abs() < 1e-3 * mu * g,
        "{kind:?}: deceleration {decel} vs μg = {}",
        mu * g
    );
    let n2 = (0.1 / dt) as usize;
    for _ in 0..n2 {
        e.step().unwrap();
    }
    let v = e.state().velocities[0].x;
    let w = e.state().spins[0].y;
    assert!(
        (v - 5.0 / 7.0 * v0).abs() < 1e-9 * v0,
        "{kind:?}: final speed {v} vs 5/7 v0 = {}",
        5.0 / 7.0 * v0
    );
    assert!(
        (w * r - v).abs() < 1e-6 * v0,
        "not rolling: ωR = {} v = {v}",
        w * r
    );
}

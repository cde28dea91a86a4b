//! Invariant (conformance suite: each engine of `support::engines()`): particle–particle
//! contacts conserve linear momentum to round-off (no walls
//! touched, no gravity), because every pair force is applied to i and j with opposite signs.
//! Catches: a force added to one partner only, a pair counted twice in one direction,
//! torques or friction that leak into the centre-of-mass motion.

mod support;

use pdamp::dem::Vec3;

#[test]
fn pair_collisions_conserve_linear_momentum() {
    let scene = support::weightless_cube(27, 60.0);
    let r = scene.particles.radius_m;
    let mut rng = pdamp::dem::rng::SplitMix64::new(7);
    // A 3×3×3 cluster in the middle, converging, far from every wall.
    let mut positions = Vec::new();
    let mut velocities = Vec::new();
    for k in 0..27 {
        let (a, b, c) = ((k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64);
        let p = Vec3::new(
            28.0 * r + a * 2.05 * r,
            28.0 * r + b * 2.05 * r,
            28.0 * r + c * 2.05 * r,
        );
        positions.push(p);
        let centre = Vec3::new(30.05 * r, 30.05 * r, 30.05 * r);
        velocities.push(
            (centre - p) * 50.0
                + Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.2,
        );
    }
    let mut state = pdamp::dem::State::at_rest(positions);
    state.velocities = velocities;
    for kind in support::engines() {
        conserves(&scene, kind, state.clone());
    }
}

fn conserves(
    scene: &pdamp::scene::Scene,
    kind: pdamp::scene::EngineKind,
    state: pdamp::dem::State,
) {
    let mut e = support::engine(scene, kind, state);
    let p0: Vec3 = e.state().velocities.iter().sum();
    let scale: f64 = e.state().velocities.iter().map(|v| v.norm()).sum();
    let mut contacts = 0;
    for _ in 0..20_000 {
        e.step().unwrap();
        contacts += e.contacts().particle_pairs;
        assert_eq!(
            e.contacts().floor + e.contacts().ceiling + e.contacts().side,
            0,
            "a wall was touched"
        );
    }
    assert!(
        contacts > 1000,
        "the cluster must collide ({contacts} contact-steps)"
    );
    let p1: Vec3 = e.state().velocities.iter().sum();
    assert!(
        (p1 - p0).norm() <= 1e-13 * scale,
        "{kind:?}: momentum changed by {:e} (scale {scale:e})",
        (p1 - p0).norm()
    );
}

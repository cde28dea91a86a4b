//! One head-on collision through the full engine (issue 2, item 10): the coefficient of
//! restitution and the contact duration, the first thing users ask of a contact law.
//!
//! Contact duration is the time during which the overlap α is positive, from the instant it
//! becomes positive to the instant it returns to zero, each located by linear interpolation
//! of α between steps. With the clamp on, the force reaches zero while α > 0 and the spheres
//! then separate force-free for γ_n/k_n (SPEC §3); that interval counts as contact.

use crate::dem::{Engine, State, StepError, Vec3};
use crate::scene::{Motion, Scene};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pair {
    /// Two equal spheres.
    Pp,
    /// A sphere on the floor.
    Pw,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Collision {
    pub pair: Pair,
    /// Approach speed (relative), m/s.
    pub speed: f64,
    /// Coefficient of restitution −v_out/v_in (normal).
    pub e: f64,
    /// Time with α > 0, s.
    pub contact_time: f64,
    /// Largest overlap seen at a step, m.
    pub max_overlap: f64,
    /// Steps from first to last positive overlap.
    pub steps_in_contact: u64,
}

/// A scene for one collision: no gravity, box fixed and large enough that the other walls
/// are never touched, the given time step; contact law and material from `base`.
pub fn collision_scene(base: &Scene, pair: Pair, dt: f64) -> Scene {
    let mut s = base.clone();
    let r = s.particles.radius_m;
    s.physics.gravity_m_s2 = 0.0;
    s.primary.motion = Motion::Fixed;
    s.particles.count = match pair {
        Pair::Pp => 2,
        Pair::Pw => 1,
    };
    s.enclosure.lx_m = 20.0 * r;
    s.enclosure.ly_m = 20.0 * r;
    s.enclosure.lz_m = 20.0 * r;
    s.run.dt_s = dt;
    s.run.output_interval_s = dt;
    s
}

/// Run one head-on collision at relative speed `speed` (m/s). The initial gap is 10.37 steps
/// of travel, so that contact starts at an arbitrary phase inside a step.
pub fn collide(base: &Scene, pair: Pair, speed: f64, dt: f64) -> Result<Collision, StepError> {
    let scene = collision_scene(base, pair, dt);
    let r = scene.particles.radius_m;
    let c = 10.0 * r;
    let gap = 10.37 * speed * dt;
    let state = match pair {
        Pair::Pp => {
            let mut s = State::at_rest(vec![
                Vec3::new(c - r - 0.5 * gap, c, c),
                Vec3::new(c + r + 0.5 * gap, c, c),
            ]);
            s.velocities = vec![
                Vec3::new(0.5 * speed, 0.0, 0.0),
                Vec3::new(-0.5 * speed, 0.0, 0.0),
            ];
            s
        }
        Pair::Pw => {
            let mut s = State::at_rest(vec![Vec3::new(c, c, r + gap)]);
            s.velocities = vec![Vec3::new(0.0, 0.0, -speed)];
            s
        }
    };
    let overlap = |e: &Engine| match pair {
        Pair::Pp => 2.0 * r - (e.state.positions[1] - e.state.positions[0]).norm(),
        Pair::Pw => r - e.state.positions[0].z,
    };
    let approach = |e: &Engine| match pair {
        Pair::Pp => e.state.velocities[0].x - e.state.velocities[1].x,
        Pair::Pw => -e.state.velocities[0].z,
    };
    let mut engine = Engine::new(&scene, state)?;
    let mut prev = overlap(&engine);
    let (mut start, mut end) = (None, None);
    let (mut first_step, mut last_step) = (0, 0);
    let mut max_overlap: f64 = 0.0;
    // Generous limit: the contact lasts ~1e-4 s even at 1 mm/s.
    let limit = ((gap / speed + 1e-2) / dt) as u64 + 1000;
    for _ in 0..limit {
        engine.step()?;
        let a = overlap(&engine);
        let t = engine.time();
        if prev <= 0.0 && a > 0.0 && start.is_none() {
            start = Some(t - dt * a / (a - prev));
            first_step = engine.state.step;
        }
        if prev > 0.0 && a <= 0.0 && start.is_some() {
            end = Some(t - dt * a / (a - prev));
            last_step = engine.state.step - 1;
            break;
        }
        max_overlap = max_overlap.max(a);
        prev = a;
    }
    let (start, end) = (start.unwrap_or(f64::NAN), end.unwrap_or(f64::NAN));
    Ok(Collision {
        pair,
        speed,
        e: -approach(&engine) / speed,
        contact_time: end - start,
        max_overlap,
        steps_in_contact: last_step.saturating_sub(first_step) + 1,
    })
}

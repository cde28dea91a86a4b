//! One head-on collision through the full engine (issue 2, item 10): the coefficient of
//! restitution and the contact duration, the first thing users ask of a contact law.
//!
//! Contact duration is the time during which the overlap α is positive, from the instant it
//! becomes positive to the instant it returns to zero, each located by linear interpolation
//! of α between steps. With the clamp on, the force reaches zero while α > 0 and the spheres
//! then separate force-free for γ_n/k_n (SPEC §3); that interval counts as contact.

use crate::dem::DemEngine;
use crate::dem::{State, StepError, Vec3};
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

/// The scene and initial state of one head-on collision at relative speed `speed` (m/s). The
/// initial gap is 10.37 steps of travel, so that contact starts at an arbitrary phase inside
/// a step. Shared with the LIGGGHTS decks so both codes start from the same state.
pub fn collision_setup(base: &Scene, pair: Pair, speed: f64, dt: f64) -> (Scene, State) {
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
    (scene, state)
}

/// Overlap and approach speed of a collision's bodies in a state.
pub fn overlap_and_approach(pair: Pair, radius: f64, x: &[Vec3], v: &[Vec3]) -> (f64, f64) {
    match pair {
        Pair::Pp => (2.0 * radius - (x[1] - x[0]).norm(), v[0].x - v[1].x),
        Pair::Pw => (radius - x[0].z, -v[0].z),
    }
}

/// Restitution and contact duration from a per-step record of (t, overlap) and the final
/// approach speed; the one post-processing used for pdamp and for the peers' dumps.
pub fn measure(pair: Pair, speed: f64, record: &[(f64, f64)], final_approach: f64) -> Collision {
    let (mut start, mut end) = (f64::NAN, f64::NAN);
    let (mut first, mut last) = (0usize, 0usize);
    let mut max_overlap: f64 = 0.0;
    for k in 1..record.len() {
        let ((t0, a0), (t1, a1)) = (record[k - 1], record[k]);
        if a0 <= 0.0 && a1 > 0.0 && start.is_nan() {
            start = t1 - (t1 - t0) * a1 / (a1 - a0);
            first = k;
        }
        if a0 > 0.0 && a1 <= 0.0 && !start.is_nan() && end.is_nan() {
            end = t1 - (t1 - t0) * a1 / (a1 - a0);
            last = k - 1;
        }
        if end.is_nan() {
            max_overlap = max_overlap.max(a1);
        }
    }
    Collision {
        pair,
        speed,
        e: -final_approach / speed,
        contact_time: end - start,
        max_overlap,
        // No contact, no steps; a contact that outlasts the record counts to its end.
        steps_in_contact: match (start.is_nan(), end.is_nan()) {
            (true, _) => 0,
            (false, true) => (record.len() - first) as u64,
            (false, false) => (last + 1 - first) as u64,
        },
    }
}

/// Steps enough for the approach, the contact (Hertz duration ×3) and some separation.
pub fn collision_steps(base: &Scene, pair: Pair, speed: f64, dt: f64) -> u64 {
    let b = crate::dem::stability::pair_bounds(base, pair == Pair::Pw, speed);
    ((10.37 * dt + 3.0 * b.contact_time_s) / dt) as u64 + 50
}

/// Run one head-on collision through the full engine.
pub fn collide(base: &Scene, pair: Pair, speed: f64, dt: f64) -> Result<Collision, StepError> {
    let (scene, state) = collision_setup(base, pair, speed, dt);
    let r = scene.particles.radius_m;
    let mut engine = crate::dem::select::build(&scene, state)?;
    let steps = collision_steps(base, pair, speed, dt);
    let mut record = Vec::with_capacity(steps as usize + 1);
    let at = |e: &dyn DemEngine| {
        let s = e.state();
        overlap_and_approach(pair, r, &s.positions, &s.velocities)
    };
    record.push((engine.time(), at(&*engine).0));
    for _ in 0..steps {
        engine.step()?;
        record.push((engine.time(), at(&*engine).0));
    }
    Ok(measure(pair, speed, &record, at(&*engine).1))
}

#[cfg(test)]
mod tests {
    //! `measure` on hand-made overlap records whose crossings, extremes and step counts are
    //! known exactly (the collision tests check e and the duration only, to a step).
    use super::*;

    fn record(alpha: &[f64]) -> Vec<(f64, f64)> {
        alpha
            .iter()
            .enumerate()
            .map(|(k, &a)| (k as f64, a))
            .collect()
    }

    /// Crossings between steps are interpolated; a second contact after the first ends moves
    /// neither its start, its end nor its largest overlap. The jumps across the crossings are
    /// 2, not 1, so that the interpolation's quotient by the jump is pinned.
    #[test]
    fn a_contact_is_its_first_crossings_interpolated_and_its_largest_overlap() {
        let alpha = [-1.0, -0.5, 1.5, 2.5, 1.0, -1.0, 2.0, 3.0, -1.0];
        let c = measure(Pair::Pp, 2.0, &record(&alpha), -1.6);
        assert_eq!(c.e, 0.8);
        // In at 2 − 1.5/2, out at 5 − 1/2.
        assert_eq!(c.contact_time, 4.5 - 1.25);
        assert_eq!(c.max_overlap, 2.5);
        // Positive at steps 2, 3 and 4.
        assert_eq!(c.steps_in_contact, 3);
        assert_eq!((c.pair, c.speed), (Pair::Pp, 2.0));
    }

    /// An overlap of exactly zero is not contact: the contact starts after it and ends at it.
    #[test]
    fn an_overlap_of_exactly_zero_is_not_contact() {
        let c = measure(
            Pair::Pw,
            1.0,
            &record(&[-1.0, 0.0, 1.0, 2.0, 0.0, -1.0]),
            -0.5,
        );
        // Starts at the zero (t = 1), ends at the zero (t = 4); positive at steps 2 and 3.
        assert_eq!(c.contact_time, 3.0);
        assert_eq!(c.steps_in_contact, 2);
        assert_eq!(c.max_overlap, 2.0);
        assert_eq!(c.e, 0.5);
    }

    /// The collision's box is 20 radii a side, the LIGGGHTS decks' region is written from it
    /// (`liggghts::cases`), and the bodies start in its middle plane y = 10 radii, more than 8
    /// radii from the walls in x: a box of another size runs the same collision, so only this
    /// pins it.
    #[test]
    fn the_collision_box_is_twenty_radii_a_side_with_the_bodies_at_its_centre() {
        let base = Scene::paper();
        let r = base.particles.radius_m;
        for pair in [Pair::Pp, Pair::Pw] {
            let (s, state) = collision_setup(&base, pair, 1.0, 1e-7);
            let e = &s.enclosure;
            assert_eq!((e.lx_m, e.ly_m, e.lz_m), (20.0 * r, 20.0 * r, 20.0 * r));
            assert_eq!((s.run.dt_s, s.run.output_interval_s), (1e-7, 1e-7));
            assert_eq!(s.physics.gravity_m_s2, 0.0);
            for x in &state.positions {
                assert_eq!((x.y, e.ly_m - x.y), (10.0 * r, 10.0 * r));
                assert!(x.x > 8.0 * r && e.lx_m - x.x > 8.0 * r, "{x:?}");
            }
        }
    }

    /// The run's length, which the LIGGGHTS decks copy (`liggghts::cases`), is its doc's
    /// budget: the approach's 10.37 steps, three Hertz durations of this pair (a grain on the
    /// floor has twice the reduced mass and radius, so a longer contact) and 50 steps.
    #[test]
    fn a_collision_runs_its_approach_three_contact_times_of_its_pair_and_fifty_steps() {
        let base = Scene::paper();
        let (v, dt) = (1.0, 1e-7);
        for (pair, wall) in [(Pair::Pp, false), (Pair::Pw, true)] {
            let t_c = crate::dem::stability::pair_bounds(&base, wall, v).contact_time_s;
            let budget = ((10.37 * dt + 3.0 * t_c) / dt).floor() as u64 + 50;
            assert_eq!(collision_steps(&base, pair, v, dt), budget, "{pair:?}");
        }
        assert!(
            collision_steps(&base, Pair::Pw, v, dt) > collision_steps(&base, Pair::Pp, v, dt) + 50
        );
    }

    /// A record that never touches has no contact: no duration, no steps, no overlap (it
    /// reported one step in contact before). One that ends in contact has no duration and
    /// counts its steps to the end.
    #[test]
    fn a_record_without_contact_has_none_and_an_unended_one_no_duration() {
        let c = measure(Pair::Pp, 1.0, &record(&[-3.0, -2.0, -1.0]), 1.0);
        assert!(c.contact_time.is_nan());
        assert_eq!((c.steps_in_contact, c.max_overlap, c.e), (0, 0.0, -1.0));
        let c = measure(Pair::Pp, 1.0, &record(&[-1.0, 1.0, 2.0, 0.5]), 1.0);
        assert!(c.contact_time.is_nan());
        assert_eq!((c.steps_in_contact, c.max_overlap), (3, 2.0));
    }
}

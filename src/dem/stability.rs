//! Stability bounds of the explicit step for this contact law, and the reference times
//! (SPEC §3). `pdamp info` prints them; `pdamp run` refuses a δt above the bound.

use crate::dem::contact::hertz_stiffness;
use crate::scene::{DampingVelocity, Motion, Scene};
use serde::Serialize;

/// The allowed δt is this fraction of the smallest bound.
pub const SAFETY_FACTOR: f64 = 0.5;

/// Bounds for one pair type at the largest expected impact speed.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PairBounds {
    /// Reduced mass m*, kg.
    pub reduced_mass_kg: f64,
    /// Hertz stiffness, N m^-3/2.
    pub k_n: f64,
    /// Largest overlap (5 m* v² / (4 k_n))^{2/5}, m.
    pub max_overlap_m: f64,
    /// 2/ω with ω² = 1.5 k_n √α_max / m*, s.
    pub hertz_dt_s: f64,
    /// γ_n √α_max / m*, 1/s.
    pub normal_damping_rate_per_s: f64,
    /// Explicit bound of that damping rate: 2/rate with half-step velocities, 1/rate predicted.
    pub normal_damping_dt_s: f64,
    /// 2 m_t / (γ_s √α_max) (half-step), half that with predicted velocities; m_t = m/7 pp,
    /// 2m/7 pw, s.
    pub tangential_dt_s: f64,
    /// Elastic Hertz contact duration 2.868 (m*²/(R* E*² v))^{1/5} at v_max, s.
    pub contact_time_s: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct StabilityReport {
    /// Largest expected impact speed, m/s, and how it was estimated.
    pub impact_speed_m_s: f64,
    pub impact_speed_reason: String,
    pub pp: PairBounds,
    pub pw: PairBounds,
    /// The smallest bound, s.
    pub bound_dt_s: f64,
    /// Which limit sets it.
    pub limited_by: String,
    /// The largest δt `pdamp run` accepts without `--force`: SAFETY_FACTOR × bound, s.
    pub allowed_dt_s: f64,
    /// Rayleigh time π R √(ρ/G) / (0.1631 ν + 0.8766), s.
    pub rayleigh_time_s: f64,
}

/// Elastic Hertz contact duration for reduced mass, radius and modulus at speed v.
pub fn hertz_contact_time(m_star: f64, r_star: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2)
}

/// Largest expected impact speed: two grains or a grain and a wall approaching each at the
/// box's peak speed, plus a fall through the whole box height: 2 ω X + √(2 g L_z), with X the
/// empty system's steady amplitude (coupled; its resonance peak is the worst case) or A
/// (prescribed). A pessimistic estimate; the bounds scale only as v^{-1/5}.
pub fn impact_speed(scene: &Scene) -> (f64, String) {
    let fall = (2.0 * scene.physics.gravity_m_s2 * scene.enclosure.lz_m).sqrt();
    let w = scene.omega();
    let (box_speed, why) = match scene.primary.motion {
        Motion::Coupled => (
            w * scene.primary_system().empty_amplitude(),
            "2 ω X_empty + √(2 g L_z)",
        ),
        Motion::Prescribed => (
            w * scene.primary.prescribed_amplitude_m.abs(),
            "2 ω A + √(2 g L_z)",
        ),
        Motion::Fixed => (0.0, "√(2 g L_z) + 0.1 m/s (filling speeds)"),
    };
    let extra = if scene.primary.motion == Motion::Fixed {
        0.1
    } else {
        0.0
    };
    ((2.0 * box_speed + fall + extra).max(1e-3), why.to_string())
}

pub fn pair_bounds(scene: &Scene, wall: bool, v: f64) -> PairBounds {
    let p = &scene.particles;
    let m = scene.particle_mass();
    let (m_star, r_star, m_t) = if wall {
        (m, p.radius_m, 2.0 * m / 7.0)
    } else {
        (0.5 * m, 0.5 * p.radius_m, m / 7.0)
    };
    let k_n = hertz_stiffness(p.youngs_modulus_pa, p.poisson_ratio, r_star);
    let e_star = crate::dem::contact::effective_modulus(p.youngs_modulus_pa, p.poisson_ratio);
    let alpha = (5.0 * m_star * v * v / (4.0 * k_n)).powf(0.4);
    let omega = (1.5 * k_n * alpha.sqrt() / m_star).sqrt();
    let rate = scene.contact.normal_damping * alpha.sqrt() / m_star;
    let predicted = scene.contact.damping_velocity == DampingVelocity::Predicted;
    let velocity_factor = if predicted { 0.5 } else { 1.0 };
    let gamma_s = if scene.physics.friction {
        scene.contact.shear_damping
    } else {
        0.0
    };
    let tangential = if gamma_s > 0.0 {
        velocity_factor * 2.0 * m_t / (gamma_s * alpha.sqrt())
    } else {
        f64::INFINITY
    };
    let normal = if rate > 0.0 {
        velocity_factor * 2.0 / rate
    } else {
        f64::INFINITY
    };
    PairBounds {
        reduced_mass_kg: m_star,
        k_n,
        max_overlap_m: alpha,
        hertz_dt_s: 2.0 / omega,
        normal_damping_rate_per_s: rate,
        normal_damping_dt_s: normal,
        tangential_dt_s: tangential,
        contact_time_s: hertz_contact_time(m_star, r_star, e_star, v),
    }
}

pub fn report(scene: &Scene) -> StabilityReport {
    let (v, why) = impact_speed(scene);
    let pp = pair_bounds(scene, false, v);
    let pw = pair_bounds(scene, true, v);
    let candidates = [
        (pp.hertz_dt_s, "Hertz stiffness, particle–particle"),
        (pp.normal_damping_dt_s, "normal damping, particle–particle"),
        (pp.tangential_dt_s, "tangential damping, particle–particle"),
        (pw.hertz_dt_s, "Hertz stiffness, particle–wall"),
        (pw.normal_damping_dt_s, "normal damping, particle–wall"),
        (pw.tangential_dt_s, "tangential damping, particle–wall"),
    ];
    let (bound, by) = candidates
        .iter()
        .fold((f64::INFINITY, ""), |acc, &(dt, name)| {
            if dt < acc.0 {
                (dt, name)
            } else {
                acc
            }
        });
    let p = &scene.particles;
    let shear_modulus = p.youngs_modulus_pa / (2.0 * (1.0 + p.poisson_ratio));
    let rayleigh = std::f64::consts::PI * p.radius_m * (p.density_kg_m3 / shear_modulus).sqrt()
        / (0.1631 * p.poisson_ratio + 0.8766);
    StabilityReport {
        impact_speed_m_s: v,
        impact_speed_reason: why,
        pp,
        pw,
        bound_dt_s: bound,
        limited_by: by.to_string(),
        allowed_dt_s: SAFETY_FACTOR * bound,
        rayleigh_time_s: rayleigh,
    }
}

/// Refuse a time step above the allowed one, naming the key (issue 2, item 3).
pub fn check_time_step(scene: &Scene) -> Result<StabilityReport, crate::scene::SceneError> {
    let r = report(scene);
    if scene.run.dt_s > r.allowed_dt_s {
        return Err(crate::scene::SceneError::Invalid {
            key: "run.dt_s",
            value: format!("{:e}", scene.run.dt_s),
            allowed: format!(
                "must be at most {:e} s ({SAFETY_FACTOR} × the stability bound {:e} s set by {} at the largest expected impact speed {:.2} m/s; see `pdamp info`); pass --force to run anyway",
                r.allowed_dt_s, r.bound_dt_s, r.limited_by, r.impact_speed_m_s
            ),
        });
    }
    Ok(r)
}

/// Time steps a forcing period must span: coarser, the base motion itself is sampled too
/// coarsely for the step to follow it (issue 37; the paper's 30 Hz spans 3.8e5 steps).
pub const MIN_STEPS_PER_PERIOD: f64 = 100.0;
/// Output samples a forcing period must span: coarser, the record aliases the motion (the
/// analysis resamples 40 a period from them; the paper scene at 30 Hz spans 133).
pub const MIN_OUTPUTS_PER_PERIOD: f64 = 8.0;

/// Refuse a run whose numbers would mean nothing, naming the key and the bound (issue 37,
/// item 3): a forcing period shorter than [`MIN_STEPS_PER_PERIOD`] steps or
/// [`MIN_OUTPUTS_PER_PERIOD`] output intervals (a stray exponent, or rad/s typed for Hz), or an
/// excitation whose expected impacts ([`impact_speed`]) would press grains into each other or
/// a wall by more than `run.max_overlap_fraction` of their radius — the overlap at which the
/// run stops itself, here predicted before it starts (a base amplitude that throws the bed
/// through the lid). `--force` runs anyway, as for the time step.
pub fn check_forcing(scene: &Scene) -> Result<(), crate::scene::SceneError> {
    let invalid = |key: &'static str, value: f64, allowed: String| {
        Err(crate::scene::SceneError::Invalid {
            key,
            value: format!("{value:e}"),
            allowed,
        })
    };
    let f = scene.excitation.frequency_hz;
    let r = &scene.run;
    let period = 1.0 / f;
    if period < MIN_STEPS_PER_PERIOD * r.dt_s {
        return invalid(
            "excitation.frequency_hz",
            f,
            format!(
                "a forcing period of {period:e} s spans {:.1} time steps of {:e} s, fewer than \
                 {MIN_STEPS_PER_PERIOD}: at most {:.4e} Hz (--freq is in Hz, not rad/s); pass \
                 --force to run anyway",
                period / r.dt_s,
                r.dt_s,
                1.0 / (MIN_STEPS_PER_PERIOD * r.dt_s)
            ),
        );
    }
    if period < MIN_OUTPUTS_PER_PERIOD * r.output_interval_s {
        return invalid(
            "excitation.frequency_hz",
            f,
            format!(
                "a forcing period of {period:e} s spans {:.1} output intervals \
                 (run.output_interval_s = {:e} s), fewer than {MIN_OUTPUTS_PER_PERIOD}: the \
                 record would alias the motion; at most {:.4e} Hz at this interval; pass --force \
                 to run anyway",
                period / r.output_interval_s,
                r.output_interval_s,
                1.0 / (MIN_OUTPUTS_PER_PERIOD * r.output_interval_s)
            ),
        );
    }
    let (v, why) = impact_speed(scene);
    let radius = scene.particles.radius_m;
    for (wall, name) in [(false, "grain–grain"), (true, "grain–wall")] {
        let overlap = pair_bounds(scene, wall, v).max_overlap_m;
        if overlap > r.max_overlap_fraction * radius {
            return invalid(
                "excitation.amplitude_m",
                scene.excitation.amplitude_m,
                format!(
                    "at {f} Hz the expected impact speed {v:.3} m/s ({why}) presses a \
                     {name} contact {:.3} of the radius deep, beyond run.max_overlap_fraction \
                     = {} at which the run stops itself; pass --force to run anyway",
                    overlap / radius,
                    r.max_overlap_fraction
                ),
            );
        }
    }
    Ok(())
}

/// Refuse a run shorter than one time step: it would write nothing (issue 37, item 3; not
/// overridable).
pub fn check_duration(scene: &Scene) -> Result<(), crate::scene::SceneError> {
    if scene.run.duration_s < scene.run.dt_s {
        return Err(crate::scene::SceneError::Invalid {
            key: "run.duration_s",
            value: format!("{:e}", scene.run.duration_s),
            allowed: format!(
                "is shorter than one time step (run.dt_s = {:e} s): the run would take no step \
                 (--duration)",
                scene.run.dt_s
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The bounds are the formulas their docs (and SPEC §3) state, checked as the physical
    //! identities they come from, and the paper scene's numbers are SPEC §3's: the Rayleigh
    //! time 3.25e-6 s, the bound at 3 m/s set by a pp contact's tangential damping at about
    //! 6e-6 s with half-step velocities and half that with predicted ones, and a Hertz contact
    //! of about 19 µs pp at 1 m/s.
    use super::*;
    use crate::scene::Scene;
    use approx::assert_relative_eq;

    #[test]
    fn each_bound_is_the_identity_its_doc_states() {
        let mut half_step = Scene::paper();
        half_step.contact.damping_velocity = DampingVelocity::HalfStep;
        // 2/rate with half-step velocities, 1/rate with predicted ones (the paper scene's).
        for (s, steps) in [(half_step, 2.0), (Scene::paper(), 1.0)] {
            let m = s.particle_mass();
            for (wall, m_star, m_t) in [(false, 0.5 * m, m / 7.0), (true, m, 2.0 * m / 7.0)] {
                let v = 2.5;
                let b = pair_bounds(&s, wall, v);
                let root = b.max_overlap_m.sqrt();
                assert_relative_eq!(b.reduced_mass_kg, m_star);
                // The largest overlap stores the approach's kinetic energy: (2/5) k_n α^{5/2}.
                assert_relative_eq!(
                    0.4 * b.k_n * b.max_overlap_m.powf(2.5),
                    0.5 * m_star * v * v,
                    max_relative = 1e-12
                );
                // 2/ω, ω² = 1.5 k_n √α / m*.
                let omega2 = 1.5 * b.k_n * root / m_star;
                assert_relative_eq!(
                    b.hertz_dt_s * b.hertz_dt_s * omega2,
                    4.0,
                    max_relative = 1e-12
                );
                let rate = s.contact.normal_damping * root / m_star;
                assert_relative_eq!(b.normal_damping_rate_per_s, rate, max_relative = 1e-12);
                assert_relative_eq!(b.normal_damping_dt_s * rate, steps, max_relative = 1e-12);
                assert_relative_eq!(
                    b.tangential_dt_s * s.contact.shear_damping * root,
                    steps * m_t,
                    max_relative = 1e-12
                );
            }
        }
    }

    #[test]
    fn the_paper_scene_has_spec_s_reference_times() {
        let mut s = Scene::paper();
        s.contact.damping_velocity = DampingVelocity::HalfStep;
        let r = report(&s);
        assert_relative_eq!(r.rayleigh_time_s, 3.25e-6, max_relative = 0.005);
        let pp = pair_bounds(&s, false, 3.0);
        assert_relative_eq!(pp.tangential_dt_s, 6e-6, max_relative = 0.05);
        assert!(pp.tangential_dt_s < pp.hertz_dt_s && pp.tangential_dt_s < pp.normal_damping_dt_s);
        assert_relative_eq!(
            pair_bounds(&s, false, 1.0).contact_time_s,
            19e-6,
            max_relative = 0.05
        );
        // A Hertz contact lasts as v^{-1/5}: 32 times faster, half as long, for both pairs.
        for wall in [false, true] {
            let slow = pair_bounds(&s, wall, 1.0).contact_time_s;
            let fast = pair_bounds(&s, wall, 32.0).contact_time_s;
            assert_relative_eq!(slow / fast, 2.0, max_relative = 1e-12);
        }
        // The report's bound is the smallest of the six, named, and the allowed step half it.
        let all = [r.pp, r.pw].map(|b| [b.hertz_dt_s, b.normal_damping_dt_s, b.tangential_dt_s]);
        let least = all.iter().flatten().fold(f64::INFINITY, |a, &b| a.min(b));
        assert_eq!(r.bound_dt_s, least);
        assert_eq!(r.limited_by, "tangential damping, particle–particle");
        assert_eq!(r.allowed_dt_s, SAFETY_FACTOR * least);
        // Predicted velocities halve the damping bounds.
        s.contact.damping_velocity = DampingVelocity::Predicted;
        let predicted = pair_bounds(&s, false, 3.0);
        assert_eq!(predicted.tangential_dt_s, 0.5 * pp.tangential_dt_s);
        assert_eq!(predicted.normal_damping_dt_s, 0.5 * pp.normal_damping_dt_s);
        // No friction, no tangential bound.
        s.physics.friction = false;
        assert_eq!(pair_bounds(&s, false, 3.0).tangential_dt_s, f64::INFINITY);
    }

    /// The key a refusal names, or None for a run let through.
    fn refused(r: Result<(), crate::scene::SceneError>) -> Option<&'static str> {
        match r {
            Ok(()) => None,
            Err(crate::scene::SceneError::Invalid { key, .. }) => Some(key),
            Err(e) => panic!("not a refusal by key: {e}"),
        }
    }

    /// Each refusal of `check_forcing` and `check_duration` starts just past its bound: a
    /// forcing period of exactly [`MIN_STEPS_PER_PERIOD`] steps or [`MIN_OUTPUTS_PER_PERIOD`]
    /// output intervals runs, one a step or an interval shorter does not; an impact pressing
    /// a contact exactly `max_overlap_fraction` of the radius deep runs, deeper does not; a
    /// time step of exactly the allowed one runs; a duration of one step runs. Powers of two make the bounds exact in floating point.
    #[test]
    fn each_refusal_starts_just_past_its_bound_and_names_its_key() {
        let mut s = Scene::paper();
        s.excitation.frequency_hz = 1024.0;
        let period = 1.0 / 1024.0;
        s.run.max_overlap_fraction = 1.0;
        s.run.dt_s = period / MIN_STEPS_PER_PERIOD;
        s.run.output_interval_s = s.run.dt_s;
        assert_eq!(refused(check_forcing(&s)), None);
        s.run.dt_s *= 1.0 + 1e-12;
        assert_eq!(refused(check_forcing(&s)), Some("excitation.frequency_hz"));
        s.run.dt_s = period / 1024.0;
        s.run.output_interval_s = period / MIN_OUTPUTS_PER_PERIOD;
        assert_eq!(refused(check_forcing(&s)), None);
        s.run.output_interval_s *= 1.0 + 1e-12;
        assert_eq!(refused(check_forcing(&s)), Some("excitation.frequency_hz"));

        let mut s = Scene::paper();
        assert_eq!(refused(check_forcing(&s)), None, "the paper scene runs");
        let v = impact_speed(&s).0;
        let radius = s.particles.radius_m;
        let deepest = [false, true]
            .map(|wall| pair_bounds(&s, wall, v).max_overlap_m)
            .into_iter()
            .fold(0.0, f64::max);
        // The fraction whose product with the radius is the deepest overlap to the bit.
        let mut fraction = deepest / radius;
        for _ in 0..8 {
            if fraction * radius < deepest {
                fraction = f64::from_bits(fraction.to_bits() + 1);
            } else if fraction * radius > deepest {
                fraction = f64::from_bits(fraction.to_bits() - 1);
            }
        }
        assert_eq!(
            fraction * radius,
            deepest,
            "no fraction meets the overlap exactly"
        );
        s.run.max_overlap_fraction = fraction;
        assert_eq!(refused(check_forcing(&s)), None);
        s.run.max_overlap_fraction = fraction * (1.0 - 1e-12);
        assert_eq!(refused(check_forcing(&s)), Some("excitation.amplitude_m"));

        let allowed = report(&s).allowed_dt_s;
        s.run.dt_s = allowed;
        assert!(
            check_time_step(&s).is_ok(),
            "a step at the allowed one runs"
        );
        s.run.dt_s = allowed * (1.0 + 1e-12);
        assert_eq!(refused(check_time_step(&s).map(|_| ())), Some("run.dt_s"));

        s.run.duration_s = s.run.dt_s;
        assert_eq!(refused(check_duration(&s)), None);
        s.run.duration_s = 0.5 * s.run.dt_s;
        assert_eq!(refused(check_duration(&s)), Some("run.duration_s"));
    }

    #[test]
    fn the_impact_speed_is_twice_the_box_speed_plus_a_fall_through_the_box() {
        let mut s = Scene::paper();
        let fall = (2.0 * s.physics.gravity_m_s2 * s.enclosure.lz_m).sqrt();
        let x = s.primary_system().empty_amplitude();
        assert_relative_eq!(
            impact_speed(&s).0,
            2.0 * s.omega() * x + fall,
            max_relative = 1e-12
        );
        s.primary.motion = Motion::Prescribed;
        s.primary.prescribed_amplitude_m = -0.002;
        assert_relative_eq!(
            impact_speed(&s).0,
            2.0 * s.omega() * 0.002 + fall,
            max_relative = 1e-12
        );
        s.primary.motion = Motion::Fixed;
        assert_relative_eq!(impact_speed(&s).0, fall + 0.1, max_relative = 1e-12);
        s.physics.gravity_m_s2 = 0.0;
        s.primary.motion = Motion::Prescribed;
        s.primary.prescribed_amplitude_m = 0.0;
        assert_eq!(impact_speed(&s).0, 1e-3, "the floor of the estimate");
    }
}

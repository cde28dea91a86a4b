//! `--model auto` (issue 17, item 1): per frequency the cheapest model that is exact. The
//! lumped model (eq. 4 with M + N m) is exact while the bed never leaves the floor: the grains
//! then move with the box as one mass. That is decided from the physics and then proved:
//!
//! 1. **Screen.** The lumped steady state's peak downward box acceleration ω² X_lumped must
//!    stay below [`MARGIN`] g. The bed can only leave the floor when the box accelerates
//!    downwards faster than g; in the committed 4-s sweep (`reference/paper/sweep-4s.json`) the
//!    last frequency without floor impacts is 6.5 Hz at 0.959 g and the first with one impact
//!    per period 7 Hz at 1.159 g, so the onset lies between, around g as the physics says. A
//!    margin of 5 % keeps every lumped choice below every measured onset.
//! 2. **Proof.** A DEM run of [`PROOF_PERIODS`] forcing periods from the lumped steady state
//!    (the sweep's own start, `prepare::lumped_start`) in which, at every step, grains touch
//!    the floor and their force on the box presses down (the floor force never vanishes), and
//!    whose X (half peak-to-peak of z over its second half) agrees with X_lumped within
//!    [`PROOF_X_TOLERANCE`]. If either fails, the frequency runs the DEM.

use crate::analysis::record::Row;
use crate::dem::prepare::lumped_start;
use crate::dem::State;
use crate::models::{lumped_acceleration_over_g, lumped_amplitude, Model};
use crate::scene::Scene;
use crate::study::error::Error;
use std::sync::atomic::{AtomicBool, Ordering};

/// The lumped model is tried only below this fraction of g (module doc).
pub const MARGIN: f64 = 0.95;
/// Forcing periods of the proof run.
pub const PROOF_PERIODS: f64 = 10.0;
/// Largest |X_DEM / X_lumped − 1| of the proof run.
pub const PROOF_X_TOLERANCE: f64 = 1e-3;

/// The model chosen for one frequency and why, in words for `sweep.csv`'s `model_reason`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelChoice {
    /// [`Model::Lumped`] or [`Model::Dem`].
    pub model: Model,
    pub reason: String,
    /// X_lumped, m.
    pub x_lumped_m: f64,
    /// The proof run's particle-steps (0 when the screen sent the frequency to the DEM).
    pub proof_particle_steps: u64,
}

/// Choose the model for `scene` (at its frequency) whose settled bed is `bed`.
pub fn choose(scene: &Scene, bed: &State, interrupt: &AtomicBool) -> Result<ModelChoice, Error> {
    let omega = scene.omega();
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let primary = scene.primary_system();
    let x_lumped = lumped_amplitude(&primary, grains, omega);
    let a_g = lumped_acceleration_over_g(&primary, grains, omega, scene.physics.gravity_m_s2);
    let dem = |reason: String, steps: u64| ModelChoice {
        model: Model::Dem,
        reason,
        x_lumped_m: x_lumped,
        proof_particle_steps: steps,
    };
    if !(a_g < MARGIN) {
        return Ok(dem(
            format!("lumped box acceleration {a_g:.3} g ≥ {MARGIN} g: the bed can leave the floor"),
            0,
        ));
    }
    let dt = scene.run.dt_s;
    let steps = (PROOF_PERIODS / scene.excitation.frequency_hz / dt).ceil() as u64;
    let mut engine = crate::dem::select::build(scene, lumped_start(scene, bed))?;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 1..=steps {
        if k % 100_000 == 0 && interrupt.load(Ordering::SeqCst) {
            return Err(Error::Interrupted(
                "interrupted in the proof run of --model auto".into(),
            ));
        }
        engine.step()?;
        let floor = engine.contacts().floor;
        let pressing = engine.particle_force_on_box() < 0.0;
        if floor == 0 || !pressing {
            let t = engine.time();
            return Ok(dem(
                format!(
                    "lumped box acceleration {a_g:.3} g, but in the proof run the floor force vanished at t = {t:.4} s ({floor} floor contacts)"
                ),
                k * scene.particles.count as u64,
            ));
        }
        if k > steps / 2 {
            let z = engine.box_motion().0;
            (lo, hi) = (lo.min(z), hi.max(z));
        }
    }
    let particle_steps = steps * scene.particles.count as u64;
    let x_dem = 0.5 * (hi - lo);
    let off = (x_dem / x_lumped - 1.0).abs();
    if !(off <= PROOF_X_TOLERANCE) {
        return Ok(dem(
            format!(
                "lumped box acceleration {a_g:.3} g, but the proof run's X differs from X_lumped by {off:.1e} > {PROOF_X_TOLERANCE:e}"
            ),
            particle_steps,
        ));
    }
    Ok(ModelChoice {
        model: Model::Lumped,
        reason: format!(
            "bed at rest on the floor: lumped box acceleration {a_g:.3} g < {MARGIN} g; proof: {PROOF_PERIODS} periods of DEM with floor contact at every step, X within {off:.1e} of X_lumped"
        ),
        x_lumped_m: x_lumped,
        proof_particle_steps: particle_steps,
    })
}

/// The lumped model's motion as a run's output samples, for its compact record (the figures
/// of a lumped frequency, issue 16): the bed as it rests at t = 0 (`lumped_start`, the proof
/// run's start) carried rigidly by the box, every grain moving with the lumped steady state
/// z(t) of eq. 4 with M + N m. So z_com, z_low and z_high keep their offsets from the floor,
/// v_com is ż, the grains' force on the box is −N m (g + z̈) with z̈ = −ω² z, the contacts
/// stay those of the resting bed and the grains dissipate nothing. Sampled at the steps a DEM
/// run of the scene samples at ([`crate::study::run::sample_steps`]).
pub fn lumped_rows(scene: &Scene, bed: &State) -> Result<impl Iterator<Item = Row>, Error> {
    let engine = crate::dem::select::build(scene, lumped_start(scene, bed))?;
    let rest = engine.sample(&engine.energies());
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let mut lumped = scene.primary_system();
    lumped.mass_kg += grains;
    let (omega, g, dt) = (scene.omega(), scene.physics.gravity_m_s2, scene.run.dt_s);
    let z0 = lumped.steady_state(0.0).0;
    Ok(crate::study::run::sample_steps(scene).map(move |k| {
        let t = k as f64 * dt;
        let (z, v) = lumped.steady_state(t);
        let d = z - z0;
        Row {
            t,
            z: rest.z + d,
            z_com: rest.z_com + d,
            v_com: v,
            z_low: rest.z_low + d,
            z_high: rest.z_high + d,
            f_part: -grains * (g - omega * omega * z),
            floor_contacts: rest.floor_contacts as f64,
            ceiling_contacts: rest.ceiling_contacts as f64,
            grain_dissipated_j: 0.0,
        }
    }))
}

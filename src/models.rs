//! The damper model hierarchy below the DEM (issue 7, item 5): models that cost less and
//! know less, to be checked against `dem` for where they are good enough.
//!
//! - `lumped`: the grains as a mass bolted to the box: eq. 4 with M + N m. Exact while the
//!   bed rides on the floor (box acceleration below g).
//! - `impact`: the bed as one rigid body of mass N m in the gap Lz − h_bed, the classical
//!   single-mass impact damper. It flies under gravity, hits floor and ceiling with the
//!   restitution e(v) of the scene's sphere–wall contact at the impact speed (from the DEM
//!   engine, `dem::collide`), momentum conserved, and rides on the floor while pressed to it.
//!
//! No I/O here; `pdamp models` runs them against a sweep.
//!
//! ```
//! // The lumped model: the grains' mass bolted to the box lowers the resonance (eq. 4, M + N m).
//! use pdamp::models::lumped_amplitude;
//! let scene = pdamp::scene::Scene::paper();
//! let grains = scene.particles.count as f64 * scene.particle_mass();
//! let omega = 2.0 * std::f64::consts::PI * 5.0;
//! let x = lumped_amplitude(&scene.primary_system(), grains, omega);
//! assert!(x > scene.excitation.amplitude_m); // below resonance the box moves more than the base
//! ```

use crate::sdof::PrimarySystem;

/// X of the lumped model at ω, m.
/// Peak downward box acceleration of the lumped steady state over g: ω² X_lumped / g. The
/// bed rests on the floor while it is below 1 (the floor then pushes up at every instant).
pub fn lumped_acceleration_over_g(
    primary: &PrimarySystem,
    grain_mass_kg: f64,
    omega: f64,
    gravity_m_s2: f64,
) -> f64 {
    omega * omega * lumped_amplitude(primary, grain_mass_kg, omega) / gravity_m_s2
}

/// Phase φ of the lumped steady state z = X cos(ωt + φ) against u = U cos ωt, rad:
/// arg((K + iωC) / (K − (M + m)ω² + iωC)).
pub fn lumped_phase(primary: &PrimarySystem, grain_mass_kg: f64, omega: f64) -> f64 {
    let (k, cw) = (primary.stiffness_n_m, primary.damping_n_s_m * omega);
    let d = k - (primary.mass_kg + grain_mass_kg) * omega * omega;
    cw.atan2(k) - cw.atan2(d)
}

pub fn lumped_amplitude(primary: &PrimarySystem, grain_mass_kg: f64, omega: f64) -> f64 {
    PrimarySystem::amplitude(
        primary.stiffness_n_m,
        primary.damping_n_s_m,
        primary.mass_kg + grain_mass_kg,
        primary.base_amplitude_m,
        omega,
    )
}

/// Restitution against impact speed, interpolated in log v from a table.
#[derive(Clone, Debug)]
pub struct Restitution {
    /// (speed m/s, e), speeds increasing.
    pub table: Vec<(f64, f64)>,
}

impl Restitution {
    pub fn at(&self, v: f64) -> f64 {
        let t = &self.table;
        if v <= t[0].0 {
            return t[0].1;
        }
        if v >= t[t.len() - 1].0 {
            return t[t.len() - 1].1;
        }
        let k = t.partition_point(|p| p.0 <= v);
        let (a, b) = (t[k - 1], t[k]);
        let s = (v.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
        a.1 + s * (b.1 - a.1)
    }
}

/// The single-mass impact damper.
#[derive(Clone, Debug)]
pub struct ImpactDamper {
    pub primary: PrimarySystem,
    /// Bed mass N m, kg.
    pub bed_mass_kg: f64,
    /// Free travel of the bed between floor and ceiling, Lz − h_bed, m.
    pub gap_m: f64,
    pub gravity_m_s2: f64,
    pub restitution: Restitution,
}

/// The impact damper's record, sampled every `sample_dt`.
#[derive(Clone, Debug, Default)]
pub struct ImpactRecord {
    pub t: Vec<f64>,
    /// Box z (from the static equilibrium with the bed resting), m.
    pub z: Vec<f64>,
    /// Bed bottom relative to the floor, m.
    pub y_rel: Vec<f64>,
    /// Energy lost in impacts since t = 0, J.
    pub dissipated_j: Vec<f64>,
    pub floor_impacts: u64,
    pub ceiling_impacts: u64,
}

/// Relative speeds below this after an impact with the floor: the bed rides on it.
const STICK_SPEED_M_S: f64 = 1e-4;

impl ImpactDamper {
    /// Integrate for `duration_s` with step `h` (RK4 for the box, exact parabolas for the
    /// bed), starting on the lumped steady state with the bed on the floor. Impacts are
    /// applied at the step where the bed crosses a wall (timing error ≤ h).
    pub fn run(&self, duration_s: f64, h: f64, sample_dt: f64) -> ImpactRecord {
        let p = &self.primary;
        let (m, g) = (self.bed_mass_kg, self.gravity_m_s2);
        let mut lumped = *p;
        lumped.mass_kg += m;
        let (mut z, mut zd) = lumped.steady_state(0.0);
        // Bed bottom relative to the floor, and its velocity relative to the box.
        let (mut y, mut yd) = (0.0, 0.0);
        let mut stuck = true;
        let mut rec = ImpactRecord::default();
        let mut dissipated = 0.0;
        let steps = (duration_s / h).round() as u64;
        let every = ((sample_dt / h).round() as u64).max(1);
        let mu = p.mass_kg * m / (p.mass_kg + m);
        for k in 0..=steps {
            let t = k as f64 * h;
            if k % every == 0 {
                rec.t.push(t);
                rec.z.push(z);
                rec.y_rel.push(y);
                rec.dissipated_j.push(dissipated);
            }
            if k == steps {
                break;
            }
            // Box: RK4. z is measured from the static equilibrium with the bed resting, so
            // riding, (M + m) z'' = F; in flight the spring's share of the bed's weight
            // pushes the box up: M z'' = F + m g.
            let riding = stuck;
            let acc = |t: f64, z: f64, zd: f64| {
                let f = p.spring_damper_force(z, zd, t);
                if riding {
                    f / (p.mass_kg + m)
                } else {
                    (f + m * g) / p.mass_kg
                }
            };
            let (k1z, k1v) = (zd, acc(t, z, zd));
            let (k2z, k2v) = (
                zd + 0.5 * h * k1v,
                acc(t + 0.5 * h, z + 0.5 * h * k1z, zd + 0.5 * h * k1v),
            );
            let (k3z, k3v) = (
                zd + 0.5 * h * k2v,
                acc(t + 0.5 * h, z + 0.5 * h * k2z, zd + 0.5 * h * k2v),
            );
            let (k4z, k4v) = (zd + h * k3v, acc(t + h, z + h * k3z, zd + h * k3v));
            let z_new = z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
            let zd_new = zd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            if stuck {
                // Riding: the floor pushes with m(g + z''); it lets go when z'' < −g.
                let a = (zd_new - zd) / h;
                z = z_new;
                zd = zd_new;
                if a < -g {
                    stuck = false;
                    yd = 0.0;
                }
                continue;
            }
            // Bed in flight (lab frame): its absolute velocity is zd + yd.
            let v_abs = zd + yd;
            let y_abs = z + y;
            let y_abs_new = y_abs + v_abs * h - 0.5 * g * h * h;
            let v_abs_new = v_abs - g * h;
            z = z_new;
            zd = zd_new;
            y = y_abs_new - z;
            yd = v_abs_new - zd;
            let hit_floor = y <= 0.0 && yd < 0.0;
            let hit_ceiling = y >= self.gap_m && yd > 0.0;
            if hit_floor || hit_ceiling {
                let vr = yd;
                let e = self.restitution.at(vr.abs());
                dissipated += 0.5 * mu * vr * vr * (1.0 - e * e);
                let momentum = p.mass_kg * zd + m * (zd + yd);
                let vr_after = -e * vr;
                let bed_abs = (momentum + p.mass_kg * vr_after) / (p.mass_kg + m);
                zd = (momentum - m * vr_after) / (p.mass_kg + m);
                yd = bed_abs - zd;
                y = y.clamp(0.0, self.gap_m);
                if hit_floor {
                    rec.floor_impacts += 1;
                    if yd.abs() < STICK_SPEED_M_S {
                        stuck = true;
                        y = 0.0;
                        yd = 0.0;
                    }
                } else {
                    rec.ceiling_impacts += 1;
                }
            }
        }
        rec
    }
}

/// Which model of the damper a run or a sweep uses (issue 7, item 5): no more than a scene
/// needs.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The grains as a mass on the box: eq. 4 with M + N m.
    Lumped,
    /// The bed as one inelastic body in the gap ([`ImpactDamper`]).
    Impact,
    /// The full DEM.
    #[default]
    Dem,
    /// Per frequency, the lumped model where it is exact (the bed never leaves the floor,
    /// proved by a short DEM run: `study::auto`), the DEM elsewhere.
    Auto,
}

impl Model {
    pub fn name(&self) -> &'static str {
        match self {
            Model::Lumped => "lumped",
            Model::Impact => "impact",
            Model::Dem => "dem",
            Model::Auto => "auto",
        }
    }
}

/// The sphere–wall restitution of `scene`'s contact law at 13 speeds from 1 mm/s to 1 m/s,
/// each one collision through the engine at min(δt, 1e-7 s).
pub fn restitution_of(scene: &crate::scene::Scene) -> Result<Restitution, ModelError> {
    use crate::dem::collide::{collide, Pair};
    let mut table = Vec::new();
    for k in 0..13 {
        let v = 1e-3 * 10f64.powf(k as f64 / 4.0);
        let hit = collide(scene, Pair::Pw, v, scene.run.dt_s.min(1e-7)).map_err(|error| {
            ModelError::Collision {
                speed_m_s: v,
                error,
            }
        })?;
        table.push((v, hit.e));
    }
    Ok(Restitution { table })
}

/// The impact damper of `scene` at angular frequency `omega`: the bed's whole mass, the gap
/// from the top of the settled bed (`bed_top_m`) to the lid.
pub fn impact_damper(
    scene: &crate::scene::Scene,
    bed_top_m: f64,
    restitution: Restitution,
    omega: f64,
) -> ImpactDamper {
    let mut primary = scene.primary_system();
    primary.omega_rad_s = omega;
    ImpactDamper {
        primary,
        bed_mass_kg: scene.particles.count as f64 * scene.particle_mass(),
        gap_m: scene.enclosure.lz_m - bed_top_m,
        gravity_m_s2: scene.physics.gravity_m_s2,
        restitution,
    }
}

/// The impact damper's steady box amplitude X (first harmonic over [transient, duration]) and
/// its record, sampled 64 times per period.
pub fn impact_response(
    d: &ImpactDamper,
    duration_s: f64,
    transient_s: f64,
    h: f64,
) -> Result<(f64, ImpactRecord), ModelError> {
    let omega = d.primary.omega_rad_s;
    let f = omega / (2.0 * std::f64::consts::PI);
    let rec = d.run(duration_s, h, 1.0 / (f * 64.0));
    let from = rec.t.iter().position(|&t| t >= transient_s).unwrap_or(0);
    let x = crate::analysis::amplitude::amplitude(&rec.t[from..], &rec.z[from..], omega)
        .map(|a| a.first_harmonic)
        .map_err(|error| ModelError::Amplitude {
            frequency_hz: f,
            error,
        })?;
    Ok((x, rec))
}

/// Steady box amplitude X (first harmonic over [transient, duration]) of a cheap model at
/// angular frequency `omega`; the impact model is integrated with step `h`.
pub fn model_amplitude(
    model: Model,
    scene: &crate::scene::Scene,
    impact: Option<&ImpactDamper>,
    omega: f64,
    transient_s: f64,
    h: f64,
) -> Result<f64, ModelError> {
    match model {
        Model::Lumped => {
            let mut primary = scene.primary_system();
            primary.omega_rad_s = omega;
            let m = scene.particles.count as f64 * scene.particle_mass();
            Ok(lumped_amplitude(&primary, m, omega))
        }
        Model::Impact => {
            let d = impact.ok_or(ModelError::NeedsBed)?;
            impact_response(d, scene.run.duration_s, transient_s, h).map(|r| r.0)
        }
        Model::Dem | Model::Auto => Err(ModelError::NotCheap(model)),
    }
}

/// Why a cheap model gave no amplitude (issue 36, item 3); the message ([`std::fmt::Display`])
/// is what `pdamp` prints.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// The collision that measures the restitution at `speed_m_s` could not be stepped.
    Collision {
        speed_m_s: f64,
        error: crate::dem::StepError,
    },
    /// The first harmonic of the impact model's record at `frequency_hz` could not be fitted.
    Amplitude {
        frequency_hz: f64,
        error: crate::analysis::AnalysisError,
    },
    /// The impact model was asked for without the settled bed it starts from.
    NeedsBed,
    /// `dem` or `auto`, which run the engine, asked of the cheap models.
    NotCheap(Model),
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::Collision { speed_m_s, error } => {
                write!(f, "restitution at {speed_m_s} m/s: {error}")
            }
            ModelError::Amplitude {
                frequency_hz,
                error,
            } => write!(f, "impact model at {frequency_hz} Hz: {error}"),
            ModelError::NeedsBed => write!(f, "the impact model needs the settled bed"),
            ModelError::NotCheap(_) => {
                write!(
                    f,
                    "model_amplitude is for the cheap models; dem runs the engine"
                )
            }
        }
    }
}

impl std::error::Error for ModelError {}

impl From<ModelError> for String {
    fn from(e: ModelError) -> String {
        e.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn primary(f: f64) -> PrimarySystem {
        PrimarySystem {
            mass_kg: 2.37,
            stiffness_n_m: 21500.0,
            damping_n_s_m: 7.6,
            base_amplitude_m: 0.0045,
            omega_rad_s: 2.0 * std::f64::consts::PI * f,
        }
    }

    /// Below the lift-off frequency the impact damper is the lumped system.
    #[test]
    fn a_bed_that_never_lifts_off_is_the_lumped_mass() {
        let f = 4.0;
        let d = ImpactDamper {
            primary: primary(f),
            bed_mass_kg: 0.227,
            gap_m: 0.08,
            gravity_m_s2: 9.8,
            restitution: Restitution {
                table: vec![(1e-3, 0.9), (1.0, 0.8)],
            },
        };
        let r = d.run(2.0, 1e-5, 1e-3);
        assert_eq!(r.floor_impacts + r.ceiling_impacts, 0);
        let w = 2.0 * std::f64::consts::PI * f;
        let a = crate::analysis::amplitude::amplitude(&r.t, &r.z, w).unwrap();
        let x = lumped_amplitude(&d.primary, d.bed_mass_kg, w);
        assert!(
            (a.first_harmonic - x).abs() < 1e-6 * x,
            "{} vs {x}",
            a.first_harmonic
        );
    }

    /// Perfectly elastic impacts dissipate nothing; with e < 1 the loss is counted.
    #[test]
    fn elastic_impacts_lose_nothing_and_inelastic_ones_count_their_loss() {
        for (e, lossless) in [(1.0, true), (0.5, false)] {
            let d = ImpactDamper {
                primary: primary(14.5),
                bed_mass_kg: 0.227,
                gap_m: 0.02,
                gravity_m_s2: 9.8,
                restitution: Restitution {
                    table: vec![(1e-3, e), (1.0, e)],
                },
            };
            let r = d.run(1.0, 2e-6, 1e-3);
            assert!(r.floor_impacts > 5, "{}", r.floor_impacts);
            let lost = *r.dissipated_j.last().unwrap();
            assert_eq!(lost == 0.0, lossless, "e = {e}: lost {lost} J");
        }
    }

    #[test]
    fn restitution_interpolates_in_log_speed_and_clamps() {
        let r = Restitution {
            table: vec![(0.01, 0.9), (1.0, 0.7)],
        };
        assert_eq!(r.at(1e-4), 0.9);
        assert_eq!(r.at(10.0), 0.7);
        assert!((r.at(0.1) - 0.8).abs() < 1e-12);
    }
}

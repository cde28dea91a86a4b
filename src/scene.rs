//! Scene files: the paper's Table 1 and every choice a run depends on (SPEC §1–3).
//!
//! A scene is TOML; unknown keys are rejected and every value is validated before anything
//! runs, each failure naming the key, its value and what is allowed.
//!
//! ```
//! // The paper's scene, written as TOML and read back: the same scene, the same hash.
//! use pdamp::scene::Scene;
//! let paper = Scene::paper();
//! let again = Scene::from_toml(&paper.to_toml()).unwrap();
//! assert_eq!(again.hash(), paper.hash());
//! assert_eq!(paper.particles.count, 250);
//! ```

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Pitch of the filling lattice, in sphere radii (`dem::prepare` pours the bed from it).
pub const LATTICE_PITCH_RADII: f64 = 2.1;

/// The bundled default scene: the paper's particle damper (Table 1).
pub const PAPER_SCENE: &str = include_str!("../scenes/paper.toml");

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub particles: Particles,
    pub contact: Contact,
    #[serde(rename = "box")]
    pub enclosure: Enclosure,
    pub primary: Primary,
    pub excitation: Excitation,
    pub physics: Physics,
    pub run: Run,
    pub prepare: Prepare,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    /// Number of spheres N.
    pub count: usize,
    /// Sphere radius R, m.
    pub radius_m: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus E, Pa (walls: same material).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
}

/// Which lever arm the tangential law uses (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LeverArm {
    /// ℓ = R (default).
    Radius,
    /// ℓ = R − α/2, as LIGGGHTS has it.
    RadiusMinusHalfOverlap,
}

/// Which velocity the damping and friction forces see (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DampingVelocity {
    /// v(n+1) predicted as v(n+½) + ½δt a(n): second order (default).
    Predicted,
    /// v(n+½), left by the first kick: LIGGGHTS' way, first order in the damping.
    HalfStep,
}

/// How the equations of motion are stepped (SPEC §3; issue 7 compares them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Velocity Verlet, kick–drift–kick; the damping velocity as `contact.damping_velocity`.
    #[default]
    Verlet,
    /// Gear's fifth-order predictor–corrector (5-value Nordsieck form, one force evaluation per
    /// step at the predicted state), as in the DEM comparisons of Kruggel-Emden et al. (2008);
    /// rotation by the 4-value first-order corrector. `damping_velocity` does not apply.
    Gear,
}

impl Integrator {
    fn is_verlet(&self) -> bool {
        *self == Integrator::Verlet
    }
}

/// Which DEM engine steps the scene (issue 18). Both integrate the same physics; the
/// conformance suite (every test over `support::engines()`) holds each to the same claims.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum EngineKind {
    /// `dem::reference::ReferenceEngine`: the deliberately simple engine every reference file rests on.
    #[default]
    Reference,
    /// `dem::fast::FastEngine`: a row per grain in cell order, a 4-lane pair kernel,
    /// threads for large N; velocity Verlet only.
    Fast,
}

impl EngineKind {
    pub fn is_reference(&self) -> bool {
        *self == EngineKind::Reference
    }

    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Reference => "reference",
            EngineKind::Fast => "fast",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Normal damping γ_n, kg s⁻¹ m⁻¹ᐟ².
    pub normal_damping: f64,
    /// Shear damping γ_s, kg s⁻¹ m⁻¹ᐟ².
    pub shear_damping: f64,
    /// Dynamic friction μ_d (particle–particle and particle–wall).
    pub friction: f64,
    pub clamp: Clamp,
    pub lever_arm: LeverArm,
    pub damping_velocity: DampingVelocity,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Enclosure {
    pub lx_m: f64,
    pub ly_m: f64,
    pub lz_m: f64,
}

/// How the box moves (SPEC §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// The paper's SDoF primary system, eq. 3.
    Coupled,
    /// z(t) = A cos(ωt + φ) with the excitation's ω.
    Prescribed,
    /// z ≡ 0.
    Fixed,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Primary {
    pub motion: Motion,
    /// Primary mass M (box included), kg.
    pub mass_kg: f64,
    /// Spring K, N/m.
    pub stiffness_n_m: f64,
    /// Viscous damper C, N s/m.
    pub damping_n_s_m: f64,
    /// Amplitude A of the prescribed motion, m (used only with `motion = "prescribed"`).
    #[serde(default)]
    pub prescribed_amplitude_m: f64,
    /// Phase φ of the prescribed motion, rad.
    #[serde(default)]
    pub prescribed_phase_rad: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// Base amplitude U, m.
    pub amplitude_m: f64,
    /// Excitation frequency f = ω/2π, Hz.
    pub frequency_hz: f64,
}

/// Which physics a scene turns on; the engine does not pay for what is off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Gravity g on the particles along −z, m/s².
    pub gravity_m_s2: f64,
    /// Tangential (friction) forces on.
    pub friction: bool,
    /// Rotational degrees of freedom on.
    pub rotation: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Time step δt, s.
    pub dt_s: f64,
    /// Simulated time after preparation, s.
    pub duration_s: f64,
    /// Interval between rows of the time series, s (rounded to a whole number of steps).
    pub output_interval_s: f64,
    /// Refuse to start when an overlap exceeds this fraction of R (SPEC §3 guard).
    pub max_overlap_fraction: f64,
    /// `verlet` (default; left out of the canonical form, so older scenes keep their hash)
    /// or `gear`.
    #[serde(default, skip_serializing_if = "Integrator::is_verlet")]
    pub integrator: Integrator,
    /// `reference` (default; left out of the canonical form, so older scenes keep their hash)
    /// or `fast` (issue 18).
    #[serde(default, skip_serializing_if = "EngineKind::is_reference")]
    pub engine: EngineKind,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prepare {
    /// Seed of the deterministic filling.
    pub seed: u64,
    /// Settled when the kinetic energy of the grains is below this, J.
    pub settle_kinetic_energy_j: f64,
    /// Settle at least this long, s.
    pub settle_min_s: f64,
    /// Give up (error) if not settled after this long, s.
    pub settle_max_s: f64,
    /// Time step of the settling run, s (the settled state, not its path, is what matters).
    pub dt_s: f64,
}

/// A scene that failed to load or validate. The message names the key.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneError {
    Io {
        path: String,
        message: String,
    },
    Parse {
        message: String,
    },
    Invalid {
        key: &'static str,
        value: String,
        allowed: String,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { path, message } => write!(f, "cannot read scene {path}: {message}"),
            SceneError::Parse { message } => write!(f, "scene file: {message}"),
            SceneError::Invalid {
                key,
                value,
                allowed,
            } => {
                write!(f, "scene key `{key}` = {value}: {allowed}")
            }
        }
    }
}

impl std::error::Error for SceneError {}

fn invalid(key: &'static str, value: impl fmt::Display, allowed: &str) -> SceneError {
    SceneError::Invalid {
        key,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

fn positive(key: &'static str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number > 0"))
    }
}

fn non_negative(key: &'static str, v: f64) -> Result<(), SceneError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be a finite number ≥ 0"))
    }
}

impl Scene {
    /// The paper's scene (Table 1), as bundled in `scenes/paper.toml`.
    pub fn paper() -> Scene {
        Scene::from_toml(PAPER_SCENE).expect("the bundled paper scene is valid")
    }

    /// Parse and validate a scene from TOML text.
    pub fn from_toml(text: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            message: e.to_string(),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Scene::from_toml(&text)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// Check every value (issue 2, item 3). Stability of the time step is checked separately
    /// by [`crate::dem::stability`] because it needs the contact law.
    pub fn validate(&self) -> Result<(), SceneError> {
        let p = &self.particles;
        positive("particles.radius_m", p.radius_m)?;
        positive("particles.density_kg_m3", p.density_kg_m3)?;
        positive("particles.youngs_modulus_pa", p.youngs_modulus_pa)?;
        if !(p.poisson_ratio.is_finite() && p.poisson_ratio > -1.0 && p.poisson_ratio < 0.5) {
            return Err(invalid(
                "particles.poisson_ratio",
                p.poisson_ratio,
                "must lie in (−1, 0.5)",
            ));
        }
        let c = &self.contact;
        non_negative("contact.normal_damping", c.normal_damping)?;
        non_negative("contact.shear_damping", c.shear_damping)?;
        non_negative("contact.friction", c.friction)?;
        let b = &self.enclosure;
        positive("box.lx_m", b.lx_m)?;
        positive("box.ly_m", b.ly_m)?;
        positive("box.lz_m", b.lz_m)?;
        let d = 2.0 * p.radius_m;
        for (key, len) in [
            ("box.lx_m", b.lx_m),
            ("box.ly_m", b.ly_m),
            ("box.lz_m", b.lz_m),
        ] {
            if len <= d {
                return Err(invalid(
                    key,
                    len,
                    &format!("must exceed the sphere diameter {d} m"),
                ));
            }
        }
        // The filling puts spheres on a cubic lattice (`dem::prepare`); refuse what cannot fit.
        let capacity = self.lattice_capacity();
        if p.count > capacity {
            return Err(invalid(
                "particles.count",
                p.count,
                &format!(
                    "at most {capacity} spheres of radius {} m fit in this box",
                    p.radius_m
                ),
            ));
        }
        let m = &self.primary;
        positive("primary.mass_kg", m.mass_kg)?;
        non_negative("primary.stiffness_n_m", m.stiffness_n_m)?;
        non_negative("primary.damping_n_s_m", m.damping_n_s_m)?;
        if !m.prescribed_amplitude_m.is_finite() {
            return Err(invalid(
                "primary.prescribed_amplitude_m",
                m.prescribed_amplitude_m,
                "must be finite",
            ));
        }
        if !m.prescribed_phase_rad.is_finite() {
            return Err(invalid(
                "primary.prescribed_phase_rad",
                m.prescribed_phase_rad,
                "must be finite",
            ));
        }
        non_negative("excitation.amplitude_m", self.excitation.amplitude_m)?;
        positive("excitation.frequency_hz", self.excitation.frequency_hz)?;
        non_negative("physics.gravity_m_s2", self.physics.gravity_m_s2)?;
        let r = &self.run;
        positive("run.dt_s", r.dt_s)?;
        non_negative("run.duration_s", r.duration_s)?;
        positive("run.output_interval_s", r.output_interval_s)?;
        if r.output_interval_s < r.dt_s {
            return Err(invalid(
                "run.output_interval_s",
                r.output_interval_s,
                "must be at least run.dt_s",
            ));
        }
        if !(r.max_overlap_fraction.is_finite()
            && r.max_overlap_fraction > 0.0
            && r.max_overlap_fraction < 1.0)
        {
            return Err(invalid(
                "run.max_overlap_fraction",
                r.max_overlap_fraction,
                "must lie in (0, 1)",
            ));
        }
        if r.engine == EngineKind::Fast && r.integrator == Integrator::Gear {
            return Err(invalid(
                "run.engine",
                "\"fast\"",
                "the fast engine integrates with velocity Verlet only; use run.integrator = \"verlet\" \
                 or run.engine = \"reference\" for Gear",
            ));
        }
        let s = &self.prepare;
        positive("prepare.settle_kinetic_energy_j", s.settle_kinetic_energy_j)?;
        non_negative("prepare.settle_min_s", s.settle_min_s)?;
        positive("prepare.settle_max_s", s.settle_max_s)?;
        if s.settle_max_s < s.settle_min_s {
            return Err(invalid(
                "prepare.settle_max_s",
                s.settle_max_s,
                "must be at least prepare.settle_min_s",
            ));
        }
        positive("prepare.dt_s", s.dt_s)?;
        Ok(())
    }

    /// Particle mass m = (4/3)π R³ ρ, kg.
    pub fn particle_mass(&self) -> f64 {
        let r = self.particles.radius_m;
        4.0 / 3.0 * std::f64::consts::PI * r * r * r * self.particles.density_kg_m3
    }
    /// Spheres per axis of the filling lattice (pitch [`LATTICE_PITCH_RADII`] R from the
    /// walls in), saturating: a box of 1e300 m holds "as many as usize can count", not a
    /// wrapped product.
    pub fn lattice_counts(&self) -> [usize; 3] {
        let r = self.particles.radius_m;
        let b = &self.enclosure;
        let per = |len: f64| {
            (((len - 2.0 * r) / (LATTICE_PITCH_RADII * r)).floor() as usize).saturating_add(1)
        };
        [per(b.lx_m), per(b.ly_m), per(b.lz_m)]
    }

    /// How many spheres the filling lattice holds (saturating at usize::MAX).
    pub fn lattice_capacity(&self) -> usize {
        let [a, b, c] = self.lattice_counts();
        a.saturating_mul(b).saturating_mul(c)
    }

    /// The primary system and its base excitation (eq. 3).
    pub fn primary_system(&self) -> crate::sdof::PrimarySystem {
        crate::sdof::PrimarySystem {
            mass_kg: self.primary.mass_kg,
            stiffness_n_m: self.primary.stiffness_n_m,
            damping_n_s_m: self.primary.damping_n_s_m,
            base_amplitude_m: self.excitation.amplitude_m,
            omega_rad_s: self.omega(),
        }
    }

    /// Angular excitation frequency ω, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.excitation.frequency_hz
    }

    /// A 64-bit FNV-1a hash of the whole scene in canonical form, as 16 hex digits.
    pub fn hash(&self) -> String {
        format!("{:016x}", fnv1a(self.to_toml().as_bytes()))
    }
}

/// What to do when the viscous term makes the normal force negative near the end of a
/// contact (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Clamp {
    /// `F_n = max(F_n, 0)`: no attraction (default; LIGGGHTS `limitForce on`).
    On,
    /// The raw sum, attractive at the end of a contact (LIGGGHTS `limitForce off`).
    Off,
}

/// FNV-1a, 64 bit: a stable, dependency-free content hash for provenance (not security).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The canonical form leaves the default integrator and engine out, so that a scene
    /// written before they existed keeps its hash, and writes the others, so that a Gear or
    /// fast-engine scene reads back as itself.
    #[test]
    fn the_canonical_form_omits_only_the_default_integrator_and_engine() {
        let paper = Scene::paper();
        let text = paper.to_toml();
        assert!(
            !text.contains("integrator") && !text.contains("engine"),
            "{text}"
        );
        // Separately: the fast engine integrates with Verlet only.
        let mut gear = paper.clone();
        gear.run.integrator = Integrator::Gear;
        let back = Scene::from_toml(&gear.to_toml()).unwrap();
        assert_eq!(back.run.integrator, Integrator::Gear);
        let mut fast = paper.clone();
        fast.run.engine = EngineKind::Fast;
        let back = Scene::from_toml(&fast.to_toml()).unwrap();
        assert_eq!(back.run.engine, EngineKind::Fast);
        // The names the CLI's `--engine` takes and the benchmarks print.
        assert_eq!(
            [EngineKind::Reference.name(), EngineKind::Fast.name()],
            ["reference", "fast"]
        );
    }

    /// Each closed bound of `validate` accepts its own value and each open one refuses it:
    /// the count that exactly fills the lattice, an output interval equal to the step, the
    /// settling window of zero width; the overlap fraction at exactly 0 or 1 and a Poisson
    /// ratio of exactly −1 are refused. Catches a bound compared with `<=` for `<` or the
    /// reverse (the far-from-bound cases of `tests/scene_validation.rs` cannot).
    #[test]
    fn each_bound_at_its_own_value() {
        let paper = Scene::paper();
        let accepted = |edit: &dyn Fn(&mut Scene)| {
            let mut s = paper.clone();
            edit(&mut s);
            s.validate()
        };
        let full = paper.lattice_capacity();
        assert!(accepted(&|s| s.particles.count = full).is_ok());
        assert!(accepted(&|s| s.particles.count = full + 1).is_err());
        assert!(accepted(&|s| s.run.output_interval_s = s.run.dt_s).is_ok());
        assert!(accepted(&|s| s.prepare.settle_max_s = s.prepare.settle_min_s).is_ok());
        for bad in [0.0, 1.0] {
            assert!(
                accepted(&|s| s.run.max_overlap_fraction = bad).is_err(),
                "{bad}"
            );
        }
        assert!(accepted(&|s| s.particles.poisson_ratio = -1.0).is_err());
        assert!(accepted(&|s| s.particles.poisson_ratio = -0.999).is_ok());
    }

    /// The quantities derived from a scene, as their formulas: ω = 2πf, m = (4/3)πR³ρ, the
    /// lattice's spheres per axis ⌊(L − 2R)/(pitch R)⌋ + 1, the primary system's fields, and
    /// FNV-1a on its published test values. Catches a constant or field swapped in any.
    #[test]
    fn derived_quantities_by_their_formulas() {
        let mut s = Scene::paper();
        s.excitation.frequency_hz = 2.5;
        assert_eq!(s.omega(), 5.0 * std::f64::consts::PI);
        s.particles.radius_m = 0.5;
        s.particles.density_kg_m3 = 3.0;
        assert_eq!(
            s.particle_mass(),
            4.0 / 3.0 * std::f64::consts::PI * 0.125 * 3.0
        );
        // Lengths of 2R + k·pitch·R hold k + 1 spheres; a hair less, k.
        let pitch = LATTICE_PITCH_RADII * 0.5;
        s.enclosure.lx_m = 1.0 + 3.0 * pitch;
        s.enclosure.ly_m = 1.0 + 2.0 * pitch - 1e-9;
        s.enclosure.lz_m = 1.0;
        assert_eq!(s.lattice_counts(), [4, 2, 1]);
        assert_eq!(s.lattice_capacity(), 8);
        let p = s.primary_system();
        assert_eq!(
            (
                p.mass_kg,
                p.stiffness_n_m,
                p.damping_n_s_m,
                p.base_amplitude_m,
                p.omega_rad_s
            ),
            (
                s.primary.mass_kg,
                s.primary.stiffness_n_m,
                s.primary.damping_n_s_m,
                s.excitation.amplitude_m,
                s.omega()
            )
        );
        // FNV-1a 64's published values for "" and "a".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(s.hash(), format!("{:016x}", fnv1a(s.to_toml().as_bytes())));
    }
}

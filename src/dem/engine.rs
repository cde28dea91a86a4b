//! What every DEM engine of pdamp offers its drivers (issue 18): the reference
//! ([`crate::dem::reference::ReferenceEngine`]) and the fast engine ([`crate::dem::fast::FastEngine`])
//! both implement [`DemEngine`], so the run driver, the sweep, the bench, the chart and the
//! conformance suite (README, "Two engines and the conformance suite") are written once, over
//! the trait.
//!
//! A third engine plugs in by implementing the trait and adding itself to [`EngineKind`] and
//! to [`crate::dem::select`]; the conformance suite then runs on it by adding one line to its
//! `engines()` list (README, "Adding an engine").

use crate::dem::contact::{hertz_stiffness, ContactLaw};
use crate::dem::ledger::{balance, Energies, Flows};
use crate::dem::observe::Sample;
use crate::dem::walls::{BoxWalls, Wall};
use crate::dem::Vec3;
use crate::scene::{DampingVelocity, EngineKind, LeverArm, Motion, Scene};
use crate::sdof::PrimarySystem;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The dynamic state: everything needed to continue a run bit-identically.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Centre positions, m.
    pub positions: Vec<Vec3>,
    /// Centre velocities, m/s.
    pub velocities: Vec<Vec3>,
    /// Angular velocities, rad/s.
    pub spins: Vec<Vec3>,
    /// Primary mass (box floor) position z, m.
    pub box_z: f64,
    /// Primary mass velocity ż, m/s.
    pub box_v: f64,
    /// Steps taken since t = 0; t = step · δt.
    pub step: u64,
}

impl State {
    pub fn at_rest(positions: Vec<Vec3>) -> State {
        let n = positions.len();
        State {
            positions,
            velocities: vec![Vec3::zeros(); n],
            spins: vec![Vec3::zeros(); n],
            box_z: 0.0,
            box_v: 0.0,
            step: 0,
        }
    }
}

/// Who a grain was touching when the run was stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Other {
    Particle(usize),
    Wall(Wall),
}

/// A checkpoint's carry that does not fit the state, or the scene, it is resumed with; `what`
/// says which count or option disagrees.
#[derive(Clone, Debug, PartialEq)]
pub struct ResumeError {
    pub what: String,
}

impl fmt::Display for ResumeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.what)
    }
}

impl std::error::Error for ResumeError {}

impl From<ResumeError> for String {
    fn from(e: ResumeError) -> String {
        e.to_string()
    }
}

/// Why a step could not be taken. Each says when, who, and the likely cause.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    NonFinite {
        time_s: f64,
        particle: usize,
    },
    Overlap {
        time_s: f64,
        particle: usize,
        other: Other,
        fraction_of_radius: f64,
        limit: f64,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NonFinite { time_s, particle } => write!(
                f,
                "non-finite position of particle {particle} at t = {time_s:.9} s; likely cause: \
                 the time step is too large for this contact law (see `pdamp info`)"
            ),
            StepError::Overlap {
                time_s,
                particle,
                other,
                fraction_of_radius,
                limit,
            } => {
                let who = match other {
                    Other::Particle(j) => format!("particle {j}"),
                    Other::Wall(w) => format!("the {}", w.name()),
                };
                write!(
                    f,
                    "overlap of particle {particle} with {who} reached {fraction_of_radius:.3} R \
                     (limit run.max_overlap_fraction = {limit}) at t = {time_s:.9} s; likely \
                     cause: the time step is too large (see `pdamp info`)"
                )
            }
        }
    }
}

impl std::error::Error for StepError {}

/// Constants of a run, computed once from the scene.
#[derive(Clone, Debug)]
pub struct Params {
    /// δt, s.
    pub dt: f64,
    pub radius: f64,
    /// Particle mass m, kg.
    pub mass: f64,
    /// Moment of inertia (2/5) m R², kg m².
    pub inertia: f64,
    pub gravity: f64,
    pub pp: ContactLaw,
    pub pw: ContactLaw,
    pub lever_arm: LeverArm,
    pub damping_velocity: DampingVelocity,
    pub friction: bool,
    pub rotation: bool,
    pub walls: BoxWalls,
    pub motion: Motion,
    pub primary: PrimarySystem,
    pub prescribed_amplitude: f64,
    pub prescribed_phase: f64,
    /// Overlap guard, m.
    pub max_overlap: f64,
    pub max_overlap_fraction: f64,
}

impl Params {
    pub fn from_scene(scene: &Scene) -> Params {
        let p = &scene.particles;
        let c = &scene.contact;
        let mass = scene.particle_mass();
        let law = |reduced_radius: f64| ContactLaw {
            k_n: hertz_stiffness(p.youngs_modulus_pa, p.poisson_ratio, reduced_radius),
            gamma_n: c.normal_damping,
            gamma_s: if scene.physics.friction {
                c.shear_damping
            } else {
                0.0
            },
            mu: if scene.physics.friction {
                c.friction
            } else {
                0.0
            },
            clamp: c.clamp,
        };
        Params {
            dt: scene.run.dt_s,
            radius: p.radius_m,
            mass,
            inertia: 0.4 * mass * p.radius_m * p.radius_m,
            gravity: scene.physics.gravity_m_s2,
            pp: law(0.5 * p.radius_m),
            pw: law(p.radius_m),
            lever_arm: c.lever_arm,
            damping_velocity: c.damping_velocity,
            friction: scene.physics.friction,
            rotation: scene.physics.rotation,
            walls: BoxWalls {
                lx: scene.enclosure.lx_m,
                ly: scene.enclosure.ly_m,
                lz: scene.enclosure.lz_m,
            },
            motion: scene.primary.motion,
            primary: scene.primary_system(),
            prescribed_amplitude: scene.primary.prescribed_amplitude_m,
            prescribed_phase: scene.primary.prescribed_phase_rad,
            max_overlap: scene.run.max_overlap_fraction * p.radius_m,
            max_overlap_fraction: scene.run.max_overlap_fraction,
        }
    }

    /// The energies of the whole state, J: each grain's (speed², spin², z) in m²/s², 1/s², m,
    /// summed in the order given (so each engine keeps its bits), the contacts' stored elastic
    /// energy, and the primary system's at box state (z, ż) and time t.
    pub fn energies(
        &self,
        grains: impl Iterator<Item = (f64, f64, f64)>,
        elastic_j: f64,
        box_z: f64,
        box_v: f64,
        t: f64,
    ) -> Energies {
        let mut e = Energies::default();
        for (v2, w2, z) in grains {
            e.kinetic_translational_j += 0.5 * self.mass * v2;
            e.kinetic_rotational_j += 0.5 * self.inertia * w2;
            e.gravitational_j += self.mass * self.gravity * z;
        }
        e.elastic_j = elastic_j;
        self.add_primary_energies(&mut e, box_z, box_v, t);
        e
    }

    /// The primary system's kinetic and spring energies at box state (z, ż) and time t, J;
    /// zero unless the box is coupled (SPEC §2).
    fn add_primary_energies(&self, e: &mut Energies, z: f64, z_dot: f64, t: f64) {
        if self.motion == Motion::Coupled {
            let (u, _) = self.primary.base(t);
            e.box_kinetic_j = 0.5 * self.primary.mass_kg * z_dot * z_dot;
            e.spring_j = 0.5 * self.primary.stiffness_n_m * (z - u) * (z - u);
        }
    }

    /// The primary mass's response to the grains' z-force `f_part` (N) at time t, box position
    /// z and evaluation velocity ż: its acceleration (m/s², zero unless coupled), the damper's
    /// dissipated power and the power the base puts in (W) (paper eq. 3, SPEC §2).
    pub fn primary_response(
        &self,
        t: f64,
        z: f64,
        z_dot_eval: f64,
        f_part: f64,
    ) -> (f64, f64, f64) {
        match self.motion {
            Motion::Coupled => {
                let sys = &self.primary;
                let (u, u_dot) = sys.base(t);
                let rel = z_dot_eval - u_dot;
                let f = -sys.stiffness_n_m * (z - u) - sys.damping_n_s_m * rel;
                (
                    (f + f_part) / sys.mass_kg,
                    sys.damping_n_s_m * rel * rel,
                    u_dot * f,
                )
            }
            // The moving walls do work on the grains: −F_part ż.
            Motion::Prescribed | Motion::Fixed => (0.0, 0.0, -f_part * z_dot_eval),
        }
    }

    /// Box position and velocity imposed at time t (prescribed and fixed modes).
    pub(crate) fn imposed_box(&self, t: f64) -> (f64, f64) {
        match self.motion {
            Motion::Prescribed => {
                let w = self.primary.omega_rad_s;
                let (s, c) = (w * t + self.prescribed_phase).sin_cos();
                (
                    self.prescribed_amplitude * c,
                    -self.prescribed_amplitude * w * s,
                )
            }
            Motion::Fixed | Motion::Coupled => (0.0, 0.0),
        }
    }

    /// Lever arm from a centre to the contact point, m.
    #[inline(always)]
    pub(crate) fn lever(&self, overlap: f64) -> f64 {
        match self.lever_arm {
            LeverArm::Radius => self.radius,
            // LIGGGHTS uses R − δ/2 for particle pairs and walls alike (SPEC §4).
            LeverArm::RadiusMinusHalfOverlap => self.radius - 0.5 * overlap,
        }
    }
}

/// Counters a test or a driver can read after each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    pub particle_pairs: u32,
    pub floor: u32,
    pub ceiling: u32,
    pub side: u32,
    /// Contacts at which |F_t| exceeded μ|F_n| (must stay 0; checked by the tests).
    pub coulomb_violations: u64,
}

/// What the next step reads besides the [`State`]: the forces of the last evaluation, made with
/// the predicted velocities and so not recomputable from the state, and the ledger's running
/// sums. `State` + `Carry` continue a run bit-identically (`Engine::resume` of each engine). The neighbour
/// list is not carried: its pairs are sorted and non-touching pairs add nothing, so a list
/// rebuilt at the resume sums the same contacts in the same order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Carry {
    /// Force on each grain at the last evaluation, N.
    pub force: Vec<[f64; 3]>,
    /// Torque on each grain at the last evaluation, N m.
    pub torque: Vec<[f64; 3]>,
    /// Primary mass acceleration, m/s².
    pub box_accel: f64,
    /// z-force of the grains on the walls, N.
    pub f_part: f64,
    /// Elastic energy in the contacts, J.
    pub elastic_j: f64,
    /// Powers at the last evaluation (normal, friction, damper, base), W.
    pub powers_w: [f64; 4],
    pub flows: Flows,
    pub contacts: Contacts,
    /// Gear's higher derivatives (`run.integrator = "gear"` only).
    #[serde(default)]
    pub gear: Option<GearHistory>,
    /// The fast engine's slot order: the scene index of the grain in each slot
    /// ([`crate::dem::fast`]); absent for the reference engine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<u32>>,
}

/// Gear's Nordsieck vector beyond the state's x, v and ω: the scaled higher derivatives
/// h^k/k! d^k x/dt^k (translation, k = 2..4, m), h^k/k! d^k ω/dt^k (rotation, k = 1..3,
/// rad/s) and the primary mass's [h²/2 z̈, h³/6 z⃛, h⁴/24 z⁗], m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GearHistory {
    pub x: [Vec<[f64; 3]>; 3],
    pub w: [Vec<[f64; 3]>; 3],
    pub z: [f64; 3],
}

/// The grains' centre of mass and vertical envelope, in the lab frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bed {
    /// Mean z of the centres, m, and mean ż, m/s (NaN without grains).
    pub z_com: f64,
    pub v_com: f64,
    /// Lowest particle bottom and highest particle top, m (NaN without grains).
    pub z_low: f64,
    pub z_high: f64,
}

impl Bed {
    /// Of grains of radius `radius_m`, from each grain's (z, ż) in m and m/s, summed in the
    /// order given (the engines give their own order, so that each keeps its bits).
    pub fn of(radius_m: f64, grains: impl Iterator<Item = (f64, f64)>) -> Bed {
        let (mut n, mut z_sum, mut v_sum) = (0usize, 0.0, 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (z, v) in grains {
            n += 1;
            z_sum += z;
            v_sum += v;
            lo = lo.min(z - radius_m);
            hi = hi.max(z + radius_m);
        }
        let inv = if n > 0 { 1.0 / n as f64 } else { f64::NAN };
        Bed {
            z_com: z_sum * inv,
            v_com: v_sum * inv,
            z_low: if n > 0 { lo } else { f64::NAN },
            z_high: if n > 0 { hi } else { f64::NAN },
        }
    }
}

/// A DEM engine: it steps the scene's state and reports what the drivers record.
pub trait DemEngine: Send {
    /// Which engine this is, as the scene names it.
    fn kind(&self) -> EngineKind;
    fn params(&self) -> &Params;
    /// One time step δt.
    fn step(&mut self) -> Result<(), StepError>;
    /// Steps taken since t = 0.
    fn steps(&self) -> u64;
    /// Primary mass position z (m) and velocity ż (m/s).
    fn box_motion(&self) -> (f64, f64);
    /// Number of grains.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// A copy of the state, grains in the scene's numbering (for checkpoints, snapshots and
    /// tests; it allocates).
    fn state(&self) -> State;
    /// What, with [`DemEngine::state`], continues this run bit-identically ([`crate::dem::select::resume`]).
    fn carry(&self) -> Carry;
    /// Energies held now (velocities at the full step), J.
    fn energies(&self) -> Energies;
    fn flows(&self) -> &Flows;
    fn contacts(&self) -> &Contacts;
    /// z-force of the grains on the six walls at the current state, N.
    fn particle_force_on_box(&self) -> f64;
    fn bed(&self) -> Bed;
    fn neighbour_builds(&self) -> u64;
    /// Threads the engine may use for a step (the result does not depend on it); engines
    /// without threads ignore it.
    fn set_threads(&mut self, _threads: usize) {}
    /// Whether the engine may use its AVX2 build where the CPU has it (`true`, the default)
    /// or must run its portable build (the code a CPU without AVX2 runs); the result does not
    /// depend on it. Engines with one build ignore it.
    fn set_simd(&mut self, _on: bool) {}

    /// Simulated time t = step · δt, s.
    fn time(&self) -> f64 {
        self.steps() as f64 * self.params().dt
    }

    /// One output sample of the current state. `start` is the energy at the start of the run.
    fn sample(&self, start: &Energies) -> Sample {
        let p = self.params();
        let t = self.time();
        let (z, z_dot) = self.box_motion();
        let bed = self.bed();
        let u = if p.motion == Motion::Coupled {
            p.primary.base(t).0
        } else {
            0.0
        };
        let energies = self.energies();
        let c = self.contacts();
        Sample {
            t,
            u,
            z,
            z_dot,
            z_com: bed.z_com,
            v_com: bed.v_com,
            z_low: bed.z_low,
            z_high: bed.z_high,
            f_part: self.particle_force_on_box(),
            floor_contacts: c.floor,
            ceiling_contacts: c.ceiling,
            pair_contacts: c.particle_pairs,
            energies,
            flows: *self.flows(),
            balance: balance(start, &energies, self.flows()),
        }
    }
}

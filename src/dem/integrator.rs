//! The step: velocity Verlet (kick–drift–kick) for the grains' translation and rotation and
//! for the primary mass, all in one step (SPEC §3); or, when the scene asks for it, Gear's
//! predictor–corrector ([`Integrator::Gear`]), the higher-order scheme of the DEM literature
//! that the speed–accuracy chart (issue 7) sets against Verlet.
//!
//! Forces that depend on velocity (normal damping, friction, the damper C) need a velocity at
//! the force evaluation at t(n+1), where Verlet only has v(n+½). The scene chooses
//! ([`DampingVelocity`]): `predicted` uses v(n+½) + ½δt a(n), which makes the damped primary
//! system second order (SPEC §3); `half-step` uses v(n+½) as LIGGGHTS does.
//!
//! Time is n·δt, never an accumulated sum (SPEC §3). The step loop does not allocate.

use crate::dem::contact::{ContactKinematics, ContactLaw};
use crate::dem::ledger::{Energies, Flows};
use crate::dem::neighbours::{Check, NeighbourList};
use crate::dem::walls::{BoxWalls, Wall};
use crate::dem::Vec3;
use crate::scene::{DampingVelocity, Integrator, LeverArm, Motion, Scene};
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

/// Hertz stiffness k_n = (4/3) E* √R*, N m^-3/2, with E* = E / (2(1−ν²)) for two bodies of
/// the same material. For two equal spheres R* = R/2, which is the paper's (2/3) E √(R/2) / (1−ν²);
/// for a sphere on a flat wall R* = R (SPEC §2).
pub fn hertz_stiffness(youngs_pa: f64, poisson: f64, reduced_radius_m: f64) -> f64 {
    4.0 / 3.0 * effective_modulus(youngs_pa, poisson) * reduced_radius_m.sqrt()
}

/// E* = E / (2(1−ν²)), Pa, for two bodies of the same material (SPEC §2).
pub fn effective_modulus(youngs_pa: f64, poisson: f64) -> f64 {
    youngs_pa / (2.0 * (1.0 - poisson * poisson))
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

    /// Box position and velocity imposed at time t (prescribed and fixed modes).
    fn imposed_box(&self, t: f64) -> (f64, f64) {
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
    fn lever(&self, overlap: f64) -> f64 {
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
/// sums. `State` + `Carry` continue a run bit-identically ([`Engine::resume`]). The neighbour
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
    /// Gear's higher derivatives ([`Integrator::Gear`] only).
    #[serde(default)]
    pub gear: Option<GearHistory>,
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

/// Corrector coefficients of the 5-value Gear method for a second-order equation whose force
/// depends on the velocity (c0 = 19/90 rather than 19/120; Gear 1971; Allen & Tildesley,
/// Appendix E), and of the 4-value method for the first-order rotation equation.
const GEAR_X: [f64; 5] = [19.0 / 90.0, 3.0 / 4.0, 1.0, 1.0 / 2.0, 1.0 / 12.0];
const GEAR_W: [f64; 4] = [3.0 / 8.0, 1.0, 3.0 / 4.0, 1.0 / 6.0];

/// [`GearHistory`] in the engine's vector form.
struct Gear {
    x: [Vec<Vec3>; 3],
    w: [Vec<Vec3>; 3],
    z: [f64; 3],
}

impl Gear {
    /// The history of a start from rest of the higher derivatives: the second derivative from
    /// the forces, the rest zero.
    fn start(force: &[Vec3], torque: &[Vec3], box_accel: f64, p: &Params) -> Gear {
        let (h, n) = (p.dt, force.len());
        let h2 = 0.5 * h * h;
        Gear {
            x: [
                force.iter().map(|f| f * (h2 / p.mass)).collect(),
                vec![Vec3::zeros(); n],
                vec![Vec3::zeros(); n],
            ],
            w: [
                torque.iter().map(|t| t * (h / p.inertia)).collect(),
                vec![Vec3::zeros(); n],
                vec![Vec3::zeros(); n],
            ],
            z: [h2 * box_accel, 0.0, 0.0],
        }
    }

    fn history(&self) -> GearHistory {
        let arr = |v: &Vec<Vec3>| v.iter().map(|v| [v.x, v.y, v.z]).collect();
        GearHistory {
            x: [arr(&self.x[0]), arr(&self.x[1]), arr(&self.x[2])],
            w: [arr(&self.w[0]), arr(&self.w[1]), arr(&self.w[2])],
            z: self.z,
        }
    }

    fn from_history(g: &GearHistory, n: usize) -> Result<Gear, String> {
        if g.x.iter().chain(&g.w).any(|v| v.len() != n) {
            return Err(format!("the Gear history does not hold {n} grains"));
        }
        let vec = |v: &Vec<[f64; 3]>| v.iter().map(|a| Vec3::new(a[0], a[1], a[2])).collect();
        Ok(Gear {
            x: [vec(&g.x[0]), vec(&g.x[1]), vec(&g.x[2])],
            w: [vec(&g.w[0]), vec(&g.w[1]), vec(&g.w[2])],
            z: g.z,
        })
    }
}

/// The DEM engine: parameters, state, and the buffers the step reuses.
pub struct Engine {
    pub params: Params,
    pub state: State,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    v_eval: Vec<Vec3>,
    w_eval: Vec<Vec3>,
    box_accel: f64,
    /// z-force of the particles on the walls at the last evaluation, N.
    f_part: f64,
    elastic: f64,
    /// Powers at the last evaluation, for trapezoidal integration of the flows.
    powers: [f64; 4],
    flows: Flows,
    neighbours: NeighbourList,
    contacts: Contacts,
    /// Gear's history, present exactly when the scene's integrator is Gear.
    gear: Option<Gear>,
}

/// Skin of the Verlet list as a fraction of R. Measured with `pdamp bench`: 0.05 R beats 0.1 R and
/// 0.2 R on both the settled and the shaken bed (fewer listed pairs out of contact).
pub const SKIN_FRACTION: f64 = 0.05;

impl Engine {
    /// Build the engine and evaluate the forces of the initial state.
    pub fn new(scene: &Scene, state: State) -> Result<Engine, StepError> {
        let params = Params::from_scene(scene);
        let n = state.positions.len();
        let mut engine = Engine {
            neighbours: NeighbourList::new(params.radius, SKIN_FRACTION * params.radius, n),
            params,
            state,
            force: vec![Vec3::zeros(); n],
            torque: vec![Vec3::zeros(); n],
            v_eval: vec![Vec3::zeros(); n],
            w_eval: vec![Vec3::zeros(); n],
            box_accel: 0.0,
            f_part: 0.0,
            elastic: 0.0,
            powers: [0.0; 4],
            flows: Flows::default(),
            contacts: Contacts::default(),
            gear: None,
        };
        if engine.params.motion != Motion::Coupled {
            let (z, v) = engine.params.imposed_box(engine.time());
            engine.state.box_z = z;
            engine.state.box_v = v;
        }
        engine.v_eval.copy_from_slice(&engine.state.velocities);
        engine.w_eval.copy_from_slice(&engine.state.spins);
        let box_v = engine.state.box_v;
        engine.evaluate(box_v)?;
        // The flows integrate from this state on (trapezoidal rule between evaluations).
        engine.flows = Flows::default();
        if scene.run.integrator == Integrator::Gear {
            let p = &engine.params;
            engine.gear = Some(Gear::start(
                &engine.force,
                &engine.torque,
                engine.box_accel,
                p,
            ));
        }
        Ok(engine)
    }

    /// What, with the state, continues this run bit-identically.
    pub fn carry(&self) -> Carry {
        let arr = |v: &Vec3| [v.x, v.y, v.z];
        Carry {
            force: self.force.iter().map(arr).collect(),
            torque: self.torque.iter().map(arr).collect(),
            box_accel: self.box_accel,
            f_part: self.f_part,
            elastic_j: self.elastic,
            powers_w: self.powers,
            flows: self.flows,
            contacts: self.contacts,
            gear: self.gear.as_ref().map(Gear::history),
        }
    }

    /// Continue a run from a state and its carry, without re-evaluating the forces.
    pub fn resume(scene: &Scene, state: State, carry: Carry) -> Result<Engine, String> {
        let n = state.positions.len();
        if carry.force.len() != n || carry.torque.len() != n {
            return Err(format!(
                "the carry holds forces for {} and torques for {} grains, the state {n}",
                carry.force.len(),
                carry.torque.len()
            ));
        }
        let gear = match (&carry.gear, scene.run.integrator) {
            (Some(g), Integrator::Gear) => Some(Gear::from_history(g, n)?),
            (None, Integrator::Verlet) => None,
            _ => {
                return Err(format!(
                    "the carry does not match the scene's integrator {:?}",
                    scene.run.integrator
                ))
            }
        };
        let params = Params::from_scene(scene);
        let vec = |a: &[f64; 3]| Vec3::new(a[0], a[1], a[2]);
        Ok(Engine {
            gear,
            neighbours: NeighbourList::new(params.radius, SKIN_FRACTION * params.radius, n),
            params,
            force: carry.force.iter().map(vec).collect(),
            torque: carry.torque.iter().map(vec).collect(),
            v_eval: state.velocities.clone(),
            w_eval: state.spins.clone(),
            state,
            box_accel: carry.box_accel,
            f_part: carry.f_part,
            elastic: carry.elastic_j,
            powers: carry.powers_w,
            flows: carry.flows,
            contacts: carry.contacts,
        })
    }

    /// Simulated time t = step · δt, s.
    pub fn time(&self) -> f64 {
        self.state.step as f64 * self.params.dt
    }

    pub fn flows(&self) -> &Flows {
        &self.flows
    }

    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// z-force of the particles on the six walls at the current state, N.
    pub fn particle_force_on_box(&self) -> f64 {
        self.f_part
    }

    pub fn neighbour_builds(&self) -> u64 {
        self.neighbours.builds()
    }

    /// One step of the scene's integrator.
    pub fn step(&mut self) -> Result<(), StepError> {
        if self.gear.is_some() {
            return self.gear_step();
        }
        self.verlet_step()
    }

    /// One step of Gear's predictor–corrector: predict the Nordsieck vector by its Taylor
    /// (Pascal) matrix, evaluate the forces once at the predicted positions and velocities,
    /// correct every component by its coefficient times the acceleration mismatch.
    fn gear_step(&mut self) -> Result<(), StepError> {
        let mut g = self.gear.take().expect("gear_step with a Gear history");
        let dt = self.params.dt;
        let rotation = self.params.rotation;
        let s = &mut self.state;
        for i in 0..s.positions.len() {
            let (a2, a3, a4) = (g.x[0][i], g.x[1][i], g.x[2][i]);
            s.positions[i] += s.velocities[i] * dt + a2 + a3 + a4;
            s.velocities[i] += (a2 * 2.0 + a3 * 3.0 + a4 * 4.0) / dt;
            g.x[0][i] = a2 + a3 * 3.0 + a4 * 6.0;
            g.x[1][i] = a3 + a4 * 4.0;
            self.v_eval[i] = s.velocities[i];
        }
        if rotation {
            for i in 0..s.spins.len() {
                let (b1, b2, b3) = (g.w[0][i], g.w[1][i], g.w[2][i]);
                s.spins[i] += b1 + b2 + b3;
                g.w[0][i] = b1 + b2 * 2.0 + b3 * 3.0;
                g.w[1][i] = b2 + b3 * 3.0;
                self.w_eval[i] = s.spins[i];
            }
        }
        s.step += 1;
        let box_v_eval = match self.params.motion {
            Motion::Coupled => {
                let [z2, z3, z4] = g.z;
                s.box_z += s.box_v * dt + z2 + z3 + z4;
                s.box_v += (2.0 * z2 + 3.0 * z3 + 4.0 * z4) / dt;
                g.z = [z2 + 3.0 * z3 + 6.0 * z4, z3 + 4.0 * z4, z4];
                s.box_v
            }
            Motion::Prescribed | Motion::Fixed => {
                let (z, v) = self.params.imposed_box(s.step as f64 * dt);
                s.box_z = z;
                s.box_v = v;
                v
            }
        };
        let evaluated = self.evaluate(box_v_eval);
        let p = &self.params;
        let h2 = 0.5 * dt * dt;
        let s = &mut self.state;
        for i in 0..s.positions.len() {
            let d = self.force[i] * (h2 / p.mass) - g.x[0][i];
            s.positions[i] += d * GEAR_X[0];
            s.velocities[i] += d * (GEAR_X[1] / dt);
            g.x[0][i] += d;
            g.x[1][i] += d * GEAR_X[3];
            g.x[2][i] += d * GEAR_X[4];
        }
        if rotation {
            for i in 0..s.spins.len() {
                let d = self.torque[i] * (dt / p.inertia) - g.w[0][i];
                s.spins[i] += d * GEAR_W[0];
                g.w[0][i] += d;
                g.w[1][i] += d * GEAR_W[2];
                g.w[2][i] += d * GEAR_W[3];
            }
        }
        if p.motion == Motion::Coupled {
            let d = h2 * self.box_accel - g.z[0];
            s.box_z += GEAR_X[0] * d;
            s.box_v += GEAR_X[1] / dt * d;
            g.z = [g.z[0] + d, g.z[1] + GEAR_X[3] * d, g.z[2] + GEAR_X[4] * d];
        }
        self.gear = Some(g);
        evaluated
    }

    /// One velocity Verlet step.
    fn verlet_step(&mut self) -> Result<(), StepError> {
        let dt = self.params.dt;
        let h = 0.5 * dt;
        let inv_m = 1.0 / self.params.mass;
        let inv_i = 1.0 / self.params.inertia;
        let predicted = self.params.damping_velocity == DampingVelocity::Predicted;
        let rotation = self.params.rotation;
        let s = &mut self.state;
        for i in 0..s.positions.len() {
            let dv = self.force[i] * (h * inv_m);
            s.velocities[i] += dv;
            s.positions[i] += s.velocities[i] * dt;
            // The velocity the forces at t(n+1) see (SPEC §3).
            self.v_eval[i] = if predicted {
                s.velocities[i] + dv
            } else {
                s.velocities[i]
            };
        }
        if rotation {
            for i in 0..s.spins.len() {
                let dw = self.torque[i] * (h * inv_i);
                s.spins[i] += dw;
                self.w_eval[i] = if predicted {
                    s.spins[i] + dw
                } else {
                    s.spins[i]
                };
            }
        }
        s.step += 1;
        let box_v_eval = match self.params.motion {
            Motion::Coupled => {
                let dv = h * self.box_accel;
                s.box_v += dv;
                s.box_z += s.box_v * dt;
                if predicted {
                    s.box_v + dv
                } else {
                    s.box_v
                }
            }
            Motion::Prescribed | Motion::Fixed => {
                let (z, v) = self.params.imposed_box(s.step as f64 * dt);
                s.box_z = z;
                s.box_v = v;
                v
            }
        };
        self.evaluate(box_v_eval)?;
        let s = &mut self.state;
        for i in 0..s.velocities.len() {
            s.velocities[i] += self.force[i] * (h * inv_m);
        }
        if rotation {
            for i in 0..s.spins.len() {
                s.spins[i] += self.torque[i] * (h * inv_i);
            }
        }
        if self.params.motion == Motion::Coupled {
            s.box_v += h * self.box_accel;
        }
        Ok(())
    }

    /// Forces and torques at the current positions with the evaluation velocities; box
    /// acceleration; trapezoidal update of the ledger flows.
    fn evaluate(&mut self, box_v_eval: f64) -> Result<(), StepError> {
        let t = self.time();
        match self
            .neighbours
            .update(&self.state.positions, &self.params.walls, self.state.box_z)
        {
            Check::NonFinite(particle) => {
                return Err(StepError::NonFinite {
                    time_s: t,
                    particle,
                })
            }
            Check::Valid | Check::Rebuilt => {}
        }
        if !(self.state.box_z.is_finite() && box_v_eval.is_finite()) {
            return Err(StepError::NonFinite {
                time_s: t,
                particle: usize::MAX,
            });
        }
        let sums = match (self.params.friction, self.params.rotation) {
            (true, true) => self.contact_forces::<true, true>(box_v_eval),
            (true, false) => self.contact_forces::<true, false>(box_v_eval),
            (false, _) => self.contact_forces::<false, false>(box_v_eval),
        };
        let sums = sums?;
        self.f_part = sums.f_part;
        self.elastic = sums.elastic;

        let p = &self.params;
        let z = self.state.box_z;
        let (damper_power, base_power) = match p.motion {
            Motion::Coupled => {
                let sys = &p.primary;
                let (u, u_dot) = sys.base(t);
                let rel = box_v_eval - u_dot;
                let f = -sys.stiffness_n_m * (z - u) - sys.damping_n_s_m * rel;
                self.box_accel = (f + sums.f_part) / sys.mass_kg;
                (sys.damping_n_s_m * rel * rel, u_dot * f)
            }
            // The moving walls do work on the grains: −F_part ż.
            Motion::Prescribed | Motion::Fixed => {
                self.box_accel = 0.0;
                (0.0, -sums.f_part * box_v_eval)
            }
        };
        let new = [
            sums.normal_power,
            sums.friction_power,
            damper_power,
            base_power,
        ];
        let h = 0.5 * p.dt;
        self.flows.normal_dissipated_j += h * (self.powers[0] + new[0]);
        self.flows.friction_dissipated_j += h * (self.powers[1] + new[1]);
        self.flows.damper_dissipated_j += h * (self.powers[2] + new[2]);
        self.flows.base_work_j += h * (self.powers[3] + new[3]);
        self.powers = new;
        Ok(())
    }

    #[inline(always)]
    fn contact_forces<const FRICTION: bool, const ROTATION: bool>(
        &mut self,
        box_v_eval: f64,
    ) -> Result<Sums, StepError> {
        let p = &self.params;
        let x = &self.state.positions;
        let v = &self.v_eval;
        let w = &self.w_eval;
        let weight = Vec3::new(0.0, 0.0, -p.mass * p.gravity);
        for f in self.force.iter_mut() {
            *f = weight;
        }
        if ROTATION {
            for tq in self.torque.iter_mut() {
                *tq = Vec3::zeros();
            }
        }
        let mut sums = Sums::default();
        let mut contacts = Contacts {
            coulomb_violations: self.contacts.coulomb_violations,
            ..Contacts::default()
        };
        let mut worst: Option<(usize, Other, f64)> = None;
        let r = p.radius;
        let floor = self.state.box_z;
        let wall_velocity = Vec3::new(0.0, 0.0, box_v_eval);

        for &(i, wall) in self.neighbours.wall_candidates() {
            let i = i as usize;
            let (distance, n) = p.walls.distance(wall, &x[i], floor);
            {
                let overlap = r - distance;
                if overlap <= 0.0 {
                    continue;
                }
                if overlap > p.max_overlap && worst.is_none() {
                    worst = Some((i, Other::Wall(wall), overlap));
                }
                let k = ContactKinematics {
                    overlap,
                    normal: n,
                    relative_velocity: v[i] - wall_velocity,
                    spin_i: if ROTATION { w[i] } else { Vec3::zeros() },
                    spin_j: Vec3::zeros(),
                    lever_i: p.lever(overlap),
                    lever_j: 0.0,
                };
                let out = if FRICTION {
                    p.pw.evaluate(&k)
                } else {
                    p.pw.evaluate_normal(&k)
                };
                self.force[i] += out.force_on_i;
                if ROTATION {
                    self.torque[i] += out.torque_on_i;
                }
                if FRICTION && coulomb_exceeded(&out, p.pw.mu) {
                    contacts.coulomb_violations += 1;
                }
                sums.f_part -= out.force_on_i.z;
                sums.elastic += out.elastic_energy;
                sums.normal_power += out.normal_dissipation;
                sums.friction_power += out.friction_dissipation;
                match wall {
                    Wall::Floor => contacts.floor += 1,
                    Wall::Ceiling => contacts.ceiling += 1,
                    _ => contacts.side += 1,
                }
            }
        }

        let d_contact = 2.0 * r;
        let d2_contact = d_contact * d_contact;
        for &(i, j) in self.neighbours.pairs() {
            let (i, j) = (i as usize, j as usize);
            let d = x[i] - x[j];
            let dist2 = d.norm_squared();
            if dist2 >= d2_contact {
                continue;
            }
            let dist = dist2.sqrt();
            let overlap = d_contact - dist;
            if overlap > p.max_overlap && worst.is_none() {
                worst = Some((i, Other::Particle(j), overlap));
            }
            let lever = p.lever(overlap);
            let k = ContactKinematics {
                overlap,
                normal: d / dist,
                relative_velocity: v[i] - v[j],
                spin_i: if ROTATION { w[i] } else { Vec3::zeros() },
                spin_j: if ROTATION { w[j] } else { Vec3::zeros() },
                lever_i: lever,
                lever_j: lever,
            };
            let out = if FRICTION {
                p.pp.evaluate(&k)
            } else {
                p.pp.evaluate_normal(&k)
            };
            self.force[i] += out.force_on_i;
            self.force[j] -= out.force_on_i;
            if ROTATION {
                self.torque[i] += out.torque_on_i;
                self.torque[j] += out.torque_on_j;
            }
            if FRICTION && coulomb_exceeded(&out, p.pp.mu) {
                contacts.coulomb_violations += 1;
            }
            sums.elastic += out.elastic_energy;
            sums.normal_power += out.normal_dissipation;
            sums.friction_power += out.friction_dissipation;
            contacts.particle_pairs += 1;
        }
        self.contacts = contacts;
        if let Some((particle, other, overlap)) = worst {
            return Err(StepError::Overlap {
                time_s: self.state.step as f64 * p.dt,
                particle,
                other,
                fraction_of_radius: overlap / r,
                limit: p.max_overlap_fraction,
            });
        }
        Ok(sums)
    }

    /// Energies held now (velocities at the full step), J.
    pub fn energies(&self) -> Energies {
        let p = &self.params;
        let s = &self.state;
        let mut e = Energies::default();
        for i in 0..s.positions.len() {
            e.kinetic_translational_j += 0.5 * p.mass * s.velocities[i].norm_squared();
            e.kinetic_rotational_j += 0.5 * p.inertia * s.spins[i].norm_squared();
            e.gravitational_j += p.mass * p.gravity * s.positions[i].z;
        }
        e.elastic_j = self.elastic;
        if p.motion == Motion::Coupled {
            let (u, _) = p.primary.base(self.time());
            e.box_kinetic_j = 0.5 * p.primary.mass_kg * s.box_v * s.box_v;
            e.spring_j = 0.5 * p.primary.stiffness_n_m * (s.box_z - u) * (s.box_z - u);
        }
        e
    }
}

/// |F_t| > μ|F_n| beyond round-off, compared on squares (no square root in the step loop).
#[inline(always)]
fn coulomb_exceeded(out: &crate::dem::contact::ContactForce, mu: f64) -> bool {
    let cap = mu * out.normal;
    out.tangential.norm_squared() > cap * cap * (1.0 + 1e-12)
}

#[derive(Default)]
struct Sums {
    f_part: f64,
    elastic: f64,
    normal_power: f64,
    friction_power: f64,
}

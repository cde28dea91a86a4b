//! The reference engine ([`ReferenceEngine`]): the deliberately simple DEM engine every
//! committed reference number rests on, and the oracle the fast engine (`dem::fast`) is
//! checked against. Its step: velocity Verlet (kick–drift–kick) for the grains' translation and
//! rotation and for the primary mass, all in one step (SPEC §3); or, when the scene asks for
//! it, Gear's predictor–corrector ([`Integrator::Gear`]), the higher-order scheme of the DEM
//! literature that the speed–accuracy chart (issue 7) sets against Verlet.

use crate::dem::contact::ContactKinematics;
use crate::dem::engine::{Bed, DemEngine};
use crate::dem::engine::{
    Carry, Contacts, GearHistory, Other, Params, ResumeError, State, StepError,
};
use crate::dem::ledger::{Energies, Flows};
use crate::dem::neighbours::SKIN_FRACTION;
use crate::dem::neighbours::{ListStatus, NeighbourList};
use crate::dem::walls::Wall;
use crate::dem::Vec3;
use crate::scene::{DampingVelocity, EngineKind, Integrator, Motion, Scene};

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

    fn from_history(g: &GearHistory, n: usize) -> Result<Gear, ResumeError> {
        if g.x.iter().chain(&g.w).any(|v| v.len() != n) {
            return Err(ResumeError {
                what: format!("the Gear history does not hold {n} grains"),
            });
        }
        let vec = |v: &Vec<[f64; 3]>| v.iter().map(|a| Vec3::new(a[0], a[1], a[2])).collect();
        Ok(Gear {
            x: [vec(&g.x[0]), vec(&g.x[1]), vec(&g.x[2])],
            w: [vec(&g.w[0]), vec(&g.w[1]), vec(&g.w[2])],
            z: g.z,
        })
    }
}

/// The reference engine: parameters, state, and the buffers the step reuses.
pub struct ReferenceEngine {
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

impl ReferenceEngine {
    /// Build the engine and evaluate the forces of the initial state.
    pub fn new(scene: &Scene, state: State) -> Result<ReferenceEngine, StepError> {
        let params = Params::from_scene(scene);
        let n = state.positions.len();
        let mut engine = ReferenceEngine {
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

    /// Continue a run from a state and its carry, without re-evaluating the forces.
    pub fn resume(
        scene: &Scene,
        state: State,
        carry: Carry,
    ) -> Result<ReferenceEngine, ResumeError> {
        let n = state.positions.len();
        if carry.force.len() != n || carry.torque.len() != n {
            return Err(ResumeError {
                what: format!(
                    "the carry holds forces for {} and torques for {} grains, the state {n}",
                    carry.force.len(),
                    carry.torque.len()
                ),
            });
        }
        let gear = match (&carry.gear, scene.run.integrator) {
            (Some(g), Integrator::Gear) => Some(Gear::from_history(g, n)?),
            (None, Integrator::Verlet) => None,
            _ => {
                return Err(ResumeError {
                    what: format!(
                        "the carry does not match the scene's integrator {:?}",
                        scene.run.integrator
                    ),
                })
            }
        };
        let params = Params::from_scene(scene);
        let vec = |a: &[f64; 3]| Vec3::new(a[0], a[1], a[2]);
        Ok(ReferenceEngine {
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
            ListStatus::NonFinite(particle) => {
                return Err(StepError::NonFinite {
                    time_s: t,
                    particle,
                })
            }
            ListStatus::Valid | ListStatus::Rebuilt => {}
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
        let (box_accel, damper_power, base_power) =
            p.primary_response(t, self.state.box_z, box_v_eval, sums.f_part);
        self.box_accel = box_accel;
        let new = [
            sums.normal_power,
            sums.friction_power,
            damper_power,
            base_power,
        ];
        self.flows.add_trapezoid(0.5 * p.dt, &self.powers, &new);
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
}

impl DemEngine for ReferenceEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Reference
    }

    fn params(&self) -> &Params {
        &self.params
    }

    fn step(&mut self) -> Result<(), StepError> {
        if self.gear.is_some() {
            return self.gear_step();
        }
        self.verlet_step()
    }

    fn steps(&self) -> u64 {
        self.state.step
    }

    fn box_motion(&self) -> (f64, f64) {
        (self.state.box_z, self.state.box_v)
    }

    fn len(&self) -> usize {
        self.state.positions.len()
    }

    fn state(&self) -> State {
        self.state.clone()
    }

    fn carry(&self) -> Carry {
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
            order: None,
        }
    }

    fn energies(&self) -> Energies {
        let s = &self.state;
        let grains = (0..s.positions.len()).map(|i| {
            let (v, w) = (s.velocities[i].norm_squared(), s.spins[i].norm_squared());
            (v, w, s.positions[i].z)
        });
        self.params
            .energies(grains, self.elastic, s.box_z, s.box_v, self.time())
    }

    fn flows(&self) -> &Flows {
        &self.flows
    }

    fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    fn particle_force_on_box(&self) -> f64 {
        self.f_part
    }

    fn bed(&self) -> Bed {
        let s = &self.state;
        let grains = s.positions.iter().zip(&s.velocities);
        Bed::of(self.params.radius, grains.map(|(x, v)| (x.z, v.z)))
    }

    fn neighbour_builds(&self) -> u64 {
        self.neighbours.builds()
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

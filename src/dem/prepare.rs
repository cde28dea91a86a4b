//! Preparation: a deterministic seeded filling and settling under gravity (issue 2, item 5).
//!
//! Spheres go on a cubic lattice of pitch 2.1 R from the floor up, each nudged by ±0.02 R
//! and given a random velocity of up to 0.05 m/s per component, then fall and settle in the
//! fixed box until the kinetic energy is below `prepare.settle_kinetic_energy_j` after at
//! least `prepare.settle_min_s`. With no tangential spring there is no static friction, so a
//! settled bed still creeps (SPEC §4): the criterion is an energy and a time, not "at rest".

use crate::dem::rng::SplitMix64;
use crate::dem::{State, StepError, Vec3};
use crate::scene::{EngineKind, Motion, Scene, LATTICE_PITCH_RADII};
use std::fmt;

/// Jitter of a lattice site, in radii (the pitch leaves 0.1 R between neighbours before it).
const JITTER: f64 = 0.02;
/// Largest initial velocity component, m/s.
const SPEED: f64 = 0.05;

/// Seeded initial positions and velocities, box at z = 0.
pub fn fill(scene: &Scene) -> State {
    let r = scene.particles.radius_m;
    let [nx, ny, _] = scene.lattice_counts();
    let pitch = LATTICE_PITCH_RADII * r;
    // Centre the lattice in x and y.
    let x0 = 0.5 * (scene.enclosure.lx_m - (nx - 1) as f64 * pitch);
    let y0 = 0.5 * (scene.enclosure.ly_m - (ny - 1) as f64 * pitch);
    let mut rng = SplitMix64::new(scene.prepare.seed);
    let mut positions = Vec::with_capacity(scene.particles.count);
    let mut velocities = Vec::with_capacity(scene.particles.count);
    for k in 0..scene.particles.count {
        let (a, b, c) = (k % nx, (k / nx) % ny, k / (nx * ny));
        let jitter = Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * (JITTER * r);
        positions.push(
            Vec3::new(
                x0 + a as f64 * pitch,
                y0 + b as f64 * pitch,
                r * 1.05 + c as f64 * pitch,
            ) + jitter,
        );
        velocities.push(Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * SPEED);
    }
    let mut s = State::at_rest(positions);
    s.velocities = velocities;
    s
}

/// What settling found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SettleReport {
    /// Simulated settling time, s.
    pub time_s: f64,
    /// Kinetic energy (translational + rotational) at the end, J.
    pub kinetic_energy_j: f64,
    /// Bed height 2 ⟨z⟩ above the floor (SPEC §4), m.
    pub bed_height_m: f64,
    /// Top of the highest grain above the floor, m.
    pub top_m: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SettleError {
    Step(StepError),
    NotSettled {
        after_s: f64,
        kinetic_energy_j: f64,
        threshold_j: f64,
    },
    /// The progress callback asked to stop (Ctrl-C, SIGTERM).
    Interrupted {
        at_s: f64,
    },
}

impl fmt::Display for SettleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettleError::Step(e) => write!(f, "while settling: {e}"),
            SettleError::Interrupted { at_s } => write!(f, "settling interrupted at t = {at_s:.4} s; nothing was cached"),
            SettleError::NotSettled { after_s, kinetic_energy_j, threshold_j } => write!(
                f,
                "bed not settled after prepare.settle_max_s = {after_s} s: kinetic energy \
                 {kinetic_energy_j:.3e} J is above prepare.settle_kinetic_energy_j = {threshold_j:.3e} J"
            ),
        }
    }
}

impl std::error::Error for SettleError {}

/// The scene used for settling: fixed box, the preparation time step.
pub fn settling_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.primary.motion = Motion::Fixed;
    s.run.dt_s = scene.prepare.dt_s;
    s
}

/// Fill and settle. `progress` is called every millisecond of simulated time with the time
/// and the kinetic energy, and returns whether to go on: it is where a driver shows progress
/// and passes on a Ctrl-C.
pub fn settle(
    scene: &Scene,
    mut progress: impl FnMut(f64, f64) -> bool,
) -> Result<(State, SettleReport), SettleError> {
    let s = settling_scene(scene);
    // The scene's engine (`run.engine`): the reference unless a scene asks for the fast one.
    let mut engine = crate::dem::select::build(&s, fill(&s)).map_err(SettleError::Step)?;
    let dt = s.run.dt_s;
    let check_every = ((1e-3 / dt).round() as u64).max(1);
    let max_steps = (s.prepare.settle_max_s / dt).ceil() as u64;
    let min_steps = (s.prepare.settle_min_s / dt).ceil() as u64;
    loop {
        for _ in 0..check_every {
            engine.step().map_err(SettleError::Step)?;
        }
        let e = engine.energies();
        let ke = e.kinetic_translational_j + e.kinetic_rotational_j;
        if !progress(engine.time(), ke) {
            return Err(SettleError::Interrupted {
                at_s: engine.time(),
            });
        }
        let n = engine.steps();
        if n >= min_steps && ke < s.prepare.settle_kinetic_energy_j {
            let mut state = engine.state();
            state.step = 0;
            let report = bed_report(&state, s.particles.radius_m, engine.time(), ke);
            return Ok((state, report));
        }
        if n >= max_steps {
            return Err(SettleError::NotSettled {
                after_s: s.prepare.settle_max_s,
                kinetic_energy_j: ke,
                threshold_j: s.prepare.settle_kinetic_energy_j,
            });
        }
    }
}

fn bed_report(state: &State, radius: f64, time_s: f64, ke: f64) -> SettleReport {
    let n = state.positions.len().max(1) as f64;
    let mean_z = state
        .positions
        .iter()
        .map(|p| p.z - state.box_z)
        .sum::<f64>()
        / n;
    let top = state
        .positions
        .iter()
        .map(|p| p.z - state.box_z + radius)
        .fold(0.0, f64::max);
    SettleReport {
        time_s,
        kinetic_energy_j: ke,
        bed_height_m: 2.0 * mean_z,
        top_m: top,
    }
}

/// Place a settled bed (prepared in a fixed box at z = 0) into a run of `scene`, at t = 0:
/// in coupled mode box and grains start at the static equilibrium with the grains' weight,
/// z₀ = −N m g / K, at rest; in prescribed mode the grains are carried to the box's initial
/// floor height A cos φ (the box velocity is imposed by the engine).
pub fn start_state(scene: &Scene, settled: &State) -> State {
    let mut s = settled.clone();
    s.step = 0;
    let z0 = match scene.primary.motion {
        Motion::Coupled if scene.primary.stiffness_n_m > 0.0 => {
            let weight =
                s.positions.len() as f64 * scene.particle_mass() * scene.physics.gravity_m_s2;
            -weight / scene.primary.stiffness_n_m
        }
        Motion::Prescribed => {
            scene.primary.prescribed_amplitude_m * scene.primary.prescribed_phase_rad.cos()
        }
        Motion::Coupled | Motion::Fixed => 0.0,
    };
    for p in &mut s.positions {
        p.z += z0 - settled.box_z;
    }
    s.box_z = z0;
    s.box_v = 0.0;
    s
}

/// [`start_state`], and on top of it, in coupled mode, the box and the grains moving together
/// on the steady state of the lumped system (eq. 4 with mass M + N m) at t = 0. The sweep
/// starts here: where the bed rides on the floor (low f) this is the steady state already,
/// and elsewhere the transient is only what the grains change, not the free vibration of the
/// primary system (decay time 2M/C = 0.62 s for the paper) that a start at rest excites.
pub fn lumped_start(scene: &Scene, settled: &State) -> State {
    let mut s = start_state(scene, settled);
    if scene.primary.motion != Motion::Coupled {
        return s;
    }
    let mut lumped = scene.primary_system();
    lumped.mass_kg += s.positions.len() as f64 * scene.particle_mass();
    let (z, v) = lumped.steady_state(0.0);
    for p in &mut s.positions {
        p.z += z;
    }
    for u in &mut s.velocities {
        u.z += v;
    }
    s.box_z += z;
    s.box_v = v;
    s
}

/// Hash of what the settled bed of `scene` depends on (not the excitation or the run): the
/// key of the settled-bed cache (`io::cache`). Here, beside the settling, because it depends
/// on the engine (its revision, and the engine kind).
pub fn preparation_hash(scene: &Scene) -> String {
    let key = (
        super::ENGINE_REVISION,
        &scene.particles,
        &scene.contact,
        &scene.enclosure,
        &scene.physics,
        &scene.prepare,
    );
    let text = serde_json::to_string(&key).expect("serialises");
    // Settling runs the scene's engine (`dem::prepare::settle`), so a bed the fast engine
    // settled has a key of its own; the reference's keys, and so its beds, are unchanged.
    let text = match scene.run.engine {
        EngineKind::Reference => text,
        other => format!("{text}|engine={}", other.name()),
    };
    format!("{:016x}", crate::scene::fnv1a(text.as_bytes()))
}

//! `pdamp sweep --estimate` (issue 17, item 2): what a sweep will cost before it runs. Per
//! frequency: the model `--model auto` would choose by its physics screen (`study::auto`; a
//! frequency that passes it still pays its proof run), the particle-steps, and the core-hours
//! predicted from a short probe of that frequency's throughput: [`PROBE_PERIODS`] forcing
//! period of DEM (within [`PROBE_MIN_S`]–[`PROBE_MAX_S`]) from the lumped steady state, timed
//! after [`WARMUP_PERIODS`] where the bed will leave the floor (it starts dense, the slowest
//! case, and loosens), so that the bed's state, and so its cost, is the steady one (a resting
//! bed, a hopping bed, a gas). Then the total, and the wall time on `jobs` cores here and as a
//! Slurm array of one task per frequency.

use crate::dem::prepare::lumped_start;
use crate::dem::State;
use crate::models::{lumped_acceleration_over_g, Model};
use crate::scene::Scene;
use crate::study::auto::{MARGIN, PROOF_PERIODS};
use crate::study::error::Error;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Time this thread has spent on a core (Linux: `/proc/thread-self/schedstat`, ns), else wall
/// time. A probe timed so is not slowed by other processes taking turns on its core (a build,
/// another sweep): core-hours are what it predicts. Measured here: wall-clock probes beside a
/// `cargo build` read up to 2.4× slow at single frequencies.
struct CoreClock {
    wall: Instant,
    core_ns: Option<u64>,
}

impl CoreClock {
    fn core_ns() -> Option<u64> {
        let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
        text.split_whitespace().next()?.parse().ok()
    }

    fn now() -> CoreClock {
        CoreClock {
            wall: Instant::now(),
            core_ns: Self::core_ns(),
        }
    }

    fn elapsed_s(&self) -> f64 {
        match (self.core_ns, Self::core_ns()) {
            (Some(a), Some(b)) if b > a => (b - a) as f64 * 1e-9,
            _ => self.wall.elapsed().as_secs_f64(),
        }
    }
}

/// Forcing periods of DEM a probe runs (within [`PROBE_MIN_S`]–[`PROBE_MAX_S`] simulated).
pub const PROBE_PERIODS: f64 = 1.0;
/// Longest probe, simulated s: below 5 Hz a period is long, and the resting bed's cost per
/// step does not change along it.
pub const PROBE_MAX_S: f64 = 0.2;
/// Forcing periods run before the probe is timed, where the bed will leave the floor.
pub const WARMUP_PERIODS: f64 = 3.0;
/// Shortest probe, simulated s: enough steps that a neighbour-list rebuild or a cache miss
/// does not dominate the timing.
pub const PROBE_MIN_S: f64 = 0.05;

/// One frequency's estimate.
#[derive(Clone, Debug, Serialize)]
pub struct FrequencyCost {
    pub frequency_hz: f64,
    /// What `--model auto` would run by its screen: "lumped" or "dem".
    pub auto_model: String,
    pub lumped_acceleration_g: f64,
    /// Particle-steps of the DEM run of this frequency.
    pub particle_steps: f64,
    /// The probe's throughput, particle-steps per second of one core.
    pub particle_steps_per_s: f64,
    /// Predicted core-hours with the DEM, and with `--model auto` (the proof run only, where
    /// the screen passes).
    pub dem_core_hours: f64,
    pub auto_core_hours: f64,
}

/// The estimate of a whole sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    pub frequencies: Vec<FrequencyCost>,
    pub dem_core_hours: f64,
    pub auto_core_hours: f64,
    pub jobs: usize,
    /// Wall hours on `jobs` cores (longest first, each to the earliest free core).
    pub dem_wall_hours: f64,
    pub auto_wall_hours: f64,
    /// Wall hours of a Slurm array with one task per frequency: its longest task.
    pub dem_array_wall_hours: f64,
    pub auto_array_wall_hours: f64,
}

/// Estimate a sweep of `scene` (run.duration_s and run.dt_s as the sweep will use them) over
/// `frequencies`, probing each on this core, starting from the settled `bed`.
pub fn estimate(
    scene: &Scene,
    bed: &State,
    frequencies: &[f64],
    jobs: usize,
    interrupt: &AtomicBool,
    mut progress: impl FnMut(usize, &FrequencyCost),
) -> Result<Estimate, Error> {
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let n = scene.particles.count as f64;
    let dt = scene.run.dt_s;
    let mut rows = Vec::new();
    for (k, &f) in frequencies.iter().enumerate() {
        if interrupt.load(Ordering::SeqCst) {
            return Err(Error::Interrupted("interrupted".into()));
        }
        let mut s = scene.clone();
        s.excitation.frequency_hz = f;
        let a_g = lumped_acceleration_over_g(
            &s.primary_system(),
            grains,
            s.omega(),
            s.physics.gravity_m_s2,
        );
        let probe_s = (PROBE_PERIODS / f).clamp(PROBE_MIN_S, PROBE_MAX_S);
        let probe_steps = (probe_s / dt).ceil() as u64;
        let lumped = a_g < MARGIN;
        let mut engine = crate::dem::select::build(&s, lumped_start(&s, bed))?;
        // A bed that will leave the floor starts the lumped state dense, the slowest case, and
        // loosens within a few periods: time it after those (a resting bed is typical at once).
        if !lumped {
            for _ in 0..(WARMUP_PERIODS / f / dt).ceil() as u64 {
                engine
                    .step()
                    .map_err(|e| Error::from(e).context(format!("{f} Hz probe")))?;
            }
        }
        let started = CoreClock::now();
        for _ in 0..probe_steps {
            engine
                .step()
                .map_err(|e| Error::from(e).context(format!("{f} Hz probe")))?;
        }
        let rate = n * probe_steps as f64 / started.elapsed_s().max(1e-9);
        let particle_steps = n * (s.run.duration_s / dt).round();
        let dem_hours = particle_steps / rate / 3600.0;
        let auto_hours = if lumped {
            n * (PROOF_PERIODS / f / dt).ceil() / rate / 3600.0
        } else {
            dem_hours
        };
        let row = FrequencyCost {
            frequency_hz: f,
            auto_model: if lumped { Model::Lumped } else { Model::Dem }
                .name()
                .into(),
            lumped_acceleration_g: a_g,
            particle_steps,
            particle_steps_per_s: rate,
            dem_core_hours: dem_hours,
            auto_core_hours: auto_hours,
        };
        progress(k, &row);
        rows.push(row);
    }
    let dem: Vec<f64> = rows.iter().map(|r| r.dem_core_hours).collect();
    let auto: Vec<f64> = rows.iter().map(|r| r.auto_core_hours).collect();
    let longest = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    Ok(Estimate {
        dem_core_hours: dem.iter().sum(),
        auto_core_hours: auto.iter().sum(),
        jobs,
        dem_wall_hours: makespan(&dem, jobs),
        auto_wall_hours: makespan(&auto, jobs),
        dem_array_wall_hours: longest(&dem),
        auto_array_wall_hours: longest(&auto),
        frequencies: rows,
    })
}

/// Wall time of `tasks` on `jobs` workers, longest first, each to the earliest free worker
/// (the sweep starts its frequencies in order; this is the schedule to plan with).
pub fn makespan(tasks: &[f64], jobs: usize) -> f64 {
    let mut sorted = tasks.to_vec();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let mut free = vec![0.0f64; jobs.max(1)];
    for t in sorted {
        let k = (0..free.len())
            .min_by(|&a, &b| free[a].total_cmp(&free[b]))
            .expect("at least one worker");
        free[k] += t;
    }
    free.into_iter().fold(0.0, f64::max)
}

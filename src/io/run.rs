//! The run driver: steps an engine, writes the time series and the summary, shows progress,
//! and stops cleanly on a guard, an I/O error or Ctrl-C, keeping what it wrote (issue 2,
//! items 8 and 11).

use crate::dem::observe::Sample;
use crate::dem::prepare::SettleReport;
use crate::dem::{Engine, State};
use crate::io::progress::Progress;
use crate::io::snapshot;
use crate::scene::Scene;
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Write a particle snapshot (CSV and VTK) every this many seconds of simulated time.
    pub snapshot_interval_s: Option<f64>,
    pub show_progress: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub pdamp_version: String,
    pub scene_hash: String,
    pub frequency_hz: f64,
    pub motion: String,
    pub particles: usize,
    pub dt_s: f64,
    pub duration_s: f64,
    pub settled: Option<SettleReport>,
    pub settled_from_cache: bool,
    pub steps: u64,
    pub simulated_s: f64,
    pub wall_time_s: f64,
    pub particle_steps_per_s: f64,
    /// Relative ledger residual at the end (see `dem::ledger::balance`).
    pub balance_residual_rel: f64,
    pub balance_residual_j: f64,
    /// Box amplitude, half peak-to-peak of z over the second half of the run, m.
    pub box_amplitude_half_pp_m: f64,
    /// Empty-box amplitude of eq. 4 at this frequency, m (coupled mode).
    pub empty_box_amplitude_m: f64,
    /// Mean power dissipated by the grains (normal + friction) over the second half, W.
    pub grain_dissipation_w: f64,
    pub complete: bool,
    pub stopped_because: Option<String>,
    pub files: Vec<String>,
}

/// Run `scene` from `state` for `scene.run.duration_s`, writing into `opts.out_dir`.
/// Returns the summary even when the run stops early (then `complete` is false); `Err` only
/// when the output directory itself cannot be made.
pub fn run(
    scene: &Scene,
    state: State,
    settled: Option<(SettleReport, bool)>,
    opts: &RunOptions,
    interrupt: &AtomicBool,
) -> Result<RunSummary, String> {
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|e| format!("cannot create {}: {e}", opts.out_dir.display()))?;
    let series_path = opts.out_dir.join("series.csv");
    let dt = scene.run.dt_s;
    let total_steps = (scene.run.duration_s / dt).round() as u64;
    let every = ((scene.run.output_interval_s / dt).round() as u64).max(1);
    let snap_every = opts
        .snapshot_interval_s
        .map(|s| ((s / dt).round() as u64).max(1));
    let n = state.positions.len();
    let sys = scene.primary_system();
    let mut summary = RunSummary {
        pdamp_version: env!("CARGO_PKG_VERSION").to_string(),
        scene_hash: scene.hash(),
        frequency_hz: scene.excitation.frequency_hz,
        motion: format!("{:?}", scene.primary.motion).to_lowercase(),
        particles: n,
        dt_s: dt,
        duration_s: scene.run.duration_s,
        settled: settled.map(|s| s.0),
        settled_from_cache: settled.map(|s| s.1).unwrap_or(false),
        steps: 0,
        simulated_s: 0.0,
        wall_time_s: 0.0,
        particle_steps_per_s: 0.0,
        balance_residual_rel: 0.0,
        balance_residual_j: 0.0,
        box_amplitude_half_pp_m: f64::NAN,
        empty_box_amplitude_m: sys.empty_amplitude(),
        grain_dissipation_w: f64::NAN,
        complete: false,
        stopped_because: None,
        files: vec!["series.csv".into(), "summary.json".into()],
    };

    let mut out = match File::create(&series_path) {
        Ok(f) => BufWriter::new(f),
        Err(e) => return Err(format!("cannot create {}: {e}", series_path.display())),
    };
    let started = Instant::now();
    let mut engine = match Engine::new(scene, state) {
        Ok(e) => e,
        Err(e) => {
            summary.stopped_because = Some(e.to_string());
            write_summary(&opts.out_dir, &summary);
            return Ok(summary);
        }
    };
    let start = engine.energies();
    let mut progress = Progress::new("run");
    let mut stats = SecondHalf::new(total_steps / 2);
    let mut stop: Option<String> = None;
    if let Err(e) =
        write_header(&mut out, scene).and_then(|_| write_row(&mut out, &engine.sample(&start)))
    {
        stop = Some(format!("cannot write {}: {e}", series_path.display()));
    }
    let mut last_flush = Instant::now();
    while stop.is_none() && engine.state.step < total_steps {
        if let Err(e) = engine.step() {
            stop = Some(e.to_string());
            break;
        }
        let k = engine.state.step;
        stats.observe(k, &engine);
        if k % every == 0 || k == total_steps {
            let row = engine.sample(&start);
            if let Err(e) = write_row(&mut out, &row) {
                stop = Some(format!("cannot write {}: {e}", series_path.display()));
                break;
            }
            if last_flush.elapsed().as_secs_f64() > 2.0 {
                let _ = out.flush();
                last_flush = Instant::now();
            }
            if interrupt.load(Ordering::SeqCst) {
                stop = Some(format!("interrupted at t = {:.6} s", engine.time()));
            }
            if opts.show_progress {
                progress.update(
                    k as f64 / total_steps.max(1) as f64,
                    &format!("t = {:.4} s", engine.time()),
                );
            }
        }
        if let Some(se) = snap_every {
            if k % se == 0 {
                if let Err(e) = write_snapshot(&opts.out_dir, &engine, k / se, &mut summary.files) {
                    stop = Some(e);
                }
            }
        }
    }
    if opts.show_progress {
        progress.finish();
    }
    if let Err(e) = out.flush() {
        stop.get_or_insert(format!("cannot write {}: {e}", series_path.display()));
    }
    let wall = started.elapsed().as_secs_f64();
    let last = engine.sample(&start);
    summary.steps = engine.state.step;
    summary.simulated_s = engine.time();
    summary.wall_time_s = wall;
    summary.particle_steps_per_s = if wall > 0.0 {
        (n as u64 * engine.state.step) as f64 / wall
    } else {
        0.0
    };
    summary.balance_residual_rel = last.balance.relative;
    summary.balance_residual_j = last.balance.residual_j;
    summary.box_amplitude_half_pp_m = stats.half_peak_to_peak();
    summary.grain_dissipation_w = stats.grain_power(&engine);
    summary.complete = stop.is_none();
    summary.stopped_because = stop;
    write_summary(&opts.out_dir, &summary);
    Ok(summary)
}

fn write_header(out: &mut impl Write, scene: &Scene) -> std::io::Result<()> {
    writeln!(
        out,
        "# pdamp {} scene {} f = {} Hz; SI units; columns as in README",
        env!("CARGO_PKG_VERSION"),
        scene.hash(),
        scene.excitation.frequency_hz
    )?;
    writeln!(out, "{}", Sample::COLUMNS.join(","))
}

fn write_row(out: &mut impl Write, s: &Sample) -> std::io::Result<()> {
    let v = s.values();
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.write_all(b",")?;
        }
        write!(out, "{x}")?;
    }
    out.write_all(b"\n")
}

fn write_snapshot(
    dir: &Path,
    engine: &Engine,
    index: u64,
    files: &mut Vec<String>,
) -> Result<(), String> {
    let t = engine.time();
    let csv_name = format!("snapshot-{index:06}.csv");
    let vtk_name = format!("snapshot-{index:06}.vtk");
    std::fs::write(dir.join(&csv_name), snapshot::csv(&engine.state, t))
        .map_err(|e| format!("cannot write {csv_name}: {e}"))?;
    std::fs::write(
        dir.join(&vtk_name),
        snapshot::vtk(&engine.state, t, engine.params.radius),
    )
    .map_err(|e| format!("cannot write {vtk_name}: {e}"))?;
    files.push(csv_name);
    files.push(vtk_name);
    Ok(())
}

pub fn write_summary(dir: &Path, summary: &RunSummary) {
    let text = serde_json::to_string_pretty(summary).expect("serialises");
    if let Err(e) = crate::io::write_atomic(&dir.join("summary.json"), text.as_bytes()) {
        eprintln!(
            "pdamp: cannot write {}: {e}",
            dir.join("summary.json").display()
        );
    }
}

/// Box extremes and grain dissipation over the second half of the run, seen every step.
struct SecondHalf {
    from_step: u64,
    z_min: f64,
    z_max: f64,
    dissipated_at_start: Option<(f64, f64)>,
}

impl SecondHalf {
    fn new(from_step: u64) -> Self {
        SecondHalf {
            from_step,
            z_min: f64::INFINITY,
            z_max: f64::NEG_INFINITY,
            dissipated_at_start: None,
        }
    }

    #[inline]
    fn observe(&mut self, step: u64, e: &Engine) {
        if step < self.from_step {
            return;
        }
        let z = e.state.box_z;
        self.z_min = self.z_min.min(z);
        self.z_max = self.z_max.max(z);
        if self.dissipated_at_start.is_none() {
            let f = e.flows();
            self.dissipated_at_start =
                Some((e.time(), f.normal_dissipated_j + f.friction_dissipated_j));
        }
    }

    fn half_peak_to_peak(&self) -> f64 {
        0.5 * (self.z_max - self.z_min)
    }

    fn grain_power(&self, e: &Engine) -> f64 {
        match self.dissipated_at_start {
            Some((t0, d0)) if e.time() > t0 => {
                let f = e.flows();
                (f.normal_dissipated_j + f.friction_dissipated_j - d0) / (e.time() - t0)
            }
            _ => f64::NAN,
        }
    }
}

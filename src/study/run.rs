//! The run driver: steps an engine, writes the time series and the summary, shows progress,
//! and stops cleanly on a guard, an I/O error or Ctrl-C, keeping what it wrote (issue 2,
//! items 8 and 11).

use crate::analysis::record::{Emitted, Recorder, Row};
use crate::dem::observe::{Sample, SecondHalf};
use crate::dem::prepare::SettleReport;
use crate::dem::DemEngine;
use crate::dem::State;
use crate::io::checkpoint::{self, Checkpoint, Driver};
use crate::io::progress::Progress;
use crate::io::record;
use crate::io::snapshot;
use crate::scene::Scene;
use crate::study::error::Error;
use serde::Serialize;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

#[derive(Default)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Write a particle snapshot (CSV and VTK) every this many seconds of simulated time.
    pub snapshot_interval_s: Option<f64>,
    pub show_progress: bool,
    /// Write `checkpoint.json` every this many seconds of simulated time, and when
    /// interrupted; `pdamp run --resume` continues from it.
    pub checkpoint_every_s: Option<f64>,
    /// Steps taken so far, for a caller that draws its own progress (the sweep).
    pub step_counter: Option<Arc<AtomicU64>>,
    /// Write only the compact record (`analysis::record`), no series.csv (`--record analysis`).
    pub record_only: bool,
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
    /// The step this invocation resumed from (`pdamp run --resume`), if it did.
    pub resumed_from_step: Option<u64>,
    pub steps: u64,
    pub simulated_s: f64,
    /// Wall time of this invocation, s.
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
) -> Result<RunSummary, Error> {
    std::fs::create_dir_all(&opts.out_dir).map_err(Error::io("cannot create", &opts.out_dir))?;
    let total_steps = total_steps(scene);
    let driven = scene.excitation.frequency_hz > 0.0;
    if opts.record_only && !driven {
        return Err(Error::option(
            "--record",
            "--record analysis needs a driven scene (excitation.frequency_hz > 0): the record \
             is kept per forcing period",
        ));
    }
    let mut files: Vec<String> = vec!["summary.json".into(), "scene.toml".into()];
    if !opts.record_only {
        files.push("series.csv".into());
    }
    if driven {
        for f in [
            record::PERIODS_FILE,
            record::RESAMPLED_FILE,
            record::TAIL_FILE,
            record::HEADER_FILE,
        ] {
            files.push(f.into());
        }
    }
    if opts.checkpoint_every_s.is_some() {
        files.push(checkpoint::FILE_NAME.into());
    }
    let mut summary = new_summary(scene, state.positions.len(), settled, files.clone());
    summary.stopped_because = Some("still running, or killed".into());
    write_summary(&opts.out_dir, &summary);
    let scene_file = opts.out_dir.join("scene.toml");
    crate::io::write_atomic(&scene_file, scene.to_toml().as_bytes())
        .map_err(Error::io("cannot write", &scene_file))?;
    let create = |name: &str| -> Result<Counting, Error> {
        let path = opts.out_dir.join(name);
        File::create(&path)
            .map(Counting::new)
            .map_err(Error::io("cannot create", &path))
    };
    let mut out = Outputs {
        series: if opts.record_only {
            None
        } else {
            Some(create("series.csv")?)
        },
        record: if driven {
            Some((
                create(record::PERIODS_FILE)?,
                create(record::RESAMPLED_FILE)?,
            ))
        } else {
            None
        },
    };
    let engine = match crate::dem::select::build(scene, state) {
        Ok(e) => e,
        Err(e) => {
            summary.stopped_because = Some(e.to_string());
            write_summary(&opts.out_dir, &summary);
            return Ok(summary);
        }
    };
    let start = engine.energies();
    let f_hz = scene.excitation.frequency_hz;
    let mut driver = Driver {
        start,
        stats: SecondHalf::new(total_steps / 2),
        series_bytes: 0,
        files,
        recorder: driven.then(|| Recorder::new(f_hz, output_interval(scene))),
        record_bytes: (0, 0),
        record_only: opts.record_only,
    };
    let hash = scene.hash();
    let mut stop = None;
    if let Some(series) = out.series.as_mut() {
        if let Err(e) = write_header(series, scene) {
            stop = Some(format!("cannot write series.csv: {e}"));
        }
    }
    if let (Some((periods, resampled)), Some(rec)) = (out.record.as_mut(), &driver.recorder) {
        let interval_s = rec.output_interval_s * rec.stride as f64;
        if let Err(e) = record::write_periods_header(periods, f_hz, &hash)
            .and_then(|_| record::write_resampled_header(resampled, f_hz, interval_s, &hash))
        {
            stop = Some(format!("cannot write the record: {e}"));
        }
    }
    if stop.is_none() {
        let first = engine.sample(&driver.start);
        if let Err(e) = out.write(&mut driver, &first) {
            stop = Some(e);
        }
    }
    Ok(drive(
        scene, engine, driver, out, summary, stop, opts, interrupt,
    ))
}

/// Output steps between two samples.
fn output_every(scene: &Scene) -> u64 {
    ((scene.run.output_interval_s / scene.run.dt_s).round() as u64).max(1)
}

/// Whether a run of `total` steps, sampling every `every`-th, takes an output sample after step
/// `k`: the rule `drive` applies.
fn is_sample_step(k: u64, every: u64, total: u64) -> bool {
    k.is_multiple_of(every) || k == total
}

/// The steps at which a run of `scene` takes its output samples: those `is_sample_step`
/// admits (every `output_every`-th from 0, and the last), enumerated without visiting each step.
pub fn sample_steps(scene: &Scene) -> impl Iterator<Item = u64> {
    steps_sampled(output_every(scene), total_steps(scene))
}

fn steps_sampled(every: u64, total: u64) -> impl Iterator<Item = u64> {
    (0..=total / every)
        .map(move |k| k * every)
        .chain((!total.is_multiple_of(every)).then_some(total))
}

/// Time between two output samples as the run takes them (a whole number of steps), s.
pub fn output_interval(scene: &Scene) -> f64 {
    output_every(scene) as f64 * scene.run.dt_s
}

/// The files a run appends to as it goes: the series (unless `--record analysis`) and the
/// compact record's period and resampled files (driven scenes).
struct Outputs {
    series: Option<Counting>,
    record: Option<(Counting, Counting)>,
}

impl Outputs {
    /// One output sample into the series and the record.
    fn write(&mut self, driver: &mut Driver, sample: &Sample) -> Result<(), String> {
        if let Some(series) = self.series.as_mut() {
            write_row(series, sample).map_err(|e| format!("cannot write series.csv: {e}"))?;
        }
        if let (Some(rec), Some(files)) = (driver.recorder.as_mut(), self.record.as_mut()) {
            let mut failed = None;
            rec.push(&record_row(sample), &mut |e| {
                if failed.is_none() {
                    failed = emit(files, e).err();
                }
            });
            if let Some(e) = failed {
                return Err(format!("cannot write the record: {e}"));
            }
        }
        Ok(())
    }

    fn each(&mut self) -> impl Iterator<Item = &mut Counting> {
        self.series
            .iter_mut()
            .chain(self.record.iter_mut().flat_map(|(a, b)| [a, b].into_iter()))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.each().try_for_each(|c| c.flush())
    }

    fn sync(&mut self) -> std::io::Result<()> {
        self.each().try_for_each(|c| c.sync())
    }
}

fn emit(files: &mut (Counting, Counting), e: Emitted) -> std::io::Result<()> {
    match e {
        Emitted::Period(p) => record::write_period(&mut files.0, &p),
        Emitted::Resampled(z_com) => record::write_resampled(&mut files.1, z_com),
    }
}

/// What the compact record reads of a sample.
fn record_row(s: &Sample) -> Row {
    Row {
        t: s.t,
        z: s.z,
        z_com: s.z_com,
        v_com: s.v_com,
        z_low: s.z_low,
        z_high: s.z_high,
        f_part: s.f_part,
        floor_contacts: s.floor_contacts as f64,
        ceiling_contacts: s.ceiling_contacts as f64,
        grain_dissipated_j: s.flows.normal_dissipated_j + s.flows.friction_dissipated_j,
    }
}

/// Continue the run in `dir` from its checkpoint. The rows series.csv holds beyond the
/// checkpoint are cut first, so the file ends up bit-identical to an uninterrupted run's.
pub fn resume(dir: &Path, opts: &RunOptions, interrupt: &AtomicBool) -> Result<RunSummary, Error> {
    let cp = checkpoint::read(dir)?;
    let cp_path = checkpoint::path_in(dir);
    let scene = Scene::from_toml(&cp.scene_toml)
        .map_err(|e| Error::from(e).context(format!("{}: its scene", cp_path.display())))?;
    if scene.hash() != cp.scene_hash {
        return Err(Error::malformed(
            &cp_path,
            format!("its scene does not hash to the recorded {}", cp.scene_hash),
        ));
    }
    // Each file the run appends to is cut back to its length at the checkpoint.
    let reopen = |name: &str, bytes: u64| -> Result<Counting, Error> {
        let path = dir.join(name);
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(Error::io("cannot open", &path))?;
        let len = file.metadata().map_err(Error::io("", &path))?.len();
        if len < bytes {
            return Err(Error::malformed(
                &path,
                format!(
                    "holds {len} bytes, fewer than the {bytes} the checkpoint wrote; it cannot \
                     be continued"
                ),
            ));
        }
        file.set_len(bytes)
            .map_err(Error::io("cannot truncate", &path))?;
        let mut out = Counting::new(file);
        out.seek_end().map_err(Error::io("", &path))?;
        Ok(out)
    };
    let d = &cp.driver;
    if d.recorder.is_some() {
        record::check_resumable(dir)?;
    }
    let out = Outputs {
        series: if d.record_only {
            None
        } else {
            Some(reopen("series.csv", d.series_bytes)?)
        },
        record: match d.recorder {
            Some(_) => Some((
                reopen(record::PERIODS_FILE, d.record_bytes.0)?,
                reopen(record::RESAMPLED_FILE, d.record_bytes.1)?,
            )),
            None => None,
        },
    };
    let state = cp.state();
    let settled = cp.settled.map(|r| (r, cp.settled_from_cache));
    let mut summary = new_summary(
        &scene,
        state.positions.len(),
        settled,
        cp.driver.files.clone(),
    );
    summary.resumed_from_step = Some(cp.step);
    let engine = crate::dem::select::resume(&scene, state, cp.carry.clone())?;
    let opts = RunOptions {
        out_dir: dir.to_path_buf(),
        snapshot_interval_s: cp.snapshot_interval_s,
        show_progress: opts.show_progress,
        checkpoint_every_s: Some(cp.checkpoint_every_s),
        step_counter: opts.step_counter.clone(),
        record_only: cp.driver.record_only,
    };
    Ok(drive(
        &scene, engine, cp.driver, out, summary, None, &opts, interrupt,
    ))
}

fn total_steps(scene: &Scene) -> u64 {
    (scene.run.duration_s / scene.run.dt_s).round() as u64
}

fn new_summary(
    scene: &Scene,
    n: usize,
    settled: Option<(SettleReport, bool)>,
    files: Vec<String>,
) -> RunSummary {
    RunSummary {
        pdamp_version: env!("CARGO_PKG_VERSION").to_string(),
        scene_hash: scene.hash(),
        frequency_hz: scene.excitation.frequency_hz,
        motion: format!("{:?}", scene.primary.motion).to_lowercase(),
        particles: n,
        dt_s: scene.run.dt_s,
        duration_s: scene.run.duration_s,
        settled: settled.map(|s| s.0),
        settled_from_cache: settled.map(|s| s.1).unwrap_or(false),
        resumed_from_step: None,
        steps: 0,
        simulated_s: 0.0,
        wall_time_s: 0.0,
        particle_steps_per_s: 0.0,
        balance_residual_rel: 0.0,
        balance_residual_j: 0.0,
        box_amplitude_half_pp_m: f64::NAN,
        empty_box_amplitude_m: scene.primary_system().empty_amplitude(),
        grain_dissipation_w: f64::NAN,
        complete: false,
        stopped_because: None,
        files,
    }
}

/// The last of a whole run's record: its last period, its tail and its header.
fn finish_record(
    scene: &Scene,
    driver: &mut Driver,
    out: &mut Outputs,
    out_dir: &Path,
) -> Result<(), String> {
    if let (Some(rec), Some(files)) = (driver.recorder.take(), out.record.as_mut()) {
        let (f_hz, h, stride, quiet) = (
            rec.frequency_hz,
            rec.output_interval_s,
            rec.stride,
            rec.quiet,
        );
        let mut failed = None;
        let tail = rec.finish(&mut |e| {
            if failed.is_none() {
                failed = emit(files, e).err();
            }
        });
        return match failed {
            Some(e) => Err(format!("cannot write the record: {e}")),
            None => files
                .0
                .flush()
                .and_then(|_| files.1.flush())
                .map_err(|e| format!("cannot write the record: {e}"))
                .and_then(|_| count_rows(out_dir))
                .and_then(|(periods, resampled)| {
                    record::finish(
                        out_dir,
                        &record::header(
                            &scene.hash(),
                            f_hz,
                            h,
                            stride,
                            quiet,
                            periods,
                            resampled,
                            tail.len(),
                        ),
                        &tail,
                    )
                    .map_err(String::from)
                }),
        };
    }
    Ok(())
}

/// After a failed write (a full disk, a file-size limit) that can leave half a row: the
/// run's files cut back to whole rows, so that what was written stays readable (issue 8,
/// item 3).
fn trim_to_whole_rows_in(out_dir: &Path) {
    for path in [
        out_dir.join("series.csv"),
        out_dir.join(record::PERIODS_FILE),
        out_dir.join(record::RESAMPLED_FILE),
    ] {
        if path.exists() {
            if let Err(e) = trim_to_whole_rows(&path) {
                eprintln!("pdamp: {}: {e}", path.display());
            }
        }
    }
}

/// The step loop of a fresh or a resumed run.
#[allow(clippy::too_many_arguments)]
fn drive(
    scene: &Scene,
    mut engine: Box<dyn DemEngine>,
    mut driver: Driver,
    mut out: Outputs,
    mut summary: RunSummary,
    mut stop: Option<String>,
    opts: &RunOptions,
    interrupt: &AtomicBool,
) -> RunSummary {
    let dt = scene.run.dt_s;
    let total_steps = total_steps(scene);
    let every = output_every(scene);
    let per = |s: Option<f64>| s.map(|s| ((s / dt).round() as u64).max(1));
    let snap_every = per(opts.snapshot_interval_s);
    let checkpoint_every = per(opts.checkpoint_every_s);
    let n = engine.len();
    let first_step = engine.steps();
    let started = Instant::now();
    let mut progress = Progress::new("run");
    let mut last_flush = Instant::now();
    let settled = summary.settled.map(|r| (r, summary.settled_from_cache));
    let save =
        |engine: &dyn DemEngine, driver: &mut Driver, out: &mut Outputs| -> Result<(), String> {
            out.sync()
                .map_err(|e| format!("cannot write the run's files: {e}"))?;
            driver.series_bytes = out.series.as_ref().map_or(0, |c| c.bytes);
            driver.record_bytes = out
                .record
                .as_ref()
                .map_or((0, 0), |(a, b)| (a.bytes, b.bytes));
            let cp = Checkpoint::new(
                scene.to_toml(),
                scene.hash(),
                opts.snapshot_interval_s,
                opts.checkpoint_every_s.unwrap_or(0.0),
                settled,
                &engine.state(),
                engine.carry(),
                driver.clone(),
            );
            checkpoint::write(&opts.out_dir, &cp).map_err(String::from)
        };
    while stop.is_none() && engine.steps() < total_steps {
        if let Err(e) = engine.step() {
            stop = Some(e.to_string());
            break;
        }
        let k = engine.steps();
        driver
            .stats
            .observe(k, engine.box_motion().0, engine.flows(), engine.time());
        if is_sample_step(k, every, total_steps) {
            let row = engine.sample(&driver.start);
            if let Err(e) = out.write(&mut driver, &row) {
                stop = Some(e);
                break;
            }
            if last_flush.elapsed().as_secs_f64() > 2.0 {
                let _ = out.flush();
                last_flush = Instant::now();
            }
            if let Some(c) = &opts.step_counter {
                c.store(k, Ordering::Relaxed);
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
            if k.is_multiple_of(se) {
                if let Err(e) = write_snapshot(&opts.out_dir, &*engine, k / se, &mut driver.files) {
                    stop = Some(e);
                }
            }
        }
        let interrupted = stop.is_some() && interrupt.load(Ordering::SeqCst);
        if let Some(ce) = checkpoint_every {
            if (k.is_multiple_of(ce) || interrupted) && k < total_steps {
                if let Err(e) = save(&*engine, &mut driver, &mut out) {
                    stop.get_or_insert(e);
                } else {
                    summary.steps = k;
                    summary.simulated_s = engine.time();
                    summary.stopped_because = Some(format!(
                        "{}; checkpoint at t = {:.6} s: `pdamp run --resume {}` continues",
                        stop.as_deref().unwrap_or("still running, or killed"),
                        engine.time(),
                        crate::io::shell::path_arg(&opts.out_dir)
                    ));
                    write_summary(&opts.out_dir, &summary);
                }
            }
        }
    }
    if opts.show_progress {
        progress.finish();
    }
    if stop.is_none() {
        if let Err(e) = finish_record(scene, &mut driver, &mut out, &opts.out_dir) {
            stop = Some(e);
        }
    }
    if let Err(e) = out.flush() {
        stop.get_or_insert(format!("cannot write the run's files: {e}"));
    }
    // Closed here, before any trim: a later drop would try the unwritten rows again.
    drop(out);
    if stop
        .as_deref()
        .is_some_and(|s| s.starts_with("cannot write"))
    {
        trim_to_whole_rows_in(&opts.out_dir);
    }
    let wall = started.elapsed().as_secs_f64();
    let last = engine.sample(&driver.start);
    let steps_here = engine.steps() - first_step;
    summary.steps = engine.steps();
    summary.simulated_s = engine.time();
    summary.wall_time_s = wall;
    summary.particle_steps_per_s = if wall > 0.0 {
        (n as u64 * steps_here) as f64 / wall
    } else {
        0.0
    };
    summary.balance_residual_rel = last.balance.relative;
    summary.balance_residual_j = last.balance.residual_j;
    summary.box_amplitude_half_pp_m = driver.stats.half_peak_to_peak();
    summary.grain_dissipation_w = driver.stats.grain_power(engine.time(), engine.flows());
    summary.files = driver.files.clone();
    summary.complete = stop.is_none();
    if summary.complete && checkpoint_every.is_some() {
        // A complete run has nothing to resume; its checkpoint would only mislead.
        let _ = std::fs::remove_file(checkpoint::path_in(&opts.out_dir));
        summary.files.retain(|f| f != checkpoint::FILE_NAME);
    }
    if let (Some(why), Some(_)) = (&stop, checkpoint_every) {
        if checkpoint::path_in(&opts.out_dir).exists() && !why.contains("checkpoint") {
            stop = Some(format!(
                "{why}; the last checkpoint is kept: `pdamp run --resume {}` continues from it",
                opts.out_dir.display()
            ));
        }
    }
    summary.stopped_because = stop;
    write_summary(&opts.out_dir, &summary);
    summary
}

/// The series file with a count of the bytes written, so that a checkpoint can say where the
/// file ended.
struct Counting {
    inner: BufWriter<File>,
    bytes: u64,
}

impl Counting {
    fn new(file: File) -> Counting {
        Counting {
            inner: BufWriter::new(file),
            bytes: 0,
        }
    }

    fn seek_end(&mut self) -> std::io::Result<()> {
        use std::io::Seek;
        self.bytes = self.inner.get_mut().seek(std::io::SeekFrom::End(0))?;
        Ok(())
    }

    fn sync(&mut self) -> std::io::Result<()> {
        self.inner.flush()?;
        self.inner.get_ref().sync_data()
    }
}

impl Write for Counting {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The data rows of the record's two streamed files (for the header).
fn count_rows(dir: &Path) -> Result<(usize, usize), String> {
    let count = |name: &str| -> Result<usize, String> {
        let path = dir.join(name);
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        // Less the column-name line; comments start with '#'.
        Ok(text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .count()
            .saturating_sub(1))
    };
    Ok((count(record::PERIODS_FILE)?, count(record::RESAMPLED_FILE)?))
}

/// Cut a text file after its last newline (no-op when it already ends with one).
fn trim_to_whole_rows(path: &Path) -> std::io::Result<()> {
    let bytes = std::fs::read(path)?;
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
    if keep < bytes.len() {
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)?
            .set_len(keep as u64)?;
    }
    Ok(())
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
    engine: &dyn DemEngine,
    index: u64,
    files: &mut Vec<String>,
) -> Result<(), String> {
    let t = engine.time();
    let csv_name = format!("snapshot-{index:06}.csv");
    let vtk_name = format!("snapshot-{index:06}.vtk");
    let state = engine.state();
    std::fs::write(dir.join(&csv_name), snapshot::csv(&state, t))
        .map_err(|e| format!("cannot write {csv_name}: {e}"))?;
    std::fs::write(
        dir.join(&vtk_name),
        snapshot::vtk(&state, t, engine.params().radius),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The enumeration of the sample steps and the step loop's rule are one rule: for every
    /// interval and length, the steps enumerated are exactly the steps the rule admits.
    #[test]
    fn the_sample_steps_enumerated_are_those_the_step_loop_samples() {
        for every in 1..=7 {
            for total in 0..=40 {
                let enumerated: Vec<u64> = steps_sampled(every, total).collect();
                let admitted: Vec<u64> = (0..=total)
                    .filter(|&k| is_sample_step(k, every, total))
                    .collect();
                assert_eq!(enumerated, admitted, "every {every}, total {total}");
            }
        }
    }
}

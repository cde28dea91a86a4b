//! The frequency sweep (issue 6): one coupled run per frequency, all from the same settled bed,
//! in parallel, each into its own directory. A run writes into `f-XXX.XXXHz.partial/` and is
//! renamed to `f-XXX.XXXHz/` once complete and analysed, so a finished directory is always
//! whole. `plan.json` pins the scene and the parameters: rerunning skips what is done, redoes
//! (or, with checkpoints, resumes) the rest, and refuses to mix in runs of another plan.
//! Every run starts on the lumped steady state ([`prepare::lumped_start`]), or, with
//! [`Start::Rest`], at rest on the settled bed (the paper's start, presumably: issue 16, item 5).
//! The same plan runs on a cluster as a Slurm job array ([`slurm_script`]), one task per
//! frequency; [`collect`] merges whatever has finished.

use crate::analysis::frf::{self, FitMode, FrfFit, FrfModel, Weighting};
use crate::analysis::record::{self, Record};
use crate::analysis::response::{self, Response, Setting};
use crate::dem::prepare::{self, SettleReport};
use crate::dem::State;
use crate::io::lock;
use crate::io::series::{Column, Table};
use crate::io::FileError;
use crate::models::Model;
use crate::scene::{fnv1a, Scene};
use crate::study::error::Error;
use crate::study::run::{self, RunOptions};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

const FORMAT: &str = "pdamp-sweep 1";
pub const PLAN_FILE: &str = "plan.json";

/// What a sweep is: the scene (its frequency is replaced by each of the list), the list, and
/// how the steady state is analysed. Two plans with the same key give the same results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    pub pdamp_version: String,
    pub engine_revision: u32,
    pub scene_toml: String,
    /// Hash of the scene with the frequency set to 0 (the sweep's identity).
    pub scene_key: String,
    pub frequencies_hz: Vec<f64>,
    pub transient_s: f64,
    pub checkpoint_every_s: Option<f64>,
    /// `dem` or `auto` (per frequency the lumped model where the bed rests, `study::auto`).
    #[serde(default)]
    pub model: Model,
    /// Keep only the compact record of each run, no series.csv (`--record analysis`). Not
    /// part of what decides the results: the analysis reads the record either way.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub record_only: bool,
    /// Where each run starts (left out of the file at its default, so the plans written before
    /// it keep their bytes).
    #[serde(default, skip_serializing_if = "Start::is_lumped")]
    pub start: Start,
}

/// The start of a sweep's runs (`--start`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// On the lumped steady state: the box and the resting bed moving as one mass
    /// (`prepare::lumped_start`), so the primary system's transient is short.
    #[default]
    Lumped,
    /// The box at rest at its static position with the settled bed, the base starting at t = 0
    /// (`prepare::start_state`).
    Rest,
}

impl Start {
    fn is_lumped(&self) -> bool {
        *self == Start::Lumped
    }

    pub fn name(&self) -> &'static str {
        match self {
            Start::Lumped => "lumped",
            Start::Rest => "rest",
        }
    }

    /// The state a run of `scene` starts from, with the settled bed `bed`.
    pub fn state(&self, scene: &Scene, bed: &State) -> State {
        match self {
            Start::Lumped => prepare::lumped_start(scene, bed),
            Start::Rest => prepare::start_state(scene, bed),
        }
    }
}

impl Plan {
    pub fn new(
        scene: &Scene,
        frequencies_hz: Vec<f64>,
        transient_s: f64,
        checkpoint_every_s: Option<f64>,
    ) -> Result<Plan, Error> {
        if frequencies_hz.is_empty() {
            return Err(Error::option("--freqs", "--freqs: no frequencies"));
        }
        if !(transient_s >= 0.0 && transient_s < scene.run.duration_s) {
            return Err(Error::option(
                "--transient",
                format!(
                    "--transient {transient_s} s must be ≥ 0 and shorter than the run ({} s)",
                    scene.run.duration_s
                ),
            ));
        }
        for &f in &frequencies_hz {
            crate::analysis::response::check_window(
                f,
                scene.run.duration_s,
                transient_s,
                scene.run.output_interval_s,
            )?;
        }
        let mut base = scene.clone();
        base.excitation.frequency_hz = 0.0;
        Ok(Plan {
            format: FORMAT.into(),
            pdamp_version: env!("CARGO_PKG_VERSION").into(),
            engine_revision: crate::dem::ENGINE_REVISION,
            scene_key: format!("{:016x}", fnv1a(base.to_toml().as_bytes())),
            scene_toml: scene.to_toml(),
            frequencies_hz,
            transient_s,
            checkpoint_every_s,
            model: Model::Dem,
            record_only: false,
            start: Start::Lumped,
        })
    }

    /// The same plan run with `model` (`dem` or `auto`).
    pub fn with_model(mut self, model: Model) -> Result<Plan, Error> {
        if !matches!(model, Model::Dem | Model::Auto) {
            return Err(Error::option(
                "--model",
                format!("a DEM sweep runs --model dem or auto, not {}", model.name()),
            ));
        }
        self.model = model;
        Ok(self)
    }

    pub fn scene(&self) -> Result<Scene, Error> {
        Scene::from_toml(&self.scene_toml)
            .map_err(|e| Error::from(e).context(format!("{PLAN_FILE}: its scene")))
    }

    /// The scene of one frequency of the sweep.
    pub fn scene_at(&self, f_hz: f64) -> Result<Scene, Error> {
        let mut s = self.scene()?;
        s.excitation.frequency_hz = f_hz;
        Ok(s)
    }

    /// How this plan differs from `other` in what decides the results (None: it does not).
    fn conflict(&self, other: &Plan) -> Option<String> {
        if self.scene_key != other.scene_key {
            return Some(format!(
                "another scene (key {} here, {} in the directory)",
                self.scene_key, other.scene_key
            ));
        }
        if self.transient_s != other.transient_s {
            return Some(format!(
                "another --transient ({} s here, {} s there)",
                self.transient_s, other.transient_s
            ));
        }
        if self.model != other.model {
            return Some(format!(
                "another --model ({} here, {} there)",
                self.model.name(),
                other.model.name()
            ));
        }
        if self.start != other.start {
            return Some(format!(
                "another --start ({} here, {} there)",
                self.start.name(),
                other.start.name()
            ));
        }
        if self.engine_revision != other.engine_revision
            || self.pdamp_version != other.pdamp_version
        {
            return Some(format!(
                "another pdamp (engine revision {} here, {} there)",
                self.engine_revision, other.engine_revision
            ));
        }
        None
    }
}

/// "0.5:30:0.5" (from:to:step, both ends included), "5.5,14.5", or both: "1:30:1,5.5,10.5".
/// Sorted, duplicates (within 1 µHz) removed.
pub fn parse_frequencies(spec: &str) -> Result<Vec<f64>, Error> {
    let bad = |message: String| Error::option("--freqs", message);
    let num = |s: &str| -> Result<f64, Error> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("--freqs: {s:?} is not a number")))?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(bad(format!("--freqs: {s:?} must be a frequency > 0 Hz")))
        }
    };
    let mut out = Vec::new();
    for part in spec.split(',').filter(|p| !p.trim().is_empty()) {
        let fields: Vec<&str> = part.split(':').collect();
        match fields.as_slice() {
            [one] => out.push(num(one)?),
            [a, b, step] => {
                let (a, b, step) = (num(a)?, num(b)?, num(step)?);
                if b < a {
                    return Err(bad(format!("--freqs: {part:?} runs backwards")));
                }
                let n = ((b - a) / step + 1e-9).floor() as usize;
                if n > 100_000 {
                    return Err(bad(format!("--freqs: {part:?} gives {n} frequencies")));
                }
                // f = a + k·step, not an accumulated sum, so 0.5:30:0.5 gives 30 exactly.
                out.extend((0..=n).map(|k| a + k as f64 * step));
            }
            _ => {
                return Err(bad(format!(
                    "--freqs: {part:?} is neither a frequency nor from:to:step"
                )))
            }
        }
    }
    out.sort_by(|a, b| a.total_cmp(b));
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    if out.is_empty() {
        return Err(bad("--freqs: no frequencies".into()));
    }
    Ok(out)
}

/// Directory of one frequency: `f-014.500Hz`.
pub fn dir_name(f_hz: f64) -> String {
    format!("f-{f_hz:07.3}Hz")
}

/// Create `out` with `plan.json`, or check that the plan already there is the same sweep.
/// A plan with more (or other) frequencies but the same key is merged: the list grows.
pub fn open(out: &Path, plan: &Plan) -> Result<Plan, Error> {
    std::fs::create_dir_all(out).map_err(Error::io("cannot create", out))?;
    let path = out.join(PLAN_FILE);
    let merged = match read_plan(out) {
        Ok(old) => {
            if let Some(why) = plan.conflict(&old) {
                return Err(Error::option(
                    "--out",
                    format!(
                        "{} holds a sweep of {why}; use another --out, or remove it",
                        out.display()
                    ),
                ));
            }
            let mut m = old.clone();
            m.frequencies_hz.extend(&plan.frequencies_hz);
            m.frequencies_hz.sort_by(|a, b| a.total_cmp(b));
            m.frequencies_hz.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
            m.checkpoint_every_s = plan.checkpoint_every_s;
            m.record_only = plan.record_only;
            m
        }
        Err(_) if !path.exists() => plan.clone(),
        Err(e) => return Err(e),
    };
    crate::io::write_atomic(
        &path,
        serde_json::to_string_pretty(&merged)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(Error::io("cannot write", &path))?;
    Ok(merged)
}

pub fn read_plan(out: &Path) -> Result<Plan, Error> {
    let path = out.join(PLAN_FILE);
    let text = std::fs::read_to_string(&path).map_err(Error::io("", &path))?;
    let plan: Plan = serde_json::from_str(&text)
        .map_err(|e| Error::malformed(&path, format!("not a pdamp sweep plan ({e})")))?;
    if plan.format != FORMAT {
        return Err(Error::malformed(
            &path,
            format!("format {:?}, expected {FORMAT:?}", plan.format),
        ));
    }
    Ok(plan)
}

/// What became of one frequency.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Complete already (from an earlier invocation).
    Skipped,
    Done(Box<Response>),
    /// The run or its analysis failed; the partial directory is kept.
    Failed(Error),
    /// Stopped by a signal; resumable if checkpoints were on.
    Interrupted(String),
    /// Another live process is running this frequency (its lock says who); left to it.
    Busy(String),
}

/// The settled bed every frequency starts from.
pub struct SettledBed {
    pub state: State,
    pub report: SettleReport,
    pub from_cache: bool,
}

/// Where a frequency's run is written until it is complete and analysed.
fn partial_dir(out: &Path, f_hz: f64) -> PathBuf {
    out.join(format!("{}.partial", dir_name(f_hz)))
}

/// Why a frequency failed, kept in its partial directory so that `collect` (and a rerun's
/// list of what is missing) reports it as failed with its message, not as "not started".
pub const FAILED_FILE: &str = "failed.txt";

/// Run (or resume, or skip) one frequency of `plan` in `out`.
pub fn run_frequency(
    plan: &Plan,
    f_hz: f64,
    bed: &SettledBed,
    out: &Path,
    interrupt: &AtomicBool,
    steps: Option<Arc<AtomicU64>>,
) -> Outcome {
    // A retry starts without the last failure's reason, which must not outlive it (nor be
    // promoted with a resumed partial directory into the finished one).
    let _ = std::fs::remove_file(partial_dir(out, f_hz).join(FAILED_FILE));
    let outcome = attempt_frequency(plan, f_hz, bed, out, interrupt, steps);
    if let Outcome::Failed(why) = &outcome {
        let partial = partial_dir(out, f_hz);
        if partial.is_dir() {
            // Best effort: the failure is also printed; a marker that cannot be written
            // leaves collect saying "started, not finished".
            let _ =
                crate::io::write_atomic(&partial.join(FAILED_FILE), format!("{why}\n").as_bytes());
        }
    }
    outcome
}

fn attempt_frequency(
    plan: &Plan,
    f_hz: f64,
    bed: &SettledBed,
    out: &Path,
    interrupt: &AtomicBool,
    steps: Option<Arc<AtomicU64>>,
) -> Outcome {
    let done = out.join(dir_name(f_hz));
    // A finished frequency whose analysis does not read back (cut, edited) is redone.
    if read_analysis(&done).is_ok() {
        return Outcome::Skipped;
    }
    let partial = partial_dir(out, f_hz);
    // One writer per frequency: two sweeps on one --out, a rerun of a sweep still running, or
    // a requeued Slurm task beside its first copy would interleave rows in one series.csv.
    let _lock = match lock::acquire(&out.join(format!("{}.lock", dir_name(f_hz)))) {
        Ok(lock::Attempt::Taken { lock, took_over }) => {
            if let Some(dead) = took_over {
                eprintln!(
                    "pdamp sweep: {f_hz} Hz: taking over the lock of {}, which is no longer running",
                    dead.describe()
                );
            }
            lock
        }
        Ok(lock::Attempt::Busy(holder)) => {
            return Outcome::Busy(format!("running in {}", holder.describe()))
        }
        Err(e) => return Outcome::Failed(e.into()),
    };
    // The holder before us may have finished it meanwhile.
    if read_analysis(&done).is_ok() {
        return Outcome::Skipped;
    }
    let scene = match plan.scene_at(f_hz) {
        Ok(s) => s,
        Err(e) => return Outcome::Failed(e),
    };
    let mut model_reason = String::new();
    if plan.model == Model::Auto {
        match crate::study::auto::choose(&scene, &bed.state, interrupt) {
            Ok(c) if c.model == Model::Lumped => {
                return finish_lumped(&scene, &bed.state, f_hz, &c, &partial, &done);
            }
            Ok(c) => model_reason = c.reason,
            Err(e) if interrupt.load(Ordering::SeqCst) => {
                return Outcome::Interrupted(e.to_string())
            }
            Err(e) => return Outcome::Failed(e),
        }
    }
    let opts = RunOptions {
        out_dir: partial.clone(),
        checkpoint_every_s: plan.checkpoint_every_s,
        step_counter: steps,
        record_only: plan.record_only,
        ..Default::default()
    };
    let resumable = plan.checkpoint_every_s.is_some()
        && crate::io::checkpoint::read(&partial).is_ok_and(|cp| cp.scene_hash == scene.hash());
    let summary = if resumable {
        run::resume(&partial, &opts, interrupt)
    } else {
        let _ = std::fs::remove_dir_all(&partial);
        let start = plan.start.state(&scene, &bed.state);
        run::run(
            &scene,
            start,
            Some((bed.report, bed.from_cache)),
            &opts,
            interrupt,
        )
    };
    let summary = match summary {
        Ok(s) => s,
        Err(e) => return Outcome::Failed(e),
    };
    if !summary.complete {
        let why = summary.stopped_because.unwrap_or_default();
        return if interrupt.load(Ordering::SeqCst) {
            Outcome::Interrupted(why)
        } else {
            Outcome::Failed(Error::Stopped(why))
        };
    }
    let mut response = match analyse_dir(&partial, plan, f_hz) {
        Ok(r) => r,
        Err(e) => return Outcome::Failed(e.context("analysis")),
    };
    response.model_reason = model_reason;
    if let Err(e) = write_analysis(&partial, &response) {
        return Outcome::Failed(e);
    }
    promote(&partial, &done, response)
}

/// A finished and analysed `partial` directory renamed to `done`: the frequency is complete.
fn promote(partial: &Path, done: &Path, response: Response) -> Outcome {
    let _ = std::fs::remove_dir_all(done);
    if let Err(e) = std::fs::rename(partial, done) {
        return Outcome::Failed(
            Error::io("cannot rename", partial)(e).context(format!("to {}", done.display())),
        );
    }
    Outcome::Done(Box::new(response))
}

/// A frequency `--model auto` gave to the lumped model: its analysis (the model's closed form),
/// a summary and the compact record of its motion (`auto::lumped_rows`, which the figures
/// draw), written and renamed as a DEM frequency's are.
fn finish_lumped(
    scene: &Scene,
    bed: &State,
    f_hz: f64,
    choice: &crate::study::auto::ModelChoice,
    partial: &Path,
    done: &Path,
) -> Outcome {
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let omega = scene.omega();
    let phase = crate::models::lumped_phase(&scene.primary_system(), grains, omega);
    let response = response::lumped(f_hz, choice.x_lumped_m, phase, grains, &choice.reason);
    let summary = serde_json::json!({
        "model": "lumped",
        "model_reason": choice.reason,
        "frequency_hz": f_hz,
        "empty_box_amplitude_m": scene.primary_system().empty_amplitude(),
        "balance_residual_rel": 0.0,
        "wall_time_s": 0.0,
        "particle_steps_per_s": 0.0,
        "proof_particle_steps": choice.proof_particle_steps,
        "complete": true,
    });
    let _ = std::fs::remove_dir_all(partial);
    let summary_file = partial.join("summary.json");
    let written = std::fs::create_dir_all(partial)
        .map_err(Error::io("cannot create", partial))
        .and_then(|_| {
            crate::io::write_atomic(
                &summary_file,
                serde_json::to_string_pretty(&summary)
                    .expect("serialises")
                    .as_bytes(),
            )
            .map_err(Error::io("cannot write", &summary_file))
        })
        .and_then(|_| {
            let rows = crate::study::auto::lumped_rows(scene, bed)?;
            let record = Record::compact(f_hz, run::output_interval(scene), rows);
            Ok(crate::io::record::write(partial, &record, &scene.hash())?)
        })
        .and_then(|_| write_analysis(partial, &response));
    if let Err(e) = written {
        return Outcome::Failed(e);
    }
    promote(partial, done, response)
}

/// The steady-state analysis of the run in `dir` (issue 6, item 3) from its compact record,
/// or, in a directory written before the record existed, from its series compacted here.
pub fn analyse_dir(dir: &Path, plan: &Plan, f_hz: f64) -> Result<Response, Error> {
    let scene = plan.scene_at(f_hz)?;
    let record = read_record(dir, &scene)?;
    let setting = Setting {
        frequency_hz: f_hz,
        transient_s: plan.transient_s,
        stiffness_n_m: scene.primary.stiffness_n_m,
    };
    Ok(response::analyse_record(&record, &setting)?)
}

/// The compact record of the run of `scene` in `dir`: its record files, or its series.csv
/// compacted (the same record: `tests/record.rs`).
pub fn read_record(dir: &Path, scene: &Scene) -> Result<Record, Error> {
    if crate::io::record::exists(dir) {
        return Ok(crate::io::record::read(dir)?);
    }
    if !dir.join("series.csv").exists() {
        return Err(Error::malformed(
            dir,
            "neither a compact record nor a series.csv (a frequency the lumped model ran \
             before pdamp kept its record: remove the directory and rerun `pdamp sweep` for it)",
        ));
    }
    compact_series(dir, scene)
}

/// The compact record of the series.csv in `dir`, a run of `scene`.
pub fn compact_series(dir: &Path, scene: &Scene) -> Result<Record, Error> {
    let path = dir.join("series.csv");
    let text = std::fs::read_to_string(&path).map_err(Error::io("", &path))?;
    let table = Table::parse(&text).map_err(|e| Error::malformed(&path, e.to_string()))?;
    let col = |name: &str| {
        table
            .column(&Column::Name(name.into()))
            .map_err(|e| Error::malformed(&path, e.to_string()))
    };
    // The record's columns are the series' of the same names, but for the grains'
    // dissipation, which the series keeps as its normal and friction parts.
    let names = record::Row::COLUMNS[..9]
        .iter()
        .chain(&["diss_normal", "diss_friction"]);
    let c: Vec<Vec<f64>> = names.map(|n| col(n)).collect::<Result<_, _>>()?;
    let rows = (0..c[0].len()).map(|i| {
        let mut v: Vec<f64> = c[..9].iter().map(|column| column[i]).collect();
        v.push(c[9][i] + c[10][i]);
        record::Row::from_values(&v)
    });
    Ok(Record::compact(
        scene.excitation.frequency_hz,
        run::output_interval(scene),
        rows,
    ))
}

/// Progress of a whole sweep, reported to the caller as frequencies finish.
pub enum SweepEvent<'a> {
    Finished {
        f_hz: f64,
        outcome: &'a Outcome,
    },
    /// Fraction of all steps of the sweep done, and per job the frequency it runs with the
    /// fraction of that run done (None: idle).
    Progress {
        fraction: f64,
        running: Vec<Option<(f64, f64)>>,
    },
}

/// Run those of `frequencies` (of `plan`) not yet complete, `jobs` at a time.
pub fn run_local(
    plan: &Plan,
    frequencies: &[f64],
    bed: &SettledBed,
    out: &Path,
    jobs: usize,
    interrupt: &AtomicBool,
    mut on_event: impl FnMut(SweepEvent),
) -> Vec<(f64, Outcome)> {
    let scene = match plan.scene() {
        Ok(s) => s,
        Err(e) => return vec![(0.0, Outcome::Failed(e))],
    };
    let steps_per_run = (scene.run.duration_s / scene.run.dt_s).round() as u64;
    let total = (steps_per_run * frequencies.len() as u64).max(1);
    let finished_steps = AtomicU64::new(0);
    let counters: Vec<Arc<AtomicU64>> = (0..jobs.max(1))
        .map(|_| Arc::new(AtomicU64::new(0)))
        .collect();
    // The frequency each job runs, as f64 bits (NaN: idle).
    let current: Vec<AtomicU64> = (0..jobs.max(1))
        .map(|_| AtomicU64::new(f64::NAN.to_bits()))
        .collect();
    let results = crate::parallel::map(
        frequencies,
        jobs,
        interrupt,
        |task| {
            let c = &counters[task.worker];
            c.store(0, Ordering::Relaxed);
            current[task.worker].store(task.item.to_bits(), Ordering::Relaxed);
            let outcome = run_frequency(plan, *task.item, bed, out, interrupt, Some(c.clone()));
            current[task.worker].store(f64::NAN.to_bits(), Ordering::Relaxed);
            c.store(0, Ordering::Relaxed);
            finished_steps.fetch_add(steps_per_run, Ordering::Relaxed);
            outcome
        },
        |event| {
            if let crate::parallel::Event::Finished { index, result } = event {
                // A bug in one frequency's run or analysis must not take the sweep down.
                let failed;
                let outcome = match result {
                    Ok(o) => o,
                    Err(p) => {
                        failed = Outcome::Failed(Error::Bug(p.to_string()));
                        &failed
                    }
                };
                on_event(SweepEvent::Finished {
                    f_hz: frequencies[index],
                    outcome,
                });
            }
            let steps: Vec<u64> = counters.iter().map(|c| c.load(Ordering::Relaxed)).collect();
            let done = finished_steps.load(Ordering::Relaxed) + steps.iter().sum::<u64>();
            let running = current
                .iter()
                .zip(&steps)
                .map(|(f, &s)| {
                    let f = f64::from_bits(f.load(Ordering::Relaxed));
                    (!f.is_nan()).then(|| (f, s as f64 / steps_per_run.max(1) as f64))
                })
                .collect();
            on_event(SweepEvent::Progress {
                fraction: done as f64 / total as f64,
                running,
            });
        },
    );
    frequencies
        .iter()
        .zip(results)
        .filter_map(|(&f, r)| {
            r.map(|r| {
                (
                    f,
                    r.unwrap_or_else(|p| Outcome::Failed(Error::Bug(p.to_string()))),
                )
            })
        })
        .collect()
}

/// One finished frequency, as collected.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrequencyRow {
    pub response: Response,
    pub empty_box_amplitude_m: f64,
    pub balance_residual_rel: f64,
    pub wall_time_s: f64,
    pub particle_steps_per_s: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Collected {
    pub plan: Plan,
    pub rows: Vec<FrequencyRow>,
    /// Frequencies of the plan with no finished directory, and what is known about each.
    pub missing: Vec<(f64, String)>,
    /// M_eff with K, U, C fixed (the paper), and (M_eff, C_eff); None with too few points.
    pub fit_mass: Option<FrfFit>,
    pub fit_mass_damping: Option<FrfFit>,
    pub fit_error: Option<String>,
}

/// A collected sweep read back from its `sweep.json` (what [`collect`] wrote): the committed
/// sweeps' figures are redrawn from it without their run directories.
pub fn read_collected(path: &Path) -> Result<Collected, Error> {
    #[derive(Deserialize)]
    struct File {
        plan: Plan,
        rows: Vec<FrequencyRow>,
        missing: Vec<(f64, String)>,
        fit_mass_only: Option<FrfFit>,
        fit_mass_and_damping: Option<FrfFit>,
        fit_error: Option<String>,
    }
    let f: File = read_json(path)?;
    Ok(Collected {
        plan: f.plan,
        rows: f.rows,
        missing: f.missing,
        fit_mass: f.fit_mass_only,
        fit_mass_damping: f.fit_mass_and_damping,
        fit_error: f.fit_error,
    })
}

/// Merge the finished frequencies in `out` into `sweep.csv` and `sweep.json`; with
/// `reanalyse`, redo each analysis from its series first.
pub fn collect(out: &Path, reanalyse: bool) -> Result<Collected, Error> {
    let plan = read_plan(out)?;
    let scene = plan.scene()?;
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for &f in &plan.frequencies_hz {
        let dir = out.join(dir_name(f));
        if dir.join(ANALYSIS_FILE).exists() && !reanalyse {
            if let Err(e) = read_analysis(&dir) {
                // Never mixed into sweep.csv: reported, and redone by the next `pdamp sweep`.
                missing.push((f, format!("{e}; `pdamp sweep` redoes it")));
                continue;
            }
        }
        if !dir.join(ANALYSIS_FILE).exists() {
            let partial = partial_dir(out, f);
            if let Some(h) = lock::read(&out.join(format!("{}.lock", dir_name(f)))) {
                if h.alive() {
                    missing.push((f, format!("running in {}", h.describe())));
                    continue;
                }
            }
            let failed = std::fs::read_to_string(partial.join(FAILED_FILE))
                .ok()
                .map(|m| format!("FAILED: {} (a rerun retries it)", m.trim_end()));
            let stopped = || {
                std::fs::read_to_string(partial.join("summary.json"))
                    .ok()
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                    .and_then(|v| v["stopped_because"].as_str().map(String::from))
            };
            let why = failed.or_else(stopped).unwrap_or_else(|| {
                if partial.is_dir() {
                    format!("started, not finished ({} kept)", partial.display())
                } else {
                    "not started".into()
                }
            });
            missing.push((f, why));
            continue;
        }
        let response: Response = match read_analysis(&dir) {
            // A lumped run's analysis is the model's closed form (`finish_lumped`): there is
            // no record to redo it from.
            Ok(old) if !reanalyse || old.model == "lumped" => old,
            Err(e) if !reanalyse => return Err(e.into()),
            old => {
                let mut r = analyse_dir(&dir, &plan, f)?;
                // The model was chosen when the run started (`--model auto`); the analysis does
                // not choose it again, so the reason is carried over.
                if let Ok(old) = old {
                    r.model_reason = old.model_reason;
                }
                write_analysis(&dir, &r)?;
                r
            }
        };
        let s: serde_json::Value = read_json(&dir.join("summary.json"))?;
        let num = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
        rows.push(FrequencyRow {
            response,
            empty_box_amplitude_m: num("empty_box_amplitude_m"),
            balance_residual_rel: num("balance_residual_rel"),
            wall_time_s: num("wall_time_s"),
            particle_steps_per_s: num("particle_steps_per_s"),
        });
    }
    let f: Vec<f64> = rows.iter().map(|r| r.response.frequency_hz).collect();
    let x: Vec<f64> = rows.iter().map(|r| r.response.x_first_harmonic_m).collect();
    let model = FrfModel {
        stiffness: scene.primary.stiffness_n_m,
        base_amplitude: scene.excitation.amplitude_m,
        damping: scene.primary.damping_n_s_m,
    };
    let (mut fit_mass, mut fit_mass_damping, mut fit_error) = (None, None, None);
    if rows.len() >= 3 {
        match frf::fit(&f, &x, &model, FitMode::MassOnly, Weighting::Relative) {
            Ok(v) => fit_mass = Some(v),
            Err(e) => fit_error = Some(format!("M_eff: {e}")),
        }
        match frf::fit(&f, &x, &model, FitMode::MassAndDamping, Weighting::Relative) {
            Ok(v) => fit_mass_damping = Some(v),
            Err(e) => {
                let prev = fit_error
                    .take()
                    .map(|p| format!("{p}; "))
                    .unwrap_or_default();
                fit_error = Some(format!("{prev}(M_eff, C_eff): {e}"));
            }
        }
    } else {
        fit_error = Some(format!(
            "{} finished frequencies, the fit needs 3",
            rows.len()
        ));
    }
    let c = Collected {
        plan,
        rows,
        missing,
        fit_mass,
        fit_mass_damping,
        fit_error,
    };
    let csv = out.join("sweep.csv");
    crate::io::write_atomic(&csv, csv_text(&c).as_bytes())
        .map_err(Error::io("cannot write", &csv))?;
    let json = serde_json::json!({
        "provenance": {
            "pdamp_version": env!("CARGO_PKG_VERSION"),
            "engine_revision": crate::dem::ENGINE_REVISION,
            "collected_utc": crate::io::utc_now(),
            // As a user types it in the directory that holds the sweep: no absolute path
            // of the machine that ran it.
            "command": format!(
                "pdamp sweep collect {}{}",
                if reanalyse { "--reanalyse " } else { "" },
                crate::io::shell::path_arg(Path::new(&relative_name(out)))
            ),
        },
        "plan": c.plan,
        "missing": c.missing,
        "fit_mass_only": c.fit_mass,
        "fit_mass_and_damping": c.fit_mass_damping,
        "fit_error": c.fit_error,
        "rows": c.rows,
    });
    let json_file = out.join("sweep.json");
    crate::io::write_atomic(
        &json_file,
        serde_json::to_string_pretty(&json)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(Error::io("cannot write", &json_file))?;
    Ok(c)
}

/// The last component of `dir` ("." for the working directory): how provenance names an
/// output directory.
pub fn relative_name(dir: &Path) -> String {
    dir.file_name()
        .map_or_else(|| ".".to_string(), |n| n.to_string_lossy().into_owned())
}

/// The analysis of a finished frequency, in its directory.
pub const ANALYSIS_FILE: &str = "analysis.json";

/// Write a frequency's analysis with a checksum, so that a damaged file is never collected.
fn write_analysis(dir: &Path, r: &Response) -> Result<(), Error> {
    let path = dir.join(ANALYSIS_FILE);
    crate::io::write_atomic(&path, crate::io::checked_json_pretty(r).as_bytes())
        .map_err(Error::io("cannot write", &path))
}

/// The analysis of the finished frequency in `dir`; `Err` names the file and the damage.
pub fn read_analysis(dir: &Path) -> Result<Response, FileError> {
    crate::io::read_checked(&dir.join(ANALYSIS_FILE), "a pdamp frequency analysis")
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, Error> {
    let text = std::fs::read_to_string(path).map_err(Error::io("", path))?;
    serde_json::from_str(&text).map_err(|e| Error::malformed(path, e.to_string()))
}

/// Columns of sweep.csv: physics only (no wall times), so that the same plan gives the same
/// bytes wherever it ran.
pub const CSV_COLUMNS: [&str; 30] = [
    "frequency_hz",
    "x_half_pp_m",
    "x_first_harmonic_m",
    "x_phase_rad",
    "empty_box_amplitude_m",
    "steady",
    "steady_change",
    "grain_energy_per_cycle_j",
    "grain_power_w",
    "grain_mass_re_kg",
    "grain_mass_im_kg",
    "loss_factor",
    "floor_impacts_per_period",
    "ceiling_impacts_per_period",
    "peak1_hz",
    "peak1_kind",
    "peak2_hz",
    "peak2_kind",
    "peak3_hz",
    "peak3_kind",
    "section",
    "section_points",
    "mi_delay_periods",
    "fnn_dimension",
    "mle_verdict",
    "mle_per_s",
    "regime",
    "evidence",
    "model",
    "model_reason",
];

fn csv_text(c: &Collected) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = format!(
        "# pdamp {} sweep of scene key {} (transient {} s); SI units; rows from `pdamp sweep collect`\n",
        env!("CARGO_PKG_VERSION"),
        c.plan.scene_key,
        c.plan.transient_s
    );
    if !c.missing.is_empty() {
        head.push_str(&format!(
            "# INCOMPLETE: {} of {} frequencies missing\n",
            c.missing.len(),
            c.plan.frequencies_hz.len()
        ));
    }
    w.write_record(CSV_COLUMNS).expect("in memory");
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for row in &c.rows {
        let r = &row.response;
        let peak = |k: usize| {
            r.peaks.get(k).map_or((String::new(), String::new()), |p| {
                (p.frequency_hz.to_string(), peak_kind(&p.kind))
            })
        };
        let (p1, k1) = peak(0);
        let (p2, k2) = peak(1);
        let (p3, k3) = peak(2);
        let section = serde_json::to_value(&r.section).expect("serialises")["kind"]
            .as_str()
            .unwrap_or("")
            .to_string();
        w.write_record([
            r.frequency_hz.to_string(),
            r.x_half_pp_m.to_string(),
            r.x_first_harmonic_m.to_string(),
            r.x_phase_rad.to_string(),
            row.empty_box_amplitude_m.to_string(),
            r.steady.to_string(),
            opt(r.steady_change),
            r.grain_energy_per_cycle_j.to_string(),
            r.grain_power_w.to_string(),
            r.grain_mass_re_kg.to_string(),
            r.grain_mass_im_kg.to_string(),
            r.loss_factor.to_string(),
            r.floor_impacts_per_period.to_string(),
            r.ceiling_impacts_per_period.to_string(),
            p1,
            k1,
            p2,
            k2,
            p3,
            k3,
            section,
            r.section_points.to_string(),
            opt(r.mi_delay_periods),
            r.fnn_dimension.map_or(String::new(), |d| d.to_string()),
            r.mle_verdict.describe().to_string(),
            opt(r.mle_per_s),
            if r.model == "lumped" {
                format!("{} (lumped: bed at rest on the floor)", r.regime)
            } else {
                r.regime.to_string()
            },
            r.evidence.clone(),
            r.model.clone(),
            r.model_reason.clone(),
        ])
        .expect("in memory");
    }
    let body = String::from_utf8(w.into_inner().expect("in memory")).expect("utf-8");
    head + &body
}

fn peak_kind(k: &crate::analysis::spectrum::PeakKind) -> String {
    use crate::analysis::spectrum::PeakKind::*;
    match k {
        Fundamental => "f".into(),
        Harmonic { k } => format!("{k}f"),
        Subharmonic { p, q } => format!("{p}/{q}f"),
        Incommensurate => "incommensurate".into(),
        Unclassified => "unclassified".into(),
    }
}

/// A Slurm job-array script for `plan` in `out`: one task per frequency, each running this
/// binary on the plan; a resubmitted array skips the finished tasks. Every path in it is
/// quoted for the shell and for Slurm (`io::shell`, issue 40); `Err` names a path that no
/// script can carry, so the caller refuses before writing anything.
pub fn slurm_script(plan: &Plan, out: &Path, binary: &Path) -> Result<String, Error> {
    use crate::io::shell::path_arg;
    // The value the message names: the --emit directory, or this binary's path.
    let emit = |e: crate::io::shell::Unscriptable| Error::option(e.what, e.message);
    let script_path = |p: &Path, what: &str| crate::io::shell::script_path(p, what).map_err(emit);
    let slurm_output = |p: &Path, what: &str| crate::io::shell::slurm_output(p, what).map_err(emit);
    let n = plan.frequencies_hz.len();
    // Absolute, so that a task finds the plan wherever Slurm starts it; not canonicalised:
    // the path is checked before the directory exists, and a symlink's target is not ours
    // to print.
    let out = std::path::absolute(out)
        .map_err(|e| Error::option("--emit", format!("--emit directory {}: {e}", out.display())))?;
    let dir = script_path(&out, "--emit directory")?;
    let log = slurm_output(&out, "slurm-%A_%a.log")?;
    let bin = script_path(binary, "this binary's path")?;
    let list: Vec<String> = plan.frequencies_hz.iter().map(|f| f.to_string()).collect();
    Ok(format!(
        "#!/bin/bash\n\
         # pdamp sweep of scene key {key}: {n} frequencies, one array task each.\n\
         # Submit: sbatch {script}   Merge what has finished: pdamp sweep collect {dir}\n\
         # Frequencies (task index = position): {list}\n\
         #SBATCH --job-name=pdamp-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={log}\n\
         set -eu\n\
         exec {bin} sweep --task \"$SLURM_ARRAY_TASK_ID\" --out {dir}\n",
        key = plan.scene_key,
        script = path_arg(&out.join("sweep.slurm")),
        list = list.join(" "),
        last = n - 1,
    ))
}

/// The settled bed of `plan`'s scene, from the cache in `cache_dir` or settled now.
pub fn bed(
    plan: &Plan,
    cache_dir: &Path,
    progress: impl FnMut(f64, f64) -> bool,
) -> Result<SettledBed, Error> {
    let scene = plan.scene()?;
    let (state, report, from_cache) = crate::study::bed::settled(&scene, cache_dir, progress)?;
    Ok(SettledBed {
        state,
        report,
        from_cache,
    })
}

/// Directory of a frequency's finished run.
pub fn finished_dir(out: &Path, f_hz: f64) -> PathBuf {
    out.join(dir_name(f_hz))
}

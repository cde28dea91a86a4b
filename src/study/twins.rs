//! Twin runs of the DEM (issue 35, item 1): does the *collective* motion forget its start?
//!
//! One run (the reference member) goes from the settled bed, on the lumped steady state, at
//! the scene's frequency through a transient; then, every `spacing` forcing periods, its
//! state and carry are kept as a pair's start, and it samples the collective variables —
//! box z, the bed's z_com and v_com — `per_period` times a forcing period. Each pair's
//! second member continues from its start with grain 0 moved by δ₀ along x, for `horizon`
//! periods, sampled at the same steps. The separation at each sample is the RMS over the
//! three variables of their difference, each divided by its standard deviation along the
//! reference run (two independent points of the attractor are then ≈ √2 apart). The
//! ensemble's λ(δ) and growth law are [`crate::analysis::fsle`]'s.
//!
//! The reference member is one run, so it is shared by all pairs (continuing a state with its
//! carry is bit-identical, `dem::select::resume`); only the second members run in parallel,
//! on the one parallel map, and their curves come back in pair order, so the files do not
//! depend on `--jobs`. A rerun skips what is on disk: the reference (its samples and the
//! pairs' starts) and every finished pair.
//!
//! What this cannot tell (module `fsle`'s doc): a chaotic collective exponent small against
//! the grains' diffusion reads diffusive or undecided; a horizon too short for a slow
//! diffusion reads undecided ("still growing").

use crate::analysis::fsle::{self, Fsle, Reading};
use crate::analysis::verdict::of_the_spread;
use crate::dem::engine::{Carry, DemEngine};
use crate::dem::State;
use crate::io::cache::{particle_rows, state_from_rows};
use crate::scene::Scene;
use crate::study::error::Error;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// How the twins are run. Periods are forcing periods 1/f.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwinPlan {
    /// Simulated time before the first pair's start, s.
    pub transient_s: f64,
    /// Pairs of twins (at least 2; the issue asks for ≥ 16).
    pub pairs: usize,
    /// Periods between two pairs' starts.
    pub spacing_periods: f64,
    /// Periods each pair is followed for.
    pub horizon_periods: f64,
    /// The displacement of grain 0 (along x) in the second member, m; 0 makes null twins,
    /// which must stay bit-identical to the reference member (tests/twins.rs).
    pub delta0_m: f64,
    /// Samples of the collective variables per period.
    pub per_period: usize,
}

impl TwinPlan {
    /// Samples between two pairs' starts.
    fn spacing_samples(&self) -> usize {
        (self.spacing_periods * self.per_period as f64)
            .round()
            .max(1.0) as usize
    }

    /// Samples a pair is followed for.
    fn horizon_samples(&self) -> usize {
        (self.horizon_periods * self.per_period as f64).round() as usize
    }

    /// The steps at which the reference member samples, from its first start on: pair k
    /// starts at sample k·spacing − 1 (pair 0 at the end of the transient) and its second
    /// member samples at the next `horizon` of these steps, the same as the reference's.
    fn sample_steps(&self, f_hz: f64, dt: f64) -> Vec<u64> {
        let first = (self.transient_s / dt).round() as u64;
        let total = self.spacing_samples() * (self.pairs - 1) + self.horizon_samples();
        sample_steps(first, total, self.per_period, f_hz, dt)
    }

    /// Refuse a plan whose numbers cannot make an ensemble, naming the option.
    pub fn check(&self) -> Result<(), Error> {
        let bad = |what: &str, v: f64, why: &str| {
            Err(Error::option(what, format!("{what} = {v}: {why}")))
        };
        if self.pairs < 2 {
            return bad("--pairs", self.pairs as f64, "an ensemble needs at least 2");
        }
        if !(self.spacing_periods > 0.0 && self.spacing_periods.is_finite()) {
            return bad(
                "--spacing",
                self.spacing_periods,
                "must be a positive number of periods",
            );
        }
        if !(self.horizon_periods >= 2.0 && self.horizon_periods.is_finite()) {
            return bad(
                "--horizon",
                self.horizon_periods,
                "must be at least 2 periods",
            );
        }
        // 0 is allowed: null twins, bit-identical to the reference member (a check).
        if !(self.delta0_m >= 0.0 && self.delta0_m < 1e-4) {
            return bad("--delta0", self.delta0_m, "must be in [0, 1e-4) m");
        }
        if !(self.transient_s >= 0.0 && self.transient_s.is_finite()) {
            return bad("--transient", self.transient_s, "must be ≥ 0 s");
        }
        if !(4..=1000).contains(&self.per_period) {
            return bad("--per-period", self.per_period as f64, "must be 4 to 1000");
        }
        Ok(())
    }
}

/// A pair's start: the reference member's state and carry at that step.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Start {
    step: u64,
    box_z: f64,
    box_v: f64,
    particles: Vec<[f64; 9]>,
    carry: Carry,
}

impl Start {
    fn of(engine: &dyn DemEngine) -> Start {
        let s = engine.state();
        Start {
            step: s.step,
            box_z: s.box_z,
            box_v: s.box_v,
            particles: particle_rows(&s),
            carry: engine.carry(),
        }
    }

    fn state(&self) -> State {
        let mut s = state_from_rows(&self.particles);
        s.box_z = self.box_z;
        s.box_v = self.box_v;
        s.step = self.step;
        s
    }
}

/// The collective variables at one sample: box z (m), z_com (m), v_com (m/s).
type Collective = [f64; 3];

fn collective(e: &dyn DemEngine) -> Collective {
    let bed = e.bed();
    [e.box_motion().0, bed.z_com, bed.v_com]
}

/// What a finished twin study found.
#[derive(Clone, Debug)]
pub struct Twins {
    pub fsle: Fsle,
    pub reading: Reading,
    /// Spread of box z, z_com and v_com along the reference member (m, m, m/s).
    pub sigma: Collective,
    /// Sample interval, s.
    pub dt_s: f64,
    pub separations: Vec<Vec<f64>>,
}

/// The steps of the samples of a run that starts at `start` (a step), for `samples` samples
/// of `per_period` a period at forcing frequency `f_hz` and time step `dt`.
fn sample_steps(start: u64, samples: usize, per_period: usize, f_hz: f64, dt: f64) -> Vec<u64> {
    let t0 = start as f64 * dt;
    (1..=samples)
        .map(|k| ((t0 + k as f64 / (f_hz * per_period as f64)) / dt).round() as u64)
        .collect()
}

/// Step `engine` to each of `steps` in turn, recording its collective variables there;
/// stops with [`Error::Interrupted`] when `interrupt` is set (the caller keeps nothing of a
/// cut pair, so that a rerun redoes it whole).
fn follow(
    engine: &mut dyn DemEngine,
    steps: &[u64],
    interrupt: &AtomicBool,
) -> Result<Vec<Collective>, Error> {
    let mut out = Vec::with_capacity(steps.len());
    for &s in steps {
        while engine.steps() < s {
            engine.step()?;
        }
        if interrupt.load(Ordering::SeqCst) {
            return Err(Error::Interrupted(
                "interrupted; the finished pairs are kept, rerun to continue".into(),
            ));
        }
        out.push(collective(engine));
    }
    Ok(out)
}

fn starts_dir(out: &Path) -> PathBuf {
    out.join("starts")
}

fn pair_file(out: &Path, k: usize) -> PathBuf {
    out.join("pairs").join(format!("pair-{k:03}.csv"))
}

fn write_samples(path: &Path, header: &str, rows: &[Collective]) -> Result<(), Error> {
    let mut text = String::from(header);
    for r in rows {
        text.push_str(&format!("{:e},{:e},{:e}\n", r[0], r[1], r[2]));
    }
    crate::io::write_atomic(path, text.as_bytes()).map_err(Error::io("cannot write", &path))
}

fn read_samples(path: &Path) -> Result<Vec<Collective>, Error> {
    let text = std::fs::read_to_string(path).map_err(Error::io("", path))?;
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("box_z"))
        .enumerate()
        .map(|(i, l)| {
            let v: Vec<f64> = l.split(',').filter_map(|x| x.parse().ok()).collect();
            if v.len() == 3 {
                Ok([v[0], v[1], v[2]])
            } else {
                Err(Error::malformed(
                    path,
                    format!("line {}: not three numbers", i + 1),
                ))
            }
        })
        .collect()
}

/// The reference member: its samples from the first start on, and the pairs' starts. Read
/// from `out` when a previous run wrote them whole.
fn reference(
    scene: &Scene,
    bed: &State,
    plan: &TwinPlan,
    steps: &[u64],
    out: &Path,
    interrupt: &AtomicBool,
    say: &mut impl FnMut(&str),
) -> Result<(Vec<Collective>, Vec<Start>), Error> {
    let samples_path = out.join("reference.csv");
    let start_path = |k: usize| starts_dir(out).join(format!("start-{k:03}.json"));
    if samples_path.exists() && (0..plan.pairs).all(|k| start_path(k).exists()) {
        let samples = read_samples(&samples_path)?;
        let starts = (0..plan.pairs)
            .map(|k| crate::io::read_checked::<Start>(&start_path(k), "twin start"))
            .collect::<Result<Vec<_>, _>>()?;
        say("pdamp twins: the reference member and its starts read from the last run");
        return Ok((samples, starts));
    }
    std::fs::create_dir_all(starts_dir(out)).map_err(Error::io("", out))?;
    let dt = scene.run.dt_s;
    let state = crate::dem::prepare::lumped_start(scene, bed);
    let mut engine = crate::dem::select::build(scene, state)?;
    let first = (plan.transient_s / dt).round() as u64;
    say(&format!(
        "pdamp twins: reference member, transient {} s ({first} steps)",
        plan.transient_s
    ));
    let each_second = (1.0 / dt).round().max(1.0) as u64;
    while engine.steps() < first {
        if engine.steps() % 100_000 == 0 && interrupt.load(Ordering::SeqCst) {
            return Err(Error::Interrupted(
                "interrupted during the transient".into(),
            ));
        }
        engine.step()?;
        if engine.steps() % each_second == 0 {
            say(&format!(
                "pdamp twins: transient at t = {:.0} of {} s",
                engine.time(),
                plan.transient_s
            ));
        }
    }
    let per = plan.per_period;
    let spacing = plan.spacing_samples();
    let total = steps.len();
    let mut starts = vec![Start::of(&*engine)];
    let mut samples = Vec::with_capacity(total);
    for (k, &s) in steps.iter().enumerate() {
        while engine.steps() < s {
            engine.step()?;
        }
        if interrupt.load(Ordering::SeqCst) {
            return Err(Error::Interrupted(
                "interrupted in the reference member".into(),
            ));
        }
        samples.push(collective(&*engine));
        if (k + 1) % spacing == 0 && starts.len() < plan.pairs {
            starts.push(Start::of(&*engine));
        }
        if (k + 1) % (per * 10) == 0 {
            say(&format!(
                "pdamp twins: reference member at t = {:.3} s ({} of {total} samples)",
                engine.time(),
                k + 1
            ));
        }
    }
    for (k, s) in starts.iter().enumerate() {
        crate::io::write_atomic(&start_path(k), crate::io::checked_json(s).as_bytes())
            .map_err(Error::io("cannot write", &start_path(k)))?;
    }
    write_samples(
        &samples_path,
        "# pdamp twins: the reference member's collective variables, SI units\nbox_z,z_com,v_com\n",
        &samples,
    )?;
    Ok((samples, starts))
}

/// What `twins-plan.json` holds: a directory's twins belong to one plan of one scene.
fn plan_key(scene: &Scene, plan: &TwinPlan) -> serde_json::Value {
    serde_json::json!({ "plan": plan, "scene_hash": scene.hash() })
}

/// Whether `out` holds the finished twins of this scene and plan (its plan file agrees and
/// its results are written): `pdamp twins --freqs` then skips the frequency without
/// recomputing the reference member, whose samples are not kept in git.
pub fn finished(out: &Path, scene: &Scene, plan: &TwinPlan) -> bool {
    let key = plan_key(scene, plan);
    let same_plan = std::fs::read_to_string(out.join("twins-plan.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|old| old == key);
    same_plan
        && ["twins.json", "fsle.csv", "separations.csv"]
            .iter()
            .all(|f| out.join(f).exists())
}

/// Run the twins of `scene` (at its frequency and time step, with its engine) into `out`,
/// on `jobs` threads; `say` hears progress lines.
pub fn run(
    scene: &Scene,
    bed: &State,
    plan: &TwinPlan,
    out: &Path,
    jobs: usize,
    interrupt: &AtomicBool,
    mut say: impl FnMut(&str),
) -> Result<Twins, Error> {
    plan.check()?;
    std::fs::create_dir_all(out.join("pairs")).map_err(Error::io("", out))?;
    // One writer a directory: two twins runs on one --out would write the same pair files.
    let _lock = match crate::io::lock::acquire(&out.join("twins.lock"))? {
        crate::io::lock::Attempt::Taken { lock, .. } => lock,
        crate::io::lock::Attempt::Busy(holder) => {
            return Err(Error::Unavailable(format!(
                "{} is being run by {}; wait for it or choose another --out",
                out.display(),
                holder.describe()
            )))
        }
    };
    let plan_path = out.join("twins-plan.json");
    let key = plan_key(scene, plan);
    if plan_path.exists() {
        let old: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&plan_path).map_err(Error::io("", &plan_path))?,
        )
        .map_err(|e| Error::malformed(&plan_path, e.to_string()))?;
        if old != key {
            return Err(Error::option(
                "--out",
                format!(
                    "{} holds twins of another plan or scene; choose another --out",
                    out.display()
                ),
            ));
        }
    } else {
        crate::io::write_atomic(&plan_path, key.to_string().as_bytes())
            .map_err(Error::io("cannot write", &plan_path))?;
    }
    let f = scene.excitation.frequency_hz;
    let steps = plan.sample_steps(f, scene.run.dt_s);
    let (reference, starts) = reference(scene, bed, plan, &steps, out, interrupt, &mut say)?;
    if reference.len() != steps.len() {
        return Err(Error::malformed(
            out.join("reference.csv"),
            format!(
                "{} samples, the plan makes {}",
                reference.len(),
                steps.len()
            ),
        ));
    }
    let per = plan.per_period;
    let spacing = plan.spacing_samples();
    let horizon = plan.horizon_samples();
    let sigma = spread(&reference);

    let pairs: Vec<usize> = (0..plan.pairs).collect();
    let mut done = 0;
    let results = crate::parallel::map(
        &pairs,
        jobs,
        interrupt,
        |task| -> Result<Vec<Collective>, Error> {
            let k = *task.item;
            let path = pair_file(out, k);
            if path.exists() {
                return read_samples(&path);
            }
            let start = &starts[k];
            let mut state = start.state();
            state.positions[0].x += plan.delta0_m;
            let mut engine = crate::dem::select::resume(scene, state, start.carry.clone())?;
            let samples = follow(
                &mut *engine,
                &steps[k * spacing..k * spacing + horizon],
                interrupt,
            )?;
            write_samples(
                &path,
                &format!("# pdamp twins: pair {k}'s second member\nbox_z,z_com,v_com\n"),
                &samples,
            )?;
            Ok(samples)
        },
        |event| {
            // Only a pair that ended is done: an interrupted or failed one is said by the
            // error after the map, not counted here.
            if let crate::parallel::Event::Finished {
                index,
                result: Ok(Ok(_)),
            } = event
            {
                done += 1;
                say(&format!(
                    "pdamp twins: pair {index} done ({done} of {} pairs)",
                    plan.pairs
                ));
            }
        },
    );
    let mut separations = Vec::with_capacity(plan.pairs);
    for (k, r) in results.into_iter().enumerate() {
        let samples = match r {
            Some(Ok(Ok(s))) => s,
            Some(Ok(Err(e))) => return Err(e.context(format!("pair {k}"))),
            Some(Err(p)) => return Err(Error::Bug(format!("pair {k}: {p}"))),
            None => {
                return Err(Error::Interrupted(format!(
                    "interrupted before pair {k}; rerun to continue"
                )))
            }
        };
        let base = &reference[k * spacing..k * spacing + horizon];
        separations.push(
            base.iter()
                .zip(&samples)
                .map(|(a, b)| {
                    let ss: f64 = (0..3).map(|i| ((a[i] - b[i]) / sigma[i]).powi(2)).sum();
                    (ss / 3.0).sqrt()
                })
                .collect::<Vec<f64>>(),
        );
    }
    say("pdamp twins: all pairs done");
    // Read from the digits `separations.csv` keeps, so that what a run writes is what a later
    // `--reread` of its committed files gives (`tests/twins.rs`).
    for d in &mut separations {
        for v in d.iter_mut() {
            *v = as_written(*v);
        }
    }
    let dt_s = 1.0 / (f * per as f64);
    let (fsle, reading) = read_separations(&separations, dt_s, per)?;
    let twins = Twins {
        fsle,
        reading,
        sigma,
        dt_s,
        separations,
    };
    write_results(out, scene, plan, &twins)?;
    Ok(twins)
}

/// `v` as `separations.csv` writes it: five significant digits.
fn as_written(v: f64) -> f64 {
    format!("{v:.4e}").parse().expect("a formatted f64 parses")
}

/// λ(δ) and the growth law of the pairs' `separations` (one sample every `dt_s`, `per` a
/// period): the one reading of a run and of a reread.
fn read_separations(
    separations: &[Vec<f64>],
    dt_s: f64,
    per: usize,
) -> Result<(Fsle, Reading), Error> {
    let delta_first = separations
        .iter()
        .filter_map(|d| d.first().copied())
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min)
        .min(1e-6);
    let fsle = fsle::fsle(
        separations,
        dt_s,
        delta_first,
        1.4,
        std::f64::consts::SQRT_2,
    )?;
    let reading = fsle::growth_law(&fsle, separations, per);
    Ok((fsle, reading))
}

/// Read a finished directory's twins again by the current rule (`pdamp twins --reread`):
/// λ(δ) and the growth law from its `separations.csv` (the five significant digits a run also
/// reads since 2026-12-24; runs before read the full values, so their λ(δ) may differ in the
/// last digits), rewriting `fsle.csv` and the reading's fields of `twins.json`; the run's
/// plan, spreads and command stay.
pub fn reread(dir: &Path) -> Result<Reading, Error> {
    let path = dir.join("twins.json");
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).map_err(Error::io("", &path))?)
            .map_err(|e| Error::malformed(&path, e.to_string()))?;
    let f = j["frequency_hz"]
        .as_f64()
        .ok_or_else(|| Error::malformed(&path, "frequency_hz is not a number"))?;
    let per = j["plan"]["per_period"]
        .as_u64()
        .filter(|&p| p > 0)
        .ok_or_else(|| Error::malformed(&path, "plan.per_period is not a positive integer"))?
        as usize;
    let sep_path = dir.join("separations.csv");
    let rows = numbers(&sep_path)?;
    let pairs = rows.first().map_or(0, |r| r.len().saturating_sub(1));
    if pairs == 0
        || rows
            .iter()
            .any(|r| r.len() != pairs + 1 || r.iter().any(|v| !v.is_finite()))
    {
        return Err(Error::malformed(
            &sep_path,
            "not a table of t_s and one finite column a pair",
        ));
    }
    let separations: Vec<Vec<f64>> = (1..=pairs)
        .map(|c| rows.iter().map(|r| r[c]).collect())
        .collect();
    let dt_s = 1.0 / (f * per as f64);
    let (fsle, reading) = read_separations(&separations, dt_s, per)?;
    crate::io::write_atomic(
        &dir.join("fsle.csv"),
        fsle_table(f, &fsle, &reading.above_floors).as_bytes(),
    )
    .map_err(Error::io("cannot write", &dir.join("fsle.csv")))?;
    for (k, v) in reading_fields(&reading) {
        j[k] = v;
    }
    crate::io::write_atomic(
        &path,
        serde_json::to_string_pretty(&j)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(Error::io("cannot write", &path))?;
    Ok(reading)
}

/// `fsle.csv`'s text: λ(δ) of every threshold, over every pair and over the pairs past their
/// own microscopic growth (what the growth law reads; same thresholds).
fn fsle_table(f: f64, fsle: &Fsle, above: &Fsle) -> String {
    let mut text = format!(
        "# pdamp twins at {f} Hz: finite-size Lyapunov exponent of the collective motion \
         (box z, z_com, v_com normalised by their spreads), r = sqrt 2; 1/s; *_above_floor: \
         each pair counted only above its own noise floor\n\
         delta,lambda_per_s,stderr_per_s,pairs,lambda_above_floor_per_s,\
         stderr_above_floor_per_s,pairs_above_floor\n"
    );
    for k in 0..fsle.delta.len() {
        text.push_str(&format!(
            "{:e},{:e},{:e},{},{:e},{:e},{}\n",
            fsle.delta[k],
            fsle.lambda[k],
            fsle.stderr[k],
            fsle.pairs[k],
            above.lambda[k],
            above.stderr[k],
            above.pairs[k]
        ));
    }
    text
}

/// The reading's fields of `twins.json`.
fn reading_fields(r: &Reading) -> Vec<(&'static str, serde_json::Value)> {
    use serde_json::json;
    vec![
        ("growth_law", json!(r.law.name())),
        ("verdict", json!(describe(r))),
        ("noise_floor", json!(r.noise_floor)),
        ("final_separation", json!(r.final_separation)),
        ("range", json!([r.range.0, r.range.1])),
        (
            "fit",
            r.fit.as_ref().map_or(serde_json::Value::Null, |f| {
                json!({
                    "lambda_c_per_s": f.lambda_c,
                    "lambda_c_stderr_per_s": f.lambda_c_stderr,
                    "diffusion_per_s": f.diffusion,
                    "diffusion_stderr_per_s": f.diffusion_stderr,
                    "loglog_slope": f.slope,
                })
            }),
        ),
    ]
}

/// Standard deviation of each collective variable over the samples.
fn spread(samples: &[Collective]) -> Collective {
    let n = samples.len() as f64;
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        let mean = samples.iter().map(|s| s[i]).sum::<f64>() / n;
        let var = samples.iter().map(|s| (s[i] - mean).powi(2)).sum::<f64>() / n;
        *o = var.sqrt().max(f64::MIN_POSITIVE);
    }
    out
}

/// `fsle.csv` (λ(δ)), `separations.csv` (every pair's curve, for plots) and `twins.json`.
fn write_results(out: &Path, scene: &Scene, plan: &TwinPlan, t: &Twins) -> Result<(), Error> {
    let f = scene.excitation.frequency_hz;
    let text = fsle_table(f, &t.fsle, &t.reading.above_floors);
    let w = |name: &str, text: &str| {
        let p = out.join(name);
        crate::io::write_atomic(&p, text.as_bytes()).map_err(Error::io("cannot write", &p))
    };
    w("fsle.csv", &text)?;
    let mut sep = String::from("# pdamp twins: each pair's separation (normalised), SI time\nt_s");
    for k in 0..t.separations.len() {
        sep.push_str(&format!(",pair_{k}"));
    }
    sep.push('\n');
    let n = t.separations.iter().map(Vec::len).min().unwrap_or(0);
    let mut wr = Vec::new();
    for i in 0..n {
        write!(wr, "{:e}", (i + 1) as f64 * t.dt_s).ok();
        for d in &t.separations {
            // Five significant digits: the figures' and a reader's resolution, a third of
            // the full digits' bytes (λ(δ) is computed from these, `as_written`).
            write!(wr, ",{:.4e}", d[i]).ok();
        }
        writeln!(wr).ok();
    }
    sep.push_str(&String::from_utf8_lossy(&wr));
    w("separations.csv", &sep)?;
    let command = format!(
        "pdamp twins --freq {f} --transient {} --pairs {} --spacing {} --horizon {} --delta0 {:e} \
         --per-period {} --dt {:e} --engine {}",
        plan.transient_s,
        plan.pairs,
        plan.spacing_periods,
        plan.horizon_periods,
        plan.delta0_m,
        plan.per_period,
        scene.run.dt_s,
        scene.run.engine.name()
    );
    let mut json = serde_json::json!({
        "command": command,
        "frequency_hz": f,
        "plan": plan,
        "sigma": { "box_z_m": t.sigma[0], "z_com_m": t.sigma[1], "v_com_m_s": t.sigma[2] },
        "pdamp_version": env!("CARGO_PKG_VERSION"),
        "engine_revision": crate::dem::ENGINE_REVISION,
    });
    for (k, v) in reading_fields(&t.reading) {
        json[k] = v;
    }
    w(
        "twins.json",
        &serde_json::to_string_pretty(&json).expect("serialises"),
    )
}

/// One line for people: the growth law and its numbers.
pub fn describe(r: &Reading) -> String {
    use crate::analysis::fsle::GrowthLaw::*;
    let floor = of_the_spread(r.noise_floor, 2);
    match &r.law {
        // The facts only: a level near the floor is a regular orbit held at the noise level,
        // one far above it a growth that stopped; `analysis::verdict` weighs it against the
        // section.
        Saturating { level } if *level < 0.1 * r.noise_floor => format!(
            "saturating below the noise floor: the separation ends at {} of the spread, {:.1e}× \
             the floor {floor}: the pairs have come back together",
            of_the_spread(*level, 2),
            level / r.noise_floor,
        ),
        Saturating { level } => format!(
            "saturating at {} of the spread, {:.1}× the noise floor {floor}: the pairs have \
             stopped separating",
            of_the_spread(*level, 2),
            level / r.noise_floor,
        ),
        Exponential { lambda, stderr, .. } => format!(
            "exponential: collective exponent {lambda:.3} ± {stderr:.3} 1/s above the noise floor \
             {floor} (chaos)"
        ),
        Diffusive { slope } => format!(
            "diffusive: λ(δ) ∝ δ^{slope:.2} above the noise floor {floor} (a phase wandering \
             under the grains' noise: torus or cycle)"
        ),
        Undecided { reason } => format!("undecided: {reason}"),
    }
}

/// The growth law written in `dir/twins.json` by [`run`].
pub fn read_growth_law(dir: &Path) -> Result<crate::analysis::fsle::GrowthLaw, Error> {
    use crate::analysis::fsle::GrowthLaw;
    let path = dir.join("twins.json");
    let text = std::fs::read_to_string(&path).map_err(Error::io("", &path))?;
    let j: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::malformed(&path, e.to_string()))?;
    let num = |v: &serde_json::Value, what: &str| {
        v.as_f64()
            .ok_or_else(|| Error::malformed(&path, format!("{what} is not a number")))
    };
    let fit = &j["fit"];
    Ok(match j["growth_law"].as_str() {
        Some("saturating") => GrowthLaw::Saturating {
            level: num(&j["final_separation"], "final_separation")?,
        },
        Some("exponential") => GrowthLaw::Exponential {
            lambda: num(&fit["lambda_c_per_s"], "fit.lambda_c_per_s")?,
            stderr: num(&fit["lambda_c_stderr_per_s"], "fit.lambda_c_stderr_per_s")?,
            slope: num(&fit["loglog_slope"], "fit.loglog_slope")?,
        },
        Some("diffusive") => GrowthLaw::Diffusive {
            slope: num(&fit["loglog_slope"], "fit.loglog_slope")?,
        },
        Some("undecided") => GrowthLaw::Undecided {
            reason: j["verdict"]
                .as_str()
                .unwrap_or("undecided")
                .trim_start_matches("undecided: ")
                .to_string(),
        },
        other => return Err(Error::malformed(&path, format!("growth_law {other:?}"))),
    })
}

/// The directory of one frequency's twins under a root of several (`pdamp twins --freqs`,
/// `--figures`): `f-13`, `f-14.5`.
pub fn frequency_dir(f_hz: f64) -> String {
    format!("f-{f_hz}")
}

/// One frequency's collective exponent, as [`exponent_table`] writes it: the growth law and,
/// when exponential, λ_c with its standard error (1/s); the noise floor and the final
/// separation (of the spread).
fn exponent_row(f_hz: f64, dir: &Path) -> Result<String, Error> {
    use crate::analysis::fsle::GrowthLaw::*;
    let law = read_growth_law(dir)?;
    let path = dir.join("twins.json");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).map_err(Error::io("", &path))?)
            .map_err(|e| Error::malformed(&path, e.to_string()))?;
    let (name, lambda, stderr) = match &law {
        Exponential { lambda, stderr, .. } => {
            ("exponential", format!("{lambda:e}"), format!("{stderr:e}"))
        }
        // Not chaotic at the collective scale: no exponent, which is not an exponent of 0.
        Saturating { .. } => ("saturating", String::new(), String::new()),
        Diffusive { .. } => ("diffusive", String::new(), String::new()),
        Undecided { .. } => ("undecided", String::new(), String::new()),
    };
    let num = |k: &str| j[k].as_f64().map(|v| format!("{v:e}")).unwrap_or_default();
    Ok(format!(
        "{f_hz},{name},{lambda},{stderr},{},{}",
        num("noise_floor"),
        num("final_separation")
    ))
}

/// Write `root/exponent.csv`: a row per `f-FREQ/twins.json` under `root`, sorted by
/// frequency (issue 35, item 7: the paper's Fig. 2, its MLE against f, decided).
pub fn exponent_table(root: &Path) -> Result<PathBuf, Error> {
    let mut text = String::from(
        "# pdamp twins: the collective exponent against frequency (growth law of the twins' \
         separation above the noise floor); rows from `pdamp twins --freqs ... --out DIR`\n\
         frequency_hz,growth_law,lambda_c_per_s,lambda_c_stderr_per_s,noise_floor,final_separation\n",
    );
    let mut rows = 0;
    for (f, dir) in results_under(root)? {
        if dir.join("twins.json").exists() {
            text.push_str(&exponent_row(f, &dir)?);
            text.push('\n');
            rows += 1;
        }
    }
    if rows == 0 {
        return Err(Error::Unavailable(format!(
            "{}: no f-FREQ/twins.json under it",
            root.display()
        )));
    }
    let path = root.join("exponent.csv");
    crate::io::write_atomic(&path, text.as_bytes()).map_err(Error::io("cannot write", &path))?;
    Ok(path)
}

/// The twin results under `root` (one `f-FREQ` directory a frequency with `fsle.csv` and
/// `separations.csv`), sorted by frequency.
fn results_under(root: &Path) -> Result<Vec<(f64, PathBuf)>, Error> {
    let mut v: Vec<(f64, PathBuf)> = std::fs::read_dir(root)
        .map_err(Error::io("", root))?
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let f: f64 = name.strip_prefix("f-")?.parse().ok()?;
            e.path().join("fsle.csv").exists().then(|| (f, e.path()))
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    if v.is_empty() {
        return Err(Error::Unavailable(format!(
            "{}: no f-FREQ/fsle.csv under it",
            root.display()
        )));
    }
    Ok(v)
}

/// The finished twin directories under `root` (an `f-FREQ` with `twins.json`), sorted by
/// frequency.
pub fn finished_under(root: &Path) -> Result<Vec<(f64, PathBuf)>, Error> {
    let v: Vec<(f64, PathBuf)> = results_under(root)?
        .into_iter()
        .filter(|(_, d)| d.join("twins.json").exists() && d.join("separations.csv").exists())
        .collect();
    if v.is_empty() {
        return Err(Error::Unavailable(format!(
            "{}: no finished f-FREQ/twins.json under it",
            root.display()
        )));
    }
    Ok(v)
}

/// Rows of numbers of a CSV written here (comment and header lines skipped).
fn numbers(path: &Path) -> Result<Vec<Vec<f64>>, Error> {
    let text = std::fs::read_to_string(path).map_err(Error::io("", path))?;
    Ok(text
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit() || c == '-'))
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect())
}

/// Issue 35's figures of the twins under `root`, into `root` as SVG and PNG:
/// `fsle-all`: λ(δ) of every frequency (the thresholds above 1e-12 that at least half of the
/// pairs crossed);
/// `separation-all`: the median separation over the pairs against time.
/// `exponent-vs-f` (when two or more frequencies have results): the collective exponent of
/// each exponential frequency with its standard error, the others at 0 by their law, and, when
/// `frf` names a sweep's `sweep.csv`, its response amplitude on the right-hand axis.
pub fn figures(root: &Path, frf: Option<&Path>) -> Result<Vec<PathBuf>, Error> {
    use crate::io::plot::Figure;
    let runs = results_under(root)?;
    let mut written = vec![];
    if runs.len() >= 2 {
        let table = exponent_table(root)?;
        let rows = std::fs::read_to_string(&table).map_err(Error::io("", &table))?;
        let mut by_law: Vec<(&str, Vec<(f64, f64)>)> =
            ["exponential", "saturating", "diffusive", "undecided"]
                .map(|l| (l, vec![]))
                .into();
        let (mut lo, mut hi) = (vec![], vec![]);
        for r in rows
            .lines()
            .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        {
            let c: Vec<&str> = r.split(',').collect();
            let f: f64 = c[0].parse().unwrap_or(f64::NAN);
            let lam: f64 = c[2].parse().unwrap_or(0.0);
            let err: f64 = c[3].parse().unwrap_or(0.0);
            if let Some((_, v)) = by_law.iter_mut().find(|(l, _)| *l == c[1]) {
                v.push((f, lam));
            }
            if c[1] == "exponential" {
                lo.push((f, lam - err));
                hi.push((f, lam + err));
            }
        }
        let mut fig = Figure::new(
            "Twins: the collective exponent against frequency",
            "excitation frequency (Hz)",
            "λ_c (1/s); 0 where the growth is not exponential",
        );
        for (law, pts) in by_law {
            if !pts.is_empty() {
                let label = match law {
                    "exponential" => "exponential (chaotic): λ_c ± stderr",
                    "saturating" => "saturating (periodic)",
                    "diffusive" => "diffusive (torus or noisy cycle)",
                    _ => "undecided",
                };
                fig = fig.scatter(label, pts);
            }
        }
        // Error bars: one unlabelled segment each, so the legend names the points once.
        for (l, h) in lo.iter().zip(&hi) {
            fig = fig.line("", vec![*l, *h]);
        }
        let (f_lo, f_hi) = (runs[0].0, runs[runs.len() - 1].0);
        if let Some(sweep) = frf {
            let text = std::fs::read_to_string(sweep)
                .map_err(|e| Error::option("--frf", format!("--frf {}: {e}", sweep.display())))?;
            let mut lines = text.lines().filter(|l| !l.starts_with('#'));
            let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
            let col = header
                .iter()
                .position(|h| *h == "x_half_pp_m")
                .ok_or_else(|| {
                    Error::option(
                        "--frf",
                        format!(
                            "--frf {}: no x_half_pp_m column (a sweep.csv of `pdamp sweep`)",
                            sweep.display()
                        ),
                    )
                })?;
            let pts: Vec<(f64, f64)> = lines
                .filter_map(|l| {
                    let c: Vec<&str> = l.split(',').collect();
                    Some((
                        c.first()?.parse().ok()?,
                        c.get(col)?.parse::<f64>().ok()? * 1e3,
                    ))
                })
                .filter(|(f, _)| (f_lo..=f_hi).contains(f))
                .collect();
            fig = fig.right_diamonds("the sweep's response (half peak-to-peak)", "x (mm)", pts);
        }
        for ext in ["svg", "png"] {
            let p = root.join(format!("exponent-vs-f.{ext}"));
            fig.save(&p)?;
            written.push(p);
        }
    }
    let mut lam = Figure::new(
        "Twins: finite-size Lyapunov exponent of the collective motion",
        "δ (separation / spread)",
        "λ(δ) (1/s)",
    )
    .log_log();
    let mut sep = Figure::new(
        "Twins: median separation of the collective motion",
        "t since the pair's start (s)",
        "separation / spread",
    )
    .log_log();
    for (f, dir) in &runs {
        let rows = numbers(&dir.join("fsle.csv"))?;
        let pairs_max = rows.iter().map(|r| r[3]).fold(0.0, f64::max);
        let pts: Vec<(f64, f64)> = rows
            .iter()
            // Below 1e-12 of the spread the first samples' jumps from δ₀ dominate.
            .filter(|r| r[0] >= 1e-12 && r[1].is_finite() && r[1] > 0.0 && 2.0 * r[3] >= pairs_max)
            .map(|r| (r[0], r[1]))
            .collect();
        lam = lam.line(&format!("{f} Hz"), pts);
        let rows = numbers(&dir.join("separations.csv"))?;
        let med: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| {
                let mut d: Vec<f64> = r[1..].to_vec();
                d.sort_by(f64::total_cmp);
                let m = d[d.len() / 2];
                (m > 0.0).then_some((r[0], m))
            })
            .collect();
        sep = sep.line(&format!("{f} Hz"), med);
    }
    for (fig, name) in [(lam, "fsle-all"), (sep, "separation-all")] {
        for ext in ["svg", "png"] {
            let p = root.join(format!("{name}.{ext}"));
            fig.save(&p)?;
            written.push(p);
        }
    }
    Ok(written)
}

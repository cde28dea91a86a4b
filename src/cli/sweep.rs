//! `pdamp sweep`: the paper's frequency sweep, local or as a Slurm job array, and `collect`.

use crate::io::shell::path_arg;
use crate::study::sweep::{self, Outcome, Plan, SweepEvent};
use std::path::PathBuf;
use std::sync::atomic::Ordering;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<Sub>,
    /// Scene file (TOML). Default: the bundled paper scene.
    pub scene: Option<PathBuf>,
    /// Frequencies, Hz: from:to:step (both ends included), a list, or both ("1:30:1,5.5").
    /// The default is the short sweep; the paper's is 0.5:30:0.5 (README: cost).
    #[arg(long, default_value = "5:25:1")]
    pub freqs: String,
    /// Simulated time per frequency, s (the paper ran 196.83 s; README: cost).
    #[arg(long, default_value_t = 0.6)]
    pub duration: f64,
    /// Start of the steady-state window, s (checked: see README) [default: duration/3].
    #[arg(long)]
    pub transient: Option<f64>,
    /// Time step, s [default: 1.75e-7, twice the paper's: reference/accuracy/README.md].
    #[arg(long, default_value_t = SWEEP_DT_S)]
    pub dt: f64,
    /// The DEM engine: reference or fast (issue 18) [default: the scene's run.engine,
    /// reference]. The engine is part of the scene, so its runs are told apart by their hash.
    #[arg(long, value_enum)]
    pub engine: Option<crate::scene::EngineKind>,
    /// Frequencies run at once [default: all cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "pdamp-out/sweep")]
    pub out: PathBuf,
    /// Checkpoint each run every S s of simulated time: a killed sweep resumes mid-frequency.
    #[arg(long, value_name = "S")]
    pub checkpoint_every: Option<f64>,
    /// Write a cluster job instead of running: `--emit slurm DIR` writes DIR/sweep.slurm.
    #[arg(long, num_args = 2, value_names = ["KIND", "DIR"])]
    pub emit: Option<Vec<String>>,
    /// Run only the frequency at this index of the plan in --out (a Slurm array task).
    #[arg(long)]
    pub task: Option<usize>,
    /// Settled-bed cache directory [default: $PDAMP_CACHE or .pdamp-cache; with --emit and
    /// --task: DIR/cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Allow a time step above the stability bound.
    #[arg(long)]
    pub force: bool,
    /// Cost the sweep instead of running it: per frequency the model `--model auto` would
    /// choose, the particle-steps and the core-hours from a one-period probe of its
    /// throughput; the total and the wall time on --jobs cores and as a Slurm array
    /// (written to OUT/estimate.json too).
    #[arg(long)]
    pub estimate: bool,
    /// Do not draw the figures at the end (`pdamp figures` draws them later).
    #[arg(long)]
    pub no_figures: bool,
    /// The damper model: dem (default); auto (per frequency the lumped model where the bed
    /// provably rests on the floor, the DEM elsewhere; `model` and `model_reason` columns); or
    /// lumped / impact for X(f) in seconds, written to OUT/sweep-MODEL.csv (`pdamp models`).
    #[arg(long, value_enum, default_value_t = crate::models::Model::Dem)]
    pub model: crate::models::Model,
    /// What each run keeps: full (series.csv and the compact record) or analysis (only the
    /// compact record the analysis and the figures read: a few MB per 196.83-s run).
    #[arg(long, value_enum, default_value_t = super::run::RecordMode::Full)]
    pub record: super::run::RecordMode,
    /// Where each run starts: lumped (the box and the resting bed on the lumped steady state,
    /// a short transient) or rest (the box at rest on its spring with the settled bed, as the
    /// paper presumably started).
    #[arg(long, value_enum, default_value_t = crate::study::sweep::Start::Lumped)]
    pub start: crate::study::sweep::Start,
}

/// The sweep's time step: twice the paper's 8.75e-8 s, chosen from the speed–accuracy chart
/// (reference/accuracy/README.md): at 2× every driven and regime point of predicted Verlet
/// meets the sweep's accuracy, the ledger residual is 6.7e-5 against 1e-3, and it is 1.70×
/// faster than the paper's step. The chart allows 4× too, but on the sweep's 12-s protocol
/// reference/paper/dt-convergence.csv measured X 2 % off at 4× (21 Hz), so 2× keeps a factor-2
/// margin.
pub const SWEEP_DT_S: f64 = 1.75e-7;

#[derive(clap::Subcommand)]
pub enum Sub {
    /// Merge the finished frequencies of DIR into sweep.csv and sweep.json; name the missing.
    Collect {
        dir: PathBuf,
        /// Redo each frequency's analysis from its series.csv first.
        #[arg(long)]
        reanalyse: bool,
    },
}

pub fn main(a: Args) -> Result<i32, String> {
    if let Some(Sub::Collect { dir, reanalyse }) = &a.command {
        return collect(dir, *reanalyse);
    }
    if let Some(k) = a.task {
        return task(&a, k);
    }
    let mut scene = super::load_scene(a.scene.as_deref())?;
    scene.run.duration_s = a.duration;
    scene.run.dt_s = a.dt;
    if let Some(e) = a.engine {
        scene.run.engine = e;
    }
    let freqs = sweep::parse_frequencies(&a.freqs)?;
    scene.excitation.frequency_hz = freqs[0];
    super::admit(
        &scene,
        Some(&freqs),
        crate::study::admit::Checks {
            duration: true,
            force: a.force,
        },
    )?;
    if let Some(s) = a.checkpoint_every {
        if !(s.is_finite() && s > 0.0) {
            return Err(format!(
                "--checkpoint-every must be a positive time in s, got {s}"
            ));
        }
    }
    let transient = a.transient.unwrap_or(scene.run.duration_s / 3.0);
    if !matches!(
        a.model,
        crate::models::Model::Dem | crate::models::Model::Auto
    ) {
        let cache = a
            .cache
            .clone()
            .unwrap_or_else(crate::io::cache::default_dir);
        let points =
            crate::study::model_runs::sweep(&scene, a.model, &freqs, transient, &a.out, &cache)?;
        println!("{:>8} {:>12} {:>10}", "f (Hz)", "X (mm)", "wall (s)");
        for p in &points {
            println!(
                "{:>8} {:>12.4} {:>10.3}",
                p.frequency_hz,
                p.x_first_harmonic_m * 1e3,
                p.wall_time_s
            );
        }
        println!(
            "pdamp sweep --model {}: {} frequencies; results in {}/sweep-{}.csv",
            a.model.name(),
            points.len(),
            a.out.display(),
            a.model.name()
        );
        return Ok(0);
    }
    let mut plan =
        Plan::new(&scene, freqs.clone(), transient, a.checkpoint_every)?.with_model(a.model)?;
    plan.record_only = a.record == super::run::RecordMode::Analysis;
    plan.start = a.start;

    if let Some(emit) = &a.emit {
        if emit[0] != "slurm" {
            return Err(format!("--emit {}: the only kind is slurm", emit[0]));
        }
        let dir = PathBuf::from(&emit[1]);
        let bin = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
        // A path no script can carry is refused here, before the plan is written (issue 40).
        sweep::slurm_script(&plan, &dir, &bin)?;
        let plan = sweep::open(&dir, &plan)?;
        let script = dir.join("sweep.slurm");
        crate::io::write_atomic(&script, sweep::slurm_script(&plan, &dir, &bin)?.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", script.display()))?;
        println!(
            "pdamp sweep: {} frequencies planned in {}\n  submit:  sbatch {}\n  merge:   pdamp sweep collect {}",
            plan.frequencies_hz.len(),
            dir.display(),
            path_arg(&script),
            path_arg(&dir)
        );
        return Ok(0);
    }

    if a.estimate {
        let cache_dir = a
            .cache
            .clone()
            .unwrap_or_else(crate::io::cache::default_dir);
        return estimate(&a, &plan, &freqs, &cache_dir);
    }
    let plan = sweep::open(&a.out, &plan)?;
    let cache_dir = a
        .cache
        .clone()
        .unwrap_or_else(crate::io::cache::default_dir);
    let jobs = super::jobs_or_all_cores(a.jobs);
    let steps = (scene.run.duration_s / scene.run.dt_s).round();
    eprintln!(
        "pdamp sweep: {} frequencies {}–{} Hz, {} s each at dt = {:e} s ({:.2e} particle-steps each), transient {:.4} s, {} jobs, into {}",
        freqs.len(),
        freqs[0],
        freqs[freqs.len() - 1],
        scene.run.duration_s,
        scene.run.dt_s,
        steps * scene.particles.count as f64,
        plan.transient_s,
        jobs,
        a.out.display()
    );
    let bed = settle(&plan, &cache_dir)?;
    let mut bar = crate::io::progress::StudyProgress::new("sweep", jobs.min(freqs.len()));
    let results = sweep::run_local(
        &plan,
        &freqs,
        &bed,
        &a.out,
        jobs,
        &super::INTERRUPTED,
        |ev| match ev {
            SweepEvent::Progress { fraction, running } => {
                let running: Vec<_> = running
                    .iter()
                    .map(|r| r.map(|(f, done)| (format!("{f:.3} Hz"), done)))
                    .collect();
                bar.update(fraction, &running)
            }
            SweepEvent::Finished { f_hz, outcome } => bar.println(&report(f_hz, outcome)),
        },
    );
    bar.finish();
    let c = sweep::collect(&a.out, false)?;
    print_collected(&c, &a.out);
    if !a.no_figures && !c.rows.is_empty() {
        match crate::study::figures::draw(&a.out, &a.out.join("figures"), true) {
            Ok((files, _)) => println!(
                "  figures: {} files in {}/figures (fig2-frf.png is the FRF)",
                files.len(),
                a.out.display()
            ),
            Err(e) => eprintln!("pdamp sweep: figures not drawn: {e}"),
        }
    }
    let failed = results
        .iter()
        .filter(|(_, o)| matches!(o, Outcome::Failed(_) | Outcome::Interrupted(_)))
        .count();
    let asked_missing = c
        .missing
        .iter()
        .filter(|(f, _)| freqs.iter().any(|g| (g - f).abs() < 1e-6))
        .count();
    let busy: Vec<String> = results
        .iter()
        .filter_map(|(f, o)| match o {
            Outcome::Busy(who) => Some(format!("{f} Hz ({who})")),
            _ => None,
        })
        .collect();
    if !busy.is_empty() {
        eprintln!(
            "pdamp sweep: still running in another process, left to it: {}; `pdamp sweep collect {}` merges them when they finish",
            busy.join(", "),
            path_arg(&a.out)
        );
    }
    if super::INTERRUPTED.load(Ordering::SeqCst) || failed > 0 || asked_missing > 0 {
        eprintln!(
            "pdamp sweep: INCOMPLETE: {asked_missing} of the {} frequencies asked for are missing; rerun the same command to continue",
            freqs.len()
        );
        return Ok(1);
    }
    Ok(0)
}

fn estimate(
    a: &Args,
    plan: &Plan,
    freqs: &[f64],
    cache_dir: &std::path::Path,
) -> Result<i32, String> {
    let scene = plan.scene()?;
    let jobs = super::jobs_or_all_cores(a.jobs);
    let bed = settle(plan, cache_dir)?;
    println!(
        "{:>8} {:>6} {:>8} {:>12} {:>12} {:>10} {:>10}",
        "f (Hz)", "auto", "a/g", "part-steps", "p-steps/s", "dem (ch)", "auto (ch)"
    );
    let e = crate::study::estimate::estimate(
        &scene,
        &bed.state,
        freqs,
        jobs,
        &super::INTERRUPTED,
        |_, r| {
            println!(
                "{:>8} {:>6} {:>8.3} {:>12.3e} {:>12.3e} {:>10.3} {:>10.3}",
                r.frequency_hz,
                r.auto_model,
                r.lumped_acceleration_g,
                r.particle_steps,
                r.particle_steps_per_s,
                r.dem_core_hours,
                r.auto_core_hours
            )
        },
    )?;
    println!(
        "pdamp sweep --estimate: {} frequencies, {} s each at dt = {:e} s: dem {:.1} core-hours, auto {:.1} ({:.0} % saved); wall {:.1} h (dem) / {:.1} h (auto) on {} cores, {:.1} h / {:.1} h as a {}-task Slurm array",
        freqs.len(),
        scene.run.duration_s,
        scene.run.dt_s,
        e.dem_core_hours,
        e.auto_core_hours,
        100.0 * (1.0 - e.auto_core_hours / e.dem_core_hours.max(f64::MIN_POSITIVE)),
        e.dem_wall_hours,
        e.auto_wall_hours,
        jobs,
        e.dem_array_wall_hours,
        e.auto_array_wall_hours,
        freqs.len()
    );
    // The default stays dem (README, "--model auto"): say when auto pays, and when it does not.
    let lumped = e
        .frequencies
        .iter()
        .filter(|r| r.auto_model == "lumped")
        .count();
    if a.model == crate::models::Model::Dem && lumped > 0 {
        let saved = 1.0 - e.auto_core_hours / e.dem_core_hours.max(f64::MIN_POSITIVE);
        if saved > 0.0 {
            println!(
                "  --model auto would save {:.0} % here: {lumped} frequencies rest on the floor, \
                 where the lumped model is exact",
                100.0 * saved
            );
        } else {
            println!(
                "  --model auto would cost {:.0} % more here: its 10-period proofs are longer \
                 than these runs",
                -100.0 * saved
            );
        }
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|err| format!("cannot create {}: {err}", a.out.display()))?;
    let path = a.out.join("estimate.json");
    let mut json = serde_json::to_value(&e).expect("serialises");
    json["provenance"] = serde_json::json!({
        "pdamp_version": env!("CARGO_PKG_VERSION"),
        "engine_revision": crate::dem::ENGINE_REVISION,
        "utc": crate::io::utc_now(),
        "command": std::iter::once("pdamp".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
        "timed_on": "core time of the probing thread (/proc/thread-self/schedstat), else wall time",
    });
    crate::io::write_atomic(
        &path,
        serde_json::to_string_pretty(&json)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(|err| format!("cannot write {}: {err}", path.display()))?;
    Ok(0)
}

fn settle(plan: &Plan, cache_dir: &std::path::Path) -> Result<sweep::SettledBed, String> {
    let scene = plan.scene()?;
    let mut bar = crate::io::progress::Progress::new("settling");
    let max = scene.prepare.settle_max_s;
    let bed = sweep::bed(plan, cache_dir, |t, ke| {
        bar.update(t / max, &format!("t = {t:.3} s KE = {ke:.2e} J"));
        !super::INTERRUPTED.load(Ordering::SeqCst)
    })?;
    bar.finish();
    Ok(bed)
}

fn task(a: &Args, k: usize) -> Result<i32, String> {
    let plan = sweep::read_plan(&a.out)?;
    let f = *plan.frequencies_hz.get(k).ok_or_else(|| {
        format!(
            "--task {k}: the plan in {} has {} frequencies (tasks 0–{})",
            a.out.display(),
            plan.frequencies_hz.len(),
            plan.frequencies_hz.len().saturating_sub(1)
        )
    })?;
    let cache_dir = a.cache.clone().unwrap_or_else(|| a.out.join("cache"));
    let bed = settle(&plan, &cache_dir)?;
    let outcome = sweep::run_frequency(&plan, f, &bed, &a.out, &super::INTERRUPTED, None);
    eprintln!("{}", report(f, &outcome));
    Ok(match outcome {
        Outcome::Done(_) | Outcome::Skipped => 0,
        _ => 1,
    })
}

fn report(f_hz: f64, o: &Outcome) -> String {
    match o {
        Outcome::Skipped => format!("pdamp sweep: {f_hz} Hz already complete, skipped"),
        Outcome::Done(r) => format!(
            "pdamp sweep: {f_hz} Hz done: X = {:.3} mm, η = {:.3}, {} ({})",
            r.x_first_harmonic_m * 1e3,
            r.loss_factor,
            r.regime,
            r.evidence
        ),
        Outcome::Failed(why) => format!("pdamp sweep: {f_hz} Hz FAILED: {why}"),
        Outcome::Interrupted(why) => format!("pdamp sweep: {f_hz} Hz interrupted: {why}"),
        Outcome::Busy(who) => format!("pdamp sweep: {f_hz} Hz skipped here: {who}"),
    }
}

fn collect(dir: &std::path::Path, reanalyse: bool) -> Result<i32, String> {
    let c = sweep::collect(dir, reanalyse)?;
    print_collected(&c, dir);
    Ok(if c.missing.is_empty() { 0 } else { 1 })
}

fn print_collected(c: &sweep::Collected, dir: &std::path::Path) {
    println!("   f (Hz)   X (mm)  X/X_lumped  η       floor/T ceil/T  MLE (1/s)  regime");
    let scene = c.plan.scene().ok();
    for r in &c.rows {
        let q = &r.response;
        let lumped = scene.as_ref().map_or(f64::NAN, |s| {
            crate::models::lumped_amplitude(
                &s.primary_system(),
                s.particles.count as f64 * s.particle_mass(),
                2.0 * std::f64::consts::PI * q.frequency_hz,
            )
        });
        println!(
            "  {:7.2}  {:7.3}  {:9.3}  {:6.4}  {:6.2}  {:6.2}  {:>9}  {}{}",
            q.frequency_hz,
            q.x_first_harmonic_m * 1e3,
            q.x_first_harmonic_m / lumped,
            q.loss_factor,
            q.floor_impacts_per_period,
            q.ceiling_impacts_per_period,
            q.mle_per_s.map_or("-".into(), |l| format!("{l:.2}")),
            q.regime,
            if q.steady { "" } else { " (not steady)" }
        );
    }
    println!(
        "pdamp sweep: {} of {} frequencies in {}/sweep.csv",
        c.rows.len(),
        c.plan.frequencies_hz.len(),
        dir.display()
    );
    for (f, why) in &c.missing {
        println!("  missing {f} Hz: {why}");
    }
    if let Some(m) = &c.fit_mass {
        println!(
            "  FRF fit, K U C fixed: M_eff = {:.4} ± {:.4} kg",
            m.m_eff, m.m_eff_se
        );
    }
    if let Some(m) = &c.fit_mass_damping {
        println!(
            "  FRF fit: M_eff = {:.4} ± {:.4} kg, C_eff = {:.2} ± {:.2} N s/m",
            m.m_eff, m.m_eff_se, m.c_eff, m.c_eff_se
        );
    }
    if let Some(e) = &c.fit_error {
        println!("  FRF fit: {e}");
    }
}

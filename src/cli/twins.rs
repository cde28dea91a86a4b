//! `pdamp twins`: twin runs of the DEM at one frequency and the collective motion's
//! finite-size Lyapunov exponent (study::twins, issue 35).

use crate::study::twins::{self, TwinPlan};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML). Default: the bundled paper scene.
    pub scene: Option<PathBuf>,
    /// Excitation frequency, Hz.
    #[arg(long, required_unless_present_any = ["figures", "freqs", "reread"], conflicts_with = "freqs")]
    pub freq: Option<f64>,
    /// Several frequencies, as `pdamp sweep --freqs` ("5:30:0.5", a list, or both): each one's
    /// twins into OUT/f-FREQ, one frequency after another (its pairs in parallel), resumable;
    /// then OUT/exponent.csv, the collective exponent against frequency (issue 35, item 7).
    #[arg(long)]
    pub freqs: Option<String>,
    /// Simulated time before the first pair starts, s (the bed reaches its attractor).
    #[arg(long, default_value_t = 10.0)]
    pub transient: f64,
    /// Pairs of twins, each started `--spacing` periods after the last.
    #[arg(long, default_value_t = 16)]
    pub pairs: usize,
    /// Forcing periods between two pairs' starts.
    #[arg(long, default_value_t = 4.0)]
    pub spacing: f64,
    /// Forcing periods each pair is followed for.
    #[arg(long, default_value_t = 30.0)]
    pub horizon: f64,
    /// Displacement of grain 0 in the second member, m.
    #[arg(long, default_value_t = 1e-9)]
    pub delta0: f64,
    /// Samples of the collective variables per forcing period.
    #[arg(long, default_value_t = 16)]
    pub per_period: usize,
    /// Time step, s [default: the sweep's, 1.75e-7].
    #[arg(long, default_value_t = super::sweep::SWEEP_DT_S)]
    pub dt: f64,
    /// The DEM engine [default: fast; its bits are checked against the reference by the
    /// conformance suite].
    #[arg(long, value_enum, default_value = "fast")]
    pub engine: crate::scene::EngineKind,
    /// Pairs run at once [default: all cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory [default: pdamp-out/twins-FHz, with --freqs pdamp-out/twins]; a rerun
    /// continues what is there.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Settled-bed cache directory [default: $PDAMP_CACHE or .pdamp-cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Allow a time step above the stability bound.
    #[arg(long)]
    pub force: bool,
    /// Cost the twins instead of running them: the particle-steps and the core-hours from a
    /// one-period probe of the engine at this frequency (as `pdamp sweep --estimate`), and the
    /// wall time on --jobs cores (the reference member alone, then the pairs in parallel).
    #[arg(long)]
    pub estimate: bool,
    /// Draw the figures of every `f-FREQ` twin directory under this one (λ(δ) of all, the
    /// median separation against time) instead of running.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// With --figures: a sweep's `sweep.csv` whose response amplitude is drawn beside the
    /// collective exponent (`exponent-vs-f`).
    #[arg(long, value_name = "SWEEP_CSV", requires = "figures")]
    pub frf: Option<PathBuf>,
    /// Read every finished `f-FREQ` twin directory under this one again by the current rule
    /// (λ(δ) and the growth law from its separations.csv; fsle.csv and twins.json rewritten,
    /// then exponent.csv), instead of running.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["figures", "freq", "freqs", "estimate"])]
    pub reread: Option<PathBuf>,
}

pub fn main(a: Args) -> Result<i32, String> {
    if let Some(root) = &a.reread {
        for (f, dir) in twins::finished_under(root)? {
            let r = twins::reread(&dir)?;
            println!("{f} Hz: {}", twins::describe(&r));
        }
        println!("wrote {}", twins::exponent_table(root)?.display());
        return Ok(0);
    }
    if let Some(root) = &a.figures {
        for p in twins::figures(root, a.frf.as_deref())? {
            println!("wrote {}", p.display());
        }
        return Ok(0);
    }
    if let Some(spec) = &a.freqs {
        let freqs = crate::study::sweep::parse_frequencies(spec)?;
        let root = a
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("pdamp-out/twins"));
        let mut core_hours = 0.0;
        for (i, &f) in freqs.iter().enumerate() {
            if super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst) {
                return Err(format!(
                    "interrupted before {f} Hz; {} of {} frequencies done in {} (a rerun \
                     continues)",
                    i,
                    freqs.len(),
                    root.display()
                ));
            }
            eprintln!(
                "pdamp twins: frequency {} of {}: {f} Hz",
                i + 1,
                freqs.len()
            );
            core_hours += one(&a, f, &root.join(twins::frequency_dir(f)))?;
        }
        if a.estimate {
            let jobs = super::jobs_or_all_cores(a.jobs);
            println!(
                "pdamp twins --estimate: {} frequencies, {core_hours:.1} core-hours in all \
                 (each frequency's reference member runs alone: see the lines above for the \
                 wall time on {jobs} cores)",
                freqs.len()
            );
            return Ok(0);
        }
        let table = twins::exponent_table(&root)?;
        println!(
            "the collective exponent against frequency: {}",
            table.display()
        );
        return Ok(0);
    }
    let freq = a.freq.ok_or("--freq is required")?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("pdamp-out/twins-{}Hz", freq)));
    one(&a, freq, &out).map(|_| 0)
}

/// The twins at one frequency into `out` (or, with --estimate, their cost): the core-hours
/// estimated, or 0 when run.
fn one(a: &Args, freq: f64, out: &std::path::Path) -> Result<f64, String> {
    let mut scene = super::load_scene(a.scene.as_deref())?;
    scene.excitation.frequency_hz = freq;
    scene.run.dt_s = a.dt;
    scene.run.engine = a.engine;
    super::admit(
        &scene,
        None,
        crate::study::admit::Checks {
            duration: false,
            force: a.force,
        },
    )?;
    let plan = TwinPlan {
        transient_s: a.transient,
        pairs: a.pairs,
        spacing_periods: a.spacing,
        horizon_periods: a.horizon,
        delta0_m: a.delta0,
        per_period: a.per_period,
    };
    plan.check()?;
    if a.freqs.is_some() && !a.estimate && twins::finished(out, &scene, &plan) {
        eprintln!(
            "pdamp twins: {freq} Hz finished earlier ({})",
            out.join("twins.json").display()
        );
        return Ok(0.0);
    }
    let cache = a
        .cache
        .clone()
        .unwrap_or_else(crate::io::cache::default_dir);
    let (bed, _, _) = crate::study::bed::settled(&scene, &cache, |_, _| {
        !super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    let periods =
        a.transient * freq + a.spacing * (a.pairs - 1) as f64 + a.horizon * (1 + a.pairs) as f64;
    eprintln!(
        "pdamp twins: {} Hz, {} pairs every {} periods followed for {} periods, δ₀ = {:e} m; \
         {:.0} periods to simulate ({:.2e} particle-steps), into {}",
        freq,
        a.pairs,
        a.spacing,
        a.horizon,
        a.delta0,
        periods,
        periods / freq / a.dt * bed.positions.len() as f64,
        out.display()
    );
    if a.estimate {
        let jobs = super::jobs_or_all_cores(a.jobs);
        let mut probe = scene.clone();
        probe.run.duration_s = periods / freq;
        let e = crate::study::estimate::estimate(
            &probe,
            &bed,
            &[freq],
            jobs,
            &super::INTERRUPTED,
            |_, _| {},
        )?;
        let hours = e.dem_core_hours;
        // The reference member runs alone; the pairs' second members share the cores.
        let reference =
            (a.transient * freq + a.spacing * (a.pairs - 1) as f64 + a.horizon) / periods;
        let wall = hours * (reference + (1.0 - reference) / jobs as f64);
        println!(
            "pdamp twins --estimate: {freq} Hz, {:.2e} particle-steps at {:.3e} a core-second: \
             {hours:.2} core-hours, {wall:.2} h on {jobs} cores",
            e.frequencies[0].particle_steps, e.frequencies[0].particle_steps_per_s
        );
        return Ok(hours);
    }
    let t = twins::run(
        &scene,
        &bed,
        &plan,
        out,
        super::jobs_or_all_cores(a.jobs),
        &super::INTERRUPTED,
        |line| eprintln!("{line}"),
    )?;
    println!(
        "{:>12} {:>12} {:>10} {:>6}",
        "delta", "lambda (1/s)", "stderr", "pairs"
    );
    for k in 0..t.fsle.delta.len() {
        if t.fsle.pairs[k] > 0 {
            println!(
                "{:>12.4e} {:>12.4} {:>10.4} {:>6}",
                t.fsle.delta[k], t.fsle.lambda[k], t.fsle.stderr[k], t.fsle.pairs[k]
            );
        }
    }
    println!(
        "pdamp twins at {} Hz: {}",
        freq,
        twins::describe(&t.reading)
    );
    println!(
        "results in {}/ (fsle.csv, separations.csv, twins.json)",
        out.display()
    );
    Ok(0.0)
}

use crate::dem::prepare;
use crate::io::cache;
use crate::models::Model;
use crate::study;
use std::path::PathBuf;

#[derive(clap::Args, Default)]
pub struct Args {
    /// Scene file (TOML). Default: the bundled paper scene (scenes/paper.toml).
    pub scene: Option<PathBuf>,
    /// Excitation frequency, Hz [default: the scene's, 14.5 for the paper scene].
    #[arg(long)]
    pub freq: Option<f64>,
    /// Simulated time after preparation, s [default: the scene's run.duration_s].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Time step, s [default: the scene's run.dt_s].
    #[arg(long)]
    pub dt: Option<f64>,
    /// The DEM engine: reference (the simple one every reference file rests on) or fast
    /// (issue 18; checked against the reference by the conformance suite)
    /// [default: the scene's run.engine, reference].
    #[arg(long, value_enum)]
    pub engine: Option<crate::scene::EngineKind>,
    /// Output directory [default: pdamp-out/run-<f>Hz].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write particle snapshots (CSV + VTK) every S seconds of simulated time.
    #[arg(long, value_name = "S")]
    pub snapshots: Option<f64>,
    /// Run even if dt is above the stability bound (the overlap guard still stops a blow-up).
    #[arg(long)]
    pub force: bool,
    /// Settled-bed cache directory [default: $PDAMP_CACHE or .pdamp-cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Write a checkpoint every S seconds of simulated time (and on Ctrl-C/SIGTERM).
    #[arg(long, value_name = "S")]
    pub checkpoint_every: Option<f64>,
    /// Continue the run in DIR from its checkpoint; the scene and options come from there.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "freq", "duration", "dt", "engine", "out", "snapshots", "checkpoint_every"])]
    pub resume: Option<PathBuf>,
    /// The damper model: dem (the grains, default), lumped (a mass on the box, eq. 4 with
    /// M + N m), impact (the bed as one inelastic body in the gap; see `pdamp models`), or
    /// auto (lumped where the bed provably rests on the floor, else dem).
    #[arg(long, value_enum, default_value_t = Model::Dem)]
    pub model: Model,
    /// With --model lumped|impact: start of the window X is measured over, s
    /// [default: duration/3].
    #[arg(long)]
    pub transient: Option<f64>,
    /// What the run keeps: full (series.csv of every output sample, and the compact record)
    /// or analysis (only the compact record the sweep's analysis and figures read: a few MB
    /// for 196.83 s where the series is ≈ 350 MB).
    #[arg(long, value_enum, default_value_t = RecordMode::Full)]
    pub record: RecordMode,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What a run writes (`--record`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordMode {
    /// series.csv of every output sample, and the compact record.
    #[default]
    Full,
    /// The compact record only.
    Analysis,
}

pub fn main(a: Args) -> Result<i32, String> {
    if let Some(dir) = &a.resume {
        let opts = study::run::RunOptions {
            show_progress: true,
            ..Default::default()
        };
        eprintln!("pdamp: resuming {} from its checkpoint", dir.display());
        let s = study::run::resume(dir, &opts, &super::INTERRUPTED)?;
        print_summary(&s, a.json, dir, None);
        return Ok(if s.complete { 0 } else { 1 });
    }
    if let Some(s) = a.checkpoint_every {
        if !(s.is_finite() && s > 0.0) {
            return Err(format!(
                "--checkpoint-every must be a positive time in s, got {s}"
            ));
        }
    }
    let mut scene = super::load_scene(a.scene.as_deref())?;
    if let Some(f) = a.freq {
        scene.excitation.frequency_hz = f;
    }
    if let Some(d) = a.duration {
        scene.run.duration_s = d;
    }
    if let Some(dt) = a.dt {
        scene.run.dt_s = dt;
    }
    if let Some(e) = a.engine {
        scene.run.engine = e;
    }
    super::admit(
        &scene,
        None,
        crate::study::admit::Checks {
            duration: true,
            force: a.force,
        },
    )?;
    let out = a.out.unwrap_or_else(|| {
        PathBuf::from(format!("pdamp-out/run-{}Hz", scene.excitation.frequency_hz))
    });
    let cache_dir = a.cache.unwrap_or_else(cache::default_dir);
    let cheap = |model: Model| -> Result<i32, String> {
        let transient = a.transient.unwrap_or(scene.run.duration_s / 3.0);
        let p = crate::study::model_runs::run(&scene, model, transient, &out, &cache_dir)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&p).expect("serialises"));
        } else {
            println!(
                "pdamp run --model {}: X = {:.4} mm at {} Hz ({:.3} s wall); results in {}/ (model.csv, summary.json)",
                model.name(),
                p.x_first_harmonic_m * 1e3,
                p.frequency_hz,
                p.wall_time_s,
                out.display()
            );
        }
        Ok(0)
    };
    if matches!(a.model, Model::Lumped | Model::Impact) {
        return cheap(a.model);
    }
    eprintln!(
        "pdamp: scene {} ({}), f = {} Hz, dt = {:e} s, {} s",
        super::scene_label(a.scene.as_ref()),
        scene.hash(),
        scene.excitation.frequency_hz,
        scene.run.dt_s,
        scene.run.duration_s
    );

    let mut bar = crate::io::progress::Progress::new("settling");
    let max = scene.prepare.settle_max_s;
    let (settled, report, cached) = crate::study::bed::settled(&scene, &cache_dir, |t, ke| {
        bar.update(t / max, &format!("t = {t:.3} s KE = {ke:.2e} J"));
        !super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    bar.finish();
    eprintln!(
        "pdamp: settled bed {} ({}): height 2<z> = {:.2} mm, top {:.2} mm, KE {:.2e} J",
        if cached { "from cache" } else { "prepared" },
        cache::path_for(&cache_dir, &scene).display(),
        report.bed_height_m * 1e3,
        report.top_m * 1e3,
        report.kinetic_energy_j
    );
    if a.model == Model::Auto {
        let c = crate::study::auto::choose(&scene, &settled, &super::INTERRUPTED)?;
        eprintln!("pdamp run --model auto: {} ({})", c.model.name(), c.reason);
        if c.model == Model::Lumped {
            return cheap(Model::Lumped);
        }
    }
    let start = prepare::start_state(&scene, &settled);
    let opts = study::run::RunOptions {
        out_dir: out.clone(),
        snapshot_interval_s: a.snapshots,
        show_progress: true,
        checkpoint_every_s: a.checkpoint_every,
        step_counter: None,
        record_only: a.record == RecordMode::Analysis,
    };
    let s = study::run::run(
        &scene,
        start,
        Some((report, cached)),
        &opts,
        &super::INTERRUPTED,
    )?;
    print_summary(&s, a.json, &out, Some(report.bed_height_m));
    Ok(if s.complete { 0 } else { 1 })
}

fn print_summary(
    s: &study::run::RunSummary,
    json: bool,
    out: &std::path::Path,
    bed_m: Option<f64>,
) {
    if json {
        println!("{}", serde_json::to_string_pretty(s).expect("serialises"));
        return;
    }
    println!(
        "pdamp run: {} in {:.1} s wall ({:.3e} particle-steps/s)",
        if s.complete { "complete" } else { "INCOMPLETE" },
        s.wall_time_s,
        s.particle_steps_per_s
    );
    println!(
        "  simulated        {:.4} s of {} s at f = {} Hz ({} steps)",
        s.simulated_s, s.duration_s, s.frequency_hz, s.steps
    );
    println!(
        "  box amplitude X  {:.3} mm (half peak-to-peak, second half); empty box at this f: {:.3} mm",
        s.box_amplitude_half_pp_m * 1e3,
        s.empty_box_amplitude_m * 1e3
    );
    println!(
        "  grain dissipation {:.4} W (second half)",
        s.grain_dissipation_w
    );
    println!(
        "  energy ledger residual {:.2e} (relative), {:.2e} J",
        s.balance_residual_rel, s.balance_residual_j
    );
    if let Some(h) = bed_m {
        println!("  settled bed height {:.2} mm (paper ≈ 39 mm)", h * 1e3);
    }
    println!("  results in {}/ ({})", out.display(), s.files.join(", "));
    if let Some(why) = &s.stopped_because {
        println!("  stopped: {why}");
    }
}

//! The command line. Each subcommand parses its options, calls the library and prints a
//! human summary (or JSON with `--json`). Errors go to stderr with a non-zero exit.
//!
//! The binary is [`main`]; a program runs a subcommand as the shell does with [`run`]:
//!
//! ```
//! // `pdamp generate sine -n 100 -o sine.csv` in a temporary directory; 0 is success.
//! let out = std::env::temp_dir().join(format!("pdamp-doc-{}.csv", std::process::id()));
//! let code = pdamp::cli::run(["pdamp", "generate", "sine", "-n", "100", "-o", out.to_str().unwrap()]);
//! assert_eq!(code, 0);
//! assert!(std::fs::read_to_string(&out).unwrap().lines().count() > 100);
//! # std::fs::remove_file(out).ok();
//! ```

mod analyze;
mod bench;
mod chart;
mod collide;
mod figures;
mod gapscan;
mod generate;
mod info;
mod liggghts;
mod models;
mod run;
mod sweep;
mod twins;
mod upgrade;
mod verify;
mod witnesses;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Set by Ctrl-C (and SIGTERM); long runs stop at the next sample and say so.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "pdamp",
    version,
    about = "Particle damper DEM (Sánchez & Carlevaro) and TISEAN-style nonlinear time-series analysis"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (default: the bundled paper scene at 14.5 Hz).
    Run(run::Args),
    /// Print a scene's derived numbers: stiffness, stability bound, Rayleigh time, e(v).
    Info(info::Args),
    /// One head-on collision through the full engine: restitution and contact duration.
    Collide(collide::Args),
    /// Time-series analysis of a CSV column (spectrum, poincare, embed, mutual, fnn, lyapunov, frf-fit, amplitude).
    Analyze(analyze::Args),
    /// Particle-steps per second on one core, against LIGGGHTS and LAMMPS when installed.
    Bench(bench::Args),
    /// LIGGGHTS cross-check: write, run, regenerate reference data, compare.
    Liggghts(liggghts::Args),
    /// The paper's frequency sweep: parallel, resumable, or as a Slurm job array; `collect`.
    Sweep(sweep::Args),
    /// The paper's figures (FRF, per-frequency details, attractors) from a sweep directory.
    Figures(figures::Args),
    /// The damper at one frequency for a range of box heights: X, power, effective mass.
    GapScan(gapscan::Args),
    /// Twin runs at one frequency: does the collective motion forget its start? λ(δ).
    Twins(twins::Args),
    /// The 0-1 test and a surrogate test of determinism on run records' sections.
    Witnesses(witnesses::Args),
    /// The cheaper damper models (lumped, impact) against a DEM sweep, with their cost.
    Models(models::Args),
    /// Speed against accuracy: every integrator over a ladder of δt until it fails (issue 7).
    Chart(chart::Args),
    /// A candidate's output (another integrator, f32, GPU, another DEM code) against pdamp's
    /// reference for a case, with the chart's tolerances: pass or fail per observable.
    Verify(verify::Args),
    /// Write a known system's time series (henon, logistic, lorenz, rossler, sine) as CSV.
    Generate(generate::Args),
    /// Bring run or sweep directories written by an older pdamp to the current record format.
    Upgrade(upgrade::Args),
}

/// `pdamp` with the process's arguments, Ctrl-C and SIGTERM stopping long runs cleanly.
pub fn main() -> i32 {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst));
    run(std::env::args_os())
}

/// `pdamp` with `args` (the first is the program's name): the exit code, 0 on success, 2 on
/// an error (printed to stderr). Help and argument errors exit the process, as clap does.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    let result = match cli.command {
        None => run::main(run::Args::default()),
        Some(Command::Run(a)) => run::main(a),
        Some(Command::Info(a)) => info::main(a),
        Some(Command::Collide(a)) => collide::main(a),
        Some(Command::Analyze(a)) => analyze::main(a),
        Some(Command::Bench(a)) => bench::main(a),
        Some(Command::Generate(a)) => generate::main(a),
        Some(Command::Liggghts(a)) => liggghts::main(a),
        Some(Command::Sweep(a)) => sweep::main(a),
        Some(Command::Figures(a)) => figures::main(a),
        Some(Command::GapScan(a)) => gapscan::main(a),
        Some(Command::Twins(a)) => twins::main(a),
        Some(Command::Witnesses(a)) => witnesses::main(a),
        Some(Command::Models(a)) => models::main(a),
        Some(Command::Chart(a)) => chart::main(a),
        Some(Command::Verify(a)) => verify::main(a),
        Some(Command::Upgrade(a)) => upgrade::main(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("pdamp: error: {e}");
            2
        }
    }
}

/// `--jobs`, or every core the machine has.
pub(crate) fn jobs_or_all_cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

/// The scene at `path`, or the bundled paper scene.
pub(crate) fn load_scene(path: Option<&Path>) -> Result<crate::scene::Scene, String> {
    match path {
        Some(p) => crate::scene::Scene::load(p).map_err(|e| e.to_string()),
        None => Ok(crate::scene::Scene::paper()),
    }
}

/// Whether `scene`, after the command line's overrides, is valid and admitted by
/// [`crate::study::admit`]: `Ok` after a printed warning for each check `--force` overrode,
/// or the refusal's message.
pub(crate) fn admit(
    scene: &crate::scene::Scene,
    sweep_hz: Option<&[f64]>,
    checks: crate::study::admit::Checks,
) -> Result<(), String> {
    scene
        .validate()
        .map_err(|e| format!("{e} (after command-line overrides)"))?;
    for e in crate::study::admit::admit(scene, sweep_hz, checks)? {
        eprintln!("pdamp: warning (--force): {e}");
    }
    Ok(())
}

pub(crate) fn scene_label(path: Option<&PathBuf>) -> String {
    path.map(|p| p.display().to_string())
        .unwrap_or_else(|| "scenes/paper.toml (bundled)".into())
}

//! `pdamp liggghts write|run|regen|compare` (issue 4).

use crate::dem::State;
use crate::liggghts::cases::{self, Case};
use crate::liggghts::setup::Setup;
use crate::liggghts::{committed, runner, steady, Peer};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Write a case's LIGGGHTS deck, data file and mesh.
    Write {
        /// Case name (pp-1, pw-0.3, oblique, sliding, settled-bed, shaken-14.5, coupled-empty-15,
        /// coupled-15, …; a wrong name lists them all).
        #[arg(long)]
        case: String,
        /// Scene [default: the bundled paper scene].
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Output directory [default: liggghts/cases/NAME].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a written case with LIGGGHTS and report its errors verbatim.
    Run {
        dir: PathBuf,
        /// MPI processes (mpirun -np N).
        #[arg(long, default_value_t = 1)]
        np: usize,
    },
    /// Rerun LIGGGHTS on every case (or one) and rewrite reference/liggghts/ (never on failure).
    Regen {
        #[arg(long)]
        case: Option<String>,
        #[arg(long, default_value = "reference/liggghts")]
        reference: PathBuf,
    },
    /// Run pdamp on the cases and compare with the committed reference data.
    Compare {
        #[arg(long)]
        case: Option<String>,
        #[arg(long, default_value = "reference/liggghts")]
        reference: PathBuf,
        /// Also write the table to reference/liggghts/README.md.
        #[arg(long)]
        write_table: bool,
    },
}

fn selected(case: &Option<String>) -> Result<Vec<Case>, String> {
    match case {
        Some(n) => Ok(vec![cases::find(n)?]),
        None => Ok(cases::all()),
    }
}

/// The paper scene's settled bed, settled now (never from the cache: the reference must come
/// from the current code's bed, and settling is chaotic, so any change to the step changes it).
fn settled(scene: &Scene) -> Result<State, String> {
    Ok(crate::dem::prepare::settle(scene, |_, _| {
        !super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
    })
    .map_err(|e| e.to_string())?
    .0)
}

/// The runs of a case (one, or a steady case's ensemble).
fn setups(case: &Case, scene: &Scene) -> Result<Vec<Setup>, String> {
    let bed = if case.kind.needs_settled_bed() {
        Some(settled(scene)?)
    } else {
        None
    };
    Ok(cases::ensemble(case, scene, bed.as_ref())?)
}

/// Where run `k` of a case is written inside the case directory: the directory itself for a
/// single run, `run<k>/` for a steady ensemble.
fn run_dir(dir: &Path, setups: &[Setup], k: usize) -> PathBuf {
    if setups.len() == 1 {
        dir.to_path_buf()
    } else {
        dir.join(format!("run{k}"))
    }
}

/// The written runs under `dir`: `dir` itself, or its `run<k>/` ensemble members.
fn written_runs(dir: &Path) -> Result<Vec<PathBuf>, String> {
    if dir.join("in.case").exists() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let runs: Vec<PathBuf> = (0..)
        .map(|k| dir.join(format!("run{k}")))
        .take_while(|d| d.join("in.case").exists())
        .collect();
    if runs.is_empty() {
        return Err(format!(
            "{} has no in.case (nor run0/in.case): write a case with `pdamp liggghts write --case NAME --out {}`",
            dir.display(),
            crate::io::shell::path_arg(dir)
        ));
    }
    Ok(runs)
}

/// Run LIGGGHTS in each directory: at once when serial (one process each), one after the
/// other with `mpirun -np N`. Returns each run's log or its error.
fn run_all(dirs: &[PathBuf], np: usize) -> Vec<Result<String, crate::liggghts::PeerError>> {
    if np > 1 {
        return dirs
            .iter()
            .map(|d| runner::run_np(Peer::Liggghts, d, "in.case", np))
            .collect();
    }
    crate::liggghts::each_at_once(dirs, |d| runner::run(Peer::Liggghts, d, "in.case"))
}

pub fn main(a: Args) -> Result<i32, String> {
    match a.action {
        Action::Write { case, scene, out } => {
            let scene = super::load_scene(scene.as_deref())?;
            let case = cases::find(&case)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("liggghts/cases").join(&case.name));
            let runs = setups(&case, &scene)?;
            for (k, s) in runs.iter().enumerate() {
                cases::write(s, &run_dir(&dir, &runs, k))?;
            }
            println!(
                "wrote {}/ ({}in.case, particles.data{}); run it with `pdamp liggghts run {}`",
                dir.display(),
                if runs.len() > 1 {
                    format!(
                        "{} ensemble runs run0…run{}, each with ",
                        runs.len(),
                        runs.len() - 1
                    )
                } else {
                    String::new()
                },
                if runs[0].walls { ", box.stl" } else { "" },
                crate::io::shell::path_arg(&dir)
            );
        }
        Action::Run { dir, np } => {
            let dirs = written_runs(&dir)?;
            let mut failed = false;
            for (d, log) in dirs.iter().zip(run_all(&dirs, np)) {
                let log = match log {
                    Ok(l) => l,
                    Err(e) => {
                        eprintln!("{e}");
                        failed = true;
                        continue;
                    }
                };
                let Some((secs, steps, atoms)) = runner::loop_time(&log) else {
                    eprintln!(
                        "no `Loop time` line in {}/log.txt: run incomplete",
                        d.display()
                    );
                    failed = true;
                    continue;
                };
                let outputs = ["traj.dump", "wall_force.txt", "record.txt"]
                    .into_iter()
                    .filter(|f| d.join(f).exists())
                    .collect::<Vec<_>>()
                    .join(", ");
                println!(
                    "{}: {steps} steps, {atoms} atoms, {secs:.2} s on {np} process{}; outputs {outputs} in {}",
                    runner::version(&log),
                    if np > 1 { "es" } else { "" },
                    d.display()
                );
            }
            return Ok(i32::from(failed));
        }
        Action::Regen {
            case,
            reference: refdir,
        } => {
            let scene = Scene::paper();
            std::fs::create_dir_all(&refdir)
                .map_err(|e| format!("cannot create {}: {e}", refdir.display()))?;
            let mut failed = 0;
            for c in selected(&case)? {
                match regen_one(&c, &scene, &refdir) {
                    Ok(p) => println!("{}: wrote {}", c.name, p.display()),
                    Err(e) => {
                        failed += 1;
                        eprintln!("{}: FAILED, reference left as it was: {e}", c.name);
                    }
                }
            }
            return Ok(if failed == 0 { 0 } else { 1 });
        }
        Action::Compare {
            case,
            reference: refdir,
            write_table,
        } => {
            let scene = Scene::paper();
            let mut rows = Vec::new();
            let mut missing = Vec::new();
            for c in selected(&case)? {
                let path = refdir.join(format!("{}.csv", c.name));
                if !path.exists() {
                    eprintln!(
                        "{}: no reference {} yet; make it with `pdamp liggghts regen --case {}`",
                        c.name,
                        path.display(),
                        crate::io::shell::quote(&c.name)
                    );
                    missing.push(c.name.clone());
                    continue;
                }
                let r = committed::parse(&path)?;
                rows.extend(committed::compare(&c, &setups(&c, &scene)?, &r)?);
            }
            let mut table = table(&rows);
            if !missing.is_empty() {
                table += &format!(
                    "\nNot compared (no LIGGGHTS reference committed yet): {}.\n",
                    missing.join(", ")
                );
            }
            print!("{table}");
            if write_table {
                let text = format!("{}\n{table}", include_str!("../liggghts/README.head.md"));
                std::fs::write(refdir.join("README.md"), text)
                    .map_err(|e| format!("cannot write the table: {e}"))?;
            }
            return Ok(if rows.iter().all(|r| r.pass) && missing.is_empty() {
                0
            } else {
                1
            });
        }
    }
    Ok(0)
}

fn regen_one(c: &Case, scene: &Scene, refdir: &Path) -> Result<PathBuf, String> {
    let runs = setups(c, scene)?;
    let dir = PathBuf::from("pdamp-out/liggghts").join(&c.name);
    let _ = std::fs::remove_dir_all(&dir);
    let dirs: Vec<PathBuf> = (0..runs.len()).map(|k| run_dir(&dir, &runs, k)).collect();
    for (s, d) in runs.iter().zip(&dirs) {
        cases::write(s, d)?;
    }
    let logs = run_all(&dirs, 1)
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let values = if let Some(shake) = &runs[0].shake {
        let mut stats = runs
            .iter()
            .zip(&dirs)
            .map(|(s, d)| steady::statistics(&steady::read(s, shake, d)?, shake))
            .collect::<Result<Vec<_>, _>>()?;
        eprint!("{} LIGGGHTS:\n{}", c.name, steady::describe(&stats));
        if stats.len() > 1 {
            steady::ensemble_rows(&stats)
        } else {
            stats.remove(0)
        }
    } else {
        cases::evaluate(c, &runs[0], &cases::read(&runs[0], &dirs[0])?)?
    };
    let path = refdir.join(format!("{}.csv", c.name));
    crate::io::write_atomic(
        &path,
        committed::format(c, &runs, &runner::version(&logs[0]), &values).as_bytes(),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

fn table(rows: &[committed::Comparison]) -> String {
    let mut s = String::from("| case | quantity | pdamp conventions | pdamp | LIGGGHTS | difference | tolerance | pass |\n|---|---|---|---|---|---|---|---|\n");
    // A steady case's value is its ensemble mean ± the sample standard deviation of one run.
    let value = |v: f64, spread: f64| {
        if spread > 0.0 {
            format!("{v:.6e} ± {spread:.1e}")
        } else {
            format!("{v:.10e}")
        }
    };
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.2e} | {:.1e} | {} |\n",
            r.case,
            r.quantity,
            r.conventions,
            value(r.pdamp, r.pdamp_spread),
            value(r.liggghts, r.liggghts_spread),
            r.difference,
            r.tolerance,
            if r.pass { "yes" } else { "**no**" }
        ));
    }
    s
}

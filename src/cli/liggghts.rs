//! `pdamp liggghts write|run|regen|compare` (issue 4).

use crate::dem::State;
use crate::liggghts::cases::{self, Case, Kind};
use crate::liggghts::{reference, runner, Peer};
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
        /// Case name (pp-1, pw-0.3, oblique, sliding, settled-bed, …).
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

fn setup(case: &Case, scene: &Scene) -> Result<cases::Setup, String> {
    let bed = if case.kind == Kind::SettledBed {
        Some(settled(scene)?)
    } else {
        None
    };
    cases::setup(case, scene, bed.as_ref())
}

pub fn main(a: Args) -> Result<i32, String> {
    match a.action {
        Action::Write { case, scene, out } => {
            let scene = super::load_scene(scene.as_deref())?;
            let case = cases::find(&case)?;
            let dir = out.unwrap_or_else(|| PathBuf::from("liggghts/cases").join(&case.name));
            cases::write(&setup(&case, &scene)?, &dir)?;
            println!(
                "wrote {}/ (in.case, particles.data{}); run it with `pdamp liggghts run {}`",
                dir.display(),
                if dir.join("box.stl").exists() {
                    ", box.stl"
                } else {
                    ""
                },
                dir.display()
            );
        }
        Action::Run { dir, np } => {
            let log = runner::run_np(Peer::Liggghts, &dir, "in.case", np)?;
            let (secs, steps, atoms) = runner::loop_time(&log).ok_or_else(|| {
                format!(
                    "no `Loop time` line in {}/log.txt: run incomplete",
                    dir.display()
                )
            })?;
            println!(
                "{}: {steps} steps, {atoms} atoms, {secs:.2} s; outputs traj.dump{} in {}",
                runner::version(&log),
                if dir.join("wall_force.txt").exists() {
                    ", wall_force.txt"
                } else {
                    ""
                },
                dir.display()
            );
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
            for c in selected(&case)? {
                let r = reference::parse(&refdir.join(format!("{}.csv", c.name)))?;
                rows.extend(reference::compare(&c, &setup(&c, &scene)?, &r)?);
            }
            let table = table(&rows);
            print!("{table}");
            if write_table {
                let text = format!("# LIGGGHTS cross-check\n\nEvery case's reference data (`<case>.csv`) was produced by `pdamp liggghts regen` from decks that\npdamp writes (`pdamp liggghts write --case NAME`); this table by `pdamp liggghts compare\n--write-table`. `pdamp` rows use pdamp's conventions (predicted damping velocity, lever arm R),\n`liggghts` rows pdamp run with LIGGGHTS' (half-step velocity, lever arm R − α/2). Tolerances are\nexplained in `src/liggghts/reference.rs`.\n\n\
What it shows: with the same conventions the two codes agree to round-off in every collision,\n\
the oblique impact and the slide, so the mapping of SPEC §4 and both implementations of eqs. 1–2\n\
are the same physics. With pdamp's own conventions e agrees within 1e-4; LIGGGHTS' contacts end\n\
slightly early (its damping sees half-step velocities, a first-order error that halves with δt,\n\
tested), and its R − α/2 lever arm changes the oblique spin by a few 1e-3; the settled bed's\n\
height and mean wall force agree within 1 % and the wall force equals the weight within 1 %.\n\n\
Regenerate with `pdamp liggghts regen` (needs `liggghts`; a failed case leaves its file as it\n\
was), compare with `pdamp liggghts compare --write-table`; `cargo test` checks the same without\n\
LIGGGHTS, and reruns three cases live when it is installed.\n\n{table}");
                std::fs::write(refdir.join("README.md"), text)
                    .map_err(|e| format!("cannot write the table: {e}"))?;
            }
            return Ok(if rows.iter().all(|r| r.pass) { 0 } else { 1 });
        }
    }
    Ok(0)
}

fn regen_one(c: &Case, scene: &Scene, refdir: &Path) -> Result<PathBuf, String> {
    let s = setup(c, scene)?;
    let dir = PathBuf::from("pdamp-out/liggghts").join(&c.name);
    let _ = std::fs::remove_dir_all(&dir);
    cases::write(&s, &dir)?;
    let log = runner::run(Peer::Liggghts, &dir, "in.case")?;
    let tr = cases::read(&s, &dir)?;
    let values = cases::evaluate(c, &s, &tr)?;
    let path = refdir.join(format!("{}.csv", c.name));
    crate::io::write_atomic(
        &path,
        reference::format(c, &s, &runner::version(&log), &values).as_bytes(),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}

fn table(rows: &[reference::Row]) -> String {
    let mut s = String::from("| case | quantity | pdamp conventions | pdamp | LIGGGHTS | difference | tolerance | pass |\n|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.10e} | {:.10e} | {:.2e} | {:.1e} | {} |\n",
            r.case,
            r.quantity,
            r.conventions,
            r.pdamp,
            r.liggghts,
            r.difference,
            r.tolerance,
            if r.pass { "yes" } else { "**no**" }
        ));
    }
    s
}

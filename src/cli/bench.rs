//! `pdamp bench`: particle-steps per second on one core for (a) the settled bed at rest and
//! (b) the bed in a box shaken 6 mm at 15 Hz, and the same two scenes run by LIGGGHTS and
//! LAMMPS in the same session when they are installed, reported as ratios (issue 2).

use crate::dem::{prepare, Engine};
use crate::io::cache;
use crate::scene::{Motion, Scene};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Simulated time per measurement, s (0.1 s is 1.5 periods of the shaken box).
    #[arg(long, default_value_t = 0.1)]
    duration: f64,
    /// Repeat each measurement this many times and keep the best (noise on a shared machine).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Also run LIGGGHTS and LAMMPS (if installed) on the same scenes.
    #[arg(long)]
    peers: bool,
    /// Work directory for the peers' decks and logs.
    #[arg(long, default_value = "pdamp-out/bench")]
    out: PathBuf,
    /// Scene [default: the bundled paper scene].
    scene: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

/// The two benchmark scenes from a base scene: settled bed in a fixed box, and the box
/// shaken ±6 mm at 15 Hz (prescribed, z = A sin ωt as the peers' `wiggle`), both with the
/// base scene's dt.
pub fn scenes(base: &Scene) -> [(&'static str, Scene); 2] {
    let mut rest = base.clone();
    rest.primary.motion = Motion::Fixed;
    let mut shaken = base.clone();
    shaken.primary.motion = Motion::Prescribed;
    shaken.primary.prescribed_amplitude_m = 0.006;
    shaken.primary.prescribed_phase_rad = -std::f64::consts::FRAC_PI_2;
    shaken.excitation.frequency_hz = 15.0;
    [
        ("settled bed at rest", rest),
        ("box shaken 6 mm at 15 Hz", shaken),
    ]
}

/// Best particle-steps per second over `repeats` runs of `duration` s from `start`.
pub fn measure(
    scene: &Scene,
    start: &crate::dem::State,
    duration: f64,
    repeats: usize,
) -> Result<f64, String> {
    let steps = (duration / scene.run.dt_s) as u64;
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut e =
            Engine::new(scene, prepare::start_state(scene, start)).map_err(|e| e.to_string())?;
        let t = Instant::now();
        for _ in 0..steps {
            e.step().map_err(|e| e.to_string())?;
        }
        let secs = t.elapsed().as_secs_f64();
        best = best.max(e.state.positions.len() as f64 * steps as f64 / secs);
    }
    Ok(best)
}

pub fn main(a: Args) -> Result<i32, String> {
    let base = super::load_scene(a.scene.as_deref())?;
    let (settled, report, _) = crate::study::bed::settled(&base, &cache::default_dir(), |_, _| {
        !super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
    })?;
    eprintln!(
        "pdamp bench: {} particles, dt = {:e} s, {} s per measurement, best of {}",
        base.particles.count, base.run.dt_s, a.duration, a.repeats
    );
    let mut rows = Vec::new();
    for (name, scene) in scenes(&base) {
        let ours = measure(&scene, &settled, a.duration, a.repeats)?;
        let mut row = serde_json::json!({"scene": name, "pdamp_particle_steps_per_s": ours});
        if a.peers {
            for peer in [
                crate::liggghts::Peer::Liggghts,
                crate::liggghts::Peer::Lammps,
            ] {
                match crate::liggghts::bench::run_peer(peer, &scene, &settled, a.duration, &a.out) {
                    Ok(rate) => {
                        row[format!("{}_particle_steps_per_s", peer.name())] = rate.into();
                        row[format!("ratio_vs_{}", peer.name())] = (ours / rate).into();
                    }
                    Err(e) => eprintln!("pdamp bench: {} skipped: {e}", peer.name()),
                }
            }
        }
        eprintln!("  {name}: {row}");
        rows.push(row);
    }
    let out = serde_json::json!({"date_utc": crate::io::utc_now(), "particles": base.particles.count, "dt_s": base.run.dt_s, "settled_bed_height_m": report.bed_height_m, "results": rows});
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("serialises")
        );
    } else {
        for r in &rows {
            println!(
                "{}: pdamp {:.3e} particle-steps/s{}{}",
                r["scene"].as_str().unwrap_or(""),
                r["pdamp_particle_steps_per_s"].as_f64().unwrap_or(0.0),
                r.get("liggghts_particle_steps_per_s")
                    .map(|v| format!(
                        "; LIGGGHTS {:.3e} (pdamp/LIGGGHTS {:.2})",
                        v.as_f64().unwrap_or(0.0),
                        r["ratio_vs_liggghts"].as_f64().unwrap_or(0.0)
                    ))
                    .unwrap_or_default(),
                r.get("lammps_particle_steps_per_s")
                    .map(|v| format!(
                        "; LAMMPS {:.3e} (pdamp/LAMMPS {:.2})",
                        v.as_f64().unwrap_or(0.0),
                        r["ratio_vs_lammps"].as_f64().unwrap_or(0.0)
                    ))
                    .unwrap_or_default()
            );
        }
    }
    Ok(0)
}

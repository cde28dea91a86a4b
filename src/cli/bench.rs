//! `pdamp bench`: particle-steps per second on one core for (a) the settled bed at rest and
//! (b) the bed in a box shaken 6 mm at 15 Hz, and the same two scenes run by LIGGGHTS and
//! LAMMPS in the same session when they are installed, reported as ratios (issue 2).

use crate::dem::prepare;
use crate::io::cache;
use crate::scene::{EngineKind, Motion, Scene};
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
    /// Grain counts to measure, e.g. 250,1000,4000,16000: the scene with `count` = N and the
    /// box widened (lx = ly ∝ √N) at the same fill height (issue 18) [default: the scene's].
    #[arg(long, value_delimiter = ',')]
    sizes: Vec<usize>,
    /// Engines to measure [default: both].
    #[arg(long, value_enum, value_delimiter = ',')]
    engines: Vec<EngineKind>,
    /// Thread counts to measure the fast engine (and the peers, as `mpirun -np T`) with, at
    /// N ≥ 4000 for T > 1 [default: 1].
    #[arg(long, value_delimiter = ',')]
    threads: Vec<usize>,
    /// Measure the fast engine's portable build (SSE2, what a CPU without AVX2 runs) instead
    /// of its AVX2 build; the same bits, so only the speed differs.
    #[arg(long)]
    portable: bool,
    /// Work directory for the peers' decks and logs.
    #[arg(long, default_value = "pdamp-out/bench")]
    out: PathBuf,
    /// Scene [default: the bundled paper scene].
    scene: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

/// The smallest N at which the bench measures more than one thread (below it a step is too
/// short for a second thread to pay; `dem::fast::partitions`).
pub const THREADED_FROM: usize = 4000;

/// The kinetic energy per grain a bench bed of another size than the base's is settled to, in
/// units of the base's (`prepare.settle_kinetic_energy_j / count`). A settled bed creeps (no
/// static friction, SPEC §4), and its kinetic energy levels off at a floor that grows with
/// the bed's width: at N = 16 000 it stayed at 5.3–5.4e-9 J a grain from t = 0.26 s to 0.31 s,
/// above the paper scene's 4e-9 J, which N ≤ 4000 reach (BENCHMARKS, 2026-12-22, fourth
/// session). Twice the base's is reached by every size at the 0.25-s floor, and the bench
/// measures the bed's contacts, which are the same at either energy.
pub const SIZED_SETTLE_PER_GRAIN: f64 = 2.0;

/// The base scene with `n` grains in a box widened to keep the fill height: lx = ly scaled by
/// √(n / count). A size other than the base's is settled by the fast engine to
/// [`SIZED_SETTLE_PER_GRAIN`] times the base's kinetic energy per grain: the bench's
/// preparation, not a result, and it keeps settling 16 000 grains to minutes. Every code is
/// then measured from that one bed.
pub fn sized(base: &Scene, n: usize) -> Scene {
    let mut s = base.clone();
    if n == base.particles.count {
        return s;
    }
    let ratio = n as f64 / base.particles.count.max(1) as f64;
    s.particles.count = n;
    s.enclosure.lx_m = base.enclosure.lx_m * ratio.sqrt();
    s.enclosure.ly_m = base.enclosure.ly_m * ratio.sqrt();
    s.prepare.settle_kinetic_energy_j *= ratio * SIZED_SETTLE_PER_GRAIN;
    s.run.engine = EngineKind::Fast;
    s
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

/// Best particle-steps per second over `repeats` runs of `duration` s from `start`, by the
/// scene's engine (`run.engine`) on `threads` threads.
pub fn measure(
    scene: &Scene,
    start: &crate::dem::State,
    duration: f64,
    repeats: usize,
    threads: usize,
    simd: bool,
) -> Result<f64, String> {
    let steps = (duration / scene.run.dt_s) as u64;
    let mut best: f64 = 0.0;
    for _ in 0..repeats.max(1) {
        let mut e = crate::dem::select::build(scene, prepare::start_state(scene, start))
            .map_err(|e| e.to_string())?;
        e.set_threads(threads);
        e.set_simd(simd);
        let t = Instant::now();
        for _ in 0..steps {
            e.step().map_err(|e| e.to_string())?;
        }
        let secs = t.elapsed().as_secs_f64();
        best = best.max(e.len() as f64 * steps as f64 / secs);
    }
    Ok(best)
}

pub fn main(a: Args) -> Result<i32, String> {
    let base = super::load_scene(a.scene.as_deref())?;
    let sizes = if a.sizes.is_empty() {
        vec![base.particles.count]
    } else {
        a.sizes.clone()
    };
    if let Some(n) = sizes.iter().find(|&&n| n == 0) {
        return Err(format!(
            "--sizes: {n} grains; every size must be at least 1"
        ));
    }
    let engines = if a.engines.is_empty() {
        vec![EngineKind::Reference, EngineKind::Fast]
    } else {
        a.engines.clone()
    };
    let threads = if a.threads.is_empty() {
        vec![1]
    } else {
        a.threads.clone()
    };
    if threads.contains(&0) {
        return Err("--threads: a thread count must be at least 1".into());
    }
    let kernel = if a.portable || !crate::dem::fast::simd_available() {
        "portable"
    } else {
        "AVX2"
    };
    eprintln!(
        "pdamp bench: sizes {sizes:?}, engines {:?}, threads {threads:?}, dt = {:e} s, {} s per measurement, best of {}, fast engine's {} build",
        engines.iter().map(|e| e.name()).collect::<Vec<_>>(), base.run.dt_s, a.duration, a.repeats, kernel
    );
    let mut rows = Vec::new();
    let mut beds = Vec::new();
    for &n in &sizes {
        let scene_n = sized(&base, n);
        eprintln!("pdamp bench: N = {n}: settling (cached after the first time)");
        let mut bar = crate::io::progress::Progress::new(&format!("settling N = {n}"));
        let max = scene_n.prepare.settle_max_s;
        let target = scene_n.prepare.settle_kinetic_energy_j;
        let (settled, report, _) =
            crate::study::bed::settled(&scene_n, &cache::default_dir(), |t, ke| {
                bar.update(
                    t / max,
                    &format!("t = {t:.3} s KE = {ke:.2e} J (settled below {target:.1e} J)"),
                );
                !super::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
            })?;
        bar.finish();
        beds.push(serde_json::json!({"particles": n, "box_m": scene_n.enclosure.lx_m, "settled_bed_height_m": report.bed_height_m}));
        for (name, scene) in scenes(&scene_n) {
            for &t in threads.iter().filter(|&&t| t == 1 || n >= THREADED_FROM) {
                let mut row = serde_json::json!({"scene": name, "particles": n, "box_m": scene.enclosure.lx_m, "threads": t});
                let mut best_ours: f64 = 0.0;
                for &engine in &engines {
                    if engine == EngineKind::Reference && t > 1 {
                        continue;
                    }
                    let mut s = scene.clone();
                    s.run.engine = engine;
                    let ours = measure(&s, &settled, a.duration, a.repeats, t, !a.portable)?;
                    row[format!("{}_particle_steps_per_s", engine.name())] = ours.into();
                    best_ours = best_ours.max(ours);
                }
                if a.peers {
                    let mut fastest_peer: f64 = 0.0;
                    for peer in [
                        crate::liggghts::Peer::Liggghts,
                        crate::liggghts::Peer::Lammps,
                    ] {
                        match crate::liggghts::bench::run_peer(
                            peer, &scene, &settled, a.duration, &a.out, t,
                        ) {
                            Ok(rate) => {
                                row[format!("{}_particle_steps_per_s", peer.name())] = rate.into();
                                fastest_peer = fastest_peer.max(rate);
                            }
                            Err(e) => eprintln!("pdamp bench: {} skipped: {e}", peer.name()),
                        }
                    }
                    if fastest_peer > 0.0 {
                        for &engine in &engines {
                            if let Some(r) = row
                                .get(format!("{}_particle_steps_per_s", engine.name()))
                                .and_then(|v| v.as_f64())
                            {
                                row[format!("{}_over_fastest_peer", engine.name())] =
                                    (r / fastest_peer).into();
                            }
                        }
                    }
                }
                eprintln!("  {row}");
                if !a.json {
                    println!("{}", line(&row));
                }
                rows.push(row);
            }
        }
    }
    let out = serde_json::json!({"date_utc": crate::io::utc_now(), "dt_s": base.run.dt_s, "duration_s": a.duration, "repeats": a.repeats, "fast_build": kernel, "beds": beds, "results": rows});
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("serialises")
        );
    }
    Ok(0)
}

/// One result as a line of text: million particle-steps per second per code, and the ratios.
fn line(r: &serde_json::Value) -> String {
    let mut s = format!(
        "N = {} {} ({} thread{}):",
        r["particles"],
        r["scene"].as_str().unwrap_or(""),
        r["threads"],
        if r["threads"] == 1 { "" } else { "s" }
    );
    for code in ["reference", "fast", "lammps", "liggghts"] {
        if let Some(v) = r
            .get(format!("{code}_particle_steps_per_s"))
            .and_then(|v| v.as_f64())
        {
            s += &format!(" {code} {:.2}e6", v / 1e6);
        }
    }
    for code in ["reference", "fast"] {
        if let Some(v) = r
            .get(format!("{code}_over_fastest_peer"))
            .and_then(|v| v.as_f64())
        {
            s += &format!("; {code}/fastest peer {v:.2}");
        }
    }
    s
}

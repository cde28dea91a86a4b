//! Invariant (issue 18, item 4): the fast engine passes `pdamp verify`, fed through the CSV a
//! foreign code would write: every collision case (pp and pw at 0.1, 1 and 3 m/s, at the
//! paper's δt and at 2× and 4× it), and, in the long tier, both driven cases.
//! Catches: a fast engine whose restitution or contact time drifts from the ODE by more than
//! the reference's own error at the same δt, or whose X or grain power leaves the sweep's
//! accuracy against the committed chart.
//!
//! The driven cases run 2 × 0.6 s of the paper scene (≈ 2 min on one core):
//! `cargo test --release --test fast_verify -- --ignored`.

mod support;

use pdamp::accuracy::{Variant, PAPER_DT_S};
use pdamp::dem::collide::{collide, Pair};
use pdamp::scene::{EngineKind, Scene};
use pdamp::study::verify::verify;
use std::path::Path;

fn chart_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/accuracy")
}

fn fast(scene: &Scene) -> Scene {
    support::with_engine(&Variant::VerletPredicted.apply(scene), EngineKind::Fast)
}

#[test]
fn the_fast_engine_passes_every_collision_case() {
    let scene = fast(&Scene::paper());
    for (case, pair, speed) in [
        ("pp-0.1", Pair::Pp, 0.1),
        ("pp-1", Pair::Pp, 1.0),
        ("pp-3", Pair::Pp, 3.0),
        ("pw-0.1", Pair::Pw, 0.1),
        ("pw-1", Pair::Pw, 1.0),
        ("pw-3", Pair::Pw, 3.0),
    ] {
        let mut csv =
            String::from("# the fast engine (tests/fast_verify.rs)\ndt_s,e,contact_time_s\n");
        for factor in [1.0, 2.0, 4.0] {
            let dt = PAPER_DT_S * factor;
            let c = collide(&scene, pair, speed, dt).unwrap();
            csv += &format!("{dt:e},{:e},{:e}\n", c.e, c.contact_time);
        }
        let checks = verify(case, &csv, "fast", &chart_dir()).unwrap();
        assert_eq!(checks.len(), 6);
        for c in &checks {
            assert!(
                c.pass,
                "{case}: {} at dt {:e}: error {:e} > tolerance {:e}",
                c.observable, c.dt_s, c.error, c.tolerance
            );
        }
    }
}

#[test]
#[ignore = "2 × 0.6 s of the paper scene: cargo test --release --test fast_verify -- --ignored"]
fn the_fast_engine_passes_both_driven_cases() {
    use pdamp::study::sweep::{self, Outcome, Plan, SettledBed};
    use std::sync::atomic::AtomicBool;
    let base = Scene::paper();
    let cache = pdamp::io::cache::default_dir();
    let (state, report, _) = pdamp::study::bed::settled(&base, &cache, |_, _| true).unwrap();
    let bed = SettledBed {
        state,
        report,
        from_cache: true,
    };
    for (case, f) in [("driven-14.5", 14.5), ("driven-21", 21.0)] {
        let mut s = fast(&base);
        s.primary.motion = pdamp::scene::Motion::Coupled;
        s.run.dt_s = PAPER_DT_S;
        s.run.duration_s = 0.6;
        s.run.output_interval_s = 2.5e-4;
        let dir =
            std::env::temp_dir().join(format!("pdamp-fast-verify-{}-{f}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = sweep::open(&dir, &Plan::new(&s, vec![f], 0.2, None).unwrap()).unwrap();
        let r = match sweep::run_frequency(&plan, f, &bed, &dir, &AtomicBool::new(false), None) {
            Outcome::Done(r) => *r,
            _ => panic!("{case}: the fast engine's run did not finish"),
        };
        let csv = format!(
            "dt_s,x_m,grain_power_w\n{PAPER_DT_S:e},{:e},{:e}\n",
            r.x_first_harmonic_m, r.grain_power_w
        );
        let checks = verify(case, &csv, "fast", &chart_dir()).unwrap();
        for c in &checks {
            println!(
                "{case}: {} candidate {:e} reference {:e} error {:e} tolerance {:e}",
                c.observable, c.candidate, c.reference, c.error, c.tolerance
            );
            assert!(c.pass, "{case}: {} fails", c.observable);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Over long runs the steady statistics of the two engines agree within the chaotic spread
/// (issue 18, item 3): X and grain power at 14.5 and 21 Hz over 3 s (window 1–3 s, the sweep's
/// δt), the fast engine against an ensemble of three reference runs whose starts differ by a
/// 1-nm shift of one grain; and the settled bed's height, the fast engine's settling against
/// the reference's from three fill seeds. A chaotic run is reproducible only as a distribution,
/// and the fast engine's run is one more draw from it: the bound is the 99 % prediction
/// interval of a fourth draw from the three, mean ± t(0.995, 2 dof) · s · √(1 + 1/3) =
/// ± 11.46 s (a range-based bound would fail one time in four: three draws can lie close),
/// widened by the sweep's accuracy (X 1 %, power 5 %, height 0.5 %).
/// Cost ≈ 15 core-minutes: `cargo test --release --test fast_verify -- --ignored`.
#[test]
#[ignore = "≈ 15 core-minutes: cargo test --release --test fast_verify -- --ignored"]
fn steady_statistics_agree_within_the_chaotic_spread() {
    use pdamp::study::sweep::{self, Outcome, Plan, SettledBed};
    use std::sync::atomic::AtomicBool;
    let base = Scene::paper();
    let cache = pdamp::io::cache::default_dir();
    let (state, report, _) = pdamp::study::bed::settled(&base, &cache, |_, _| true).unwrap();
    let run = |kind: EngineKind, f: f64, shift: f64| {
        let mut s = support::with_engine(&base, kind);
        s.primary.motion = pdamp::scene::Motion::Coupled;
        s.run.dt_s = 1.75e-7;
        s.run.duration_s = 3.0;
        let mut bed = SettledBed {
            state: state.clone(),
            report,
            from_cache: true,
        };
        bed.state.positions[0].x += shift;
        let dir = std::env::temp_dir().join(format!(
            "pdamp-fast-stats-{}-{f}-{}-{shift:e}",
            std::process::id(),
            kind.name()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let plan = sweep::open(&dir, &Plan::new(&s, vec![f], 1.0, None).unwrap()).unwrap();
        let r = match sweep::run_frequency(&plan, f, &bed, &dir, &AtomicBool::new(false), None) {
            Outcome::Done(r) => *r,
            _ => panic!("{kind:?} at {f} Hz did not finish"),
        };
        let _ = std::fs::remove_dir_all(&dir);
        (r.x_first_harmonic_m, r.grain_power_w)
    };
    let within = |name: &str, fast: f64, ensemble: &[f64], accuracy: f64| {
        let k = ensemble.len() as f64;
        let mid = ensemble.iter().sum::<f64>() / k;
        let s = (ensemble.iter().map(|v| (v - mid).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
        assert_eq!(ensemble.len(), 3, "the t quantile below is for three draws");
        let bound = 9.925 * s * (1.0 + 1.0 / k).sqrt() + accuracy * mid.abs();
        println!("{name}: fast {fast:e}, reference ensemble {ensemble:?}, bound ±{bound:e}");
        assert!(
            (fast - mid).abs() <= bound,
            "{name}: fast {fast:e} outside {mid:e} ± {bound:e}"
        );
    };
    for f in [14.5, 21.0] {
        let ensemble: Vec<(f64, f64)> = (0..3)
            .map(|k| run(EngineKind::Reference, f, 1e-9 * k as f64))
            .collect();
        let fast = run(EngineKind::Fast, f, 0.0);
        within(
            &format!("X {f} Hz"),
            fast.0,
            &ensemble.iter().map(|e| e.0).collect::<Vec<_>>(),
            0.01,
        );
        within(
            &format!("grain power {f} Hz"),
            fast.1,
            &ensemble.iter().map(|e| e.1).collect::<Vec<_>>(),
            0.05,
        );
    }
    let height = |kind: EngineKind, seed: u64| {
        let mut s = support::with_engine(&base, kind);
        s.prepare.seed = seed;
        pdamp::dem::prepare::settle(&s, |_, _| true)
            .unwrap()
            .1
            .bed_height_m
    };
    let ensemble: Vec<f64> = (1..=3)
        .map(|seed| height(EngineKind::Reference, seed))
        .collect();
    within(
        "settled bed height",
        height(EngineKind::Fast, 1),
        &ensemble,
        0.005,
    );
}

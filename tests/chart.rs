//! Invariant: the speed–accuracy chart has the shape the theory of each integrator predicts
//! (issue 7, "Done when"), measured by `pdamp chart --quick`:
//! - a collision's contact time converges at first order with half-step damping velocities
//!   and at second order with predicted ones (SPEC §3), e at least as fast; the ledger residual
//!   of a driven run the same; Gear's errors fall too (its formal fifth order is capped by the
//!   contact law's unbounded derivatives at the instant of contact);
//! - every variant fails (guard, blow-up or energy growth) only above the SPEC §3 bound that
//!   `pdamp info` prints, and nothing fails at or below the δt `pdamp run` allows;
//! - below that δt the undriven, undamped box keeps its energy and the settled floor carries
//!   the weight.
//!
//! The fast engine (issue 18) is charted as a fourth variant and must show the predicted
//! variant's orders; `--engine` picks an engine's variants and keeps the baseline.
//! Catches: a damping velocity taken from the wrong half step, a Gear corrector with wrong
//! coefficients (it would not converge), a stability bound that is not one, a chart whose
//! reference is the thing measured.

use pdamp::accuracy::{Status, Variant, PAPER_DT_S};
use pdamp::scene::Scene;
use pdamp::study::chart::{chart, write, Chart, ChartOptions};
use std::sync::atomic::AtomicBool;

fn quick_chart() -> Chart {
    let d = std::env::temp_dir().join(format!("pdamp-chart-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let o = ChartOptions {
        quick: true,
        out_dir: d.join("out"),
        work_dir: d.join("runs"),
        cache_dir: d.join("cache"),
        jobs: 2,
        show_progress: false,
        variants: Variant::ALL.to_vec(),
    };
    let c = chart(&Scene::paper(), &o, &AtomicBool::new(false)).unwrap();
    write(&c, &o.out_dir).unwrap();
    for f in [
        "chart.csv",
        "costs.csv",
        "instability.csv",
        "chart.md",
        "chart.svg",
    ] {
        assert!(o.out_dir.join(f).exists(), "{f} not written");
    }
    let _ = std::fs::remove_dir_all(&d);
    c
}

fn order(c: &Chart, observable: &str, v: Variant) -> f64 {
    c.orders
        .iter()
        .find(|(o, w, _)| o == observable && *w == v)
        .map(|o| o.2)
        .unwrap_or_else(|| panic!("no order measured for {observable} ({})", v.name()))
}

#[test]
fn the_quick_chart_has_the_predicted_shape() {
    let c = quick_chart();
    for pair in ["pp", "pw"] {
        for speed in ["0.1", "1", "3"] {
            let t = format!("contact time {pair} {speed} m/s");
            let e = format!("e {pair} {speed} m/s");
            let half = order(&c, &t, Variant::VerletHalfStep);
            assert!((0.85..1.35).contains(&half), "{t}: half-step order {half}");
            assert!(order(&c, &e, Variant::VerletHalfStep) > 0.85, "{e}");
            // The fast engine integrates as the reference's predicted variant does.
            for v in [Variant::VerletPredicted, Variant::FastPredicted] {
                let pred = order(&c, &t, v);
                assert!((1.8..2.3).contains(&pred), "{t}: {} order {pred}", v.name());
                assert!(order(&c, &e, v) > 1.7, "{e} ({})", v.name());
            }
            for obs in [&t, &e] {
                let g = order(&c, obs, Variant::Gear);
                assert!(g > 0.6, "{obs}: Gear's error does not fall (order {g})");
            }
        }
    }
    let ledger = "ledger residual 14.5 Hz";
    let half = order(&c, ledger, Variant::VerletHalfStep);
    assert!(
        (0.8..1.4).contains(&half),
        "{ledger}: half-step order {half}"
    );
    for v in [Variant::VerletPredicted, Variant::FastPredicted] {
        let pred = order(&c, ledger, v);
        assert!(
            (1.7..2.5).contains(&pred),
            "{ledger}: {} order {pred}",
            v.name()
        );
    }

    for v in Variant::ALL {
        let i = c.instability(v);
        let failed = i.failed_at_dt_s.unwrap_or(f64::INFINITY);
        assert!(
            failed > i.bound_dt_s,
            "{} failed at {failed:e} s, inside the SPEC §3 bound {:e} s: {}",
            v.name(),
            i.bound_dt_s,
            i.how
        );
        for p in c.points.iter().filter(|p| p.variant == v) {
            if p.dt_s <= i.allowed_dt_s {
                assert!(
                    !matches!(p.status, Status::Failed(_)),
                    "{} failed at an allowed δt: {p:?}",
                    v.name()
                );
                if p.group == "energy drift" {
                    assert!(
                        p.error < 1e-2,
                        "undriven box drifts {:e}/s at {:e} s",
                        p.error,
                        p.dt_s
                    );
                }
            }
            if p.observable == "floor force / weight" && p.dt_s == PAPER_DT_S {
                assert!(p.error < 1e-2, "floor carries {} of the weight", p.value);
            }
        }
    }
    // The costs are measured for every rung that ran, and the default variant has a choice.
    assert!(c.cost(Variant::VerletPredicted, PAPER_DT_S).is_some());
    assert!(c
        .choices
        .iter()
        .any(|k| k.variant == Variant::VerletPredicted));
}

/// `pdamp chart --engine`: each engine's variants, and always the baseline every cost and
/// regime run is measured against.
#[test]
fn a_chart_of_one_engine_keeps_the_baseline() {
    use pdamp::scene::EngineKind;
    assert_eq!(
        Variant::of_engines(&[EngineKind::Fast]),
        [Variant::VerletPredicted, Variant::FastPredicted]
    );
    assert_eq!(
        Variant::of_engines(&[EngineKind::Reference]),
        [
            Variant::VerletHalfStep,
            Variant::VerletPredicted,
            Variant::Gear
        ]
    );
    assert_eq!(
        Variant::of_engines(&[EngineKind::Reference, EngineKind::Fast]),
        Variant::ALL
    );
    for v in Variant::ALL {
        assert_eq!(
            v.apply(&Scene::paper()).run.engine,
            v.engine(),
            "{}",
            v.name()
        );
    }
}

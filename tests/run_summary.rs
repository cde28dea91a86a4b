//! Invariant: a run's summary states its second half, as SPEC §6 defines the sweep's two
//! numbers: X, half the peak-to-peak of the box's z over the steps of the second half, and P,
//! the grains' dissipation (normal and friction) over the second half divided by its length.
//! Both are checked against the run's own `series.csv`: P to round-off (the ledger's columns
//! at the first and the last sample of the second half), X from above and within the sampling
//! error (the summary sees every step, the series every tenth).
//! Catches: the second half started at another step, or seen from only its first step; X
//! from the whole run or not halved; P with friction subtracted or left out, or divided by the
//! wrong time.

mod support;

use pdamp::io::series::{Column, Table};
use pdamp::scene::Motion;
use pdamp::study::run::{run, RunOptions};
use std::sync::atomic::AtomicBool;

#[test]
fn the_summary_states_the_second_half_of_its_own_series() {
    // 60 grains, started from the lattice with their small random velocities (so that they
    // collide from the first milliseconds), in the coupled box at 40 Hz: 200 000 steps,
    // sampled every 10, so that step 100 000, where the second half starts, is a sample.
    let mut s = support::small_scene(60);
    s.primary.motion = Motion::Coupled;
    s.excitation.frequency_hz = 40.0;
    s.run.dt_s = 1.75e-7;
    s.run.duration_s = 200_000.0 * s.run.dt_s;
    s.run.output_interval_s = 10.0 * s.run.dt_s;
    let d = std::env::temp_dir().join(format!("pdamp-run-summary-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let o = RunOptions {
        out_dir: d.clone(),
        ..Default::default()
    };
    let start = pdamp::dem::prepare::start_state(&s, &pdamp::dem::prepare::fill(&s));
    let summary = run(&s, start, None, &o, &AtomicBool::new(false)).unwrap();
    assert!(summary.complete, "{:?}", summary.stopped_because);

    let table = Table::parse(&std::fs::read_to_string(d.join("series.csv")).unwrap()).unwrap();
    let col = |name: &str| table.column(&Column::Name(name.into())).unwrap();
    let (t, z) = (col("t"), col("z"));
    let dissipated: Vec<f64> = col("diss_normal")
        .iter()
        .zip(col("diss_friction"))
        .map(|(n, f)| n + f)
        .collect();
    assert_eq!(t.len(), 20_001, "a sample every 10 steps, and step 0");
    let half = 10_000; // the sample at step 100 000
    assert!((t[half] - 100_000.0 * s.run.dt_s).abs() < 0.5 * s.run.dt_s);

    // P: the ledger's grain dissipation from the second half's first step to the last.
    let (last, d0) = (t.len() - 1, dissipated[half]);
    let p = (dissipated[last] - d0) / (t[last] - t[half]);
    assert!(p > 0.0, "the grains should dissipate in this run: {p}");
    let got = summary.grain_dissipation_w;
    assert!(
        (got - p).abs() <= 1e-12 * p,
        "summary P {got} W, series {p} W"
    );
    // The second half's, not the whole run's.
    let p_whole = dissipated[last] / t[last];
    assert!(
        (got - p_whole).abs() > 1e-6 * p,
        "P is the second half's, not the run's"
    );

    // X: the summary sees every step of the second half, the series every tenth. The
    // sampled extremes are inside the seen ones, and short of them by at most the box's
    // travel near a turning point in 5 steps: ½ |z̈| (5 δt)², |z̈| ≤ (2π f)² · 2X.
    let (lo, hi) = z[half..]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &z| {
            (lo.min(z), hi.max(z))
        });
    let x_sampled = 0.5 * (hi - lo);
    let x = summary.box_amplitude_half_pp_m;
    let w = 2.0 * std::f64::consts::PI * s.excitation.frequency_hz;
    let slack = 0.5 * w * w * 2.0 * x * (5.0 * s.run.dt_s).powi(2);
    assert!(x_sampled > 0.0);
    assert!(
        x >= x_sampled && x <= x_sampled + slack,
        "summary X {x} m, sampled {x_sampled} m, slack {slack} m"
    );
    // The first half moves differently (the box starts at rest at its equilibrium).
    let (lo_all, hi_all) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &z| {
            (lo.min(z), hi.max(z))
        });
    assert!(
        (0.5 * (hi_all - lo_all) - x).abs() > 10.0 * slack,
        "the test needs a second half unlike the whole run"
    );
    let _ = std::fs::remove_dir_all(&d);
}

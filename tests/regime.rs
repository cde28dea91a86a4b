//! Invariant: the sweep's regime label (issue 6, item 3: `analysis::response` with the rule of
//! `analysis::regime`) names known systems correctly: a sine and a nonlinear period-1 orbit
//! are period-1, a period-doubled signal period-2, two incommensurate sines quasi-periodic,
//! Ueda's Duffing attractor chaotic; noise and too-short records are never called chaotic or
//! periodic but undecided.
//! Catches: a rule that calls any broadband signal chaos, a section tolerance so loose that a
//! torus reads as periodic, an MLE horizon counted in the wrong units after resampling.

mod support;

use pdamp::analysis::regime::Regime;
use pdamp::analysis::response::{analyse, impacts, RunSeries, Setting};
use std::f64::consts::PI;

/// A record of (z, ż) sampled every dt as the sweep would read it (no contacts, no
/// dissipation); ż from z's differences where `v` is None.
fn series(z: Vec<f64>, v: Option<Vec<f64>>, dt: f64) -> RunSeries {
    let t: Vec<f64> = (0..z.len()).map(|k| k as f64 * dt).collect();
    RunSeries::of_one(&t, &z, v.as_deref())
}

fn setting(f: f64) -> Setting {
    Setting {
        frequency_hz: f,
        transient_s: 0.0,
        stiffness_n_m: 1.0,
    }
}

fn regime_of(z: Vec<f64>, dt: f64, f: f64) -> (Regime, String) {
    let r = analyse(&series(z, None, dt), &setting(f)).unwrap();
    (r.regime, r.evidence)
}

#[test]
fn a_sine_is_period_1() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let (r, why) = regime_of(support::sine(30_000, dt, f, 1.0), dt, f);
    assert_eq!(r, Regime::Periodic { period: 1 }, "{why}");
}

#[test]
fn a_period_doubled_signal_is_period_2() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let z: Vec<f64> = (0..30_000)
        .map(|k| {
            let t = k as f64 * dt;
            (2.0 * PI * f * t).sin() + 0.4 * (PI * f * t + 0.3).sin()
        })
        .collect();
    let (r, why) = regime_of(z, dt, f);
    assert_eq!(r, Regime::Periodic { period: 2 }, "{why}");
}

#[test]
fn two_incommensurate_sines_are_quasi_periodic() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let (z, _) = support::quasi_periodic(40_000, dt, f);
    let (r, why) = regime_of(z, dt, f);
    assert_eq!(r, Regime::QuasiPeriodic, "{why}");
}

#[test]
fn ueda_duffing_is_chaotic_and_weakly_forced_duffing_is_period_1() {
    let f = 1.0 / (2.0 * PI);
    let dt = 2.0 * PI / 100.0;
    let (x, v) = support::duffing(100 * 600, dt, 0.05, 7.5);
    let r = analyse(&series(x, Some(v), dt), &setting(f)).unwrap();
    assert_eq!(r.regime, Regime::Chaotic, "{}", r.evidence);
    // Ueda's attractor: λ ≈ 0.1 per time unit (module doc of systems::duffing); loosely.
    let l = r.mle_per_s.unwrap();
    assert!(l > 0.03 && l < 0.3, "λ = {l} per time unit");

    let (x, v) = support::duffing(100 * 200, dt, 0.05, 0.5);
    let r = analyse(&series(x, Some(v), dt), &setting(f)).unwrap();
    assert_eq!(r.regime, Regime::Periodic { period: 1 }, "{}", r.evidence);
}

#[test]
fn noise_and_short_records_are_undecided() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let (r, why) = regime_of(support::noise(30_000, 7), dt, f);
    assert_eq!(r, Regime::Undecided, "noise: {why}");
    let (r, why) = regime_of(support::sine(250, dt, f, 1.0), dt, f);
    assert_ne!(r, Regime::Chaotic, "short sine: {why}");
}

#[test]
fn an_impact_is_a_burst_of_contact_after_a_quiet_time() {
    let c = [0.0, 0.0, 3.0, 7.0, 0.0, 1.0, 0.0, 0.0, 0.0, 6.0, 0.0, 5.0];
    // Quiet time 3: the burst at 2–5 is one impact (the gap at 4 is too short), 9 is another,
    // 11 follows too soon.
    assert_eq!(impacts(&c, 3), 2);
    assert_eq!(impacts(&c, 1), 4);
    // A record that starts in contact counts that contact.
    assert_eq!(impacts(&[4.0, 4.0, 0.0], 5), 1);
    assert_eq!(impacts(&[0.0; 9], 2), 0);
}

/// M_g = F̂/(ω² Ẑ): a mass bolted to the box is its mass; a dashpot c is −ω Im M_g = c.
#[test]
fn effective_mass_of_a_bolted_mass_and_of_a_dashpot() {
    let (f, dt, a) = (10.0, 1.0 / 1000.0, 0.01);
    let w = 2.0 * PI * f;
    let z: Vec<f64> = (0..20_000).map(|k| a * (w * k as f64 * dt).cos()).collect();
    let (m, c, weight) = (0.25, 3.0, 2.45);
    let mut s = series(z.clone(), None, dt);
    s.f_part =
        s.t.iter()
            .map(|t| m * w * w * a * (w * t).cos() + c * w * a * (w * t).sin() + weight)
            .collect();
    let r = analyse(&s, &setting(f)).unwrap();
    assert!(
        (r.grain_mass_re_kg - m).abs() < 1e-6 * m,
        "{}",
        r.grain_mass_re_kg
    );
    assert!(
        (-w * r.grain_mass_im_kg - c).abs() < 1e-6 * c,
        "{}",
        r.grain_mass_im_kg
    );
}

#[test]
fn a_run_with_columns_of_different_lengths_is_an_error_not_a_panic() {
    let dt = 1e-3;
    let z = support::sine(2000, dt, 10.0, 1.0);
    let mut s = series(z.clone(), None, dt);
    s.f_part.truncate(100);
    let e = analyse(&s, &setting(10.0)).unwrap_err().to_string();
    assert!(e.contains("differ in length"), "{e}");
    let e = analyse(
        &series(z.clone(), Some(z), dt),
        &Setting {
            transient_s: 5.0,
            ..setting(10.0)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("before the transient"), "{e}");
}

/// No verdict without enough data (issue 17, item 4): a third of a forcing period (the 0.05-s
/// sweep of the issue) and a period-2 signal over 4 periods (which read as period-1) are
/// undecided, "too short"; at the stated minimum the verdict is right.
#[test]
fn a_window_below_its_minimum_is_undecided_too_short() {
    use pdamp::analysis::regime::MIN_PERIODS_PERIODIC;
    let (f, dt) = (10.0, 1.0 / 1000.0);
    // A third of a period, sampled finely enough for the analysis.
    let fine = 1e-4;
    let (r, why) = regime_of(support::sine(334, fine, f, 1.0), fine, f);
    assert_eq!(r, Regime::Undecided, "{why}");
    assert!(why.contains("too short"), "{why}");
    let period_2 = |periods: f64| -> Vec<f64> {
        (0..(periods / (f * dt)).round() as usize)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * PI * f * t).sin() + 0.4 * (PI * f * t + 0.3).sin()
            })
            .collect()
    };
    let (r, why) = regime_of(period_2(4.0), dt, f);
    assert_eq!(r, Regime::Undecided, "4 periods: {why}");
    assert!(why.contains("too short"), "{why}");
    let (r, why) = regime_of(period_2(MIN_PERIODS_PERIODIC), dt, f);
    assert_eq!(r, Regime::Periodic { period: 2 }, "at the minimum: {why}");
    // The section alone refuses a verdict below its minimum too (`pdamp analyze poincare`).
    let t: Vec<f64> = (0..700).map(|k| k as f64 * dt).collect();
    let z = support::sine(700, dt, f, 1.0);
    let s = pdamp::analysis::poincare::section(&t, &z, None, 1.0 / f, 0.0, 0.02).unwrap();
    assert!(
        matches!(
            s.verdict,
            pdamp::analysis::poincare::SectionVerdict::Undecided { .. }
        ),
        "{:?}",
        s.verdict
    );
}

/// The study behind `analysis::regime`'s minimum windows: for each known system, the verdict
/// against the number of forcing periods in the window. Run with
/// `cargo test --release --test regime -- --ignored --nocapture smallest_windows`.
#[test]
#[ignore]
fn smallest_windows() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let per = (1.0 / (f * dt)) as usize;
    for periods in [
        2usize, 4, 6, 8, 12, 20, 40, 80, 120, 140, 145, 150, 155, 160, 200, 300, 400, 500, 520,
        540, 560, 580, 600, 800,
    ] {
        let n = periods * per;
        let sine = regime_of(support::sine(n, dt, f, 1.0), dt, f).0;
        let z: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * PI * f * t).sin() + 0.4 * (PI * f * t + 0.3).sin()
            })
            .collect();
        let p2 = regime_of(z, dt, f).0;
        let qp = regime_of(support::quasi_periodic(n, dt, f).0, dt, f).0;
        let noise = regime_of(support::noise(n, 7), dt, f).0;
        let fu = 1.0 / (2.0 * PI);
        let du = 2.0 * PI / 100.0;
        let (x, v) = support::duffing(100 * periods, du, 0.05, 7.5);
        let ueda = analyse(&series(x, Some(v), du), &setting(fu))
            .map(|r| r.regime.to_string())
            .unwrap_or_else(|e| format!("error {e}"));
        let (x, v) = support::duffing(100 * periods, du, 0.05, 0.5);
        let weak = analyse(&series(x, Some(v), du), &setting(fu))
            .map(|r| r.regime.to_string())
            .unwrap_or_else(|e| format!("error {e}"));
        println!("{periods:>4} periods: sine {sine}, period-2 {p2}, torus {qp}, noise {noise}, Ueda {ueda}, weak Duffing {weak}");
    }
}

/// An analysis.json written before `--model auto` added its fields (issue 17) still reads:
/// a DEM row serialises without them, so its checksum is the one the older pdamp wrote.
#[test]
fn an_analysis_written_before_the_model_fields_reads_back() {
    use pdamp::analysis::response::{lumped, Response};
    let mut r = lumped(10.0, 0.01, 0.3, 0.2, "");
    r.model = "dem".into();
    let body = serde_json::to_string(&r).unwrap();
    assert!(!body.contains("\"model\""), "{body}");
    let file = format!(
        "{{\"checksum\":\"{:016x}\",\"payload\":{body}}}",
        pdamp::scene::fnv1a(body.as_bytes())
    );
    let back: Response = pdamp::io::parse_checked(&file, "an analysis").unwrap();
    assert_eq!(
        (back.model.as_str(), back.model_reason.as_str()),
        ("dem", "")
    );
}

/// A modulated period-2 motion (issue 16, item 4): its main response, f/2 with its sidebands,
/// outweighs the peak at f only as a band (the carrier alone is smaller than the peak at f),
/// and makes the section be read every two periods, where the torus's two superposed loops
/// become one closed curve.
#[test]
fn a_modulated_period_2_motion_is_strobed_every_two_periods() {
    let (f, dt) = (10.0, 1.0 / 1000.0);
    // Sidebands at f/2 ± g inside the band (g < 0.05 f); the torus turns by 2g/f = 0.0954 a
    // strobe, far enough from 1/10 and 1/11 that no k ≤ 16 nearly closes it.
    let g = f * 0.0477;
    let z: Vec<f64> = (0..(400.0 / (f * dt)) as usize)
        .map(|k| {
            let t = k as f64 * dt;
            let th = 2.0 * PI * g * t;
            1.2 * (2.0 * PI * f * t).sin()
                + (1.0 + 0.5 * th.cos()) * (PI * f * t + 0.5 * th.sin()).sin()
        })
        .collect();
    let r = analyse(&series(z, None, dt), &setting(f)).unwrap();
    let at_f = r
        .peaks
        .iter()
        .find(|p| (p.frequency_hz - f).abs() < 0.05)
        .expect("a peak at f")
        .amplitude;
    assert!(
        r.peaks
            .iter()
            .filter(|p| (p.frequency_hz - f).abs() >= 0.05)
            .all(|p| p.amplitude < at_f),
        "no single peak outweighs f: {:?}",
        r.peaks
    );
    assert_eq!(r.section_every_periods, 2, "{}", r.evidence);
    assert_eq!(r.regime, Regime::QuasiPeriodic, "{}", r.evidence);
    assert!(r.evidence.contains("main response f/2"), "{}", r.evidence);
}

#[test]
fn times_off_a_uniform_grid_are_refused_not_misread() {
    // The record resamples by counting samples, so a series with one sample half an
    // interval late would be read at a wrong phase; it must be refused, naming the sample.
    let dt = 1e-3;
    let z = support::sine(4000, dt, 10.0, 1.0);
    let mut t: Vec<f64> = (0..z.len()).map(|k| k as f64 * dt).collect();
    t[1000] += 0.5 * dt;
    let e = analyse(&RunSeries::of_one(&t, &z, None), &setting(10.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not uniformly sampled") && e.contains("sample 1001"),
        "{e}"
    );
}

#[test]
fn analyze_regime_gives_the_library_s_verdict_from_a_file() {
    // `pdamp analyze regime` is the rule of this file on a column read from disk: a sine is
    // period-1 and the two-frequency torus quasi-periodic, with or without a velocity column.
    let dir = std::env::temp_dir().join(format!("pdamp-regime-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (f, dt) = (10.0, 1.0 / 1000.0);
    let (torus, _) = support::quasi_periodic(40_000, dt, f);
    let sine = support::sine(40_000, dt, f, 1.0);
    let v: Vec<f64> = (0..sine.len())
        .map(|k| 2.0 * PI * f * (2.0 * PI * f * k as f64 * dt).cos())
        .collect();
    let mut text = String::from("t,sine,v_sine,torus\n");
    for k in 0..sine.len() {
        text += &format!("{},{},{},{}\n", k as f64 * dt, sine[k], v[k], torus[k]);
    }
    let file = dir.join("series.csv");
    std::fs::write(&file, text).unwrap();
    let kind = |args: &[&str]| {
        let out = support::succeeds(
            support::pdamp()
                .args(["analyze", "regime"])
                .arg(&file)
                .args(["--freq", "10", "--json"])
                .args(args),
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        j["regime"]["kind"].as_str().unwrap().to_string()
    };
    assert_eq!(kind(&["-c", "sine"]), "periodic");
    assert_eq!(
        kind(&["-c", "sine", "--velocity-column", "v_sine"]),
        "periodic"
    );
    assert_eq!(kind(&["-c", "torus"]), "quasi-periodic");
    let out = support::pdamp()
        .args(["analyze", "regime"])
        .arg(&file)
        .args(["-c", "sine", "--freq", "10", "--transient", "41"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("transient"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

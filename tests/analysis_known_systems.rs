//! Invariant: each analysis method gives the known answer on systems whose answers are known.
//! Expected values and sources:
//! - Hénon (1.4, 0.3): maximal exponent 0.41922 per iteration (Sprott, *Chaos and
//!   Time-Series Analysis*, 2003, table A.1); embedding dimension 2 (it is a 2-D map).
//! - Logistic r = 4: exponent ln 2 exactly (conjugate to the tent map).
//! - Lorenz (10, 28, 8/3): exponent 0.9056 per time unit (Sprott 2003); embedding dimension 3
//!   for x (Kennel et al. 1992 with R_tol = 10).
//! - Sine, noisy sine, two incommensurate sines: no positive exponent (zero exponents only).
//!
//! Catches: a wrong log base or factor ½, neighbours counted in the wrong norm, a Theiler
//! window off by one, a scaling region chosen in the transient, a verdict that reads any
//! positive slope as chaos.

mod support;

use pdamp::analysis::lyapunov::{fit, kantz_curves, KantzParams, Verdict};
use pdamp::analysis::poincare::{section, SectionVerdict};
use pdamp::analysis::spectrum::{spectrum, PeakKind, Window};
use pdamp::analysis::{fnn, mutual};
use std::sync::OnceLock;

fn lorenz() -> &'static Vec<f64> {
    static L: OnceLock<Vec<f64>> = OnceLock::new();
    L.get_or_init(|| support::lorenz_x(100_000, 0.01))
}

fn lambda(x: &[f64], p: KantzParams) -> (Verdict, Option<f64>, Option<f64>) {
    let f = fit(&kantz_curves(x, &p).unwrap());
    (f.verdict, f.lambda_per_sample, f.uncertainty_per_sample)
}

#[test]
fn henon_exponent_and_dimension() {
    let x = support::henon(20_000);
    let (v, l, _) = lambda(
        &x,
        KantzParams {
            steps: 30,
            ..Default::default()
        },
    );
    assert_eq!(v, Verdict::PositiveExponent);
    let l = l.unwrap();
    assert!((l - 0.41922).abs() < 0.05 * 0.41922, "Hénon λ = {l}");
    let f = fnn::false_nearest(&x, &fnn::FnnParams::default()).unwrap();
    assert_eq!(f.dimension, Some(2), "{:?}", f.dimension_fractions);
    // TISEAN's own table at R = 2 never reaches zero for a chaotic map (SPEC §5: ≈ 0.29 at m = 3).
    assert!(
        (f.fractions[2].fraction - 0.29).abs() < 0.03,
        "R = 2, m = 3: {}",
        f.fractions[2].fraction
    );
}

#[test]
fn logistic_exponent_is_ln2() {
    let x = support::logistic(20_000);
    let (v, l, _) = lambda(
        &x,
        KantzParams {
            steps: 30,
            ..Default::default()
        },
    );
    assert_eq!(v, Verdict::PositiveExponent);
    let l = l.unwrap();
    assert!((l - 2f64.ln()).abs() < 0.05 * 2f64.ln(), "logistic λ = {l}");
}

/// The mutual-information minimum of an oscillation lies near a quarter of its period (for a
/// sine exactly there: x(t + T/4) is the cosine). For Lorenz x we measure the mean time
/// between successive maxima and require the minimum within [T/6, T/3].
#[test]
fn lorenz_mutual_information_minimum_near_quarter_period() {
    let x = lorenz();
    let maxima: Vec<usize> = (1..x.len() - 1)
        .filter(|&k| x[k] > x[k - 1] && x[k] >= x[k + 1])
        .collect();
    let period = (maxima[maxima.len() - 1] - maxima[0]) as f64 / (maxima.len() - 1) as f64;
    let mi = mutual::mutual(x, 16, 60).unwrap();
    let tau = mi.first_minimum.unwrap() as f64;
    assert!(
        tau >= period / 6.0 && tau <= period / 3.0,
        "MI minimum {tau} vs mean period {period} samples"
    );
}

#[test]
fn lorenz_dimension_is_three() {
    let x = lorenz();
    let tau = mutual::mutual(x, 16, 60).unwrap().first_minimum.unwrap();
    let f = fnn::false_nearest(
        &x[..50_000],
        &fnn::FnnParams {
            delay: tau,
            max_dim: 6,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(f.dimension, Some(3), "{:?}", f.dimension_fractions);
}

/// Lorenz with TISEAN's default ε range, τ from the MI minimum and m from the FNN dimension
/// up; S_max = 600 reaches beyond the linear range (SPEC §5: the first ~50 steps are a
/// transient). Measured: 0.97 per time unit, 7 % above the reference, because at the largest
/// ε the scaling region begins inside that transient; the reference lies within the
/// reported uncertainty.
#[test]
fn lorenz_exponent_per_time_unit() {
    let x = lorenz();
    let dt = 0.01;
    let p = KantzParams {
        min_dim: 3,
        max_dim: 5,
        delay: 17,
        steps: 600,
        reference_points: Some(8000),
        eps_count: 3,
        ..Default::default()
    };
    let (v, l, u) = lambda(x, p);
    assert_eq!(v, Verdict::PositiveExponent);
    let (l, u) = (l.unwrap() / dt, u.unwrap() / dt);
    assert!(
        (l - 0.9056).abs() < 0.10 * 0.9056,
        "Lorenz λ = {l} per time unit"
    );
    assert!(
        (l - 0.9056).abs() <= 2.0 * u,
        "reference outside λ ± 2σ: {l} ± {u}"
    );
}

#[test]
fn periodic_and_quasi_periodic_signals_report_no_positive_exponent() {
    let dt = 1e-3;
    let s = support::sine(20_000, dt, 7.3, 1.0);
    let (v, l, _) = lambda(&s, KantzParams::default());
    assert_eq!(v, Verdict::NoPositiveExponent);
    assert!(l.is_none());
    let noisy: Vec<f64> = s
        .iter()
        .zip(support::noise(20_000, 3))
        .map(|(a, b)| a + 0.05 * b)
        .collect();
    for p in [
        KantzParams::default(),
        KantzParams {
            min_dim: 2,
            max_dim: 3,
            eps_min: Some(0.05),
            eps_max: Some(0.3),
            reference_points: Some(2000),
            ..Default::default()
        },
    ] {
        let (v, l, _) = lambda(&noisy, p);
        assert!(
            v != Verdict::PositiveExponent && l.is_none(),
            "noisy sine: {v:?} {l:?}"
        );
    }
    let (q, _) = support::quasi_periodic(20_000, 0.01, 1.0);
    let (v, l, _) = lambda(
        &q,
        KantzParams {
            min_dim: 3,
            max_dim: 3,
            delay: 10,
            ..Default::default()
        },
    );
    assert!(
        v != Verdict::PositiveExponent && l.is_none(),
        "quasi-periodic: {v:?}"
    );
}

#[test]
fn poincare_sine_is_one_cluster_and_quasi_periodic_a_closed_curve() {
    let dt = 1e-3;
    let f = 7.3;
    let t: Vec<f64> = (0..20_000).map(|k| k as f64 * dt).collect();
    let z = support::sine(20_000, dt, f, 1.0);
    let v: Vec<f64> = t
        .iter()
        .map(|t| 2.0 * std::f64::consts::PI * f * (2.0 * std::f64::consts::PI * f * t).cos())
        .collect();
    let s = section(&t, &z, Some(&v), 1.0 / f, 0.0, 1e-3).unwrap();
    assert!(
        matches!(s.verdict, SectionVerdict::Periodic { period: 1, .. }),
        "{:?}",
        s.verdict
    );
    // The Hermite interpolation error is far below the tolerance.
    let err =
        s.z.iter()
            .zip(&s.t)
            .map(|(z, t)| (z - (2.0 * std::f64::consts::PI * f * t).sin()).abs())
            .fold(0.0, f64::max);
    assert!(
        err < 1e-8 && err <= s.interpolation_error.max(1e-15) * 10.0,
        "interpolation error {err:e} vs stated {:e}",
        s.interpolation_error
    );
    let (q, _) = support::quasi_periodic(200_000, 0.01, 1.0);
    let tq: Vec<f64> = (0..q.len()).map(|k| k as f64 * 0.01).collect();
    let sq = section(&tq, &q, None, 1.0, 0.0, 1e-3).unwrap();
    assert!(
        matches!(sq.verdict, SectionVerdict::ClosedCurve { .. }),
        "{:?}",
        sq.verdict
    );
    // A chaotic series gives neither a point nor a closed curve: Rössler x strobed at an
    // arbitrary period (issue 16: an open curve or a cloud, never a torus).
    let r = support::rossler_x(100_000, 0.05);
    let tr: Vec<f64> = (0..r.len()).map(|k| k as f64 * 0.05).collect();
    let sr = section(&tr, &r, None, 5.9, 0.0, 1e-3).unwrap();
    assert!(
        matches!(
            sr.verdict,
            SectionVerdict::Cloud { .. } | SectionVerdict::OpenCurve { .. }
        ),
        "{:?}",
        sr.verdict
    );
}

#[test]
fn spectrum_peaks_at_the_right_frequencies_and_amplitudes() {
    let dt = 1e-3;
    let n = 8192;
    let df = 1.0 / (n as f64 * dt);
    let f0 = 10.0;
    let (q, f2) = support::quasi_periodic(n, dt, f0);
    let x: Vec<f64> = (0..n)
        .map(|k| {
            q[k] + 0.3 * (2.0 * std::f64::consts::PI * 3.0 * f0 * k as f64 * dt).sin()
                + 0.2 * (2.0 * std::f64::consts::PI * 0.5 * f0 * k as f64 * dt).sin()
        })
        .collect();
    let s = spectrum(&x, dt, Window::Hann, Some(f0), 0.05).unwrap();
    let find = |f: f64| {
        s.peaks
            .iter()
            .find(|p| (p.frequency_hz - f).abs() < df)
            .unwrap_or_else(|| panic!("no peak at {f} Hz: {:?}", s.peaks))
    };
    for (f, a) in [(f0, 1.0), (f2, 0.6), (3.0 * f0, 0.3), (0.5 * f0, 0.2)] {
        let p = find(f);
        // Amplitude within the Hann scalloping loss (15 %) and never above the truth (+1 %).
        assert!(
            p.amplitude > 0.85 * a && p.amplitude < 1.01 * a,
            "peak at {f}: {} vs {a}",
            p.amplitude
        );
    }
    assert!(matches!(find(f0).kind, PeakKind::Fundamental));
    assert!(matches!(find(3.0 * f0).kind, PeakKind::Harmonic { k: 3 }));
    assert!(matches!(
        find(0.5 * f0).kind,
        PeakKind::Subharmonic { p: 1, q: 2 }
    ));
    assert!(
        matches!(find(f2).kind, PeakKind::Incommensurate),
        "{:?}",
        find(f2).kind
    );
}

#[test]
fn mutual_information_of_noise_and_at_zero_delay() {
    let x = support::noise(100_000, 11);
    let mi = mutual::mutual(&x, 16, 10).unwrap();
    // Independent noise: I(τ ≥ 1) is only the plug-in bias, (B−1)²/(2N) ≈ 1.1e-3 nats here.
    for (tau, &i) in mi.curve.iter().enumerate().skip(1) {
        assert!(i.abs() < 3e-3, "I({tau}) = {i}");
    }
    // I(0) is the Shannon entropy of the 16-box histogram.
    let r = pdamp::analysis::series::rescale(&x).unwrap();
    let mut h = [0usize; 16];
    for v in &r.values {
        h[((v * 16.0) as usize).min(15)] += 1;
    }
    let entropy: f64 = h
        .iter()
        .filter(|&&c| c > 0)
        .map(|&c| {
            let p = c as f64 / x.len() as f64;
            -p * p.ln()
        })
        .sum();
    assert!(
        (mi.shannon - entropy).abs() < 1e-12,
        "{} vs {entropy}",
        mi.shannon
    );
}

//! Invariant: the Poincaré section's shape is read as a person would (issue 16, item 4): the
//! section of a torus is a closed curve; the section of a strange attractor, an open arc or a
//! folded curve (Hénon's attractor, the Rössler return map, Ueda's Duffing section), never a
//! closed one; noise a cloud; a period-k orbit k points — each on a system whose section is
//! known. And the regime rule treats an open curve without a positive exponent as a conflict,
//! never as quasi-periodicity.
//! Catches: the earlier rule, which called any section of correlation dimension near 1 a
//! closed curve (the 13-Hz bed at 196.83 s: an open arc labelled a torus), and the earlier
//! periodicity test, which called a torus near locking periodic (the 8-Hz bed).

mod support;

use pdamp::analysis::lyapunov::Verdict;
use pdamp::analysis::poincare::{curve_shape, section, verdict, SectionVerdict, MIN_HOLE};
use pdamp::analysis::regime::{classify, Regime};
use std::f64::consts::PI;

fn range(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// The verdict on points (z, v) with their own ranges as the trajectory's.
fn verdict_of(z: &[f64], v: &[f64]) -> SectionVerdict {
    verdict(z, v, range(z), range(v), 0.02)
}

fn normalised(z: &[f64], v: &[f64]) -> Vec<(f64, f64)> {
    let (zr, vr) = (range(z), range(v));
    z.iter().zip(v).map(|(a, b)| (a / zr, b / vr)).collect()
}

fn henon(n: usize) -> (Vec<f64>, Vec<f64>) {
    let x = support::henon(n + 1);
    (x[..n].to_vec(), x[1..].to_vec())
}

/// The Rössler first-return map: successive maxima of x, (x_max,k, x_max,k+1).
fn rossler_return_map() -> (Vec<f64>, Vec<f64>) {
    let x = support::rossler_x(400_000, 0.02);
    let maxima: Vec<f64> = (1..x.len() - 1)
        .filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1])
        .map(|i| x[i])
        .collect();
    (maxima[..maxima.len() - 1].to_vec(), maxima[1..].to_vec())
}

fn torus() -> (Vec<f64>, Vec<f64>) {
    let (q, _) = support::quasi_periodic(200_000, 0.01, 1.0);
    let t: Vec<f64> = (0..q.len()).map(|k| k as f64 * 0.01).collect();
    let s = section(&t, &q, None, 1.0, 0.0, 1e-3).unwrap();
    (s.z, s.z_dot)
}

#[test]
fn a_torus_section_is_a_closed_curve() {
    let (z, v) = torus();
    let hole = curve_shape(&normalised(&z, &v)).hole;
    assert!(hole >= MIN_HOLE, "hole {hole}");
    assert!(
        matches!(verdict_of(&z, &v), SectionVerdict::ClosedCurve { .. }),
        "{:?}",
        verdict_of(&z, &v)
    );
    // A torus seen with a little noise (the bed's fluctuations) still closes.
    let noise = support::noise(z.len(), 3);
    let zn: Vec<f64> = z.iter().zip(&noise).map(|(a, e)| a + 0.01 * e).collect();
    assert!(
        matches!(verdict_of(&zn, &v), SectionVerdict::ClosedCurve { .. }),
        "{:?}",
        verdict_of(&zn, &v)
    );
}

/// A torus near 2:15 locking: the points return within 0.5 % of the range after 15 turns,
/// and drift along the loop, which they fill over the window. Caught: the earlier periodicity
/// test compared each point with the one k before it only and called this period-15 (the
/// 8-Hz bed at 196.83 s). The locked orbit itself, exact or with noise, stays period-15.
#[test]
fn a_torus_near_locking_is_not_periodic() {
    let turn = |rho: f64, n: usize| -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|k| (2.0 * PI * rho * k as f64).sin_cos())
            .map(|(s, c)| (c, s))
            .unzip()
    };
    let (z, v) = turn(2.0 / 15.0 + 1e-4, 1500);
    let step15 = (15..z.len())
        .map(|i| (z[i] - z[i - 15]).abs() / range(&z))
        .fold(0.0, f64::max);
    assert!(step15 < 0.01, "returns within {step15} after 15 turns");
    assert!(
        matches!(verdict_of(&z, &v), SectionVerdict::ClosedCurve { .. }),
        "{:?}",
        verdict_of(&z, &v)
    );
    let (z, v) = turn(2.0 / 15.0, 1500);
    assert!(
        matches!(
            verdict_of(&z, &v),
            SectionVerdict::Periodic { period: 15, .. }
        ),
        "{:?}",
        verdict_of(&z, &v)
    );
    let noise = support::noise(z.len(), 5);
    let zn: Vec<f64> = z.iter().zip(&noise).map(|(a, e)| a + 0.003 * e).collect();
    assert!(
        matches!(
            verdict_of(&zn, &v),
            SectionVerdict::Periodic { period: 15, .. }
        ),
        "{:?}",
        verdict_of(&zn, &v)
    );
}

#[test]
fn strange_attractor_sections_are_open_curves() {
    for (name, (z, v)) in [
        ("Hénon", henon(2000)),
        ("Rössler return map", rossler_return_map()),
    ] {
        let shape = curve_shape(&normalised(&z, &v));
        let got = verdict_of(&z, &v);
        assert!(
            matches!(got, SectionVerdict::OpenCurve { .. }),
            "{name}: {got:?} ({shape:?}, {} points)",
            z.len()
        );
        assert!(shape.hole < MIN_HOLE / 2.0, "{name}: {shape:?}");
    }
    // Ueda's chaotic Duffing attractor strobed once per forcing period: not a closed curve.
    let du = 2.0 * PI / 100.0;
    let (x, xv) = support::duffing(100 * 1500, du, 0.05, 7.5);
    let t: Vec<f64> = (0..x.len()).map(|k| k as f64 * du).collect();
    let s = section(&t, &x, Some(&xv), 2.0 * PI, 0.0, 0.02).unwrap();
    assert!(
        matches!(
            s.verdict,
            SectionVerdict::OpenCurve { .. } | SectionVerdict::Cloud { .. }
        ),
        "Ueda: {:?}",
        s.verdict
    );
}

#[test]
fn noise_is_a_cloud_and_a_period_3_orbit_three_points() {
    let z = support::noise(2000, 1);
    let v = support::noise(2000, 2);
    assert!(
        matches!(verdict_of(&z, &v), SectionVerdict::Cloud { .. }),
        "{:?}",
        verdict_of(&z, &v)
    );
    let z: Vec<f64> = (0..300).map(|k| [0.0, 1.0, 0.4][k % 3]).collect();
    let v: Vec<f64> = (0..300).map(|k| [0.2, -1.0, 0.7][k % 3]).collect();
    assert!(
        matches!(
            verdict_of(&z, &v),
            SectionVerdict::Periodic { period: 3, .. }
        ),
        "{:?}",
        verdict_of(&z, &v)
    );
}

#[test]
fn an_open_curve_without_a_positive_exponent_is_a_conflict_not_a_torus() {
    let open = SectionVerdict::OpenCurve {
        dimension: 1.15,
        hole: 0.0,
        scattered: 4,
    };
    let (r, why) = classify(&open, &[], Verdict::NoLinearScalingRegion, 2500.0);
    assert_eq!(r, Regime::Undecided, "{why}");
    assert!(why.contains("open curve"), "{why}");
    let (r, _) = classify(&open, &[], Verdict::PositiveExponent, 2500.0);
    assert_eq!(r, Regime::Chaotic);
    let closed = SectionVerdict::ClosedCurve { dimension: 1.0 };
    let (r, _) = classify(&closed, &[], Verdict::NoLinearScalingRegion, 2500.0);
    assert_eq!(r, Regime::QuasiPeriodic);
}

/// The measurements behind `poincare::CLOSING_GAP`. Run with
/// `cargo test --release --test section_shape -- --ignored --nocapture gaps`.
#[test]
#[ignore]
fn gaps() {
    let (z, v) = torus();
    println!("torus {:?}", curve_shape(&normalised(&z, &v)));
    println!(
        "torus, 300 points: {:?}",
        curve_shape(&normalised(&z[..300], &v[..300]))
    );
    for n in [100, 200, 500, 1000, 2000, 4000] {
        let (z, v) = henon(n);
        println!("Hénon {n}: {:?}", curve_shape(&normalised(&z, &v)));
    }
    let (z, v) = rossler_return_map();
    println!(
        "Rössler return map ({} points): {:?}",
        z.len(),
        curve_shape(&normalised(&z, &v))
    );
    for seed in 1..6 {
        let (zt, vt) = torus();
        let noise = support::noise(zt.len(), seed);
        let zn: Vec<f64> = zt.iter().zip(&noise).map(|(a, e)| a + 0.03 * e).collect();
        println!(
            "noisy torus seed {seed}: {:?}",
            curve_shape(&normalised(&zn, &vt))
        );
    }
}

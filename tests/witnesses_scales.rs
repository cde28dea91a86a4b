//! Invariant: the two witnesses read over scales (issue 35, item 3) answer right on systems
//! whose answer is known, with the noise the DEM's records carry:
//! - the correlation dimension's local slope (analysis::correlation) reads Hénon's ≈ 1.2, a
//!   closed curve (the section of a torus) as 1 — with 1 % noise still 1 above the noise's
//!   scale while below it the slope climbs towards the embedding dimension — and white noise
//!   in three dimensions far above 1;
//! - the prediction error against the horizon (analysis::predictability) grows for chaos
//!   (logistic, Hénon, with and without noise) and stays flat for a torus and for noise, the
//!   torus low and the noise near 1.
//! Catches: a slope taken against the wrong scale (log base or bin edge: Hénon then reads
//! off by a factor), a plateau sought below the noise (a noisy curve then reads 3), a
//! predictor whose error does not depend on the horizon.

use pdamp::analysis::correlation::{local_slopes, plateau};
use pdamp::analysis::predictability::{error_curve, growth};
use pdamp::systems;

const N: usize = 3000;

/// `x` plus Gaussian noise of `level` × its standard deviation.
fn noisy(x: &[f64], level: f64, seed: u64) -> Vec<f64> {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    let e = systems::noise(x.len(), seed);
    x.iter().zip(e).map(|(a, b)| a + level * sd * b).collect()
}

/// The section of a torus: a rotation by the golden mean, seen through a cosine.
fn circle(n: usize) -> Vec<f64> {
    let w = (5f64.sqrt() - 1.0) / 2.0;
    (0..n)
        .map(|k| (2.0 * std::f64::consts::PI * w * k as f64).cos())
        .collect()
}

fn dimension(x: &[f64], m: usize) -> (f64, (f64, f64), Vec<(f64, f64)>) {
    let s = local_slopes(x, m, 1, 0, 10).unwrap();
    let p = plateau(&s).unwrap_or_else(|| panic!("no plateau: {s:?}"));
    let curve =
        s.r.iter()
            .zip(&s.slope)
            .map(|(r, v)| (r / s.range, *v))
            .collect();
    (p.dimension, p.scales, curve)
}

#[test]
fn the_local_slope_reads_known_dimensions() {
    let (henon, _, _) = dimension(&systems::henon(N), 2);
    assert!((henon - 1.22).abs() < 0.12, "Hénon: {henon}");
    let (curve, _, _) = dimension(&circle(N), 3);
    assert!((curve - 1.0).abs() < 0.1, "a closed curve: {curve}");
    let (noise, _, _) = dimension(&systems::noise(N, 3), 3);
    assert!(noise > 2.0, "white noise in m = 3: {noise}");
}

#[test]
fn a_curve_thickened_by_noise_reads_one_above_the_noise_scale() {
    let (d, scales, slopes) = dimension(&noisy(&circle(N), 0.01, 5), 3);
    assert!(
        (d - 1.0).abs() < 0.15,
        "a closed curve with 1 % noise: {d} at {scales:?}"
    );
    // Below the noise's scale (1 % of the spread ≈ 0.35 % of the range) the slope climbs.
    let below = slopes
        .iter()
        .filter(|(r, v)| *r < 0.004 && v.is_finite())
        .map(|p| p.1)
        .fold(0.0, f64::max);
    assert!(
        below > 1.8,
        "below the noise the slope should rise towards 3: {slopes:?}"
    );
    // The failure mode the module states: with 5 % noise the top window is no longer flat.
    let s = local_slopes(&noisy(&circle(N), 0.05, 5), 3, 1, 0, 10).unwrap();
    let p = plateau(&s).unwrap();
    assert!(p.spread > 0.15, "5 % noise left a flat plateau: {p:?}");
}

#[test]
fn the_prediction_error_grows_for_chaos_and_stays_flat_otherwise() {
    for (name, x) in [
        ("logistic", systems::logistic(N)),
        ("Hénon", systems::henon(N)),
        ("Hénon + 2 %", noisy(&systems::henon(N), 0.02, 7)),
    ] {
        let e = error_curve(&x, 2, 1, 5, 8).unwrap();
        let g = growth(&e).unwrap_or_else(|| panic!("{name}: no growth read from {e:?}"));
        assert!(
            g > 0.25 && e[0] < 0.2,
            "{name}: growth {g} per step, e = {e:?}"
        );
    }
    let torus = noisy(&circle(N), 0.01, 11);
    let e = error_curve(&torus, 3, 1, 5, 8).unwrap();
    let g = growth(&e).unwrap();
    assert!(
        g.abs() < 0.1 && e[7] < 0.2,
        "a torus: growth {g}, e = {e:?}"
    );
    let e = error_curve(&systems::noise(N, 13), 3, 1, 5, 8).unwrap();
    assert!(
        growth(&e).is_none() && e.iter().all(|&v| v > 0.8),
        "noise: e = {e:?}"
    );
}

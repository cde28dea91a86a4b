//! Invariant: the two witnesses read over scales (issue 35, item 3) answer right on systems
//! whose answer is known, with the noise the DEM's records carry:
//! - the correlation dimension's local slope (analysis::correlation) reads Hénon's ≈ 1.2, a
//!   closed curve (the section of a torus) as 1 — with 1 % noise still 1 above the noise's
//!   scale while below it the slope climbs towards the embedding dimension — and white noise
//!   in three dimensions far above 1;
//! - the prediction error against the horizon (analysis::predictability) grows for chaos
//!   (logistic, Hénon, with and without noise) and stays flat for a torus and for noise, the
//!   torus low and the noise near 1.
//! - the return map along a thin arc (analysis::return_map) gives the logistic map's ln 2 on a
//!   curved arc, along the data and iterated alone, still clearly positive with 1 % noise,
//!   and ln ½ for a contracting map spread along its arc by dynamical noise; a closed curve
//!   and a cloud are refused as not thin arcs.
//!
//! Catches: a slope taken against the wrong scale (log base or bin edge: Hénon then reads
//! off by a factor), a plateau sought below the noise (a noisy curve then reads 3), a
//! predictor whose error does not depend on the horizon, an arc coordinate that is not monotone
//! along the arc (the map's slope then reads wrong), an iterate stuck at an arc's end.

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

/// The logistic map's points laid on a curved arc (x, ½ sin πx), with observation noise of
/// `level` of the range on both coordinates.
fn logistic_arc(n: usize, level: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let x = systems::logistic(n);
    let (e1, e2) = (systems::noise(n, seed), systems::noise(n, seed + 1));
    let z = x.iter().zip(&e1).map(|(x, e)| x + level * e).collect();
    let v = x
        .iter()
        .zip(&e2)
        .map(|(x, e)| 0.5 * (std::f64::consts::PI * x).sin() + level * e)
        .collect();
    (z, v)
}

#[test]
fn the_return_map_along_an_arc_has_the_maps_exponent() {
    use pdamp::analysis::return_map::return_map;
    let ln2 = 2f64.ln();
    let (z, v) = logistic_arc(N, 0.0, 1);
    let r = return_map(&z, &v).unwrap();
    assert!(
        (r.exponent_data - ln2).abs() < 0.1,
        "logistic on an arc: {r:?}"
    );
    assert!(
        r.exponent_iterated > 0.4 && r.iterated_steps > 1000,
        "{r:?}"
    );
    let (z, v) = logistic_arc(N, 0.01, 3);
    let r = return_map(&z, &v).unwrap();
    assert!(
        r.exponent_data > 0.3 && r.exponent_data < ln2 + 0.1,
        "with 1 % noise: {r:?}"
    );

    // A contracting map kicked by dynamical noise: its points spread along the arc by the
    // noise alone, and its exponent is ln ½ along the data and iterated.
    let e = systems::noise(N, 5);
    let mut x = vec![0.5];
    for k in 1..N {
        x.push(0.5 * x[k - 1] + 0.25 + 0.02 * e[k]);
    }
    let v: Vec<f64> = x
        .iter()
        .map(|x| 0.5 * (std::f64::consts::PI * x).sin())
        .collect();
    let r = return_map(&x, &v).unwrap();
    assert!((r.exponent_data + ln2).abs() < 0.2, "contracting: {r:?}");
    assert!(r.exponent_iterated < -0.3, "contracting, iterated: {r:?}");
}

#[test]
fn a_cloud_or_a_closed_curve_is_not_a_thin_arc() {
    use pdamp::analysis::return_map::return_map;
    let c = circle(N);
    let s: Vec<f64> = (0..N)
        .map(|k| (2.0 * std::f64::consts::PI * (5f64.sqrt() - 1.0) / 2.0 * k as f64).sin())
        .collect();
    use pdamp::analysis::return_map::ReturnMapError;
    for (z, v) in [(c, s), (systems::noise(N, 1), systems::noise(N, 2))] {
        let err = return_map(&z, &v).unwrap_err();
        assert!(
            matches!(err, ReturnMapError::NotThinArc { relative_width } if relative_width > 0.05),
            "{err}"
        );
        assert!(err.to_string().contains("not a thin arc"), "{err}");
    }
}

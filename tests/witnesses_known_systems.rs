//! Invariant: the time-series witnesses that need no simulator (issue 35, item 3) answer right
//! on systems whose answer is known, with the noise the DEM's records carry:
//! - the 0-1 test (analysis::zero_one) gives K > 0.9 for chaos (logistic, Hénon with 0–5 %
//!   noise, Lorenz sampled at 0.1, Ueda's attractor once a forcing period with 2 % noise) and
//!   K < 0.2 for regular motion (a periodic orbit and a torus, with up to 5 % and 2 % noise);
//!   its failure mode is pinned: noise alone (white, AR(1)) gives K ≈ 1, and K of a periodic
//!   orbit rises with the noise;
//! - the surrogate test (analysis::surrogate) shows determinism for every deterministic
//!   series above, noisy ones included, and does not for linear noise, for a monotone (cubic)
//!   transform of it (the case IAAFT gets wrong; at most 3 rejections in 10 seeds at 5 %), or
//!   for white noise.
//!
//! Catches: a 0-1 test that lost its V_osc correction or its median (regular motion then
//! reads chaotic), surrogates that do not keep the spectrum or the marginal (linear noise
//! then reads deterministic), a predictor that looks at the future it predicts.

use pdamp::analysis::surrogate::{surrogate_test, SurrogateTest};
use pdamp::analysis::zero_one::zero_one_k;
use pdamp::systems;

const N: usize = 2000;

/// AR(1) noise x_{k+1} = 0.8 x_k + e_k.
fn ar1(n: usize, seed: u64) -> Vec<f64> {
    let e = systems::noise(n + 100, seed);
    let mut x = 0.0;
    let mut out = Vec::with_capacity(n);
    for (k, v) in e.iter().enumerate() {
        x = 0.8 * x + v;
        if k >= 100 {
            out.push(x);
        }
    }
    out
}

/// `x` plus Gaussian noise of `level` × its standard deviation.
fn noisy(x: &[f64], level: f64, seed: u64) -> Vec<f64> {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
    let e = systems::noise(x.len(), seed);
    x.iter().zip(e).map(|(a, b)| a + level * sd * b).collect()
}

fn chaotic() -> Vec<(&'static str, Vec<f64>)> {
    let (ueda, _) = systems::duffing(N, 2.0 * std::f64::consts::PI, 0.05, 7.5);
    vec![
        ("logistic", systems::logistic(N)),
        ("Hénon", systems::henon(N)),
        ("Hénon + 5 %", noisy(&systems::henon(N), 0.05, 9)),
        ("Lorenz x every 0.1", systems::lorenz_x(N, 0.1)),
        ("Ueda once a period + 2 %", noisy(&ueda, 0.02, 4)),
    ]
}

fn regular() -> Vec<(&'static str, Vec<f64>)> {
    // The forced Duffing oscillator's period-1 orbit, sampled every 2.3 (not a multiple of
    // its period 2π), and a torus of two incommensurate sines.
    let (p1, _) = systems::duffing(N, 2.3, 0.05, 0.5);
    let (torus, _) = systems::quasi_periodic(N, 0.37, 1.0);
    vec![
        ("period-1", p1.clone()),
        ("period-1 + 5 %", noisy(&p1, 0.05, 5)),
        ("torus", torus.clone()),
        ("torus + 2 %", noisy(&torus, 0.02, 6)),
    ]
}

#[test]
fn the_zero_one_test_tells_chaos_from_regular_motion() {
    for (name, x) in chaotic() {
        let k = zero_one_k(&x, 100, 1).unwrap();
        assert!(k > 0.9, "{name}: K = {k:.3}, chaos expected");
    }
    for (name, x) in regular() {
        let k = zero_one_k(&x, 100, 1).unwrap();
        assert!(k < 0.2, "{name}: K = {k:.3}, regular expected");
    }
}

#[test]
fn the_zero_one_test_reads_noise_as_not_regular() {
    // The failure mode the module's doc states: K near 1 is "not regular", not "chaos".
    for (name, x) in [("white", systems::noise(N, 8)), ("AR(1)", ar1(N, 2))] {
        let k = zero_one_k(&x, 100, 1).unwrap();
        assert!(k > 0.9, "{name}: K = {k:.3}");
    }
    let (p1, _) = systems::duffing(N, 2.3, 0.05, 0.5);
    let ks: Vec<f64> = [0.0, 0.05, 0.2, 0.5]
        .iter()
        .map(|&l| zero_one_k(&noisy(&p1, l, 5), 100, 1).unwrap())
        .collect();
    assert!(
        ks.windows(2).all(|w| w[1] > w[0]) && ks[3] > 0.5,
        "K of a noisy periodic orbit against the noise (0, 5, 20, 50 %): {ks:?}"
    );
}

#[test]
fn surrogates_show_determinism_in_every_deterministic_series() {
    for (name, x) in chaotic().into_iter().chain(regular()) {
        let r = surrogate_test(&x, &SurrogateTest::default()).unwrap();
        assert!(
            r.deterministic,
            "{name}: prediction error {:.3}, surrogates from {:.3}",
            r.data_error,
            r.surrogate_errors
                .iter()
                .cloned()
                .fold(f64::INFINITY, f64::min)
        );
    }
}

#[test]
fn surrogates_do_not_call_linear_noise_or_its_monotone_transforms_deterministic() {
    for (name, x) in [
        ("white", systems::noise(N, 8)),
        ("AR(1)", ar1(N, 2)),
        ("AR(1) cubed", ar1(N, 2).iter().map(|v| v.powi(3)).collect()),
        (
            "exp of AR(1)",
            ar1(N, 3).iter().map(|v| (0.5 * v).exp()).collect(),
        ),
    ] {
        let r = surrogate_test(&x, &SurrogateTest::default()).unwrap();
        assert!(!r.deterministic, "{name}: {r:?}");
    }
    // The test's size: a 5 % test rejects a true null about once in 20.
    let rejected = (0..10u64)
        .filter(|&s| {
            let x: Vec<f64> = ar1(N, 100 + s).iter().map(|v| v.powi(3)).collect();
            let t = SurrogateTest {
                seed: 1 + s,
                ..SurrogateTest::default()
            };
            surrogate_test(&x, &t).unwrap().deterministic
        })
        .count();
    assert!(
        rejected <= 3,
        "cubed AR(1): rejected in {rejected} of 10 seeds"
    );
}

/// The 0-1 test's refusals sit where its doc says (killed mutants, reference/MUTANTS.md): 100
/// points are read and 99 refused; a section constant to 1e-9 of its value (a period-1 orbit
/// sampled once a period, 5.5 Hz's 7e-12) is refused as degenerate, while fluctuations of
/// 5e-8 of the value are read as a series, whatever the value's scale.
#[test]
fn the_zero_one_test_refuses_short_and_constant_series_at_its_stated_bounds() {
    use pdamp::analysis::AnalysisError;
    let x = systems::logistic(100);
    assert!(zero_one_k(&x, 10, 1).is_ok());
    assert!(matches!(
        zero_one_k(&x[..99], 10, 1),
        Err(AnalysisError::TooShort {
            needed: 100,
            got: 99,
            ..
        })
    ));
    for value in [0.02f64, 20.0, -3.0] {
        let e = systems::noise(500, 4);
        let flat: Vec<f64> = e.iter().map(|e| value + 1e-12 * value.abs() * e).collect();
        assert!(
            matches!(zero_one_k(&flat, 10, 1), Err(AnalysisError::Degenerate(_))),
            "a series constant to 1e-12 of {value}"
        );
        let faint: Vec<f64> = e.iter().map(|e| value + 5e-8 * value.abs() * e).collect();
        assert!(
            zero_one_k(&faint, 10, 1).is_ok(),
            "fluctuations of 5e-8 of {value}"
        );
    }
    assert!(matches!(zero_one_k(&x, 0, 1), Err(AnalysisError::Input(_))));
}

/// K is the median of K_c over c drawn uniformly from (π/5, 4π/5), as the module's doc says:
/// the draw stays in that band and covers it, and K is that median to the bit.
#[test]
fn k_is_the_median_of_k_c_over_the_stated_band_of_c() {
    use pdamp::analysis::zero_one::{frequencies, k_c};
    use std::f64::consts::PI;
    let cs = frequencies(400, 7);
    assert!(
        cs.iter().all(|&c| c > 0.2 * PI && c < 0.8 * PI),
        "c outside (π/5, 4π/5)"
    );
    let (lo, hi) = cs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &c| (l.min(c), h.max(c)));
    assert!(
        lo < 0.21 * PI && hi > 0.79 * PI,
        "the draw does not cover the band: {lo} to {hi}"
    );
    let mid = cs.iter().filter(|&&c| c < 0.5 * PI).count();
    assert!(
        (170..230).contains(&mid),
        "{mid} of 400 below π/2: not uniform"
    );
    let x = systems::henon(500);
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut ks: Vec<f64> = frequencies(11, 3)
        .iter()
        .map(|&c| k_c(&x, mean, c))
        .collect();
    ks.sort_by(f64::total_cmp);
    assert_eq!(zero_one_k(&x, 11, 3).unwrap(), ks[5]);
    // K_c is the correlation coefficient of D_c(n) with n, computed here independently.
    let d = pdamp::analysis::zero_one::displacement(&x, mean, 1.3);
    let n = d.len() as f64;
    let (mx, md) = ((n + 1.0) / 2.0, d.iter().sum::<f64>() / n);
    let sxy: f64 = d
        .iter()
        .enumerate()
        .map(|(i, v)| (i as f64 + 1.0 - mx) * (v - md))
        .sum();
    let sxx: f64 = (1..=d.len()).map(|i| (i as f64 - mx).powi(2)).sum();
    let syy: f64 = d.iter().map(|v| (v - md).powi(2)).sum();
    let pearson = sxy / (sxx * syy).sqrt();
    assert!(
        (k_c(&x, mean, 1.3) - pearson).abs() < 1e-12,
        "{} vs {pearson}",
        k_c(&x, mean, 1.3)
    );
    assert!(
        ks.iter().all(|k| (-1.0..=1.0).contains(k)),
        "K_c outside [−1, 1]: {ks:?}"
    );
}

/// The translation variables carry the series' variance as the 0-1 test's theory says: for
/// white noise of variance σ², D_c(n) = n σ² (p and q each half of it), at every c of the band;
/// for a sine at a frequency away from c, D_c stays bounded. Catches a p or q that lost its
/// term (K's classification survives with one of the two, its value does not).
#[test]
fn the_mean_square_displacement_of_white_noise_grows_as_its_variance() {
    use pdamp::analysis::zero_one::{displacement, frequencies};
    let x = systems::noise(20_000, 21);
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
    for c in frequencies(5, 9) {
        let d = displacement(&x, mean, c);
        // At n ≪ N the estimate averages many independent stretches (n = 50: about 7 %).
        for n in [10usize, 50] {
            let per_step = d[n - 1] / n as f64 / var;
            assert!(
                (per_step - 1.0).abs() < 0.2,
                "c = {c}: D_c({n}) / (n σ²) = {per_step}"
            );
        }
    }
    let sine: Vec<f64> = (0..20_000).map(|j| (0.3 * j as f64).sin()).collect();
    let d = displacement(&sine, 0.0, 1.7);
    assert!(
        d.iter().all(|&v| v < 10.0),
        "a sine's D_c grew: {}",
        d[d.len() - 1]
    );
}

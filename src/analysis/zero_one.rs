//! The 0-1 test for chaos (Gottwald & Melbourne, SIAM J. Appl. Dyn. Syst. 8, 129 (2009), "On
//! the implementation of the 0-1 test for chaos"), correlation form, median over c (issue 35,
//! item 3).
//!
//! For a frequency c, the translation variables p_c(n) = Σ_{j≤n} φ_j cos jc and
//! q_c(n) = Σ_{j≤n} φ_j sin jc; their mean square displacement M_c(n), less its oscillating
//! part V_osc = (Eφ)² (1 − cos nc)/(1 − cos c), is D_c(n); K_c is the correlation of D_c(n)
//! with n over n ≤ N/10. Here φ's mean is taken out before p and q are summed, which makes
//! Eφ = 0 and V_osc = 0: the same D_c in expectation, without the cancellation of two large
//! terms when the mean is large against the fluctuations. K = median of K_c over `cs` values of c drawn uniformly from
//! (π/5, 4π/5) (avoiding resonances at the ends). K ≈ 1: chaos (p, q diffuse); K ≈ 0: regular
//! (p, q bounded).
//!
//! Failure modes, measured (`tests/witnesses_known_systems.rs`):
//! - noise alone makes p, q diffuse: white noise gives K ≈ 1, and a periodic orbit with noise
//!   drifts towards 1 as the noise grows — K near 1 says "not regular", not "chaos";
//! - an oversampled continuous signal looks regular at every c (φ_j ≈ φ_{j+1}): sample it
//!   once a forcing period (a stroboscopic section) or at about its decorrelation time;
//! - c resonant with a frequency of the signal inflates single K_c; the median over c damps it.

use super::AnalysisError;

/// K of the 0-1 test: the median of K_c over `cs` values of c from a generator seeded with
/// `seed` (deterministic).
pub fn zero_one_k(phi: &[f64], cs: usize, seed: u64) -> Result<f64, AnalysisError> {
    let n = phi.len();
    if n < 100 {
        return Err(AnalysisError::TooShort {
            needed: 100,
            got: n,
            what: "the 0-1 test".into(),
        });
    }
    if let Some(v) = phi.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::Input(format!("a value is {v}")));
    }
    if cs == 0 {
        return Err(AnalysisError::Input("the 0-1 test: at least one c".into()));
    }
    let mean = phi.iter().sum::<f64>() / n as f64;
    if super::is_constant(phi) {
        // A stroboscopic sample of a period-1 orbit: constant to round-off, whose digits
        // the test would read as noise.
        return Err(AnalysisError::Degenerate(
            "the 0-1 test: the series is constant to 1e-9 (a period-1 orbit sampled once a \
             period is regular; no test needed)"
                .into(),
        ));
    }
    let ks: Vec<f64> = frequencies(cs, seed)
        .into_iter()
        .map(|c| k_c(phi, mean, c))
        .collect();
    Ok(median(ks))
}

/// The `count` values of c the test takes its median over: uniform in (π/5, 4π/5), away from
/// the resonances at 0 and π, drawn by SplitMix64 from `seed`.
pub fn frequencies(count: usize, seed: u64) -> Vec<f64> {
    let mut rng = crate::dem::rng::SplitMix64::new(seed);
    (0..count)
        .map(|_| std::f64::consts::PI * (0.2 + 0.6 * rng.uniform()))
        .collect()
}

/// The median of K_c (the upper one of an even count).
fn median(mut ks: Vec<f64>) -> f64 {
    ks.sort_by(f64::total_cmp);
    ks[ks.len() / 2]
}

/// K_c at one c: the correlation of D_c(n) with n over n ≤ N/10 ([`displacement`]).
/// `phi` is checked by [`zero_one_k`].
pub fn k_c(phi: &[f64], mean: f64, c: f64) -> f64 {
    let d = displacement(phi, mean, c);
    let xs: Vec<f64> = (1..=d.len()).map(|v| v as f64).collect();
    correlation(&xs, &d)
}

/// D_c(n) for n = 1..=N/10: the mean square displacement of the translation variables
/// p_c, q_c (module doc), φ's mean `mean` taken out first, each averaged over the N − N/10
/// starts. For white noise of variance σ², D_c(n) = n σ² in expectation (p and q each carry
/// half); for a regular series it stays bounded.
pub fn displacement(phi: &[f64], mean: f64, c: f64) -> Vec<f64> {
    let n = phi.len();
    let ncut = n / 10;
    let (mut p, mut q) = (vec![0.0; n], vec![0.0; n]);
    let (mut sp, mut sq) = (0.0, 0.0);
    for j in 0..n {
        let a = (j + 1) as f64 * c;
        // The mean taken out first: its bounded oscillation in p and q is what V_osc
        // removes on average, and a large mean against small fluctuations (a section
        // point of a periodic orbit with the grains' noise) would leave the difference
        // to round-off.
        sp += (phi[j] - mean) * a.cos();
        sq += (phi[j] - mean) * a.sin();
        p[j] = sp;
        q[j] = sq;
    }
    (1..=ncut)
        .map(|lag| {
            (0..n - ncut)
                .map(|j| (p[j + lag] - p[j]).powi(2) + (q[j + lag] - q[j]).powi(2))
                .sum::<f64>()
                / (n - ncut) as f64
        })
        .collect()
}

fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    if sxx <= 0.0 || syy <= 0.0 {
        return 0.0;
    }
    sxy / (sxx * syy).sqrt()
}

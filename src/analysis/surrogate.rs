//! A surrogate test of determinism that tolerates noise and monotone distortions (issue 35,
//! item 3), for a record without a simulator behind it.
//!
//! Null hypothesis: the series is a static monotone transform of a linear Gaussian process.
//! The series is first rank-Gaussianised (each value replaced by the Gaussian quantile of its
//! rank), which undoes any monotone transform; the surrogates are that Gaussian series with its
//! Fourier phases randomised (same power spectrum, so the same linear correlations). The
//! statistic is the error of a local-constant nonlinear predictor in delay space (TISEAN's
//! `zeroth`, k nearest neighbours), normalised by the series' spread. The null is rejected,
//! and determinism shown, when the data predict better than every one of `n` surrogates
//! (one-sided, p = 1/(n+1): 19 surrogates give 5 %).
//!
//! Why not IAAFT: iterating amplitude adjustment and spectrum matching (Schreiber & Schmitz,
//! PRL 77, 635 (1996)) stops with a residual spectral mismatch, and for a strongly nonlinear
//! monotone transform of linear noise that mismatch can be enough to reject a true null (the
//! issue reports it; IAAFT is not implemented here, so it is not measured here). Gaussianising
//! first, then randomising phases, makes each surrogate an exact realisation of the null for
//! the Gaussianised series; `tests/witnesses_known_systems.rs` checks that a cube and an
//! exponential of AR(1) noise are not rejected, and that the test's size is about 5 %.
//!
//! Failure modes: a strongly oversampled series is predicted well by any smooth process
//! (sample it at about a decorrelation time, or once a forcing period); a periodic signal is
//! deterministic and is rejected (determinism is not chaos); a short series (< 500 points)
//! has little power.

use super::AnalysisError;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// Parameters of the test, TISEAN-named where TISEAN has them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurrogateTest {
    /// Embedding dimension m and delay d (samples).
    pub m: usize,
    pub d: usize,
    /// Prediction horizon (samples).
    pub horizon: usize,
    /// Neighbours averaged by the predictor.
    pub k: usize,
    /// Surrogates (19 for a 5 % one-sided test).
    pub surrogates: usize,
    pub seed: u64,
}

impl Default for SurrogateTest {
    fn default() -> Self {
        SurrogateTest {
            m: 3,
            d: 1,
            horizon: 1,
            k: 10,
            surrogates: 19,
            seed: 1,
        }
    }
}

/// The outcome: the data's prediction error, the surrogates', and the verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct SurrogateResult {
    pub data_error: f64,
    pub surrogate_errors: Vec<f64>,
    /// The data predict better than every surrogate.
    pub deterministic: bool,
    /// One-sided significance of a rejection, 1/(n+1).
    pub p_value: f64,
}

/// The Gaussian quantile of p (Acklam's rational approximation, |error| < 1.2e-9).
fn gaussian_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// `x` with each value replaced by the Gaussian quantile of its rank, (rank + ½)/n; ties
/// broken by position, so the result is deterministic.
pub fn rank_gaussianise(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let mut out = vec![0.0; n];
    for (rank, &i) in order.iter().enumerate() {
        out[i] = gaussian_quantile((rank as f64 + 0.5) / n as f64);
    }
    out
}

/// `y` with its Fourier phases replaced by uniform random ones (the zero and Nyquist
/// frequencies kept real), from the generator `rng`: the same periodogram.
pub fn phase_randomise(y: &[f64], rng: &mut crate::dem::rng::SplitMix64) -> Vec<f64> {
    let n = y.len();
    let mut buf: Vec<Complex<f64>> = y.iter().map(|&v| Complex::new(v, 0.0)).collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    for k in 1..n.div_ceil(2) {
        let phase = 2.0 * std::f64::consts::PI * rng.uniform();
        let a = buf[k].norm();
        buf[k] = Complex::from_polar(a, phase);
        buf[n - k] = buf[k].conj();
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    buf.iter().map(|c| c.re / n as f64).collect()
}

/// The normalised error of a local-constant predictor: each point of the second half is
/// predicted `horizon` samples ahead as the mean future of its `k` nearest neighbours (max
/// norm) in the first half, in delay space (m, d); RMS error over the spread of the series.
pub fn prediction_error(
    x: &[f64],
    m: usize,
    d: usize,
    horizon: usize,
    k: usize,
) -> Result<f64, AnalysisError> {
    let span = (m - 1) * d + horizon;
    if m == 0 || d == 0 || k == 0 || x.len() < 2 * (span + k + 10) {
        return Err(AnalysisError::TooShort {
            needed: 2 * (span + k + 10),
            got: x.len(),
            what: format!("points for a prediction error (m = {m}, d = {d}, horizon {horizon})"),
        });
    }
    let n = x.len();
    let half = n / 2;
    // Delay vectors ending at index i (i ≥ (m−1)d), future x[i + horizon].
    let first = (m - 1) * d;
    let train: Vec<usize> = (first..half - horizon).collect();
    let mean = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
    if var <= 0.0 {
        return Err(AnalysisError::Degenerate("a constant series".into()));
    }
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
    let mut sum2 = 0.0;
    let mut count = 0usize;
    for i in half.max(first)..n - horizon {
        best.clear();
        for &j in &train {
            let mut dist = 0.0f64;
            for l in 0..m {
                dist = dist.max((x[i - l * d] - x[j - l * d]).abs());
                if best.len() == k && dist >= best[k - 1].0 {
                    break;
                }
            }
            if best.len() < k || dist < best[k - 1].0 {
                let at = best.partition_point(|b| b.0 <= dist);
                best.insert(at, (dist, j));
                best.truncate(k);
            }
        }
        let prediction = best.iter().map(|&(_, j)| x[j + horizon]).sum::<f64>() / best.len() as f64;
        sum2 += (prediction - x[i + horizon]).powi(2);
        count += 1;
    }
    Ok((sum2 / count as f64 / var).sqrt())
}

/// The surrogate test of `x` (see the module's doc).
pub fn surrogate_test(x: &[f64], t: &SurrogateTest) -> Result<SurrogateResult, AnalysisError> {
    if t.surrogates == 0 {
        return Err(AnalysisError::Input("surrogates: at least 1".into()));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::Input(format!("a value is {v}")));
    }
    if super::is_constant(x) {
        // Ranks of values equal to round-off would be noise: refuse rather than test digits.
        return Err(AnalysisError::Degenerate(
            "surrogates: the series is constant to 1e-9".into(),
        ));
    }
    let y = rank_gaussianise(x);
    let data_error = prediction_error(&y, t.m, t.d, t.horizon, t.k)?;
    let mut rng = crate::dem::rng::SplitMix64::new(t.seed);
    let mut surrogate_errors = Vec::with_capacity(t.surrogates);
    for _ in 0..t.surrogates {
        let s = phase_randomise(&y, &mut rng);
        surrogate_errors.push(prediction_error(&s, t.m, t.d, t.horizon, t.k)?);
    }
    let deterministic = surrogate_errors.iter().all(|&e| data_error < e);
    Ok(SurrogateResult {
        data_error,
        surrogate_errors,
        deterministic,
        p_value: 1.0 / (t.surrogates as f64 + 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantile_inverts_the_normal_distribution() {
        assert!(gaussian_quantile(0.5).abs() < 1e-9);
        assert!((gaussian_quantile(0.975) - 1.959963985).abs() < 1e-8);
        assert!((gaussian_quantile(0.001) + 3.090232306).abs() < 1e-8);
    }

    #[test]
    fn phase_randomising_keeps_the_periodogram() {
        let y = crate::systems::noise(64, 3);
        let mut rng = crate::dem::rng::SplitMix64::new(5);
        let s = phase_randomise(&y, &mut rng);
        let power = |v: &[f64]| {
            let mut b: Vec<Complex<f64>> = v.iter().map(|&x| Complex::new(x, 0.0)).collect();
            FftPlanner::new().plan_fft_forward(v.len()).process(&mut b);
            b.iter().map(|c| c.norm_sqr()).collect::<Vec<f64>>()
        };
        for (a, b) in power(&y).iter().zip(power(&s)) {
            assert!((a - b).abs() < 1e-9 * a.max(1.0));
        }
    }
}

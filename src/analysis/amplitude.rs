//! Steady-state response amplitude of a signal at a known frequency (issue 3, item 8): half
//! peak-to-peak, and the first harmonic from a least-squares fit of a + b cos ωt + c sin ωt.

use crate::analysis::AnalysisError;
use serde::Serialize;

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Amplitude {
    /// (max − min)/2 over the samples.
    pub half_peak_to_peak: f64,
    /// √(b² + c²) of the fit.
    pub first_harmonic: f64,
    /// Phase φ with x ≈ a + A cos(ωt + φ), rad.
    pub phase_rad: f64,
    /// Mean a of the fit.
    pub mean: f64,
    /// RMS of the fit residual (what the first harmonic does not explain).
    pub residual_rms: f64,
}

/// Fit at angular frequency `omega` (rad/s) to samples `x` at times `t` (s).
pub fn amplitude(t: &[f64], x: &[f64], omega: f64) -> Result<Amplitude, AnalysisError> {
    if t.len() != x.len() {
        return Err(AnalysisError::Input(format!(
            "{} times but {} values",
            t.len(),
            x.len()
        )));
    }
    if x.len() < 3 {
        return Err(AnalysisError::TooShort {
            needed: 3,
            got: x.len(),
            what: "a first-harmonic fit".into(),
        });
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(AnalysisError::Input(format!(
            "frequency must be finite and > 0, got ω = {omega}"
        )));
    }
    // Normal equations of the 3-parameter linear fit, solved with faer's LU (3×3).
    let mut ata = [[0.0f64; 3]; 3];
    let mut atb = [0.0f64; 3];
    for (&ti, &xi) in t.iter().zip(x) {
        let (s, c) = (omega * ti).sin_cos();
        let row = [1.0, c, s];
        for a in 0..3 {
            atb[a] += row[a] * xi;
            for b in 0..3 {
                ata[a][b] += row[a] * row[b];
            }
        }
    }
    let m = faer::Mat::<f64>::from_fn(3, 3, |i, j| ata[i][j]);
    let rhs = faer::Mat::<f64>::from_fn(3, 1, |i, _| atb[i]);
    let sol = faer::linalg::solvers::Solve::solve(&m.partial_piv_lu(), &rhs);
    let (a, b, c) = (sol[(0, 0)], sol[(1, 0)], sol[(2, 0)]);
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return Err(AnalysisError::Degenerate(
            "the samples do not determine a sine at this frequency".into(),
        ));
    }
    let mut ss = 0.0;
    for (&ti, &xi) in t.iter().zip(x) {
        let (s, co) = (omega * ti).sin_cos();
        let r = xi - (a + b * co + c * s);
        ss += r * r;
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    Ok(Amplitude {
        half_peak_to_peak: 0.5 * (hi - lo),
        first_harmonic: (b * b + c * c).sqrt(),
        // b cos + c sin = A cos(ωt + φ) with A cos φ = b, −A sin φ = c.
        phase_rad: (-c).atan2(b),
        mean: a,
        residual_rms: (ss / x.len() as f64).sqrt(),
    })
}

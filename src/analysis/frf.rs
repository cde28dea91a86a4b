//! Least-squares fit of the frequency response of paper eq. 4,
//! X = U [(K² + (C_eff ω)²) / ((K − M_eff ω²)² + (C_eff ω)²)]^{1/2},
//! to (f, X) data: M_eff with K, U and C fixed (the paper), or (M_eff, C_eff) jointly.
//! Levenberg–Marquardt, each linear step a faer QR least-squares solve; standard errors from
//! the Jacobian at the optimum, s² (JᵀJ)⁻¹ with s² = SSR/(n − p).
//!
//! Residuals are relative, (X_model − X)/X, by default: X spans two decades over the sweep
//! and its scatter grows with it, and with absolute residuals the standard errors (which
//! assume equal scatter everywhere) are then too small by a large factor: measured 5× for
//! C_eff with 1 % multiplicative noise. `Weighting::Absolute` is there for additive noise.

use crate::analysis::AnalysisError;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::Serialize;

#[derive(Clone, Copy, Debug)]
pub struct FrfModel {
    /// K, N/m.
    pub stiffness: f64,
    /// U, m.
    pub base_amplitude: f64,
    /// C, N s/m: fixed in the one-parameter fit, the starting value in the two-parameter one.
    pub damping: f64,
}

/// How residuals are weighted (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Weighting {
    /// (X_model − X) / X (default).
    Relative,
    /// X_model − X.
    Absolute,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitMode {
    /// M_eff only (K, U, C fixed), as the paper.
    MassOnly,
    /// M_eff and C_eff.
    MassAndDamping,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct FrfFit {
    pub mode: FitMode,
    pub weighting: Weighting,
    pub m_eff: f64,
    pub m_eff_se: f64,
    pub c_eff: f64,
    /// Zero when C is held fixed.
    pub c_eff_se: f64,
    /// RMS of the weighted residuals (relative, or m).
    pub residual_rms: f64,
    /// X_model − X at each point, m.
    pub residuals: Vec<f64>,
    /// Condition number of the column-scaled Jacobian at the optimum.
    pub condition: f64,
    pub iterations: usize,
}

/// X(ω) of eq. 4.
pub fn response(model: &FrfModel, m: f64, c: f64, omega: f64) -> f64 {
    let (k, cw) = (model.stiffness, c * omega);
    let d = k - m * omega * omega;
    model.base_amplitude * ((k * k + cw * cw) / (d * d + cw * cw)).sqrt()
}

/// Weighted residuals and Jacobian rows (∂X/∂M, ∂X/∂C)/w at (m, c).
fn evaluate(
    model: &FrfModel,
    m: f64,
    c: f64,
    f: &[f64],
    x: &[f64],
    weighting: Weighting,
) -> (Vec<f64>, Vec<[f64; 2]>) {
    let k = model.stiffness;
    let mut r = Vec::with_capacity(f.len());
    let mut jac = Vec::with_capacity(f.len());
    for (&fi, &xi) in f.iter().zip(x) {
        let w = 2.0 * std::f64::consts::PI * fi;
        let w2 = w * w;
        let num = k * k + c * c * w2;
        let den = (k - m * w2).powi(2) + c * c * w2;
        let xm = model.base_amplitude * (num / den).sqrt();
        let wt = match weighting {
            Weighting::Relative => xi,
            Weighting::Absolute => 1.0,
        };
        r.push((xm - xi) / wt);
        jac.push([
            xm * (k - m * w2) * w2 / den / wt,
            xm * c * w2 * (1.0 / num - 1.0 / den) / wt,
        ]);
    }
    (r, jac)
}

pub fn fit(
    f: &[f64],
    x: &[f64],
    model: &FrfModel,
    mode: FitMode,
    weighting: Weighting,
) -> Result<FrfFit, AnalysisError> {
    let p = if mode == FitMode::MassOnly { 1 } else { 2 };
    if f.len() != x.len() {
        return Err(AnalysisError::Input(format!(
            "{} frequencies but {} amplitudes",
            f.len(),
            x.len()
        )));
    }
    if f.len() <= p {
        return Err(AnalysisError::TooShort {
            needed: p + 1,
            got: f.len(),
            what: format!("a {p}-parameter FRF fit"),
        });
    }
    if let Some(i) = f.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(AnalysisError::Input(format!(
            "frequency {} (row {}) must be finite and > 0",
            f[i],
            i + 1
        )));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::Input(format!(
            "amplitude {} (row {}) is not finite",
            x[i],
            i + 1
        )));
    }
    if weighting == Weighting::Relative {
        if let Some(i) = x.iter().position(|v| *v <= 0.0) {
            return Err(AnalysisError::Input(format!(
                "amplitude {} (row {}) must be > 0 for relative residuals",
                x[i],
                i + 1
            )));
        }
    }
    // Start at the resonance of the largest amplitude: M₀ = K / ω_peak².
    let peak = (0..f.len())
        .max_by(|&a, &b| x[a].total_cmp(&x[b]))
        .unwrap_or(0);
    let w_peak = 2.0 * std::f64::consts::PI * f[peak];
    let mut theta = [model.stiffness / (w_peak * w_peak), model.damping];
    let ssr = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let (mut r, mut jac) = evaluate(model, theta[0], theta[1], f, x, weighting);
    let mut cost = ssr(&r);
    let mut lambda: f64 = 1e-3;
    let mut iterations = 0;
    for it in 0..500 {
        iterations = it + 1;
        // Scaled damping: rows √λ · diag(JᵀJ)^{1/2} appended to J (Marquardt).
        let diag: Vec<f64> = (0..p)
            .map(|c| {
                jac.iter()
                    .map(|row| row[c] * row[c])
                    .sum::<f64>()
                    .sqrt()
                    .max(1e-300)
            })
            .collect();
        let n = f.len();
        let a = Mat::<f64>::from_fn(n + p, p, |i, c| {
            if i < n {
                jac[i][c]
            } else if i - n == c {
                lambda.sqrt() * diag[c]
            } else {
                0.0
            }
        });
        let b = Mat::<f64>::from_fn(n + p, 1, |i, _| if i < n { -r[i] } else { 0.0 });
        let step = a.qr().solve_lstsq(&b);
        let mut trial = theta;
        for c in 0..p {
            trial[c] += step[(c, 0)];
        }
        let (r2, j2) = evaluate(model, trial[0], trial[1], f, x, weighting);
        let c2 = ssr(&r2);
        if c2.is_finite() && c2 <= cost {
            let converged = (cost - c2) <= 1e-15 * cost.max(1e-300)
                && (0..p).all(|c| step[(c, 0)].abs() <= 1e-12 * trial[c].abs().max(1e-300));
            theta = trial;
            r = r2;
            jac = j2;
            cost = c2;
            lambda = (lambda / 3.0).max(1e-15);
            if converged || cost == 0.0 {
                break;
            }
        } else {
            lambda *= 4.0;
            if lambda > 1e15 {
                break;
            }
        }
    }
    let n = f.len();
    let j = Mat::<f64>::from_fn(n, p, |i, c| jac[i][c]);
    let scale: Vec<f64> = (0..p)
        .map(|c| (0..n).map(|i| j[(i, c)].powi(2)).sum::<f64>().sqrt())
        .collect();
    if scale.iter().any(|s| !(*s > 0.0)) {
        return Err(AnalysisError::Degenerate(degenerate_message(
            mode,
            "its column of the Jacobian is zero",
        )));
    }
    let js = Mat::<f64>::from_fn(n, p, |i, c| j[(i, c)] / scale[c]);
    let sv = js
        .singular_values()
        .map_err(|_| AnalysisError::Degenerate("singular value decomposition failed".into()))?;
    let condition = sv[0] / sv[p - 1];
    if !(condition < 1e10) {
        return Err(AnalysisError::Degenerate(degenerate_message(
            mode,
            &format!("the Jacobian is rank-deficient (condition {condition:.1e})"),
        )));
    }
    // Covariance s² (JᵀJ)⁻¹ from the p×p normal matrix (p ≤ 2).
    let s2 = if n > p { cost / (n - p) as f64 } else { 0.0 };
    let jtj: Vec<f64> = (0..p * p)
        .map(|k| (0..n).map(|i| j[(i, k / p)] * j[(i, k % p)]).sum())
        .collect();
    let (var_m, var_c) = if p == 1 {
        (s2 / jtj[0], 0.0)
    } else {
        let det = jtj[0] * jtj[3] - jtj[1] * jtj[2];
        (s2 * jtj[3] / det, s2 * jtj[0] / det)
    };
    let (m_eff, c_eff) = (theta[0], theta[1].abs());
    let (m_se, c_se) = (var_m.sqrt(), var_c.sqrt());
    if mode == FitMode::MassAndDamping && c_se > c_eff {
        return Err(AnalysisError::Degenerate(format!(
            "the data cannot fix C_eff: C_eff = {c_eff:.4} ± {c_se:.4} N s/m (standard error above 100 %); \
             points near the resonance are needed, or fit M_eff alone"
        )));
    }
    let residuals = f
        .iter()
        .zip(x)
        .map(|(&fi, &xi)| {
            response(
                model,
                m_eff,
                if mode == FitMode::MassOnly {
                    model.damping
                } else {
                    c_eff
                },
                2.0 * std::f64::consts::PI * fi,
            ) - xi
        })
        .collect();
    let _ = r;
    Ok(FrfFit {
        mode,
        weighting,
        m_eff,
        m_eff_se: m_se,
        c_eff: if mode == FitMode::MassOnly {
            model.damping
        } else {
            c_eff
        },
        c_eff_se: c_se,
        residual_rms: (cost / n as f64).sqrt(),
        residuals,
        condition,
        iterations,
    })
}

fn degenerate_message(mode: FitMode, why: &str) -> String {
    match mode {
        FitMode::MassOnly => format!("the data cannot fix M_eff: {why}"),
        FitMode::MassAndDamping => format!("the data cannot fix both M_eff and C_eff: {why}; fit M_eff alone or add points near the resonance"),
    }
}

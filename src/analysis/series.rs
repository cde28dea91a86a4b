//! Conventions shared by the TISEAN-style methods (SPEC §5): linear rescaling onto [0, 1] by
//! min and max, population standard deviation, delay vectors that look forward.

use crate::analysis::AnalysisError;

/// A series rescaled onto [0, 1]: x' = (x − min) / (max − min).
pub struct Rescaled {
    pub values: Vec<f64>,
    pub min: f64,
    /// max − min, in data units.
    pub range: f64,
}

pub fn rescale(x: &[f64]) -> Result<Rescaled, AnalysisError> {
    if x.is_empty() {
        return Err(AnalysisError::TooShort {
            needed: 1,
            got: 0,
            what: "the analysis".into(),
        });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::Input(format!(
            "value {} (index {i}) is not finite",
            x[i]
        )));
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = hi - lo;
    if range == 0.0 {
        return Err(AnalysisError::Degenerate(format!(
            "the series is constant ({lo:e}): nothing to analyse"
        )));
    }
    Ok(Rescaled {
        values: x.iter().map(|v| (v - lo) / range).collect(),
        min: lo,
        range,
    })
}

/// Population standard deviation (÷N), as TISEAN's `variance`.
pub fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let sq = x.iter().map(|v| v * v).sum::<f64>() / n;
    (sq - mean * mean).abs().sqrt()
}

/// Check that a series of length n has at least one delay vector of dimension m, delay τ,
/// plus `extra` points beyond it.
pub fn check_embedding(
    n: usize,
    m: usize,
    tau: usize,
    extra: usize,
    what: &str,
) -> Result<(), AnalysisError> {
    if m == 0 {
        return Err(AnalysisError::Input(
            "the embedding dimension must be at least 1".into(),
        ));
    }
    if tau == 0 {
        return Err(AnalysisError::Input("the delay must be at least 1".into()));
    }
    let needed = (m - 1) * tau + extra + 2;
    if n < needed {
        return Err(AnalysisError::TooShort {
            needed,
            got: n,
            what: format!("{what} with m = {m}, τ = {tau}"),
        });
    }
    Ok(())
}

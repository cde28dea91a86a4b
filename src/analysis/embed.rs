//! Delay embedding (paper Fig. 8): v_n = (x_n, x_{n+τ}, …, x_{n+(m−1)τ}), looking forward as
//! TISEAN's `delay` does.

use crate::analysis::series::check_embedding;
use crate::analysis::AnalysisError;

/// All delay vectors of dimension `m` and delay `tau`, one row per vector.
pub fn delay_vectors(x: &[f64], m: usize, tau: usize) -> Result<Vec<Vec<f64>>, AnalysisError> {
    check_embedding(x.len(), m, tau, 0, "an embedding")?;
    let count = x.len() - (m - 1) * tau;
    Ok((0..count)
        .map(|n| (0..m).map(|k| x[n + k * tau]).collect())
        .collect())
}

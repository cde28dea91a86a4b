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

#[cfg(test)]
mod tests {
    //! The embedding's rows are the series read forward at n, n + τ, …, n + (m − 1)τ, one row
    //! for each n whose last sample exists: catches a wrong count (a row lost or read past the
    //! end) and a wrong index (a row read backward or at another delay).
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_small_series_by_hand() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let v = delay_vectors(&x, 3, 2).unwrap();
        assert_eq!(v.len(), 6);
        assert_eq!(v[0], [0.0, 2.0, 4.0]);
        assert_eq!(v[5], [5.0, 7.0, 9.0]);
        // Five samples hold one row of m = 3, τ = 2, but an embedding needs two rows
        // (check_embedding's rule).
        assert!(delay_vectors(&x[..5], 3, 2).is_err());
    }

    proptest! {
        #[test]
        fn every_row_is_the_series_at_its_delays(
            len in 1usize..60, m in 1usize..6, tau in 1usize..6, seed in 0u64..1000,
        ) {
            // Distinct values, so that a row read at any other index differs.
            let x: Vec<f64> = (0..len).map(|i| (i as f64) + (seed as f64) * 1e-3).collect();
            match delay_vectors(&x, m, tau) {
                Ok(v) => {
                    prop_assert_eq!(v.len(), len - (m - 1) * tau);
                    for (n, row) in v.iter().enumerate() {
                        let expected: Vec<f64> = (0..m).map(|k| x[n + k * tau]).collect();
                        prop_assert_eq!(row, &expected);
                    }
                }
                Err(_) => prop_assert!(len < (m - 1) * tau + 2),
            }
        }
    }
}

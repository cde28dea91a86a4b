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

#[cfg(test)]
mod tests {
    //! The shared conventions as exact identities on small series: the rescaling's minimum,
    //! range and values, the population standard deviation, and the length an embedding
    //! needs at its bound. Catches a wrong operator in any of them (each case's numbers are
    //! chosen so that every swap gives another value) and a refusal lost or misplaced by one.
    use super::*;

    #[test]
    fn rescaling_by_min_and_range() {
        let r = rescale(&[5.0, 3.0, 7.0, 4.0]).unwrap();
        assert_eq!((r.min, r.range), (3.0, 4.0));
        assert_eq!(r.values, [0.5, 0.0, 1.0, 0.25]);
    }

    #[test]
    fn rescaling_refuses_what_it_cannot_scale() {
        assert!(matches!(
            rescale(&[]),
            Err(AnalysisError::TooShort {
                needed: 1,
                got: 0,
                ..
            })
        ));
        let e = rescale(&[1.0, 2.0, f64::INFINITY])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("index 2") && e.contains("not finite"), "{e}");
        assert!(matches!(
            rescale(&[2.5; 4]),
            Err(AnalysisError::Degenerate(_))
        ));
        // Finite values throughout: no refusal.
        assert!(rescale(&[1.0, -1.0]).is_ok());
    }

    #[test]
    fn population_standard_deviation() {
        // Mean 5, mean square 29: variance 4 over N (4.571… over N − 1).
        assert_eq!(std_dev(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 2.0);
        assert_eq!(std_dev(&[-3.0, 3.0]), 3.0);
    }

    #[test]
    fn an_embedding_needs_its_vector_extra_points_and_two_more() {
        // (m − 1) τ + extra + 2 = 2 · 4 + 5 + 2 = 15; every operator swapped gives another
        // count (5, 11, 13, 18, 19, 23, …).
        assert!(check_embedding(15, 3, 4, 5, "a test").is_ok());
        match check_embedding(14, 3, 4, 5, "a test") {
            Err(AnalysisError::TooShort { needed, got, what }) => {
                assert_eq!((needed, got), (15, 14));
                assert!(what.contains("m = 3, τ = 4"), "{what}");
            }
            other => panic!("14 points accepted or refused otherwise: {other:?}"),
        }
        assert!(check_embedding(1000, 1, 1, 0, "a test").is_ok());
        assert!(check_embedding(1000, 0, 1, 0, "a test").is_err());
        assert!(check_embedding(1000, 1, 0, 0, "a test").is_err());
    }
}

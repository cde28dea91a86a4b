//! Time-delayed mutual information with TISEAN `mutual` conventions (Fraser & Swinney, fixed
//! mesh; SPEC §5): B equal boxes over the rescaled data, at delay τ the N−τ pairs
//! (x_{i−τ}, x_i), both marginals from those pairs, natural log, no bias correction.

use crate::analysis::series::rescale;
use crate::analysis::AnalysisError;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct MutualInformation {
    /// I(τ) in nats for τ = 0..=max_delay.
    pub curve: Vec<f64>,
    /// I(0): the Shannon entropy of the B-box histogram, nats.
    pub shannon: f64,
    /// The smallest τ ≥ 1 with I(τ) ≤ I(τ+1), if any within max_delay.
    pub first_minimum: Option<usize>,
    pub bins: usize,
}

pub fn mutual(
    x: &[f64],
    bins: usize,
    max_delay: usize,
) -> Result<MutualInformation, AnalysisError> {
    if bins < 2 {
        return Err(AnalysisError::Input(format!(
            "-b/--bins must be at least 2, got {bins}"
        )));
    }
    if x.len() <= max_delay + 1 {
        return Err(AnalysisError::TooShort {
            needed: max_delay + 2,
            got: x.len(),
            what: format!("mutual information up to delay {max_delay}"),
        });
    }
    let r = rescale(x)?;
    // The maximum goes into the top box.
    let b: Vec<usize> = r
        .values
        .iter()
        .map(|&v| ((v * bins as f64) as usize).min(bins - 1))
        .collect();
    let mut joint = vec![0u64; bins * bins];
    let mut first = vec![0u64; bins];
    let mut second = vec![0u64; bins];
    let mut curve = Vec::with_capacity(max_delay + 1);
    for tau in 0..=max_delay {
        joint.iter_mut().for_each(|c| *c = 0);
        first.iter_mut().for_each(|c| *c = 0);
        second.iter_mut().for_each(|c| *c = 0);
        for i in tau..b.len() {
            let (p, q) = (b[i - tau], b[i]);
            joint[p * bins + q] += 1;
            first[p] += 1;
            second[q] += 1;
        }
        let n = (b.len() - tau) as f64;
        let mut info = 0.0;
        for p in 0..bins {
            for q in 0..bins {
                let c = joint[p * bins + q];
                if c > 0 {
                    let pij = c as f64 / n;
                    info += pij * (pij / ((first[p] as f64 / n) * (second[q] as f64 / n))).ln();
                }
            }
        }
        curve.push(info);
    }
    let first_minimum = (1..max_delay).find(|&t| curve[t] <= curve[t + 1]);
    Ok(MutualInformation {
        shannon: curve[0],
        curve,
        first_minimum,
        bins,
    })
}

#[cfg(test)]
mod tests {
    //! I(τ) of a two-valued series by hand: with two boxes each delay's joint histogram has
    //! known counts, so the curve is a known entropy at every τ. Catches a wrong box index, a
    //! wrong pair (x_{i−τ}, x_i), a wrong normalisation or sign in the sum, the first minimum
    //! read at the wrong place, and the bounds of the refusals moved by one.
    use super::*;

    /// The entropy in nats of a histogram of counts.
    fn entropy(counts: &[f64]) -> f64 {
        let n: f64 = counts.iter().sum();
        counts.iter().map(|&c| -(c / n) * (c / n).ln()).sum()
    }

    #[test]
    fn an_alternating_series_by_hand() {
        // 0, 1, 0, 1, … (8 samples): at odd τ every pair is (0, 1) or (1, 0), at even τ
        // (0, 0) or (1, 1); x_i determines x_{i−τ}, so I(τ) is the entropy of the pairs.
        let x: Vec<f64> = (0..8).map(|i| (i % 2) as f64 * 3.0 - 1.0).collect();
        let mi = mutual(&x, 2, 4).unwrap();
        let expected = [
            entropy(&[4.0, 4.0]), // τ = 0: the Shannon entropy, ln 2
            entropy(&[4.0, 3.0]), // 7 pairs: (0, 1) ×4, (1, 0) ×3
            entropy(&[3.0, 3.0]), // 6 pairs: (0, 0) ×3, (1, 1) ×3
            entropy(&[3.0, 2.0]),
            entropy(&[2.0, 2.0]),
        ];
        for (tau, (&got, &want)) in mi.curve.iter().zip(&expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-15,
                "I({tau}) = {got}, expected {want}"
            );
        }
        assert_eq!(mi.curve.len(), 5);
        assert_eq!(mi.shannon, mi.curve[0]);
        // I(1) < I(2): the first minimum is at 1.
        assert_eq!(mi.first_minimum, Some(1));
        assert_eq!(mi.bins, 2);
    }

    #[test]
    fn unequal_boxes_and_the_top_value() {
        // Three boxes over [0, 1]: 0 → box 0, 0.5 → box 1, 1 (the maximum) → box 2, not 3.
        // The series 0, 0.5, 1 repeated: at τ = 1 the pairs (0, 1), (1, 2), (2, 0) are
        // each determined, so I(1) is the entropy of their counts (3, 3, 2 of 8).
        let x: Vec<f64> = (0..9).map(|i| [0.0, 0.5, 1.0][i % 3]).collect();
        let mi = mutual(&x, 3, 1).unwrap();
        assert!((mi.shannon - 3f64.ln()).abs() < 1e-15, "{}", mi.shannon);
        let want = entropy(&[3.0, 3.0, 2.0]);
        assert!(
            (mi.curve[1] - want).abs() < 1e-15,
            "{} vs {want}",
            mi.curve[1]
        );
        // No τ < max_delay to compare with its successor: no minimum.
        assert_eq!(mi.first_minimum, None);
    }

    #[test]
    fn a_falling_curve_has_no_minimum() {
        // 0, ½, 1 repeated, 10 samples, three boxes: every pair is determined, so I(τ) is
        // the entropy of the first values of the 10 − τ pairs: 3, 3, 3 at τ = 1, then 3, 3, 2
        // and 3, 2, 2, falling, so no τ < 3 has I(τ) ≤ I(τ + 1).
        let x: Vec<f64> = (0..10).map(|i| [0.0, 0.5, 1.0][i % 3]).collect();
        let mi = mutual(&x, 3, 3).unwrap();
        let expected = [
            entropy(&[4.0, 3.0, 3.0]),
            entropy(&[3.0, 3.0, 3.0]),
            entropy(&[3.0, 3.0, 2.0]),
            entropy(&[3.0, 2.0, 2.0]),
        ];
        for (tau, (&got, &want)) in mi.curve.iter().zip(&expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-15,
                "I({tau}) = {got}, expected {want}"
            );
        }
        assert_eq!(mi.first_minimum, None, "{:?}", mi.curve);
    }

    #[test]
    fn refusals_at_their_bounds() {
        let x: Vec<f64> = (0..6).map(|i| (i % 2) as f64).collect();
        // max_delay + 2 points are enough, one fewer is not.
        assert!(mutual(&x, 2, 4).is_ok());
        assert!(matches!(
            mutual(&x, 2, 5),
            Err(AnalysisError::TooShort {
                needed: 7,
                got: 6,
                ..
            })
        ));
        assert!(mutual(&x, 1, 2).is_err());
    }
}

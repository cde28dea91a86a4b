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

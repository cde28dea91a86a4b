//! The correlation dimension's local slope over scales (Grassberger & Procaccia, PRL 50, 346
//! (1983); TISEAN's `d2` and `c2d`), a witness that tolerates noise (issue 35, item 3).
//!
//! C(r) is the fraction of pairs of delay vectors (max norm, embedding m, delay d) closer
//! than r, pairs closer in time than a Theiler window left out; the local slope
//! D(r) = d ln C / d ln r is read on scales r_k = R·2^(−k/4) below the series' range R
//! (central differences in ln r). What a reader looks for is a plateau, and the scale at
//! which it holds: white noise in m dimensions reads m at every scale; a curve (a limit
//! cycle, a torus' section) reads 1; a curve thickened by noise reads m below the noise's
//! scale and 1 above it — which is why the slope is given over scales and not as one
//! number. [`plateau`] picks the flattest two-octave window at the upper scales
//! (between [`PLATEAU_LOW`] and [`PLATEAU_HIGH`] of the range) and gives its mean.
//!
//! Failure modes, measured (`tests/witnesses_scales.rs`, N = 3000):
//! - noise raises the slope from below: a closed curve with 1 % noise reads 1.02 on its
//!   plateau (at 5–21 % of the range) and climbs to 2.5–2.9 below 0.4 % of it; with 5 % noise
//!   the plateau still reads 1.12 at the top scales, but it is not flat (spread 0.27), and at
//!   a few times that noise no window above the noise scale is left: the plateau then reads
//!   between 1 and m;
//! - the window is at the top of the scales, which suits a section (a curve or a cloud) but
//!   not a flow's attractor whose large scales are folded: Lorenz' x in m = 4 reads 1.6 there
//!   (its D2 ≈ 2.05 shows only at 0.3–3 % of the range);
//! - near the range the slope falls whatever the dynamics (the attractor is bounded), and at
//!   the smallest scales the pair counts are few: white noise in m = 3 finds its plateau 2.98
//!   only at 1.6–6 % of the range;
//! - a short series (a few hundred points) gives a plateau only for dimensions near 1;
//!   Eckmann–Ruelle: D ≲ 2 log₁₀ N can be measured at all;
//! - an oversampled flow needs a Theiler window of about a decorrelation time, or the
//!   neighbours in time read as a dimension of 1.

use super::AnalysisError;

/// Scales per octave (r_k = R·2^(−k/PER_OCTAVE)).
pub const PER_OCTAVE: usize = 4;
/// The plateau is sought at scales between these fractions of the range R.
pub const PLATEAU_LOW: f64 = 1.0 / 64.0;
pub const PLATEAU_HIGH: f64 = 0.25;
/// Pairs below a scale needed for its slope to be used.
pub const MIN_PAIRS: usize = 200;

/// The local slopes of one embedding.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalSlopes {
    /// Scales r (units of the series), largest first.
    pub r: Vec<f64>,
    /// Pairs closer than r.
    pub pairs: Vec<usize>,
    /// d ln C / d ln r at r (NaN where a neighbouring scale has no pairs).
    pub slope: Vec<f64>,
    /// The series' range R (max − min), the scale of the attractor.
    pub range: f64,
}

/// The local slopes of the correlation sum of `x` in delay space (m, d), pairs within
/// `theiler` samples of each other left out, at `octaves` octaves of scales below the range.
pub fn local_slopes(
    x: &[f64],
    m: usize,
    d: usize,
    theiler: usize,
    octaves: usize,
) -> Result<LocalSlopes, AnalysisError> {
    if m == 0 || d == 0 || octaves == 0 {
        return Err(AnalysisError::Input(
            "correlation sum: m, d and octaves must be at least 1".into(),
        ));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::Input(format!("a value is {v}")));
    }
    let span = (m - 1) * d;
    let needed = span + theiler + 50;
    if x.len() < needed {
        return Err(AnalysisError::TooShort {
            needed,
            got: x.len(),
            what: format!("points for a correlation sum (m = {m}, d = {d})"),
        });
    }
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let range = hi - lo;
    if super::is_constant(x) {
        return Err(AnalysisError::Degenerate(
            "correlation sum: the series is constant to 1e-9".into(),
        ));
    }
    let scales = octaves * PER_OCTAVE + 1;
    // A pair's distance falls into bin k when r_{k+1} ≤ dist < r_k; counts are then summed
    // from the small scales up. Bin k = floor(−PER_OCTAVE·log2(dist/R)).
    let mut bins = vec![0usize; scales + 1];
    let n = x.len() - span;
    let per_octave = PER_OCTAVE as f64;
    for i in 0..n {
        for j in (i + theiler + 1)..n {
            let mut dist = 0.0f64;
            for l in 0..m {
                dist = dist.max((x[i + span - l * d] - x[j + span - l * d]).abs());
            }
            let k = if dist > 0.0 {
                (-per_octave * (dist / range).log2()).floor()
            } else {
                f64::INFINITY
            };
            // k < 0 cannot happen for dist ≤ R; pairs below the smallest scale go to the last bin.
            let k = if k.is_finite() {
                (k.max(0.0) as usize).min(scales)
            } else {
                scales
            };
            bins[k] += 1;
        }
    }
    // Bin k holds r_{k+1} ≤ dist < r_k, so the pairs closer than r_k are bins k, k+1, ….
    let pairs: Vec<usize> = (0..scales).map(|k| bins[k..].iter().sum()).collect();
    let r: Vec<f64> = (0..scales)
        .map(|k| range * 2f64.powf(-(k as f64) / per_octave))
        .collect();
    let slope: Vec<f64> = (0..scales)
        .map(|k| {
            if k == 0 || k + 1 == scales || pairs[k + 1] == 0 || pairs[k - 1] == 0 {
                f64::NAN
            } else {
                ((pairs[k - 1] as f64).ln() - (pairs[k + 1] as f64).ln())
                    / (r[k - 1].ln() - r[k + 1].ln())
            }
        })
        .collect();
    Ok(LocalSlopes {
        r,
        pairs,
        slope,
        range,
    })
}

/// The plateau of the local slopes: the mean slope over the flattest window of two octaves
/// (least spread, max − min) whose scales lie between [`PLATEAU_LOW`] and [`PLATEAU_HIGH`]
/// of the range and each hold at least [`MIN_PAIRS`] pairs; with the window's spread and its
/// scales (fractions of the range). None when no window qualifies.
pub fn plateau(s: &LocalSlopes) -> Option<Plateau> {
    let width = 2 * PER_OCTAVE + 1;
    let usable: Vec<bool> = (0..s.r.len())
        .map(|k| {
            let rel = s.r[k] / s.range;
            (PLATEAU_LOW * 0.999..=PLATEAU_HIGH * 1.001).contains(&rel)
                && s.pairs[k] >= MIN_PAIRS
                && s.slope[k].is_finite()
        })
        .collect();
    let mut best: Option<Plateau> = None;
    for start in 0..s.r.len().saturating_sub(width - 1) {
        let w = start..start + width;
        if !usable[w.clone()].iter().all(|&u| u) {
            continue;
        }
        let v = &s.slope[w.clone()];
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let p = Plateau {
            dimension: v.iter().sum::<f64>() / width as f64,
            spread: hi - lo,
            scales: (s.r[w.end - 1] / s.range, s.r[w.start] / s.range),
        };
        if best.as_ref().is_none_or(|b| p.spread < b.spread) {
            best = Some(p);
        }
    }
    best
}

/// A plateau of the local slopes.
#[derive(Clone, Debug, PartialEq)]
pub struct Plateau {
    /// The mean local slope over the window: the correlation dimension read there.
    pub dimension: f64,
    /// max − min of the slope over the window.
    pub spread: f64,
    /// The window's scales, (smallest, largest) as fractions of the range.
    pub scales: (f64, f64),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_noise_on_a_line_reads_one() {
        // i.i.d. uniform in 1-D: C(r) ∝ r at small r, slope 1 at every scale well below R.
        let mut rng = crate::dem::rng::SplitMix64::new(2);
        let x: Vec<f64> = (0..3000).map(|_| rng.uniform()).collect();
        let s = local_slopes(&x, 1, 1, 0, 8).unwrap();
        let p = plateau(&s).unwrap();
        assert!((p.dimension - 1.0).abs() < 0.05, "{p:?}");
        assert_eq!(
            s.pairs[0],
            3000 * 2999 / 2,
            "every pair is closer than the range"
        );
    }
}

//! The return map along a thin arc and its exponent (issue 35, item 3): where a Poincaré
//! section is a thin arc, the motion is a one-dimensional map of a coordinate along it, and
//! that map's Lyapunov exponent needs no scaling region.
//!
//! 1. The arc: the section's points (z, v), each axis scaled by its standard deviation, are
//!    seen along the direction (of 36 over half a turn) in which they are most nearly a graph
//!    (u along, w across: the thinnest arc below); the arc's centre line w̄(u) is the mean of
//!    w in [`BINS`] bins of u, and the arc-length coordinate s of a point is the
//!    length of the centre line up to its u. The section is a thin arc when it is a graph over
//!    u whose RMS distance from the centre line is below [`THIN`] of the arc's length;
//!    otherwise (a closed curve, a cloud, an arc folding back over its axis) [`return_map`]
//!    refuses it.
//! 2. The map s_{n+1} = g(s_n): a local-linear regression with a Gaussian kernel, its
//!    bandwidth chosen among [`BANDWIDTHS`] (fractions of the arc's length) by leave-one-out
//!    cross-validation; the local slope is g′.
//! 3. The exponent along the data: the mean of ln |g′(s_n)| over the points (a period a step).
//!    Iterated alone: orbits of g of up to [`SEGMENT`] steps from every [`SEGMENT`]-th point,
//!    the mean of ln |g′| along them (a map that contracts to a fixed point reads negative,
//!    one that stretches and folds positive), each orbit ended where it leaves the arc.
//!
//! Failure modes, measured (`tests/witnesses_scales.rs`, 3000 points):
//! - observation noise flattens the fitted map (the regression dilutes g′): the logistic
//!   map's ln 2 = 0.69 reads 0.75 along the data and 0.67 iterated without noise, 0.61 and
//!   0.56 with 1 % noise; noise across the arc is what [`THIN`] refuses;
//! - a map that is not single-valued on the arc (two branches over one s: a section that is
//!   a projection of a higher-dimensional attractor) is averaged into one branch, its slope
//!   meaningless: the cross-validated error (as a fraction of the spread of s) then stays
//!   large — read the exponent only where it is small (0.007–0.09 for the logistic map);
//! - a contracting map with dynamical noise spreads its points along the arc by the noise
//!   alone: its exponent reads −0.73 and −0.72 (ln ½ = −0.69), as it should, with a
//!   cross-validated error of 0.89 (the map explains little of where the next point falls);
//! - an unstable fixed point at an arc's end holds an orbit that is clamped onto the arc (its
//!   slope then dominates the mean): orbits are ended where they leave the arc instead.

use super::AnalysisError;

/// Bins of the principal coordinate for the arc's centre line.
pub const BINS: usize = 40;
/// An arc whose RMS width is below this fraction of its length is thin.
pub const THIN: f64 = 0.05;
/// Kernel bandwidths tried, as fractions of the arc's length.
pub const BANDWIDTHS: [f64; 8] = [0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2];

/// Why a section has no return map: it is no thin arc (a cloud, a closed curve: a shape, not
/// a failure, and a witness in itself), or the input could not be read.
#[derive(Clone, Debug, PartialEq)]
pub enum ReturnMapError {
    /// The thinnest arc through the section is `relative_width` of its length wide, above
    /// [`THIN`].
    NotThinArc { relative_width: f64 },
    /// The input is not usable (lengths, too few points, a non-finite value, a point).
    Input(AnalysisError),
}

impl std::fmt::Display for ReturnMapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReturnMapError::NotThinArc { relative_width } => write!(
                f,
                "return map: the section is not a thin arc (RMS width {relative_width:.3} of its \
                 length, {THIN} allowed)"
            ),
            ReturnMapError::Input(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ReturnMapError {}

impl From<AnalysisError> for ReturnMapError {
    fn from(e: AnalysisError) -> ReturnMapError {
        ReturnMapError::Input(e)
    }
}

impl From<ReturnMapError> for AnalysisError {
    fn from(e: ReturnMapError) -> AnalysisError {
        match e {
            ReturnMapError::Input(e) => e,
            e @ ReturnMapError::NotThinArc { .. } => AnalysisError::Degenerate(e.to_string()),
        }
    }
}

/// The return map of a thin arc.
#[derive(Clone, PartialEq)]
pub struct ReturnMap {
    /// Arc-length coordinate of each point (units of the scaled section; 0 at one end).
    pub s: Vec<f64>,
    /// The arc's length and its RMS width (scaled units).
    pub length: f64,
    pub width: f64,
    /// The bandwidth chosen (fraction of the length) and its leave-one-out RMS error over the
    /// standard deviation of s.
    pub bandwidth: f64,
    pub cv_error: f64,
    /// Mean ln |g′| along the data, per iteration.
    pub exponent_data: f64,
    /// Mean ln |g′| along g's own orbit from the first point, and the steps it ran.
    pub exponent_iterated: f64,
    pub iterated_steps: usize,
}

impl std::fmt::Debug for ReturnMap {
    /// The numbers, not the coordinate of every point.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ReturnMap {{ points: {}, length: {:.3}, width: {:.4}, bandwidth: {}, cv_error: \
             {:.4}, exponent_data: {:.4}, exponent_iterated: {:.4} over {} steps }}",
            self.s.len(),
            self.length,
            self.width,
            self.bandwidth,
            self.cv_error,
            self.exponent_data,
            self.exponent_iterated,
            self.iterated_steps
        )
    }
}

/// The local-linear fit at s0 with bandwidth h over the pairs (x_i, y_i), leaving out index
/// `skip`: (value, slope), None where the kernel's weights cannot fix a line.
fn local_linear(x: &[f64], y: &[f64], s0: f64, h: f64, skip: Option<usize>) -> Option<(f64, f64)> {
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..x.len() {
        if Some(i) == skip {
            continue;
        }
        let d = (x[i] - s0) / h;
        if d.abs() > 4.0 {
            continue;
        }
        let w = (-0.5 * d * d).exp();
        let dx = x[i] - s0;
        sw += w;
        sx += w * dx;
        sy += w * y[i];
        sxx += w * dx * dx;
        sxy += w * dx * y[i];
    }
    let det = sw * sxx - sx * sx;
    if sw <= 0.0 || det <= 1e-12 * sw * sxx.max(f64::MIN_POSITIVE) {
        return None;
    }
    let slope = (sw * sxy - sx * sy) / det;
    let value = (sy - slope * sx) / sw;
    Some((value, slope))
}

/// Steps of each orbit of the fitted map that the iterated exponent averages over.
pub const SEGMENT: usize = 100;

/// Directions tried for the arc's axis (over half a turn).
const DIRECTIONS: usize = 36;

/// The arc-length coordinate of each point (a, b) seen along direction `theta` (u along, w
/// across; the centre line w̄(u) from [`BINS`] bins), with the arc's length and RMS width.
fn arc(a: &[f64], b: &[f64], theta: f64) -> (Vec<f64>, f64, f64) {
    let n = a.len();
    let (c, s) = (theta.cos(), theta.sin());
    let u: Vec<f64> = a.iter().zip(b).map(|(x, y)| c * x + s * y).collect();
    let w: Vec<f64> = a.iter().zip(b).map(|(x, y)| -s * x + c * y).collect();
    let (ulo, uhi) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    if !(uhi > ulo) {
        return (vec![], 0.0, f64::INFINITY);
    }
    let bin = |x: f64| (((x - ulo) / (uhi - ulo) * BINS as f64) as usize).min(BINS - 1);
    let mut sum = [0.0; BINS];
    let mut count = [0usize; BINS];
    for (&x, &y) in u.iter().zip(&w) {
        sum[bin(x)] += y;
        count[bin(x)] += 1;
    }
    // The centre line at the bins' centres; empty bins are bridged by their neighbours.
    let centres: Vec<(f64, f64)> = (0..BINS)
        .filter(|&k| count[k] > 0)
        .map(|k| {
            (
                ulo + (k as f64 + 0.5) * (uhi - ulo) / BINS as f64,
                sum[k] / count[k] as f64,
            )
        })
        .collect();
    let mut cumulative = vec![0.0; centres.len()];
    for k in 1..centres.len() {
        let (du, dw) = (
            centres[k].0 - centres[k - 1].0,
            centres[k].1 - centres[k - 1].1,
        );
        cumulative[k] = cumulative[k - 1] + du.hypot(dw);
    }
    let along = |x: f64| -> (f64, f64) {
        // (arc length, centre line) at u = x, linear between the centres, straight beyond.
        let k = centres.partition_point(|c| c.0 <= x);
        if k == 0 {
            return (cumulative[0] - (centres[0].0 - x), centres[0].1);
        }
        if k == centres.len() {
            let last = centres.len() - 1;
            return (cumulative[last] + (x - centres[last].0), centres[last].1);
        }
        let t = (x - centres[k - 1].0) / (centres[k].0 - centres[k - 1].0);
        (
            cumulative[k - 1] + t * (cumulative[k] - cumulative[k - 1]),
            centres[k - 1].1 + t * (centres[k].1 - centres[k - 1].1),
        )
    };
    let mut s_of = Vec::with_capacity(n);
    let mut width2 = 0.0;
    for (&x, &y) in u.iter().zip(&w) {
        let (sx, wc) = along(x);
        s_of.push(sx);
        width2 += (y - wc).powi(2);
    }
    let s0 = s_of.iter().cloned().fold(f64::INFINITY, f64::min);
    for x in &mut s_of {
        *x -= s0;
    }
    let length = s_of.iter().cloned().fold(0.0, f64::max);
    (s_of, length, (width2 / n as f64).sqrt())
}

/// The return map of the section points (z, v) (see the module's doc).
pub fn return_map(z: &[f64], v: &[f64]) -> Result<ReturnMap, ReturnMapError> {
    let n = z.len();
    if v.len() != n {
        return Err(AnalysisError::Input(format!(
            "return map: {} z values and {} v values",
            n,
            v.len()
        ))
        .into());
    }
    if n < 100 {
        return Err(AnalysisError::TooShort {
            needed: 100,
            got: n,
            what: "section points for a return map".into(),
        }
        .into());
    }
    if let Some(x) = z.iter().chain(v).find(|x| !x.is_finite()) {
        return Err(AnalysisError::Input(format!("a value is {x}")).into());
    }
    let stats = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / n as f64;
        (
            m,
            (x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n as f64).sqrt(),
        )
    };
    let ((mz, sz), (mv, sv)) = (stats(z), stats(v));
    if super::is_constant(z) {
        return Err(AnalysisError::Degenerate(
            "return map: the section is a point (z constant to 1e-9)".into(),
        )
        .into());
    }
    // A section with no spread in v (or in z) is a segment along the other axis.
    let sv = if super::is_constant(v) { 1.0 } else { sv };
    let a: Vec<f64> = z.iter().map(|x| (x - mz) / sz).collect();
    let b: Vec<f64> = v.iter().map(|x| (x - mv) / sv).collect();
    // The direction over which the section is most nearly a graph: each axis scaled by its
    // standard deviation, so the principal axes of the covariance would be the diagonals
    // whatever the shape; instead, try directions and keep the thinnest arc.
    let (mut s_of, mut length, mut width) = (Vec::new(), 0.0f64, f64::INFINITY);
    for k in 0..DIRECTIONS {
        let theta = std::f64::consts::PI * k as f64 / DIRECTIONS as f64;
        let (sk, lk, wk) = arc(&a, &b, theta);
        if lk > 0.0 && wk / lk < width / length.max(f64::MIN_POSITIVE) {
            (s_of, length, width) = (sk, lk, wk);
        }
    }
    if !(length > 0.0) || width > THIN * length {
        return Err(ReturnMapError::NotThinArc {
            relative_width: width / length.max(f64::MIN_POSITIVE),
        });
    }
    let (x, y) = (&s_of[..n - 1], &s_of[1..]);
    let (_, s_sd) = stats(&s_of);
    // Leave-one-out cross-validation over the bandwidths.
    let mut best: Option<(f64, f64)> = None;
    for &frac in &BANDWIDTHS {
        let h = frac * length;
        let mut e2 = 0.0;
        let mut used = 0usize;
        for i in 0..x.len() {
            if let Some((g, _)) = local_linear(x, y, x[i], h, Some(i)) {
                e2 += (g - y[i]).powi(2);
                used += 1;
            }
        }
        if used * 10 < x.len() * 9 {
            continue; // too narrow: a tenth of the points have no neighbours
        }
        let e = (e2 / used as f64).sqrt() / s_sd;
        if best.is_none_or(|b| e < b.1) {
            best = Some((frac, e));
        }
    }
    let (bandwidth, cv_error) = best.ok_or_else(|| {
        AnalysisError::Degenerate("return map: no bandwidth fits a map to the points".into())
    })?;
    let h = bandwidth * length;
    let slope_at = |p: f64| local_linear(x, y, p, h, None).map(|(_, g1)| g1.abs().max(1e-300).ln());
    let logs: Vec<f64> = x.iter().filter_map(|&p| slope_at(p)).collect();
    let exponent_data = logs.iter().sum::<f64>() / logs.len().max(1) as f64;
    // Iterated alone: orbits of g of up to SEGMENT steps from every SEGMENT-th data point,
    // each ended where it leaves the arc (the fit overshoots the arc's ends by its smoothing,
    // and an orbit held at an end by clamping would sit on an unstable fixed point there).
    let (mut total, mut steps) = (0.0, 0usize);
    for start in (0..x.len()).step_by(SEGMENT) {
        let mut p = x[start];
        for _ in 0..SEGMENT {
            match local_linear(x, y, p, h, None) {
                Some((next, g1)) if (0.0..=length).contains(&next) => {
                    total += g1.abs().max(1e-300).ln();
                    steps += 1;
                    p = next;
                }
                _ => break,
            }
        }
    }
    Ok(ReturnMap {
        s: s_of,
        length,
        width,
        bandwidth,
        cv_error,
        exponent_data,
        exponent_iterated: if steps > 0 {
            total / steps as f64
        } else {
            f64::NAN
        },
        iterated_steps: steps,
    })
}

#[cfg(test)]
mod tests {
    //! The local-linear fit by hand: exact on a line at any bandwidth, blind to the left-out
    //! point and to points beyond 4 bandwidths, moved by an outlier within them, and refusing
    //! points that cannot fix a line. Catches a wrong weighted sum, the leave-one-out or the
    //! kernel's cut not applied, and a determinant test of the wrong sign.
    use super::*;

    #[test]
    fn the_local_linear_fit() {
        let x: Vec<f64> = (0..21).map(|i| i as f64 * 0.1).collect();
        let mut y: Vec<f64> = x.iter().map(|&x| 2.0 + 3.0 * x).collect();
        for h in [0.15, 0.5, 3.0] {
            let (value, slope) = local_linear(&x, &y, 0.73, h, None).unwrap();
            assert!((value - (2.0 + 3.0 * 0.73)).abs() < 1e-12 && (slope - 3.0).abs() < 1e-11);
        }
        // An outlier at index 10 (x = 1): left out, the fit is the line; kept, it is not.
        y[10] += 5.0;
        let (value, _) = local_linear(&x, &y, 0.9, 0.2, Some(10)).unwrap();
        assert!((value - (2.0 + 3.0 * 0.9)).abs() < 1e-12, "{value}");
        let (value, _) = local_linear(&x, &y, 0.9, 0.2, None).unwrap();
        assert!((value - (2.0 + 3.0 * 0.9)).abs() > 0.1, "{value}");
        // More than 4 bandwidths away (|1 − 0.3| = 0.7 > 4 · 0.15): no effect.
        let (value, _) = local_linear(&x, &y, 0.3, 0.15, None).unwrap();
        assert!((value - (2.0 + 3.0 * 0.3)).abs() < 1e-12, "{value}");
        // Points all at one x cannot fix a line, nor points all beyond the kernel.
        assert!(local_linear(&[1.0; 5], &[1.0, 2.0, 3.0, 4.0, 5.0], 1.0, 0.1, None).is_none());
        assert!(local_linear(&x, &y, 10.0, 0.1, None).is_none());
    }
}

//! Stroboscopic Poincaré section (paper Figs. 3–7 b): (z, ż) sampled at t₀ + nT, T = 1/f.
//!
//! Interpolation between output samples: cubic Hermite when the derivative column is given
//! (error ≤ h⁴ max|z⁗| / 384 for sample spacing h), otherwise linear (error ≤ h² max|z''| / 8);
//! ż at the section is the Hermite derivative, or the finite difference of the two samples.
//! The error estimate is reported, with the fourth (or second) differences of the data
//! standing in for the derivatives.
//!
//! Verdict: period-k if every point lies within `tol` of the trajectory's range (in each
//! coordinate) of the first point of its class n mod k (smallest k ≤ 16), or if its points
//! form k clusters visited in turn, each within 5 % of the range and told apart
//! (`noisy_period`); otherwise the section points' correlation dimension between 2 % and
//! 8 % of their diameter says a curve (0.6 < D < 1.4) or a cloud (D ≥ 1.4); with fewer than
//! 50 points, undecided. A curve is closed (a torus) or open (an arc or a folded curve: a
//! strange attractor's section), told apart by whether it encloses a hole ([`curve_shape`],
//! issue 16 item 4).

use crate::analysis::AnalysisError;
use serde::Serialize;

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SectionVerdict {
    /// `jitter`: largest deviation of a point from its cluster's mean, as a fraction of the
    /// trajectory's range in that coordinate (0 for a section that repeats within `tol`).
    Periodic {
        period: usize,
        #[serde(default)]
        jitter: f64,
    },
    ClosedCurve {
        dimension: f64,
    },
    /// A curve that encloses no hole: an open arc or a folded curve, the section of a strange
    /// attractor (Hénon's, the Rössler return map), not of a torus. `hole`: the largest region
    /// it encloses, fraction of its bounding box (< [`MIN_HOLE`]).
    OpenCurve {
        dimension: f64,
        hole: f64,
        #[serde(default)]
        scattered: usize,
    },
    Cloud {
        dimension: f64,
    },
    Undecided {
        reason: String,
    },
}

#[derive(Clone, Debug, Serialize)]
pub struct Section {
    pub t: Vec<f64>,
    pub z: Vec<f64>,
    pub z_dot: Vec<f64>,
    /// Estimated interpolation error bound on z, data units.
    pub interpolation_error: f64,
    pub verdict: SectionVerdict,
}

/// The section of (t, z[, ż]) at t₀ + nT for all n inside the data.
pub fn section(
    t: &[f64],
    z: &[f64],
    z_dot: Option<&[f64]>,
    period: f64,
    t0: f64,
    tol: f64,
) -> Result<Section, AnalysisError> {
    let n = t.len();
    if n != z.len() || z_dot.is_some_and(|v| v.len() != n) {
        return Err(AnalysisError::Input(
            "time, position and velocity columns differ in length".into(),
        ));
    }
    if n < 4 {
        return Err(AnalysisError::TooShort {
            needed: 4,
            got: n,
            what: "a Poincaré section".into(),
        });
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(AnalysisError::Input(format!(
            "the period must be finite and > 0, got {period}"
        )));
    }
    if let Some(k) = (1..n).find(|&k| !(t[k] > t[k - 1])) {
        return Err(AnalysisError::Input(format!(
            "times must increase strictly (row {} after {})",
            k + 1,
            k
        )));
    }
    let mut out_t = Vec::new();
    let mut out_z = Vec::new();
    let mut out_v = Vec::new();
    let mut k = 0usize;
    let first = ((t[0] - t0) / period).ceil().max(0.0) as i64;
    let mut m = first;
    loop {
        let ts = t0 + m as f64 * period;
        if ts > t[n - 1] {
            break;
        }
        while k + 1 < n && t[k + 1] < ts {
            k += 1;
        }
        if k + 1 >= n {
            break;
        }
        let (zs, vs) = interpolate(
            (t[k], z[k], z_dot.map(|v| v[k])),
            (t[k + 1], z[k + 1], z_dot.map(|v| v[k + 1])),
            ts,
        );
        out_t.push(ts);
        out_z.push(zs);
        out_v.push(vs);
        m += 1;
    }
    let interpolation_error = if z_dot.is_some() {
        let d4 = (2..n - 2)
            .map(|i| (z[i - 2] - 4.0 * z[i - 1] + 6.0 * z[i] - 4.0 * z[i + 1] + z[i + 2]).abs())
            .fold(0.0, f64::max);
        d4 / 384.0
    } else {
        let d2 = (1..n - 1)
            .map(|i| (z[i - 1] - 2.0 * z[i] + z[i + 1]).abs())
            .fold(0.0, f64::max);
        d2 / 8.0
    };
    let zr = range(z).max(f64::MIN_POSITIVE);
    let vr = match z_dot {
        Some(v) => range(v),
        None => range(&out_v),
    }
    .max(f64::MIN_POSITIVE);
    let verdict = verdict(&out_z, &out_v, zr, vr, tol);
    Ok(Section {
        t: out_t,
        z: out_z,
        z_dot: out_v,
        interpolation_error,
        verdict,
    })
}

/// (z, ż) at `ts` between the samples a = (t, z, ż) and b, t_a < ts ≤ t_b: cubic Hermite when
/// both carry ż, linear otherwise (module doc). The compact record of a run computes its
/// sections with this, online, from the same samples.
pub fn interpolate(a: (f64, f64, Option<f64>), b: (f64, f64, Option<f64>), ts: f64) -> (f64, f64) {
    let (ta, za, va) = a;
    let (tb, zb, vb) = b;
    let dt = tb - ta;
    let s = (ts - ta) / dt;
    match (va, vb) {
        (Some(va), Some(vb)) => {
            let (h00, h10, h01, h11) = (
                2.0 * s.powi(3) - 3.0 * s * s + 1.0,
                s.powi(3) - 2.0 * s * s + s,
                -2.0 * s.powi(3) + 3.0 * s * s,
                s.powi(3) - s * s,
            );
            let (d00, d10, d01, d11) = (
                6.0 * s * s - 6.0 * s,
                3.0 * s * s - 4.0 * s + 1.0,
                -6.0 * s * s + 6.0 * s,
                3.0 * s * s - 2.0 * s,
            );
            (
                h00 * za + h10 * dt * va + h01 * zb + h11 * dt * vb,
                (d00 * za + d10 * dt * va + d01 * zb + d11 * dt * vb) / dt,
            )
        }
        _ => (za + s * (zb - za), (zb - za) / dt),
    }
}

/// The verdict on section points (z, ż), with `zr`, `vr` the trajectory's ranges in each
/// coordinate and `tol` the periodicity tolerance as a fraction of them (module doc).
pub fn verdict(z: &[f64], v: &[f64], zr: f64, vr: f64, tol: f64) -> SectionVerdict {
    let n = z.len();
    if n < MIN_POINTS {
        return SectionVerdict::Undecided {
            reason: format!("too short: {n} section points, needs {MIN_POINTS}"),
        };
    }
    for k in 1..=16.min(n / 3) {
        // Every point against the first of its class, not against the point k before it: a
        // torus near k-periodic locking moves a little along its loop every k returns and
        // passes the local test, while over the window it fills the loop (the 8-Hz bed at
        // 196.83 s: 1495 points, within 1 % after 15 returns, spread over 15 % in all).
        let repeats = (k..n)
            .all(|i| (z[i] - z[i % k]).abs() <= tol * zr && (v[i] - v[i % k]).abs() <= tol * vr);
        if repeats {
            return SectionVerdict::Periodic {
                period: k,
                jitter: 0.0,
            };
        }
    }
    if let Some((period, jitter)) = noisy_period(z, v, zr, vr) {
        return SectionVerdict::Periodic { period, jitter };
    }
    if n < 50 {
        return SectionVerdict::Undecided { reason: format!("not periodic (period ≤ 16), and {n} section points are too few to tell a curve from a cloud") };
    }
    // Correlation dimension of the section points, normalised by their own ranges.
    let (zs, vs) = (range(z), range(v));
    let pts: Vec<(f64, f64)> = z
        .iter()
        .zip(v)
        .map(|(a, b)| (a / zs.max(f64::MIN_POSITIVE), b / vs.max(f64::MIN_POSITIVE)))
        .collect();
    let (r1, r2) = (0.02, 0.08);
    let (mut c1, mut c2) = (0u64, 0u64);
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            let d = (pts[i].0 - pts[j].0).abs().max((pts[i].1 - pts[j].1).abs());
            c1 += (d < r1) as u64;
            c2 += (d < r2) as u64;
        }
    }
    if c1 == 0 {
        return SectionVerdict::Undecided {
            reason: "section points too sparse at 2 % of their diameter".into(),
        };
    }
    let dimension = (c2 as f64 / c1 as f64).ln() / (r2 / r1).ln();
    if dimension < 1.4 && dimension > 0.6 {
        let shape = curve_shape(&pts);
        if shape.hole >= MIN_HOLE {
            SectionVerdict::ClosedCurve { dimension }
        } else {
            SectionVerdict::OpenCurve {
                dimension,
                hole: shape.hole,
                scattered: shape.scattered,
            }
        }
    } else if dimension >= 1.4 {
        SectionVerdict::Cloud { dimension }
    } else {
        SectionVerdict::Undecided {
            reason: format!(
                "correlation dimension {dimension:.2}: clustered but not periodic within tolerance"
            ),
        }
    }
}

/// A curve is closed when it encloses a hole of at least this fraction of its bounding box
/// (normalised units). Measured (`tests/section_shape.rs`, `gaps`): the torus of
/// `systems::quasi_periodic` encloses 0.77 of its box (300 points of it 0.70, with noise of
/// 1 % of its range 0.57); Hénon's attractor at most 0.017 (100–4000 points), the Rössler
/// return map 0. A limit: a thin lens-shaped loop reads as open (the section every two periods
/// of a period-2 motion whose phase is modulated by ±1.2 rad encloses 0.024 of its box).
pub const MIN_HOLE: f64 = 0.05;

/// What [`curve_shape`] finds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveShape {
    /// The largest empty region the points enclose, fraction of their bounding box.
    pub hole: f64,
    /// Points left out as scattered: their nearest neighbour lies farther than
    /// [`SCATTER_FACTOR`] median nearest-neighbour distances away.
    pub scattered: usize,
    /// Cells per side of the grid the curve was drawn on.
    pub grid: usize,
}

/// Scattered points ([`curve_shape`]): nearest neighbour beyond this many median
/// nearest-neighbour distances.
pub const SCATTER_FACTOR: f64 = 5.0;

/// Whether points lying on a curve (coordinates normalised by their ranges) enclose a hole,
/// as a closed loop does and an arc or a folded curve does not. The points (scattered ones
/// left out) are drawn on a grid whose cell is the 95th-percentile edge of their Euclidean
/// minimum spanning tree (so that neighbours along the curve fall in touching cells, however
/// noisy or sparse it is), each cell grown by one; the empty cells not reachable from the
/// border are the holes. O(n²) time for the tree (Prim), O(n) memory.
pub fn curve_shape(points: &[(f64, f64)]) -> CurveShape {
    let d = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    let none = |scattered| CurveShape {
        hole: 0.0,
        scattered,
        grid: 0,
    };
    let n = points.len();
    if n < 3 {
        return none(0);
    }
    let nearest: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i)
                .map(|j| d(points[i], points[j]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut sorted = nearest.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let median = sorted[n / 2];
    let kept: Vec<(f64, f64)> = (0..n)
        .filter(|&i| nearest[i] <= SCATTER_FACTOR * median)
        .map(|i| points[i])
        .collect();
    let scattered = n - kept.len();
    let m = kept.len();
    if m < 3 {
        return none(scattered);
    }
    // Prim's tree on the complete graph: its edge lengths.
    let mut in_tree = vec![false; m];
    let mut best = vec![f64::INFINITY; m];
    best[0] = 0.0;
    let mut edges = Vec::with_capacity(m - 1);
    for k in 0..m {
        let u = (0..m)
            .filter(|&i| !in_tree[i])
            .min_by(|&a, &b| best[a].total_cmp(&best[b]))
            .expect("a point is left");
        in_tree[u] = true;
        if k > 0 {
            edges.push(best[u]);
        }
        for v in 0..m {
            if !in_tree[v] {
                best[v] = best[v].min(d(kept[u], kept[v]));
            }
        }
    }
    edges.sort_by(|x, y| x.total_cmp(y));
    let edge = edges[(edges.len() * 95 / 100).min(edges.len() - 1)];
    let (lo0, hi0, lo1, hi1) = kept.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, e), p| (a.min(p.0), b.max(p.0), c.min(p.1), e.max(p.1)),
    );
    let side = (hi0 - lo0).max(hi1 - lo1).max(f64::MIN_POSITIVE);
    // Two border cells around the drawing, so the outside is connected.
    let g = ((side / edge.max(side / 400.0)).ceil() as usize).clamp(1, 400) + 4;
    let cell = side / (g - 4) as f64;
    let mut full = vec![false; g * g];
    for p in &kept {
        let i = (((p.0 - lo0) / cell) as usize).min(g - 5) + 2;
        let j = (((p.1 - lo1) / cell) as usize).min(g - 5) + 2;
        for (di, dj) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))) {
            full[(i + di - 1) * g + (j + dj - 1)] = true;
        }
    }
    // Flood the empty cells from the border; what stays dry is enclosed.
    let mut wet = vec![false; g * g];
    let mut stack: Vec<usize> = (0..g)
        .flat_map(|k| [k, (g - 1) * g + k, k * g, k * g + g - 1])
        .collect();
    while let Some(c) = stack.pop() {
        if wet[c] || full[c] {
            continue;
        }
        wet[c] = true;
        let (i, j) = (c / g, c % g);
        if i > 0 {
            stack.push(c - g);
        }
        if i + 1 < g {
            stack.push(c + g);
        }
        if j > 0 {
            stack.push(c - 1);
        }
        if j + 1 < g {
            stack.push(c + 1);
        }
    }
    // The largest enclosed region, by a second flood over the dry empty cells.
    let mut seen = vec![false; g * g];
    let mut largest = 0usize;
    for start in 0..g * g {
        if full[start] || wet[start] || seen[start] {
            continue;
        }
        let mut size = 0;
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            if seen[c] || full[c] || wet[c] {
                continue;
            }
            seen[c] = true;
            size += 1;
            let (i, j) = (c / g, c % g);
            for (ok, next) in [
                (i > 0, c.wrapping_sub(g)),
                (i + 1 < g, c + g),
                (j > 0, c.wrapping_sub(1)),
                (j + 1 < g, c + 1),
            ] {
                if ok {
                    stack.push(next);
                }
            }
        }
        largest = largest.max(size);
    }
    let boxed = ((hi0 - lo0) / cell).max(1.0) * ((hi1 - lo1) / cell).max(1.0);
    CurveShape {
        hole: largest as f64 / boxed,
        scattered,
        grid: g,
    }
}

/// Fewest section points for any verdict: the smallest window at which the known systems of
/// `tests/regime.rs` are all classified right or left undecided (a period-2 signal reads as
/// period-1 with 4 points, rightly from 8; `smallest_windows` there measures it).
pub const MIN_POINTS: usize = 8;

/// Largest jitter of a noisy period-k section, fraction of the trajectory's range.
pub const CLUSTER_TOLERANCE: f64 = 0.05;

/// Period-k within noise: the points n ≡ r (mod k) stay within [`CLUSTER_TOLERANCE`] of their
/// class mean (in units of the trajectory's range), and the k means lie at least four jitters
/// apart, so that the k clusters are told apart (smallest such k ≤ 16, from 3k points on).
/// A granular bed's period-2 (paper §4.2, 10 Hz) repeats to a few tenths of a mm, not exactly.
fn noisy_period(z: &[f64], v: &[f64], zr: f64, vr: f64) -> Option<(usize, f64)> {
    let n = z.len();
    for k in 1..=16.min(n / 3) {
        let mean = |x: &[f64], r: usize| {
            let c: Vec<f64> = x.iter().skip(r).step_by(k).copied().collect();
            c.iter().sum::<f64>() / c.len() as f64
        };
        let means: Vec<(f64, f64)> = (0..k).map(|r| (mean(z, r) / zr, mean(v, r) / vr)).collect();
        let jitter = (0..n)
            .map(|i| {
                let (mz, mv) = means[i % k];
                (z[i] / zr - mz).abs().max((v[i] / vr - mv).abs())
            })
            .fold(0.0, f64::max);
        if jitter > CLUSTER_TOLERANCE {
            continue;
        }
        let apart = (0..k)
            .flat_map(|a| (a + 1..k).map(move |b| (a, b)))
            .map(|(a, b)| {
                (means[a].0 - means[b].0)
                    .abs()
                    .max((means[a].1 - means[b].1).abs())
            })
            .fold(f64::INFINITY, f64::min);
        if k == 1 || apart >= 4.0 * jitter {
            return Some((k, jitter));
        }
    }
    None
}

fn range(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().cloned().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    //! The interpolation between two samples is exact where its error bound (module doc) is
    //! zero: cubic Hermite on a cubic with its derivative, linear on a line, both in value and
    //! derivative at any time between the samples and at the samples themselves. Catches a
    //! wrong basis polynomial or derivative coefficient, a lost factor of the spacing, and the
    //! two rules swapped.
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn hermite_is_exact_on_cubics_and_linear_on_lines(
            c in prop::array::uniform4(-3.0f64..3.0),
            ta in -2.0f64..2.0, h in 0.05f64..1.5, s in 0.0f64..=1.0,
        ) {
            let tb = ta + h;
            let ts = ta + s * h;
            let z = |t: f64| c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t;
            let dz = |t: f64| c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t * t;
            let (zi, vi) = interpolate((ta, z(ta), Some(dz(ta))), (tb, z(tb), Some(dz(tb))), ts);
            let scale = 1.0 + c.iter().map(|x| x.abs()).sum::<f64>() * 30.0;
            prop_assert!((zi - z(ts)).abs() < 1e-11 * scale, "z {} vs {}", zi, z(ts));
            prop_assert!((vi - dz(ts)).abs() < 1e-9 * scale / h, "ż {} vs {}", vi, dz(ts));
            // Without the derivative column: linear, exact on the line c0 + c1 t, with the
            // two samples' difference quotient as ż.
            let line = |t: f64| c[0] + c[1] * t;
            let (zl, vl) = interpolate((ta, line(ta), None), (tb, line(tb), None), ts);
            prop_assert!((zl - line(ts)).abs() < 1e-12 * scale);
            prop_assert!((vl - c[1]).abs() < 1e-11 * scale / h);
        }
    }

    #[test]
    fn hermite_uses_the_derivatives() {
        // z = 0 at both samples and ż = 1 at both, h = 1: z(s) = h10 + h11 = 2s³ − 3s² + s,
        // 0 at s = ½ with derivative 6s² − 6s + 1 = −½, and 0.09375 at s = ¼.
        let (z, v) = interpolate((0.0, 0.0, Some(1.0)), (1.0, 0.0, Some(1.0)), 0.5);
        assert!(z.abs() < 1e-15 && (v + 0.5).abs() < 1e-15, "{z} {v}");
        let (z, _) = interpolate((0.0, 0.0, Some(1.0)), (1.0, 0.0, Some(1.0)), 0.25);
        assert!((z - 0.09375).abs() < 1e-15, "{z}");
        // One sample without its derivative: the linear rule.
        let (z, v) = interpolate((0.0, 1.0, Some(5.0)), (2.0, 3.0, None), 0.5);
        assert_eq!((z, v), (1.5, 1.0));
    }

    /// The periodic branch of [`verdict`] at its bounds: 7 points are too few and 8 enough;
    /// a point exactly `tol` of the range from its class's first still repeats; clusters whose
    /// jitter is exactly [`CLUSTER_TOLERANCE`] are a noisy period with that jitter; fewer than
    /// 50 points that are not periodic stay undecided. Catches each bound compared the wrong
    /// way and the jitter reported of the wrong points.
    #[test]
    fn the_periodic_verdicts_at_their_bounds() {
        let period = |v: &SectionVerdict| match v {
            SectionVerdict::Periodic { period, jitter } => Some((*period, *jitter)),
            _ => None,
        };
        let flat = [0.0; 8];
        assert!(matches!(
            verdict(&flat[..7], &flat[..7], 1.0, 1.0, 0.02),
            SectionVerdict::Undecided { .. }
        ));
        assert_eq!(
            period(&verdict(&flat, &flat, 1.0, 1.0, 0.02)),
            Some((1, 0.0))
        );
        // 0 and 0.25 in turn: period 1 within a tolerance of exactly 0.25 of the range, else 2.
        let z: Vec<f64> = (0..12).map(|i| 0.25 * (i % 2) as f64).collect();
        assert_eq!(
            period(&verdict(&z, &[0.0; 12], 1.0, 1.0, 0.25)),
            Some((1, 0.0))
        );
        assert_eq!(
            period(&verdict(&z, &[0.0; 12], 1.0, 1.0, 0.24)),
            Some((2, 0.0))
        );
        // Two clusters, 0 ± 1 and 100 ± 1, in a range of 20: a jitter of 1/20 = 0.05 exactly,
        // the means 5 ranges apart (≥ 4 jitters).
        // The deviations within each class sum to 0 and repeat with no period ≤ 4.
        let deviation = [
            [1.0, -1.0, -0.5, 0.5, 0.25, -0.25],
            [0.5, -0.5, 1.0, -1.0, -0.25, 0.25],
        ];
        let z: Vec<f64> = (0..12)
            .map(|i| 100.0 * (i % 2) as f64 + deviation[i % 2][i / 2])
            .collect();
        let (k, jitter) = period(&verdict(&z, &[0.0; 12], 20.0, 1.0, 1e-3)).unwrap();
        assert_eq!((k, jitter), (2, 0.05));
        // Neither periodic nor 50 points: too few to tell a curve from a cloud.
        let spread: Vec<f64> = (0..49).map(|i| (i as f64 * 0.618).fract()).collect();
        match verdict(
            &spread,
            &spread.iter().map(|x| x * x).collect::<Vec<_>>(),
            1.0,
            1.0,
            0.02,
        ) {
            SectionVerdict::Undecided { reason } => {
                assert!(reason.contains("49 section points"), "{reason}")
            }
            other => panic!("{other:?}"),
        }
    }
}

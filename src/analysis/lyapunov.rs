//! Kantz's maximal Lyapunov exponent with TISEAN `lyap_k` conventions (SPEC §5), and a fit
//! kept separate from the curves.
//!
//! Curves: rescaled data; for each ε and m the reference points i < N − S_max − (M−1)τ;
//! neighbours j in the same range with |i − j| > t and Euclidean distance ≤ ε in m
//! dimensions; a reference point with neighbours contributes ½ ln ⟨d²(Δn)⟩ over them (zero
//! distances dropped) and S(Δn) is the average over contributing points. S is in rescaled
//! units (add ln(max − min) for data units).
//!
//! Fit (pdamp's, TISEAN has none): in each curve the local slope of S is taken by least
//! squares over a window of w = max(3, (S_max+1)/10) points; the scaling region is the
//! longest run of at least max(4, (S_max+1)/10) local slopes that stay within ±15 % of their
//! mean; the curve's exponent is the least-squares slope of S over that region. A curve's
//! exponent counts as positive only if S rises by at least 1 nat across its region. The
//! verdict:
//! - `positive exponent` when at least half of the curves, and at least two (or the only
//!   one), have positive exponents that agree within 30 % of their median: λ is the median, its uncertainty the spread
//!   (standard deviation over curves) plus the mean fit error;
//! - `no positive exponent` when S does not rise by 1 nat over Δn = 1..S_max in any curve
//!   (periodic, quasi-periodic: neighbours do not separate);
//! - `no linear scaling region` when S rises but no region of constant slope exists, or the
//!   curves disagree (noise, too short a series, ε or m ill chosen: SPEC §5's DEM caution);
//! - `too short` when fewer than 10 reference points find neighbours.

use crate::analysis::boxgrid::BoxGrid;
use crate::analysis::series::{check_embedding, rescale};
use crate::analysis::{slope, AnalysisError};
use serde::Serialize;

#[derive(Clone, Debug)]
pub struct KantzParams {
    pub min_dim: usize,
    pub max_dim: usize,
    pub delay: usize,
    /// Smallest ε in data units [default: range/1000].
    pub eps_min: Option<f64>,
    /// Largest ε in data units [default: range/100].
    pub eps_max: Option<f64>,
    pub eps_count: usize,
    /// S_max: largest Δn.
    pub steps: usize,
    pub theiler: usize,
    /// At most this many reference points [default: all].
    pub reference_points: Option<usize>,
}

impl Default for KantzParams {
    fn default() -> Self {
        KantzParams {
            min_dim: 2,
            max_dim: 2,
            delay: 1,
            eps_min: None,
            eps_max: None,
            eps_count: 5,
            steps: 50,
            theiler: 0,
            reference_points: None,
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    /// ε in data units.
    pub eps: f64,
    pub dim: usize,
    /// S(Δn), Δn = 0..=S_max (NaN where no point contributes).
    pub s: Vec<f64>,
    /// Contributing reference points at each Δn.
    pub count: Vec<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    PositiveExponent,
    NoPositiveExponent,
    NoLinearScalingRegion,
    TooShort,
}

impl Verdict {
    pub fn describe(self) -> &'static str {
        match self {
            Verdict::PositiveExponent => "positive exponent",
            Verdict::NoPositiveExponent => "no positive exponent",
            Verdict::NoLinearScalingRegion => "no linear scaling region",
            Verdict::TooShort => "too short",
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct CurveFit {
    pub eps: f64,
    pub dim: usize,
    /// Scaling region [from, to] in Δn, if one was found.
    pub region: Option<(usize, usize)>,
    pub slope_per_sample: f64,
    pub slope_error: f64,
    /// Rise of S across the region, nats.
    pub rise: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct KantzFit {
    pub verdict: Verdict,
    /// λ per sample, only with a positive-exponent verdict.
    pub lambda_per_sample: Option<f64>,
    pub uncertainty_per_sample: Option<f64>,
    pub curves: Vec<CurveFit>,
    pub reason: String,
}

pub fn kantz_curves(data: &[f64], p: &KantzParams) -> Result<Vec<Curve>, AnalysisError> {
    if p.min_dim < 2 || p.max_dim < p.min_dim {
        return Err(AnalysisError::Input(format!(
            "need 2 ≤ -m/--dim ≤ -M/--max-dim (as TISEAN lyap_k), got {} and {}",
            p.min_dim, p.max_dim
        )));
    }
    if p.eps_count == 0 {
        return Err(AnalysisError::Input(
            "the number of ε values must be at least 1".into(),
        ));
    }
    check_embedding(
        data.len(),
        p.max_dim,
        p.delay,
        p.steps,
        "the Kantz exponent",
    )?;
    let r = rescale(data)?;
    let x = &r.values;
    let (tau, smax, mmax) = (p.delay, p.steps, p.max_dim);
    let mut e0 = p.eps_min.map(|e| e / r.range).unwrap_or(1e-3);
    let mut e1 = p.eps_max.map(|e| e / r.range).unwrap_or(1e-2);
    for (name, e) in [("-r/--eps-min", e0), ("-R/--eps-max", e1)] {
        if !(e.is_finite() && e > 0.0) {
            return Err(AnalysisError::Input(format!(
                "{name} must be a finite number > 0"
            )));
        }
    }
    let mut count = p.eps_count;
    if e0 >= e1 {
        e1 = e0;
        count = 1;
    }
    e0 = e0.min(e1);
    let factor = if count == 1 {
        1.0
    } else {
        (e1 / e0).powf(1.0 / (count - 1) as f64)
    };
    let blength = x.len() - (mmax - 1) * tau - smax;
    let n_ref = p.reference_points.map_or(blength, |n| n.min(blength));
    let ndim = mmax - 1; // dims 2..=mmax stored at index m-2
                         // 1024² boxes (TISEAN uses 128²): at ε = range/1000 far fewer wrapped-in candidates.
    let mut grid = BoxGrid::new(10);
    let mut found: Vec<Vec<usize>> = vec![Vec::new(); ndim];
    let mut sum = vec![0.0f64; smax + 1];
    let mut hits = vec![0usize; smax + 1];
    let mut diff = vec![0.0f64; smax + 1 + (mmax - 1) * tau];
    let mut d2 = vec![0.0f64; smax + 1];
    let mut out = Vec::new();
    for l in 0..count {
        let eps = e0 * factor.powi(l as i32);
        let eps2 = eps * eps;
        grid.fill(eps, blength, |j| (x[j], x[j + tau]));
        let mut lyap = vec![vec![0.0f64; smax + 1]; ndim];
        let mut cnt = vec![vec![0usize; smax + 1]; ndim];
        for act in 0..n_ref {
            found.iter_mut().for_each(|f| f.clear());
            grid.for_each_near(x[act], x[act + tau], |j| {
                if act.abs_diff(j) <= p.theiler {
                    return;
                }
                let mut dx = (x[act] - x[j]).powi(2);
                if dx > eps2 {
                    return;
                }
                for k in 1..mmax {
                    dx += (x[act + k * tau] - x[j + k * tau]).powi(2);
                    if dx > eps2 {
                        break;
                    }
                    found[k - 1].push(j);
                }
            });
            for d in (p.min_dim - 2)..ndim {
                if found[d].is_empty() {
                    continue;
                }
                let m = d + 2;
                sum.iter_mut().for_each(|s| *s = 0.0);
                hits.iter_mut().for_each(|h| *h = 0);
                for &j in &found[d] {
                    // 1-D squared differences along both trajectories, once per neighbour;
                    // d²(Δn) is their sum at stride τ, accumulated k-outer so that the Δn are
                    // independent (vectorised) while each d² is still summed in k order.
                    let span = smax + 1 + (m - 1) * tau;
                    for (i, v) in diff[..span].iter_mut().enumerate() {
                        *v = (x[act + i] - x[j + i]).powi(2);
                    }
                    d2.copy_from_slice(&diff[..=smax]);
                    for k in 1..m {
                        for (acc, v) in d2.iter_mut().zip(&diff[k * tau..k * tau + smax + 1]) {
                            *acc += v;
                        }
                    }
                    // Zero distances are dropped (SPEC §5): adding them to the sum is exact,
                    // only the count must skip them.
                    for dn in 0..=smax {
                        sum[dn] += d2[dn];
                        hits[dn] += (d2[dn] > 0.0) as usize;
                    }
                }
                for dn in 0..=smax {
                    if hits[dn] > 0 {
                        cnt[d][dn] += 1;
                        lyap[d][dn] += 0.5 * (sum[dn] / hits[dn] as f64).ln();
                    }
                }
            }
        }
        for d in (p.min_dim - 2)..ndim {
            let s = (0..=smax)
                .map(|dn| {
                    if cnt[d][dn] > 0 {
                        lyap[d][dn] / cnt[d][dn] as f64
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            out.push(Curve {
                eps: eps * r.range,
                dim: d + 2,
                s,
                count: cnt[d].clone(),
            });
        }
    }
    Ok(out)
}

fn fit_curve(c: &Curve) -> CurveFit {
    let n = c.s.len();
    let w = 3.max(n / 10);
    let min_run = 4.max(n / 10);
    let none = CurveFit {
        eps: c.eps,
        dim: c.dim,
        region: None,
        slope_per_sample: f64::NAN,
        slope_error: f64::NAN,
        rise: 0.0,
    };
    if c.s.iter().any(|v| !v.is_finite()) || n < w + min_run {
        return none;
    }
    let idx: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let local: Vec<f64> = (0..=n - w)
        .map(|a| slope(&idx[a..a + w], &c.s[a..a + w]).0)
        .collect();
    let mut best: Option<(usize, usize)> = None;
    for a in 0..local.len() {
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
        for b in a..local.len() {
            lo = lo.min(local[b]);
            hi = hi.max(local[b]);
            sum += local[b];
            let mean = sum / (b - a + 1) as f64;
            if hi - lo > 0.3 * mean.abs() {
                break;
            }
            if b + 1 - a >= min_run && best.is_none_or(|(p, q)| b - a > q - p) {
                best = Some((a, b));
            }
        }
    }
    match best {
        None => none,
        Some((a, b)) => {
            let (from, to) = (a, b + w - 1);
            let (s, se) = slope(&idx[from..=to], &c.s[from..=to]);
            CurveFit {
                eps: c.eps,
                dim: c.dim,
                region: Some((from, to)),
                slope_per_sample: s,
                slope_error: se,
                rise: s * (to - from) as f64,
            }
        }
    }
}

/// Choose the scaling region and give the verdict (module doc).
pub fn fit(curves: &[Curve]) -> KantzFit {
    let usable: Vec<&Curve> = curves
        .iter()
        .filter(|c| c.count.first().copied().unwrap_or(0) >= 10)
        .collect();
    if usable.is_empty() {
        return KantzFit { verdict: Verdict::TooShort, lambda_per_sample: None, uncertainty_per_sample: None, curves: vec![], reason: "fewer than 10 reference points have neighbours within ε: series too short or ε too small".into() };
    }
    let fits: Vec<CurveFit> = usable.iter().map(|c| fit_curve(c)).collect();
    let positive: Vec<&CurveFit> = fits
        .iter()
        .filter(|f| f.region.is_some() && f.slope_per_sample > 0.0 && f.rise >= 1.0)
        .collect();
    let total_rise = usable
        .iter()
        .map(|c| c.s.last().unwrap_or(&f64::NAN) - c.s.get(1).unwrap_or(&f64::NAN))
        .fold(f64::NEG_INFINITY, f64::max);
    let done = |verdict, lambda: Option<f64>, unc: Option<f64>, reason: String| KantzFit {
        verdict,
        lambda_per_sample: lambda,
        uncertainty_per_sample: unc,
        curves: fits.clone(),
        reason,
    };
    if positive.is_empty() {
        if !(total_rise >= 1.0) {
            return done(Verdict::NoPositiveExponent, None, None, format!("S rises by {total_rise:.2} nats at most over Δn = 1..S_max: neighbours do not separate"));
        }
        return done(Verdict::NoLinearScalingRegion, None, None, format!("S rises by {total_rise:.2} nats but no region of constant slope (±15 %) rises by 1 nat"));
    }
    let mut slopes: Vec<f64> = positive.iter().map(|f| f.slope_per_sample).collect();
    slopes.sort_by(|a, b| a.total_cmp(b));
    let median = slopes[slopes.len() / 2];
    let spread_rel = (slopes[slopes.len() - 1] - slopes[0]) / median;
    if 2 * positive.len() < usable.len()
        || (usable.len() > 1 && positive.len() < 2)
        || spread_rel > 0.3
    {
        return done(Verdict::NoLinearScalingRegion, None, None, format!("the curves' slopes disagree: {} of {} curves have a scaling region, spread {:.0} % of the median", positive.len(), usable.len(), 100.0 * spread_rel));
    }
    let mean = slopes.iter().sum::<f64>() / slopes.len() as f64;
    let sd = (slopes.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / slopes.len() as f64).sqrt();
    let fit_err = positive.iter().map(|f| f.slope_error).sum::<f64>() / positive.len() as f64;
    done(
        Verdict::PositiveExponent,
        Some(median),
        Some(sd + fit_err),
        format!(
            "{} of {} curves agree within {:.0} %",
            positive.len(),
            usable.len(),
            100.0 * spread_rel
        ),
    )
}

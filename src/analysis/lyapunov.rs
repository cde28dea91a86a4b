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
use std::sync::atomic::AtomicBool;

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
    /// Threads over the reference points; the curves are the same bits for any number.
    pub threads: usize,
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
            threads: 1,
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
    let eps: Vec<f64> = (0..count).map(|l| e0 * factor.powi(l as i32)).collect();
    let blength = x.len() - (p.max_dim - 1) * p.delay - p.steps;
    let n_ref = p.reference_points.map_or(blength, |n| n.min(blength));
    // One search at the largest ε serves every ε: the neighbourhoods are nested.
    let grid = BoxGrid::new(eps[count - 1] / REACH as f64, blength, |j| {
        (x[j], x[j + p.delay])
    });
    let job = Job {
        x,
        columns: (0..p.max_dim)
            .map(|k| grid.gather(|j| x[j + k * p.delay]))
            .collect(),
        grid: &grid,
        eps2: eps.iter().map(|e| e * e).collect(),
        p,
    };
    let chunks: Vec<usize> = (0..n_ref.div_ceil(CHUNK)).collect();
    let parts = crate::parallel::map(
        &chunks,
        p.threads.max(1),
        &AtomicBool::new(false),
        |t| job.chunk(*t.item * CHUNK..((*t.item + 1) * CHUNK).min(n_ref)),
        |_| {},
    );
    // Chunks are summed in their order, so the curves do not depend on the thread count.
    let mut total = Partial::new(job.cells());
    for part in parts {
        let part = part
            .expect("no interrupt is raised")
            .map_err(|e| AnalysisError::Degenerate(e.to_string()))?;
        total
            .lyap
            .iter_mut()
            .zip(&part.lyap)
            .for_each(|(a, b)| *a += b);
        total
            .count
            .iter_mut()
            .zip(&part.count)
            .for_each(|(a, b)| *a += b);
    }
    let mut out = Vec::new();
    let s1 = p.steps + 1;
    for (l, e) in eps.iter().enumerate() {
        for m in p.min_dim..=p.max_dim {
            let cell = job.cell(m, l) * s1;
            let count = total.count[cell..cell + s1].to_vec();
            let s = total.lyap[cell..cell + s1]
                .iter()
                .zip(&count)
                .map(|(&v, &c)| if c > 0 { v / c as f64 } else { f64::NAN })
                .collect();
            out.push(Curve {
                eps: e * r.range,
                dim: m,
                s,
                count,
            });
        }
    }
    Ok(out)
}

/// Boxes of side ε/REACH, searched (2·REACH+1)² at a time: 5.4 ε² of candidates against
/// TISEAN's 9 ε² (REACH 1, 2, 3: 6.37, 5.97, 5.40 s on Lorenz at ε = 0.2–2, BENCHMARKS.md).
const REACH: usize = 3;

/// Reference points per unit of work. Fixed, so that the partial sums, and with them the
/// curves, are the same bits whatever the number of threads.
const CHUNK: usize = 1024;

/// Σ ½ ln⟨d²(Δn)⟩ and the contributing reference points, per (m, ε, Δn).
struct Partial {
    lyap: Vec<f64>,
    count: Vec<usize>,
}

impl Partial {
    fn new(len: usize) -> Partial {
        Partial {
            lyap: vec![0.0; len],
            count: vec![0; len],
        }
    }
}

struct Job<'a> {
    x: &'a [f64],
    grid: &'a BoxGrid,
    /// x_{j+kτ} of the grid's points in box order, per k < M.
    columns: Vec<Vec<f64>>,
    /// ε² per level, rescaled units, ascending.
    eps2: Vec<f64>,
    p: &'a KantzParams,
}

impl Job<'_> {
    fn dims(&self) -> usize {
        self.p.max_dim - self.p.min_dim + 1
    }

    /// Index of the (m, level) pair; cells are laid out level-minor.
    fn cell(&self, m: usize, level: usize) -> usize {
        (m - self.p.min_dim) * self.eps2.len() + level
    }

    fn cells(&self) -> usize {
        self.dims() * self.eps2.len() * (self.p.steps + 1)
    }

    /// Length of the stretch x[n..n + span] that d²(Δn), Δn = 0..=S_max, reads in m dims.
    fn span(&self, m: usize) -> usize {
        self.p.steps + 1 + (m - 1) * self.p.delay
    }

    /// The curves' sums over reference points `refs`.
    ///
    /// Each neighbour j of a reference point n is visited once, at the largest ε, and put in
    /// the bucket of the smallest ε (per m) that holds it. A bucket keeps Σ_j (x_{n+i} −
    /// x_{j+i})² for every i of the span: d²(Δn) summed over neighbours is then Σ_k of that
    /// at i = Δn + kτ, and the ε are nested, so each ε's sum is the buckets' up to it. That
    /// is one contiguous difference–square–add per neighbour and sample, which vectorises,
    /// instead of one per neighbour, ε, Δn and k.
    fn chunk(&self, refs: std::ops::Range<usize>) -> Partial {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked on the line above.
            return unsafe { self.chunk_avx2(refs) };
        }
        self.chunk_body(refs)
    }

    /// The same code compiled for AVX2 (4 lanes instead of SSE2's 2). No FMA: every sum is
    /// rounded as in the portable build, so the curves are the same bits on any x86-64.
    ///
    /// # Safety
    ///
    /// The CPU must support AVX2 (`is_x86_feature_detected!("avx2")`); the body itself is
    /// safe code.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn chunk_avx2(&self, refs: std::ops::Range<usize>) -> Partial {
        self.chunk_body(refs)
    }

    #[inline(always)]
    fn chunk_body(&self, refs: std::ops::Range<usize>) -> Partial {
        let (x, p, cols) = (self.x, self.p, &self.columns);
        let (levels, s1, tau) = (self.eps2.len(), p.steps + 1, p.delay);
        let span_max = self.span(p.max_dim);
        let top = self.eps2[levels - 1];
        let cells = self.dims() * levels;
        let mut out = Partial::new(self.cells());
        // Per bucket: its neighbours, the sums over i, and the neighbours at zero distance
        // per Δn (zero distances are dropped: SPEC §5, TISEAN's `dx > 0`).
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); cells];
        let mut sums = vec![0.0f64; cells * span_max];
        let mut members = vec![0usize; cells];
        let mut zeros = vec![0usize; cells * s1];
        let mut d2 = vec![0.0f64; s1];
        // ½ ln⟨d²(Δn)⟩ of the last level taken, per Δn.
        let mut term = vec![0.0f64; s1];
        let mut dist = Vec::new();
        let mut within: Vec<u32> = Vec::new();
        let mut q = vec![0.0f64; p.max_dim];
        for n in refs {
            lists.iter_mut().for_each(|l| l.clear());
            q.iter_mut()
                .enumerate()
                .for_each(|(k, v)| *v = x[n + k * tau]);
            for range in self.grid.near(q[0], q[1], REACH).ranges() {
                // Distances in min_dim dimensions of the whole run first (vectorised),
                // summed in k order as TISEAN does; only the few within ε go on.
                dist.clear();
                dist.resize(range.len(), 0.0);
                for (k, col) in cols.iter().enumerate().take(p.min_dim) {
                    let c = &col[range.clone()];
                    dist.iter_mut()
                        .zip(c)
                        .for_each(|(d, &v)| *d += (q[k] - v) * (q[k] - v));
                }
                // The positions within ε, compacted without a branch (most candidates fail).
                within.clear();
                within.resize(range.len(), 0);
                let mut kept = 0;
                for (offset, &d_min) in dist.iter().enumerate() {
                    within[kept] = offset as u32;
                    kept += (d_min <= top) as usize;
                }
                for &offset in &within[..kept] {
                    let at = range.start + offset as usize;
                    let d_min = dist[offset as usize];
                    let j = self.grid.order()[at];
                    if n.abs_diff(j as usize) <= p.theiler {
                        continue;
                    }
                    let mut dx = d_min;
                    for m in p.min_dim..=p.max_dim {
                        if m > p.min_dim {
                            dx += (q[m - 1] - cols[m - 1][at]).powi(2);
                            if dx > top {
                                break;
                            }
                        }
                        // The ε² ascend, so the count of those below dx is the first
                        // level holding it; counted without a branch.
                        let level: usize = self.eps2.iter().map(|&e2| (dx > e2) as usize).sum();
                        lists[self.cell(m, level)].push(j);
                    }
                }
            }
            for m in p.min_dim..=p.max_dim {
                let span = self.span(m);
                for level in 0..levels {
                    let cell = self.cell(m, level);
                    let bucket = &mut sums[cell * span_max..cell * span_max + span];
                    bucket.iter_mut().for_each(|v| *v = 0.0);
                    members[cell] = lists[cell].len();
                    zeros[cell * s1..(cell + 1) * s1]
                        .iter_mut()
                        .for_each(|v| *v = 0);
                    for js in lists[cell].chunks(BATCH) {
                        if add_squared_differences(bucket, x, n, js) {
                            // Rare (exact repeats): the Δn at which a neighbour is at zero
                            // distance.
                            for &j in js {
                                let sq = |i: usize| (x[n + i] - x[j as usize + i]).powi(2);
                                for (dn, z) in
                                    zeros[cell * s1..(cell + 1) * s1].iter_mut().enumerate()
                                {
                                    *z += (0..m).all(|k| sq(dn + k * tau) == 0.0) as usize;
                                }
                            }
                        }
                    }
                }
            }
            for m in p.min_dim..=p.max_dim {
                let span = self.span(m);
                for level in 0..levels {
                    let cell = self.cell(m, level);
                    if level > 0 {
                        // The ε are nested: this level's neighbours are the buckets' up to it.
                        let (lower, upper) = sums.split_at_mut(cell * span_max);
                        let below = &lower[(cell - 1) * span_max..(cell - 1) * span_max + span];
                        upper[..span]
                            .iter_mut()
                            .zip(below)
                            .for_each(|(a, b)| *a += b);
                        members[cell] += members[cell - 1];
                        let (lower, upper) = zeros.split_at_mut(cell * s1);
                        let below = &lower[(cell - 1) * s1..cell * s1];
                        upper[..s1].iter_mut().zip(below).for_each(|(a, b)| *a += b);
                    }
                    if members[cell] == 0 {
                        continue;
                    }
                    // A level whose bucket is empty has the neighbours, sums and zeros of
                    // the level below, which has members: its terms are the same bits, so
                    // they are reused rather than taken again (the logarithms were a fifth
                    // of the time at TISEAN's default ε, where most buckets are empty).
                    let same_as_below = level > 0 && lists[cell].is_empty();
                    if !same_as_below {
                        let bucket = &sums[cell * span_max..cell * span_max + span];
                        d2.copy_from_slice(&bucket[..s1]);
                        for k in 1..m {
                            d2.iter_mut()
                                .zip(&bucket[k * tau..k * tau + s1])
                                .for_each(|(a, b)| *a += b);
                        }
                    }
                    for dn in 0..s1 {
                        let hits = members[cell] - zeros[cell * s1 + dn];
                        if hits > 0 {
                            if !same_as_below {
                                term[dn] = 0.5 * (d2[dn] / hits as f64).ln();
                            }
                            out.count[cell * s1 + dn] += 1;
                            out.lyap[cell * s1 + dn] += term[dn];
                        }
                    }
                }
            }
        }
        out
    }
}

/// Neighbours per pass of [`add_squared_differences`]: their stretches of x (BATCH · span
/// values) stay in the L1 cache while the pass goes over the span block by block.
const BATCH: usize = 32;

/// acc[i] += Σ_{j ∈ js} (x[n+i] − x[j+i])² for every i of acc, the neighbours added in
/// order; true if any square is zero. Element-wise, so the sums are the same bits at any
/// vector width. The span is gone over in blocks held in registers while all of `js` is
/// added: one load, difference, square and add per neighbour and sample. Blocks of
/// [`LANES`] first, then of 4 and of 1 for the rest, so that a short span (Hénon's 22
/// samples) does not go through memory for its last samples (a fifth of that case's time).
#[inline(always)]
fn add_squared_differences(acc: &mut [f64], x: &[f64], n: usize, js: &[u32]) -> bool {
    let span = acc.len();
    let mut smallest = f64::INFINITY;
    let mut from = 0;
    while from + LANES <= span {
        smallest = smallest.min(add_block::<LANES>(acc, x, n, js, from));
        from += LANES;
    }
    while from + 4 <= span {
        smallest = smallest.min(add_block::<4>(acc, x, n, js, from));
        from += 4;
    }
    while from < span {
        smallest = smallest.min(add_block::<1>(acc, x, n, js, from));
        from += 1;
    }
    smallest == 0.0
}

/// [`add_squared_differences`] on acc[from..from + W]; returns the smallest square.
#[inline(always)]
fn add_block<const W: usize>(acc: &mut [f64], x: &[f64], n: usize, js: &[u32], from: usize) -> f64 {
    let mut sum: [f64; W] = acc[from..from + W].try_into().expect("W");
    let mut low = [f64::INFINITY; W];
    let q: [f64; W] = x[n + from..n + from + W].try_into().expect("W");
    for &j in js {
        let at = j as usize + from;
        let v: &[f64; W] = x[at..at + W].try_into().expect("W");
        for l in 0..W {
            let d = (q[l] - v[l]) * (q[l] - v[l]);
            sum[l] += d;
            low[l] = if d < low[l] { d } else { low[l] };
        }
    }
    acc[from..from + W].copy_from_slice(&sum);
    low.iter()
        .fold(f64::INFINITY, |a, &b| if b < a { b } else { a })
}

/// Samples per block of [`add_squared_differences`]: four AVX2 registers.
const LANES: usize = 16;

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
        for (b, &l) in local.iter().enumerate().skip(a) {
            lo = lo.min(l);
            hi = hi.max(l);
            sum += l;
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

#[cfg(test)]
mod tests {
    //! The verdict of [`fit`] on curves whose answer is known by construction: straight
    //! lines of agreeing slopes give that slope (the median) with their spread as its
    //! uncertainty; lines that disagree, too few curves with a region, a step without a
    //! sloped region, flat curves and curves with too few reference points each give their
    //! own verdict; a curve flat then rising has its region where it rises. Catches a
    //! threshold compared the wrong way, the median or spread of the wrong slopes, a count
    //! rule off by one, and a scaling region found where the curve is flat.
    use super::*;

    /// S(Δn) = f(Δn) for Δn = 0..=40, with `points` reference points at every Δn.
    fn curve(points: usize, f: impl Fn(f64) -> f64) -> Curve {
        Curve {
            eps: 0.01,
            dim: 3,
            s: (0..=40).map(|n| f(n as f64)).collect(),
            count: vec![points; 41],
        }
    }

    fn line(slope: f64) -> Curve {
        curve(100, move |n| -3.0 + slope * n)
    }

    #[test]
    fn agreeing_lines_give_their_median_slope() {
        let k = fit(&[line(0.1), line(0.12), line(0.11)]);
        assert_eq!(k.verdict, Verdict::PositiveExponent, "{}", k.reason);
        assert!((k.lambda_per_sample.unwrap() - 0.11).abs() < 1e-12);
        // The slopes' population deviation, √(2 · 0.01² / 3), plus fit errors of ~0.
        let sd = (2.0 * 0.01f64.powi(2) / 3.0).sqrt();
        assert!((k.uncertainty_per_sample.unwrap() - sd).abs() < 1e-9);
        for c in &k.curves {
            assert_eq!(c.region, Some((0, 40)));
            assert!((c.rise - 40.0 * c.slope_per_sample).abs() < 1e-9);
        }
        // One line alone is enough.
        assert_eq!(fit(&[line(0.1)]).verdict, Verdict::PositiveExponent);
    }

    #[test]
    fn each_other_verdict_on_its_curves() {
        // Slopes that differ by more than 30 % of their median.
        assert_eq!(
            fit(&[line(0.1), line(0.2)]).verdict,
            Verdict::NoLinearScalingRegion
        );
        // Rising by less than 1 nat in all: neighbours do not separate.
        let k = fit(&[line(0.02), line(0.02)]);
        assert_eq!(k.verdict, Verdict::NoPositiveExponent, "{}", k.reason);
        // A step of 2 nats: it rises, but no region of constant slope rises by 1 nat.
        let step = || curve(100, |n| if n < 20.0 { 0.0 } else { 2.0 });
        let k = fit(&[step(), step()]);
        assert_eq!(k.verdict, Verdict::NoLinearScalingRegion, "{}", k.reason);
        // One of three curves with a sloped region: not a majority.
        let k = fit(&[line(0.1), step(), step()]);
        assert_eq!(k.verdict, Verdict::NoLinearScalingRegion, "{}", k.reason);
        // One of two: fewer than two agreeing curves.
        assert_eq!(
            fit(&[line(0.1), step()]).verdict,
            Verdict::NoLinearScalingRegion
        );
        // Two of three agreeing: a majority.
        assert_eq!(
            fit(&[line(0.1), line(0.1), step()]).verdict,
            Verdict::PositiveExponent
        );
    }

    #[test]
    fn curves_of_fewer_than_ten_reference_points_do_not_count() {
        let k = fit(&[curve(9, |n| 0.1 * n), curve(9, |n| 0.1 * n)]);
        assert_eq!(k.verdict, Verdict::TooShort);
        assert!(k.curves.is_empty() && k.lambda_per_sample.is_none());
        // Ten are enough, and the nine-point curve (slope 0.3) is left out of the median.
        let k = fit(&[curve(10, |n| 0.1 * n), curve(9, |n| 0.3 * n)]);
        assert_eq!(k.verdict, Verdict::PositiveExponent, "{}", k.reason);
        assert!((k.lambda_per_sample.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(k.curves.len(), 1);
    }

    #[test]
    fn the_region_is_where_the_curve_rises() {
        // Flat to Δn = 10, then slope 0.2: the region starts after the knee and runs to the end.
        let c = curve(100, |n| if n < 10.0 { 0.0 } else { 0.2 * (n - 10.0) });
        let f = fit_curve(&c);
        let (from, to) = f.region.unwrap();
        assert!((10..=12).contains(&from) && to == 40, "{from}..{to}");
        assert!(
            (f.slope_per_sample - 0.2).abs() < 1e-12,
            "{}",
            f.slope_per_sample
        );
        // A curve with a NaN, or too short for a window and a run of windows, has none.
        let mut with_nan = line(0.1);
        with_nan.s[5] = f64::NAN;
        assert!(fit_curve(&with_nan).region.is_none());
        let short = Curve {
            s: (0..6).map(f64::from).collect(),
            count: vec![100; 6],
            ..line(0.1)
        };
        assert!(fit_curve(&short).region.is_none());
        let just_enough = Curve {
            s: (0..7).map(f64::from).collect(),
            count: vec![100; 7],
            ..line(0.1)
        };
        assert_eq!(fit_curve(&just_enough).region, Some((0, 6)));
    }
}

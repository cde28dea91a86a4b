//! False nearest neighbours (Kennel, Brown & Abarbanel 1992) with TISEAN `false_nearest`
//! conventions (SPEC §5): rescaled data, max norm, ratio R (`-f`, default 2), Theiler window
//! t; a point counts only if its nearest neighbour lies at a distance 0 < d ≤ σ/R, and it is
//! false if |x_{n+mτ} − x_{j+mτ}| / d > R. Reference points n < N − Mτ, candidates
//! j < N − (M+1)τ, M the largest dimension tested.
//!
//! The embedding dimension is chosen from a second table at R = 10 ([`chosen_dimension`]).
//!
//! One difference, named: TISEAN 3.0.1 ignores `-d` for a single column (its `vemb[i] = i`);
//! pdamp uses the delay as given. At the default τ = 1 the two agree.

use crate::analysis::boxgrid::BoxGrid;
use crate::analysis::series::{check_embedding, rescale, std_dev};
use crate::analysis::AnalysisError;
use serde::Serialize;

#[derive(Clone, Debug)]
pub struct FnnParams {
    pub min_dim: usize,
    pub max_dim: usize,
    pub delay: usize,
    /// Escape ratio R (`-f`).
    pub ratio: f64,
    pub theiler: usize,
    /// Also apply Kennel's second criterion: false if |x_{n+mτ} − x_{j+mτ}| / σ > `attractor_ratio`.
    pub kennel_second: bool,
    pub attractor_ratio: f64,
    /// The dimension is chosen from a second table at this ratio (Kennel et al.'s R_tol = 10)
    /// as the first m whose fraction is below `threshold` (see [`chosen_dimension`]).
    pub dimension_ratio: f64,
    pub threshold: f64,
}

impl Default for FnnParams {
    fn default() -> Self {
        FnnParams {
            min_dim: 1,
            max_dim: 5,
            delay: 1,
            ratio: 2.0,
            theiler: 0,
            kennel_second: false,
            attractor_ratio: 2.0,
            dimension_ratio: 10.0,
            threshold: 0.01,
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct FnnRow {
    pub dim: usize,
    /// False ÷ counted points.
    pub fraction: f64,
    /// ⟨d⟩ of the counted points' nearest neighbours, data units.
    pub mean_distance: f64,
    /// √⟨d²⟩, data units.
    pub rms_distance: f64,
    pub counted: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Fnn {
    pub fractions: Vec<FnnRow>,
    /// The chosen embedding dimension, by the rule of [`chosen_dimension`].
    pub dimension: Option<usize>,
    /// The table the dimension was chosen from (at `dimension_ratio`).
    pub dimension_fractions: Vec<FnnRow>,
    pub rule: String,
}

/// The fraction table at `p.ratio`, and the dimension chosen at `p.dimension_ratio`.
pub fn false_nearest(data: &[f64], p: &FnnParams) -> Result<Fnn, AnalysisError> {
    let fractions = table(data, p, p.ratio)?;
    let dimension_fractions = if p.dimension_ratio == p.ratio {
        fractions.clone()
    } else {
        table(data, p, p.dimension_ratio)?
    };
    let (dimension, rule) = chosen_dimension(&dimension_fractions, p.threshold, p.dimension_ratio);
    Ok(Fnn {
        fractions,
        dimension,
        dimension_fractions,
        rule,
    })
}

/// One TISEAN `false_nearest` table at escape ratio `ratio`.
pub fn table(data: &[f64], p: &FnnParams, ratio: f64) -> Result<Vec<FnnRow>, AnalysisError> {
    if p.min_dim < 1 || p.max_dim < p.min_dim {
        return Err(AnalysisError::Input(format!(
            "need 1 ≤ -m/--dim ≤ -M/--max-dim, got {} and {}",
            p.min_dim, p.max_dim
        )));
    }
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(AnalysisError::Input(format!(
            "the escape ratio must be > 0, got {ratio}"
        )));
    }
    // Candidates j < N − (M+1)τ must exist: (M+1)τ + 3 points at least.
    check_embedding(
        data.len(),
        p.max_dim + 1,
        p.delay,
        p.delay + 1,
        "false nearest neighbours",
    )?;
    let r = rescale(data)?;
    let x = &r.values;
    let sigma = std_dev(x);
    let limit = sigma / ratio;
    let tau = p.delay;
    let n_ref = data.len() - p.max_dim * tau;
    let n_cand = data.len() - (p.max_dim + 1) * tau;
    let mut grid = BoxGrid::new(10);
    let mut rows = Vec::new();
    let mut found = vec![false; n_ref];
    for m in p.min_dim..=p.max_dim {
        found.iter_mut().for_each(|f| *f = false);
        let (mut counted, mut false_count, mut sum_d, mut sum_d2) = (0usize, 0usize, 0.0, 0.0);
        let last = (m - 1) * tau;
        // Grow the box size as TISEAN does until every point is resolved or ε ≥ 2σ/R.
        let mut eps = 1e-5;
        let mut all_done = false;
        while !all_done && eps < 2.0 * limit {
            all_done = true;
            grid.fill(eps, n_cand, |j| (x[j], x[j + last]));
            for n in 0..n_ref {
                if found[n] {
                    continue;
                }
                let mut best = (usize::MAX, f64::INFINITY);
                grid.for_each_near(x[n], x[n + last], |j| {
                    if n.abs_diff(j) <= p.theiler {
                        return;
                    }
                    let mut d: f64 = 0.0;
                    for k in 0..m {
                        d = d.max((x[n + k * tau] - x[j + k * tau]).abs());
                    }
                    if d > 0.0 && d < best.1 {
                        best = (j, d);
                    }
                });
                let (j, d) = best;
                if j != usize::MAX && d <= eps && d <= limit {
                    found[n] = true;
                    counted += 1;
                    sum_d += d;
                    sum_d2 += d * d;
                    let gap = (x[n + m * tau] - x[j + m * tau]).abs();
                    let is_false =
                        gap / d > ratio || (p.kennel_second && gap / sigma > p.attractor_ratio);
                    false_count += is_false as usize;
                } else {
                    all_done = false;
                }
            }
            eps *= std::f64::consts::SQRT_2;
        }
        if counted == 0 {
            return Err(AnalysisError::Degenerate(format!(
                "no point has a neighbour within σ/R = {:e} (data units) at m = {m}: series too short or too noisy",
                limit * r.range
            )));
        }
        rows.push(FnnRow {
            dim: m,
            fraction: false_count as f64 / counted as f64,
            mean_distance: sum_d / counted as f64 * r.range,
            rms_distance: (sum_d2 / counted as f64).sqrt() * r.range,
            counted,
        });
    }
    Ok(rows)
}

/// The dimension rule: the smallest m whose fraction of false neighbours, at escape ratio
/// R = 10 (Kennel et al.'s R_tol), is below `threshold` (1 %). With TISEAN's R = 2 the
/// fraction of a chaotic map never reaches zero, because one-step stretching exceeds 2
/// (SPEC §5: Hénon ≈ 0.29 at m = 3), so the table at R = 2 cannot choose a dimension.
pub fn chosen_dimension(rows: &[FnnRow], threshold: f64, ratio: f64) -> (Option<usize>, String) {
    let rule = format!(
        "smallest m with a false-neighbour fraction below {threshold} at escape ratio R = {ratio}"
    );
    (
        rows.iter().find(|r| r.fraction < threshold).map(|r| r.dim),
        rule,
    )
}

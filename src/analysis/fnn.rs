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

use crate::analysis::boxgrid::{box_index, BOXES};
use crate::analysis::series::{check_embedding, rescale, std_dev};
use crate::analysis::AnalysisError;
use serde::Serialize;
use std::sync::atomic::AtomicBool;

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
    /// Threads over the reference points; the tables are the same bits for any number.
    pub threads: usize,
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
            threads: 1,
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
    // Both tables from one nearest-neighbour search: the neighbour does not depend on R.
    let mut tables = tables(data, p, &[p.ratio, p.dimension_ratio])?;
    let dimension_fractions = tables.pop().expect("two tables");
    let fractions = tables.pop().expect("two tables");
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
    Ok(tables(data, p, &[ratio])?.remove(0))
}

/// TISEAN `false_nearest` tables at several escape ratios, from one search per m.
///
/// TISEAN finds each point's nearest neighbour by growing a box size ε from 1e-5 by √2
/// until the nearest point in the 3×3 boxes lies within ε (and within σ/R); the next m
/// starts from the ε at which the previous m first found a neighbour. At the ε where a
/// point is resolved, every point within ε is in those boxes, so what it finds is the exact
/// nearest neighbour, and among neighbours at the same distance the first in its box order.
/// Here the exact nearest neighbours (all of them at the smallest distance) come from a k-d
/// tree, and a tie is settled by TISEAN's box order at that ε (`tisean_choice`); the sums
/// run in TISEAN's order (by ε, then by point), so the tables are TISEAN's to the last bit.
pub fn tables(
    data: &[f64],
    p: &FnnParams,
    ratios: &[f64],
) -> Result<Vec<Vec<FnnRow>>, AnalysisError> {
    if p.min_dim < 1 || p.max_dim < p.min_dim {
        return Err(AnalysisError::Input(format!(
            "need 1 ≤ -m/--dim ≤ -M/--max-dim, got {} and {}",
            p.min_dim, p.max_dim
        )));
    }
    for &ratio in ratios {
        if !(ratio.is_finite() && ratio > 0.0) {
            return Err(AnalysisError::Input(format!(
                "the escape ratio must be > 0, got {ratio}"
            )));
        }
    }
    // A ratio asked for twice (`--dim-ratio` equal to `-f`) is one table.
    let mut unique: Vec<f64> = Vec::new();
    for &r in ratios {
        if !unique.contains(&r) {
            unique.push(r);
        }
    }
    if unique.len() < ratios.len() {
        let found = tables(data, p, &unique)?;
        return Ok(ratios
            .iter()
            .map(|r| found[unique.iter().position(|u| u == r).expect("listed")].clone())
            .collect());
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
    let tau = p.delay;
    let n_ref = data.len() - p.max_dim * tau;
    let n_cand = data.len() - (p.max_dim + 1) * tau;
    let limits: Vec<f64> = ratios.iter().map(|r| sigma / r).collect();
    // TISEAN's box sizes: 1e-5 · √2^k, by repeated multiplication, while below 2σ/R.
    let widest = limits.iter().cloned().fold(0.0, f64::max);
    let mut sizes = vec![1e-5f64];
    while *sizes.last().unwrap() < 2.0 * widest {
        sizes.push(sizes.last().unwrap() * std::f64::consts::SQRT_2);
    }
    let mut first_size = vec![0usize; ratios.len()];
    let mut out = vec![Vec::new(); ratios.len()];
    let dims: Vec<usize> = (p.min_dim..=p.max_dim).collect();
    // Each m's work runs in parallel ([`over_dims`]).
    let trees = over_dims(&dims, p.threads, &|_, m| {
        KdTree::new(n_cand, m, |j, k| x[j + k * tau])
    });
    let all = nearest_neighbours(&trees, x, tau, n_ref, p.theiler, p.threads);
    // Per m and ratio, the points with a neighbour within σ/R and the smallest box size
    // index at least as large as their distance (in parallel over m).
    let candidates: Vec<Vec<Vec<(u32, u32)>>> = over_dims(&dims, p.threads, &|i, _| {
        limits
            .iter()
            .map(|&limit| {
                (0..n_ref)
                    .filter_map(|n| {
                        let (d, _) = all[i].get(n)?;
                        (d <= limit).then(|| (n as u32, sizes.partition_point(|&e| e < d) as u32))
                    })
                    .collect()
            })
            .collect()
    });
    // TISEAN starts each m's search at the box size where the previous m first resolved a
    // point, so a point is resolved at the larger of that and its own size. This carries
    // over from m to m, so it is settled here in order, before the tables.
    let mut start = vec![vec![0usize; ratios.len()]; dims.len()];
    for (i, &m) in dims.iter().enumerate() {
        for (t, &limit) in limits.iter().enumerate() {
            start[i][t] = first_size[t];
            let first = candidates[i][t]
                .iter()
                .map(|&(_, k)| first_size[t].max(k as usize))
                .filter(|&k| k < sizes.len() && sizes[k] < 2.0 * limit)
                .min();
            let Some(first) = first else {
                return Err(AnalysisError::Degenerate(format!(
                    "no point has a neighbour within σ/R = {:e} (data units) at m = {m}: series too short or too noisy",
                    limit * r.range
                )));
            };
            first_size[t] = first;
        }
    }
    let rows = over_dims(&dims, p.threads, &|i, m| {
        let last = (m - 1) * tau;
        let nearest = &all[i];
        ratios
            .iter()
            .zip(&limits)
            .enumerate()
            .map(|(t, (&ratio, &limit))| {
                // The box size at which TISEAN resolves each point, and its choice among
                // ties.
                let mut resolved: Vec<(usize, (usize, usize, f64))> = Vec::new();
                for &(n, k) in &candidates[i][t] {
                    let (n, k) = (n as usize, start[i][t].max(k as usize));
                    if k >= sizes.len() || sizes[k] >= 2.0 * limit {
                        continue;
                    }
                    let (d, ties) = nearest.get(n).expect("a candidate has a neighbour");
                    let key = |j: usize| (x[j], x[j + last]);
                    resolved.push((k, (n, tisean_choice(key(n), ties, sizes[k], key), d)));
                }
                // TISEAN's order: by box size, then by point (a stable counting sort by
                // box size).
                let resolved = by_size(resolved, sizes.len());
                let (mut false_count, mut sum_d, mut sum_d2) = (0usize, 0.0, 0.0);
                for &(_, (n, j, d)) in &resolved {
                    sum_d += d;
                    sum_d2 += d * d;
                    let gap = (x[n + m * tau] - x[j + m * tau]).abs();
                    let is_false =
                        gap / d > ratio || (p.kennel_second && gap / sigma > p.attractor_ratio);
                    false_count += is_false as usize;
                }
                let counted = resolved.len();
                FnnRow {
                    dim: m,
                    fraction: false_count as f64 / counted as f64,
                    mean_distance: sum_d / counted as f64 * r.range,
                    rms_distance: (sum_d2 / counted as f64).sqrt() * r.range,
                    counted,
                }
            })
            .collect::<Vec<_>>()
    });
    for row in rows {
        for (t, row) in row.into_iter().enumerate() {
            out[t].push(row);
        }
    }
    Ok(out)
}

/// `work(index, m)` for every m of `dims`, on `threads` threads, the results in the order of m.
fn over_dims<R: Send>(
    dims: &[usize],
    threads: usize,
    work: &(dyn Fn(usize, usize) -> R + Sync),
) -> Vec<R> {
    crate::parallel::map(
        dims,
        threads.max(1),
        &AtomicBool::new(false),
        |t| work(t.index, *t.item),
        |_| {},
    )
    .into_iter()
    .map(|r| {
        r.expect("no interrupt is raised")
            .expect("the work does not panic")
    })
    .collect()
}

/// `entries` (box size, …) in pushed order, reordered stably by box size < `sizes`.
fn by_size<T: Copy>(entries: Vec<(usize, T)>, sizes: usize) -> Vec<(usize, T)> {
    let mut start = vec![0usize; sizes + 1];
    for &(k, _) in &entries {
        start[k + 1] += 1;
    }
    for k in 0..sizes {
        start[k + 1] += start[k];
    }
    let mut out = entries.clone();
    for &e in &entries {
        out[start[e.0]] = e;
        start[e.0] += 1;
    }
    out
}

/// Among neighbours at the same distance, the one TISEAN's `find_nearest` meets first at
/// box size `eps`: boxes in the order (x−1, y−1), (x−1, y), …, (x+1, y+1) around the query's
/// box, and within a box the latest point first.
fn tisean_choice(
    query: (f64, f64),
    ties: &[u32],
    eps: f64,
    key: impl Fn(usize) -> (f64, f64),
) -> usize {
    if ties.len() == 1 {
        return ties[0] as usize;
    }
    let offset = |a: f64, b: f64| (box_index(a, eps) + BOXES + 1 - box_index(b, eps)) % BOXES;
    let rank = |j: usize| {
        let (a, b) = key(j);
        (offset(a, query.0), offset(b, query.1), usize::MAX - j)
    };
    ties.iter()
        .map(|&j| j as usize)
        .min_by_key(|&j| rank(j))
        .expect("at least one tie")
}

/// Each reference point's nearest neighbour distance in the max norm (the smallest d > 0
/// outside the Theiler window) and the neighbours at it, or None. Exact, so the result does
/// not depend on the threads or the order of the search.
struct Nearest {
    /// Per reference point: (d, the neighbours `ties[from..to]`), `to == from` for none.
    found: Vec<(f64, u32, u32)>,
    ties: Vec<u32>,
}

impl Nearest {
    fn get(&self, n: usize) -> Option<(f64, &[u32])> {
        let (d, from, to) = self.found[n];
        (to > from).then(|| (d, &self.ties[from as usize..to as usize]))
    }
}

fn nearest_neighbours(
    trees: &[KdTree],
    x: &[f64],
    tau: usize,
    n_ref: usize,
    theiler: usize,
    threads: usize,
) -> Vec<Nearest> {
    const CHUNK: usize = 4096;
    let per_tree = n_ref.div_ceil(CHUNK);
    // Work items: (tree, chunk of reference points), every tree's chunks in order.
    let items: Vec<(usize, usize)> = (0..trees.len())
        .flat_map(|t| (0..per_tree).map(move |c| (t, c)))
        .collect();
    let parts = crate::parallel::map(
        &items,
        threads.max(1),
        &AtomicBool::new(false),
        |t| {
            let (tree, chunk) = (&trees[t.item.0], t.item.1);
            let points = chunk * CHUNK..((chunk + 1) * CHUNK).min(n_ref);
            // The common dimensions with their length known to the compiler, so the distance
            // loops unroll and vectorise.
            match tree.dims {
                2 => search_chunk::<2>(tree, x, tau, points, theiler),
                3 => search_chunk::<3>(tree, x, tau, points, theiler),
                4 => search_chunk::<4>(tree, x, tau, points, theiler),
                5 => search_chunk::<5>(tree, x, tau, points, theiler),
                6 => search_chunk::<6>(tree, x, tau, points, theiler),
                7 => search_chunk::<7>(tree, x, tau, points, theiler),
                8 => search_chunk::<8>(tree, x, tau, points, theiler),
                _ => search_chunk::<0>(tree, x, tau, points, theiler),
            }
        },
        |_| {},
    );
    let mut all: Vec<Nearest> = (0..trees.len())
        .map(|_| Nearest {
            found: Vec::with_capacity(n_ref),
            ties: Vec::with_capacity(n_ref),
        })
        .collect();
    for ((tree, _), part) in items.iter().zip(parts) {
        let part = part
            .expect("no interrupt is raised")
            .expect("the search does not panic");
        let all = &mut all[*tree];
        let base = all.ties.len() as u32;
        all.found
            .extend(part.found.iter().map(|&(d, a, b)| (d, a + base, b + base)));
        all.ties.extend(&part.ties);
    }
    all
}

/// The nearest neighbours of the reference points `points` in `tree`. `M` is the dimension,
/// or 0 for one known only at run time.
fn search_chunk<const M: usize>(
    tree: &KdTree,
    x: &[f64],
    tau: usize,
    points: std::ops::Range<usize>,
    theiler: usize,
) -> Nearest {
    let m = tree.dims;
    let mut q = vec![0.0; m];
    let mut part = Nearest {
        found: Vec::with_capacity(points.len()),
        ties: Vec::with_capacity(points.len()),
    };
    let mut stack = Vec::new();
    let mut guess: Option<usize> = None;
    for n in points {
        q.iter_mut()
            .enumerate()
            .for_each(|(k, v)| *v = x[n + k * tau]);
        // The successor of the last point's neighbour is usually close: a tight bound from
        // the start.
        let bound = guess
            .map(|j| j + 1)
            .filter(|&j| j < tree.len() && n.abs_diff(j) > theiler)
            .map(|j| max_distance::<M>(&q, x, j, tau))
            .filter(|&d| d > 0.0)
            .unwrap_or(f64::INFINITY);
        let from = part.ties.len();
        let d = tree.nearest::<M>(
            x,
            tau,
            n,
            &q,
            bound,
            |j| n.abs_diff(j) > theiler,
            &mut stack,
            &mut part.ties,
        );
        guess = part.ties[from..].iter().map(|&j| j as usize).max();
        part.found.push((d, from as u32, part.ties.len() as u32));
    }
    part
}

/// A k-d tree over points 0..len with `dims` coordinates, for nearest neighbours in the
/// max norm. Leaves of at most [`LEAF`] points; each split is at the median of one
/// coordinate, the coordinates in turn. A search carries each node's distance to its cell: the far
/// child's is the larger of its parent's and the distance to the splitting plane (max norm),
/// and a cell farther than the best distance so far is skipped.
struct KdTree {
    dims: usize,
    /// Point indices in tree order. A point's coordinates are read from the series itself,
    /// which is far smaller than a copy per tree and so stays in cache.
    points: Vec<u32>,
    nodes: Vec<Node>,
    /// One coordinate: no nodes; `points` sorted by value and `rank[j]` the position of j.
    rank: Vec<u32>,
}

/// Measured on 1e5 Lorenz points, m = 1…8: 16 beats 4, 8 and 32.
const LEAF: usize = 16;

/// 16 bytes: a split at `at` on coordinate `a`, children the next node and `b`; or a leaf
/// (`a` has [`Node::LEAF_FLAG`]) of the points at positions `a`..`b`.
#[derive(Clone, Copy)]
struct Node {
    at: f64,
    a: u32,
    b: u32,
}

impl Node {
    const LEAF_FLAG: u32 = 1 << 31;
}

impl KdTree {
    fn new(len: usize, dims: usize, coord: impl Fn(usize, usize) -> f64) -> KdTree {
        let mut tree = KdTree {
            dims,
            points: Vec::new(),
            nodes: Vec::new(),
            rank: Vec::new(),
        };
        let mut keyed: Vec<(f64, u32)> = (0..len as u32).map(|j| (0.0, j)).collect();
        if dims == 1 {
            keyed.iter_mut().for_each(|p| p.0 = coord(p.1 as usize, 0));
            keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            tree.rank = vec![0; len];
            for (at, p) in keyed.iter().enumerate() {
                tree.rank[p.1 as usize] = at as u32;
            }
            tree.points = keyed.iter().map(|p| p.1).collect();
            return tree;
        }
        tree.build(&mut keyed, 0, 0, &coord);
        tree.points = keyed.iter().map(|p| p.1).collect();
        tree
    }

    /// The subtree of `points` in pre-order (the left child right after its parent). The
    /// points travel with their key, the coordinate being split; the key is rewritten in
    /// place at each level, so the build allocates nothing per node.
    fn build(
        &mut self,
        points: &mut [(f64, u32)],
        offset: usize,
        depth: usize,
        coord: &impl Fn(usize, usize) -> f64,
    ) {
        if points.len() <= LEAF {
            self.nodes.push(Node {
                at: 0.0,
                a: Node::LEAF_FLAG | offset as u32,
                b: (offset + points.len()) as u32,
            });
            return;
        }
        // Coordinates in turn: a delay vector's coordinates spread alike.
        let dim = depth % self.dims;
        let mid = points.len() / 2;
        points
            .iter_mut()
            .for_each(|p| p.0 = coord(p.1 as usize, dim));
        points.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
        let at = points[mid].0;
        let me = self.nodes.len();
        self.nodes.push(Node {
            at,
            a: dim as u32,
            b: 0,
        });
        let (left, right) = points.split_at_mut(mid);
        self.build(left, offset, depth + 1, coord);
        let right_node = self.nodes.len() as u32;
        self.build(right, offset + mid, depth + 1, coord);
        self.nodes[me].b = right_node;
    }

    fn len(&self) -> usize {
        self.points.len()
    }

    /// The smallest max-norm distance d ≤ `bound`, d > 0, to a point that `allowed`; every
    /// such point at d is appended to `ties` (none, and `bound` returned, if there is none).
    /// Point j's coordinates are `x[j + k τ]`, k < dims; `q` is those of point `query`.
    #[allow(clippy::too_many_arguments)]
    fn nearest<const M: usize>(
        &self,
        x: &[f64],
        tau: usize,
        query: usize,
        q: &[f64],
        bound: f64,
        allowed: impl Fn(usize) -> bool,
        stack: &mut Vec<(u32, f64)>,
        ties: &mut Vec<u32>,
    ) -> f64 {
        if self.dims == 1 {
            return self.nearest_sorted(x, query, q[0], bound, allowed, ties);
        }
        let first = ties.len();
        let mut best = bound;
        stack.clear();
        stack.push((0, 0.0));
        while let Some((mut node, cell)) = stack.pop() {
            // Neighbours at exactly the best distance count too (ties): only `>` prunes.
            if cell > best {
                continue;
            }
            // Down to a leaf along the nearer children, the farther ones kept for later; the
            // best distance only shrinks, so a far cell beyond it now stays beyond it.
            let (from, to) = loop {
                let Node { at, a, b } = self.nodes[node as usize];
                if a & Node::LEAF_FLAG != 0 {
                    break ((a & !Node::LEAF_FLAG) as usize, b as usize);
                }
                let gap = q[a as usize] - at;
                let far_cell = cell.max(gap.abs());
                let (near, far) = if gap < 0.0 {
                    (node + 1, b)
                } else {
                    (b, node + 1)
                };
                if far_cell <= best {
                    stack.push((far, far_cell));
                }
                node = near;
            };
            for &j in &self.points[from..to] {
                let d = max_distance::<M>(q, x, j as usize, tau);
                if d > best || d == 0.0 {
                    continue;
                }
                if !allowed(j as usize) {
                    continue;
                }
                if d < best {
                    best = d;
                    ties.truncate(first);
                }
                ties.push(j);
            }
        }
        best
    }

    /// [`KdTree::nearest`] for one coordinate: outward from the query's place in the sorted
    /// order, on each side until the gap exceeds the best distance.
    fn nearest_sorted(
        &self,
        x: &[f64],
        query: usize,
        q: f64,
        bound: f64,
        allowed: impl Fn(usize) -> bool,
        ties: &mut Vec<u32>,
    ) -> f64 {
        let first = ties.len();
        let mut best = bound;
        let value = |at: usize| x[self.points[at] as usize];
        // A candidate's own place, or the first position whose value is ≥ q. Either way the
        // values before it are ≤ q and those from it on ≥ q.
        let split = match self.rank.get(query) {
            Some(&at) => at as usize,
            None => self.points.partition_point(|&j| x[j as usize] < q),
        };
        let mut visit = |at: usize, best: &mut f64| -> bool {
            let d = (q - value(at)).abs();
            if d > *best {
                return false;
            }
            let j = self.points[at];
            if d > 0.0 && allowed(j as usize) {
                if d < *best {
                    *best = d;
                    ties.truncate(first);
                }
                ties.push(j);
            }
            true
        };
        for at in (0..split).rev() {
            if !visit(at, &mut best) {
                break;
            }
        }
        for at in split..self.points.len() {
            if !visit(at, &mut best) {
                break;
            }
        }
        best
    }
}

/// The max-norm distance from `q` to point j's delay vector `x[j + k τ]`, k < q.len(). `M`
/// is q.len(), or 0 for a length known only at run time.
#[inline(always)]
fn max_distance<const M: usize>(q: &[f64], x: &[f64], j: usize, tau: usize) -> f64 {
    let m = if M == 0 { q.len() } else { M };
    let q = &q[..m];
    let mut d = 0.0f64;
    if tau == 1 {
        for (a, b) in q.iter().zip(&x[j..j + m]) {
            let v = (a - b).abs();
            d = if v > d { v } else { d };
        }
    } else {
        for (k, a) in q.iter().enumerate() {
            let v = (a - x[j + k * tau]).abs();
            d = if v > d { v } else { d };
        }
    }
    d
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

#[cfg(test)]
mod tests {
    //! The small rules under the search, by hand: the dimension is the first m strictly below
    //! the threshold; the counting sort by box size is stable; the max-norm distance reads
    //! the delay vector at its delays, with m known or not; a tie goes to the point TISEAN's
    //! box walk meets first (the lower-left box, then the latest point). Catches a threshold
    //! compared with ≤, a sort that reorders equal keys, a distance at the wrong delay or of
    //! the wrong norm, and a tie rule of the wrong order.
    use super::*;

    fn row(dim: usize, fraction: f64) -> FnnRow {
        FnnRow {
            dim,
            fraction,
            mean_distance: 0.0,
            rms_distance: 0.0,
            counted: 10,
        }
    }

    #[test]
    fn the_first_dimension_below_the_threshold() {
        let rows = [row(1, 0.5), row(2, 0.01), row(3, 0.009), row(4, 0.0)];
        assert_eq!(chosen_dimension(&rows, 0.01, 10.0).0, Some(3));
        assert_eq!(chosen_dimension(&rows[..2], 0.01, 10.0).0, None);
        let rule = chosen_dimension(&rows, 0.01, 10.0).1;
        assert!(
            rule.contains("below 0.01") && rule.contains("R = 10"),
            "{rule}"
        );
    }

    #[test]
    fn the_sort_by_box_size_is_stable() {
        let e = vec![(2, 'a'), (0, 'b'), (2, 'c'), (1, 'd'), (0, 'e')];
        assert_eq!(
            by_size(e, 3),
            [(0, 'b'), (0, 'e'), (1, 'd'), (2, 'a'), (2, 'c')]
        );
    }

    #[test]
    fn the_max_norm_at_the_delays() {
        let x = [0.0, 1.0, 4.0, 9.0, 16.0, 25.0, 36.0];
        // Point 1 at τ = 2, m = 3: (1, 9, 25); against (0, 10, 20): max(1, 1, 5) = 5.
        let q = [0.0, 10.0, 20.0];
        assert_eq!(max_distance::<3>(&q, &x, 1, 2), 5.0);
        assert_eq!(max_distance::<0>(&q, &x, 1, 2), 5.0);
        // τ = 1: (4, 9, 16) against (0, 10, 20): max(4, 1, 4) = 4.
        assert_eq!(max_distance::<3>(&q, &x, 2, 1), 4.0);
        assert_eq!(max_distance::<0>(&q, &x, 2, 1), 4.0);
        // Only the first M coordinates of the query count.
        assert_eq!(max_distance::<2>(&[4.0, 9.0, 1e9], &x, 2, 1), 0.0);
    }

    #[test]
    fn a_tie_goes_to_the_point_tiseans_walk_meets_first() {
        // Boxes of 1: the query in box (5, 5). Points 0 and 1 in (4, 4), the lower-left box
        // of the 3×3, which TISEAN visits first; point 2 in (5, 5); point 3 in (4, 6).
        let keys = [(4.5, 4.5), (4.2, 4.9), (5.5, 5.5), (4.5, 6.5)];
        let key = |j: usize| keys[j];
        // Within a box the latest point first: 1 before 0.
        assert_eq!(tisean_choice((5.5, 5.5), &[0, 1, 2, 3], 1.0, key), 1);
        assert_eq!(tisean_choice((5.5, 5.5), &[2, 3], 1.0, key), 3);
        assert_eq!(tisean_choice((5.5, 5.5), &[2], 1.0, key), 2);
    }
}

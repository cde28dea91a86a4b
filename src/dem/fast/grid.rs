//! The Verlet list in slot numbering, its cell grid, and the compaction of the listed pairs
//! into the touching ones.

use super::*;

/// The Verlet list in slot numbering (same skin and validity rule as the reference's,
/// [`crate::dem::neighbours`]), with its wall candidates grouped by wall.
pub(super) struct List {
    /// 2R + skin, m.
    pub(super) cutoff: f64,
    /// skin/2, m.
    pub(super) trigger: f64,
    /// The near lists' margin, [`NEAR_FRACTION`] of the skin, m.
    pub(super) margin: f64,
    pub(super) radius: f64,
    pub(super) pi: Vec<u32>,
    pub(super) pj: Vec<u32>,
    /// Candidates per wall, in the order of [`Wall::ALL`], each in slot order.
    pub(super) walls: [Vec<u32>; 6],
    /// Positions at the last build.
    pub(super) reference: Rows,
    pub(super) reference_floor: f64,
    pub(super) builds: u64,
    pub(super) cell_head: Vec<u32>,
    pub(super) cell_next: Vec<u32>,
    pub(super) cell_of: Vec<u32>,
    pub(super) pairs_scratch: Vec<(u32, u32)>,
}

pub(super) const EMPTY: u32 = u32::MAX;

/// The cell grid over the grains' bounding box, cells of side ≥ `c`.
pub(super) struct Grid {
    pub(super) lo: [f64; 3],
    pub(super) c: f64,
    pub(super) dims: [usize; 3],
}

impl Grid {
    pub(super) fn over(x: &Rows, c: f64) -> Grid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for r in &x.0 {
            for k in 0..3 {
                lo[k] = lo[k].min(r.0[k]);
                hi[k] = hi[k].max(r.0[k]);
            }
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / c).floor() as usize + 1).max(1));
        Grid { lo, c, dims }
    }

    #[inline(always)]
    pub(super) fn coords(&self, p: P4) -> [usize; 3] {
        let p = p.0;
        [0, 1, 2].map(|k| (((p[k] - self.lo[k]) / self.c) as usize).min(self.dims[k] - 1))
    }

    #[inline(always)]
    pub(super) fn id(&self, [a, b, d]: [usize; 3]) -> usize {
        (d * self.dims[1] + b) * self.dims[0] + a
    }

    /// The cell's rank in the grains' order: z, then y, then x (x fastest) for one partition;
    /// for several, x, then y, then z, so that a partition is a slab across x and a block of
    /// partitions shares with the next only the pairs across one cell layer of a y–z plane.
    /// Within z-major order a partition's pairs reached ≈ 1.7 partitions past it (≈ 3400 of
    /// 16 000 slots), which the next thread then read and wrote after this one
    /// (BENCHMARKS, 2026-12-22, sixth session).
    #[inline(always)]
    pub(super) fn rank(&self, [a, b, d]: [usize; 3], slabs: bool) -> usize {
        if slabs {
            (a * self.dims[1] + b) * self.dims[2] + d
        } else {
            self.id([a, b, d])
        }
    }

    pub(super) fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
}

impl List {
    pub(super) fn new(radius: f64, n: usize) -> List {
        let skin = SKIN_FRACTION * radius;
        List {
            cutoff: 2.0 * radius + skin,
            trigger: 0.5 * skin,
            margin: NEAR_FRACTION * skin,
            radius,
            pi: Vec::with_capacity(8 * n),
            pj: Vec::with_capacity(8 * n),
            walls: std::array::from_fn(|_| Vec::with_capacity(n)),
            reference: Rows::zeros(n),
            reference_floor: 0.0,
            builds: 0,
            cell_head: Vec::new(),
            cell_next: vec![EMPTY; n],
            cell_of: vec![0; n],
            pairs_scratch: Vec::with_capacity(8 * n),
        }
    }

    /// Build the list at positions `x` (slot numbering), sorted by (i, j).
    pub(super) fn rebuild(&mut self, x: &Rows, walls: &BoxWalls, floor_z: f64) {
        let n = x.0.len();
        self.builds += 1;
        self.reference.0.clone_from(&x.0);
        self.reference_floor = floor_z;
        let reach = self.radius + 2.0 * self.trigger;
        for w in self.walls.iter_mut() {
            w.clear();
        }
        for k in 0..n {
            let p = x.get(k);
            for (m, (_, distance, _)) in walls.distances(&p, floor_z).into_iter().enumerate() {
                if distance < reach {
                    self.walls[m].push(k as u32);
                }
            }
        }
        self.pi.clear();
        self.pj.clear();
        if n < 2 {
            return;
        }
        let g = Grid::over(x, self.cutoff);
        self.cell_head.clear();
        self.cell_head.resize(g.cells(), EMPTY);
        self.cell_next.resize(n, EMPTY);
        self.cell_of.resize(n, 0);
        for k in 0..n {
            let id = g.id(g.coords(x.0[k]));
            self.cell_of[k] = id as u32;
            self.cell_next[k] = self.cell_head[id];
            self.cell_head[id] = k as u32;
        }
        let c2 = self.cutoff * self.cutoff;
        let pairs = &mut self.pairs_scratch;
        pairs.clear();
        for k in 0..n {
            let [a, b, d] = g.coords(x.0[k]);
            for dz in d.saturating_sub(1)..=(d + 1).min(g.dims[2] - 1) {
                for dy in b.saturating_sub(1)..=(b + 1).min(g.dims[1] - 1) {
                    for dx in a.saturating_sub(1)..=(a + 1).min(g.dims[0] - 1) {
                        let mut j = self.cell_head[g.id([dx, dy, dz])];
                        while j != EMPTY {
                            let ju = j as usize;
                            if ju > k {
                                let (pj, pk) = (x.0[ju].0, x.0[k].0);
                                let (ex, ey, ez) = (pj[0] - pk[0], pj[1] - pk[1], pj[2] - pk[2]);
                                if ex * ex + ey * ey + ez * ez < c2 {
                                    pairs.push((k as u32, j));
                                }
                            }
                            j = self.cell_next[ju];
                        }
                    }
                }
            }
        }
        pairs.sort_unstable();
        self.pi.extend(pairs.iter().map(|p| p.0));
        self.pj.extend(pairs.iter().map(|p| p.1));
    }
}

/// One partition's touching pairs of one evaluation, as slots: the first `len` of `i`, `j`
/// (longer, for the compaction's whole-register stores); `over` if one is closer than the
/// overlap guard.
#[derive(Default)]
pub(super) struct Touching {
    pub(super) i: Vec<u32>,
    pub(super) j: Vec<u32>,
    pub(super) len: usize,
    pub(super) over: bool,
}

impl Touching {
    pub(super) fn with_room(n: usize) -> Touching {
        let mut t = Touching::default();
        t.reserve(n);
        t
    }

    pub(super) fn reserve(&mut self, n: usize) {
        for v in [&mut self.i, &mut self.j] {
            if v.len() < n {
                v.resize(n, 0);
            }
        }
    }
}

/// Writes the listed pairs closer than √c2 to `out_i`, `out_j` (each at least [`LANES`]
/// longer than the list) in list order, without a branch; returns how many, and whether one is
/// closer than √guard2. Every slot in `pi`, `pj` must be < the length of `x`: the list is
/// built from those grains ([`List::rebuild`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn touching_pairs(
    x: &[P4],
    pi: &[u32],
    pj: &[u32],
    c2: f64,
    guard2: f64,
    out_i: &mut [u32],
    out_j: &mut [u32],
    simd: bool,
) -> (usize, bool) {
    assert!(
        out_i.len() >= pi.len() + LANES && out_j.len() >= pi.len() + LANES && pj.len() == pi.len()
    );
    debug_assert!(pi.iter().chain(pj).all(|&k| (k as usize) < x.len()));
    let (mut m, mut over, mut k) = (0, false, 0);
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: the CPU has AVX2 (`simd`); the slots and lengths are as documented above.
        (m, over, k) = unsafe { avx2::touching_pairs(x, pi, pj, c2, guard2, out_i, out_j) };
    }
    let _ = simd;
    for k in k..pi.len() {
        // SAFETY: k < pi.len() = pj.len(); every slot < x.len() (documented above);
        // m ≤ k < out.len().
        unsafe {
            let (i, j) = (*pi.get_unchecked(k), *pj.get_unchecked(k));
            let (a, b) = (x.get_unchecked(i as usize).0, x.get_unchecked(j as usize).0);
            let (touching, close) = closeness([0, 1, 2].map(|c| a[c] - b[c]), c2, guard2);
            *out_i.get_unchecked_mut(m) = i;
            *out_j.get_unchecked_mut(m) = j;
            over |= close;
            m += touching as usize;
        }
    }
    (m, over)
}

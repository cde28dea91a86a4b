//! The fast engine (issue 18): the reference's physics (paper eqs. 1–3, SPEC §2–3) and
//! velocity Verlet step, laid out for speed. The reference ([`crate::dem::Engine`]) stays the
//! simple one; this one is held to the same claims by the conformance suite
//! (every test over `support::engines()`) and to the reference's trajectories by
//! `tests/fast_engine.rs`.
//!
//! What differs, and why it is faster (each step measured in `reference/BENCHMARKS.md`):
//! - **Rows.** Every per-grain vector (x, v, ω, their evaluation values, F, T) is one aligned
//!   row (x, y, z, 0) a grain, the only copy of it (`P4`, `Rows`): the pair kernel loads a
//!   contact's two grains with two loads a quantity, and one pass a step kicks, drifts and
//!   checks the list's displacement with one 4-lane operation a grain and quantity.
//! - **One pass over the grains a step.** The step's second half-kick, and the sum of the
//!   force partitions, are left to the next step's first pass (`FastEngine::pending`), which
//!   then also sets F and T to the weight and zero for the next evaluation: each grain's rows
//!   are read and written once a step, not four times. What the engine reports (state,
//!   carry, energies, bed) completes the pending half with the same operations.
//! - **Cell order.** Every [`REORDER_EVERY`] steps the grains are renumbered in the order of
//!   the neighbour grid's cells, so the partners of a contact sit close in memory: z-major for
//!   one partition, x-major for several, so that each partition is a slab ([`Grid::rank`]).
//!   The scene's numbering is kept in `id` and is what [`DemEngine::state`] and the carry report.
//! - **Contacts first, then forces.** A first pass over the near pairs writes the slots of the
//!   pairs that touch into a compact buffer, without a branch. The near pairs are the listed
//!   pairs closer than 2R + a twentieth of the skin when last filtered ([`NEAR_FRACTION`]),
//!   filtered again when a bound on how much closer any two grains have come since reaches
//!   that margin ([`Moved::approach`]): a bed in flight lists many pairs that do not touch.
//!   The touching pairs, and so the bits, are the ones the whole list gives. The force pass then
//!   runs over touching pairs only, [`LANES`] at a time, with the viscous/Coulomb choice of
//!   eq. 2 and the clamp of eq. 1 made by selection, not branches (one branch skips the
//!   Coulomb lanes' √ and division where all four contacts are viscous). The AVX2 kernel
//!   transposes the rows into components in registers and its forces back into rows.
//!   Compiled for AVX2 when the CPU has it (four lanes in one register; the whole step then
//!   is), else SSE2; both give the same bits, because no fused multiply–add is used and every
//!   lane does the IEEE operations of one contact or grain component.
//! - **Walls** by [`ContactLaw::evaluate_on_axis`]: the reference's law written out for a
//!   normal along a coordinate axis, the same values without the normal's zero terms. Each
//!   partition does its own grains' wall contacts, before its pairs and into its buffers.
//! - **Partitions.** For large N the listed pairs are split by the first grain's slot into
//!   [`partitions`] parts, each compacted and evaluated on its own, whose forces go to separate
//!   buffers, summed in a fixed order. The number of parts depends on N only, so the bits do
//!   not depend on the number of threads. The parts run on the engine's own helper threads
//!   ([`crate::dem::pool`]), started once by `set_threads`, not per step.
//!
//! Determinism and resume: the sums run in an order fixed by the slots of the touching pairs,
//! which the list's extra (non-touching) pairs do not change; the renumbering happens at fixed
//! steps; the carry holds the slot order. So a resumed run repeats a run never stopped bit for
//! bit (`tests/checkpoint.rs`, `tests/fast_engine.rs`).

use crate::dem::contact::{Clamp, ContactLaw};
use crate::dem::engine::{Bed, Carry, Contacts, DemEngine, Other, Params};
use crate::dem::ledger::{Energies, Flows};
use crate::dem::pool::Pool;
use crate::dem::walls::{BoxWalls, Wall};
use crate::dem::{State, StepError, Vec3};
use crate::scene::{DampingVelocity, EngineKind, Integrator, LeverArm, Motion, Scene};
use std::sync::{Mutex, PoisonError};

/// Contacts evaluated together in the pair kernel: one AVX2 register of f64.
pub const LANES: usize = 4;

/// Steps between renumberings of the grains into cell order. A granular bed rearranges over
/// many thousands of steps at δt ≈ 1e-7 s, so this keeps the order fresh at a cost of one
/// extra list build per 1000 steps.
pub const REORDER_EVERY: u64 = 1000;

/// Skin of the Verlet list as a fraction of R, as the reference's (measured there).
const SKIN_FRACTION: f64 = crate::dem::neighbours::SKIN_FRACTION;

/// Margin of the near lists as a fraction of the skin. Each partition keeps the listed pairs
/// closer than 2R + margin ([`Part::near`]) and looks for touching pairs among those only,
/// until the bound on how much closer two grains have come since ([`FastEngine::near_drift`])
/// reaches the margin. In a bed in flight most listed pairs do not touch: in the bench's box
/// of 16 000 grains shaken at 15 Hz, late in its first 0.01 s, 17 200 listed pairs a step
/// against 74 touching and 1040 nearer than a twentieth of the skin. Margins of 0.02–0.05
/// skin ran that box equally fast, 0.1 and 0.2 slower (BENCHMARKS, 2026-12-23).
const NEAR_FRACTION: f64 = 0.05;

/// Number of force partitions for `n` grains: one below 2000 grains (the reduction would cost
/// more than a second thread saves), then one per 2000 grains up to [`MAX_PARTITIONS`].
pub fn partitions(n: usize) -> usize {
    (n / 2000).clamp(1, MAX_PARTITIONS)
}

/// The most force partitions (and so the most threads the pair pass can use).
pub const MAX_PARTITIONS: usize = 8;

/// The pair pass's mutable buffers, lent to the threads of [`Pool::run`]: partition q's
/// forces go to `parts[q]`, partition 0's to the engine's own `f0`, `t0`.
struct Shards {
    parts: *mut Part,
    f0: *mut Rows,
    t0: *mut Rows,
}

// SAFETY: the threads reach disjoint partitions through these pointers (see their one use).
unsafe impl Sync for Shards {}

/// One grain's vector (x, y, z, 0) in one aligned 256-bit word: the AVX2 kernel and the
/// compaction load a pair's two rows with two loads instead of six gathers (Zen 3 gathers
/// cost several µops a lane), and the per-grain passes update a grain with one instruction.
/// The fourth lane stays 0: it starts 0 and every update adds or scales zeros there.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
struct P4([f64; 4]);

impl P4 {
    #[inline(always)]
    fn vec3(self) -> Vec3 {
        Vec3::new(self.0[0], self.0[1], self.0[2])
    }
}

/// A per-grain vector quantity (position, velocity, spin, force, torque), one [`P4`] row a
/// grain in slot order: the only copy, read by the kernel and written by the passes (two
/// layouts of the same state cost a packing pass and twice the cache, BENCHMARKS
/// "2026-12-22").
#[derive(Clone, Debug, Default)]
struct Rows(Vec<P4>);

impl Rows {
    fn zeros(n: usize) -> Rows {
        Rows(vec![P4::default(); n])
    }

    fn from_vecs(rows: impl Iterator<Item = Vec3>) -> Rows {
        Rows(rows.map(|p| P4([p.x, p.y, p.z, 0.0])).collect())
    }

    #[inline(always)]
    fn get(&self, i: usize) -> Vec3 {
        self.0[i].vec3()
    }

    #[inline(always)]
    fn add(&mut self, i: usize, v: Vec3) {
        let r = &mut self.0[i].0;
        r[0] += v.x;
        r[1] += v.y;
        r[2] += v.z;
    }

    fn fill(&mut self, row: P4) {
        self.0.fill(row);
    }

    /// Rearrange so that new slot k holds old slot `order[k]`.
    fn permute(&mut self, order: &[u32], scratch: &mut Vec<P4>) {
        scratch.clear();
        scratch.extend(order.iter().map(|&o| self.0[o as usize]));
        std::mem::swap(&mut self.0, scratch);
    }
}

/// The Verlet list in slot numbering (same skin and validity rule as the reference's,
/// [`crate::dem::neighbours`]), with its wall candidates grouped by wall.
struct List {
    /// 2R + skin, m.
    cutoff: f64,
    /// skin/2, m.
    trigger: f64,
    /// The near lists' margin, [`NEAR_FRACTION`] of the skin, m.
    margin: f64,
    radius: f64,
    pi: Vec<u32>,
    pj: Vec<u32>,
    /// Candidates per wall, in the order of [`Wall::ALL`], each in slot order.
    walls: [Vec<u32>; 6],
    /// Positions at the last build.
    reference: Rows,
    reference_floor: f64,
    builds: u64,
    cell_head: Vec<u32>,
    cell_next: Vec<u32>,
    cell_of: Vec<u32>,
    pairs_scratch: Vec<(u32, u32)>,
}

const EMPTY: u32 = u32::MAX;

/// The cell grid over the grains' bounding box, cells of side ≥ `c`.
struct Grid {
    lo: [f64; 3],
    c: f64,
    dims: [usize; 3],
}

impl Grid {
    fn over(x: &Rows, c: f64) -> Grid {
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
    fn coords(&self, p: P4) -> [usize; 3] {
        let p = p.0;
        [0, 1, 2].map(|k| (((p[k] - self.lo[k]) / self.c) as usize).min(self.dims[k] - 1))
    }

    #[inline(always)]
    fn id(&self, [a, b, d]: [usize; 3]) -> usize {
        (d * self.dims[1] + b) * self.dims[0] + a
    }

    /// The cell's rank in the grains' order: z, then y, then x (x fastest) for one partition;
    /// for several, x, then y, then z, so that a partition is a slab across x and a block of
    /// partitions shares with the next only the pairs across one cell layer of a y–z plane.
    /// Within z-major order a partition's pairs reached ≈ 1.7 partitions past it (≈ 3400 of
    /// 16 000 slots), which the next thread then read and wrote after this one
    /// (BENCHMARKS, 2026-12-22, sixth session).
    #[inline(always)]
    fn rank(&self, [a, b, d]: [usize; 3], slabs: bool) -> usize {
        if slabs {
            (a * self.dims[1] + b) * self.dims[2] + d
        } else {
            self.id([a, b, d])
        }
    }

    fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
}

impl List {
    fn new(radius: f64, n: usize) -> List {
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
    fn rebuild(&mut self, x: &Rows, walls: &BoxWalls, floor_z: f64) {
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
struct Touching {
    i: Vec<u32>,
    j: Vec<u32>,
    len: usize,
    over: bool,
}

impl Touching {
    fn with_room(n: usize) -> Touching {
        let mut t = Touching::default();
        t.reserve(n);
        t
    }

    fn reserve(&mut self, n: usize) {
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
fn touching_pairs(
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
            let (dx, dy, dz) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
            let d2 = dx * dx + dy * dy + dz * dz;
            *out_i.get_unchecked_mut(m) = i;
            *out_j.get_unchecked_mut(m) = j;
            over |= d2 < guard2;
            m += (d2 < c2) as usize;
        }
    }
    (m, over)
}

/// One partition's work and output: its touching pairs, its force and torque buffers (empty
/// for partition 0, which writes the engine's own) and its sums.
#[derive(Default)]
struct Part {
    /// The partition's first slot, n q / P: its pairs (i, j) have i ≥ this and j > i.
    from: usize,
    /// One past the last slot its pairs can write (the largest j + 1, at least the next
    /// partition's `from`), set at each build of the list ([`FastEngine::split_list`]): its
    /// buffers are zero outside [from, to), so a pending merge reads and zeroes only those rows.
    /// In cell order a pair's j is within a few cell layers of i, so this is n/P plus a few
    /// layers, not n − from (BENCHMARKS, 2026-12-22, fourth session: at N = 16 000, 8
    /// partitions, a settle 3.3× faster).
    to: usize,
    /// Its ranges of the list, set at each build.
    ranges: Ranges,
    /// Its listed pairs closer than 2R + margin when last filtered ([`NEAR_FRACTION`]), in
    /// list order: a superset of its touching pairs while [`FastEngine::near_drift`] is below
    /// the margin, so `touching` is the same found from these as from the whole range (its
    /// `over` is not used: the guard is checked on `touching`).
    near: Touching,
    touching: Touching,
    f: Rows,
    t: Rows,
    sums: Sums,
    wall_sums: WallSums,
}

/// A partition's ranges of the Verlet list ([`FastEngine::split_list`]).
#[derive(Clone, Copy, Default)]
struct Ranges {
    /// The listed pairs whose first slot lies in [from, next `from`).
    pairs: (usize, usize),
    /// The wall candidates ([`List::walls`]) in [from, next `from`), its own grains, a range a
    /// wall.
    walls: [(usize, usize); 6],
}

/// A partition's wall contacts: their sums, their numbers by kind, and the first (wall index,
/// slot, overlap) beyond the overlap guard.
#[derive(Clone, Copy, Default)]
struct WallSums {
    sums: Sums,
    floor: u32,
    ceiling: u32,
    side: u32,
    first_over: Option<(usize, usize, f64)>,
}

#[derive(Clone, Copy, Default)]
struct Sums {
    f_part: f64,
    elastic: f64,
    normal_power: f64,
    friction_power: f64,
    violations: u64,
}

impl Sums {
    /// Add `o`'s into these: the one fold of a partition's walls' and pairs' sums.
    fn add(&mut self, o: &Sums) {
        self.f_part += o.f_part;
        self.elastic += o.elastic;
        self.normal_power += o.normal_power;
        self.friction_power += o.friction_power;
        self.violations += o.violations;
    }
}

/// Constants of the pair kernel.
#[derive(Clone, Copy)]
struct PairLaw {
    law: ContactLaw,
    d_contact: f64,
    radius: f64,
    /// ℓ = R − this · α: 0 for ℓ = R (then exactly R), ½ for LIGGGHTS' R − α/2 (SPEC §4).
    lever_per_overlap: f64,
}

/// The fast engine: the state in slots (cell order), the Verlet list and the buffers the step
/// reuses. It reports everything in the scene's numbering ([`DemEngine`]).
pub struct FastEngine {
    params: Params,
    step: u64,
    box_z: f64,
    box_v: f64,
    /// Positions, velocities, spins, forces, torques, and the velocities and spins the forces
    /// are evaluated with (SPEC §3's damping velocity), by slot.
    x: Rows,
    v: Rows,
    w: Rows,
    f: Rows,
    t: Rows,
    ve: Rows,
    we: Rows,
    /// Scene index of the grain in each slot.
    id: Vec<u32>,
    /// The last step's second half is pending: the partitions' forces are not yet added into
    /// `f`, `t`, and `v`, `w` hold v(n − ½), ω(n − ½), without the half-kick by F(n), T(n). The
    /// next step's first pass does both before its own half-kick, so that each grain's rows
    /// are read once a step (BENCHMARKS "2026-12-22 (third session)"); [`FastEngine::completed`]
    /// does the same operations for what the engine reports. False after `new` and `resume`.
    pending: bool,
    list: List,
    /// A bound, m, on how much closer any two grains have come since the near lists were
    /// filtered ([`Part::near`]): the sum of the steps' [`Moved::approach`]. ∞ until the first
    /// filter. A pair filtered out was at least 2R + margin apart, so it cannot touch before
    /// this reaches the margin, when the lists are filtered again.
    near_drift: f64,
    parts: Vec<Part>,
    box_accel: f64,
    f_part: f64,
    elastic: f64,
    powers: [f64; 4],
    flows: Flows,
    contacts: Contacts,
    /// Use the AVX2 build of the pair kernel (when the CPU has it).
    simd: bool,
    /// Threads for the pair forces (at most one per partition; the bits do not depend on it).
    threads: usize,
    /// The helper threads of the pair pass, started by `set_threads` (none for one thread).
    pool: Option<Pool>,
    scratch: Vec<P4>,
    order_scratch: Vec<u32>,
    /// (cell, scene index, slot) of each grain at a renumbering.
    keyed: Vec<(u32, u32, u32)>,
}

impl FastEngine {
    /// Build the engine and evaluate the forces of the initial state, as
    /// [`crate::dem::Engine::new`].
    pub fn new(scene: &Scene, state: State) -> Result<FastEngine, StepError> {
        let n = state.positions.len();
        let rows = |v: &[Vec3]| Rows::from_vecs(v.iter().copied());
        let mut e = FastEngine::with_parts(
            scene,
            &state,
            rows(&state.positions),
            rows(&state.velocities),
            rows(&state.spins),
            (0..n as u32).collect(),
        );
        if e.params.motion != Motion::Coupled {
            (e.box_z, e.box_v) = e.params.imposed_box(e.time());
        }
        e.ve.clone_from(&e.v);
        e.we.clone_from(&e.w);
        // What a step's first pass leaves in F and T before the contacts add to them.
        e.f.fill(weight(&e.params));
        e.t.fill(P4::default());
        let box_v = e.box_v;
        e.evaluate(box_v, Ok(true), true)?;
        e.merge_partitions();
        e.flows = Flows::default();
        Ok(e)
    }

    /// Continue a run from a state and its carry, as [`crate::dem::Engine::resume`]; the carry's
    /// slot order (absent in a reference engine's carry: then the scene's numbering) is restored.
    pub fn resume(scene: &Scene, state: State, carry: Carry) -> Result<FastEngine, String> {
        let n = state.positions.len();
        if carry.force.len() != n || carry.torque.len() != n {
            return Err(format!(
                "the carry holds forces for {} and torques for {} grains, the state {n}",
                carry.force.len(),
                carry.torque.len()
            ));
        }
        if carry.gear.is_some() || scene.run.integrator != Integrator::Verlet {
            return Err("the fast engine continues velocity Verlet runs only".into());
        }
        let id: Vec<u32> = match &carry.order {
            Some(o) => o.clone(),
            None => (0..n as u32).collect(),
        };
        let mut seen = vec![false; n];
        for &i in &id {
            match seen.get_mut(i as usize) {
                Some(s) if !*s => *s = true,
                _ => {
                    return Err(format!(
                        "the carry's slot order is not a permutation of the {n} grains"
                    ))
                }
            }
        }
        if id.len() != n {
            return Err(format!(
                "the carry's slot order holds {} grains, the state {n}",
                id.len()
            ));
        }
        let by_slot = |v: &[Vec3]| Rows::from_vecs(id.iter().map(|&i| v[i as usize]));
        let by_slot_rows =
            |v: &[[f64; 3]]| Rows::from_vecs(id.iter().map(|&i| Vec3::from(v[i as usize])));
        let mut e = FastEngine::with_parts(
            scene,
            &state,
            by_slot(&state.positions),
            by_slot(&state.velocities),
            by_slot(&state.spins),
            id.clone(),
        );
        e.f = by_slot_rows(&carry.force);
        e.t = by_slot_rows(&carry.torque);
        e.ve.clone_from(&e.v);
        e.we.clone_from(&e.w);
        e.box_accel = carry.box_accel;
        e.f_part = carry.f_part;
        e.elastic = carry.elastic_j;
        e.powers = carry.powers_w;
        e.flows = carry.flows;
        e.contacts = carry.contacts;
        Ok(e)
    }

    fn with_parts(
        scene: &Scene,
        state: &State,
        x: Rows,
        v: Rows,
        w: Rows,
        id: Vec<u32>,
    ) -> FastEngine {
        let params = Params::from_scene(scene);
        let n = id.len();
        let parts = (0..partitions(n))
            .map(|p| Part {
                from: n * p / partitions(n),
                to: n,
                ranges: Ranges::default(),
                wall_sums: WallSums::default(),
                f: if p == 0 {
                    Rows::default()
                } else {
                    Rows::zeros(n)
                },
                t: if p == 0 {
                    Rows::default()
                } else {
                    Rows::zeros(n)
                },
                sums: Sums::default(),
                // The list's initial capacity, so that a warm step does not allocate.
                near: Touching::with_room(8 * n + LANES),
                touching: Touching::with_room(8 * n + LANES),
            })
            .collect();
        FastEngine {
            list: List::new(params.radius, n),
            params,
            step: state.step,
            box_z: state.box_z,
            box_v: state.box_v,
            x,
            v,
            w,
            f: Rows::zeros(n),
            t: Rows::zeros(n),
            ve: Rows::zeros(n),
            we: Rows::zeros(n),
            id,
            pending: false,
            near_drift: f64::INFINITY,
            parts,
            box_accel: 0.0,
            f_part: 0.0,
            elastic: 0.0,
            powers: [0.0; 4],
            flows: Flows::default(),
            contacts: Contacts::default(),
            simd: simd_available(),
            threads: 1,
            pool: None,
            scratch: Vec::with_capacity(n),
            order_scratch: Vec::with_capacity(n),
            keyed: Vec::with_capacity(n),
        }
    }

    /// Renumber the grains in the order of the neighbour grid's cells ([`Grid::rank`]), ties
    /// by scene index, so that the result depends on the positions only.
    fn reorder(&mut self) {
        let n = self.id.len();
        if n < 2 {
            return;
        }
        let g = Grid::over(&self.x, self.list.cutoff);
        let slabs = self.parts.len() > 1;
        let keyed = &mut self.keyed;
        keyed.clear();
        keyed.extend((0..n).map(|k| {
            let c = g.rank(g.coords(self.x.0[k]), slabs) as u32;
            (c, self.id[k], k as u32)
        }));
        keyed.sort_unstable();
        let order = &mut self.order_scratch;
        order.clear();
        order.extend(keyed.iter().map(|t| t.2));
        for s in [
            &mut self.x,
            &mut self.v,
            &mut self.w,
            &mut self.ve,
            &mut self.we,
        ] {
            s.permute(order, &mut self.scratch);
        }
        for (id, t) in self.id.iter_mut().zip(keyed.iter()) {
            *id = t.1;
        }
    }

    /// One velocity Verlet step, as the reference's (SPEC §3). Inlined, with the force
    /// evaluation, into `avx2::verlet_step`.
    #[inline(always)]
    fn verlet_step(&mut self) -> Result<(), StepError> {
        let p = &self.params;
        let dt = p.dt;
        let h = 0.5 * dt;
        let (km, ki) = half_kicks(p);
        let predicted = p.damping_velocity == DampingVelocity::Predicted;
        // The box first: its drift reads only the box's own state, and the grains' pass below
        // needs the new floor for the list's displacement check.
        self.step += 1;
        let box_v_eval = match p.motion {
            Motion::Coupled => {
                let dv = h * self.box_accel;
                self.box_v += dv;
                self.box_z += self.box_v * dt;
                if predicted {
                    self.box_v + dv
                } else {
                    self.box_v
                }
            }
            Motion::Prescribed | Motion::Fixed => {
                let (z, v) = p.imposed_box(self.step as f64 * dt);
                self.box_z = z;
                self.box_v = v;
                v
            }
        };
        let kick = Kick {
            km,
            ki,
            dt,
            predicted,
            trigger2: self.list.trigger * self.list.trigger,
            floor_shift: self.box_z - self.list.reference_floor,
            weight: weight(p),
        };
        let (rotation, pending, simd) = (p.rotation, self.pending, self.simd);
        let threads = self.team();
        // The rows are lent to the passes for this block only (`Lent` holds raw pointers).
        let moved = {
            let lent = Lent::of(self);
            // Thread h takes the slots of its block of partitions, which its pair pass then
            // reads (`contact_forces`); one thread's block is every slot. A slot's update does
            // not depend on which thread does it.
            let pass = |h: usize| {
                let (lo, hi) = lent.slots(h, threads);
                // SAFETY: the blocks' slot ranges are disjoint, and every pass ends before this
                // block, and so `lent`'s loan of `self`'s rows, does (`run` returns only when its
                // threads are done).
                first_half_of(
                    unsafe { lent.range(lo, hi) },
                    &kick,
                    rotation,
                    pending,
                    simd,
                )
            };
            if threads == 1 {
                pass(0)
            } else {
                let seen = Mutex::new(Moved::none());
                let pool = self.pool.as_ref().expect("set_threads starts the pool");
                pool.run(&|h: usize| {
                    if h < threads {
                        let m = pass(h);
                        let mut seen = seen.lock().unwrap_or_else(PoisonError::into_inner);
                        *seen = seen.merge(m);
                    }
                });
                seen.into_inner().unwrap_or_else(PoisonError::into_inner)
            }
        };
        self.pending = false;
        self.near_drift += moved.approach(dt);
        let stale = if moved.bad {
            // The first grain the pass flagged, by its rule.
            let reference = &self.list.reference.0;
            let flagged = (self.x.0.iter().zip(reference))
                .position(|(x, r)| !(displacement(x.0, r.0, 0.0).0 < f64::INFINITY));
            Err(flagged.unwrap_or(0))
        } else {
            Ok(moved.stale || self.list.builds == 0)
        };
        let reorder = self.step.is_multiple_of(REORDER_EVERY);
        self.evaluate(box_v_eval, stale, reorder)?;
        // The grains' second half-kick is left to the next step's first pass (`pending`).
        self.pending = true;
        if self.params.motion == Motion::Coupled {
            self.box_v += h * self.box_accel;
        }
        Ok(())
    }

    /// Forces and torques at the current positions with the evaluation velocities, the box
    /// acceleration and the ledger's flows, as the reference's `evaluate`. `stale` says
    /// whether the list must be rebuilt, or which slot holds a non-finite position. F, T and
    /// the partitions' buffers must hold the weight and zeros (the step's first pass leaves
    /// them so); the partitions' forces are left in their buffers (`pending`).
    #[inline(always)]
    fn evaluate(
        &mut self,
        box_v_eval: f64,
        stale: Result<bool, usize>,
        reorder: bool,
    ) -> Result<(), StepError> {
        let t = self.time();
        let stale = match stale {
            Ok(s) => s,
            Err(slot) => {
                return Err(StepError::NonFinite {
                    time_s: t,
                    particle: self.id[slot] as usize,
                })
            }
        };
        if reorder {
            self.reorder();
        }
        if stale || reorder {
            self.list.rebuild(&self.x, &self.params.walls, self.box_z);
            self.split_list();
        }
        // `!(<)`: a NaN bound filters too.
        let refilter = stale || reorder || !(self.near_drift < self.list.margin);
        if refilter {
            self.near_drift = 0.0;
        }
        if !(self.box_z.is_finite() && box_v_eval.is_finite()) {
            return Err(StepError::NonFinite {
                time_s: t,
                particle: usize::MAX,
            });
        }
        let sums = self.contact_forces(box_v_eval, refilter)?;
        self.f_part = sums.f_part;
        self.elastic = sums.elastic;
        let p = &self.params;
        let (box_accel, damper_power, base_power) =
            p.primary_response(t, self.box_z, box_v_eval, sums.f_part);
        self.box_accel = box_accel;
        let new = [
            sums.normal_power,
            sums.friction_power,
            damper_power,
            base_power,
        ];
        self.flows.add_trapezoid(0.5 * p.dt, &self.powers, &new);
        self.powers = new;
        Ok(())
    }

    /// The partitions' forces and torques added into the engine's, each slot's by the one rule
    /// of [`FastEngine::completed`] (its F and T, not its kick), and their buffers zeroed for
    /// the next evaluation: `new`'s evaluation, which no step's first pass follows.
    fn merge_partitions(&mut self) {
        let pending = std::mem::replace(&mut self.pending, true);
        let merged: Vec<[P4; 4]> = (0..self.id.len()).map(|k| self.completed(k)).collect();
        self.pending = pending;
        for (k, [f, t, _, _]) in merged.into_iter().enumerate() {
            (self.f.0[k], self.t.0[k]) = (f, t);
        }
        for part in &mut self.parts[1..] {
            part.f.fill(P4::default());
            part.t.fill(P4::default());
        }
    }

    /// The threads of a step's passes: the engine's, at most one a partition. Every step is
    /// threaded, also with few contacts: each thread's passes touch only its own block's rows
    /// (its grains' walls and pairs, and one cell layer of the next block's), so a second
    /// thread halves the per-grain pass, which bounds a box with few contacts (BENCHMARKS,
    /// 2026-12-22, sixth session: the shaken box at N = 16 000, 101 against 69 Mps with a
    /// gate on 2000 touching pairs a thread).
    fn team(&self) -> usize {
        self.threads.clamp(1, self.parts.len())
    }

    /// Each partition's range of the list and of the slots it writes, after a build of the
    /// list (sorted by (i, j)): partition q takes the pairs whose first slot lies in
    /// [from_q, from_{q+1}), a contiguous range, and writes rows i and j of them.
    fn split_list(&mut self) {
        let (pi, pj) = (&self.list.pi, &self.list.pj);
        let n = self.id.len();
        let mut next = [n; MAX_PARTITIONS];
        for (q, part) in self.parts.iter().enumerate().skip(1) {
            next[q - 1] = part.from;
        }
        for (part, &next) in self.parts.iter_mut().zip(&next) {
            let a = pi.partition_point(|&i| (i as usize) < part.from);
            let b = pi.partition_point(|&i| (i as usize) < next);
            let last = pj[a..b].iter().max().map_or(0, |&j| j as usize + 1);
            for (range, list) in part.ranges.walls.iter_mut().zip(&self.list.walls) {
                let at = |slot: usize| list.partition_point(|&k| (k as usize) < slot);
                *range = (at(part.from), at(next));
            }
            part.ranges.pairs = (a, b);
            part.to = next.max(last);
        }
    }

    /// `row(k)` of every slot k, in the scene's numbering: element `id[k]` is slot k's.
    fn by_id<T: Clone + Default>(&self, row: impl Fn(usize) -> T) -> Vec<T> {
        let mut out = vec![T::default(); self.id.len()];
        for (k, &i) in self.id.iter().enumerate() {
            out[i as usize] = row(k);
        }
        out
    }

    /// Slot k's force, torque, velocity and spin at the end of the last step, (F, T, v, ω):
    /// with a `pending` second half, the partitions' shares added in partition order and the
    /// half-kicks done, the operations the next step's first pass does ([`kick_drift`]).
    fn completed(&self, k: usize) -> [P4; 4] {
        let (mut f, mut t, mut v, mut w) = (self.f.0[k], self.t.0[k], self.v.0[k], self.w.0[k]);
        if self.pending {
            let rotation = self.params.rotation;
            let (km, ki) = half_kicks(&self.params);
            let shares = self.parts[1..].iter().take_while(|part| k >= part.from);
            for part in shares.filter(|part| k < part.to) {
                for c in 0..4 {
                    f.0[c] += part.f.0[k].0[c];
                    if rotation {
                        t.0[c] += part.t.0[k].0[c];
                    }
                }
            }
            for c in 0..4 {
                v.0[c] += f.0[c] * km;
                if rotation {
                    w.0[c] += t.0[c] * ki;
                }
            }
        }
        [f, t, v, w]
    }

    #[inline(always)]
    fn contact_forces(&mut self, box_v_eval: f64, refilter: bool) -> Result<Sums, StepError> {
        let p = &self.params;
        let mut contacts = Contacts {
            coulomb_violations: self.contacts.coulomb_violations,
            ..Contacts::default()
        };
        let mut sums = Sums::default();
        let mut worst: Option<(usize, Other, f64)> = None;
        let r = p.radius;
        let planes = Wall::ALL.map(|wall| p.walls.plane(wall, self.box_z));
        let wall_lists = &self.list.walls;

        // Pairs: the touching ones, compacted without a branch.
        let d_contact = 2.0 * r;
        let c2 = d_contact * d_contact;
        let guard = d_contact - p.max_overlap;
        let guard2 = guard * guard;
        let near = d_contact + self.list.margin;
        let near2 = near * near;
        let pl = PairLaw {
            law: p.pp,
            d_contact,
            radius: r,
            lever_per_overlap: match p.lever_arm {
                LeverArm::Radius => 0.0,
                LeverArm::RadiusMinusHalfOverlap => 0.5,
            },
        };
        let (friction, rotation, simd) = (p.friction, p.rotation, self.simd);
        let np = self.parts.len();
        // Partition q takes its range of the list ([`FastEngine::split_list`]), compacts it to
        // its touching pairs and runs the kernel over them, so the whole pair pass is parallel
        // and the pairs are summed in the order a single pass would take them.
        let (pi, pj) = (&self.list.pi, &self.list.pj);
        // A copy, so that `work` reads them while the partitions are lent to it mutably.
        let ranges: [Ranges; MAX_PARTITIONS] =
            std::array::from_fn(|q| self.parts.get(q).map_or_else(Ranges::default, |p| p.ranges));
        let g = Grains {
            x: &self.x.0,
            v: &self.ve.0,
            w: &self.we.0,
        };
        // Partition q's grains' wall contacts, then its pairs, into its buffers: a partition
        // reads and writes only the rows of its own thread's block, so no wall contact crosses
        // between the cores (BENCHMARKS, 2026-12-22, sixth session). Its touching pairs are
        // found among its near pairs, which are its listed pairs filtered by the same branchless
        // compaction when `refilter` says so.
        let work = |q: usize,
                    f: &mut Rows,
                    t: &mut Rows,
                    near: &mut Touching,
                    tc: &mut Touching,
                    ws: &mut WallSums| {
            *ws = wall_contacts(
                p,
                &planes,
                wall_lists,
                &ranges[q].walls,
                box_v_eval,
                &g,
                f,
                t,
            );
            if refilter {
                let (a, b) = ranges[q].pairs;
                near.reserve(b - a + LANES);
                let (i, j) = (&mut near.i, &mut near.j);
                let never = f64::NEG_INFINITY;
                (near.len, _) = touching_pairs(g.x, &pi[a..b], &pj[a..b], near2, never, i, j, simd);
            }
            let k = near.len;
            tc.reserve(k + LANES);
            let (i, j) = (&near.i[..k], &near.j[..k]);
            let (m, over) = touching_pairs(g.x, i, j, c2, guard2, &mut tc.i, &mut tc.j, simd);
            tc.len = m;
            tc.over = over;
            pair_range(&pl, tc, 0, m, &g, f, t, friction, rotation, simd)
        };
        let threads = self.team();
        if threads == 1 {
            let (first, rest) = self
                .parts
                .split_first_mut()
                .expect("at least one partition");
            let (f, t) = (&mut self.f, &mut self.t);
            let (near, tc, ws) = (&mut first.near, &mut first.touching, &mut first.wall_sums);
            first.sums = work(0, f, t, near, tc, ws);
            for (k, part) in rest.iter_mut().enumerate() {
                let (f, t) = (&mut part.f, &mut part.t);
                let (near, tc, ws) = (&mut part.near, &mut part.touching, &mut part.wall_sums);
                part.sums = work(k + 1, f, t, near, tc, ws);
            }
        } else {
            let shards = Shards {
                parts: self.parts.as_mut_ptr(),
                f0: &mut self.f,
                t0: &mut self.t,
            };
            let shards = &shards;
            let pool = self.pool.as_ref().expect("set_threads starts the pool");
            // Thread h < threads takes its block of partitions, each partition by one thread
            // (a larger team's other threads idle this step).
            pool.run(&|h: usize| {
                if h >= threads {
                    return;
                }
                for q in block(h, threads, np) {
                    // SAFETY: partition q is in this thread's block only, and `run` returns
                    // before the borrows of `self` behind `shards` end.
                    let part = unsafe { &mut *shards.parts.add(q) };
                    let (f, t) = if q == 0 {
                        unsafe { (&mut *shards.f0, &mut *shards.t0) }
                    } else {
                        (&mut part.f, &mut part.t)
                    };
                    let (near, tc, ws) = (&mut part.near, &mut part.touching, &mut part.wall_sums);
                    part.sums = work(q, f, t, near, tc, ws);
                }
            });
        }
        // The walls' sums and first overlap beyond the guard in partition order, then the
        // pairs': with one partition, the order of a single pass over the walls, then the pairs.
        let mut first_over: Option<(usize, usize, f64)> = None;
        for part in &self.parts {
            let ws = &part.wall_sums;
            sums.add(&ws.sums);
            contacts.floor += ws.floor;
            contacts.ceiling += ws.ceiling;
            contacts.side += ws.side;
            // The first in the order (wall, slot) of one pass over the walls.
            if let Some(o) = ws.first_over {
                if first_over.is_none_or(|f| (o.0, o.1) < (f.0, f.1)) {
                    first_over = Some(o);
                }
            }
        }
        if let Some((m, slot, overlap)) = first_over {
            worst = Some((slot, Other::Wall(Wall::ALL[m]), overlap));
        }
        let mut over = false;
        for part in &self.parts {
            // The pairs' f_part is 0: they push on no wall.
            sums.add(&part.sums);
            contacts.particle_pairs += part.touching.len as u32;
            over |= part.touching.over;
        }
        contacts.coulomb_violations += sums.violations;
        if worst.is_none() && over {
            // The first pair beyond the guard, in the order the reference reports (pairs
            // sorted): the partitions' touching pairs in partition order.
            let d2 =
                |i: u32, j: u32| (self.x.get(i as usize) - self.x.get(j as usize)).norm_squared();
            let first = self
                .parts
                .iter()
                .flat_map(|part| {
                    let tc = &part.touching;
                    tc.i[..tc.len].iter().zip(&tc.j[..tc.len])
                })
                .find(|(&i, &j)| d2(i, j) < guard2);
            if let Some((&i, &j)) = first {
                worst = Some((
                    i as usize,
                    Other::Particle(self.id[j as usize] as usize),
                    d_contact - d2(i, j).sqrt(),
                ));
            }
        }
        self.contacts = contacts;
        if let Some((slot, other, overlap)) = worst {
            return Err(StepError::Overlap {
                time_s: self.step as f64 * p.dt,
                particle: self.id[slot] as usize,
                other,
                fraction_of_radius: overlap / r,
                limit: p.max_overlap_fraction,
            });
        }
        Ok(sums)
    }
}

/// The wall contacts of the candidates `ranges` of `lists` (one range a wall, in the order of
/// [`Wall::ALL`]), added into F and T: few contacts (a floor and four sides against ≈ 3
/// pairs a grain), by the reference's law written out for an axis-aligned normal (the same
/// values). `planes` are [`BoxWalls::plane`]'s at this evaluation.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_contacts(
    p: &Params,
    planes: &[(usize, f64, f64); 6],
    lists: &[Vec<u32>; 6],
    ranges: &[(usize, usize); 6],
    box_v_eval: f64,
    g: &Grains,
    f: &mut Rows,
    t: &mut Rows,
) -> WallSums {
    let mut out = WallSums::default();
    let r = p.radius;
    for (m, wall) in Wall::ALL.into_iter().enumerate() {
        let (axis, sign, plane) = planes[m];
        let (a, b) = ranges[m];
        for &k in &lists[m][a..b] {
            let k = k as usize;
            let distance = BoxWalls::distance_from_plane(sign, g.x[k].0[axis], plane);
            let overlap = r - distance;
            if overlap <= 0.0 {
                continue;
            }
            if overlap > p.max_overlap && out.first_over.is_none() {
                out.first_over = Some((m, k, overlap));
            }
            let ve = g.v[k].0;
            let relative_velocity = [ve[0], ve[1], ve[2] - box_v_eval];
            let spin = if p.rotation {
                let we = g.w[k].0;
                [we[0], we[1], we[2]]
            } else {
                [0.0; 3]
            };
            let (v, lever, friction) = (relative_velocity, p.lever(overlap), p.friction);
            let c = match axis {
                0 => {
                    p.pw.evaluate_on_axis::<0>(sign, overlap, v, spin, lever, friction)
                }
                1 => {
                    p.pw.evaluate_on_axis::<1>(sign, overlap, v, spin, lever, friction)
                }
                _ => {
                    p.pw.evaluate_on_axis::<2>(sign, overlap, v, spin, lever, friction)
                }
            };
            f.add(k, c.force_on_i);
            if p.rotation {
                t.add(k, c.torque_on_i);
            }
            if p.friction && exceeds_coulomb(c.tangential.norm_squared(), p.pw.mu * c.normal) {
                out.sums.violations += 1;
            }
            out.sums.f_part -= c.force_on_i.z;
            out.sums.elastic += c.elastic_energy;
            out.sums.normal_power += c.normal_dissipation;
            out.sums.friction_power += c.friction_dissipation;
            match wall {
                Wall::Floor => out.floor += 1,
                Wall::Ceiling => out.ceiling += 1,
                _ => out.side += 1,
            }
        }
    }
    out
}

/// A grain's weight (0, 0, −m g, 0): the force on it before its contacts are added.
fn weight(p: &Params) -> P4 {
    P4([0.0, 0.0, -p.mass * p.gravity, 0.0])
}

/// |F_t|² > (μ F_n)² beyond round-off (the reference's test, `coulomb_exceeded`).
#[inline(always)]
fn exceeds_coulomb(ft2: f64, cap: f64) -> bool {
    ft2 > cap * cap * (1.0 + 1e-12)
}

/// The constants of the first half of a step: the half-kick factors δt/2m and δt/2I, δt, the
/// damping velocity's choice, and the list's displacement trigger (skin/2)² and the floor's
/// shift since the list was built.
struct Kick {
    km: f64,
    ki: f64,
    dt: f64,
    predicted: bool,
    trigger2: f64,
    floor_shift: f64,
    /// What F is set to once read, [`weight`] (and T to zero): the next evaluation's start.
    weight: P4,
}

/// The rows the first half of a step updates or reads: slots [base, base + x.len()), element
/// 0 being slot `base`.
struct Moving<'a> {
    x: &'a mut [P4],
    v: &'a mut [P4],
    ve: &'a mut [P4],
    f: &'a mut [P4],
    w: &'a mut [P4],
    we: &'a mut [P4],
    t: &'a mut [P4],
    reference: &'a [P4],
    base: usize,
    /// The shares of partitions 1, 2, … (partition 0 writes F and T themselves) that a
    /// pending second half adds (`FastEngine::pending`), in partition order.
    shares: [Share<'a>; MAX_PARTITIONS],
}

/// The rows of one partition's buffers a pass's range holds shares in: slots
/// [from, from + f.len()), the intersection of the range with the partition's [from, to).
struct Share<'a> {
    from: usize,
    f: &'a mut [P4],
    t: &'a mut [P4],
}

/// The per-grain rows and the partitions' buffers, lent to the threads of [`Pool::run`] for
/// the first half of a step: thread h takes the slots of its [`block`] of partitions.
struct Lent {
    x: *mut P4,
    v: *mut P4,
    ve: *mut P4,
    f: *mut P4,
    w: *mut P4,
    we: *mut P4,
    t: *mut P4,
    reference: *const P4,
    /// Partition q's buffers (null for partition 0), first slot and `to`.
    part_f: [*mut P4; MAX_PARTITIONS],
    part_t: [*mut P4; MAX_PARTITIONS],
    from: [usize; MAX_PARTITIONS],
    to: [usize; MAX_PARTITIONS],
    partitions: usize,
    n: usize,
}

// SAFETY: the threads reach disjoint slots through these pointers (`Lent::range`).
unsafe impl Sync for Lent {}

impl Lent {
    /// Lend every row of `e` (the borrow ends when the `Lent` is dropped).
    fn of(e: &mut FastEngine) -> Lent {
        let n = e.id.len();
        for r in [
            &e.x,
            &e.v,
            &e.ve,
            &e.f,
            &e.w,
            &e.we,
            &e.t,
            &e.list.reference,
        ] {
            assert_eq!(r.0.len(), n, "every per-grain row holds n slots");
        }
        let mut part_f = [std::ptr::null_mut(); MAX_PARTITIONS];
        let mut part_t = [std::ptr::null_mut(); MAX_PARTITIONS];
        let (mut from, mut to) = ([n; MAX_PARTITIONS], [n; MAX_PARTITIONS]);
        for (q, part) in e.parts.iter_mut().enumerate() {
            (from[q], to[q]) = (part.from, part.to);
            if q > 0 {
                assert!(part.f.0.len() == n && part.t.0.len() == n);
                (part_f[q], part_t[q]) = (part.f.0.as_mut_ptr(), part.t.0.as_mut_ptr());
            }
        }
        Lent {
            x: e.x.0.as_mut_ptr(),
            v: e.v.0.as_mut_ptr(),
            ve: e.ve.0.as_mut_ptr(),
            f: e.f.0.as_mut_ptr(),
            w: e.w.0.as_mut_ptr(),
            we: e.we.0.as_mut_ptr(),
            t: e.t.0.as_mut_ptr(),
            reference: e.list.reference.0.as_ptr(),
            part_f,
            part_t,
            from,
            to,
            partitions: e.parts.len(),
            n,
        }
    }

    /// The slots of thread h's block of partitions in a team of `threads`.
    fn slots(&self, h: usize, threads: usize) -> (usize, usize) {
        let b = block(h, threads, self.partitions);
        let from = |q: usize| {
            if q < self.partitions {
                self.from[q]
            } else {
                self.n
            }
        };
        (from(b.start), from(b.end))
    }

    /// The rows of slots [lo, hi) and the partitions' shares there.
    ///
    /// # Safety
    /// The ranges of the `Moving`s alive at one time must be disjoint, and none may outlive
    /// the borrow `Lent::of` took.
    unsafe fn range<'a>(&self, lo: usize, hi: usize) -> Moving<'a> {
        assert!(lo <= hi && hi <= self.n);
        let rows = |p: *mut P4| std::slice::from_raw_parts_mut(p.add(lo), hi - lo);
        // `from` never decreases along the partitions (an empty share keeps its place), and the
        // unused entries start past every slot, so a pass may stop at the first share beyond s.
        let mut shares: [Share<'a>; MAX_PARTITIONS] = std::array::from_fn(|_| Share {
            from: usize::MAX,
            f: &mut [],
            t: &mut [],
        });
        for (share, q) in shares.iter_mut().zip(1..self.partitions) {
            let (a, b) = (self.from[q].max(lo), self.to[q].min(hi));
            let (first, len) = (a.min(hi), b.saturating_sub(a));
            *share = Share {
                from: a,
                f: std::slice::from_raw_parts_mut(self.part_f[q].add(first), len),
                t: std::slice::from_raw_parts_mut(self.part_t[q].add(first), len),
            };
        }
        Moving {
            x: rows(self.x),
            v: rows(self.v),
            ve: rows(self.ve),
            f: rows(self.f),
            w: rows(self.w),
            we: rows(self.we),
            t: rows(self.t),
            reference: std::slice::from_raw_parts(self.reference.add(lo), hi - lo),
            base: lo,
            shares,
        }
    }
}

/// The partitions thread h of a team of `threads` takes, of `np`: a contiguous block, so that
/// a thread's pair pass reads mostly the grains its own per-grain pass has just written (a
/// block of cell layers), and only the rows at a block's edge cross between the cores.
fn block(h: usize, threads: usize, np: usize) -> std::ops::Range<usize> {
    (h * np).div_ceil(threads)..((h + 1) * np).div_ceil(threads)
}

/// What the first half saw: some grain moved more than skin/2 since the list was built, in
/// the lab frame or relative to the box (`stale`); some position is not finite (`bad`); and
/// the least and largest drift velocity v(n + ½) and largest |x| by component, which bound how
/// far any two grains came closer in this step ([`Moved::approach`]).
#[derive(Clone, Copy)]
struct Moved {
    stale: bool,
    bad: bool,
    v_lo: [f64; 4],
    v_hi: [f64; 4],
    x_abs: [f64; 4],
}

impl Moved {
    /// Nothing seen yet: the identity of [`Moved::merge`].
    fn none() -> Moved {
        Moved {
            stale: false,
            bad: false,
            v_lo: [f64::INFINITY; 4],
            v_hi: [f64::NEG_INFINITY; 4],
            x_abs: [0.0; 4],
        }
    }

    /// What two passes over disjoint grains saw together.
    fn merge(self, o: Moved) -> Moved {
        let each = |a: [f64; 4], b: [f64; 4], f: fn(f64, f64) -> f64| {
            std::array::from_fn(|c| f(a[c], b[c]))
        };
        Moved {
            stale: self.stale || o.stale,
            bad: self.bad || o.bad,
            v_lo: each(self.v_lo, o.v_lo, f64::min),
            v_hi: each(self.v_hi, o.v_hi, f64::max),
            x_abs: each(self.x_abs, o.x_abs, f64::max),
        }
    }

    /// A bound, m, on how much closer any two grains came in this step's drift x += v δt: the
    /// difference of two grains' velocities is at most (v_hi − v_lo) in each component, and
    /// the drift's rounding at most a few ulps of the largest coordinate (a grain that does
    /// not drift has v_lo = v_hi, and adds nothing). Infinite if a velocity is not finite.
    fn approach(&self, dt: f64) -> f64 {
        let spread2: f64 = (0..3).map(|c| (self.v_hi[c] - self.v_lo[c]).powi(2)).sum();
        let x_max = self.x_abs[..3].iter().fold(0.0_f64, |a, &b| a.max(b));
        let bound = spread2.sqrt() * dt * (1.0 + 8.0 * f64::EPSILON) + 16.0 * f64::EPSILON * x_max;
        if bound.is_nan() {
            f64::INFINITY
        } else {
            bound
        }
    }
}

/// A grain's squared displacement from its position `r` at the list's build, in the lab frame
/// and relative to a floor that has moved by `floor_shift`: the (lateral + dz²) of the
/// reference's rule, [`crate::dem::neighbours`]. [`avx2::kick_drift`] does the same operations
/// four grains a register.
#[inline(always)]
fn displacement(x: [f64; 4], r: [f64; 4], floor_shift: f64) -> (f64, f64) {
    let (dx, dy, dz) = (x[0] - r[0], x[1] - r[1], x[2] - r[2]);
    let lateral = dx * dx + dy * dy;
    let boxed_dz = dz - floor_shift;
    (lateral + dz * dz, lateral + boxed_dz * boxed_dz)
}

/// A step's one pass over the grains of `g`. With `PENDING`, first the last step's second
/// half ([`FastEngine::pending`]): the partitions' shares added into F and T, their buffers
/// zeroed, and the half-kicks v += F δt/2m, ω += T δt/2I. Then this step's first half-kick and
/// drift (SPEC §3: v += F δt/2m, x += v δt, and the evaluation velocity), the spins'
/// half-kick, and the list's displacement check (the reference's rule, [`displacement`]).
/// Once read, F and T are set to the weight and zero, to which the evaluation that follows
/// adds the contacts. So each grain's rows are read and written once a step. This portable
/// pass does the grains from element `from` of `g` on; the AVX2 build ([`avx2::kick_drift`])
/// does the groups of four before, each grain's update one 4-lane operation a quantity, and
/// hands it the remainder.
#[inline(always)]
fn kick_drift<const ROTATION: bool, const PENDING: bool>(
    g: Moving,
    k: &Kick,
    from: usize,
) -> Moved {
    let n = g.x.len();
    let (x, v, ve, f) = (&mut g.x[..n], &mut g.v[..n], &mut g.ve[..n], &mut g.f[..n]);
    let reference = &g.reference[..n];
    let (w, we, t) = if ROTATION {
        (&mut g.w[..n], &mut g.we[..n], &mut g.t[..n])
    } else {
        (&mut g.w[..0], &mut g.we[..0], &mut g.t[..0])
    };
    let mut shares = g.shares;
    // Flags as integers, not early exits, so that the loop vectorises; `!(d < ∞)` is a NaN
    // or an ∞.
    let (mut stale, mut bad) = (0u8, 0u8);
    let none = Moved::none();
    let (mut v_lo, mut v_hi, mut x_abs) = (none.v_lo, none.v_hi, none.x_abs);
    for e in from..n {
        let (mut fs, mut vs, mut xs) = (f[e].0, v[e].0, x[e].0);
        let (mut ts, mut ws) = if ROTATION {
            (t[e].0, w[e].0)
        } else {
            ([0.0; 4], [0.0; 4])
        };
        if PENDING {
            // The last step's second half, as `FastEngine::completed`: the partitions' shares
            // (their buffers then zeroed for this step's evaluation), then the half-kick.
            let s = g.base + e;
            let held = shares.iter_mut().take_while(|share| s >= share.from);
            for share in held.filter(|share| s - share.from < share.f.len()) {
                let (pf, pt) = (&mut share.f[s - share.from], &mut share.t[s - share.from]);
                for (a, b) in fs.iter_mut().zip(pf.0) {
                    *a += b;
                }
                *pf = P4::default();
                if ROTATION {
                    for (a, b) in ts.iter_mut().zip(pt.0) {
                        *a += b;
                    }
                    *pt = P4::default();
                }
            }
            for c in 0..4 {
                vs[c] += fs[c] * k.km;
                if ROTATION {
                    ws[c] += ts[c] * k.ki;
                }
            }
        }
        let mut es = [0.0; 4];
        for c in 0..4 {
            let dv = fs[c] * k.km;
            vs[c] += dv;
            xs[c] += vs[c] * k.dt;
            es[c] = if k.predicted { vs[c] + dv } else { vs[c] };
            v_lo[c] = v_lo[c].min(vs[c]);
            v_hi[c] = v_hi[c].max(vs[c]);
            x_abs[c] = x_abs[c].max(xs[c].abs());
        }
        (v[e], x[e], ve[e], f[e]) = (P4(vs), P4(xs), P4(es), k.weight);
        if ROTATION {
            let mut es = [0.0; 4];
            for c in 0..4 {
                let dw = ts[c] * k.ki;
                ws[c] += dw;
                es[c] = if k.predicted { ws[c] + dw } else { ws[c] };
            }
            (w[e], we[e], t[e]) = (P4(ws), P4(es), P4::default());
        }
        let (moved, boxed) = displacement(xs, reference[e].0, k.floor_shift);
        stale |= ((moved > k.trigger2) | (boxed > k.trigger2)) as u8;
        bad |= (!(moved < f64::INFINITY)) as u8;
    }
    Moved {
        stale: stale != 0,
        bad: bad != 0,
        v_lo,
        v_hi,
        x_abs,
    }
}

/// A step's first pass over `g` by the build the CPU allows: [`avx2::kick_drift`], else
/// [`kick_drift`].
#[inline(always)]
fn first_half<const ROTATION: bool, const PENDING: bool>(g: Moving, k: &Kick, simd: bool) -> Moved {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: `simd` is set only when the CPU reports AVX2 (`simd_available`).
        return unsafe { avx2::kick_drift::<ROTATION, PENDING>(g, k) };
    }
    let _ = simd;
    kick_drift::<ROTATION, PENDING>(g, k, 0)
}

/// [`first_half`] by the build and the branches the step needs.
#[inline(always)]
fn first_half_of(g: Moving, k: &Kick, rotation: bool, pending: bool, simd: bool) -> Moved {
    match (rotation, pending) {
        (true, true) => first_half::<true, true>(g, k, simd),
        (true, false) => first_half::<true, false>(g, k, simd),
        (false, true) => first_half::<false, true>(g, k, simd),
        (false, false) => first_half::<false, false>(g, k, simd),
    }
}

/// The half-kick factors (δt/2m, δt/2I) of SPEC §3's velocity Verlet.
fn half_kicks(p: &Params) -> (f64, f64) {
    let h = 0.5 * p.dt;
    (h / p.mass, h / p.inertia)
}

/// Whether this CPU runs the AVX2 builds (x86-64 with AVX2); elsewhere the portable ones.
pub fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The pair forces of touching pairs a..b, scattered into `f` and `t`.
#[allow(clippy::too_many_arguments)]
fn pair_range(
    pl: &PairLaw,
    tc: &Touching,
    a: usize,
    b: usize,
    g: &Grains,
    f: &mut Rows,
    t: &mut Rows,
    friction: bool,
    rotation: bool,
    simd: bool,
) -> Sums {
    macro_rules! go {
        ($fr:literal, $ro:literal) => {{
            #[cfg(target_arch = "x86_64")]
            if simd {
                // SAFETY: `simd` is set only when the CPU reports AVX2 (`simd_available`).
                return unsafe {
                    avx2::pair_range::<$fr, $ro>(pl, &tc.i[a..b], &tc.j[a..b], g, f, t)
                };
            }
            let _ = simd;
            portable_pair_range::<$fr, $ro>(pl, &tc.i[a..b], &tc.j[a..b], g, f, t)
        }};
    }
    match (friction, rotation) {
        (true, true) => go!(true, true),
        (true, false) => go!(true, false),
        (false, _) => go!(false, false),
    }
}

/// What the pair kernel reads per grain: positions, and the velocities and spins the forces
/// are evaluated with, by slot.
#[derive(Clone, Copy)]
struct Grains<'a> {
    x: &'a [P4],
    v: &'a [P4],
    w: &'a [P4],
}

/// The results of one contact.
#[derive(Clone, Copy, Default)]
struct PairOut {
    f: [f64; 3],
    torque: [f64; 3],
    elastic: f64,
    normal: f64,
    friction: f64,
    violation: bool,
}

/// The portable kernel: one contact at a time, in the lane arithmetic of [`avx2`] (so the
/// two give the same bits), four running sums as the four lanes.
fn portable_pair_range<const FRICTION: bool, const ROTATION: bool>(
    pl: &PairLaw,
    ii: &[u32],
    jj: &[u32],
    g: &Grains,
    f: &mut Rows,
    t: &mut Rows,
) -> Sums {
    let mut lanes = [(0.0, 0.0, 0.0, 0u64); LANES];
    let full = ii.len() / LANES * LANES;
    let mut tail = (0.0, 0.0, 0.0, 0u64);
    for (k, (&i, &j)) in ii.iter().zip(jj).enumerate() {
        let (i, j) = (i as usize, j as usize);
        let o = pair_force::<FRICTION, ROTATION>(pl, i, j, g);
        scatter_one::<ROTATION>(&o, i, j, f, t);
        let acc = if k < full {
            &mut lanes[k % LANES]
        } else {
            &mut tail
        };
        acc.0 += o.elastic;
        acc.1 += o.normal;
        acc.2 += o.friction;
        acc.3 += o.violation as u64;
    }
    lane_total(&lanes, tail)
}

/// The sums of the lanes in lane order, then the tail.
fn lane_total(lanes: &[(f64, f64, f64, u64); LANES], tail: (f64, f64, f64, u64)) -> Sums {
    let mut s = Sums::default();
    for l in lanes.iter().chain(std::iter::once(&tail)) {
        s.elastic += l.0;
        s.normal_power += l.1;
        s.friction_power += l.2;
        s.violations += l.3;
    }
    s
}

/// Paper eqs. 1–2 for one touching pair (i, j): the reference's law
/// (`ContactLaw::evaluate`) with n = d · (1/|d|) and each choice made by selection.
#[inline(always)]
fn pair_force<const FRICTION: bool, const ROTATION: bool>(
    pl: &PairLaw,
    i: usize,
    j: usize,
    g: &Grains,
) -> PairOut {
    let law = &pl.law;
    let (x, v, w) = (g.x, g.v, g.w);
    let (xi, xj, vi, vj) = (x[i].0, x[j].0, v[i].0, v[j].0);
    let d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let dist = d2.sqrt();
    let inv = 1.0 / dist;
    let n = [d[0] * inv, d[1] * inv, d[2] * inv];
    let overlap = pl.d_contact - dist;
    let lever = pl.radius - pl.lever_per_overlap * overlap;
    let vr = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
    let sqrt_a = overlap.sqrt();
    let rate = -(vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2]);
    let elastic = law.k_n * overlap * sqrt_a;
    let raw = elastic + law.gamma_n * rate * sqrt_a;
    // As `_mm256_max_pd(raw, 0)`: 0 for raw ≤ 0 and for NaN.
    let f_n = match law.clamp {
        Clamp::On => {
            if raw > 0.0 {
                raw
            } else {
                0.0
            }
        }
        Clamp::Off => raw,
    };
    let mut o = PairOut {
        f: [n[0] * f_n, n[1] * f_n, n[2] * f_n],
        elastic: 0.4 * elastic * overlap,
        normal: (f_n - elastic) * rate,
        ..PairOut::default()
    };
    if FRICTION {
        // v_c = v − (ℓ (ω_i + ω_j)) × n: the pair's two levers are equal.
        let vc = if ROTATION {
            let (wi, wj) = (w[i].0, w[j].0);
            let s = [
                (wi[0] + wj[0]) * lever,
                (wi[1] + wj[1]) * lever,
                (wi[2] + wj[2]) * lever,
            ];
            [
                vr[0] - (s[1] * n[2] - s[2] * n[1]),
                vr[1] - (s[2] * n[0] - s[0] * n[2]),
                vr[2] - (s[0] * n[1] - s[1] * n[0]),
            ]
        } else {
            vr
        };
        let vn = vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
        let vt = [vc[0] - n[0] * vn, vc[1] - n[1] * vn, vc[2] - n[2] * vn];
        let slip2 = vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2];
        let viscous = law.gamma_s * sqrt_a;
        let coulomb = law.mu * f_n.abs();
        let is_viscous = viscous * viscous * slip2 <= coulomb * coulomb;
        let slip = slip2.sqrt();
        // In a viscous contact this quotient may be 0/0; it is not selected.
        let scale = if is_viscous {
            -viscous
        } else {
            -(coulomb / slip)
        };
        o.friction = if is_viscous {
            viscous * slip2
        } else {
            coulomb * slip
        };
        let ft = [vt[0] * scale, vt[1] * scale, vt[2] * scale];
        o.f = [o.f[0] + ft[0], o.f[1] + ft[1], o.f[2] + ft[2]];
        if ROTATION {
            // ℓ (−n) × F_t, the same on both grains.
            o.torque = [
                -(n[1] * ft[2] - n[2] * ft[1]) * lever,
                -(n[2] * ft[0] - n[0] * ft[2]) * lever,
                -(n[0] * ft[1] - n[1] * ft[0]) * lever,
            ];
        }
        let ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
        o.violation = exceeds_coulomb(ft2, law.mu * f_n);
    }
    o
}

/// Newton's third law for one contact: +F on i, −F on j, the torque on both.
#[inline(always)]
fn scatter_one<const ROTATION: bool>(o: &PairOut, i: usize, j: usize, f: &mut Rows, t: &mut Rows) {
    for c in 0..3 {
        f.0[i].0[c] += o.f[c];
    }
    for c in 0..3 {
        f.0[j].0[c] -= o.f[c];
    }
    if ROTATION {
        for k in [i, j] {
            for c in 0..3 {
                t.0[k].0[c] += o.torque[c];
            }
        }
    }
}

/// The pair kernel in AVX2, four contacts per register, in exactly the operations of
/// [`pair_force`] (no fused multiply–add), so its bits equal the portable kernel's.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// p[i_l] − p[j_l] (or p[i_l] + p[j_l] if not `SUB`) for the four lanes l, as its x, y
    /// and z components in three registers: eight aligned loads, four operations and seven
    /// shuffles, where gathering the components took 24 loads and 18 inserts. Each component
    /// gets the operation the gathers gave it, so the bits are the same. SAFETY (of the
    /// caller): every slot < p.len().
    #[inline(always)]
    unsafe fn rows<const SUB: bool>(
        p: &[P4],
        i: [usize; 4],
        j: [usize; 4],
    ) -> (__m256d, __m256d, __m256d) {
        let base = p.as_ptr() as *const f64;
        let row = |l: usize| {
            let (a, b) = (
                _mm256_load_pd(base.add(4 * i[l])),
                _mm256_load_pd(base.add(4 * j[l])),
            );
            if SUB {
                _mm256_sub_pd(a, b)
            } else {
                _mm256_add_pd(a, b)
            }
        };
        rows_to_columns(row(0), row(1), row(2), row(3))
    }

    /// The x, y and z components of four rows r_l = (x_l, y_l, z_l, 0), each in a register:
    /// four unpacks and three lane permutes. The inverse is [`columns_to_rows`].
    #[inline(always)]
    unsafe fn rows_to_columns(
        r0: __m256d,
        r1: __m256d,
        r2: __m256d,
        r3: __m256d,
    ) -> (__m256d, __m256d, __m256d) {
        let lo01 = _mm256_unpacklo_pd(r0, r1); // x0 x1 z0 z1
        let hi01 = _mm256_unpackhi_pd(r0, r1); // y0 y1 .. ..
        let lo23 = _mm256_unpacklo_pd(r2, r3); // x2 x3 z2 z3
        let hi23 = _mm256_unpackhi_pd(r2, r3); // y2 y3 .. ..
        (
            _mm256_permute2f128_pd::<0x20>(lo01, lo23),
            _mm256_permute2f128_pd::<0x20>(hi01, hi23),
            _mm256_permute2f128_pd::<0x31>(lo01, lo23),
        )
    }

    /// The whole step compiled for AVX2: the per-grain passes (kicks, drift, displacement
    /// check, packing) then take four lanes a vector instruction, not the two of the SSE2
    /// that the crate is compiled for (they were 38 % of a shaken step at N = 1000). The
    /// same operations, and Rust never fuses a multiply and an add, so the same bits.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn verlet_step(e: &mut FastEngine) -> Result<(), StepError> {
        e.verlet_step()
    }

    /// [`super::kick_drift`] four grains at a time, each grain's rows one register; the
    /// displacement check on the four grains' components transposed into three registers.
    /// The same operations per component, so the same bits (and the same flags). Compiled for
    /// AVX2 itself, so that its closures are too (the step's feature does not reach them).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) unsafe fn kick_drift<const ROTATION: bool, const PENDING: bool>(
        mut g: Moving,
        k: &Kick,
    ) -> Moved {
        let n = g.x.len();
        // What makes the unchecked row accesses below sound.
        assert!(g.v.len() >= n && g.ve.len() >= n && g.f.len() >= n && g.reference.len() >= n);
        assert!(!ROTATION || (g.w.len() >= n && g.we.len() >= n && g.t.len() >= n));
        let set = _mm256_set1_pd;
        let (km, ki, dt) = (set(k.km), set(k.ki), set(k.dt));
        let (t2, shift, infinity) = (set(k.trigger2), set(k.floor_shift), set(f64::INFINITY));
        // All ones where the evaluation velocity is the predicted one: a selection, as the
        // portable pass's `if`.
        let predicted = _mm256_castsi256_pd(_mm256_set1_epi64x(-(k.predicted as i64)));
        let ptr = |r: &[P4]| r.as_ptr() as *const f64;
        let mptr = |r: &mut [P4]| r.as_mut_ptr() as *mut f64;
        let (x, v, ve, f) = (mptr(g.x), mptr(g.v), mptr(g.ve), mptr(g.f));
        let (w, we, t) = (mptr(g.w), mptr(g.we), mptr(g.t));
        let (weight, zero) = (_mm256_load_pd(k.weight.0.as_ptr()), _mm256_setzero_pd());
        // The partitions' shares by element of `g` (element e is slot base + e): rows
        // [start, end) of a share, its first row at the pointers.
        let mut shares =
            [(std::ptr::null_mut::<f64>(), std::ptr::null_mut::<f64>()); MAX_PARTITIONS];
        let mut share_start = [usize::MAX; MAX_PARTITIONS];
        let mut share_end = [0; MAX_PARTITIONS];
        for (q, share) in g.shares.iter_mut().enumerate() {
            assert!(share.t.len() == share.f.len());
            shares[q] = (mptr(share.f), mptr(share.t));
            share_start[q] = share.from - g.base;
            share_end[q] = share_start[q].saturating_add(share.f.len());
        }
        let reference = ptr(g.reference);
        let (mut stale, mut bad) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        let (mut v_lo, mut v_hi) = (set(f64::INFINITY), set(f64::NEG_INFINITY));
        let (mut x_abs, sign) = (zero, set(-0.0));
        let full = n / LANES * LANES;
        let mut s = 0;
        while s < full {
            // Each grain's update, in the loop's body (a closure here was not inlined: a call
            // a grain); `d` its displacement since the list was built.
            let mut d = [zero; LANES];
            for (l, d) in d.iter_mut().enumerate() {
                let s = s + l;
                let o = 4 * s;
                let mut fs = _mm256_load_pd(f.add(o));
                let mut ts = if ROTATION {
                    _mm256_load_pd(t.add(o))
                } else {
                    zero
                };
                if PENDING {
                    // The last step's second half, as the portable pass's.
                    let mut q = 0;
                    while q < MAX_PARTITIONS && s >= share_start[q] {
                        if s < share_end[q] {
                            let (pf, pt) = shares[q];
                            let r = 4 * (s - share_start[q]);
                            fs = _mm256_add_pd(fs, _mm256_load_pd(pf.add(r)));
                            _mm256_store_pd(pf.add(r), zero);
                            if ROTATION {
                                ts = _mm256_add_pd(ts, _mm256_load_pd(pt.add(r)));
                                _mm256_store_pd(pt.add(r), zero);
                            }
                        }
                        q += 1;
                    }
                }
                _mm256_store_pd(f.add(o), weight);
                let dv = _mm256_mul_pd(fs, km);
                let mut vn = _mm256_load_pd(v.add(o));
                if PENDING {
                    vn = _mm256_add_pd(vn, dv);
                }
                vn = _mm256_add_pd(vn, dv);
                let xn = _mm256_add_pd(_mm256_load_pd(x.add(o)), _mm256_mul_pd(vn, dt));
                _mm256_store_pd(v.add(o), vn);
                _mm256_store_pd(x.add(o), xn);
                // The new value as the first operand: where it is a NaN the instruction
                // returns the second, so a NaN is skipped, as by `f64::min` (and is caught as
                // a non-finite position).
                v_lo = _mm256_min_pd(vn, v_lo);
                v_hi = _mm256_max_pd(vn, v_hi);
                x_abs = _mm256_max_pd(_mm256_andnot_pd(sign, xn), x_abs);
                _mm256_store_pd(
                    ve.add(o),
                    _mm256_blendv_pd(vn, _mm256_add_pd(vn, dv), predicted),
                );
                if ROTATION {
                    let dw = _mm256_mul_pd(ts, ki);
                    _mm256_store_pd(t.add(o), zero);
                    let mut wn = _mm256_load_pd(w.add(o));
                    if PENDING {
                        wn = _mm256_add_pd(wn, dw);
                    }
                    wn = _mm256_add_pd(wn, dw);
                    _mm256_store_pd(w.add(o), wn);
                    _mm256_store_pd(
                        we.add(o),
                        _mm256_blendv_pd(wn, _mm256_add_pd(wn, dw), predicted),
                    );
                }
                *d = _mm256_sub_pd(xn, _mm256_load_pd(reference.add(o)));
            }
            let (dx, dy, dz) = rows_to_columns(d[0], d[1], d[2], d[3]);
            let lateral = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            let moved = _mm256_add_pd(lateral, _mm256_mul_pd(dz, dz));
            let dzb = _mm256_sub_pd(dz, shift);
            let boxed = _mm256_add_pd(lateral, _mm256_mul_pd(dzb, dzb));
            stale = _mm256_or_pd(
                stale,
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(moved, t2),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(boxed, t2),
                ),
            );
            // !(moved < ∞): a NaN or an ∞.
            bad = _mm256_or_pd(bad, _mm256_cmp_pd::<_CMP_NLT_UQ>(moved, infinity));
            s += LANES;
        }
        let rest = super::kick_drift::<ROTATION, PENDING>(g, k, full);
        rest.merge(Moved {
            stale: _mm256_movemask_pd(stale) != 0,
            bad: _mm256_movemask_pd(bad) != 0,
            v_lo: lanes(v_lo),
            v_hi: lanes(v_hi),
            x_abs: lanes(x_abs),
        })
    }

    /// The four lanes' rows (x_l, y_l, z_l, 0) of three component registers: the inverse of
    /// [`rows_to_columns`].
    #[inline(always)]
    unsafe fn columns_to_rows(x: __m256d, y: __m256d, z: __m256d) -> [__m256d; 4] {
        let zero = _mm256_setzero_pd();
        let xy02 = _mm256_unpacklo_pd(x, y); // x0 y0 x2 y2
        let xy13 = _mm256_unpackhi_pd(x, y); // x1 y1 x3 y3
        let z02 = _mm256_unpacklo_pd(z, zero); // z0 0 z2 0
        let z13 = _mm256_unpackhi_pd(z, zero); // z1 0 z3 0
        [
            _mm256_permute2f128_pd::<0x20>(xy02, z02),
            _mm256_permute2f128_pd::<0x20>(xy13, z13),
            _mm256_permute2f128_pd::<0x31>(xy02, z02),
            _mm256_permute2f128_pd::<0x31>(xy13, z13),
        ]
    }

    #[inline(always)]
    unsafe fn lanes(v: __m256d) -> [f64; 4] {
        let mut out = [0.0; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), v);
        out
    }

    /// `_mm_shuffle_epi8` controls that move the u32 lanes set in a 4-bit mask to the front,
    /// in order.
    const COMPRESS: [[u8; 16]; 16] = {
        let mut t = [[0x80u8; 16]; 16];
        let mut mask = 0;
        while mask < 16 {
            let (mut out, mut lane) = (0, 0);
            while lane < 4 {
                if mask & (1 << lane) != 0 {
                    let mut b = 0;
                    while b < 4 {
                        t[mask][4 * out + b] = (4 * lane + b) as u8;
                        b += 1;
                    }
                    out += 1;
                }
                lane += 1;
            }
            mask += 1;
        }
        t
    };

    /// [`super::touching_pairs`] four listed pairs at a time; returns (touching, any closer
    /// than the guard, listed pairs done).
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn touching_pairs(
        x: &[P4],
        pi: &[u32],
        pj: &[u32],
        c2: f64,
        guard2: f64,
        out_i: &mut [u32],
        out_j: &mut [u32],
    ) -> (usize, bool, usize) {
        let (c2, g2) = (_mm256_set1_pd(c2), _mm256_set1_pd(guard2));
        let full = pi.len() / LANES * LANES;
        let (mut m, mut over, mut k) = (0usize, 0i32, 0usize);
        let base = x.as_ptr() as *const f64;
        // (dx², dy², dz², 0) of listed pair k + l.
        let squared = |k: usize| {
            let (i, j) = (*pi.get_unchecked(k) as usize, *pj.get_unchecked(k) as usize);
            let d = _mm256_sub_pd(
                _mm256_load_pd(base.add(4 * i)),
                _mm256_load_pd(base.add(4 * j)),
            );
            _mm256_mul_pd(d, d)
        };
        while k < full {
            let vi = _mm_loadu_si128(pi.as_ptr().add(k) as *const __m128i);
            let vj = _mm_loadu_si128(pj.as_ptr().add(k) as *const __m128i);
            let (s0, s1, s2, s3) = (squared(k), squared(k + 1), squared(k + 2), squared(k + 3));
            // (dx² + dy²) + (dz² + 0) per lane: the bits of (dx² + dy²) + dz², the order of
            // the kernel and the reference.
            let h01 = _mm256_hadd_pd(s0, s1);
            let h23 = _mm256_hadd_pd(s2, s3);
            let d2 = _mm256_add_pd(
                _mm256_permute2f128_pd::<0x20>(h01, h23),
                _mm256_permute2f128_pd::<0x31>(h01, h23),
            );
            let touching = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, c2)) as usize;
            over |= _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, g2));
            let control = _mm_loadu_si128(COMPRESS[touching].as_ptr() as *const __m128i);
            _mm_storeu_si128(
                out_i.as_mut_ptr().add(m) as *mut __m128i,
                _mm_shuffle_epi8(vi, control),
            );
            _mm_storeu_si128(
                out_j.as_mut_ptr().add(m) as *mut __m128i,
                _mm_shuffle_epi8(vj, control),
            );
            m += touching.count_ones() as usize;
            k += LANES;
        }
        (m, over != 0, k)
    }

    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn pair_range<const FRICTION: bool, const ROTATION: bool>(
        pl: &PairLaw,
        ii: &[u32],
        jj: &[u32],
        g: &Grains,
        f: &mut Rows,
        t: &mut Rows,
    ) -> Sums {
        let law = &pl.law;
        let n_grains = g.x.len();
        debug_assert!(ii.iter().chain(jj).all(|&k| (k as usize) < n_grains));
        // What makes the unchecked loads and scatter below sound, with the list's slots
        // < n_grains (it holds only grains).
        assert!(g.v.len() >= n_grains && f.0.len() >= n_grains);
        assert!(!(FRICTION && ROTATION) || g.w.len() >= n_grains);
        assert!(!ROTATION || t.0.len() >= n_grains);
        let set = _mm256_set1_pd;
        let (zero, sign) = (_mm256_setzero_pd(), set(-0.0));
        let (kn, gn, gs, mu) = (
            set(law.k_n),
            set(law.gamma_n),
            set(law.gamma_s),
            set(law.mu),
        );
        let (dc, rad, lpo) = (set(pl.d_contact), set(pl.radius), set(pl.lever_per_overlap));
        let (one, two_fifths, slack) = (set(1.0), set(0.4), set(1.0 + 1e-12));
        let clamp = law.clamp == Clamp::On;
        let (mut acc_e, mut acc_n, mut acc_f) = (zero, zero, zero);
        let mut viol = [0u64; LANES];
        let full = ii.len() / LANES * LANES;
        let mut k = 0;
        while k < full {
            let i = [
                ii[k] as usize,
                ii[k + 1] as usize,
                ii[k + 2] as usize,
                ii[k + 3] as usize,
            ];
            let j = [
                jj[k] as usize,
                jj[k + 1] as usize,
                jj[k + 2] as usize,
                jj[k + 3] as usize,
            ];
            let (dx, dy, dz) = rows::<true>(g.x, i, j);
            let d2 = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let dist = _mm256_sqrt_pd(d2);
            let inv = _mm256_div_pd(one, dist);
            let (nx, ny, nz) = (
                _mm256_mul_pd(dx, inv),
                _mm256_mul_pd(dy, inv),
                _mm256_mul_pd(dz, inv),
            );
            let overlap = _mm256_sub_pd(dc, dist);
            let lever = _mm256_sub_pd(rad, _mm256_mul_pd(lpo, overlap));
            let (vx, vy, vz) = rows::<true>(g.v, i, j);
            let sqrt_a = _mm256_sqrt_pd(overlap);
            let dot = |ax, ay, az, bx, by, bz| {
                _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(ax, bx), _mm256_mul_pd(ay, by)),
                    _mm256_mul_pd(az, bz),
                )
            };
            let rate = _mm256_xor_pd(dot(vx, vy, vz, nx, ny, nz), sign);
            let elastic = _mm256_mul_pd(_mm256_mul_pd(kn, overlap), sqrt_a);
            let raw = _mm256_add_pd(elastic, _mm256_mul_pd(_mm256_mul_pd(gn, rate), sqrt_a));
            let f_n = if clamp { _mm256_max_pd(raw, zero) } else { raw };
            let mut fx = _mm256_mul_pd(nx, f_n);
            let mut fy = _mm256_mul_pd(ny, f_n);
            let mut fz = _mm256_mul_pd(nz, f_n);
            let (mut tx, mut ty, mut tz) = (zero, zero, zero);
            acc_e = _mm256_add_pd(
                acc_e,
                _mm256_mul_pd(_mm256_mul_pd(two_fifths, elastic), overlap),
            );
            acc_n = _mm256_add_pd(acc_n, _mm256_mul_pd(_mm256_sub_pd(f_n, elastic), rate));
            if FRICTION {
                let (cx, cy, cz) = if ROTATION {
                    let (wx, wy, wz) = rows::<false>(g.w, i, j);
                    let sx = _mm256_mul_pd(wx, lever);
                    let sy = _mm256_mul_pd(wy, lever);
                    let sz = _mm256_mul_pd(wz, lever);
                    (
                        _mm256_sub_pd(
                            vx,
                            _mm256_sub_pd(_mm256_mul_pd(sy, nz), _mm256_mul_pd(sz, ny)),
                        ),
                        _mm256_sub_pd(
                            vy,
                            _mm256_sub_pd(_mm256_mul_pd(sz, nx), _mm256_mul_pd(sx, nz)),
                        ),
                        _mm256_sub_pd(
                            vz,
                            _mm256_sub_pd(_mm256_mul_pd(sx, ny), _mm256_mul_pd(sy, nx)),
                        ),
                    )
                } else {
                    (vx, vy, vz)
                };
                let vn = dot(cx, cy, cz, nx, ny, nz);
                let tvx = _mm256_sub_pd(cx, _mm256_mul_pd(nx, vn));
                let tvy = _mm256_sub_pd(cy, _mm256_mul_pd(ny, vn));
                let tvz = _mm256_sub_pd(cz, _mm256_mul_pd(nz, vn));
                let slip2 = dot(tvx, tvy, tvz, tvx, tvy, tvz);
                let viscous = _mm256_mul_pd(gs, sqrt_a);
                let coulomb = _mm256_mul_pd(mu, _mm256_andnot_pd(sign, f_n));
                let is_viscous = _mm256_cmp_pd::<_CMP_LE_OQ>(
                    _mm256_mul_pd(_mm256_mul_pd(viscous, viscous), slip2),
                    _mm256_mul_pd(coulomb, coulomb),
                );
                // The Coulomb lanes' √ and division only where a lane slides: in a resting
                // bed most chunks of four are viscous throughout, and the branch is taken
                // the same way for long runs of chunks. The blend gives the same bits.
                let (scale, power) = if _mm256_movemask_pd(is_viscous) == 0b1111 {
                    (_mm256_xor_pd(viscous, sign), _mm256_mul_pd(viscous, slip2))
                } else {
                    let slip = _mm256_sqrt_pd(slip2);
                    (
                        _mm256_blendv_pd(
                            _mm256_xor_pd(_mm256_div_pd(coulomb, slip), sign),
                            _mm256_xor_pd(viscous, sign),
                            is_viscous,
                        ),
                        _mm256_blendv_pd(
                            _mm256_mul_pd(coulomb, slip),
                            _mm256_mul_pd(viscous, slip2),
                            is_viscous,
                        ),
                    )
                };
                acc_f = _mm256_add_pd(acc_f, power);
                let (ftx, fty, ftz) = (
                    _mm256_mul_pd(tvx, scale),
                    _mm256_mul_pd(tvy, scale),
                    _mm256_mul_pd(tvz, scale),
                );
                fx = _mm256_add_pd(fx, ftx);
                fy = _mm256_add_pd(fy, fty);
                fz = _mm256_add_pd(fz, ftz);
                if ROTATION {
                    tx = _mm256_mul_pd(
                        _mm256_xor_pd(
                            _mm256_sub_pd(_mm256_mul_pd(ny, ftz), _mm256_mul_pd(nz, fty)),
                            sign,
                        ),
                        lever,
                    );
                    ty = _mm256_mul_pd(
                        _mm256_xor_pd(
                            _mm256_sub_pd(_mm256_mul_pd(nz, ftx), _mm256_mul_pd(nx, ftz)),
                            sign,
                        ),
                        lever,
                    );
                    tz = _mm256_mul_pd(
                        _mm256_xor_pd(
                            _mm256_sub_pd(_mm256_mul_pd(nx, fty), _mm256_mul_pd(ny, ftx)),
                            sign,
                        ),
                        lever,
                    );
                }
                let ft2 = dot(ftx, fty, ftz, ftx, fty, ftz);
                let cap = _mm256_mul_pd(mu, f_n);
                let over =
                    _mm256_cmp_pd::<_CMP_GT_OQ>(ft2, _mm256_mul_pd(_mm256_mul_pd(cap, cap), slack));
                let bits = _mm256_movemask_pd(over);
                for (l, c) in viol.iter_mut().enumerate() {
                    *c += ((bits >> l) & 1) as u64;
                }
            }
            // Newton's third law as `scatter_one`, the same adds in the same order (lane by
            // lane, i before j; the fourth component adds zeros), a row at a time and without
            // bounds checks.
            let force = columns_to_rows(fx, fy, fz);
            let fp = f.0.as_mut_ptr() as *mut f64;
            for l in 0..LANES {
                let (pi, pj) = (fp.add(4 * i[l]), fp.add(4 * j[l]));
                _mm256_store_pd(pi, _mm256_add_pd(_mm256_load_pd(pi), force[l]));
                _mm256_store_pd(pj, _mm256_sub_pd(_mm256_load_pd(pj), force[l]));
            }
            if ROTATION {
                let torque = columns_to_rows(tx, ty, tz);
                let tp = t.0.as_mut_ptr() as *mut f64;
                for l in 0..LANES {
                    for p in [tp.add(4 * i[l]), tp.add(4 * j[l])] {
                        _mm256_store_pd(p, _mm256_add_pd(_mm256_load_pd(p), torque[l]));
                    }
                }
            }
            k += LANES;
        }
        let (e, n, fr) = (lanes(acc_e), lanes(acc_n), lanes(acc_f));
        let mut lanes_sum = [(0.0, 0.0, 0.0, 0u64); LANES];
        for l in 0..LANES {
            lanes_sum[l] = (e[l], n[l], fr[l], viol[l]);
        }
        let mut tail = (0.0, 0.0, 0.0, 0u64);
        for k in full..ii.len() {
            let (i, j) = (ii[k] as usize, jj[k] as usize);
            let o = pair_force::<FRICTION, ROTATION>(pl, i, j, g);
            scatter_one::<ROTATION>(&o, i, j, f, t);
            tail.0 += o.elastic;
            tail.1 += o.normal;
            tail.2 += o.friction;
            tail.3 += o.violation as u64;
        }
        lane_total(&lanes_sum, tail)
    }
}

impl DemEngine for FastEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Fast
    }

    fn params(&self) -> &Params {
        &self.params
    }

    fn step(&mut self) -> Result<(), StepError> {
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            // SAFETY: `simd` is set only when the CPU reports AVX2 (`simd_available`).
            return unsafe { avx2::verlet_step(self) };
        }
        self.verlet_step()
    }

    fn steps(&self) -> u64 {
        self.step
    }

    fn box_motion(&self) -> (f64, f64) {
        (self.box_z, self.box_v)
    }

    fn len(&self) -> usize {
        self.id.len()
    }

    fn state(&self) -> State {
        State {
            positions: self.by_id(|k| self.x.get(k)),
            velocities: self.by_id(|k| self.completed(k)[2].vec3()),
            spins: self.by_id(|k| self.completed(k)[3].vec3()),
            box_z: self.box_z,
            box_v: self.box_v,
            step: self.step,
        }
    }

    fn carry(&self) -> Carry {
        let array = |r: P4| [r.0[0], r.0[1], r.0[2]];
        Carry {
            force: self.by_id(|k| array(self.completed(k)[0])),
            torque: self.by_id(|k| array(self.completed(k)[1])),
            box_accel: self.box_accel,
            f_part: self.f_part,
            elastic_j: self.elastic,
            powers_w: self.powers,
            flows: self.flows,
            contacts: self.contacts,
            gear: None,
            order: Some(self.id.clone()),
        }
    }

    fn energies(&self) -> Energies {
        let p = &self.params;
        let mut e = Energies::default();
        for k in 0..self.id.len() {
            let [_, _, P4(v), P4(w)] = self.completed(k);
            e.kinetic_translational_j += 0.5 * p.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            e.kinetic_rotational_j += 0.5 * p.inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            e.gravitational_j += p.mass * p.gravity * self.x.0[k].0[2];
        }
        e.elastic_j = self.elastic;
        p.add_primary_energies(&mut e, self.box_z, self.box_v, self.time());
        e
    }

    fn flows(&self) -> &Flows {
        &self.flows
    }

    fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    fn particle_force_on_box(&self) -> f64 {
        self.f_part
    }

    fn bed(&self) -> Bed {
        let r = self.params.radius;
        let (mut zc, mut vc) = (0.0, 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (k, x) in self.x.0.iter().enumerate() {
            let z = x.0[2];
            zc += z;
            vc += self.completed(k)[2].0[2];
            lo = lo.min(z - r);
            hi = hi.max(z + r);
        }
        Bed::from_sums(self.id.len(), zc, vc, lo, hi)
    }

    fn neighbour_builds(&self) -> u64 {
        self.list.builds
    }

    fn set_threads(&mut self, threads: usize) {
        // More threads than partitions would only wait.
        self.threads = threads.clamp(1, self.parts.len());
        self.pool = (self.threads > 1).then(|| Pool::new(self.threads));
    }

    /// `false`: the portable (SSE2) builds of the per-grain pass and the pair kernel instead of
    /// the AVX2 ones; the same bits (`tests/fast_engine.rs`).
    fn set_simd(&mut self, on: bool) {
        self.simd = on && simd_available();
    }
}

/// The near lists ([`Part::near`], [`FastEngine::near_drift`]): at every step every listed pair
/// that could touch is in its partition's near list, and filtering the lists only when the
/// approach bound reaches the margin gives the bits of filtering them every step. Catches an
/// approach bound that is too small (a touching pair left out: a force dropped), a merge of
/// the threads' bounds that loses one, and lists that are never filtered again. Here, not in
/// `tests/`, because the lists are the engine's private state.
#[cfg(test)]
mod near_lists {
    use super::*;
    use crate::dem::rng::SplitMix64;

    /// 4000 grains (two partitions) on a cubic lattice 20 × 20 × 10, 0.2 % of 2R apart (more
    /// than the margin, so no pair is near at the start), with random velocities of up to
    /// 1 m/s a component in a fixed box: pairs close in from every direction within ≈ 70 steps.
    fn gas() -> (Scene, State) {
        let mut scene = Scene::paper();
        scene.particles.count = 4000;
        scene.primary.motion = Motion::Fixed;
        let r = scene.particles.radius_m;
        let pitch = 2.0 * r * (1.0 + 2e-3);
        scene.enclosure.lx_m = 20.0 * pitch;
        scene.enclosure.ly_m = 20.0 * pitch;
        let mut state = crate::dem::prepare::fill(&scene);
        let mut rng = SplitMix64::new(7);
        for (k, (x, v)) in state
            .positions
            .iter_mut()
            .zip(&mut state.velocities)
            .enumerate()
        {
            let at = |i: usize| (i as f64 + 0.5) * pitch;
            *x = Vec3::new(at(k % 20), at((k / 20) % 20), at(k / 400));
            *v = Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric());
        }
        (scene, state)
    }

    /// Asserts that every listed pair of `e` closer than 2R + margin − near_drift is in its
    /// partition's near list (so every touching pair is); returns whether the lists were
    /// filtered in the last step.
    fn check_near(e: &FastEngine, label: &str) -> bool {
        let reach = 2.0 * e.params.radius + e.list.margin - e.near_drift;
        assert!(
            reach > 2.0 * e.params.radius,
            "{label}: drift {:e} m",
            e.near_drift
        );
        for part in &e.parts {
            let near = &part.near;
            let near: Vec<(u32, u32)> = (near.i[..near.len].iter().copied())
                .zip(near.j[..near.len].iter().copied())
                .collect();
            for k in part.ranges.pairs.0..part.ranges.pairs.1 {
                let (i, j) = (e.list.pi[k], e.list.pj[k]);
                let d = (e.x.get(i as usize) - e.x.get(j as usize)).norm();
                assert!(
                    d >= reach || near.binary_search(&(i, j)).is_ok(),
                    "{label}, step {}: slots {i}, {j} at {d:e} m not near (reach {reach:e} m)",
                    e.step
                );
            }
        }
        e.near_drift == 0.0
    }

    #[test]
    fn every_pair_that_can_touch_is_near_and_lazy_filters_keep_the_bits() {
        let (mut scene, state) = gas();
        scene.run.engine = EngineKind::Fast;
        assert_eq!(partitions(state.positions.len()), 2);
        // The AVX2 pass on two threads (where the CPU has it), and the portable pass on one:
        // each keeps its own velocity spread.
        let mut lazy = FastEngine::new(&scene, state.clone()).unwrap();
        lazy.set_threads(2);
        let mut portable = FastEngine::new(&scene, state.clone()).unwrap();
        portable.set_simd(false);
        // A zero margin: the lists are filtered at every step, as before the near lists.
        let mut eager = FastEngine::new(&scene, state).unwrap();
        eager.list.margin = 0.0;
        let (steps, mut filters, mut touching) = (3000, [0; 2], 0);
        for _ in 0..steps {
            for e in [&mut lazy, &mut portable, &mut eager] {
                e.step().unwrap();
            }
            filters[0] += check_near(&lazy, "AVX2, two threads") as usize;
            filters[1] += check_near(&portable, "portable") as usize;
            touching += lazy.contacts.particle_pairs as usize;
        }
        assert!(
            touching > 10 * steps,
            "{touching} touching pair-steps: the grains must meet"
        );
        for f in filters {
            assert!(
                (5..steps / 5).contains(&f),
                "{f} filters in {steps} steps: lazily, but more than once"
            );
        }
        for e in [&lazy, &portable] {
            assert_eq!(e.state(), eager.state());
            assert_eq!(e.carry(), eager.carry());
        }
    }
}

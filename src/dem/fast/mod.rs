//! The fast engine (issue 18): the reference's physics (paper eqs. 1–3, SPEC §2–3) and
//! velocity Verlet step, laid out for speed. The reference ([`crate::dem::ReferenceEngine`]) stays the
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
//!   one partition, x-major for several, so that each partition is a slab (`grid::Grid::rank`).
//!   The scene's numbering is kept in `id` and is what [`DemEngine::state`] and the carry report.
//! - **Contacts first, then forces.** A first pass over the near pairs writes the slots of the
//!   pairs that touch into a compact buffer, without a branch. The near pairs are the listed
//!   pairs closer than 2R + a twentieth of the skin when last filtered (`NEAR_FRACTION`),
//!   filtered again when a bound on how much closer any two grains have come since reaches
//!   that margin (`grain_pass::Moved::approach`): a bed in flight lists many pairs that do not touch.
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
//! Where each part lives: this file holds the engine, its step and what it reports; `rows`
//! the per-grain storage; `grid` the Verlet list, its cell grid and the compaction of the
//! listed pairs into touching ones; `grain_pass` the one pass over the grains a step and its
//! loan of the rows to the threads; `pair_law` the walls' contacts and the pairs' law; `lanes`
//! the lane arithmetic the pair law and the compaction's distance test are written in once
//! (`f64` for the portable build, four lanes of a register for AVX2); `avx2` the AVX2 kernels,
//! which load and scatter rows around those shared sources. The reference's `contact.rs`
//! stays the deliberately simple oracle, written apart.
//!
//! Determinism and resume: the sums run in an order fixed by the slots of the touching pairs,
//! which the list's extra (non-touching) pairs do not change; the renumbering happens at fixed
//! steps; the carry holds the slot order. So a resumed run repeats a run never stopped bit for
//! bit (`tests/checkpoint.rs`, `tests/fast_engine.rs`).

// Each unsafe operation in an `unsafe fn` in its own block with its reason (issue 36).
#![deny(unsafe_op_in_unsafe_fn)]

use crate::dem::contact::ContactLaw;
use crate::dem::engine::{Bed, Carry, Contacts, DemEngine, Other, Params, ResumeError};
use crate::dem::ledger::{Energies, Flows};
use crate::dem::pool::Pool;
use crate::dem::walls::{BoxWalls, Wall};
use crate::dem::{State, StepError, Vec3};
use crate::scene::Clamp;
use crate::scene::{DampingVelocity, EngineKind, Integrator, LeverArm, Motion, Scene};
use std::sync::{Mutex, PoisonError};

#[cfg(target_arch = "x86_64")]
mod avx2;
mod grain_pass;
mod grid;
mod lanes;
mod pair_law;
mod rows;

use grain_pass::*;
use grid::*;
use lanes::*;
use pair_law::*;
use rows::*;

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
    /// [`crate::dem::ReferenceEngine::new`].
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

    /// Continue a run from a state and its carry, as [`crate::dem::ReferenceEngine::resume`]; the carry's
    /// slot order (absent in a reference engine's carry: then the scene's numbering) is restored.
    pub fn resume(scene: &Scene, state: State, carry: Carry) -> Result<FastEngine, ResumeError> {
        let n = state.positions.len();
        if carry.force.len() != n || carry.torque.len() != n {
            return Err(ResumeError {
                what: format!(
                    "the carry holds forces for {} and torques for {} grains, the state {n}",
                    carry.force.len(),
                    carry.torque.len()
                ),
            });
        }
        if carry.gear.is_some() || scene.run.integrator != Integrator::Verlet {
            return Err(ResumeError {
                what: "the fast engine continues velocity Verlet runs only".into(),
            });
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
                    return Err(ResumeError {
                        what: format!(
                            "the carry's slot order is not a permutation of the {n} grains"
                        ),
                    })
                }
            }
        }
        if id.len() != n {
            return Err(ResumeError {
                what: format!(
                    "the carry's slot order holds {} grains, the state {n}",
                    id.len()
                ),
            });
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
                        // SAFETY: only the thread whose block holds partition 0 takes the
                        // engine's own buffers, as above.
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
        let grains = (0..self.id.len()).map(|k| {
            let [_, _, P4(v), P4(w)] = self.completed(k);
            let squared = |a: [f64; 4]| a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            (squared(v), squared(w), self.x.0[k].0[2])
        });
        self.params
            .energies(grains, self.elastic, self.box_z, self.box_v, self.time())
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
        let grains = (0..self.id.len()).map(|k| (self.x.0[k].0[2], self.completed(k)[2].0[2]));
        Bed::of(self.params.radius, grains)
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

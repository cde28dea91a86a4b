//! A step's one pass over the grains: the last step's pending second half, this step's first
//! half-kick and drift, and the list's displacement check, lent to the threads by slot ranges.

use super::*;

/// The constants of the first half of a step: the half-kick factors δt/2m and δt/2I, δt, the
/// damping velocity's choice, and the list's displacement trigger (skin/2)² and the floor's
/// shift since the list was built.
pub(super) struct Kick {
    pub(super) km: f64,
    pub(super) ki: f64,
    pub(super) dt: f64,
    pub(super) predicted: bool,
    pub(super) trigger2: f64,
    pub(super) floor_shift: f64,
    /// What F is set to once read, [`weight`] (and T to zero): the next evaluation's start.
    pub(super) weight: P4,
}

/// The rows the first half of a step updates or reads: slots [base, base + x.len()), element
/// 0 being slot `base`.
pub(super) struct Moving<'a> {
    pub(super) x: &'a mut [P4],
    pub(super) v: &'a mut [P4],
    pub(super) ve: &'a mut [P4],
    pub(super) f: &'a mut [P4],
    pub(super) w: &'a mut [P4],
    pub(super) we: &'a mut [P4],
    pub(super) t: &'a mut [P4],
    pub(super) reference: &'a [P4],
    pub(super) base: usize,
    /// The shares of partitions 1, 2, … (partition 0 writes F and T themselves) that a
    /// pending second half adds (`FastEngine::pending`), in partition order.
    pub(super) shares: [Share<'a>; MAX_PARTITIONS],
}

/// The rows of one partition's buffers a pass's range holds shares in: slots
/// [from, from + f.len()), the intersection of the range with the partition's [from, to).
pub(super) struct Share<'a> {
    pub(super) from: usize,
    pub(super) f: &'a mut [P4],
    pub(super) t: &'a mut [P4],
}

/// The per-grain rows and the partitions' buffers, lent to the threads of [`Pool::run`] for
/// the first half of a step: thread h takes the slots of its [`block`] of partitions.
pub(super) struct Lent {
    pub(super) x: *mut P4,
    pub(super) v: *mut P4,
    pub(super) ve: *mut P4,
    pub(super) f: *mut P4,
    pub(super) w: *mut P4,
    pub(super) we: *mut P4,
    pub(super) t: *mut P4,
    pub(super) reference: *const P4,
    /// Partition q's buffers (null for partition 0), first slot and `to`.
    pub(super) part_f: [*mut P4; MAX_PARTITIONS],
    pub(super) part_t: [*mut P4; MAX_PARTITIONS],
    pub(super) from: [usize; MAX_PARTITIONS],
    pub(super) to: [usize; MAX_PARTITIONS],
    pub(super) partitions: usize,
    pub(super) n: usize,
}

// SAFETY: the threads reach disjoint slots through these pointers (`Lent::range`).
unsafe impl Sync for Lent {}

impl Lent {
    /// Lend every row of `e` (the borrow ends when the `Lent` is dropped).
    pub(super) fn of(e: &mut FastEngine) -> Lent {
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
    pub(super) fn slots(&self, h: usize, threads: usize) -> (usize, usize) {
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
    pub(super) unsafe fn range<'a>(&self, lo: usize, hi: usize) -> Moving<'a> {
        assert!(lo <= hi && hi <= self.n);
        // SAFETY: every per-grain row holds n slots (asserted by `Lent::of`) and
        // lo ≤ hi ≤ n, so [lo, hi) is inside the row; the caller keeps the ranges of live
        // `Moving`s disjoint and within the borrow (# Safety), so no two slices alias.
        let rows = |p: *mut P4| unsafe { std::slice::from_raw_parts_mut(p.add(lo), hi - lo) };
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
            // SAFETY: partition q's buffers hold n slots (asserted by `Lent::of`) and
            // first + len ≤ hi ≤ n; the slots are inside [lo, hi), disjoint from any other
            // live `Moving`'s (# Safety).
            *share = unsafe {
                Share {
                    from: a,
                    f: std::slice::from_raw_parts_mut(self.part_f[q].add(first), len),
                    t: std::slice::from_raw_parts_mut(self.part_t[q].add(first), len),
                }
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
            // SAFETY: the list's reference positions hold n slots (asserted by `Lent::of`),
            // only read while lent.
            reference: unsafe { std::slice::from_raw_parts(self.reference.add(lo), hi - lo) },
            base: lo,
            shares,
        }
    }
}

/// The partitions thread h of a team of `threads` takes, of `np`: a contiguous block, so that
/// a thread's pair pass reads mostly the grains its own per-grain pass has just written (a
/// block of cell layers), and only the rows at a block's edge cross between the cores.
pub(super) fn block(h: usize, threads: usize, np: usize) -> std::ops::Range<usize> {
    (h * np).div_ceil(threads)..((h + 1) * np).div_ceil(threads)
}

/// What the first half saw: some grain moved more than skin/2 since the list was built, in
/// the lab frame or relative to the box (`stale`); some position is not finite (`bad`); and
/// the least and largest drift velocity v(n + ½) and largest |x| by component, which bound how
/// far any two grains came closer in this step ([`Moved::approach`]).
#[derive(Clone, Copy)]
pub(super) struct Moved {
    pub(super) stale: bool,
    pub(super) bad: bool,
    pub(super) v_lo: [f64; 4],
    pub(super) v_hi: [f64; 4],
    pub(super) x_abs: [f64; 4],
}

impl Moved {
    /// Nothing seen yet: the identity of [`Moved::merge`].
    pub(super) fn none() -> Moved {
        Moved {
            stale: false,
            bad: false,
            v_lo: [f64::INFINITY; 4],
            v_hi: [f64::NEG_INFINITY; 4],
            x_abs: [0.0; 4],
        }
    }

    /// What two passes over disjoint grains saw together.
    pub(super) fn merge(self, o: Moved) -> Moved {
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
    pub(super) fn approach(&self, dt: f64) -> f64 {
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
pub(super) fn displacement(x: [f64; 4], r: [f64; 4], floor_shift: f64) -> (f64, f64) {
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
pub(super) fn kick_drift<const ROTATION: bool, const PENDING: bool>(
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
pub(super) fn first_half<const ROTATION: bool, const PENDING: bool>(
    g: Moving,
    k: &Kick,
    simd: bool,
) -> Moved {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: `simd` is set only when the CPU reports AVX2 (`simd_available`); `g` is
        // lent by `Lent::range`, so its shares lie within its slots.
        return unsafe { avx2::kick_drift::<ROTATION, PENDING>(g, k) };
    }
    let _ = simd;
    kick_drift::<ROTATION, PENDING>(g, k, 0)
}

/// [`first_half`] by the build and the branches the step needs.
#[inline(always)]
pub(super) fn first_half_of(
    g: Moving,
    k: &Kick,
    rotation: bool,
    pending: bool,
    simd: bool,
) -> Moved {
    match (rotation, pending) {
        (true, true) => first_half::<true, true>(g, k, simd),
        (true, false) => first_half::<true, false>(g, k, simd),
        (false, true) => first_half::<false, true>(g, k, simd),
        (false, false) => first_half::<false, false>(g, k, simd),
    }
}

/// The half-kick factors (δt/2m, δt/2I) of SPEC §3's velocity Verlet.
pub(super) fn half_kicks(p: &Params) -> (f64, f64) {
    let h = 0.5 * p.dt;
    (h / p.mass, h / p.inertia)
}

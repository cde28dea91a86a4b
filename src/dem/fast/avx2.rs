//! The AVX2 kernels: the per-grain pass, the compaction of the listed pairs, and the pair law
//! ([`law`]) on four contacts a register ([`Avx4`]), loading and scattering rows; no fused
//! multiply–add, so their bits equal the portable ones'.

use super::*;
use std::arch::x86_64::*;

/// p[i_l] − p[j_l] (or p[i_l] + p[j_l] if not `SUB`) for the four lanes l, as its x, y
/// and z components in three registers: eight aligned loads, four operations and seven
/// shuffles, where gathering the components took 24 loads and 18 inserts. Each component
/// gets the operation the gathers gave it, so the bits are the same.
///
/// # Safety
/// The CPU has AVX2, and every slot in `i` and `j` is < `p.len()`: the loads read
/// whole aligned rows of `p` (a [`P4`] is 32-byte aligned).
#[inline(always)]
unsafe fn rows<const SUB: bool>(
    p: &[P4],
    i: [usize; 4],
    j: [usize; 4],
) -> (__m256d, __m256d, __m256d) {
    // SAFETY: AVX2 and the slots are the caller's (# Safety); each load is one aligned row of `p`.
    unsafe {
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
}

/// The x, y and z components of four rows r_l = (x_l, y_l, z_l, 0), each in a register:
/// four unpacks and three lane permutes. The inverse is [`columns_to_rows`].
///
/// # Safety
/// The CPU has AVX2.
#[inline(always)]
unsafe fn rows_to_columns(
    r0: __m256d,
    r1: __m256d,
    r2: __m256d,
    r3: __m256d,
) -> (__m256d, __m256d, __m256d) {
    // SAFETY: register operations only, on a CPU with AVX2 (# Safety).
    unsafe {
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
}

/// The whole step compiled for AVX2: the per-grain passes (kicks, drift, displacement
/// check, packing) then take four lanes a vector instruction, not the two of the SSE2
/// that the crate is compiled for (they were 38 % of a shaken step at N = 1000). The
/// same operations, and Rust never fuses a multiply and an add, so the same bits.
///
/// # Safety
/// The CPU has AVX2 ([`simd_available`]).
#[target_feature(enable = "avx2")]
pub(super) unsafe fn verlet_step(e: &mut FastEngine) -> Result<(), StepError> {
    e.verlet_step()
}

/// [`super::kick_drift`] four grains at a time, each grain's rows one register; the
/// displacement check on the four grains' components transposed into three registers.
/// The same operations per component, so the same bits (and the same flags). Compiled for
/// AVX2 itself, so that its closures are too (the step's feature does not reach them).
///
/// # Safety
/// The CPU has AVX2; `g` is what [`super::grain_pass::Lent::range`] lends: its shares' rows lie
/// within `g`'s slots ([`super::grain_pass::Share`]). The row lengths are asserted below.
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn kick_drift<const ROTATION: bool, const PENDING: bool>(
    mut g: Moving,
    k: &Kick,
) -> Moved {
    // SAFETY: AVX2 is the caller's (# Safety). Every pointer access is to element `s < n` of a row of
    // `g` whose length ≥ n is asserted first, or to row `s − share_start[q] < share.f.len()`
    // of a share (the `while`'s bounds), 4 f64 a 32-byte-aligned row.
    unsafe {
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
}

/// The four lanes' rows (x_l, y_l, z_l, 0) of three component registers: the inverse of
/// [`rows_to_columns`].
///
/// # Safety
/// The CPU has AVX2.
#[inline(always)]
unsafe fn columns_to_rows(x: __m256d, y: __m256d, z: __m256d) -> [__m256d; 4] {
    // SAFETY: register operations only, on a CPU with AVX2 (# Safety).
    unsafe {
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
}

///
/// # Safety
/// The CPU has AVX2.
#[inline(always)]
unsafe fn lanes(v: __m256d) -> [f64; 4] {
    // SAFETY: an unaligned store into a local array of four f64, on a CPU with AVX2 (# Safety).
    unsafe {
        let mut out = [0.0; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), v);
        out
    }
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

/// [`super::grid::touching_pairs`] four listed pairs at a time, by the same [`closeness`] on
/// [`Avx4`] lanes; returns (touching, any closer than the guard, listed pairs done).
///
/// # Safety
/// The CPU has AVX2; every slot in `pi` and `pj` is < `x.len()`; `pj.len() ≥ pi.len()`; and
/// `out_i`, `out_j` are at least [`LANES`] longer than `pi` (the caller,
/// [`super::grid::touching_pairs`], asserts the lengths).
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
    // SAFETY: AVX2, the slots and the lengths are the caller's (# Safety): k + 3 < full ≤ pi.len() for
    // the unchecked list reads, every slot < x.len() for the row loads, and the 4-lane stores
    // write out[m..m + 4] with m ≤ k < pi.len().
    unsafe {
        let (c2, g2) = (
            Avx4::new(_mm256_set1_pd(c2)),
            Avx4::new(_mm256_set1_pd(guard2)),
        );
        let full = pi.len() / LANES * LANES;
        let (mut m, mut over, mut k) = (0usize, 0i32, 0usize);
        let slots = |p: &[u32], k: usize| [0, 1, 2, 3].map(|l| *p.get_unchecked(k + l) as usize);
        while k < full {
            let vi = _mm_loadu_si128(pi.as_ptr().add(k) as *const __m128i);
            let vj = _mm_loadu_si128(pj.as_ptr().add(k) as *const __m128i);
            let (dx, dy, dz) = rows::<true>(x, slots(pi, k), slots(pj, k));
            let (touching, close) =
                closeness([Avx4::new(dx), Avx4::new(dy), Avx4::new(dz)], c2, g2);
            let touching = _mm256_movemask_pd(touching.get()) as usize;
            over |= _mm256_movemask_pd(close.get());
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
}

/// [`super::pair_law::portable_pair_range`] four touching pairs at a time: [`law`] on
/// [`Avx4`] lanes, the rows loaded and the forces scattered a row at a time.
///
/// # Safety
/// The CPU has AVX2, and every slot in `ii` and `jj` is < `g.x.len()` (the list holds only
/// grains). The other rows' lengths are asserted below.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn pair_range<const FRICTION: bool, const ROTATION: bool>(
    pl: &PairLaw,
    ii: &[u32],
    jj: &[u32],
    g: &Grains,
    f: &mut Rows,
    t: &mut Rows,
) -> Sums {
    // SAFETY: AVX2 and the slots are the caller's (# Safety); the rows read and written by slot are at
    // least g.x.len() long (asserted first), 4 f64 a 32-byte-aligned row.
    unsafe {
        let n_grains = g.x.len();
        debug_assert!(ii.iter().chain(jj).all(|&k| (k as usize) < n_grains));
        // What makes the unchecked loads and scatter below sound, with the list's slots
        // < n_grains (it holds only grains).
        assert!(g.v.len() >= n_grains && f.0.len() >= n_grains);
        assert!(!(FRICTION && ROTATION) || g.w.len() >= n_grains);
        assert!(!ROTATION || t.0.len() >= n_grains);
        let c = LawLanes::of(pl, |v| Avx4::new(_mm256_set1_pd(v)));
        let zero = _mm256_setzero_pd();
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
            let lanes3 =
                |(x, y, z): (__m256d, __m256d, __m256d)| [Avx4::new(x), Avx4::new(y), Avx4::new(z)];
            let o = law::<Avx4, FRICTION, ROTATION>(
                &c,
                lanes3(rows::<true>(g.x, i, j)),
                lanes3(rows::<true>(g.v, i, j)),
                || lanes3(rows::<false>(g.w, i, j)),
            );
            acc_e = _mm256_add_pd(acc_e, o.elastic.get());
            acc_n = _mm256_add_pd(acc_n, o.normal.get());
            if let Some(over) = o.violation {
                acc_f = _mm256_add_pd(acc_f, o.friction.get());
                let bits = _mm256_movemask_pd(over.get());
                for (l, c) in viol.iter_mut().enumerate() {
                    *c += ((bits >> l) & 1) as u64;
                }
            }
            let (fx, fy, fz) = (o.f[0].get(), o.f[1].get(), o.f[2].get());
            let (tx, ty, tz) = (o.torque[0].get(), o.torque[1].get(), o.torque[2].get());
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
        let scalar = LawLanes::of(pl, |v| v);
        for (&i, &j) in ii[full..].iter().zip(&jj[full..]) {
            one_contact::<FRICTION, ROTATION>(&scalar, i as usize, j as usize, g, f, t, &mut tail);
        }
        lane_total(&lanes_sum, tail)
    }
}

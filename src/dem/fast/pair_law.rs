//! Paper eqs. 1–3 at the engine's contacts: the walls' (by the reference's law on an axis),
//! and the pairs' portable kernel, whose lane arithmetic the AVX2 kernel repeats bit for bit.

use super::*;

/// Constants of the pair kernel.
#[derive(Clone, Copy)]
pub(super) struct PairLaw {
    pub(super) law: ContactLaw,
    pub(super) d_contact: f64,
    pub(super) radius: f64,
    /// ℓ = R − this · α: 0 for ℓ = R (then exactly R), ½ for LIGGGHTS' R − α/2 (SPEC §4).
    pub(super) lever_per_overlap: f64,
}

/// The wall contacts of the candidates `ranges` of `lists` (one range a wall, in the order of
/// [`Wall::ALL`]), added into F and T: few contacts (a floor and four sides against ≈ 3
/// pairs a grain), by the reference's law written out for an axis-aligned normal (the same
/// values). `planes` are [`BoxWalls::plane`]'s at this evaluation.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn wall_contacts(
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
pub(super) fn weight(p: &Params) -> P4 {
    P4([0.0, 0.0, -p.mass * p.gravity, 0.0])
}

/// |F_t|² > (μ F_n)² beyond round-off (the reference's test, `coulomb_exceeded`).
#[inline(always)]
pub(super) fn exceeds_coulomb(ft2: f64, cap: f64) -> bool {
    ft2 > cap * cap * (1.0 + 1e-12)
}

/// The pair forces of touching pairs a..b, scattered into `f` and `t`.
#[allow(clippy::too_many_arguments)]
pub(super) fn pair_range(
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
                // SAFETY: `simd` is set only when the CPU reports AVX2 (`simd_available`);
                // the touching pairs' slots come from the list, which holds only grains
                // (< g.x.len()).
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
pub(super) struct Grains<'a> {
    pub(super) x: &'a [P4],
    pub(super) v: &'a [P4],
    pub(super) w: &'a [P4],
}

/// The results of one contact.
#[derive(Clone, Copy, Default)]
pub(super) struct PairOut {
    pub(super) f: [f64; 3],
    pub(super) torque: [f64; 3],
    pub(super) elastic: f64,
    pub(super) normal: f64,
    pub(super) friction: f64,
    pub(super) violation: bool,
}

/// The portable kernel: one contact at a time, in the lane arithmetic of [`avx2`] (so the
/// two give the same bits), four running sums as the four lanes.
pub(super) fn portable_pair_range<const FRICTION: bool, const ROTATION: bool>(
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
pub(super) fn lane_total(
    lanes: &[(f64, f64, f64, u64); LANES],
    tail: (f64, f64, f64, u64),
) -> Sums {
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
pub(super) fn pair_force<const FRICTION: bool, const ROTATION: bool>(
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
pub(super) fn scatter_one<const ROTATION: bool>(
    o: &PairOut,
    i: usize,
    j: usize,
    f: &mut Rows,
    t: &mut Rows,
) {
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

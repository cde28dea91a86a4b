//! Paper eqs. 1–3 at the engine's contacts: the walls' (by the reference's law on an axis),
//! and the pairs': their law written once over the lane type ([`law`], [`super::lanes`]),
//! run one contact at a time by the portable kernel and four at a time by the AVX2 one.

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
    let c = LawLanes::of(pl, |v| v);
    let mut lanes = [(0.0, 0.0, 0.0, 0u64); LANES];
    let full = ii.len() / LANES * LANES;
    let mut tail = (0.0, 0.0, 0.0, 0u64);
    for (k, (&i, &j)) in ii.iter().zip(jj).enumerate() {
        let acc = if k < full {
            &mut lanes[k % LANES]
        } else {
            &mut tail
        };
        one_contact::<FRICTION, ROTATION>(&c, i as usize, j as usize, g, f, t, acc);
    }
    lane_total(&lanes, tail)
}

/// One touching pair (i, j) by the law on `f64`: its force and torque scattered to both
/// grains ([`scatter_one`]) and its energy, powers and violation added to `acc`. The portable
/// kernel's every contact and the AVX2 kernel's tail, so that the two cannot drift apart.
#[inline(always)]
pub(super) fn one_contact<const FRICTION: bool, const ROTATION: bool>(
    c: &LawLanes<f64>,
    i: usize,
    j: usize,
    g: &Grains,
    f: &mut Rows,
    t: &mut Rows,
    acc: &mut (f64, f64, f64, u64),
) {
    let o = pair_force::<FRICTION, ROTATION>(c, i, j, g);
    scatter_one::<ROTATION>(&o, i, j, f, t);
    acc.0 += o.elastic;
    acc.1 += o.normal;
    acc.2 += o.friction;
    acc.3 += o.violation as u64;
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

/// The pair kernel's constants in lanes of `L`, made once a kernel call.
#[derive(Clone, Copy)]
pub(super) struct LawLanes<L> {
    pub(super) k_n: L,
    pub(super) gamma_n: L,
    pub(super) gamma_s: L,
    pub(super) mu: L,
    pub(super) d_contact: L,
    pub(super) radius: L,
    pub(super) lever_per_overlap: L,
    pub(super) zero: L,
    pub(super) one: L,
    pub(super) two_fifths: L,
    /// 1 + 1e-12: the Coulomb test's round-off allowance ([`exceeds_coulomb`]).
    pub(super) slack: L,
    pub(super) clamp: bool,
}

impl<L: Lane> LawLanes<L> {
    /// The constants of `pl`, each value broadcast to the lanes by `splat`.
    #[inline(always)]
    pub(super) fn of(pl: &PairLaw, splat: impl Fn(f64) -> L) -> LawLanes<L> {
        let law = &pl.law;
        LawLanes {
            k_n: splat(law.k_n),
            gamma_n: splat(law.gamma_n),
            gamma_s: splat(law.gamma_s),
            mu: splat(law.mu),
            d_contact: splat(pl.d_contact),
            radius: splat(pl.radius),
            lever_per_overlap: splat(pl.lever_per_overlap),
            zero: splat(0.0),
            one: splat(1.0),
            two_fifths: splat(0.4),
            slack: splat(1.0 + 1e-12),
            clamp: law.clamp == Clamp::On,
        }
    }
}

/// One contact's (or one lane group's) results: the force on i, the torque on both grains
/// (zero without rotation), the elastic energy, the normal and the friction dissipation, and
/// whether F_t exceeds μ F_n beyond round-off (`None` without friction).
#[derive(Clone, Copy)]
pub(super) struct LawOut<L: Lane> {
    pub(super) f: [L; 3],
    pub(super) torque: [L; 3],
    pub(super) elastic: L,
    pub(super) normal: L,
    pub(super) friction: L,
    pub(super) violation: Option<L::Mask>,
}

/// Paper eqs. 1–2 for touching pairs, written once for every kernel: the reference's law
/// (`ContactLaw::evaluate`) with n = d · (1/|d|) and each choice made by selection. `d` is
/// x_i − x_j, `vr` is v_i − v_j (evaluation velocities), and `spins` gives ω_i + ω_j (read
/// only with friction and rotation). The portable kernel runs it on `f64`, the AVX2 kernel on
/// four lanes; every step is one IEEE operation a lane, so the two give the same bits.
#[inline(always)]
pub(super) fn law<L: Lane, const FRICTION: bool, const ROTATION: bool>(
    c: &LawLanes<L>,
    d: [L; 3],
    vr: [L; 3],
    spins: impl FnOnce() -> [L; 3],
) -> LawOut<L> {
    let dist = dot(d, d).sqrt();
    let inv = c.one.div(dist);
    let n = d.map(|x| x.mul(inv));
    let overlap = c.d_contact.sub(dist);
    let lever = c.radius.sub(c.lever_per_overlap.mul(overlap));
    let sqrt_a = overlap.sqrt();
    let rate = dot(vr, n).neg();
    let elastic = c.k_n.mul(overlap).mul(sqrt_a);
    let raw = elastic.add(c.gamma_n.mul(rate).mul(sqrt_a));
    // 0 for raw ≤ 0 and for NaN (`maxpd`'s rule).
    let f_n = if c.clamp { raw.max(c.zero) } else { raw };
    let mut o = LawOut {
        f: n.map(|x| x.mul(f_n)),
        torque: [c.zero; 3],
        elastic: c.two_fifths.mul(elastic).mul(overlap),
        normal: f_n.sub(elastic).mul(rate),
        friction: c.zero,
        violation: None,
    };
    if FRICTION {
        // v_c = v − (ℓ (ω_i + ω_j)) × n: the pair's two levers are equal.
        let vc = if ROTATION {
            let s = spins().map(|x| x.mul(lever));
            [
                vr[0].sub(s[1].mul(n[2]).sub(s[2].mul(n[1]))),
                vr[1].sub(s[2].mul(n[0]).sub(s[0].mul(n[2]))),
                vr[2].sub(s[0].mul(n[1]).sub(s[1].mul(n[0]))),
            ]
        } else {
            vr
        };
        let vn = dot(vc, n);
        let vt = [0, 1, 2].map(|k| vc[k].sub(n[k].mul(vn)));
        let slip2 = dot(vt, vt);
        let viscous = c.gamma_s.mul(sqrt_a);
        let coulomb = c.mu.mul(f_n.abs());
        let is_viscous = viscous.mul(viscous).mul(slip2).le(coulomb.mul(coulomb));
        // The Coulomb lanes' √ and division only where a lane slides: in a resting bed most
        // groups are viscous throughout, and the branch goes the same way for long runs of
        // them. In a viscous lane the quotient may be 0/0; it is not selected.
        let (scale, power) = if L::all(is_viscous) {
            (viscous.neg(), viscous.mul(slip2))
        } else {
            let slip = slip2.sqrt();
            (
                L::select(is_viscous, viscous.neg(), coulomb.div(slip).neg()),
                L::select(is_viscous, viscous.mul(slip2), coulomb.mul(slip)),
            )
        };
        o.friction = power;
        let ft = vt.map(|x| x.mul(scale));
        o.f = [0, 1, 2].map(|k| o.f[k].add(ft[k]));
        if ROTATION {
            // ℓ (−n) × F_t, the same on both grains.
            o.torque = [
                n[1].mul(ft[2]).sub(n[2].mul(ft[1])).neg().mul(lever),
                n[2].mul(ft[0]).sub(n[0].mul(ft[2])).neg().mul(lever),
                n[0].mul(ft[1]).sub(n[1].mul(ft[0])).neg().mul(lever),
            ];
        }
        let cap = c.mu.mul(f_n);
        o.violation = Some(dot(ft, ft).gt(cap.mul(cap).mul(c.slack)));
    }
    o
}

/// [`law`] for one touching pair (i, j) of `g`, on `f64` ([`one_contact`]'s force).
#[inline(always)]
pub(super) fn pair_force<const FRICTION: bool, const ROTATION: bool>(
    c: &LawLanes<f64>,
    i: usize,
    j: usize,
    g: &Grains,
) -> PairOut {
    let (xi, xj, vi, vj) = (g.x[i].0, g.x[j].0, g.v[i].0, g.v[j].0);
    let o = law::<f64, FRICTION, ROTATION>(
        c,
        [0, 1, 2].map(|k| xi[k] - xj[k]),
        [0, 1, 2].map(|k| vi[k] - vj[k]),
        || {
            let (wi, wj) = (g.w[i].0, g.w[j].0);
            [0, 1, 2].map(|k| wi[k] + wj[k])
        },
    );
    PairOut {
        f: o.f,
        torque: o.torque,
        elastic: o.elastic,
        normal: o.normal,
        friction: o.friction,
        violation: o.violation.unwrap_or(false),
    }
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

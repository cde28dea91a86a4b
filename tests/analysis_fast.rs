//! Invariant: the fast analysis (issue 19) computes what TISEAN computes, to the last bit
//! where TISEAN's order is kept, and the same bits for any number of threads.
//! - FNN: the k-d tree with TISEAN's tie rule equals TISEAN's own procedure, written here
//!   literally from `false_nearest.c` (linked-list boxes of side ε, ε grown by √2 from 1e-5,
//!   each m starting at the ε where the previous m first found a neighbour), bit for bit,
//!   on data quantised so that neighbours at equal distances (ties) are common.
//! - Kantz and FNN: one thread and three threads give identical curves and tables.
//!
//! Catches: a tie settled by a rule other than TISEAN's box order, the ε carried over (or
//! not) differently, sums run in another order, partial sums that depend on the threads.

mod support;

use pdamp::analysis::fnn::{tables, FnnParams, FnnRow};
use pdamp::analysis::lyapunov::{kantz_curves, KantzParams};
use pdamp::analysis::series::{rescale, std_dev};
use proptest::prelude::*;

/// TISEAN 3.0.1 `false_nearest` for one column, as its source does it (with pdamp's delay).
fn tisean_fnn(data: &[f64], m_max: usize, tau: usize, ratio: f64, theiler: usize) -> Vec<FnnRow> {
    const BOX: usize = 1024;
    let x = rescale(data).unwrap().values;
    let range = rescale(data).unwrap().range;
    let sigma = std_dev(&x);
    let n_ref = x.len() - m_max * tau;
    let n_cand = x.len() - (m_max + 1) * tau;
    let index = |a: f64, eps: f64| ((a / eps) as i64 as usize) & (BOX - 1);
    let mut eps0 = 1e-5f64;
    let mut rows = Vec::new();
    for m in 1..=m_max {
        let last = (m - 1) * tau;
        let mut nearest = vec![false; n_ref];
        let (mut done, mut toolarge, mut aveps, mut vareps) = (0usize, 0usize, 0.0, 0.0);
        let mut eps = eps0;
        let mut alldone = false;
        while !alldone && eps < 2.0 * sigma / ratio {
            alldone = true;
            // mmb: boxes of linked lists, the latest point at the head.
            let mut head = vec![usize::MAX; BOX * BOX];
            let mut list = vec![usize::MAX; n_cand];
            for i in 0..n_cand {
                let c = index(x[i], eps) * BOX + index(x[i + last], eps);
                list[i] = head[c];
                head[c] = i;
            }
            for n in 0..n_ref {
                if nearest[n] {
                    continue;
                }
                let (bx, by) = (index(x[n], eps), index(x[n + last], eps));
                let (mut which, mut mindx) = (usize::MAX, 1.1f64);
                for dx in [BOX - 1, 0, 1] {
                    for dy in [BOX - 1, 0, 1] {
                        let c = ((bx + dx) & (BOX - 1)) * BOX + ((by + dy) & (BOX - 1));
                        let mut e = head[c];
                        while e != usize::MAX {
                            if e.abs_diff(n) > theiler {
                                let d = (0..m)
                                    .map(|k| (x[n + k * tau] - x[e + k * tau]).abs())
                                    .fold(0.0, f64::max);
                                if d < mindx && d > 0.0 {
                                    which = e;
                                    mindx = d;
                                }
                            }
                            e = list[e];
                        }
                    }
                }
                if which != usize::MAX && mindx <= eps && mindx <= sigma / ratio {
                    nearest[n] = true;
                    aveps += mindx;
                    vareps += mindx * mindx;
                    let gap = (x[n + m * tau] - x[which + m * tau]).abs() / mindx;
                    toolarge += (gap > ratio) as usize;
                    done += 1;
                } else {
                    alldone = false;
                }
            }
            eps *= std::f64::consts::SQRT_2;
            if done == 0 {
                eps0 = eps;
            }
        }
        rows.push(FnnRow {
            dim: m,
            fraction: toolarge as f64 / done as f64,
            mean_distance: aveps / done as f64 * range,
            rms_distance: (vareps / done as f64).sqrt() * range,
            counted: done,
        });
    }
    rows
}

/// Hénon x with noise, rounded to `levels` steps over its range: many equal distances.
fn quantised(len: usize, seed: u64, levels: f64) -> Vec<f64> {
    let h = support::henon(len);
    let e = support::noise(len, seed);
    h.iter()
        .zip(e)
        .map(|(a, b)| ((a + 1e-3 * b) * levels).round() / levels)
        .collect()
}

proptest! {
    #![proptest_config(support::proptest_config(12))]

    #[test]
    fn fnn_equals_tisean_procedure_bit_for_bit(
        seed in 0u64..1000,
        tau in 1usize..3,
        theiler in 0usize..3,
        levels in prop::sample::select(vec![50.0, 400.0, 1e9]),
        // 4 and 6 take the searches compiled for a fixed dimension, 9 the general one.
        max_dim in prop::sample::select(vec![4usize, 6, 9]),
    ) {
        let x = quantised(700, seed, levels);
        let p = FnnParams { max_dim, delay: tau, theiler, ..Default::default() };
        let ours = tables(&x, &p, &[2.0, 10.0]).unwrap();
        for (rows, ratio) in ours.iter().zip([2.0, 10.0]) {
            let theirs = tisean_fnn(&x, max_dim, tau, ratio, theiler);
            for (a, b) in rows.iter().zip(&theirs) {
                prop_assert_eq!(a.counted, b.counted, "R = {} m = {}", ratio, a.dim);
                prop_assert_eq!(a.fraction.to_bits(), b.fraction.to_bits(), "R = {} m = {}: {} vs {}", ratio, a.dim, a.fraction, b.fraction);
                prop_assert_eq!(a.mean_distance.to_bits(), b.mean_distance.to_bits(), "R = {} m = {}", ratio, a.dim);
                prop_assert_eq!(a.rms_distance.to_bits(), b.rms_distance.to_bits(), "R = {} m = {}", ratio, a.dim);
            }
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let x = support::lorenz_x(30_000, 0.01);
    let kantz = |threads| {
        kantz_curves(
            &x,
            &KantzParams {
                min_dim: 2,
                max_dim: 4,
                delay: 17,
                theiler: 100,
                eps_min: Some(0.2),
                eps_max: Some(2.0),
                threads,
                ..KantzParams::default()
            },
        )
        .unwrap()
    };
    let (one, three) = (kantz(1), kantz(3));
    assert_eq!(one.len(), three.len());
    for (a, b) in one.iter().zip(&three) {
        assert_eq!(a.count, b.count);
        let bits = |c: &[f64]| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.s), bits(&b.s), "ε {} m {}", a.eps, a.dim);
    }
    let fnn = |threads| {
        tables(
            &x,
            &FnnParams {
                max_dim: 6,
                delay: 1,
                threads,
                ..Default::default()
            },
            &[2.0],
        )
        .unwrap()
    };
    let (one, three) = (fnn(1), fnn(3));
    for (a, b) in one[0].iter().zip(&three[0]) {
        assert_eq!(a.counted, b.counted);
        assert_eq!(a.fraction.to_bits(), b.fraction.to_bits());
        assert_eq!(a.mean_distance.to_bits(), b.mean_distance.to_bits());
    }
}

//! Invariant: the box-assisted neighbour searches of `fnn` and `lyapunov` find exactly the
//! neighbours that brute force finds, so their outputs equal those of a brute-force
//! implementation written here from SPEC §5 (counts exactly, averages to round-off).
//! Catches: a box grid that misses the wrapped edge, a Theiler window applied as ≥ instead
//! of >, the max norm confused with the Euclidean one, candidates taken from the wrong range.

mod support;

use pdamp::analysis::fnn::{table, FnnParams};
use pdamp::analysis::lyapunov::{kantz_curves, KantzParams};
use pdamp::analysis::series::{rescale, std_dev};
use proptest::prelude::*;

fn brute_fnn(
    data: &[f64],
    m_max: usize,
    tau: usize,
    ratio: f64,
    theiler: usize,
) -> Vec<(usize, usize)> {
    let x = rescale(data).unwrap().values;
    let sigma = std_dev(&x);
    let n_ref = x.len() - m_max * tau;
    let n_cand = x.len() - (m_max + 1) * tau;
    (1..=m_max)
        .map(|m| {
            let (mut counted, mut false_count) = (0, 0);
            for n in 0..n_ref {
                let mut best: Option<(usize, f64)> = None;
                for j in 0..n_cand {
                    if n.abs_diff(j) <= theiler {
                        continue;
                    }
                    let d = (0..m)
                        .map(|k| (x[n + k * tau] - x[j + k * tau]).abs())
                        .fold(0.0, f64::max);
                    if d > 0.0 && best.is_none_or(|(_, b)| d < b) {
                        best = Some((j, d));
                    }
                }
                if let Some((j, d)) = best {
                    if d <= sigma / ratio {
                        counted += 1;
                        if (x[n + m * tau] - x[j + m * tau]).abs() / d > ratio {
                            false_count += 1;
                        }
                    }
                }
            }
            (counted, false_count)
        })
        .collect()
}

fn brute_kantz(
    data: &[f64],
    m: usize,
    m_max: usize,
    tau: usize,
    eps_rescaled: f64,
    smax: usize,
    theiler: usize,
) -> (Vec<f64>, Vec<usize>) {
    let x = rescale(data).unwrap().values;
    let n_ref = x.len() - smax - (m_max - 1) * tau;
    let mut s = vec![0.0; smax + 1];
    let mut c = vec![0usize; smax + 1];
    for i in 0..n_ref {
        let neigh: Vec<usize> = (0..n_ref)
            .filter(|&j| {
                i.abs_diff(j) > theiler
                    && (0..m)
                        .map(|k| (x[i + k * tau] - x[j + k * tau]).powi(2))
                        .sum::<f64>()
                        <= eps_rescaled * eps_rescaled
            })
            .collect();
        if neigh.is_empty() {
            continue;
        }
        for dn in 0..=smax {
            let d2: Vec<f64> = neigh
                .iter()
                .map(|&j| {
                    (0..m)
                        .map(|k| (x[i + dn + k * tau] - x[j + dn + k * tau]).powi(2))
                        .sum()
                })
                .filter(|&d| d > 0.0)
                .collect();
            if !d2.is_empty() {
                c[dn] += 1;
                s[dn] += 0.5 * (d2.iter().sum::<f64>() / d2.len() as f64).ln();
            }
        }
    }
    (
        s.iter()
            .zip(&c)
            .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
            .collect(),
        c,
    )
}

fn series() -> impl Strategy<Value = (Vec<f64>, usize, usize)> {
    (0u64..1000, 1usize..4, 0usize..5).prop_map(|(seed, tau, theiler)| {
        // Hénon with a little noise: clustered points, exact duplicates impossible.
        let h = support::henon(600);
        let e = support::noise(600, seed);
        (
            h.iter().zip(e).map(|(a, b)| a + 1e-3 * b).collect(),
            tau,
            theiler,
        )
    })
}

proptest! {
    #![proptest_config(support::proptest_config(8))]

    #[test]
    fn fnn_box_search_equals_brute_force((x, tau, theiler) in series(), ratio in prop::sample::select(vec![2.0, 10.0])) {
        let p = FnnParams { max_dim: 4, delay: tau, theiler, ..Default::default() };
        let rows = table(&x, &p, ratio).unwrap();
        let brute = brute_fnn(&x, 4, tau, ratio, theiler);
        for (row, (counted, false_count)) in rows.iter().zip(brute) {
            prop_assert_eq!(row.counted, counted, "m = {}", row.dim);
            prop_assert_eq!((row.fraction * counted as f64).round() as usize, false_count, "m = {}", row.dim);
        }
    }

    #[test]
    fn kantz_box_search_equals_brute_force((x, tau, theiler) in series()) {
        let p = KantzParams { min_dim: 2, max_dim: 3, delay: tau, steps: 10, theiler, eps_count: 2, eps_min: None, eps_max: None, reference_points: None, threads: 1 };
        let curves = kantz_curves(&x, &p).unwrap();
        let range = rescale(&x).unwrap().range;
        for c in &curves {
            let (s, count) = brute_kantz(&x, c.dim, 3, tau, c.eps / range, 10, theiler);
            prop_assert_eq!(&c.count, &count, "eps {} m {}", c.eps, c.dim);
            for (a, b) in c.s.iter().zip(&s) {
                prop_assert!((a.is_nan() && b.is_nan()) || (a - b).abs() < 1e-10, "eps {} m {}: {a} vs {b}", c.eps, c.dim);
            }
        }
    }
}

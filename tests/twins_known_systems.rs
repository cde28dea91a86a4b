//! Invariant: the finite-size Lyapunov exponent of twin runs, and the growth law read from it
//! above the noise (analysis::fsle, issue 35 item 2), classify systems whose answer is known:
//! Lorenz, Rössler and Ueda's Duffing attractor grow exponentially at their known exponents
//! (noise-free: within 15–25 %); with dynamical noise of 1–2 % of the attractor a kick a
//! period (the grains' level) they still read exponential; a forced limit cycle saturates at
//! the noise level; a torus, whose free phase the noise makes wander, reads diffusive
//! (λ(δ) ∝ δ⁻²); independent noise with no dynamics saturates and a bare random walk
//! diffuses: neither is called chaos. Each keeps its answer when the twins' noise becomes
//! independent only over 1.5–3 periods (micro states that separate at 7–14 e-foldings a
//! period, as the grains' did at 18.5 Hz). Any pure exponential, at any rate and start, gives
//! its rate at every threshold (proptest).
//! Catches: a λ(δ) off by a factor (thresholds, crossing times, ln r), a rule that calls
//! noise-driven separation chaos or a torus's phase diffusion exponential, a rule that calls
//! a regular orbit anything but saturating, a noise floor read inside the grains' own growth.
//!
//! Known values: Lorenz (σ = 10, ρ = 28, β = 8/3) λ = 0.906 (Sprott, "Chaos and Time-Series
//! Analysis", 2003, table A.1); Rössler (a = b = 0.2, c = 5.7) λ = 0.0714 (ibid.); Ueda
//! (k = 0.05, B = 7.5) λ ≈ 0.1 per time unit (systems.rs, Ueda 1979).

use pdamp::analysis::fsle::{fsle, growth_law, noise_floor, still_growing, GrowthLaw, Reading};
use pdamp::systems::{
    twin_separations, Flow, KnownTwinPlan, FORCED_CYCLE, LORENZ, ROSSLER, UEDA, VDP_TORUS,
};

/// The twins of a known system: `pairs` pairs followed for `horizon` periods, 20 samples a
/// period, δ₀ = 1e-9, kicks of `noise` drawn independently (`micro_rate` 0) or from micro
/// states that separate at `micro_rate` e-foldings a period.
fn plan(pairs: usize, horizon: f64, noise: f64, micro_rate: f64, seed: u64) -> KnownTwinPlan {
    KnownTwinPlan {
        pairs,
        spacing: 3.0,
        horizon,
        per_period: 20,
        delta0: 1e-9,
        noise,
        micro_rate,
        seed,
    }
}

/// The growth law of 64 twin pairs of `flow`, followed for `horizon` periods.
fn read(flow: &Flow, horizon: f64, noise: f64) -> Reading {
    let plan = plan(64, horizon, noise, 0.0, 7);
    let (curves, dt) = twin_separations(flow, &plan);
    read_curves(&curves, dt, plan.per_period)
}

fn read_curves(curves: &[Vec<f64>], dt: f64, per_period: usize) -> Reading {
    let f = fsle(curves, dt, 1e-9, 1.4, 2f64.sqrt()).unwrap();
    growth_law(&f, curves, per_period)
}

fn exponent(name: &str, r: &Reading) -> f64 {
    match r.law {
        GrowthLaw::Exponential { lambda, .. } => lambda,
        _ => panic!("{name}: {:?}, expected exponential ({r:?})", r.law),
    }
}

#[test]
fn noise_free_chaos_grows_at_the_known_exponents() {
    for (flow, horizon, known, tol) in [
        (LORENZ, 40.0, 0.906, 0.15),
        (ROSSLER, 80.0, 0.0714, 0.2),
        (UEDA, 60.0, 0.1, 0.25),
    ] {
        let l = exponent(flow.name, &read(&flow, horizon, 0.0));
        assert!(
            (l - known).abs() < tol * known,
            "{}: λ = {l:.4}, known {known} (±{:.0} %)",
            flow.name,
            tol * 100.0
        );
    }
}

#[test]
fn regular_orbits_without_noise_stay_at_their_start() {
    for flow in [FORCED_CYCLE, VDP_TORUS] {
        let r = read(&flow, 100.0, 0.0);
        assert!(
            matches!(r.law, GrowthLaw::Saturating { level } if level < 1e-6),
            "{}: {:?}",
            flow.name,
            r.law
        );
    }
}

#[test]
fn chaos_with_the_grains_noise_still_reads_exponential() {
    // With noise the exponent reads high (the kicks add growth the fit's D/δ² does not take
    // out wholly): measured 1.3–1.4 for Lorenz, 0.17 for Rössler, 0.11–0.12 for Ueda. Its
    // order of magnitude is what is checked; the classification is the result.
    for (flow, horizon, known, noises) in [
        (LORENZ, 40.0, 0.906, &[0.01, 0.02][..]),
        (ROSSLER, 80.0, 0.0714, &[0.01][..]),
        (UEDA, 60.0, 0.1, &[0.01, 0.02][..]),
    ] {
        for &noise in noises {
            let name = format!("{} at {} % noise", flow.name, noise * 100.0);
            let l = exponent(&name, &read(&flow, horizon, noise));
            assert!(
                l > 0.5 * known && l < 3.0 * known,
                "{name}: λ = {l:.4}, known {known}"
            );
        }
    }
}

#[test]
fn a_noisy_limit_cycle_saturates_at_the_noise_level() {
    for noise in [0.01, 0.02, 0.05] {
        let r = read(&FORCED_CYCLE, 40.0, noise);
        match r.law {
            GrowthLaw::Saturating { level } => assert!(
                level < 3.0 * noise,
                "noise {noise}: saturates at {level}, above the noise"
            ),
            ref other => panic!("noise {noise}: {other:?}, expected saturating"),
        }
    }
}

#[test]
fn a_noisy_torus_diffuses() {
    for noise in [0.01, 0.02] {
        let r = read(&VDP_TORUS, 2000.0, noise);
        assert!(
            matches!(r.law, GrowthLaw::Diffusive { .. }),
            "torus at {} % noise: {:?} ({r:?})",
            noise * 100.0,
            r.law
        );
    }
}

/// Deterministic Gaussian numbers for the dynamics-free ensembles.
fn gauss(seed: u64, n: usize) -> Vec<f64> {
    pdamp::systems::noise(n, seed)
}

#[test]
fn noise_without_dynamics_is_never_called_chaos() {
    let (pairs, steps, per_period) = (64, 2000, 20);
    // Independent noise: each sample's separation is |ξ_a − ξ_b| ε, no memory.
    let eps = 0.02;
    let white: Vec<Vec<f64>> = (0..pairs)
        .map(|p| {
            gauss(p as u64 + 1, steps)
                .iter()
                .map(|x| (eps * x).abs())
                .collect()
        })
        .collect();
    let r = read_curves(&white, 0.05, per_period);
    assert!(
        matches!(r.law, GrowthLaw::Saturating { .. }),
        "white noise: {:?}",
        r.law
    );
    // A random walk of the separation (kicks that accumulate, nothing that restores or
    // stretches): d² grows linearly in time. Diffusive when it has room (a period of five
    // samples, so that the floor is the first five kicks); a slow one still growing at the
    // end of the horizon is not saturated.
    let walk = |step: f64, steps: usize| -> Vec<Vec<f64>> {
        (0..pairs)
            .map(|p| {
                let kicks = gauss(1000 + p as u64, 2 * steps);
                let (mut x, mut y) = (0.0f64, 0.0f64);
                (0..steps)
                    .map(|k| {
                        x += step * kicks[2 * k];
                        y += step * kicks[2 * k + 1];
                        x.hypot(y)
                    })
                    .collect()
            })
            .collect()
    };
    let r = read_curves(&walk(0.005, 8000), 0.05, 5);
    assert!(
        matches!(r.law, GrowthLaw::Diffusive { .. }),
        "random walk: {:?} ({r:?})",
        r.law
    );
    let r = read_curves(&walk(0.004, 2000), 0.05, 5);
    assert!(
        !matches!(
            r.law,
            GrowthLaw::Saturating { .. } | GrowthLaw::Exponential { .. }
        ),
        "a slow random walk: {:?} ({r:?})",
        r.law
    );
}

/// The "still separating" test at the DEM's ensemble size (16 pairs, 30 periods of 16
/// samples) errs at its stated rate: on stationary separations, slowly correlated ones included
/// (an Ornstein–Uhlenbeck pair separation whose correlation time is a quarter of the horizon:
/// an ensemble that has saturated but whose curves wander slowly, as the DEM's at 13 Hz), few
/// ensembles read as still growing (measured: 6.5 % of 400 with a correlation time of 4
/// samples, 3.7 % with 120, against the test's nominal 3.8 % for 16 pairs; bound at 8 %); a
/// random walk (d ∝ √t) is caught in most. The median late-to-mid ratio above 1.25, the rule
/// before, read 0 % and 9.2 % of the same ensembles as growing: blind to fast noise, fooled by
/// slow (printed, not asserted: it is gone).
#[test]
fn the_sign_test_errs_at_its_level_on_saturated_ensembles() {
    let (pairs, samples, ensembles) = (16, 480, 400);
    let ou = |seed: u64, tau: f64| -> Vec<f64> {
        // 2-D OU started stationary: x ← a x + √(1 − a²) ξ per sample, a = e^(−1/τ).
        let a = (-1.0 / tau).exp();
        let b = (1.0 - a * a).sqrt();
        let xi = gauss(seed, 2 * samples + 2);
        let (mut x, mut y) = (xi[0], xi[1]);
        (0..samples)
            .map(|k| {
                x = a * x + b * xi[2 + 2 * k];
                y = a * y + b * xi[3 + 2 * k];
                0.1 * x.hypot(y)
            })
            .collect()
    };
    let old_rule = |e: &[Vec<f64>]| {
        let mut r: Vec<f64> = e
            .iter()
            .map(|d| {
                let q = d.len() / 4;
                let m = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
                m(&d[3 * q..]) / m(&d[q..2 * q])
            })
            .collect();
        r.sort_by(f64::total_cmp);
        0.5 * (r[7] + r[8]) > 1.25
    };
    for tau in [4.0, samples as f64 / 4.0] {
        let (mut sign, mut old) = (0, 0);
        for e in 0..ensembles {
            let ens: Vec<Vec<f64>> = (0..pairs)
                .map(|p| ou(10_000 * (e as u64 + 1) + p as u64, tau))
                .collect();
            sign += still_growing(&ens) as usize;
            old += old_rule(&ens) as usize;
        }
        let rate = sign as f64 / ensembles as f64;
        eprintln!(
            "τ = {tau} samples: sign test {rate:.3}, old rule {:.3} of ensembles read growing",
            old as f64 / ensembles as f64
        );
        assert!(
            rate < 0.08,
            "τ = {tau}: {rate} of saturated ensembles read growing"
        );
    }
    let mut caught = 0;
    for e in 0..100u64 {
        let ens: Vec<Vec<f64>> = (0..pairs)
            .map(|p| {
                let kicks = gauss(777_000 + 100 * e + p as u64, 2 * samples);
                let (mut x, mut y) = (0.0f64, 0.0f64);
                (0..samples)
                    .map(|k| {
                        x += kicks[2 * k];
                        y += kicks[2 * k + 1];
                        x.hypot(y)
                    })
                    .collect()
            })
            .collect();
        caught += still_growing(&ens) as usize;
    }
    assert!(
        caught >= 80,
        "a random walk read growing in {caught} of 100 ensembles"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// Any pure exponential growth, at any rate and start, sampled finely: λ(δ) is its rate
    /// at every threshold it crosses (the crossings are interpolated in ln d, so exactly).
    #[test]
    fn pure_exponential_growth_gives_its_rate_everywhere(
        rate in 0.1f64..10.0,
        d0 in 1e-12f64..1e-6,
        spread in 0.0f64..0.5,
    ) {
        let dt = 0.02 / rate;
        let curves: Vec<Vec<f64>> = (0..8)
            .map(|p| {
                let start = d0 * (1.0 + spread * p as f64 / 8.0);
                (0..4000).map(|k| (start * (rate * k as f64 * dt).exp()).min(1.0)).collect()
            })
            .collect();
        let f = fsle(&curves, dt, 2.0 * d0, 0.5, 2f64.sqrt()).unwrap();
        for k in 0..f.delta.len() {
            if f.pairs[k] == curves.len() {
                proptest::prop_assert!(
                    (f.lambda[k] - rate).abs() < 1e-6 * rate,
                    "λ({}) = {} for rate {rate}", f.delta[k], f.lambda[k]
                );
            }
        }
    }
}

/// The grains' own chaos, slow: twins whose kicks come apart only over a few periods (micro
/// states separating at 7 or 14 e-foldings a period from 1e-9: ≈ 3 or 1.5 periods; the DEM
/// at 18.5 Hz took two in most pairs). Each system keeps the answer it has with independent
/// kicks, also when half of the pairs come apart fast and half slowly (as the DEM's pairs
/// did: their floors spread over two decades). Measured with the floor of the first period
/// alone, the rule before: the torus read exponential (λ_c = 12.6 and 5.3 at rates 7 and 14),
/// Lorenz 26 and 19 (known 0.906), Ueda 7.6 and 2.8 (known 0.1) — the grains' rate taken for
/// the collective one. Below MICRO_GROWTH (rate 3, 4 doublings a period) the rule still
/// fails so, as its module doc says: the torus reads exponential.
#[test]
fn slow_microscopic_chaos_is_not_read_as_collective() {
    let noise = 0.02;
    let ensemble = |flow: &Flow, horizon: f64, rates: [f64; 2]| -> (Vec<Vec<f64>>, f64) {
        let (mut a, dt) = twin_separations(flow, &plan(32, horizon, noise, rates[0], 7));
        let (b, _) = twin_separations(flow, &plan(32, horizon, noise, rates[1], 8));
        a.extend(b);
        (a, dt)
    };
    for rates in [[7.0, 7.0], [14.0, 14.0], [7.0, 30.0]] {
        // The first period's largest separation is far below the noise: the kicks were still
        // alike in it. The floor is at the noise's level.
        let (curves, dt) = ensemble(&VDP_TORUS, 2000.0, rates);
        let first_period: Vec<Vec<f64>> = curves.iter().map(|d| d[..20].to_vec()).collect();
        if rates[1] == 7.0 {
            assert!(noise_floor(&first_period, 20) < 1e-6, "{rates:?}");
        }
        let floor = noise_floor(&curves, 20);
        assert!(
            floor > 0.5 * noise && floor < 3.0 * noise,
            "{rates:?}: floor {floor}"
        );
        let r = read_curves(&curves, dt, 20);
        assert!(
            matches!(r.law, GrowthLaw::Diffusive { .. }),
            "torus, micro rates {rates:?}: {:?}",
            r.law
        );
        let (curves, dt) = ensemble(&FORCED_CYCLE, 40.0, rates);
        let r = read_curves(&curves, dt, 20);
        assert!(
            matches!(r.law, GrowthLaw::Saturating { level } if level < 3.0 * noise),
            "forced cycle, micro rates {rates:?}: {:?}",
            r.law
        );
        let (curves, dt) = ensemble(&LORENZ, 40.0, rates);
        let l = exponent(
            &format!("Lorenz, micro rates {rates:?}"),
            &read_curves(&curves, dt, 20),
        );
        assert!(
            l > 0.5 * 0.906 && l < 3.0 * 0.906,
            "Lorenz, micro rates {rates:?}: λ = {l}"
        );
        let (curves, dt) = ensemble(&UEDA, 60.0, rates);
        match read_curves(&curves, dt, 20).law {
            GrowthLaw::Exponential { lambda, .. } => assert!(
                lambda > 0.05 && lambda < 0.3,
                "Ueda, micro rates {rates:?}: λ = {lambda}"
            ),
            // Three thresholds where four are needed at rate 7: not a wrong answer.
            GrowthLaw::Undecided { .. } => {}
            ref other => panic!("Ueda, micro rates {rates:?}: {other:?}"),
        }
    }
    let (curves, dt) = ensemble(&VDP_TORUS, 2000.0, [3.0, 3.0]);
    assert!(
        matches!(
            read_curves(&curves, dt, 20).law,
            GrowthLaw::Exponential { .. }
        ),
        "the failure below MICRO_GROWTH is gone: update analysis::fsle's doc"
    );
}

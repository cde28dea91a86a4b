//! Invariant: the least-squares fit of paper eq. 4 recovers M_eff (and C_eff) from synthetic
//! data with known values plus noise, within a few of its own standard errors, when the
//! weighting matches the noise (relative for multiplicative, absolute for additive); data that
//! cannot determine C_eff are refused with a message that says so.
//! Catches: a wrong Jacobian (slow or wrong convergence), standard errors off by a factor,
//! a fit that reports a number for an undetermined parameter.

mod support;

use pdamp::analysis::frf::{fit, response, FitMode, FrfModel, Weighting};
use proptest::prelude::*;

const MODEL: FrfModel = FrfModel {
    stiffness: 21_500.0,
    base_amplitude: 0.0045,
    damping: 7.6,
};

fn data(m: f64, c: f64, noise_rel: f64, seed: u64, freqs: &[f64]) -> Vec<f64> {
    let e = support::noise(freqs.len(), seed);
    freqs
        .iter()
        .zip(e)
        .map(|(&f, n)| {
            response(&MODEL, m, c, 2.0 * std::f64::consts::PI * f) * (1.0 + noise_rel * n)
        })
        .collect()
}

/// Additive noise of `sd` metres.
fn data_additive(m: f64, c: f64, sd: f64, seed: u64, freqs: &[f64]) -> Vec<f64> {
    let e = support::noise(freqs.len(), seed);
    freqs
        .iter()
        .zip(e)
        .map(|(&f, n)| response(&MODEL, m, c, 2.0 * std::f64::consts::PI * f) + sd * n)
        .collect()
}

fn sweep() -> Vec<f64> {
    (1..=60).map(|k| 0.5 * k as f64).collect()
}

proptest! {
    #![proptest_config(support::proptest_config(48))]

    #[test]
    fn recovers_mass_and_damping(m in 1.5f64..4.0, c in 3.0f64..40.0, seed in 0u64..10_000) {
        let f = sweep();
        let x = data(m, c, 0.01, seed, &f);
        let r = fit(&f, &x, &MODEL, FitMode::MassAndDamping, Weighting::Relative).unwrap();
        // 4 standard errors: a false failure once in ~16 000 parameters.
        prop_assert!((r.m_eff - m).abs() < 4.0 * r.m_eff_se, "M {} ± {} vs {m}", r.m_eff, r.m_eff_se);
        prop_assert!((r.c_eff - c).abs() < 4.0 * r.c_eff_se, "C {} ± {} vs {c}", r.c_eff, r.c_eff_se);
        let r1 = fit(&f, &data(m, MODEL.damping, 0.01, seed, &f), &MODEL, FitMode::MassOnly, Weighting::Relative).unwrap();
        prop_assert!((r1.m_eff - m).abs() < 4.0 * r1.m_eff_se, "M-only {} ± {} vs {m}", r1.m_eff, r1.m_eff_se);
        // Additive noise with absolute residuals: the matching weighting recovers them too.
        let xa = data_additive(m, c, 2e-4, seed, &f);
        let ra = fit(&f, &xa, &MODEL, FitMode::MassAndDamping, Weighting::Absolute).unwrap();
        prop_assert!((ra.m_eff - m).abs() < 4.0 * ra.m_eff_se, "abs M {} ± {} vs {m}", ra.m_eff, ra.m_eff_se);
        prop_assert!((ra.c_eff - c).abs() < 4.0 * ra.c_eff_se, "abs C {} ± {} vs {c}", ra.c_eff, ra.c_eff_se);
    }
}

#[test]
fn exact_data_are_fitted_exactly() {
    let f = sweep();
    let x = data(2.597, 12.0, 0.0, 0, &f);
    let r = fit(&f, &x, &MODEL, FitMode::MassAndDamping, Weighting::Relative).unwrap();
    assert!(
        (r.m_eff - 2.597).abs() < 1e-9 && (r.c_eff - 12.0).abs() < 1e-6,
        "{r:?}"
    );
}

#[test]
fn damping_far_from_resonance_is_refused() {
    // Resonance at 15 Hz; data only far below it: C_eff barely changes X there.
    let f: Vec<f64> = (1..=10).map(|k| 0.5 * k as f64).collect();
    let x = data(2.6, 7.6, 0.01, 1, &f);
    let e = fit(&f, &x, &MODEL, FitMode::MassAndDamping, Weighting::Relative)
        .unwrap_err()
        .to_string();
    assert!(e.contains("C_eff"), "{e}");
    // M_eff alone is still determined.
    assert!(fit(&f, &x, &MODEL, FitMode::MassOnly, Weighting::Relative).is_ok());
}

#[test]
fn bad_input_is_an_error() {
    assert!(fit(
        &[1.0],
        &[1.0],
        &MODEL,
        FitMode::MassOnly,
        Weighting::Relative
    )
    .is_err());
    assert!(fit(
        &[1.0, 2.0, 3.0],
        &[1.0, f64::NAN, 1.0],
        &MODEL,
        FitMode::MassOnly,
        Weighting::Relative
    )
    .is_err());
    assert!(fit(
        &[1.0, -2.0, 3.0],
        &[1.0, 1.0, 1.0],
        &MODEL,
        FitMode::MassOnly,
        Weighting::Relative
    )
    .is_err());
    assert!(fit(
        &[1.0, 2.0],
        &[1.0],
        &MODEL,
        FitMode::MassOnly,
        Weighting::Relative
    )
    .is_err());
}

/// The standard errors, residuals and condition number against their definitions computed
/// independently: the Jacobian of the weighted residuals by central differences of eq. 4
/// ([`response`]) at the fitted values, s² = SSR/(n − p), and the covariance s² (JᵀJ)⁻¹.
/// The proptest above bounds the errors only within a factor; this pins them, with each
/// weighting and both modes, on data moved off the model by a fixed ±1 % pattern.
#[test]
fn standard_errors_are_their_definition() {
    let f = sweep();
    let w = |f: f64| 2.0 * std::f64::consts::PI * f;
    let x: Vec<f64> = data(2.6, 11.0, 0.0, 0, &f)
        .iter()
        .enumerate()
        .map(|(i, x)| x * (1.0 + 0.01 * [1.0, -1.0, 0.5][i % 3]))
        .collect();
    for weighting in [Weighting::Relative, Weighting::Absolute] {
        let weight = |i: usize| match weighting {
            Weighting::Relative => x[i],
            Weighting::Absolute => 1.0,
        };
        for mode in [FitMode::MassOnly, FitMode::MassAndDamping] {
            let r = fit(&f, &x, &MODEL, mode, weighting).unwrap();
            let (m, c) = (r.m_eff, r.c_eff);
            let (n, p) = (f.len(), if mode == FitMode::MassOnly { 1 } else { 2 });
            let residual =
                |i: usize, m: f64, c: f64| (response(&MODEL, m, c, w(f[i])) - x[i]) / weight(i);
            let (hm, hc) = (1e-6 * m, 1e-6 * c);
            let jac: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    [
                        (residual(i, m + hm, c) - residual(i, m - hm, c)) / (2.0 * hm),
                        (residual(i, m, c + hc) - residual(i, m, c - hc)) / (2.0 * hc),
                    ]
                })
                .collect();
            let ssr: f64 = (0..n).map(|i| residual(i, m, c).powi(2)).sum();
            let s2 = ssr / (n - p) as f64;
            let jtj = |a: usize, b: usize| (0..n).map(|i| jac[i][a] * jac[i][b]).sum::<f64>();
            let (se_m, se_c) = if p == 1 {
                ((s2 / jtj(0, 0)).sqrt(), 0.0)
            } else {
                let det = jtj(0, 0) * jtj(1, 1) - jtj(0, 1) * jtj(1, 0);
                ((s2 * jtj(1, 1) / det).sqrt(), (s2 * jtj(0, 0) / det).sqrt())
            };
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs();
            let what = format!("{weighting:?} {mode:?}: {r:?}");
            assert!(
                close(r.m_eff_se, se_m),
                "M_eff se {} vs {se_m}: {what}",
                r.m_eff_se
            );
            assert!(
                (p == 1 && r.c_eff_se == 0.0 && r.c_eff == MODEL.damping)
                    || close(r.c_eff_se, se_c),
                "C_eff se {} vs {se_c}: {what}",
                r.c_eff_se
            );
            assert!(close(r.residual_rms, (ssr / n as f64).sqrt()), "{what}");
            for (i, &res) in r.residuals.iter().enumerate() {
                let want = response(&MODEL, m, c, w(f[i])) - x[i];
                assert!((res - want).abs() <= 1e-12 * x[i].abs(), "{what}");
            }
            // One column scaled to unit length has condition 1; two, at least 1.
            assert!(if p == 1 {
                (r.condition - 1.0).abs() < 1e-12
            } else {
                r.condition > 1.0
            });
            // The fit is at a minimum: the gradient Jᵀr vanishes against its scale.
            let grad: f64 = (0..n).map(|i| jac[i][0] * residual(i, m, c)).sum();
            assert!(
                grad.abs() <= 1e-6 * (jtj(0, 0) * ssr).sqrt(),
                "∂SSR/∂M {grad}: {what}"
            );
        }
    }
}

//! The nonlinear prediction error against the horizon (issue 35, item 3; Sugihara & May,
//! Nature 344, 734 (1990); TISEAN's `zeroth` at several steps ahead): a witness of
//! deterministic chaos that does not need a scaling region.
//!
//! The error e(h) of the local-constant predictor ([`super::surrogate::prediction_error`],
//! normalised by the series' spread) at horizons h = 1, 2, …: chaos is predictable at short
//! horizons and forgets at an exponential rate, so e(h) starts small and grows roughly as
//! e^{λh} until it saturates near 1; a regular orbit (periodic, or quasi-periodic on a torus)
//! is as predictable far ahead as near, so e(h) stays flat and small; noise is unpredictable at
//! every horizon, so e(h) is flat near 1 or above. [`growth`] reads the rate: the slope of
//! ln e(h) against h over the horizons where e is still below [`BEFORE_SATURATION`].
//!
//! Failure modes, measured (`tests/witnesses_known_systems.rs`):
//! - a regular orbit with noise has a floor e(h) ≈ the noise's share, flat: a growth near 0
//!   with a large e(1) is noise on a regular orbit, not chaos;
//! - the rate is per sample, and for chaos it reads below the Lyapunov exponent when the
//!   neighbours are far apart (few points: the error's start is not small) and saturates
//!   within a few horizons when λ is large; it is a witness of *growth*, not an estimator of λ;
//! - a deterministic map with λ < 0 (a fixed point) gives e(h) at round-off and a rate of
//!   noise: a constant section is refused first (surrogate module).

use super::surrogate::prediction_error;
use super::AnalysisError;

/// e(h) above this is treated as saturated and left out of the rate.
pub const BEFORE_SATURATION: f64 = 0.5;

/// e(h) for h in `1..=max_horizon` (embedding m, delay d, k neighbours).
pub fn error_curve(
    x: &[f64],
    m: usize,
    d: usize,
    k: usize,
    max_horizon: usize,
) -> Result<Vec<f64>, AnalysisError> {
    if max_horizon == 0 {
        return Err(AnalysisError::Input(
            "prediction: max_horizon must be at least 1".into(),
        ));
    }
    if super::is_constant(x) {
        return Err(AnalysisError::Degenerate(
            "prediction: the series is constant to 1e-9".into(),
        ));
    }
    (1..=max_horizon)
        .map(|h| prediction_error(x, m, d, h, k))
        .collect()
}

/// The growth of e(h): the least-squares slope of ln e(h) against h (per sample) over the
/// first horizons while e(h) < [`BEFORE_SATURATION`], None when fewer than two qualify.
pub fn growth(curve: &[f64]) -> Option<f64> {
    let n = curve
        .iter()
        .take_while(|&&e| e > 0.0 && e < BEFORE_SATURATION)
        .count();
    if n < 2 {
        return None;
    }
    let h: Vec<f64> = (1..=n).map(|h| h as f64).collect();
    let ln: Vec<f64> = curve[..n].iter().map(|e| e.ln()).collect();
    Some(super::slope(&h, &ln).0)
}

#[cfg(test)]
mod tests {
    //! The growth rate of e(h) by hand: an exponential 0.01 e^{0.3h} reads 0.3 over the
    //! horizons below saturation, a value of exactly 0.5 (or 0) ends them, and fewer than two
    //! give none; the curve's refusals. Catches the saturation bound compared with ≤, the rate
    //! read over the wrong horizons, and a lost refusal.
    use super::*;

    #[test]
    fn an_exponential_error_grows_at_its_rate() {
        let curve: Vec<f64> = (1..=20).map(|h| 0.01 * (0.3 * h as f64).exp()).collect();
        // Below 0.5 up to h = 13 (0.494); the saturated rest is left out.
        assert!((growth(&curve).unwrap() - 0.3).abs() < 1e-12);
        // 0.5 itself is saturated: the rate of the first two, ln 2.
        let g = growth(&[0.1, 0.2, 0.5, 0.3]).unwrap();
        assert!((g - 2f64.ln()).abs() < 1e-12, "{g}");
        // A zero error (round-off prediction) ends the horizons too.
        assert_eq!(growth(&[0.1, 0.0, 0.2]), None);
        assert_eq!(growth(&[0.1]), None);
        assert_eq!(growth(&[0.6, 0.1, 0.2]), None);
    }

    #[test]
    fn the_curves_refusals() {
        let x: Vec<f64> = (0..200).map(|i| (i as f64 * 0.7).sin()).collect();
        assert!(error_curve(&x, 2, 1, 4, 0).is_err());
        assert!(error_curve(&[1.0; 200], 2, 1, 4, 3).is_err());
        assert_eq!(error_curve(&x, 2, 1, 4, 3).unwrap().len(), 3);
    }
}

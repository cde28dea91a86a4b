//! Time-series analysis as the paper did it with TISEAN (SPEC §5): pure functions over
//! `&[f64]` returning plain result structs. One file per method.
//!
//! ```
//! // The first harmonic of a sampled cosine, as the sweep reads the box amplitude X.
//! use pdamp::analysis::amplitude::amplitude;
//! let omega = 2.0 * std::f64::consts::PI * 5.0;
//! let t: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
//! let z: Vec<f64> = t.iter().map(|t| 0.004 * (omega * t).cos()).collect();
//! let a = amplitude(&t, &z, omega).unwrap();
//! assert!((a.first_harmonic - 0.004).abs() < 1e-9);
//! ```

pub mod amplitude;
pub mod boxgrid;
pub mod correlation;
pub mod embed;
pub mod fnn;
pub mod frf;
pub mod fsle;
pub mod lyapunov;
pub mod mutual;
pub mod poincare;
pub mod predictability;
pub mod record;
pub mod regime;
pub mod response;
pub mod return_map;
pub mod series;
pub mod spectrum;
pub mod surrogate;
pub mod verdict;
pub mod windows;
pub mod zero_one;
use std::fmt;

/// Why an analysis could not give an answer. Each names what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// The input is not usable as given (message says which argument).
    Input(String),
    /// Not enough points for what was asked.
    TooShort {
        needed: usize,
        got: usize,
        what: String,
    },
    /// The data cannot determine the answer (constant series, rank-deficient fit...).
    Degenerate(String),
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::Input(m) => write!(f, "{m}"),
            AnalysisError::TooShort { needed, got, what } => {
                write!(
                    f,
                    "{what} needs at least {needed} points, the series has {got}"
                )
            }
            AnalysisError::Degenerate(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for AnalysisError {}

impl From<AnalysisError> for String {
    fn from(e: AnalysisError) -> String {
        e.to_string()
    }
}

/// Relative variation at or below which a series is constant: differences at this fraction of
/// its values are round-off digits, not motion (a period-1 orbit's section, 5.5 Hz, varies by
/// 7e-12 of the motion).
pub const CONSTANT_TO: f64 = 1e-9;

/// Whether every value of `x` lies within [`CONSTANT_TO`] of the mean, relative to the mean:
/// the methods that would read its digits as noise refuse such a series.
pub fn is_constant(x: &[f64]) -> bool {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter()
        .all(|v| (v - mean).abs() <= CONSTANT_TO * mean.abs().max(f64::MIN_POSITIVE))
}

/// Least-squares slope of ys against xs and its standard error (Kantz's scaling region,
/// the chart's orders and drifts).
pub fn slope(xs: &[f64], ys: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let b = sxy / sxx;
    let ssr: f64 = xs
        .iter()
        .zip(ys)
        .map(|(x, y)| (y - my - b * (x - mx)).powi(2))
        .sum();
    let se = if n > 2.0 {
        (ssr / (n - 2.0) / sxx).sqrt()
    } else {
        0.0
    };
    (b, se)
}

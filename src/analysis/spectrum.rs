//! Amplitude spectrum (rustfft) with a Hann window by default, frequency axis in Hz, and a
//! peak list that names each peak against the forcing frequency: fundamental, harmonic k,
//! sub-harmonic p/q (q ≤ 4), or incommensurate (not a rational multiple: quasi-periodicity).
//! Denominators stop at 4 (period doubling to period 4, and thirds) because the fractions
//! with q ≤ 8 lie so densely (Farey spacing ≈ f0/23) that at 1.5 bins of tolerance almost any
//! frequency would match one of them.
//!
//! Amplitudes are single-sided and window-corrected (2|X_k| / Σw), so a sine of amplitude A on
//! a bin reads A. Between bins the Hann window loses up to 15 % (1.42 dB, its scalloping
//! loss); peak frequencies are refined by a parabola through the log-amplitudes of the three
//! bins around the maximum (error a few % of a bin for Hann).

use crate::analysis::AnalysisError;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Window {
    Hann,
    Rectangular,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PeakKind {
    Fundamental,
    Harmonic { k: u32 },
    Subharmonic { p: u32, q: u32 },
    Incommensurate,
    Unclassified,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Peak {
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub kind: PeakKind,
}

#[derive(Clone, Debug, Serialize)]
pub struct Spectrum {
    pub frequency_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// Bin width, Hz.
    pub resolution_hz: f64,
    pub peaks: Vec<Peak>,
}

/// Spectrum of `x` sampled every `dt` s (mean removed). `forcing_hz` names the peaks;
/// peaks below `min_relative` of the largest are not listed.
pub fn spectrum(
    x: &[f64],
    dt: f64,
    window: Window,
    forcing_hz: Option<f64>,
    min_relative: f64,
) -> Result<Spectrum, AnalysisError> {
    if x.len() < 8 {
        return Err(AnalysisError::TooShort {
            needed: 8,
            got: x.len(),
            what: "a spectrum".into(),
        });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(AnalysisError::Input(format!(
            "--dt must be a finite number > 0, got {dt}"
        )));
    }
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let w: Vec<f64> = match window {
        Window::Hann => (0..n)
            .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n as f64).cos())
            .collect(),
        Window::Rectangular => vec![1.0; n],
    };
    let wsum: f64 = w.iter().sum();
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .zip(&w)
        .map(|(v, wk)| Complex::new((v - mean) * wk, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    let df = 1.0 / (n as f64 * dt);
    let amplitude: Vec<f64> = (0..=half)
        .map(|k| {
            if k == 0 {
                buf[0].norm() / wsum
            } else {
                2.0 * buf[k].norm() / wsum
            }
        })
        .collect();
    let frequency_hz: Vec<f64> = (0..=half).map(|k| k as f64 * df).collect();
    let top = amplitude.iter().skip(1).cloned().fold(0.0, f64::max);
    let mut peaks = Vec::new();
    for k in 1..half {
        let a = amplitude[k];
        if a > amplitude[k - 1] && a >= amplitude[k + 1] && a >= min_relative * top && a > 0.0 {
            let (l, c, r) = (
                amplitude[k - 1].max(1e-300).ln(),
                a.ln(),
                amplitude[k + 1].max(1e-300).ln(),
            );
            let denom = l - 2.0 * c + r;
            let shift = if denom != 0.0 {
                (0.5 * (l - r) / denom).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            let f = (k as f64 + shift) * df;
            // A record of fewer than MIN_PERIODS_FOR_PEAK_KINDS forcing periods cannot tell a
            // harmonic from its neighbours (resolution coarser than f/8): its peaks stay
            // unnamed rather than named wrongly (issue 17, item 4).
            let kind = match forcing_hz {
                Some(f0) if f0 / df >= MIN_PERIODS_FOR_PEAK_KINDS => classify(f, f0, 1.5 * df),
                _ => PeakKind::Unclassified,
            };
            peaks.push(Peak {
                frequency_hz: f,
                amplitude: a,
                kind,
            });
        }
    }
    peaks.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    Ok(Spectrum {
        frequency_hz,
        amplitude,
        resolution_hz: df,
        peaks,
    })
}

/// Forcing periods a record needs before its peaks are named (fundamental, harmonic,
/// sub-harmonic, incommensurate): the window a period-k verdict needs, from the same study
/// of known systems (`analysis::regime`, `tests/regime.rs` `smallest_windows`).
pub const MIN_PERIODS_FOR_PEAK_KINDS: f64 = 8.0;

/// Largest denominator q of a sub-harmonic p/q (module doc).
pub const MAX_DENOMINATOR: u32 = 4;

/// Name a peak at f against forcing f0, within `tol_hz` (1.5 bins).
pub fn classify(f: f64, f0: f64, tol_hz: f64) -> PeakKind {
    for q in 1..=MAX_DENOMINATOR {
        let p = (f * q as f64 / f0).round();
        if p >= 1.0 && (f - p * f0 / q as f64).abs() <= tol_hz {
            let p = p as u32;
            // Lowest terms.
            let g = gcd(p, q);
            let (p, q) = (p / g, q / g);
            return match (p, q) {
                (1, 1) => PeakKind::Fundamental,
                (k, 1) => PeakKind::Harmonic { k },
                (p, q) => PeakKind::Subharmonic { p, q },
            };
        }
    }
    PeakKind::Incommensurate
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

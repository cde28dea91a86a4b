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

#[cfg(test)]
mod tests {
    //! The spectrum's conventions as exact numbers: the frequency axis, a sine on a bin read
    //! at its amplitude by both windows (the one-sided factor 2 everywhere but at 0 Hz), a
    //! sine between bins refined to within a few per cent of a bin, the peak list's order,
    //! threshold and naming rule (at its bound of 8 periods), the names of [`classify`] at
    //! their tolerance, and the refusals at their bounds. Catches a wrong factor, a lost
    //! window correction, a refinement pushed the wrong way, a peak test moved by one, and a
    //! tolerance or threshold compared the wrong way.
    use super::*;
    use std::f64::consts::PI;

    /// a · sin(2π f k δt) + offset, n samples.
    fn sine(n: usize, dt: f64, f: f64, a: f64, offset: f64) -> Vec<f64> {
        (0..n)
            .map(|k| offset + a * (2.0 * PI * f * k as f64 * dt).sin())
            .collect()
    }

    #[test]
    fn a_sine_on_a_bin_reads_its_amplitude() {
        // n = 256, δt = 1/128 s: bins of 0.5 Hz; 10 Hz is bin 20.
        let (n, dt) = (256, 1.0 / 128.0);
        for window in [Window::Hann, Window::Rectangular] {
            let s = spectrum(&sine(n, dt, 10.0, 0.7, 3.0), dt, window, None, 0.0).unwrap();
            assert_eq!(s.resolution_hz, 0.5);
            assert_eq!(s.frequency_hz.len(), n / 2 + 1);
            assert_eq!(s.frequency_hz[20], 10.0);
            assert!(
                (s.amplitude[20] - 0.7).abs() < 1e-12,
                "{:?}: {}",
                window,
                s.amplitude[20]
            );
            // The mean is removed: nothing at 0 Hz.
            assert!(s.amplitude[0] < 1e-12, "{}", s.amplitude[0]);
            // On a bin the refinement stays on it: by symmetry with Hann; with the
            // rectangular window the neighbours are round-off (1e-17), whose logarithms move
            // the parabola's vertex by up to about 1e-3 bin.
            let p = &s.peaks[0];
            assert!(
                (p.frequency_hz - 10.0).abs() < 1e-3 * 0.5 && (p.amplitude - 0.7).abs() < 1e-12,
                "{window:?}: {} Hz, {}",
                p.frequency_hz,
                p.amplitude
            );
            assert!(matches!(p.kind, PeakKind::Unclassified));
        }
        // A constant's 0-Hz bin is its mean less the mean: 0; a ramp's is not read twice.
        let ramp: Vec<f64> = (0..64).map(|k| k as f64).collect();
        let s = spectrum(&ramp, 1.0, Window::Rectangular, None, 0.0).unwrap();
        assert!(s.amplitude[0].abs() < 1e-12);
        // The rectangular window's bin 1 of a ramp of 64 is |Σ (k − 31.5) e^{−2πik/64}| · 2/64
        // = (64 / (2 sin(π/64))) · 2/64 = 1/sin(π/64).
        let want = 1.0 / (PI / 64.0).sin();
        assert!(
            (s.amplitude[1] - want).abs() < 1e-9 * want,
            "{} vs {want}",
            s.amplitude[1]
        );
    }

    #[test]
    fn a_sine_between_bins_is_refined_towards_it_and_leaks_into_0_hz() {
        // 10.15 Hz lies 0.3 bin above bin 20; the parabola through the log-amplitudes puts
        // the peak within a few per cent of a bin of it (Hann), not on the bin.
        let (n, dt) = (256, 1.0 / 128.0);
        let x = sine(n, dt, 10.15, 1.0, 0.0);
        let s = spectrum(&x, dt, Window::Hann, None, 0.0).unwrap();
        let p = &s.peaks[0];
        assert!(
            (p.frequency_hz - 10.15).abs() < 0.03 * 0.5,
            "{}",
            p.frequency_hz
        );
        // And it is the vertex of the parabola through ln A of bins 19, 20 and 21 (the module
        // doc's rule): a wrong curvature also lands within 3 % of a bin here (2.8 %).
        let [l, c, r] = [19, 20, 21].map(|k| s.amplitude[k].ln());
        let vertex = (20.0 + 0.5 * (l - r) / (l - 2.0 * c + r)) * 0.5;
        assert!(
            (p.frequency_hz - vertex).abs() < 1e-12,
            "{} vs {vertex}",
            p.frequency_hz
        );
        // Below 1 by the scalloping loss, never above.
        assert!(p.amplitude < 1.0 && p.amplitude > 0.85, "{}", p.amplitude);
        // Off a bin the Hann window leaks into 0 Hz even with the mean removed: the bin is
        // |Σ (x − x̄) w| / Σ w, one-sided without the factor 2.
        let mean = x.iter().sum::<f64>() / n as f64;
        let w = |k: usize| 0.5 - 0.5 * (2.0 * PI * k as f64 / n as f64).cos();
        let dc: f64 = x.iter().enumerate().map(|(k, v)| (v - mean) * w(k)).sum();
        let wsum: f64 = (0..n).map(w).sum();
        let want = dc.abs() / wsum;
        assert!(want > 1e-4, "{want}");
        assert!(
            (s.amplitude[0] - want).abs() < 1e-9 * want,
            "{} vs {want}",
            s.amplitude[0]
        );
    }

    #[test]
    fn peaks_largest_first_above_the_threshold_and_named_from_eight_periods() {
        // Bins of 1 Hz (n = 64, δt = 1/64 s): 8 Hz is 8 periods of the record.
        let (n, dt) = (64, 1.0 / 64.0);
        let x: Vec<f64> = sine(n, dt, 8.0, 1.0, 0.0)
            .iter()
            .zip(sine(n, dt, 16.0, 0.5, 0.0))
            .zip(sine(n, dt, 24.0, 0.2, 0.0))
            .map(|((a, b), c)| a + b + c)
            .collect();
        // (A threshold of 1e-6: the empty bins' round-off has local maxima of its own.)
        let s = spectrum(&x, dt, Window::Hann, Some(8.0), 1e-6).unwrap();
        let freqs: Vec<f64> = s.peaks.iter().map(|p| p.frequency_hz).collect();
        assert_eq!(freqs.len(), 3, "{freqs:?}");
        for (got, want) in freqs.iter().zip([8.0, 16.0, 24.0]) {
            assert!((got - want).abs() < 1e-9, "{freqs:?}");
        }
        assert!(matches!(s.peaks[0].kind, PeakKind::Fundamental));
        assert!(matches!(s.peaks[1].kind, PeakKind::Harmonic { k: 2 }));
        assert!(matches!(s.peaks[2].kind, PeakKind::Harmonic { k: 3 }));
        // The threshold keeps the peaks above its fraction of the largest (0.5 is the 16-Hz
        // line to round-off, so the bound itself is not tested here), on the signal doubled
        // so that the fraction is of a largest amplitude other than 1.
        let x2: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        let s = spectrum(&x2, dt, Window::Hann, Some(8.0), 0.49).unwrap();
        assert_eq!(s.peaks.len(), 2);
        let s = spectrum(&x2, dt, Window::Hann, Some(8.0), 0.51).unwrap();
        assert_eq!(s.peaks.len(), 1);
        // Fewer than 8 forcing periods in the record: unnamed.
        let s = spectrum(&x, dt, Window::Hann, Some(7.9), 1e-6).unwrap();
        assert!(s
            .peaks
            .iter()
            .all(|p| matches!(p.kind, PeakKind::Unclassified)));
    }

    #[test]
    fn names_at_their_tolerance() {
        let kind = |f: f64| classify(f, 8.0, 0.5);
        assert!(matches!(kind(8.0), PeakKind::Fundamental));
        // Exactly at the tolerance still counts.
        assert!(matches!(kind(8.5), PeakKind::Fundamental));
        assert!(matches!(kind(24.0), PeakKind::Harmonic { k: 3 }));
        assert!(matches!(kind(4.0), PeakKind::Subharmonic { p: 1, q: 2 }));
        assert!(matches!(kind(2.0), PeakKind::Subharmonic { p: 1, q: 4 }));
        assert!(matches!(kind(6.0), PeakKind::Subharmonic { p: 3, q: 4 }));
        assert!(matches!(
            kind(8.0 * 5.0 / 3.0),
            PeakKind::Subharmonic { p: 5, q: 3 }
        ));
        // 2/4 and 6/4 in lowest terms.
        assert!(matches!(
            classify(4.0, 8.0, 0.01),
            PeakKind::Subharmonic { p: 1, q: 2 }
        ));
        assert!(matches!(
            classify(12.0, 8.0, 0.01),
            PeakKind::Subharmonic { p: 3, q: 2 }
        ));
        // Beyond every fraction's tolerance, and below f0/4 (p = 0 is not a fraction).
        assert!(matches!(
            classify(8.0 * 1.37, 8.0, 0.05),
            PeakKind::Incommensurate
        ));
        assert!(matches!(classify(0.4, 8.0, 0.5), PeakKind::Incommensurate));
        assert!(matches!(classify(1.0, 8.0, 0.01), PeakKind::Incommensurate));
    }

    #[test]
    fn refusals_at_their_bounds() {
        let x = sine(8, 0.1, 1.0, 1.0, 0.0);
        assert!(spectrum(&x, 0.1, Window::Hann, None, 0.0).is_ok());
        assert!(matches!(
            spectrum(&x[..7], 0.1, Window::Hann, None, 0.0),
            Err(AnalysisError::TooShort {
                needed: 8,
                got: 7,
                ..
            })
        ));
        for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(
                spectrum(&x, dt, Window::Hann, None, 0.0).is_err(),
                "dt = {dt}"
            );
        }
    }
}

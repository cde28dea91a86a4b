//! Windowed amplitudes (issue 36, item 4): how strong a segment of a signal is at a given
//! frequency, and where its largest peaks sit inside a band, read on a fine frequency grid
//! rather than on the FFT's bins, so that a 5- or 10-s window of a long run can be compared
//! with the next one. `study::windows` cuts a record into windows and reads these.
//!
//! The amplitude is the one-sided amplitude of the Hann-windowed segment,
//! 4 |Σₖ hₖ xₖ e^{−iωkδt}| / n with the symmetric window hₖ = ½ − ½ cos(2πk/(n − 1)): a cosine
//! of amplitude A at f reads A (n − 1)/n at f (Σ hₖ = (n − 1)/2; 2.5e-4 low for a 10-s window
//! of 4000 samples), and a constant reads 0 away from f = 0 once the mean is removed (the
//! caller's job: [`demeaned`]).
//!
//! Failure modes: a window of n samples resolves about 2/(n δt) Hz (the Hann main lobe), so two
//! peaks closer than that read as one, and a peak's frequency is only as fine as the grid
//! step; the band's edges are never a peak (a peak is a local maximum of the grid), so a band
//! whose strongest line sits on its edge reports the next one inside.

/// The one-sided amplitude of the Hann-windowed `segment` (sampled every `dt_s`) at
/// `frequency_hz`. 0 for fewer than two samples.
pub fn hann_amplitude(segment: &[f64], frequency_hz: f64, dt_s: f64) -> f64 {
    let n = segment.len();
    if n < 2 {
        return 0.0;
    }
    let w = 2.0 * std::f64::consts::PI * frequency_hz * dt_s;
    let (mut c, mut s) = (0.0, 0.0);
    for (k, &x) in segment.iter().enumerate() {
        let h = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
        c += x * h * (w * k as f64).cos();
        s += x * h * (w * k as f64).sin();
    }
    4.0 * c.hypot(s) / n as f64
}

/// `x` less its mean.
pub fn demeaned(x: &[f64]) -> Vec<f64> {
    let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter().map(|v| v - m).collect()
}

/// The grid lo, lo + step, … up to hi (hi itself when (hi − lo)/step is a whole number up to
/// rounding), Hz.
pub fn grid(lo_hz: f64, hi_hz: f64, step_hz: f64) -> Vec<f64> {
    let n = ((hi_hz - lo_hz) / step_hz + 1e-9).floor().max(0.0) as usize + 1;
    (0..n).map(|i| lo_hz + step_hz * i as f64).collect()
}

/// The largest amplitude of `segment` on the [`grid`] of the band [lo, hi].
pub fn band_amplitude(segment: &[f64], lo_hz: f64, hi_hz: f64, step_hz: f64, dt_s: f64) -> f64 {
    grid(lo_hz, hi_hz, step_hz)
        .into_iter()
        .map(|f| hann_amplitude(segment, f, dt_s))
        .fold(0.0, f64::max)
}

/// A local maximum of the amplitude on the grid.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BandPeak {
    pub frequency_hz: f64,
    /// One-sided amplitude, the signal's unit.
    pub amplitude: f64,
}

/// The `count` largest local maxima of the amplitude of `segment` on the [`grid`] of the band
/// [lo, hi], largest first (fewer if the band has fewer). A plateau's points all count as
/// maxima (≥ both neighbours), as a flat top has no single one.
pub fn largest_peaks(
    segment: &[f64],
    lo_hz: f64,
    hi_hz: f64,
    step_hz: f64,
    dt_s: f64,
    count: usize,
) -> Vec<BandPeak> {
    let g = grid(lo_hz, hi_hz, step_hz);
    let a: Vec<f64> = g
        .iter()
        .map(|&f| hann_amplitude(segment, f, dt_s))
        .collect();
    let mut local: Vec<BandPeak> = (1..a.len().saturating_sub(1))
        .filter(|&i| a[i] >= a[i - 1] && a[i] >= a[i + 1])
        .map(|i| BandPeak {
            frequency_hz: g[i],
            amplitude: a[i],
        })
        .collect();
    // Largest amplitude first; at equal amplitude the higher frequency first.
    local.sort_by(|p, q| {
        q.amplitude
            .total_cmp(&p.amplitude)
            .then(q.frequency_hz.total_cmp(&p.frequency_hz))
    });
    local.truncate(count);
    local
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(n: usize, dt: f64, parts: &[(f64, f64)]) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                parts
                    .iter()
                    .map(|(a, f)| a * (2.0 * std::f64::consts::PI * f * t).cos())
                    .sum()
            })
            .collect()
    }

    #[test]
    fn a_cosine_reads_its_amplitude_at_its_frequency() {
        // 10 s at 400 samples a second: 4 mm at 4.5 Hz, a whole number of cycles.
        let x = tone(4000, 2.5e-3, &[(4e-3, 4.5)]);
        let a = hann_amplitude(&x, 4.5, 2.5e-3);
        let expected = 4e-3 * 3999.0 / 4000.0;
        // What is left is the image at −f, 90 bins away, through the window's sidelobes.
        assert!(
            (a - expected).abs() < 1e-6 * expected,
            "{a} against {expected}"
        );
        // Two main-lobe widths away it is gone.
        assert!(hann_amplitude(&x, 4.9, 2.5e-3) < 1e-3 * 4e-3);
    }

    #[test]
    fn two_lines_are_the_two_largest_peaks_in_order() {
        let x = tone(4000, 2.5e-3, &[(2e-3, 4.5), (5e-3, 6.2)]);
        let p = largest_peaks(&demeaned(&x), 3.0, 8.0, 0.02, 2.5e-3, 2);
        assert_eq!(p.len(), 2);
        assert!((p[0].frequency_hz - 6.2).abs() < 0.011, "{p:?}");
        assert!((p[1].frequency_hz - 4.5).abs() < 0.011, "{p:?}");
        assert!((p[0].amplitude - 5e-3).abs() < 1e-4, "{p:?}");
        // The band's edge is not a peak: cut at 6.2 Hz, the strongest line is not reported.
        let cut = largest_peaks(&x, 3.0, 6.2, 0.02, 2.5e-3, 1);
        assert!((cut[0].frequency_hz - 4.5).abs() < 0.011, "{cut:?}");
    }

    #[test]
    fn the_grid_keeps_its_end_against_rounding() {
        // 0.3·10.5 to 0.7·10.5 by 0.02: (4.2 / 0.02) is 209.999… in floating point.
        let g = grid(0.3 * 10.5, 0.7 * 10.5, 0.02);
        assert_eq!(g.len(), 211);
        assert_eq!(grid(1.0, 1.0, 0.02).len(), 1);
    }
}

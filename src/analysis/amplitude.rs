//! Steady-state response amplitude of a signal at a known frequency (issue 3, item 8): half
//! peak-to-peak, and the first harmonic from a least-squares fit of a + b cos ωt + c sin ωt.

use crate::analysis::AnalysisError;
use serde::Serialize;

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Amplitude {
    /// (max − min)/2 over the samples.
    pub half_peak_to_peak: f64,
    /// √(b² + c²) of the fit.
    pub first_harmonic: f64,
    /// Phase φ with x ≈ a + A cos(ωt + φ), rad.
    pub phase_rad: f64,
    /// Mean a of the fit.
    pub mean: f64,
    /// RMS of the fit residual (what the first harmonic does not explain).
    pub residual_rms: f64,
}

/// Fit at angular frequency `omega` (rad/s) to samples `x` at times `t` (s).
pub fn amplitude(t: &[f64], x: &[f64], omega: f64) -> Result<Amplitude, AnalysisError> {
    if t.len() != x.len() {
        return Err(AnalysisError::Input(format!(
            "{} times but {} values",
            t.len(),
            x.len()
        )));
    }
    if x.len() < 3 {
        return Err(AnalysisError::TooShort {
            needed: 3,
            got: x.len(),
            what: "a first-harmonic fit".into(),
        });
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(AnalysisError::Input(format!(
            "frequency must be finite and > 0, got ω = {omega}"
        )));
    }
    let mut sums = FitSums::default();
    for (&ti, &xi) in t.iter().zip(x) {
        sums.add(omega * ti, xi);
    }
    let (a, b, c) = sums.solve()?;
    let mut ss = 0.0;
    for (&ti, &xi) in t.iter().zip(x) {
        let (s, co) = (omega * ti).sin_cos();
        let r = xi - (a + b * co + c * s);
        ss += r * r;
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    Ok(Amplitude {
        half_peak_to_peak: 0.5 * (hi - lo),
        first_harmonic: (b * b + c * c).sqrt(),
        // b cos + c sin = A cos(ωt + φ) with A cos φ = b, −A sin φ = c.
        phase_rad: (-c).atan2(b),
        mean: a,
        residual_rms: (ss / x.len() as f64).sqrt(),
    })
}

/// The sums of the normal equations of the fit x ≈ a + b cos ωt + c sin ωt: what a run's
/// compact record keeps per forcing period (`analysis::record`), so that the fit over any
/// run of whole periods is the sum of theirs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct FitSums {
    pub n: f64,
    pub c: f64,
    pub s: f64,
    pub cc: f64,
    pub cs: f64,
    pub ss: f64,
    pub x: f64,
    pub xc: f64,
    pub xs: f64,
}

impl FitSums {
    /// Add the sample x at phase ωt (rad).
    pub fn add(&mut self, phase_rad: f64, x: f64) {
        let (s, c) = phase_rad.sin_cos();
        self.n += 1.0;
        self.c += c;
        self.s += s;
        self.cc += c * c;
        self.cs += c * s;
        self.ss += s * s;
        self.x += x;
        self.xc += x * c;
        self.xs += x * s;
    }

    pub fn merge(&mut self, o: &FitSums) {
        self.n += o.n;
        self.c += o.c;
        self.s += o.s;
        self.cc += o.cc;
        self.cs += o.cs;
        self.ss += o.ss;
        self.x += o.x;
        self.xc += o.xc;
        self.xs += o.xs;
    }

    /// (a, b, c) of the fit, solved with faer's LU (3×3).
    pub fn solve(&self) -> Result<(f64, f64, f64), AnalysisError> {
        if self.n < 3.0 {
            return Err(AnalysisError::TooShort {
                needed: 3,
                got: self.n as usize,
                what: "a first-harmonic fit".into(),
            });
        }
        let ata = [
            [self.n, self.c, self.s],
            [self.c, self.cc, self.cs],
            [self.s, self.cs, self.ss],
        ];
        let atb = [self.x, self.xc, self.xs];
        let m = faer::Mat::<f64>::from_fn(3, 3, |i, j| ata[i][j]);
        let rhs = faer::Mat::<f64>::from_fn(3, 1, |i, _| atb[i]);
        let sol = faer::linalg::solvers::Solve::solve(&m.partial_piv_lu(), &rhs);
        let (a, b, c) = (sol[(0, 0)], sol[(1, 0)], sol[(2, 0)]);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            return Err(AnalysisError::Degenerate(
                "the samples do not determine a sine at this frequency".into(),
            ));
        }
        Ok((a, b, c))
    }

    /// First-harmonic amplitude √(b² + c²) and phase φ (x ≈ a + A cos(ωt + φ)).
    pub fn first_harmonic(&self) -> Result<(f64, f64), AnalysisError> {
        let (_, b, c) = self.solve()?;
        // b cos + c sin = A cos(ωt + φ) with A cos φ = b, −A sin φ = c.
        Ok(((b * b + c * c).sqrt(), (-c).atan2(b)))
    }
}

#[cfg(test)]
mod tests {
    //! The first-harmonic fit recovers a known a + A cos(ωt + φ) exactly (to round-off), with
    //! an orthogonal second harmonic left as its residual, the same from sums merged in two
    //! parts, and it refuses what cannot determine a sine at its bounds. Catches a wrong
    //! normal-equation term, a merge that drops or negates a sum, a phase of the wrong sign
    //! or quadrant, and a residual or half-range of the wrong scale.
    use super::*;
    use std::f64::consts::PI;

    const OMEGA: f64 = 2.0 * PI * 5.0;

    /// 2 + 3 cos(ωt + φ) + 0.5 cos(2ωt), 64 samples a period over 4 periods.
    fn signal(phase: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..256).map(|k| k as f64 / (64.0 * 5.0)).collect();
        let x = t
            .iter()
            .map(|&t| 2.0 + 3.0 * (OMEGA * t + phase).cos() + 0.5 * (2.0 * OMEGA * t).cos())
            .collect();
        (t, x)
    }

    #[test]
    fn a_known_first_harmonic() {
        let (t, x) = signal(-2.2);
        let a = amplitude(&t, &x, OMEGA).unwrap();
        assert!((a.mean - 2.0).abs() < 1e-12, "{}", a.mean);
        assert!(
            (a.first_harmonic - 3.0).abs() < 1e-12,
            "{}",
            a.first_harmonic
        );
        assert!((a.phase_rad + 2.2).abs() < 1e-12, "{}", a.phase_rad);
        // The second harmonic, orthogonal over whole periods, is what is left: rms 0.5/√2.
        assert!(
            (a.residual_rms - 0.5 / 2f64.sqrt()).abs() < 1e-12,
            "{}",
            a.residual_rms
        );
        // The samples' half range, at φ = 0: the extremes of 3 cos θ + 0.5 cos 2θ are 3.5 at
        // θ = 0 and −2.5 at θ = π, both sampled.
        let (t0, x0) = signal(0.0);
        let h = amplitude(&t0, &x0, OMEGA).unwrap().half_peak_to_peak;
        assert!((h - 3.0).abs() < 1e-12, "{h}");
        // The sums' own fit gives the same amplitude and phase.
        let mut s = FitSums::default();
        for (&t, &x) in t.iter().zip(&x) {
            s.add(OMEGA * t, x);
        }
        let (amp, phase) = s.first_harmonic().unwrap();
        assert!((amp - 3.0).abs() < 1e-12 && (phase + 2.2).abs() < 1e-12);
    }

    #[test]
    fn sums_merged_in_parts_fit_as_the_whole() {
        let (t, x) = signal(-2.2);
        let (mut first, mut second, mut whole) =
            (FitSums::default(), FitSums::default(), FitSums::default());
        for (k, (&t, &x)) in t.iter().zip(&x).enumerate() {
            let part: &mut FitSums = if k < 100 { &mut first } else { &mut second };
            part.add(OMEGA * t, x);
            whole.add(OMEGA * t, x);
        }
        first.merge(&second);
        for (m, w) in [
            (first.n, whole.n),
            (first.c, whole.c),
            (first.s, whole.s),
            (first.cc, whole.cc),
            (first.cs, whole.cs),
            (first.ss, whole.ss),
            (first.x, whole.x),
            (first.xc, whole.xc),
            (first.xs, whole.xs),
        ] {
            assert!((m - w).abs() < 1e-10 * (1.0 + w.abs()), "{m} vs {w}");
        }
        let (a, b, c) = first.solve().unwrap();
        assert!((a - 2.0).abs() < 1e-12);
        assert!((b - 3.0 * (-2.2f64).cos()).abs() < 1e-12);
        assert!((c + 3.0 * (-2.2f64).sin()).abs() < 1e-12);
    }

    #[test]
    fn refusals_at_their_bounds() {
        let t = [0.0, 0.01, 0.02];
        let x = [1.0, 2.0, 0.5];
        assert!(amplitude(&t, &x, OMEGA).is_ok());
        assert!(matches!(
            amplitude(&t[..2], &x[..2], OMEGA),
            Err(AnalysisError::TooShort {
                needed: 3,
                got: 2,
                ..
            })
        ));
        assert!(amplitude(&t, &x[..2], OMEGA)
            .unwrap_err()
            .to_string()
            .contains("3 times but 2 values"));
        for omega in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(amplitude(&t, &x, omega).is_err(), "ω = {omega}");
        }
        // Every sample at one time: the three columns are dependent.
        assert!(matches!(
            amplitude(&[0.1; 5], &[1.0, 2.0, 3.0, 4.0, 5.0], OMEGA),
            Err(AnalysisError::Degenerate(_))
        ));
        let mut two = FitSums::default();
        two.add(0.0, 1.0);
        two.add(1.0, 2.0);
        assert!(matches!(
            two.solve(),
            Err(AnalysisError::TooShort {
                needed: 3,
                got: 2,
                ..
            })
        ));
    }
}

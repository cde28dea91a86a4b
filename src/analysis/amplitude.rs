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

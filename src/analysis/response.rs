//! The steady response of one driven run (issue 6, item 3), from its time series: amplitude,
//! grain dissipation and loss factor, impacts per period, and the nonlinear analysis of the
//! grains' centre of mass z_com with a regime label ([`crate::analysis::regime`]).
//!
//! Steady state: the analysis window starts at `transient_s` (the primary system without
//! grains decays as e^{−Ct/2M}, 0.62 s for the paper; the grains damp it faster). The bound is
//! checked, not assumed: the first-harmonic X of the window's two halves must agree within
//! [`STEADY_TOLERANCE`], otherwise `steady` is false and the row says so.
//!
//! The nonlinear analysis runs on z_com resampled to [`SAMPLES_PER_PERIOD`] points per forcing
//! period (every k-th output sample), so that delays and the Kantz horizon are counted in the
//! same units at every frequency: τ is the first minimum of the mutual information (16 boxes),
//! m the FNN dimension (issue 3's rule, Theiler window τ), Kantz at m and m + 1 over three
//! periods with a Theiler window of one period, ε over TISEAN's 0.1–1 % of the range, or, where
//! no neighbours are that close, 0.5–5 % (the bed's noisy, high-dimensional attractor in a few
//! thousand points: without it every such row read "too short").

use crate::analysis::amplitude::amplitude;
use crate::analysis::fnn::{false_nearest, FnnParams};
use crate::analysis::lyapunov::{fit, kantz_curves, KantzParams, Verdict};
use crate::analysis::mutual::mutual;
use crate::analysis::poincare::{section, SectionVerdict};
use crate::analysis::regime::{classify, Regime};
use crate::analysis::spectrum::{spectrum, Peak, Window};
use crate::analysis::AnalysisError;
use serde::Serialize;

/// First-harmonic X of the window's halves agree within this (relative): steady.
pub const STEADY_TOLERANCE: f64 = 0.05;
/// Resampling of z_com for MI, FNN and Kantz.
pub const SAMPLES_PER_PERIOD: f64 = 40.0;
/// Poincaré periodicity tolerance, fraction of the trajectory's range (`analyze poincare --tol`).
pub const SECTION_TOLERANCE: f64 = 0.02;
/// Phases at which the Poincaré section is tried (see `analyse`).
pub const SECTION_PHASES: usize = 8;
/// Spectral peaks below this fraction of the largest are not reported.
pub const PEAK_FLOOR: f64 = 0.02;

/// The columns of a run's series.csv that the analysis reads (SI units, as written).
#[derive(Clone, Debug, Default)]
pub struct RunSeries {
    pub t: Vec<f64>,
    pub z: Vec<f64>,
    pub z_com: Vec<f64>,
    pub v_com: Vec<f64>,
    pub floor_contacts: Vec<f64>,
    pub ceiling_contacts: Vec<f64>,
    /// Energy dissipated by the grains since t = 0 (normal + friction), J.
    pub grain_dissipated_j: Vec<f64>,
    /// z-force of the grains on the box, N.
    pub f_part: Vec<f64>,
}

/// What is known about the system beyond the series.
#[derive(Clone, Copy, Debug)]
pub struct Setting {
    pub frequency_hz: f64,
    pub transient_s: f64,
    /// Primary stiffness K, N/m (for the loss factor).
    pub stiffness_n_m: f64,
}

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Response {
    pub frequency_hz: f64,
    /// Analysis window [from, to], s.
    pub window_s: (f64, f64),
    pub periods_analysed: f64,
    /// Box amplitude, half peak-to-peak over the window, m.
    pub x_half_pp_m: f64,
    /// Box amplitude, first harmonic, m; and its phase against cos ωt, rad.
    pub x_first_harmonic_m: f64,
    pub x_phase_rad: f64,
    /// |X₁(second half) − X₁(first half)| / X₁.
    pub steady_change: f64,
    pub steady: bool,
    /// Energy the grains dissipate per forcing cycle, J.
    pub grain_energy_per_cycle_j: f64,
    /// Grain dissipation, W.
    pub grain_power_w: f64,
    /// Effective mass of the grains, M_g = F̂ / (ω² Ẑ) from the first harmonics of their
    /// force on the box and of the box motion (a mass m bolted to the box gives M_g = m):
    /// the real part acts as mass, kg; c_g = −ω Im M_g is the equivalent viscous damping,
    /// N s/m (> 0 when the grains take energy out).
    pub grain_mass_re_kg: f64,
    pub grain_mass_im_kg: f64,
    /// η = W_cycle / (2π · ½ K X₁²): the loss factor of an equivalent viscous damper.
    pub loss_factor: f64,
    pub floor_impacts_per_period: f64,
    pub ceiling_impacts_per_period: f64,
    /// Largest spectral peaks of z_com (at most 8).
    pub peaks: Vec<Peak>,
    pub section: SectionVerdict,
    pub section_points: usize,
    /// Phase of the section in forcing periods (t = (n + phase)/f).
    #[serde(default)]
    pub section_phase: f64,
    pub mi_delay_periods: Option<f64>,
    pub fnn_dimension: Option<usize>,
    pub mle_verdict: Verdict,
    /// λ, 1/s (natural log), with a positive-exponent verdict.
    pub mle_per_s: Option<f64>,
    pub mle_uncertainty_per_s: Option<f64>,
    pub regime: Regime,
    pub evidence: String,
    /// The model that made this row: "dem" or "lumped" (`--model auto`, `study::auto`).
    /// Left out of the file when it is "dem", and the reason when empty: an analysis.json
    /// written before these fields existed reads back with the same checksum.
    #[serde(default = "dem", skip_serializing_if = "is_dem")]
    pub model: String,
    /// Why `--model auto` chose it (empty without auto).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub model_reason: String,
}

fn dem() -> String {
    "dem".into()
}

fn is_dem(m: &str) -> bool {
    m == "dem"
}

/// The response of the lumped model (the bed at rest on the floor, moving with the box as
/// one mass): X and its phase from eq. 4 with M + N m, the grains' effective mass N m, no
/// dissipation, no impacts; period-1 by construction. `reason` says why it applies.
pub fn lumped(
    frequency_hz: f64,
    x_m: f64,
    phase_rad: f64,
    grain_mass_kg: f64,
    reason: &str,
) -> Response {
    Response {
        frequency_hz,
        window_s: (0.0, 0.0),
        periods_analysed: 0.0,
        x_half_pp_m: x_m,
        x_first_harmonic_m: x_m,
        x_phase_rad: phase_rad,
        steady_change: 0.0,
        steady: true,
        grain_energy_per_cycle_j: 0.0,
        grain_power_w: 0.0,
        grain_mass_re_kg: grain_mass_kg,
        grain_mass_im_kg: 0.0,
        loss_factor: 0.0,
        floor_impacts_per_period: 0.0,
        ceiling_impacts_per_period: 0.0,
        peaks: vec![],
        section: SectionVerdict::Undecided {
            reason: "lumped model: no section".into(),
        },
        section_points: 0,
        section_phase: 0.0,
        mi_delay_periods: None,
        fnn_dimension: None,
        mle_verdict: Verdict::NoPositiveExponent,
        mle_per_s: None,
        mle_uncertainty_per_s: None,
        regime: Regime::Periodic { period: 1 },
        evidence: "lumped: bed at rest on the floor".into(),
        model: "lumped".into(),
        model_reason: reason.into(),
    }
}

/// The response of one run from its series.
pub fn analyse(s: &RunSeries, set: &Setting) -> Result<Response, AnalysisError> {
    let f = set.frequency_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(AnalysisError::Input(format!(
            "the frequency must be > 0, got {f}"
        )));
    }
    let n = s.t.len();
    let lengths = [
        s.z.len(),
        s.z_com.len(),
        s.v_com.len(),
        s.floor_contacts.len(),
        s.ceiling_contacts.len(),
        s.grain_dissipated_j.len(),
        s.f_part.len(),
    ];
    if lengths.iter().any(|&l| l != n) {
        return Err(AnalysisError::Input(format!(
            "the run's columns differ in length: {n} times, others {lengths:?}"
        )));
    }
    let from =
        s.t.iter()
            .position(|&t| t >= set.transient_s)
            .ok_or_else(|| {
                AnalysisError::Input(format!(
                    "the run ends at t = {:.4} s, before the transient {} s is over",
                    s.t.last().copied().unwrap_or(0.0),
                    set.transient_s
                ))
            })?;
    let w = |v: &[f64]| v[from..].to_vec();
    let (t, z, zc, vc) = (w(&s.t), w(&s.z), w(&s.z_com), w(&s.v_com));
    let n = t.len();
    if n < 64 {
        return Err(AnalysisError::TooShort {
            needed: 64,
            got: n,
            what: "the steady window of a run".into(),
        });
    }
    let omega = 2.0 * std::f64::consts::PI * f;
    let span = t[n - 1] - t[0];
    let periods = span * f;
    let amp = amplitude(&t, &z, omega)?;
    let half = n / 2;
    let a1 = amplitude(&t[..half], &z[..half], omega)?.first_harmonic;
    let a2 = amplitude(&t[half..], &z[half..], omega)?.first_harmonic;
    let steady_change = (a2 - a1).abs() / amp.first_harmonic.max(f64::MIN_POSITIVE);

    let force = amplitude(&t, &w(&s.f_part), omega)?;
    let ratio = force.first_harmonic / (omega * omega * amp.first_harmonic.max(f64::MIN_POSITIVE));
    let dphi = force.phase_rad - amp.phase_rad;
    let d = &s.grain_dissipated_j;
    let power = (d[d.len() - 1] - d[from]) / span;
    let per_cycle = power / f;
    let strain = 0.5 * set.stiffness_n_m * amp.first_harmonic * amp.first_harmonic;
    let quiet = ((0.25 / (f * ((t[n - 1] - t[0]) / (n - 1) as f64))).round() as usize).max(1);
    let impacts = |c: &[f64]| impacts(&c[from..], quiet) as f64 / periods;

    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let spec = spectrum(&zc, dt, Window::Hann, Some(f), PEAK_FLOOR)?;
    let peaks: Vec<Peak> = spec.peaks.into_iter().take(8).collect();
    // A period-k orbit is period-k at every phase of the section, but near an impact ż jumps
    // and a little timing jitter scatters it: the section is read at SECTION_PHASES phases
    // and a periodic one, if any, is kept (the earliest); otherwise phase 0's verdict.
    let mut sec = section(&t, &zc, Some(&vc), 1.0 / f, 0.0, SECTION_TOLERANCE)?;
    let mut section_phase = 0.0;
    if !matches!(sec.verdict, SectionVerdict::Periodic { .. }) {
        for k in 1..SECTION_PHASES {
            let phase = k as f64 / SECTION_PHASES as f64;
            let other = section(&t, &zc, Some(&vc), 1.0 / f, phase / f, SECTION_TOLERANCE)?;
            if matches!(other.verdict, SectionVerdict::Periodic { .. }) {
                sec = other;
                section_phase = phase;
                break;
            }
        }
    }

    // z_com every k-th sample: SAMPLES_PER_PERIOD per forcing period.
    let k = ((1.0 / (f * dt * SAMPLES_PER_PERIOD)).round() as usize).max(1);
    let y: Vec<f64> = zc.iter().step_by(k).copied().collect();
    let per_period = 1.0 / (f * dt * k as f64);
    let nonlinear = nonlinear(&y, per_period);
    let (tau, dim, kantz) = match &nonlinear {
        Ok(x) => (Some(x.0), x.1, Some(&x.2)),
        Err(_) => (None, None, None),
    };
    let verdict = kantz.map_or(Verdict::TooShort, |k| k.verdict);
    let per_s = 1.0 / (dt * k as f64);
    let covered = n as f64 * dt * f;
    let (mut regime, mut evidence) = classify(&sec.verdict, &peaks, verdict, covered);
    let steady = steady_change <= STEADY_TOLERANCE;
    if !steady {
        // A regime read off a transient is not the steady regime.
        regime = Regime::Undecided;
    }
    if let Err(e) = &nonlinear {
        evidence.push_str(&format!("; embedding not possible: {e}"));
    }
    if !steady {
        evidence.push_str(&format!(
            "; NOT STEADY: X₁ changed by {:.1} % between the window's halves",
            100.0 * steady_change
        ));
    }
    Ok(Response {
        frequency_hz: f,
        window_s: (t[0], t[n - 1]),
        periods_analysed: periods,
        x_half_pp_m: amp.half_peak_to_peak,
        x_first_harmonic_m: amp.first_harmonic,
        x_phase_rad: amp.phase_rad,
        steady_change,
        steady,
        grain_energy_per_cycle_j: per_cycle,
        grain_power_w: power,
        grain_mass_re_kg: ratio * dphi.cos(),
        grain_mass_im_kg: ratio * dphi.sin(),
        loss_factor: per_cycle / (2.0 * std::f64::consts::PI * strain),
        floor_impacts_per_period: impacts(&s.floor_contacts),
        ceiling_impacts_per_period: impacts(&s.ceiling_contacts),
        peaks,
        section_points: sec.z.len(),
        section_phase,
        section: sec.verdict,
        mi_delay_periods: tau.map(|t| t as f64 / per_period),
        fnn_dimension: dim,
        mle_verdict: verdict,
        mle_per_s: kantz.and_then(|k| k.lambda_per_sample).map(|l| l * per_s),
        mle_uncertainty_per_s: kantz
            .and_then(|k| k.uncertainty_per_sample)
            .map(|u| u * per_s),
        regime,
        evidence,
        model: dem(),
        model_reason: String::new(),
    })
}

/// MI delay (samples), FNN dimension, and Kantz's fit on the resampled z_com.
fn nonlinear(
    y: &[f64],
    per_period: f64,
) -> Result<(usize, Option<usize>, crate::analysis::lyapunov::KantzFit), AnalysisError> {
    let period = per_period.round().max(1.0) as usize;
    let mi = mutual(y, 16, (2 * period).min(y.len().saturating_sub(2)))?;
    let tau = mi.first_minimum.unwrap_or((period / 4).max(1));
    let fnn = false_nearest(
        y,
        &FnnParams {
            max_dim: 6,
            delay: tau,
            theiler: tau,
            ..FnnParams::default()
        },
    )?;
    let m = fnn.dimension.unwrap_or(3).max(2);
    let range = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - y.iter().cloned().fold(f64::INFINITY, f64::min);
    // TISEAN's ε (0.1–1 % of the range) first; where no neighbours are that close (the
    // bed's noisy, high-dimensional attractor in a few thousand points), 0.5–5 %.
    let mut result = None;
    for (lo, hi) in [(1000.0, 100.0), (200.0, 20.0)] {
        let curves = kantz_curves(
            y,
            &KantzParams {
                min_dim: m,
                max_dim: m + 1,
                delay: tau,
                steps: 3 * period,
                theiler: period,
                reference_points: Some(4000),
                eps_min: Some(range / lo),
                eps_max: Some(range / hi),
                ..KantzParams::default()
            },
        )?;
        let f = fit(&curves);
        let done = f.verdict != Verdict::TooShort;
        result = Some(f);
        if done {
            break;
        }
    }
    Ok((tau, fnn.dimension, result.expect("the loop runs")))
}

/// Impacts on a wall: bursts of contact (count > 0) that follow at least `quiet` samples with
/// no contact (the sweep uses a quarter forcing period). A dense bed lands once and leaves
/// once; a dilute one (gas-like, paper §4.5) touches with a few grains at a time for a while,
/// which is still one impact of the bed, not one per grain.
pub fn impacts(count: &[f64], quiet: usize) -> usize {
    let mut zeros = quiet;
    let mut found = 0;
    for &c in count {
        if c == 0.0 {
            zeros += 1;
        } else {
            if zeros >= quiet {
                found += 1;
            }
            zeros = 0;
        }
    }
    found
}

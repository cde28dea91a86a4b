//! The steady response of one driven run (issue 6, item 3), from its compact record
//! ([`crate::analysis::record`], issue 16): amplitude, grain dissipation and loss factor,
//! impacts per period, and the nonlinear analysis of the grains' centre of mass z_com with a
//! regime label ([`crate::analysis::regime`]). A full series is first compacted
//! ([`analyse`]), so a run analyses the same from its series and from its record.
//!
//! Steady state: the analysis window starts with the forcing period that begins nearest to
//! `transient_s` ([`window`]; the primary system without grains decays as e^{−Ct/2M}, 0.62 s for
//! the paper; the grains damp it faster) and runs to the last sample. The bound is checked,
//! not assumed: the first-harmonic X of the window's two halves (whole periods each) must
//! agree within [`STEADY_TOLERANCE`], otherwise `steady` is false and the row says so.
//!
//! The spectrum and the nonlinear analysis run on z_com resampled to [`SAMPLES_PER_PERIOD`]
//! points per forcing period (every k-th output sample), so that delays and the Kantz horizon are counted in the
//! same units at every frequency: τ is the first minimum of the mutual information (16 boxes),
//! m the FNN dimension (issue 3's rule, Theiler window τ), Kantz at m and m + 1 over three
//! periods with a Theiler window of one period, ε over TISEAN's 0.1–1 % of the range, or, where
//! no neighbours are that close, 0.5–5 % (the bed's noisy, high-dimensional attractor in a few
//! thousand points: without it every such row read "too short").

use crate::analysis::amplitude::FitSums;
use crate::analysis::fnn::{false_nearest, FnnParams};
use crate::analysis::lyapunov::{fit, kantz_curves, KantzParams, Verdict};
use crate::analysis::mutual::mutual;
use crate::analysis::poincare::{verdict, SectionVerdict};
use crate::analysis::record::{self, Period, Record, Row};
use crate::analysis::regime::{classify, Regime};
use crate::analysis::spectrum::{spectrum, Peak, Window};
use crate::analysis::AnalysisError;
use serde::Serialize;

/// First-harmonic X of the window's halves agree within this (relative): steady.
pub const STEADY_TOLERANCE: f64 = 0.05;
/// Resampling of z_com for the spectrum, MI, FNN and Kantz (the compact record's).
pub const SAMPLES_PER_PERIOD: f64 = crate::analysis::record::SAMPLES_PER_PERIOD;
/// Poincaré periodicity tolerance, fraction of the trajectory's range (`analyze poincare --tol`).
pub const SECTION_TOLERANCE: f64 = 0.02;
/// Phases at which the Poincaré section is tried (see `analyse_record`).
pub const SECTION_PHASES: usize = crate::analysis::record::SECTION_PHASES;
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

impl RunSeries {
    /// One series x(t) as the analysis reads a run whose box and bed move as x: z = z_com = x,
    /// no contacts, no dissipation, no grain force. The velocity is `v`, or without it x's
    /// differences (central inside, one-sided at the ends). This is the regime rule's input for
    /// data from elsewhere (`pdamp analyze regime`; the known systems of `tests/regime.rs`).
    pub fn of_one(t: &[f64], x: &[f64], v: Option<&[f64]>) -> RunSeries {
        let n = x.len();
        let v = match v {
            Some(v) => v.to_vec(),
            None if t.len() == n && n >= 2 => (0..n)
                .map(|i| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    (x[b] - x[a]) / (t[b] - t[a])
                })
                .collect(),
            // Lengths that differ are refused by `analyse`, which names them.
            None => vec![0.0; n],
        };
        RunSeries {
            t: t.to_vec(),
            z: x.to_vec(),
            z_com: x.to_vec(),
            v_com: v,
            floor_contacts: vec![0.0; n],
            ceiling_contacts: vec![0.0; n],
            grain_dissipated_j: vec![0.0; n],
            f_part: vec![0.0; n],
        }
    }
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
    /// |X₁(second half) − X₁(first half)| / X₁, halves of whole periods; None when the
    /// window holds a single period (then `steady` is false).
    pub steady_change: Option<f64>,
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
    /// The section is taken every this many periods (k where the main response is f/k, else
    /// 1; left out of the file when 1).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub section_every_periods: u32,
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

fn one() -> u32 {
    1
}

fn is_one(k: &u32) -> bool {
    *k == 1
}

/// Half-width of the band around f/k whose peaks count as that subharmonic's response, as a
/// fraction of f: a modulated period-k motion spreads f/k into sidebands (13 Hz at 196.83 s:
/// seven peaks at 6.34–6.66 Hz, none alone as large as the peak at f, together 3.8× it).
pub const SUBHARMONIC_BAND: f64 = 0.05;

/// k when the main response is the subharmonic f/k (2 ≤ k ≤ 8): the spectral peaks within
/// [`SUBHARMONIC_BAND`] f of f/k add up to more than every other such band and than the peak
/// at f.
fn main_subharmonic(peaks: &[Peak], f: f64) -> Option<u32> {
    let band = |centre: f64| -> f64 {
        peaks
            .iter()
            .filter(|p| (p.frequency_hz - centre).abs() <= SUBHARMONIC_BAND * f)
            .map(|p| p.amplitude)
            .sum()
    };
    let fundamental = band(f);
    (2..=8u32)
        .map(|k| (k, band(f / k as f64)))
        .filter(|&(_, a)| a > fundamental)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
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
        steady_change: Some(0.0),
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
        section_every_periods: 1,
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

/// The response of one run from its series: the analysis of its compact record
/// ([`Record::compact`]), with the output interval read off the times.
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
    if n < 2 {
        return Err(AnalysisError::TooShort {
            needed: 64,
            got: n,
            what: "the steady window of a run".into(),
        });
    }
    if let Some(k) = (1..n).find(|&k| !(s.t[k] > s.t[k - 1])) {
        return Err(AnalysisError::Input(format!(
            "times must increase strictly (sample {} after {})",
            k + 1,
            k
        )));
    }
    let h = (s.t[n - 1] - s.t[0]) / (n - 1) as f64;
    // The compact record resamples by counting samples: times off a uniform grid would be
    // read at the wrong phase without a word.
    if let Some(k) = (0..n).find(|&k| (s.t[k] - (s.t[0] + k as f64 * h)).abs() > 0.01 * h) {
        return Err(AnalysisError::Input(format!(
            "the times are not uniformly sampled: sample {} is at t = {} s, {} s off the mean \
             interval's grid ({h} s); resample the series first",
            k + 1,
            s.t[k],
            s.t[k] - (s.t[0] + k as f64 * h)
        )));
    }
    let rows = (0..n).map(|i| Row {
        t: s.t[i],
        z: s.z[i],
        z_com: s.z_com[i],
        v_com: s.v_com[i],
        z_low: f64::NAN,
        z_high: f64::NAN,
        f_part: s.f_part[i],
        floor_contacts: s.floor_contacts[i],
        ceiling_contacts: s.ceiling_contacts[i],
        grain_dissipated_j: s.grain_dissipated_j[i],
    });
    analyse_record(&Record::compact(f, h, rows), set)
}

/// Output samples the steady window needs ([`analyse_record`] refuses fewer).
pub const MIN_WINDOW_SAMPLES: usize = 64;

/// Refuse, before a run, a (frequency, duration, transient, output interval) whose steady
/// window the analysis could not read (issue 37): the transient must come before the last
/// output sample, and the window — from the period boundary nearest the transient
/// ([`window`]) — must hold [`MIN_WINDOW_SAMPLES`] output samples and a fifth of a period
/// (the spectrum's 8 resampled points). Everything this accepts ends in a row — a regime,
/// or "undecided (too short: …)" when the window holds too few periods for one — never a
/// failed analysis (`tests/short_runs.rs`). The message names the options.
pub fn check_window(
    frequency_hz: f64,
    duration_s: f64,
    transient_s: f64,
    output_interval_s: f64,
) -> Result<(), AnalysisError> {
    let period = 1.0 / frequency_hz;
    let start = first_period(transient_s, frequency_hz) as f64 * period;
    let window = duration_s - start;
    // Samples at t = k·h in [start, duration]: one of slack for where the first one falls.
    let samples = (window / output_interval_s).floor();
    // The record's analysis also refuses a run whose last sample comes before the transient.
    if transient_s > duration_s - output_interval_s {
        return Err(AnalysisError::Input(format!(
            "--transient {transient_s} s is not before the last output sample of a \
             --duration {duration_s} s run (one run.output_interval_s = {output_interval_s} s \
             before its end): the analysis would have no steady window; shorten --transient or \
             lengthen --duration"
        )));
    }
    // The spectrum reads z_com resampled at SAMPLES_PER_PERIOD a period and needs 8 points:
    // a fifth of a period, which a fast output interval can hold in 64 samples.
    let min_window = ((MIN_WINDOW_SAMPLES as f64 + 1.0) * output_interval_s)
        .max(9.0 / (record::SAMPLES_PER_PERIOD * frequency_hz));
    if samples < MIN_WINDOW_SAMPLES as f64 + 1.0 || window < min_window {
        return Err(AnalysisError::Input(format!(
            "--duration {duration_s} s with --transient {transient_s} s leaves a steady window of \
             {:.4} s at {frequency_hz} Hz (it starts at the period boundary {start:.4} s): the \
             analysis needs {min_window:.4} s ({MIN_WINDOW_SAMPLES} output samples at \
             run.output_interval_s = {output_interval_s} s, and a fifth of a period for the \
             spectrum); lengthen --duration or shorten --transient",
            window.max(0.0),
        )));
    }
    Ok(())
}

/// The index of the window's first period: the period boundary nearest `transient_s`.
fn first_period(transient_s: f64, frequency_hz: f64) -> u64 {
    (transient_s * frequency_hz).round().max(0.0) as u64
}

/// The analysis window of a record: its forcing periods from the period boundary nearest to
/// `transient_s` on (within half a period of it; the protocols' transients, 1, 2 and 10 s at
/// half-hertz frequencies, are boundaries themselves). The last period may be partial: the
/// window runs to the run's last sample.
pub fn window(rec: &Record, transient_s: f64) -> Result<&[Period], AnalysisError> {
    let last_t = rec.tail.last().map_or(0.0, |r| r.t);
    if last_t < transient_s {
        return Err(AnalysisError::Input(format!(
            "the run ends at t = {last_t:.4} s, before the transient {transient_s} s is over"
        )));
    }
    let first = first_period(transient_s, rec.frequency_hz);
    match rec.periods.iter().position(|p| p.index >= first) {
        Some(k) => Ok(&rec.periods[k..]),
        None => Err(AnalysisError::Input(format!(
            "the run ends at t = {last_t:.4} s, before the window's first period (from t = \
             {:.4} s) begins",
            first as f64 / rec.frequency_hz
        ))),
    }
}

/// The response of one run from its compact record (module doc; `analysis::record`).
pub fn analyse_record(rec: &Record, set: &Setting) -> Result<Response, AnalysisError> {
    let f = set.frequency_hz;
    if !(f.is_finite() && f > 0.0) {
        return Err(AnalysisError::Input(format!(
            "the frequency must be > 0, got {f}"
        )));
    }
    if (rec.frequency_hz - f).abs() > 1e-9 * f {
        return Err(AnalysisError::Input(format!(
            "the record is of a run at {} Hz, not {f} Hz",
            rec.frequency_hz
        )));
    }
    let win = window(rec, set.transient_s)?;
    let last = *rec.tail.last().expect("a window has samples");
    let n: f64 = win.iter().map(|p| p.z.n).sum();
    if n < MIN_WINDOW_SAMPLES as f64 {
        return Err(AnalysisError::TooShort {
            needed: MIN_WINDOW_SAMPLES,
            got: n as usize,
            what: "the steady window of a run".into(),
        });
    }
    let h = rec.output_interval_s;
    let (t0, t1) = (win[0].t_first_s, last.t);
    let span = t1 - t0;
    let periods = span * f;
    let sum = |ps: &[Period], which: fn(&Period) -> &FitSums| {
        let mut s = FitSums::default();
        for p in ps {
            s.merge(which(p));
        }
        s
    };
    let (x1, x_phase) = sum(win, |p| &p.z).first_harmonic()?;
    // Steady: the first harmonic of the window's halves (whole periods each) agree.
    // A half too short to fit (a window of one whole period and a few samples of the next)
    // leaves steadiness not judged, as a one-period window does.
    let steady_change = if win.len() >= 2 {
        let (a, b) = win.split_at(win.len() / 2);
        match (
            sum(a, |p| &p.z).first_harmonic(),
            sum(b, |p| &p.z).first_harmonic(),
        ) {
            (Ok((a1, _)), Ok((a2, _))) => Some((a2 - a1).abs() / x1.max(f64::MIN_POSITIVE)),
            _ => None,
        }
    } else {
        None
    };
    let fold =
        |g: fn(&Period) -> f64, init: f64, h: fn(f64, f64) -> f64| win.iter().map(g).fold(init, h);
    let z_lo = fold(|p| p.z_min, f64::INFINITY, f64::min);
    let z_hi = fold(|p| p.z_max, f64::NEG_INFINITY, f64::max);
    let omega = 2.0 * std::f64::consts::PI * f;
    let (force, force_phase) = sum(win, |p| &p.f_part).first_harmonic()?;
    let ratio = force / (omega * omega * x1.max(f64::MIN_POSITIVE));
    let dphi = force_phase - x_phase;
    let power = (last.grain_dissipated_j - win[0].dissipated_first_j) / span;
    let per_cycle = power / f;
    let strain = 0.5 * set.stiffness_n_m * x1 * x1;
    let floor_impacts: u32 = win.iter().map(|p| p.floor_impacts).sum();
    let ceiling_impacts: u32 = win.iter().map(|p| p.ceiling_impacts).sum();

    // z_com resampled, SAMPLES_PER_PERIOD per forcing period, from the window's first sample.
    let y = rec.z_com_from(win[0].first_sample);
    let dt_y = rec.resampled_interval_s();
    let spec = spectrum(&y, dt_y, Window::Hann, Some(f), PEAK_FLOOR)?;
    let peaks: Vec<Peak> = spec.peaks.into_iter().take(8).collect();
    // A period-k orbit is period-k at every phase of the section, but near an impact ż jumps
    // and a little timing jitter scatters it: the section is read at SECTION_PHASES phases
    // and a periodic one, if any, is kept (the earliest); otherwise phase 0's verdict.
    let zr = (fold(|p| p.z_com_max, f64::NEG_INFINITY, f64::max)
        - fold(|p| p.z_com_min, f64::INFINITY, f64::min))
    .max(f64::MIN_POSITIVE);
    let vr = (fold(|p| p.v_com_max, f64::NEG_INFINITY, f64::max)
        - fold(|p| p.v_com_min, f64::INFINITY, f64::min))
    .max(f64::MIN_POSITIVE);
    let (z0, v0) = record::section_points(win, 0, 1);
    let mut sec = verdict(&z0, &v0, zr, vr, SECTION_TOLERANCE);
    let mut section_points = z0.len();
    let mut section_phase = 0.0;
    if !matches!(sec, SectionVerdict::Periodic { .. }) {
        for q in 1..SECTION_PHASES {
            let (z, v) = record::section_points(win, q, 1);
            let other = verdict(&z, &v, zr, vr, SECTION_TOLERANCE);
            if matches!(other, SectionVerdict::Periodic { .. }) {
                (sec, section_points) = (other, z.len());
                section_phase = q as f64 / SECTION_PHASES as f64;
                break;
            }
        }
    }
    // Where the main response is a subharmonic f/k the section superposes k branches (a
    // period-k-like motion, a torus of k loops): read every k-th period instead (issue 16,
    // item 4). A periodic section needs no second look.
    let mut section_every = 1;
    let mut strobe_note = String::new();
    if let (Some(k), false) = (
        main_subharmonic(&peaks, f),
        matches!(sec, SectionVerdict::Periodic { .. }),
    ) {
        // Phase 0: a non-periodic section is read there (above).
        let (z, v) = record::section_points(win, 0, k as u64);
        strobe_note = format!(
            "; main response f/{k}: section every {k} periods (once a period: {})",
            crate::analysis::regime::describe_section(&sec)
        );
        sec = verdict(&z, &v, zr, vr, SECTION_TOLERANCE);
        section_points = z.len();
        section_every = k;
    }

    let per_period = 1.0 / (f * dt_y);
    let nonlinear = nonlinear(&y, per_period);
    let (tau, dim, kantz) = match &nonlinear {
        Ok(x) => (Some(x.0), x.1, Some(&x.2)),
        Err(_) => (None, None, None),
    };
    let mle = kantz.map_or(Verdict::TooShort, |k| k.verdict);
    let per_s = 1.0 / dt_y;
    let covered = n * h * f;
    let (mut regime, mut evidence) = classify(&sec, &peaks, mle, covered);
    let steady = steady_change.is_some_and(|c| c <= STEADY_TOLERANCE);
    if !steady {
        // A regime read off a transient is not the steady regime.
        regime = Regime::Undecided;
    }
    evidence.push_str(&strobe_note);
    if let Err(e) = &nonlinear {
        evidence.push_str(&format!("; embedding not possible: {e}"));
    }
    match steady_change {
        Some(c) if c > STEADY_TOLERANCE => evidence.push_str(&format!(
            "; NOT STEADY: X₁ changed by {:.1} % between the window's halves",
            100.0 * c
        )),
        None => evidence.push_str(
            "; steadiness not judged: the window's halves are too short to compare (about one \
             period)",
        ),
        _ => {}
    }
    Ok(Response {
        frequency_hz: f,
        window_s: (t0, t1),
        periods_analysed: periods,
        x_half_pp_m: 0.5 * (z_hi - z_lo),
        x_first_harmonic_m: x1,
        x_phase_rad: x_phase,
        steady_change,
        steady,
        grain_energy_per_cycle_j: per_cycle,
        grain_power_w: power,
        grain_mass_re_kg: ratio * dphi.cos(),
        grain_mass_im_kg: ratio * dphi.sin(),
        loss_factor: per_cycle / (2.0 * std::f64::consts::PI * strain),
        floor_impacts_per_period: floor_impacts as f64 / periods,
        ceiling_impacts_per_period: ceiling_impacts as f64 / periods,
        peaks,
        section_points,
        section_phase,
        section_every_periods: section_every,
        section: sec,
        mi_delay_periods: tau.map(|t| t as f64 / per_period),
        fnn_dimension: dim,
        mle_verdict: mle,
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

#[cfg(test)]
mod tests {
    //! The small rules of the response by hand: an impact is a burst after `quiet` samples
    //! without contact (the first burst counts), the main subharmonic is the f/k band (edges
    //! included) whose peaks add up to more than the fundamental's and every other band's,
    //! and the window starts at the period boundary nearest the transient. Catches a quiet
    //! run counted off by one, a band edge excluded, a tie read as a subharmonic, the largest
    //! band not chosen, and a boundary rounded the wrong way.
    use super::*;
    use crate::analysis::spectrum::PeakKind;

    #[test]
    fn impacts_are_bursts_after_the_quiet_samples() {
        let c = [1.0, 2.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 3.0, 0.0];
        // Bursts at 0 (the run starts quiet), 4 (after 2 quiet samples) and 8 (after 3).
        assert_eq!(impacts(&c, 3), 2);
        assert_eq!(impacts(&c, 2), 3);
        assert_eq!(impacts(&c, 4), 1);
        assert_eq!(impacts(&[0.0; 5], 1), 0);
    }

    fn peaks(list: &[(f64, f64)]) -> Vec<Peak> {
        list.iter()
            .map(|&(frequency_hz, amplitude)| Peak {
                frequency_hz,
                amplitude,
                kind: PeakKind::Unclassified,
            })
            .collect()
    }

    #[test]
    fn the_main_subharmonic_is_the_largest_band_above_the_fundamental() {
        // f = 10 Hz: bands of ±0.5 Hz. The f/2 band holds 4.9 and its edge 5.5: 1.1 > 1.
        assert_eq!(
            main_subharmonic(&peaks(&[(10.0, 1.0), (5.5, 0.6), (4.9, 0.5)]), 10.0),
            Some(2)
        );
        // Just outside the band: 0.5 alone is below the fundamental.
        assert_eq!(
            main_subharmonic(&peaks(&[(10.0, 1.0), (5.51, 0.6), (4.9, 0.5)]), 10.0),
            None
        );
        // A band equal to the fundamental is not above it.
        assert_eq!(
            main_subharmonic(&peaks(&[(10.0, 1.0), (5.0, 1.0)]), 10.0),
            None
        );
        // Two bands above the fundamental: the larger, f/3, wins over f/2.
        assert_eq!(
            main_subharmonic(
                &peaks(&[(10.0, 0.2), (5.0, 0.5), (10.0 / 3.0, 0.7), (1.25, 0.3)]),
                10.0
            ),
            Some(3)
        );
        // f/8 is looked at: 0.85 Hz lies in its band (1.25 ± 0.5) and in no other (f/7 ± 0.5
        // starts at 0.93 Hz).
        assert_eq!(main_subharmonic(&peaks(&[(0.85, 0.3)]), 10.0), Some(8));
    }

    #[test]
    fn the_window_starts_at_the_nearest_period_boundary() {
        assert_eq!(first_period(1.24, 2.0), 2);
        assert_eq!(first_period(1.26, 2.0), 3);
        assert_eq!(first_period(10.0, 0.5), 5);
        assert_eq!(first_period(0.0, 7.0), 0);
    }
}

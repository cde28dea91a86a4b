//! A long run read window by window (issue 36, item 4): is the state the run is in steady,
//! and is it the same state as another run's? `pdamp analyze windows` and `pdamp analyze
//! states` read a run's compact record (`io::record`), cut its resampled z_com into windows
//! of a few seconds, and read each with [`crate::analysis::windows`]:
//! - **windows**: in each window after the transient, the largest peaks of z_com in a band,
//!   with the box's half peak-to-peak and the floor impacts, averaged over the forcing periods
//!   that begin in the window (reference/paper/README.md, the paper's δt at 8, 10.5, 11 Hz);
//! - **states**: each window is in state A if z_com's largest amplitude in one band is above
//!   a level, B if below a lower one, "?" between (a switch inside the window); then the
//!   forcing periods after the transient that begin in A or B windows are averaged per state
//!   (the 13-Hz bed's two states, reference/paper/README.md).
//!
//! Windows are aligned at the record's first sample and hold a whole number of resampled
//! samples (the window length rounded to them); a window is "after the transient" when its
//! first sample is, and a forcing period belongs to the window that holds its first sample.
//! Only whole windows are read: a record's last part shorter than a window is left out.
//!
//! Failure modes: see [`crate::analysis::windows`] (resolution 2/window, peaks only inside the
//! band). A state's levels are the caller's: they name the two states of one bed and mean
//! nothing at another frequency.

use crate::analysis::record::{Period, Record};
use crate::analysis::windows::{band_amplitude, demeaned, largest_peaks, BandPeak};
use crate::study::error::Error;
use std::fmt::{self, Write as _};

/// The grid step of the peaks and bands, Hz: a 5-s window resolves 0.4 Hz, a 10-s one 0.2,
/// so 0.02 reads a peak's position to a tenth of that.
pub const GRID_STEP_HZ: f64 = 0.02;

/// One edge of a frequency band: in Hz, or a multiple of the forcing frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Edge {
    Hz(f64),
    OfForcing(f64),
}

impl Edge {
    fn hz(self, forcing_hz: f64) -> f64 {
        match self {
            Edge::Hz(v) => v,
            Edge::OfForcing(m) => m * forcing_hz,
        }
    }
}

impl fmt::Display for Edge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Edge::Hz(v) => write!(f, "{v} Hz"),
            Edge::OfForcing(m) => write!(f, "{m} f"),
        }
    }
}

/// A frequency band [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub lo: Edge,
    pub hi: Edge,
}

impl Band {
    /// `LO,HI` in Hz (`4.0,4.7`) or as multiples of the forcing frequency (`0.3f,0.7f`).
    pub fn parse(s: &str) -> Result<Band, Error> {
        let bad = |m: String| Error::option("band", m);
        let edge = |e: &str| -> Result<Edge, Error> {
            let e = e.trim();
            let (number, of_f) = match e.strip_suffix('f') {
                Some(m) => (m, true),
                None => (e, false),
            };
            let v: f64 = number.parse().map_err(|_| {
                bad(format!(
                    "band edge {e:?} is neither a frequency in Hz (4.0) nor a multiple of f (0.3f)"
                ))
            })?;
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(format!("band edge {e:?} must be finite and ≥ 0")));
            }
            Ok(if of_f {
                Edge::OfForcing(v)
            } else {
                Edge::Hz(v)
            })
        };
        let (lo, hi) = s.split_once(',').ok_or_else(|| {
            bad(format!(
                "band {s:?} is not LO,HI (e.g. 4.0,4.7 or 0.3f,0.7f)"
            ))
        })?;
        Ok(Band {
            lo: edge(lo)?,
            hi: edge(hi)?,
        })
    }

    /// The band's edges at forcing frequency `forcing_hz`; an error if it is empty.
    pub fn hz(&self, forcing_hz: f64) -> Result<(f64, f64), Error> {
        let (lo, hi) = (self.lo.hz(forcing_hz), self.hi.hz(forcing_hz));
        if lo >= hi {
            return Err(Error::option(
                "band",
                format!("band {self} is {lo}–{hi} Hz at f = {forcing_hz} Hz: empty"),
            ));
        }
        Ok((lo, hi))
    }
}

impl fmt::Display for Band {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.lo, self.hi) {
            (Edge::OfForcing(a), Edge::OfForcing(b)) => write!(f, "{a}-{b} f"),
            (Edge::Hz(a), Edge::Hz(b)) => write!(f, "{a}-{b} Hz"),
            (a, b) => write!(f, "{a} to {b}"),
        }
    }
}

/// One window of a record: its resampled samples and the forcing periods that begin in it.
struct Window<'a> {
    start_s: f64,
    after_transient: bool,
    z_com: &'a [f64],
    periods: Vec<&'a Period>,
}

/// The whole windows of `rec`, `window_s` long, aligned at its first sample.
fn cut(rec: &Record, window_s: f64, transient_s: f64) -> Result<Vec<Window<'_>>, Error> {
    let dt = rec.resampled_interval_s();
    if !(window_s.is_finite() && window_s > 0.0) {
        return Err(Error::option(
            "--window",
            format!("--window {window_s} must be a duration > 0 s"),
        ));
    }
    if !(transient_s.is_finite() && transient_s >= 0.0) {
        return Err(Error::option(
            "--transient",
            format!("--transient {transient_s} must be a duration ≥ 0 s"),
        ));
    }
    let w = (window_s / dt).round() as usize;
    if w < 2 {
        return Err(Error::option(
            "--window",
            format!("--window {window_s} s holds {w} samples of the record (one every {dt:.3e} s)"),
        ));
    }
    let first_after = (transient_s / dt).round() as usize;
    // A period's first sample is an output sample; the window's are resampled ones.
    let per_window = w as u64 * rec.stride;
    let mut windows: Vec<Window> = rec
        .z_com_resampled
        .chunks_exact(w)
        .enumerate()
        .map(|(j, z_com)| Window {
            start_s: (j * w) as f64 * dt,
            after_transient: j * w >= first_after,
            z_com,
            periods: Vec::new(),
        })
        .collect();
    for p in &rec.periods {
        if let Some(win) = windows.get_mut((p.first_sample / per_window) as usize) {
            win.periods.push(p);
        }
    }
    Ok(windows)
}

fn period_mean(periods: &[&Period], x: impl Fn(&Period) -> f64) -> f64 {
    periods.iter().map(|p| x(p)).sum::<f64>() / periods.len().max(1) as f64
}

fn box_half_peak_to_peak(p: &Period) -> f64 {
    0.5 * (p.z_max - p.z_min)
}

/// What one window after the transient shows.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WindowReading {
    pub start_s: f64,
    /// The largest peaks of z_com in the band, largest first, m.
    pub peaks: Vec<BandPeak>,
    /// The box's half peak-to-peak, m, a period's, averaged over the periods that begin here.
    pub box_half_peak_to_peak_m: f64,
    /// Floor impacts a period, averaged likewise.
    pub floor_impacts_per_period: f64,
}

/// The windows of `rec` after `transient_s`, each with the `count` largest z_com peaks in
/// `band`.
pub fn windows(
    rec: &Record,
    window_s: f64,
    transient_s: f64,
    band: &Band,
    count: usize,
) -> Result<Vec<WindowReading>, Error> {
    let (lo, hi) = band.hz(rec.frequency_hz)?;
    let dt = rec.resampled_interval_s();
    Ok(cut(rec, window_s, transient_s)?
        .into_iter()
        .filter(|w| w.after_transient)
        .map(|w| WindowReading {
            start_s: w.start_s,
            peaks: largest_peaks(&demeaned(w.z_com), lo, hi, GRID_STEP_HZ, dt, count),
            box_half_peak_to_peak_m: period_mean(&w.periods, box_half_peak_to_peak),
            floor_impacts_per_period: period_mean(&w.periods, |p| p.floor_impacts as f64),
        })
        .collect())
}

/// The table of [`windows`] of the run `name`, as `pdamp analyze windows` prints it (mm).
pub fn windows_table(name: &str, rec: &Record, band: &Band, rows: &[WindowReading]) -> String {
    let mut t = format!(
        "{name} (f = {} Hz): window start s, the largest z_com peaks in {band} (Hz: mm), box \
         half p-p mm, floor impacts a period\n",
        rec.frequency_hz
    );
    for r in rows {
        let peaks = r
            .peaks
            .iter()
            .map(|p| format!("{:6.2}: {:5.2}", p.frequency_hz, 1e3 * p.amplitude))
            .collect::<Vec<_>>()
            .join("  ");
        let _ = writeln!(
            t,
            "  {:6.1}  {peaks:28}  {:6.3}  {:4.2}",
            r.start_s,
            1e3 * r.box_half_peak_to_peak_m,
            r.floor_impacts_per_period
        );
    }
    t
}

/// How a window's state is told: A if z_com's largest amplitude in `band` is above `above`, B
/// if below `below`, "?" between; `other` is a second band whose amplitude is reported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateRule {
    pub band: Band,
    pub other: Band,
    /// m.
    pub above: f64,
    /// m.
    pub below: f64,
}

/// A window's state under a [`StateRule`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum WindowState {
    A,
    B,
    /// Between the levels: a switch inside the window.
    Between,
}

impl WindowState {
    fn letter(self) -> char {
        match self {
            WindowState::A => 'A',
            WindowState::B => 'B',
            WindowState::Between => '?',
        }
    }
}

/// One window's state.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StateWindow {
    pub start_s: f64,
    pub after_transient: bool,
    pub state: WindowState,
    /// The largest amplitude in the rule's band and in its other band, m.
    pub band_amplitude_m: f64,
    pub other_amplitude_m: f64,
}

/// The periods after the transient that begin in windows of one state, averaged.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StateMeans {
    pub state: WindowState,
    pub periods: usize,
    /// The windows' amplitudes in the two bands, averaged over the state's windows after the
    /// transient, m.
    pub band_amplitude_m: f64,
    pub other_amplitude_m: f64,
    pub floor_impacts_per_period: f64,
    pub ceiling_impacts_per_period: f64,
    /// The mean of z_com's maximum in a period, m.
    pub z_com_max_m: f64,
    /// The box's half peak-to-peak, a period's, m.
    pub box_half_peak_to_peak_m: f64,
}

/// Every window of `rec` with its state, and the means of the states A and B (those with
/// periods) after the transient.
pub fn states(
    rec: &Record,
    window_s: f64,
    transient_s: f64,
    rule: &StateRule,
) -> Result<(Vec<StateWindow>, Vec<StateMeans>), Error> {
    if !(rule.below <= rule.above) {
        return Err(Error::option(
            "--below",
            format!(
                "the level of B ({}) is above that of A ({})",
                rule.below, rule.above
            ),
        ));
    }
    let f = rec.frequency_hz;
    let ((lo, hi), (olo, ohi)) = (rule.band.hz(f)?, rule.other.hz(f)?);
    let dt = rec.resampled_interval_s();
    let cut = cut(rec, window_s, transient_s)?;
    let read: Vec<StateWindow> = cut
        .iter()
        .map(|w| {
            let z = demeaned(w.z_com);
            let a = band_amplitude(&z, lo, hi, GRID_STEP_HZ, dt);
            StateWindow {
                start_s: w.start_s,
                after_transient: w.after_transient,
                state: if a > rule.above {
                    WindowState::A
                } else if a < rule.below {
                    WindowState::B
                } else {
                    WindowState::Between
                },
                band_amplitude_m: a,
                other_amplitude_m: band_amplitude(&z, olo, ohi, GRID_STEP_HZ, dt),
            }
        })
        .collect();
    let means = [WindowState::A, WindowState::B]
        .into_iter()
        .filter_map(|s| {
            let mut windows: Vec<&StateWindow> = Vec::new();
            let mut periods: Vec<&Period> = Vec::new();
            for (r, w) in read.iter().zip(&cut) {
                if r.after_transient && r.state == s {
                    windows.push(r);
                    periods.extend(&w.periods);
                }
            }
            if periods.is_empty() {
                return None;
            }
            let window_mean = |x: fn(&StateWindow) -> f64| {
                windows.iter().map(|w| x(w)).sum::<f64>() / windows.len() as f64
            };
            Some(StateMeans {
                state: s,
                periods: periods.len(),
                band_amplitude_m: window_mean(|w| w.band_amplitude_m),
                other_amplitude_m: window_mean(|w| w.other_amplitude_m),
                floor_impacts_per_period: period_mean(&periods, |p| p.floor_impacts as f64),
                ceiling_impacts_per_period: period_mean(&periods, |p| p.ceiling_impacts as f64),
                z_com_max_m: period_mean(&periods, |p| p.z_com_max),
                box_half_peak_to_peak_m: period_mean(&periods, box_half_peak_to_peak),
            })
        })
        .collect();
    Ok((read, means))
}

/// The report of [`states`] of the run `name`, as `pdamp analyze states` prints it (mm).
pub fn states_table(
    name: &str,
    rule: &StateRule,
    transient_s: f64,
    windows: &[StateWindow],
    means: &[StateMeans],
) -> String {
    let after: Vec<&StateWindow> = windows.iter().filter(|w| w.after_transient).collect();
    let in_a = after.iter().filter(|w| w.state == WindowState::A).count();
    let mut t = format!(
        "{name}: {in_a} of {} windows after {transient_s} s in A (the largest amplitude in {} \
         above {} mm; B below {} mm)\n",
        after.len(),
        rule.band,
        1e3 * rule.above,
        1e3 * rule.below
    );
    let line: Vec<String> = windows
        .iter()
        .map(|w| format!("{:.0}:{}", w.start_s, w.state.letter()))
        .collect();
    let _ = writeln!(t, "  {}", line.join(" "));
    for m in means {
        let _ = writeln!(
            t,
            "  {}: {} periods; {} {:.1} mm, {} {:.1} mm (window means); floor {:.2}, ceiling \
             {:.2} impacts a period; z_com max {:.1} mm; box {:.2} mm half p-p",
            m.state.letter(),
            m.periods,
            rule.band,
            1e3 * m.band_amplitude_m,
            rule.other,
            1e3 * m.other_amplitude_m,
            m.floor_impacts_per_period,
            m.ceiling_impacts_per_period,
            1e3 * m.z_com_max_m,
            1e3 * m.box_half_peak_to_peak_m
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_is_read_in_hz_or_in_multiples_of_f() {
        let b = Band::parse("0.3f,0.7f").unwrap();
        assert_eq!(b.hz(10.0).unwrap(), (3.0, 7.0));
        assert_eq!(b.to_string(), "0.3-0.7 f");
        let b = Band::parse("4.0, 4.7").unwrap();
        assert_eq!(b.hz(13.0).unwrap(), (4.0, 4.7));
        assert_eq!(b.to_string(), "4-4.7 Hz");
        for bad in ["4.0", "a,b", "4.7,4.0", "-1,2"] {
            assert!(Band::parse(bad).and_then(|b| b.hz(13.0)).is_err(), "{bad}");
        }
    }
}

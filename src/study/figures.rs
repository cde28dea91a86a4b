//! The paper's figures from a sweep directory (issue 6, item 5): Fig. 2 (the FRF with the
//! regime bands and the MLE), Figs. 3–7 (per frequency: (a) box walls, bed band and z_com over
//! a few periods, (b) the Poincaré section, (c) the spectrum) and Fig. 8 (reconstructed
//! attractors). SVG always, PNG beside it unless `--svg-only`.

use crate::analysis::frf::{self, FrfModel};
use crate::analysis::record::{section_points, Period, Row, SECTION_PHASES};
use crate::analysis::regime::Regime;
use crate::analysis::response::{window, SECTION_TOLERANCE};
use crate::analysis::spectrum::{spectrum, Window};
use crate::io::plot::{save_panels, Figure};
use crate::study::error::Error;
use crate::study::sweep::{self, Collected};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The frequencies of the paper's Figs. 3–7, Hz.
pub const DETAIL_HZ: [f64; 9] = [5.5, 7.5, 8.0, 10.0, 10.5, 11.0, 13.0, 14.5, 21.0];
/// The frequencies of the paper's Fig. 8, Hz.
pub const ATTRACTOR_HZ: [f64; 4] = [5.5, 13.0, 14.5, 21.0];

/// Fig. 2 alone from a collected sweep's `sweep.json` (the committed sweeps keep no series).
pub fn draw_frf(collected_json: &Path, out: &Path, png: bool) -> Result<PathBuf, Error> {
    let c = sweep::read_collected(collected_json)?;
    std::fs::create_dir_all(out).map_err(Error::io("cannot create", out))?;
    let p = out.join("fig2-frf.svg");
    save_panels(&[frf_figure(&c)?], 1, &p, png)?;
    Ok(p)
}

/// Draw every figure the sweep in `dir` has data for into `out`; returns the files written
/// and the detail frequencies not in the sweep. A frequency the lumped model ran is drawn
/// from the record of its rigid motion (`study::auto::lumped_rows`).
pub fn draw(dir: &Path, out: &Path, png: bool) -> Result<(Vec<PathBuf>, Vec<f64>), Error> {
    let c = sweep::collect(dir, false)?;
    std::fs::create_dir_all(out).map_err(Error::io("cannot create", out))?;
    let mut written = Vec::new();
    let mut absent = Vec::new();
    let p = out.join("fig2-frf.svg");
    save_panels(&[frf_figure(&c)?], 1, &p, png)?;
    written.push(p);
    for f in DETAIL_HZ {
        let Some(run) = Run::load(dir, &c, f)? else {
            absent.push(f);
            continue;
        };
        let p = out.join(format!("fig-detail-{}.svg", sweep::dir_name(f)));
        save_panels(&run.detail_panels(), 3, &p, png)?;
        written.push(p);
    }
    let mut panels = Vec::new();
    for f in ATTRACTOR_HZ {
        if let Some(run) = Run::load(dir, &c, f)? {
            panels.push(run.attractor());
        }
    }
    if !panels.is_empty() {
        let p = out.join("fig8-attractors.svg");
        save_panels(&panels, 2, &p, png)?;
        written.push(p);
    }
    Ok((written, absent))
}

/// The axis range c ± `span` around the centre c of `values` if they span less than `span`
/// (else None: the data's own range).
fn at_least(values: impl Iterator<Item = f64>, span: f64) -> Option<(f64, f64)> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let c = 0.5 * (lo + hi);
    (hi - lo < span && c.is_finite() && span > 0.0).then_some((c - span, c + span))
}

/// Shade of a regime band: periodic clear, quasi-periodic (the transition) dark, chaotic
/// mid, undecided faint (as the paper's Fig. 2: dark grey transition, grey chaos).
fn shade(r: &Regime) -> f64 {
    match r {
        Regime::Periodic { .. } => 0.0,
        Regime::QuasiPeriodic => 0.35,
        Regime::Chaotic => 0.2,
        Regime::Undecided => 0.06,
    }
}

fn frf_figure(c: &Collected) -> Result<Figure, Error> {
    let scene = c.plan.scene()?;
    let f: Vec<f64> = c.rows.iter().map(|r| r.response.frequency_hz).collect();
    let (lo, hi) = (
        f.first().copied().unwrap_or(0.5),
        f.last().copied().unwrap_or(30.0),
    );
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let model = FrfModel {
        stiffness: scene.primary.stiffness_n_m,
        base_amplitude: scene.excitation.amplitude_m,
        damping: scene.primary.damping_n_s_m,
    };
    let curve = |m: f64, cc: f64| -> Vec<(f64, f64)> {
        (0..=600)
            .map(|k| lo + (hi - lo) * k as f64 / 600.0)
            .map(|x| (x, 1e3 * frf::response(&model, m, cc, 2.0 * PI * x)))
            .collect()
    };
    let mut fig = Figure::new(
        "FRF of the primary system (shaded: dark quasi-periodic, grey chaotic, faint undecided)",
        "excitation frequency f (Hz)",
        "box amplitude X (mm)",
    )
    .with_size(900.0, 560.0)
    .with_x_range(lo, hi);
    for (i, r) in c.rows.iter().enumerate() {
        let here = r.response.frequency_hz;
        let left = if i > 0 { 0.5 * (here + f[i - 1]) } else { here };
        let right = if i + 1 < f.len() {
            0.5 * (here + f[i + 1])
        } else {
            here
        };
        let o = shade(&r.response.regime);
        if o > 0.0 {
            fig = fig.band(left, right, &format!("{here} Hz: {}", r.response.regime), o);
        }
    }
    let lumped = scene.primary.mass_kg + grains;
    fig = fig.line(
        &format!("no damper, mass M + N m = {lumped:.3} kg"),
        curve(lumped, model.damping),
    );
    if let Some(m) = &c.fit_mass_damping {
        fig = fig.line(
            &format!("fit: M_eff {:.3} kg, C_eff {:.1} N s/m", m.m_eff, m.c_eff),
            curve(m.m_eff, m.c_eff),
        );
    }
    fig = fig.scatter(
        "pdamp, first harmonic",
        c.rows
            .iter()
            .map(|r| (r.response.frequency_hz, 1e3 * r.response.x_first_harmonic_m))
            .collect(),
    );
    let mle: Vec<(f64, f64)> = c
        .rows
        .iter()
        .filter_map(|r| r.response.mle_per_s.map(|l| (r.response.frequency_hz, l)))
        .collect();
    Ok(fig.right_diamonds("MLE (positive verdicts)", "MLE λ (1/s)", mle))
}

/// What the figures read of one frequency's run: its compact record (issue 16), so that a
/// 196.83-s run draws like a 4-s one.
struct Run {
    f: f64,
    lz: f64,
    /// The last periods at full resolution (Fig. 3 (a)).
    tail: Vec<Row>,
    /// z_com resampled over the steady window, and its sample interval, s.
    y: Vec<f64>,
    dt_y: f64,
    /// The section the analysis kept (its phase) over the steady window: (z_com, v_com).
    section: Vec<(f64, f64)>,
    section_phase: f64,
    section_every: u64,
    /// The analysis's periodicity tolerance ([`SECTION_TOLERANCE`]) of the trajectory's range
    /// (z_com in m, v_com in m/s): a section narrower is drawn on axes c ± this ([`at_least`]),
    /// so that a section the analysis calls one point is drawn as one, not as its round-off
    /// magnified into a curve (the lumped model's section at 5.5 Hz spans 1e-12 m).
    section_min_span: (f64, f64),
    /// MI delay in samples of `y`.
    tau: usize,
    regime: String,
}

impl Run {
    /// The run at `f`, None if the sweep has no finished run there.
    fn load(dir: &Path, c: &Collected, f: f64) -> Result<Option<Run>, Error> {
        let Some(row) = c
            .rows
            .iter()
            .find(|r| (r.response.frequency_hz - f).abs() < 1e-6)
        else {
            return Ok(None);
        };
        let scene = c.plan.scene_at(f)?;
        let rec = sweep::read_record(&sweep::finished_dir(dir, f), &scene)?;
        let win = window(&rec, c.plan.transient_s)?;
        let y = rec.z_com_from(win[0].first_sample);
        let dt_y = rec.resampled_interval_s();
        let q = ((row.response.section_phase * SECTION_PHASES as f64).round() as usize)
            .min(SECTION_PHASES - 1);
        let every = row.response.section_every_periods.max(1) as u64;
        let (z, v) = section_points(win, q, every);
        let section = z.into_iter().zip(v).collect();
        let range = |lo: fn(&Period) -> f64, hi: fn(&Period) -> f64| {
            let top = win.iter().map(hi).fold(f64::NEG_INFINITY, f64::max);
            top - win.iter().map(lo).fold(f64::INFINITY, f64::min)
        };
        let section_min_span = (
            SECTION_TOLERANCE * range(|p| p.z_com_min, |p| p.z_com_max),
            SECTION_TOLERANCE * range(|p| p.v_com_min, |p| p.v_com_max),
        );
        let tau = row
            .response
            .mi_delay_periods
            .map(|p| (p / (f * dt_y)).round() as usize)
            .unwrap_or((0.25 / (f * dt_y)).round() as usize)
            .max(1);
        Ok(Some(Run {
            f,
            lz: scene.enclosure.lz_m,
            tail: rec.tail,
            y,
            dt_y,
            section,
            section_phase: row.response.section_phase,
            section_every: every,
            section_min_span,
            tau,
            regime: match row.response.model.as_str() {
                "lumped" => format!("{} (lumped model)", row.response.regime),
                _ => row.response.regime.to_string(),
            },
        }))
    }

    fn detail_panels(&self) -> Vec<Figure> {
        let periods = 4.0;
        let t_end = self.tail.last().map_or(0.0, |r| r.t);
        let tail: Vec<&Row> = self
            .tail
            .iter()
            .filter(|r| r.t >= t_end - periods / self.f)
            .collect();
        let pick = |v: fn(&Row) -> f64, shift: f64| -> Vec<(f64, f64)> {
            tail.iter().map(|r| (r.t, 1e3 * (v(r) + shift))).collect()
        };
        let title =
            |k: &str, what: &str| format!("({k}) f = {} Hz, {}: {what}", self.f, self.regime);
        let a = Figure::new(&title("a", "box and bed"), "t (s)", "z (mm)")
            .with_size(560.0, 400.0)
            .area(
                "bed: lowest to highest grain",
                &pick(|r| r.z_low, 0.0),
                &pick(|r| r.z_high, 0.0),
            )
            .line("floor", pick(|r| r.z, 0.0))
            .line("ceiling", pick(|r| r.z, self.lz))
            .line("z_com", pick(|r| r.z_com, 0.0));
        let b = Figure::new(
            &title(
                "b",
                &format!("Poincaré section, {} points", self.section.len()),
            ),
            "z_com (mm)",
            "v_com (m/s)",
        )
        .scatter(
            &match (self.section_every, self.section_phase == 0.0) {
                (1, true) => "t = n/f".to_string(),
                (1, false) => format!("t = (n + {})/f", self.section_phase),
                (k, true) => format!("t = {k}n/f"),
                (k, false) => format!("t = ({k}n + {})/f", self.section_phase),
            },
            self.section.iter().map(|(z, v)| (1e3 * z, *v)).collect(),
        )
        .with_size(560.0, 400.0);
        let b = match at_least(
            self.section.iter().map(|p| 1e3 * p.0),
            1e3 * self.section_min_span.0,
        ) {
            Some((lo, hi)) => b.with_x_range(lo, hi),
            None => b,
        };
        let b = match at_least(self.section.iter().map(|p| p.1), self.section_min_span.1) {
            Some((lo, hi)) => b.with_y_range(lo, hi),
            None => b,
        };
        let c = match spectrum(&self.y, self.dt_y, Window::Hann, Some(self.f), 0.02) {
            Ok(s) => {
                let fmax = 5.0 * self.f;
                let mut fig = Figure::new(
                    &title("c", "spectrum of z_com"),
                    "frequency (Hz)",
                    "amplitude (m)",
                )
                .line(
                    "Hann window",
                    s.frequency_hz
                        .iter()
                        .zip(&s.amplitude)
                        .skip(1)
                        .take_while(|(f, _)| **f <= fmax)
                        .map(|(f, a)| (*f, *a))
                        .collect(),
                );
                fig.log_y = true;
                fig
            }
            Err(e) => Figure::new(
                &title("c", &format!("no spectrum: {e}")),
                "frequency (Hz)",
                "amplitude (m)",
            ),
        }
        .with_size(560.0, 400.0);
        vec![a, b, c]
    }

    fn attractor(&self) -> Figure {
        let x = &self.y;
        let pts: Vec<(f64, f64)> = (0..x.len().saturating_sub(self.tau))
            .map(|i| (1e3 * x[i], 1e3 * x[i + self.tau]))
            .collect();
        Figure::new(
            &format!(
                "f = {} Hz ({}): delay {} samples",
                self.f, self.regime, self.tau
            ),
            "z_com(t) (mm)",
            "z_com(t + τ) (mm)",
        )
        .with_size(520.0, 480.0)
        .line("reconstructed attractor", pts)
    }
}

#[cfg(test)]
mod tests {
    use super::at_least;

    #[test]
    fn a_section_narrower_than_the_tolerance_is_drawn_at_the_tolerance() {
        // Round-off (1e-12) is not magnified into a curve; real spread keeps its own range.
        let tiny = [24.9159, 24.9159 + 1e-12];
        let (lo, hi) = at_least(tiny.into_iter(), 0.2).unwrap();
        assert!(
            (lo - 24.7159).abs() < 1e-9 && (hi - 25.1159).abs() < 1e-9,
            "{lo} {hi}"
        );
        assert_eq!(at_least([1.0, 2.0].into_iter(), 0.5), None);
        assert_eq!(at_least(std::iter::empty(), 0.5), None);
    }
}

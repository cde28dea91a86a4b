//! The analysis methods as `pdamp analyze` runs them (issue 36, item 2): each function takes
//! the series as arrays and the method's options, runs the method of [`crate::analysis`], and
//! returns a [`Report`]: the summary a person reads (TISEAN's tables where TISEAN has one), a
//! JSON object for machines, the curve as the text `--csv` writes, and a figure. The command
//! line loads a column and prints; a Rust caller (or the Python package) gets the same report
//! from its own arrays.
//!
//! ```
//! // The mutual information of a sampled sine, as `pdamp analyze mutual` reports it.
//! let x: Vec<f64> = (0..2000).map(|k| (0.05 * k as f64).sin()).collect();
//! let r = pdamp::study::analyze::mutual(&x, "x", 16, 40).unwrap();
//! assert!(r.human.starts_with("mutual information of x (16 boxes): first minimum at τ = "));
//! assert_eq!(r.json["bins"], 16);
//! ```

use crate::analysis::{
    amplitude as amp, correlation as corr, embed as emb, fnn as false_nn, frf, lyapunov as kantz,
    mutual as mi, poincare as sec, spectrum as spec, AnalysisError,
};
use crate::io::plot::Figure;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// What one analysis gives: its summary, its JSON object, its curve and its picture.
pub struct Report {
    /// The human summary, one or more lines, each ending in a newline.
    pub human: String,
    pub json: Value,
    /// The curve (or points) as `--csv` writes it: CSV with a header, or TISEAN's
    /// whitespace-separated blocks where TISEAN writes those.
    pub table: String,
    /// The picture `--plot` draws; None for a method whose answer is a number.
    pub figure: Option<Figure>,
}

/// The amplitude spectrum of `x` (sampled every `dt_s`) and its peaks above `min_peak` of the
/// largest, named against the forcing `forcing_hz` when given.
pub fn spectrum(
    x: &[f64],
    name: &str,
    dt_s: f64,
    window: spec::Window,
    forcing_hz: Option<f64>,
    min_peak: f64,
) -> Result<Report, AnalysisError> {
    let s = spec::spectrum(x, dt_s, window, forcing_hz, min_peak)?;
    let mut table = String::from("f_hz,amplitude\n");
    for (f, v) in s.frequency_hz.iter().zip(&s.amplitude) {
        let _ = writeln!(table, "{f},{v}");
    }
    let mut figure = Figure::new(
        &format!("Amplitude spectrum of {name}"),
        "frequency (Hz)",
        "amplitude",
    );
    figure.log_y = true;
    let figure = figure.line(
        name,
        s.frequency_hz
            .iter()
            .cloned()
            .zip(s.amplitude.iter().cloned())
            .skip(1)
            .collect(),
    );
    let window_name = match window {
        spec::Window::Hann => "hann",
        spec::Window::Rectangular => "rectangular",
    };
    let mut human = format!(
        "spectrum of {name} ({} points, dt = {dt_s:e} s): resolution {:.4} Hz, {window_name} window\n",
        x.len(),
        s.resolution_hz,
    );
    for p in s.peaks.iter().take(12) {
        let kind = serde_json::to_value(&p.kind)
            .ok()
            .and_then(|v| v["kind"].as_str().map(String::from))
            .unwrap_or_default();
        let _ = writeln!(
            human,
            "  {:10.4} Hz  amplitude {:.4e}  {kind}",
            p.frequency_hz, p.amplitude
        );
    }
    Ok(Report {
        human,
        json: json!({"column": name, "dt_s": dt_s, "resolution_hz": s.resolution_hz, "peaks": s.peaks}),
        table,
        figure: Some(figure),
    })
}

/// The stroboscopic section of `z` (at times `t`, with velocities `v` for Hermite
/// interpolation) at period 1/`forcing_hz` from `t0_s`, and its verdict at tolerance `tol`.
pub fn poincare(
    t: &[f64],
    z: &[f64],
    v: Option<&[f64]>,
    name: &str,
    forcing_hz: f64,
    t0_s: f64,
    tol: f64,
) -> Result<Report, AnalysisError> {
    if !(forcing_hz.is_finite() && forcing_hz > 0.0) {
        return Err(AnalysisError::Input(format!(
            "--freq {forcing_hz} must be a finite number > 0"
        )));
    }
    let s = sec::section(t, z, v, 1.0 / forcing_hz, t0_s, tol)?;
    let mut table = String::from("t,z,z_dot,z_next\n");
    for k in 0..s.z.len() {
        let next = s.z.get(k + 1).map_or(String::new(), |z| z.to_string());
        let _ = writeln!(table, "{},{},{},{next}", s.t[k], s.z[k], s.z_dot[k]);
    }
    let figure = Figure::new(
        &format!("Poincaré section at f = {forcing_hz} Hz"),
        name,
        "velocity",
    )
    .scatter(
        "section",
        s.z.iter().cloned().zip(s.z_dot.iter().cloned()).collect(),
    );
    let return_map: Vec<[f64; 2]> = s.z.windows(2).map(|w| [w[0], w[1]]).collect();
    let human = format!(
        "Poincaré section of {name} at T = 1/{forcing_hz} s: {} points; {:?}; interpolation error ≤ {:.2e}\n",
        s.z.len(),
        s.verdict,
        s.interpolation_error
    );
    Ok(Report {
        human,
        json: json!({"column": name, "points": s.z.len(), "verdict": s.verdict, "interpolation_error": s.interpolation_error, "z": s.z, "z_dot": s.z_dot, "return_map": return_map}),
        table,
        figure: Some(figure),
    })
}

/// The delay vectors of `x` in dimension `dim` at delay `delay`, and their projection: 2-D
/// (x_n, x_{n+τ}), or from m = 3 an oblique view of (x_n, x_{n+τ}, x_{n+2τ}).
pub fn embed(x: &[f64], name: &str, dim: usize, delay: usize) -> Result<Report, AnalysisError> {
    let v = emb::delay_vectors(x, dim, delay)?;
    let mut table = (0..dim)
        .map(|k| format!("x{k}"))
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    for row in &v {
        let cells: Vec<String> = row.iter().map(|x| x.to_string()).collect();
        table.push_str(&cells.join(","));
        table.push('\n');
    }
    let points = v
        .iter()
        .map(|r| match dim {
            1 => (r[0], 0.0),
            2 => (r[0], r[1]),
            _ => (r[0] + 0.5 * r[2], r[1] + 0.35 * r[2]),
        })
        .collect();
    let (xl, yl) = if dim >= 3 {
        ("x(n) + 0.5 x(n+2τ)", "x(n+τ) + 0.35 x(n+2τ)")
    } else {
        ("x(n)", "x(n+τ)")
    };
    let figure = Figure::new(
        &format!("Delay embedding of {name}, m = {dim}, τ = {delay}"),
        xl,
        yl,
    )
    .line("attractor", points);
    Ok(Report {
        human: format!(
            "{} delay vectors of dimension {dim}, delay {delay} from {name}\n",
            v.len()
        ),
        json: json!({"column": name, "dim": dim, "delay": delay, "vectors": v.len()}),
        table,
        figure: Some(figure),
    })
}

/// The time-delayed mutual information of `x` on `bins` boxes up to delay `max_delay`
/// (TISEAN mutual's table), and its first minimum.
pub fn mutual(
    x: &[f64],
    name: &str,
    bins: usize,
    max_delay: usize,
) -> Result<Report, AnalysisError> {
    let m = mi::mutual(x, bins, max_delay)?;
    let mut table = format!("#shannon= {:e}\n", m.shannon);
    for (t, i) in m.curve.iter().enumerate() {
        let _ = writeln!(table, "{t} {i:e}");
    }
    let figure = Figure::new(
        &format!("Mutual information of {name}"),
        "delay τ (samples)",
        "I(τ) (nats)",
    )
    .line(
        "I(τ)",
        m.curve
            .iter()
            .enumerate()
            .map(|(t, i)| (t as f64, *i))
            .collect(),
    );
    let first = match m.first_minimum {
        Some(t) => format!("first minimum at τ = {t}"),
        None => format!("warning: no minimum up to τ = {max_delay}; raise -D"),
    };
    Ok(Report {
        human: format!("mutual information of {name} ({bins} boxes): {first}\n{table}"),
        json: json!({"column": name, "bins": bins, "shannon": m.shannon, "first_minimum": m.first_minimum, "curve": m.curve}),
        table,
        figure: Some(figure),
    })
}

/// The correlation sum of `x` in delay space (`dim`, `delay`; pairs within `theiler` samples
/// left out) over `octaves` octaves below its range, its local slopes (TISEAN's `d2` and
/// `c2d`) and the plateau read from them ([`corr::plateau`]).
pub fn correlation(
    x: &[f64],
    name: &str,
    dim: usize,
    delay: usize,
    theiler: usize,
    octaves: usize,
) -> Result<Report, AnalysisError> {
    let s = corr::local_slopes(x, dim, delay, theiler, octaves)?;
    let p = corr::plateau(&s);
    let mut table = String::from("r,pairs,slope\n");
    for k in 0..s.r.len() {
        let _ = writeln!(table, "{},{},{}", s.r[k], s.pairs[k], s.slope[k]);
    }
    let mut figure = Figure::new(
        &format!("Local slope of the correlation sum of {name} (m = {dim})"),
        "r",
        "d ln C / d ln r",
    );
    figure.log_x = true;
    let figure = figure.line(
        "D(r)",
        (0..s.r.len())
            .filter(|&k| s.slope[k].is_finite())
            .map(|k| (s.r[k], s.slope[k]))
            .collect(),
    );
    let read = match &p {
        Some(p) => format!(
            "plateau D = {:.3} (spread {:.3}) at {:.4}–{:.4} of the range",
            p.dimension, p.spread, p.scales.0, p.scales.1
        ),
        None => "no plateau: no two-octave window of scales with enough pairs".into(),
    };
    Ok(Report {
        human: format!(
            "correlation dimension of {name} (m = {dim}, d = {delay}, Theiler window {theiler}): {read}\n"
        ),
        json: json!({"column": name, "dim": dim, "delay": delay, "theiler": theiler, "range": s.range, "r": s.r, "pairs": s.pairs, "slope": s.slope, "dimension": p.as_ref().map(|p| p.dimension), "spread": p.as_ref().map(|p| p.spread), "scales": p.as_ref().map(|p| [p.scales.0, p.scales.1])}),
        table,
        figure: Some(figure),
    })
}

/// False nearest neighbours of `x` (TISEAN false_nearest's table) and the dimension chosen.
pub fn fnn(x: &[f64], name: &str, p: &false_nn::FnnParams) -> Result<Report, AnalysisError> {
    let f = false_nn::false_nearest(x, p)?;
    let mut table = String::new();
    for r in &f.fractions {
        let _ = writeln!(
            table,
            "{} {:e} {:e} {:e}",
            r.dim, r.fraction, r.mean_distance, r.rms_distance
        );
    }
    let curve =
        |rows: &[false_nn::FnnRow]| rows.iter().map(|r| (r.dim as f64, r.fraction)).collect();
    let figure = Figure::new(
        &format!("False nearest neighbours of {name}"),
        "embedding dimension m",
        "fraction of false neighbours",
    )
    .line(&format!("R = {}", p.ratio), curve(&f.fractions))
    .line(
        &format!("R = {}", p.dimension_ratio),
        curve(&f.dimension_fractions),
    );
    let dimension = f
        .dimension
        .map_or("none found up to -M".into(), |d| d.to_string());
    let human = format!(
        "false nearest neighbours of {name} (τ = {}, R = {}; m fraction <d> sqrt<d²>):\n{table}embedding dimension: {dimension} ({})\n",
        p.delay, p.ratio, f.rule
    );
    Ok(Report {
        human,
        json: json!({"column": name, "dimension": f.dimension, "rule": f.rule, "fractions": f.fractions, "dimension_fractions": f.dimension_fractions}),
        table,
        figure: Some(figure),
    })
}

/// Kantz's S(Δn) curves of `x` (TISEAN lyap_k's blocks), the fitted exponent and its verdict;
/// per second as well when the sampling interval `dt_s` is known.
pub fn lyapunov(
    x: &[f64],
    name: &str,
    p: &kantz::KantzParams,
    dt_s: Option<f64>,
) -> Result<Report, AnalysisError> {
    let curves = kantz::kantz_curves(x, p)?;
    let f = kantz::fit(&curves);
    let mut table = String::new();
    for c in &curves {
        let _ = writeln!(table, "#epsilon= {:e}  dim= {}", c.eps, c.dim);
        for (k, (s, n)) in c.s.iter().zip(&c.count).enumerate() {
            if *n > 0 {
                let _ = writeln!(table, "{k} {s:e} {n}");
            }
        }
        table.push('\n');
    }
    let mut figure = Figure::new(&format!("Kantz S(Δn) of {name}"), "Δn (samples)", "S(Δn)");
    for c in &curves {
        figure = figure.line(
            &format!("ε={:.2e} m={}", c.eps, c.dim),
            c.s.iter()
                .enumerate()
                .map(|(k, s)| (k as f64, *s))
                .collect(),
        );
    }
    let per_second = f.lambda_per_sample.zip(dt_s).map(|(l, d)| l / d);
    let mut human = format!(
        "Kantz exponent of {name}: {} ({})\n",
        f.verdict.describe(),
        f.reason
    );
    if let (Some(lam), Some(u)) = (f.lambda_per_sample, f.uncertainty_per_sample) {
        let seconds = per_second.map_or(String::new(), |s| {
            format!(" = {s:.4} ± {:.4} per second", u / dt_s.unwrap_or(1.0))
        });
        let _ = writeln!(human, "  λ = {lam:.5} ± {u:.5} per sample{seconds}");
    }
    for c in &f.curves {
        let _ = writeln!(
            human,
            "  ε = {:.3e} m = {}: region {:?}, slope {:.5}/sample, rise {:.2} nats",
            c.eps, c.dim, c.region, c.slope_per_sample, c.rise
        );
    }
    Ok(Report {
        human,
        json: json!({"column": name, "verdict": f.verdict, "reason": f.reason, "lambda_per_sample": f.lambda_per_sample, "lambda_per_second": per_second, "uncertainty_per_sample": f.uncertainty_per_sample, "curves": f.curves}),
        table,
        figure: Some(figure),
    })
}

/// Paper eq. 4 fitted to the response `x_m` at `f_hz`: M_eff alone (K, U, C fixed), then
/// (M_eff, C_eff) jointly; the figure draws the data and both fits.
pub fn frf_fit(
    f_hz: &[f64],
    x_m: &[f64],
    model: &frf::FrfModel,
    weighting: frf::Weighting,
) -> Result<Report, AnalysisError> {
    let one = frf::fit(f_hz, x_m, model, frf::FitMode::MassOnly, weighting)?;
    let two = frf::fit(f_hz, x_m, model, frf::FitMode::MassAndDamping, weighting);
    let lo = f_hz.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = f_hz.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let grid: Vec<f64> = (0..400)
        .map(|k| lo + (hi - lo) * k as f64 / 399.0)
        .collect();
    let curve = |m: f64, c: f64| {
        grid.iter()
            .map(|&fi| {
                (
                    fi,
                    frf::response(model, m, c, 2.0 * std::f64::consts::PI * fi),
                )
            })
            .collect()
    };
    let mut figure = Figure::new("Frequency response: data and eq. 4 fits", "f (Hz)", "X (m)")
        .scatter(
            "data",
            f_hz.iter().cloned().zip(x_m.iter().cloned()).collect(),
        )
        .line(
            &format!("M_eff = {:.4} kg (C fixed)", one.m_eff),
            curve(one.m_eff, model.damping),
        );
    if let Ok(t) = &two {
        figure = figure.line(
            &format!("M_eff = {:.4}, C_eff = {:.3}", t.m_eff, t.c_eff),
            curve(t.m_eff, t.c_eff),
        );
    }
    figure.log_y = true;
    let weighting_name = match weighting {
        frf::Weighting::Relative => "relative",
        frf::Weighting::Absolute => "absolute",
    };
    let frf::FrfModel {
        stiffness,
        base_amplitude,
        damping,
    } = *model;
    let mut human = format!(
        "FRF fit of eq. 4 to {} points ({weighting_name} residuals):\n  M_eff = {:.5} ± {:.5} kg with K = {stiffness}, U = {base_amplitude}, C = {damping} fixed (rms residual {:.3e})\n",
        f_hz.len(),
        one.m_eff,
        one.m_eff_se,
        one.residual_rms
    );
    let two_json = match &two {
        Ok(t) => {
            let _ = writeln!(human, "  M_eff = {:.5} ± {:.5} kg, C_eff = {:.4} ± {:.4} N s/m jointly (rms residual {:.3e}, condition {:.1e})", t.m_eff, t.m_eff_se, t.c_eff, t.c_eff_se, t.residual_rms, t.condition);
            json!(t)
        }
        Err(err) => {
            let _ = writeln!(human, "  (M_eff, C_eff) jointly: {err}");
            json!({"error": err.to_string()})
        }
    };
    let joint = two.as_ref().ok();
    let mut table = String::from("f_hz,x_m,x_mass_only_m,x_mass_and_damping_m\n");
    for (&f, &x) in f_hz.iter().zip(x_m) {
        let w = 2.0 * std::f64::consts::PI * f;
        let fit_one = frf::response(model, one.m_eff, damping, w);
        let fit_two = joint.map_or(String::new(), |t| {
            frf::response(model, t.m_eff, t.c_eff, w).to_string()
        });
        let _ = writeln!(table, "{f},{x},{fit_one},{fit_two}");
    }
    Ok(Report {
        human,
        json: json!({"m_eff": one.m_eff, "m_eff_se": one.m_eff_se, "mass_only": one, "c_eff": joint.map(|t| t.c_eff), "c_eff_se": joint.map(|t| t.c_eff_se), "mass_and_damping": two_json}),
        table,
        figure: Some(figure),
    })
}

/// The steady-state amplitude of `x` (at times `t`) at the known frequency `frequency_hz`:
/// half peak-to-peak and the first harmonic. A number, not a curve: its table is the one row
/// of the fit, and it has no figure.
pub fn amplitude(
    t: &[f64],
    x: &[f64],
    name: &str,
    frequency_hz: f64,
) -> Result<Report, AnalysisError> {
    let a = amp::amplitude(t, x, 2.0 * std::f64::consts::PI * frequency_hz)?;
    let human = format!(
        "amplitude of {name} at {frequency_hz} Hz: half peak-to-peak {:.6e}, first harmonic {:.6e} (phase {:.4} rad, mean {:.6e}, residual rms {:.3e})\n",
        a.half_peak_to_peak, a.first_harmonic, a.phase_rad, a.mean, a.residual_rms
    );
    let table = format!(
        "f_hz,half_peak_to_peak,first_harmonic,phase_rad,mean,residual_rms\n{frequency_hz},{},{},{},{},{}\n",
        a.half_peak_to_peak, a.first_harmonic, a.phase_rad, a.mean, a.residual_rms
    );
    Ok(Report {
        human,
        json: json!(a),
        table,
        figure: None,
    })
}

/// The regime of `x` (at times `t`, with velocity `v` or x's differences) driven at
/// `forcing_hz`, by the sweep's rule ([`crate::analysis::regime`]) on the window from the
/// period boundary nearest `transient_s`: the section, the spectrum's peaks and Kantz's
/// exponent, read as the sweep reads a run's z_com, and steadiness judged on x's first
/// harmonic. A verdict, not a curve: its table is one row, and it has no figure.
pub fn regime(
    t: &[f64],
    x: &[f64],
    v: Option<&[f64]>,
    name: &str,
    forcing_hz: f64,
    transient_s: f64,
) -> Result<Report, AnalysisError> {
    use crate::analysis::response::{analyse, RunSeries, Setting};
    if !(transient_s.is_finite() && transient_s >= 0.0) {
        return Err(AnalysisError::Input(format!(
            "--transient {transient_s} must be a finite number ≥ 0 (seconds)"
        )));
    }
    let setting = Setting {
        frequency_hz: forcing_hz,
        transient_s,
        // Only the loss factor reads it, and a series from elsewhere has none to report.
        stiffness_n_m: 1.0,
    };
    let r = analyse(&RunSeries::of_one(t, x, v), &setting)?;
    let human = format!(
        "regime of {name} at f = {forcing_hz} Hz, {:.1} periods from t = {:.4} s: {}\n  evidence: {}\n",
        r.periods_analysed, r.window_s.0, r.regime, r.evidence
    );
    let mut w = csv::Writer::from_writer(Vec::new());
    let cell = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
    let rows = [
        [
            "f_hz",
            "t_from_s",
            "t_to_s",
            "periods",
            "regime",
            "steady",
            "steady_change",
            "section_points",
            "peaks",
            "mi_delay_periods",
            "fnn_dimension",
            "mle_per_s",
            "mle_uncertainty_per_s",
            "evidence",
        ]
        .map(String::from),
        [
            forcing_hz.to_string(),
            r.window_s.0.to_string(),
            r.window_s.1.to_string(),
            r.periods_analysed.to_string(),
            r.regime.to_string(),
            r.steady.to_string(),
            cell(r.steady_change),
            r.section_points.to_string(),
            r.peaks.len().to_string(),
            cell(r.mi_delay_periods),
            r.fnn_dimension.map_or(String::new(), |d| d.to_string()),
            cell(r.mle_per_s),
            cell(r.mle_uncertainty_per_s),
            r.evidence.clone(),
        ],
    ];
    for row in &rows {
        w.write_record(row).expect("a CSV row writes to memory");
    }
    let table = String::from_utf8(w.into_inner().expect("a CSV writer flushes to memory"))
        .expect("the cells are text");
    Ok(Report {
        human,
        json: json!({
            "column": name, "frequency_hz": forcing_hz, "window_s": r.window_s,
            "periods_analysed": r.periods_analysed, "regime": r.regime, "evidence": r.evidence,
            "steady": r.steady, "steady_change": r.steady_change, "section": r.section,
            "section_points": r.section_points, "section_phase": r.section_phase,
            "section_every_periods": r.section_every_periods, "peaks": r.peaks,
            "mi_delay_periods": r.mi_delay_periods, "fnn_dimension": r.fnn_dimension,
            "mle_verdict": r.mle_verdict, "mle_per_s": r.mle_per_s,
            "mle_uncertainty_per_s": r.mle_uncertainty_per_s,
        }),
        table,
        figure: None,
    })
}

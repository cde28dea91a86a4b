//! `pdamp analyze <method> FILE`: the analysis core on a CSV or TISEAN-style column. Options
//! are named as TISEAN's where they exist (SPEC §5); `--json` for machines, `--csv` for the
//! curve, `--plot` for a picture.

use crate::analysis::{amplitude, embed, fnn, frf, lyapunov, mutual, poincare, spectrum};
use crate::io::plot::Figure;
use crate::io::series::{Column, Table};
use crate::study::windows::{self, Band};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    method: Method,
}

#[derive(clap::Args, Clone)]
struct Input {
    /// Data file: CSV with or without a header, or whitespace-separated columns.
    file: PathBuf,
    /// Column to analyse: a header name or a 1-based index [default: z_com if present, else 1].
    #[arg(short = 'c', long)]
    column: Option<String>,
    /// Use only rows from this 0-based data row on (e.g. to drop a transient).
    #[arg(long, default_value_t = 0)]
    skip: usize,
    /// Print a JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Write the curve (or points) as CSV to this path.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the result to this path (.svg or .png).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum Method {
    /// Amplitude spectrum (Hann window) and its peaks named against the forcing.
    Spectrum {
        #[command(flatten)]
        input: Input,
        /// Sampling interval, s [default: from a `t` column].
        #[arg(long)]
        dt: Option<f64>,
        /// Forcing frequency, Hz, to name the peaks (harmonic, sub-harmonic, incommensurate).
        #[arg(long)]
        freq: Option<f64>,
        /// Window: hann or rectangular.
        #[arg(long, default_value = "hann", value_parser = ["hann", "rectangular"])]
        window: String,
        /// List peaks above this fraction of the largest.
        #[arg(long, default_value_t = 0.05)]
        min_peak: f64,
    },
    /// Stroboscopic Poincaré section at period 1/f and its verdict (period-k, torus, cloud).
    Poincare {
        #[command(flatten)]
        input: Input,
        /// Forcing frequency f, Hz (section period T = 1/f).
        #[arg(long)]
        freq: f64,
        /// Time column (name or index).
        #[arg(long, default_value = "t")]
        time_column: String,
        /// Velocity column for Hermite interpolation (e.g. v_com); linear without it.
        #[arg(long)]
        velocity_column: Option<String>,
        /// Section phase: first section time t0, s.
        #[arg(long, default_value_t = 0.0)]
        t0: f64,
        /// Periodicity tolerance, fraction of the trajectory's range.
        #[arg(long, default_value_t = 0.01)]
        tol: f64,
    },
    /// Delay vectors (m, τ) and their 2-D projection.
    Embed {
        #[command(flatten)]
        input: Input,
        /// Embedding dimension m (minimum, for fnn and lyapunov; TISEAN -m).
        #[arg(short = 'm', long = "dim", default_value_t = 3)]
        dim: usize,
        /// Delay τ in samples (TISEAN -d).
        #[arg(short = 'd', long = "delay", default_value_t = 1)]
        delay: usize,
    },
    /// Time-delayed mutual information (TISEAN mutual) and its first minimum.
    Mutual {
        #[command(flatten)]
        input: Input,
        /// Number of equal boxes over the data range (TISEAN -b).
        #[arg(short = 'b', long = "bins", default_value_t = 16)]
        bins: usize,
        /// Largest delay τ (TISEAN -D).
        #[arg(short = 'D', long = "max-delay", default_value_t = 20)]
        max_delay: usize,
    },
    /// False nearest neighbours (TISEAN false_nearest) and the chosen dimension.
    Fnn {
        #[command(flatten)]
        input: Input,
        /// Embedding dimension m (minimum, for fnn and lyapunov; TISEAN -m).
        #[arg(short = 'm', long = "dim", default_value_t = 1)]
        dim: usize,
        /// Largest embedding dimension M (TISEAN -M).
        #[arg(short = 'M', long = "max-dim", default_value_t = 5)]
        max_dim: usize,
        /// Delay τ in samples (TISEAN -d).
        #[arg(short = 'd', long = "delay", default_value_t = 1)]
        delay: usize,
        /// Escape ratio R of the table (TISEAN -f).
        #[arg(short = 'f', long = "ratio", default_value_t = 2.0)]
        ratio: f64,
        /// Theiler window: neighbours closer in time than this are excluded (TISEAN -t).
        #[arg(short = 't', long = "theiler", default_value_t = 0)]
        theiler: usize,
        /// Escape ratio of the table the dimension is chosen from (Kennel's R_tol).
        #[arg(long, default_value_t = 10.0)]
        dim_ratio: f64,
        /// The dimension is the first m with a fraction below this (at --dim-ratio).
        #[arg(long, default_value_t = 0.01)]
        threshold: f64,
        /// Also apply Kennel et al.'s second criterion (relative to the attractor size).
        #[arg(long)]
        kennel: bool,
        /// Threads; the tables are the same bits for any number [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Kantz maximal Lyapunov exponent (TISEAN lyap_k), fitted, with a verdict.
    Lyapunov {
        #[command(flatten)]
        input: Input,
        /// Embedding dimension m (minimum, for fnn and lyapunov; TISEAN -m).
        #[arg(short = 'm', long = "dim", default_value_t = 2)]
        dim: usize,
        /// Largest embedding dimension M (TISEAN -M).
        #[arg(short = 'M', long = "max-dim", default_value_t = 2)]
        max_dim: usize,
        /// Delay τ in samples (TISEAN -d).
        #[arg(short = 'd', long = "delay", default_value_t = 1)]
        delay: usize,
        /// Smallest ε, data units [default: range/1000].
        #[arg(short = 'r', long = "eps-min")]
        eps_min: Option<f64>,
        /// Largest ε, data units [default: range/100].
        #[arg(short = 'R', long = "eps-max")]
        eps_max: Option<f64>,
        /// Number of ε values (log-spaced; TISEAN -#).
        #[arg(long = "eps-count", default_value_t = 5)]
        eps_count: usize,
        /// S_max: largest Δn.
        #[arg(short = 's', long = "steps", default_value_t = 50)]
        steps: usize,
        /// Theiler window: neighbours closer in time than this are excluded (TISEAN -t).
        #[arg(short = 't', long = "theiler", default_value_t = 0)]
        theiler: usize,
        /// Number of reference points [default: all].
        #[arg(short = 'n', long = "reference")]
        reference: Option<usize>,
        /// Sampling interval, s, for λ per second [default: from a `t` column].
        #[arg(long)]
        dt: Option<f64>,
        /// Threads; the curves are the same bits for any number [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Fit paper eq. 4 to (f, X): M_eff (K, U, C fixed) and (M_eff, C_eff).
    FrfFit {
        #[command(flatten)]
        input: Input,
        /// Frequency column, Hz.
        #[arg(long, default_value = "f_hz")]
        freq_column: String,
        /// Spring K, N/m (fixed).
        #[arg(short = 'K', long, default_value_t = 21_500.0)]
        stiffness: f64,
        /// Base amplitude U, m (fixed).
        #[arg(short = 'U', long, default_value_t = 0.0045)]
        base_amplitude: f64,
        /// Damper C, N s/m (fixed in the M_eff-only fit, the start of the joint one).
        #[arg(short = 'C', long, default_value_t = 7.6)]
        damping: f64,
        /// Residuals: relative (default; X spans decades) or absolute.
        #[arg(long, default_value = "relative", value_parser = ["relative", "absolute"])]
        weighting: String,
    },
    /// Steady-state amplitude at a known frequency: half peak-to-peak and first harmonic.
    Amplitude {
        #[command(flatten)]
        input: Input,
        /// The known frequency, Hz.
        #[arg(long)]
        freq: f64,
        /// Time column (name or index).
        #[arg(long, default_value = "t")]
        time_column: String,
    },
    /// A run's record window by window: the largest z_com peaks in a band, the box's half
    /// peak-to-peak and the floor impacts a period, in each window after the transient.
    Windows {
        /// Run directories holding a record (record.json, record-periods.csv).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Window length, s.
        #[arg(long, default_value_t = 10.0)]
        window: f64,
        /// Windows starting before this time are left out, s (the long runs' transient).
        #[arg(long, default_value_t = 10.0)]
        transient: f64,
        /// The band of the peaks: LO,HI in Hz (4.0,4.7) or as multiples of f (0.3f,0.7f).
        #[arg(long, default_value = "0.3f,0.7f")]
        band: String,
        /// How many peaks a window.
        #[arg(long, default_value_t = 2)]
        peaks: usize,
    },
    /// A run's record window by window in two states: A where z_com's largest amplitude in
    /// --band is above --above, B where it is below --below; then the periods of each state
    /// after the transient, averaged.
    States {
        /// Run directories holding a record (record.json, record-periods.csv).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Window length, s.
        #[arg(long, default_value_t = 5.0)]
        window: f64,
        /// Periods and windows starting before this time are not averaged, s.
        #[arg(long, default_value_t = 10.0)]
        transient: f64,
        /// The band that tells the state: LO,HI in Hz (4.0,4.7) or as multiples of f.
        #[arg(long)]
        band: String,
        /// A second band whose amplitude is reported beside it.
        #[arg(long)]
        other: String,
        /// A window is in A when its amplitude in --band is above this, m.
        #[arg(long)]
        above: f64,
        /// A window is in B when its amplitude in --band is below this, m.
        #[arg(long)]
        below: f64,
    },
}

struct Loaded {
    table: Table,
    values: Vec<f64>,
    name: String,
}

fn load(input: &Input) -> Result<Loaded, String> {
    let text = std::fs::read_to_string(&input.file)
        .map_err(|e| format!("cannot read {}: {e}", input.file.display()))?;
    let table = Table::parse(&text).map_err(|e| format!("{}: {e}", input.file.display()))?;
    let column = match &input.column {
        Some(c) => Column::parse(c),
        None if table
            .header
            .as_ref()
            .is_some_and(|h| h.iter().any(|c| c == "z_com")) =>
        {
            Column::Name("z_com".into())
        }
        None => Column::Index(1),
    };
    let name = match &column {
        Column::Name(n) => n.clone(),
        Column::Index(i) => format!("column {i}"),
    };
    let values = skip(
        table
            .column(&column)
            .map_err(|e| format!("{}: {e}", input.file.display()))?,
        input.skip,
        &input.file,
    )?;
    Ok(Loaded {
        table,
        values,
        name,
    })
}

fn skip(v: Vec<f64>, n: usize, file: &std::path::Path) -> Result<Vec<f64>, String> {
    if n >= v.len() {
        return Err(format!(
            "{}: --skip {n} leaves no rows (the column has {})",
            file.display(),
            v.len()
        ));
    }
    Ok(v[n..].to_vec())
}

fn other_column(l: &Loaded, input: &Input, name: &str) -> Result<Vec<f64>, String> {
    let v = l
        .table
        .column(&Column::parse(name))
        .map_err(|e| format!("{}: {e}", input.file.display()))?;
    skip(v, input.skip, &input.file)
}

/// The sampling interval: --dt, else the mean step of a `t` column.
fn sampling(l: &Loaded, input: &Input, dt: Option<f64>) -> Result<f64, String> {
    if let Some(d) = dt {
        return Ok(d);
    }
    let t = other_column(l, input, "t")
        .map_err(|e| format!("{e}; give the sampling interval with --dt"))?;
    if t.len() < 2 || !(t[t.len() - 1] > t[0]) {
        return Err("the `t` column does not increase; give --dt".into());
    }
    Ok((t[t.len() - 1] - t[0]) / (t.len() - 1) as f64)
}

fn write_csv(path: &Option<PathBuf>, text: String) -> Result<(), String> {
    if let Some(p) = path {
        std::fs::write(p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    Ok(())
}

fn plot(path: &Option<PathBuf>, fig: impl FnOnce() -> Figure) -> Result<(), String> {
    match path {
        Some(p) => fig().save(p),
        None => Ok(()),
    }
}

fn emit(json_mode: bool, value: serde_json::Value, human: String) {
    if json_mode {
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("serialises")
        );
    } else {
        print!("{human}");
    }
}

pub fn main(a: Args) -> Result<i32, String> {
    let e = |e: crate::analysis::AnalysisError| e.to_string();
    match a.method {
        Method::Windows {
            runs,
            window,
            transient,
            band,
            peaks,
        } => {
            let band = Band::parse(&band).map_err(|e| format!("--band: {e}"))?;
            for dir in &runs {
                let rec = crate::io::record::read(dir)?;
                let rows = windows::windows(&rec, window, transient, &band, peaks)
                    .map_err(|e| format!("{}: {e}", dir.display()))?;
                println!(
                    "{}",
                    windows::windows_table(&dir.display().to_string(), &rec, &band, &rows)
                );
            }
        }
        Method::States {
            runs,
            window,
            transient,
            band,
            other,
            above,
            below,
        } => {
            let rule = windows::StateRule {
                band: Band::parse(&band).map_err(|e| format!("--band: {e}"))?,
                other: Band::parse(&other).map_err(|e| format!("--other: {e}"))?,
                above,
                below,
            };
            for dir in &runs {
                let rec = crate::io::record::read(dir)?;
                let (ws, means) = windows::states(&rec, window, transient, &rule)
                    .map_err(|e| format!("{}: {e}", dir.display()))?;
                let name = format!("{} (f = {} Hz)", dir.display(), rec.frequency_hz);
                println!(
                    "{}",
                    windows::states_table(&name, &rule, transient, &ws, &means)
                );
            }
        }
        Method::Spectrum {
            input,
            dt,
            freq,
            window,
            min_peak,
        } => {
            let l = load(&input)?;
            let dt = sampling(&l, &input, dt)?;
            let w = if window == "hann" {
                spectrum::Window::Hann
            } else {
                spectrum::Window::Rectangular
            };
            let s = spectrum::spectrum(&l.values, dt, w, freq, min_peak).map_err(e)?;
            let mut csv = String::from("f_hz,amplitude\n");
            for (f, v) in s.frequency_hz.iter().zip(&s.amplitude) {
                let _ = writeln!(csv, "{f},{v}");
            }
            write_csv(&input.csv, csv)?;
            plot(&input.plot, || {
                let mut f = Figure::new(
                    &format!("Amplitude spectrum of {}", l.name),
                    "frequency (Hz)",
                    "amplitude",
                );
                f.log_y = true;
                f.line(
                    &l.name,
                    s.frequency_hz
                        .iter()
                        .cloned()
                        .zip(s.amplitude.iter().cloned())
                        .skip(1)
                        .collect(),
                )
            })?;
            let mut h = format!(
                "spectrum of {} ({} points, dt = {dt:e} s): resolution {:.4} Hz, {} window\n",
                l.name,
                l.values.len(),
                s.resolution_hz,
                window
            );
            for p in s.peaks.iter().take(12) {
                let _ = writeln!(
                    h,
                    "  {:10.4} Hz  amplitude {:.4e}  {}",
                    p.frequency_hz,
                    p.amplitude,
                    serde_json::to_value(&p.kind)
                        .ok()
                        .and_then(|v| v["kind"].as_str().map(String::from))
                        .unwrap_or_default()
                );
            }
            emit(
                input.json,
                json!({"column": l.name, "dt_s": dt, "resolution_hz": s.resolution_hz, "peaks": s.peaks}),
                h,
            );
        }
        Method::Poincare {
            input,
            freq,
            time_column,
            velocity_column,
            t0,
            tol,
        } => {
            let l = load(&input)?;
            let t = other_column(&l, &input, &time_column)?;
            let v = velocity_column
                .as_deref()
                .map(|c| other_column(&l, &input, c))
                .transpose()?;
            if !(freq.is_finite() && freq > 0.0) {
                return Err(format!("--freq {freq} must be a finite number > 0"));
            }
            let s =
                poincare::section(&t, &l.values, v.as_deref(), 1.0 / freq, t0, tol).map_err(e)?;
            let mut csv = String::from("t,z,z_dot,z_next\n");
            for k in 0..s.z.len() {
                let _ = writeln!(
                    csv,
                    "{},{},{},{}",
                    s.t[k],
                    s.z[k],
                    s.z_dot[k],
                    s.z.get(k + 1).map_or(String::new(), |z| z.to_string())
                );
            }
            write_csv(&input.csv, csv)?;
            plot(&input.plot, || {
                Figure::new(
                    &format!("Poincaré section at f = {freq} Hz"),
                    &l.name,
                    "velocity",
                )
                .scatter(
                    "section",
                    s.z.iter().cloned().zip(s.z_dot.iter().cloned()).collect(),
                )
            })?;
            let return_map: Vec<[f64; 2]> = s.z.windows(2).map(|w| [w[0], w[1]]).collect();
            let h = format!("Poincaré section of {} at T = 1/{freq} s: {} points; {:?}; interpolation error ≤ {:.2e}\n", l.name, s.z.len(), s.verdict, s.interpolation_error);
            emit(
                input.json,
                json!({"column": l.name, "points": s.z.len(), "verdict": s.verdict, "interpolation_error": s.interpolation_error, "z": s.z, "z_dot": s.z_dot, "return_map": return_map}),
                h,
            );
        }
        Method::Embed { input, dim, delay } => {
            let l = load(&input)?;
            let v = embed::delay_vectors(&l.values, dim, delay).map_err(e)?;
            let mut csv = (0..dim)
                .map(|k| format!("x{k}"))
                .collect::<Vec<_>>()
                .join(",")
                + "\n";
            for row in &v {
                csv.push_str(
                    &row.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(","),
                );
                csv.push('\n');
            }
            write_csv(&input.csv, csv)?;
            plot(&input.plot, || {
                // 2-D: (x_n, x_{n+τ}); 3-D: an oblique projection of (x_n, x_{n+τ}, x_{n+2τ}).
                let pts = v
                    .iter()
                    .map(|r| {
                        if dim >= 3 {
                            (r[0] + 0.5 * r[2], r[1] + 0.35 * r[2])
                        } else if dim == 2 {
                            (r[0], r[1])
                        } else {
                            (r[0], 0.0)
                        }
                    })
                    .collect();
                Figure::new(
                    &format!("Delay embedding of {}, m = {dim}, τ = {delay}", l.name),
                    if dim >= 3 {
                        "x(n) + 0.5 x(n+2τ)"
                    } else {
                        "x(n)"
                    },
                    if dim >= 3 {
                        "x(n+τ) + 0.35 x(n+2τ)"
                    } else {
                        "x(n+τ)"
                    },
                )
                .line("attractor", pts)
            })?;
            emit(
                input.json,
                json!({"column": l.name, "dim": dim, "delay": delay, "vectors": v.len()}),
                format!(
                    "{} delay vectors of dimension {dim}, delay {delay} from {}\n",
                    v.len(),
                    l.name
                ),
            );
        }
        Method::Mutual {
            input,
            bins,
            max_delay,
        } => {
            let l = load(&input)?;
            let m = mutual::mutual(&l.values, bins, max_delay).map_err(e)?;
            let mut rows = format!("#shannon= {:e}\n", m.shannon);
            for (t, i) in m.curve.iter().enumerate() {
                let _ = writeln!(rows, "{t} {i:e}");
            }
            write_csv(&input.csv, rows.clone())?;
            plot(&input.plot, || {
                Figure::new(
                    &format!("Mutual information of {}", l.name),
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
                )
            })?;
            let first = match m.first_minimum {
                Some(t) => format!("first minimum at τ = {t}"),
                None => format!("warning: no minimum up to τ = {max_delay}; raise -D"),
            };
            emit(
                input.json,
                json!({"column": l.name, "bins": bins, "shannon": m.shannon, "first_minimum": m.first_minimum, "curve": m.curve}),
                format!(
                    "mutual information of {} ({bins} boxes): {first}\n{rows}",
                    l.name
                ),
            );
        }
        Method::Fnn {
            input,
            dim,
            max_dim,
            delay,
            ratio,
            theiler,
            dim_ratio,
            threshold,
            kennel,
            threads,
        } => {
            let l = load(&input)?;
            let p = fnn::FnnParams {
                min_dim: dim,
                max_dim,
                delay,
                ratio,
                theiler,
                kennel_second: kennel,
                attractor_ratio: 2.0,
                dimension_ratio: dim_ratio,
                threshold,
                threads: threads.unwrap_or_else(all_cores),
            };
            let f = fnn::false_nearest(&l.values, &p).map_err(e)?;
            let mut rows = String::new();
            for r in &f.fractions {
                let _ = writeln!(
                    rows,
                    "{} {:e} {:e} {:e}",
                    r.dim, r.fraction, r.mean_distance, r.rms_distance
                );
            }
            write_csv(&input.csv, rows.clone())?;
            plot(&input.plot, || {
                Figure::new(
                    &format!("False nearest neighbours of {}", l.name),
                    "embedding dimension m",
                    "fraction of false neighbours",
                )
                .line(
                    &format!("R = {ratio}"),
                    f.fractions
                        .iter()
                        .map(|r| (r.dim as f64, r.fraction))
                        .collect(),
                )
                .line(
                    &format!("R = {dim_ratio}"),
                    f.dimension_fractions
                        .iter()
                        .map(|r| (r.dim as f64, r.fraction))
                        .collect(),
                )
            })?;
            let dimension = f
                .dimension
                .map_or("none found up to -M".into(), |d| d.to_string());
            emit(input.json, json!({"column": l.name, "dimension": f.dimension, "rule": f.rule, "fractions": f.fractions, "dimension_fractions": f.dimension_fractions}), format!("false nearest neighbours of {} (τ = {delay}, R = {ratio}; m fraction <d> sqrt<d²>):\n{rows}embedding dimension: {dimension} ({})\n", l.name, f.rule));
        }
        Method::Lyapunov {
            input,
            dim,
            max_dim,
            delay,
            eps_min,
            eps_max,
            eps_count,
            steps,
            theiler,
            reference,
            dt,
            threads,
        } => {
            let l = load(&input)?;
            let dt_s = sampling(&l, &input, dt).ok();
            let p = lyapunov::KantzParams {
                min_dim: dim,
                max_dim,
                delay,
                eps_min,
                eps_max,
                eps_count,
                steps,
                theiler,
                reference_points: reference,
                threads: threads.unwrap_or_else(all_cores),
            };
            let curves = lyapunov::kantz_curves(&l.values, &p).map_err(e)?;
            let f = lyapunov::fit(&curves);
            let mut blocks = String::new();
            for c in &curves {
                let _ = writeln!(blocks, "#epsilon= {:e}  dim= {}", c.eps, c.dim);
                for (k, (s, n)) in c.s.iter().zip(&c.count).enumerate() {
                    if *n > 0 {
                        let _ = writeln!(blocks, "{k} {s:e} {n}");
                    }
                }
                blocks.push('\n');
            }
            write_csv(&input.csv, blocks)?;
            plot(&input.plot, || {
                let mut fig = Figure::new(
                    &format!("Kantz S(Δn) of {}", l.name),
                    "Δn (samples)",
                    "S(Δn)",
                );
                for c in &curves {
                    fig = fig.line(
                        &format!("ε={:.2e} m={}", c.eps, c.dim),
                        c.s.iter()
                            .enumerate()
                            .map(|(k, s)| (k as f64, *s))
                            .collect(),
                    );
                }
                fig
            })?;
            let per_second = match (f.lambda_per_sample, dt_s) {
                (Some(l), Some(d)) => Some(l / d),
                _ => None,
            };
            let mut h = format!(
                "Kantz exponent of {}: {} ({})\n",
                l.name,
                f.verdict.describe(),
                f.reason
            );
            if let (Some(lam), Some(u)) = (f.lambda_per_sample, f.uncertainty_per_sample) {
                let _ = writeln!(
                    h,
                    "  λ = {lam:.5} ± {u:.5} per sample{}",
                    per_second.map_or(String::new(), |s| format!(
                        " = {s:.4} ± {:.4} per second",
                        u / dt_s.unwrap_or(1.0)
                    ))
                );
            }
            for c in &f.curves {
                let _ = writeln!(
                    h,
                    "  ε = {:.3e} m = {}: region {:?}, slope {:.5}/sample, rise {:.2} nats",
                    c.eps, c.dim, c.region, c.slope_per_sample, c.rise
                );
            }
            emit(
                input.json,
                json!({"column": l.name, "verdict": f.verdict, "reason": f.reason, "lambda_per_sample": f.lambda_per_sample, "lambda_per_second": per_second, "uncertainty_per_sample": f.uncertainty_per_sample, "curves": f.curves}),
                h,
            );
        }
        Method::FrfFit {
            input,
            freq_column,
            stiffness,
            base_amplitude,
            damping,
            weighting,
        } => {
            let mut input = input;
            if input.column.is_none() {
                input.column = Some("x_m".into());
            }
            let l = load(&input)?;
            let f = other_column(&l, &input, &freq_column)?;
            let model = frf::FrfModel {
                stiffness,
                base_amplitude,
                damping,
            };
            let w = if weighting == "relative" {
                frf::Weighting::Relative
            } else {
                frf::Weighting::Absolute
            };
            let one = frf::fit(&f, &l.values, &model, frf::FitMode::MassOnly, w).map_err(e)?;
            let two = frf::fit(&f, &l.values, &model, frf::FitMode::MassAndDamping, w);
            plot(&input.plot, || {
                let lo = f.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let grid: Vec<f64> = (0..400)
                    .map(|k| lo + (hi - lo) * k as f64 / 399.0)
                    .collect();
                let curve = |m: f64, c: f64| {
                    grid.iter()
                        .map(|&fi| {
                            (
                                fi,
                                frf::response(&model, m, c, 2.0 * std::f64::consts::PI * fi),
                            )
                        })
                        .collect()
                };
                let mut fig =
                    Figure::new("Frequency response: data and eq. 4 fits", "f (Hz)", "X (m)")
                        .scatter(
                            "data",
                            f.iter().cloned().zip(l.values.iter().cloned()).collect(),
                        )
                        .line(
                            &format!("M_eff = {:.4} kg (C fixed)", one.m_eff),
                            curve(one.m_eff, damping),
                        );
                if let Ok(t) = &two {
                    fig = fig.line(
                        &format!("M_eff = {:.4}, C_eff = {:.3}", t.m_eff, t.c_eff),
                        curve(t.m_eff, t.c_eff),
                    );
                }
                fig.log_y = true;
                fig
            })?;
            let mut h = format!("FRF fit of eq. 4 to {} points ({weighting} residuals):\n  M_eff = {:.5} ± {:.5} kg with K = {stiffness}, U = {base_amplitude}, C = {damping} fixed (rms residual {:.3e})\n", f.len(), one.m_eff, one.m_eff_se, one.residual_rms);
            match &two {
                Ok(t) => {
                    let _ = writeln!(h, "  M_eff = {:.5} ± {:.5} kg, C_eff = {:.4} ± {:.4} N s/m jointly (rms residual {:.3e}, condition {:.1e})", t.m_eff, t.m_eff_se, t.c_eff, t.c_eff_se, t.residual_rms, t.condition);
                }
                Err(err) => {
                    let _ = writeln!(h, "  (M_eff, C_eff) jointly: {err}");
                }
            }
            let two_json = match &two {
                Ok(t) => json!(t),
                Err(err) => json!({"error": err.to_string()}),
            };
            emit(
                input.json,
                json!({"m_eff": one.m_eff, "m_eff_se": one.m_eff_se, "mass_only": one, "c_eff": two.as_ref().ok().map(|t| t.c_eff), "c_eff_se": two.as_ref().ok().map(|t| t.c_eff_se), "mass_and_damping": two_json}),
                h,
            );
        }
        Method::Amplitude {
            input,
            freq,
            time_column,
        } => {
            let l = load(&input)?;
            let t = other_column(&l, &input, &time_column)?;
            let a = amplitude::amplitude(&t, &l.values, 2.0 * std::f64::consts::PI * freq)
                .map_err(e)?;
            emit(input.json, json!(a), format!("amplitude of {} at {freq} Hz: half peak-to-peak {:.6e}, first harmonic {:.6e} (phase {:.4} rad, mean {:.6e}, residual rms {:.3e})\n", l.name, a.half_peak_to_peak, a.first_harmonic, a.phase_rad, a.mean, a.residual_rms));
        }
    }
    Ok(0)
}

/// The default of `--threads`: every core this process may use.
fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

//! `pdamp analyze <method> FILE`: the analysis core on a CSV or TISEAN-style column. Options
//! are named as TISEAN's where they exist (SPEC §5); `--json` for machines, `--csv` for the
//! curve, `--plot` for a picture.

use crate::analysis::{fnn, frf, lyapunov, spectrum};
use crate::io::series::{Column, Table};
use crate::study::analyze;
use crate::study::windows::{self, Band};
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

/// The options of the methods on a sampled trajectory under a known forcing: the section
/// and the regime.
#[derive(clap::Args, Clone)]
struct Driven {
    /// Forcing frequency f, Hz (the section's period is T = 1/f).
    #[arg(long)]
    freq: f64,
    /// Time column (name or index).
    #[arg(long, default_value = "t")]
    time_column: String,
    /// Velocity column (e.g. v_com), for the section's Hermite interpolation [default: none;
    /// poincare then interpolates linearly, regime differences the column].
    #[arg(long)]
    velocity_column: Option<String>,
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
        #[command(flatten)]
        driven: Driven,
        /// Section phase: first section time t0, s.
        #[arg(long, default_value_t = 0.0)]
        t0: f64,
        /// Periodicity tolerance, fraction of the trajectory's range.
        #[arg(long, default_value_t = 0.01)]
        tol: f64,
    },
    /// The correlation sum's local slopes over scales and their plateau (TISEAN's d2 and c2d).
    D2 {
        #[command(flatten)]
        input: Input,
        /// Embedding dimension.
        #[arg(short = 'm', long = "dim", default_value_t = 2)]
        dim: usize,
        /// Delay, samples.
        #[arg(short = 'd', long = "delay", default_value_t = 1)]
        delay: usize,
        /// Theiler window: pairs closer in time than this many samples are left out.
        #[arg(short = 't', long = "theiler", default_value_t = 0)]
        theiler: usize,
        /// Octaves of scales below the series' range.
        #[arg(long, default_value_t = 8)]
        octaves: usize,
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
    /// The regime of a driven series by the sweep's rule (section, spectral peaks, Kantz):
    /// period-k, quasi-periodic, chaotic or undecided, with its evidence. The samples must be
    /// uniform in time.
    Regime {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        driven: Driven,
        /// The window starts at the forcing period nearest to this time, s.
        #[arg(long, default_value_t = 0.0)]
        transient: f64,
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

/// The analysed column, the time column and the velocity column if one is named.
type DrivenColumns = (Loaded, Vec<f64>, Option<Vec<f64>>);

fn load_driven(input: &Input, driven: &Driven) -> Result<DrivenColumns, String> {
    let l = load(input)?;
    let t = other_column(&l, input, &driven.time_column)?;
    let v = driven
        .velocity_column
        .as_deref()
        .map(|c| other_column(&l, input, c))
        .transpose()?;
    Ok((l, t, v))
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

/// Print a report (JSON with `--json`), write its curve to `--csv` and its figure to
/// `--plot`.
fn report(input: &Input, r: analyze::Report) -> Result<(), String> {
    if let Some(p) = &input.csv {
        std::fs::write(p, &r.table).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    if let Some(p) = &input.plot {
        match &r.figure {
            Some(f) => f.save(p)?,
            None => {
                return Err(format!(
                    "--plot {}: this method gives a number, not a curve",
                    p.display()
                ))
            }
        }
    }
    if input.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&r.json).expect("serialises")
        );
    } else {
        print!("{}", r.human);
    }
    Ok(())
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
        } => window_tables(&runs, window, transient, &band, peaks)?,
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
            state_tables(&runs, window, transient, &rule)?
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
            let r = analyze::spectrum(&l.values, &l.name, dt, w, freq, min_peak).map_err(e)?;
            report(&input, r)?;
        }
        Method::Poincare {
            input,
            driven,
            t0,
            tol,
        } => {
            let (l, t, v) = load_driven(&input, &driven)?;
            let freq = driven.freq;
            let r = analyze::poincare(&t, &l.values, v.as_deref(), &l.name, freq, t0, tol)
                .map_err(e)?;
            report(&input, r)?;
        }
        Method::D2 {
            input,
            dim,
            delay,
            theiler,
            octaves,
        } => {
            let l = load(&input)?;
            let r = analyze::correlation(&l.values, &l.name, dim, delay, theiler, octaves)
                .map_err(e)?;
            report(&input, r)?;
        }
        Method::Embed { input, dim, delay } => {
            let l = load(&input)?;
            report(
                &input,
                analyze::embed(&l.values, &l.name, dim, delay).map_err(e)?,
            )?;
        }
        Method::Mutual {
            input,
            bins,
            max_delay,
        } => {
            let l = load(&input)?;
            let r = analyze::mutual(&l.values, &l.name, bins, max_delay).map_err(e)?;
            report(&input, r)?;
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
                dimension_ratio: dim_ratio,
                threshold,
                threads: threads.unwrap_or_else(all_cores),
                ..Default::default()
            };
            report(&input, analyze::fnn(&l.values, &l.name, &p).map_err(e)?)?;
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
            report(
                &input,
                analyze::lyapunov(&l.values, &l.name, &p, dt_s).map_err(e)?,
            )?;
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
            report(
                &input,
                analyze::frf_fit(&f, &l.values, &model, w).map_err(e)?,
            )?;
        }
        Method::Amplitude {
            input,
            freq,
            time_column,
        } => {
            let l = load(&input)?;
            let t = other_column(&l, &input, &time_column)?;
            report(
                &input,
                analyze::amplitude(&t, &l.values, &l.name, freq).map_err(e)?,
            )?;
        }
        Method::Regime {
            input,
            driven,
            transient,
        } => {
            let (l, t, v) = load_driven(&input, &driven)?;
            let freq = driven.freq;
            let r = analyze::regime(&t, &l.values, v.as_deref(), &l.name, freq, transient);
            report(&input, r.map_err(e)?)?;
        }
    }
    Ok(0)
}

/// `pdamp analyze windows`: each run's table.
fn window_tables(
    runs: &[PathBuf],
    window: f64,
    transient: f64,
    band: &str,
    peaks: usize,
) -> Result<(), String> {
    let band = Band::parse(band).map_err(|e| format!("--band: {e}"))?;
    for dir in runs {
        let rec = crate::io::record::read(dir)?;
        let rows = windows::windows(&rec, window, transient, &band, peaks)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let name = dir.display().to_string();
        println!("{}", windows::windows_table(&name, &rec, &band, &rows));
    }
    Ok(())
}

/// `pdamp analyze states`: each run's windows and states.
fn state_tables(
    runs: &[PathBuf],
    window: f64,
    transient: f64,
    rule: &windows::StateRule,
) -> Result<(), String> {
    for dir in runs {
        let rec = crate::io::record::read(dir)?;
        let (ws, means) = windows::states(&rec, window, transient, rule)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let name = format!("{} (f = {} Hz)", dir.display(), rec.frequency_hz);
        println!(
            "{}",
            windows::states_table(&name, rule, transient, &ws, &means)
        );
    }
    Ok(())
}

/// The default of `--threads`: every core this process may use.
fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

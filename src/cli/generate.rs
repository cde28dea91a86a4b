use crate::systems;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// henon, logistic, lorenz, rossler or sine.
    #[arg(value_parser = ["henon", "logistic", "lorenz", "rossler", "sine"])]
    system: String,
    /// Number of samples.
    #[arg(short = 'n', long, default_value_t = 20_000)]
    samples: usize,
    /// Sampling interval for the flows, s (time units).
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    /// Output CSV (t, x) [default: stdout].
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
}

pub fn main(a: Args) -> Result<i32, String> {
    if !(a.dt.is_finite() && a.dt > 0.0) || a.samples == 0 {
        return Err("--dt must be > 0 and -n at least 1".into());
    }
    let (x, dt) = match a.system.as_str() {
        "henon" => (systems::henon(a.samples), 1.0),
        "logistic" => (systems::logistic(a.samples), 1.0),
        "lorenz" => (systems::lorenz_x(a.samples, a.dt), a.dt),
        "rossler" => (systems::rossler_x(a.samples, a.dt), a.dt),
        _ => (systems::sine(a.samples, a.dt, 1.0, 1.0), a.dt),
    };
    let mut s = format!(
        "# pdamp generate {} -n {} --dt {}\nt,x\n",
        a.system, a.samples, a.dt
    );
    for (k, v) in x.iter().enumerate() {
        let _ = writeln!(s, "{},{v}", k as f64 * dt);
    }
    match a.out {
        Some(p) => {
            std::fs::write(&p, s).map_err(|e| format!("cannot write {}: {e}", p.display()))?
        }
        None => print!("{s}"),
    }
    Ok(0)
}

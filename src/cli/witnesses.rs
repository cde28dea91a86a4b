//! `pdamp witnesses`: the 0-1 test and the surrogate test of determinism on run records.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Run directories holding a record (record.json, record-periods.csv).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Start of the window, s (the long runs' is 10).
    #[arg(long, default_value_t = 10.0)]
    pub transient: f64,
}

/// One row a record: its section's spread against the whole motion's, the 0-1 test's K, the
/// local-constant prediction error of the rank-Gaussianised section against the least of 19
/// phase-randomised surrogates', and whether it beat them all (determinism at 5 %).
pub fn main(a: Args) -> Result<i32, String> {
    println!(
        "{:>8} {:>7} {:>10} {:>8} {:>10} {:>10} {:>14}",
        "f (Hz)", "points", "spread", "0-1 K", "pred err", "surr min", "deterministic"
    );
    for dir in &a.runs {
        let w = crate::study::witnesses::of_record(dir, a.transient)?;
        let k = match &w.k {
            Ok(k) => format!("{k:.3}"),
            Err(_) => "const".into(),
        };
        let (e, s, d) = match &w.surrogates {
            Ok(r) => (
                format!("{:.3}", r.data_error),
                format!(
                    "{:.3}",
                    r.surrogate_errors
                        .iter()
                        .cloned()
                        .fold(f64::INFINITY, f64::min)
                ),
                if r.deterministic { "yes (5 %)" } else { "no" }.to_string(),
            ),
            Err(why) => ("—".into(), "—".into(), why.clone()),
        };
        println!(
            "{:>8} {:>7} {:>10.2e} {:>8} {:>10} {:>10} {:>14}",
            w.frequency_hz, w.points, w.section_spread, k, e, s, d
        );
    }
    Ok(0)
}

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
    /// A directory of `pdamp twins` results, one `f-FREQ` (e.g. f-13, f-14.5) a frequency:
    /// adds the twins' growth law and the regime decided on both (analysis::verdict).
    #[arg(long, value_name = "DIR")]
    pub twins: Option<PathBuf>,
}

/// One row a record: its section's spread against the whole motion's, the 0-1 test's K, the
/// local-constant prediction error of the rank-Gaussianised section against the least of 19
/// phase-randomised surrogates', and whether it beat them all (determinism at 5 %).
pub fn main(a: Args) -> Result<i32, String> {
    let mut decisions = Vec::new();
    println!(
        "{:>8} {:>7} {:>10} {:>8} {:>10} {:>10} {:>14}  {:>17}  {:>20}  {:>27}",
        "f (Hz)",
        "points",
        "spread",
        "0-1 K",
        "pred err",
        "surr min",
        "deterministic",
        "D2 (±, scales)",
        "e(1) e(8) growth",
        "return map: λ data/iter, cv"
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
            Err(why) => ("—".into(), "—".into(), why.to_string()),
        };
        let dim = match &w.dimension {
            Ok(Some(p)) => format!(
                "{:.2} ±{:.2} {:.2}-{:.2}",
                p.dimension,
                p.spread / 2.0,
                p.scales.0,
                p.scales.1
            ),
            Ok(None) => "no plateau".into(),
            Err(_) => "—".into(),
        };
        let pred = match &w.prediction {
            Ok(e) => format!(
                "{:.3} {:.3} {}",
                e[0],
                e[e.len() - 1],
                crate::analysis::predictability::growth(e)
                    .map_or("—".into(), |g| format!("{g:+.3}"))
            ),
            Err(_) => "—".into(),
        };
        let map = match &w.return_map {
            Ok(r) => format!(
                "{:+.2}/{:+.2}, {:.2}",
                r.exponent_data, r.exponent_iterated, r.cv_error
            ),
            Err(crate::analysis::return_map::ReturnMapError::NotThinArc { .. }) => {
                "not a thin arc".into()
            }
            Err(_) => "—".into(),
        };
        println!(
            "{:>8} {:>7} {:>10.2e} {:>8} {:>10} {:>10} {:>14}  {dim:>17}  {pred:>20}  {map:>27}",
            w.frequency_hz, w.points, w.section_spread, k, e, s, d
        );
        let decided = crate::study::witnesses::decide(&w, a.twins.as_deref())?;
        decisions.push((w.frequency_hz, (decided, w.section_spread)));
    }
    if a.twins.is_some() {
        println!();
        println!(
            "{:>8}  {:<14}  {:<14}  why",
            "f (Hz)", "regime", "paper's eye"
        );
        for (f, (d, law)) in decisions {
            use crate::analysis::verdict::{paper_reading, DecidedRegime};
            let eye = match d.regime {
                DecidedRegime::GrainNoise => paper_reading(law),
                _ => "",
            };
            println!("{f:>8}  {:<14}  {eye:<14}  {}", d.regime.name(), d.reason);
        }
    }
    Ok(0)
}

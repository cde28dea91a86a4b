//! `pdamp verify CASE CANDIDATE.csv`: a candidate's output against pdamp's reference for a
//! case, with the chart's tolerances; pass or fail per observable (issue 7, item 6).

use crate::study::verify::verify;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The case: pp-0.1, pp-1, pp-3, pw-0.1, pw-1, pw-3 (collisions: columns dt_s,e,contact_time_s)
    /// or driven-14.5, driven-21 (columns dt_s,x_m,grain_power_w). Formats in
    /// reference/accuracy/README.md.
    pub case: String,
    /// The candidate's CSV, one row per time step it ran.
    pub candidate: PathBuf,
    /// Directory of the committed chart (chart.csv), for the driven cases.
    #[arg(long, default_value = "reference/accuracy")]
    pub chart: PathBuf,
    /// Print the checks as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    let text = std::fs::read_to_string(&a.candidate)
        .map_err(|e| format!("cannot read {}: {e}", a.candidate.display()))?;
    let checks = verify(&a.case, &text, &a.candidate.display().to_string(), &a.chart)?;
    let pass = checks.iter().all(|c| c.pass);
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&checks).expect("serialises")
        );
    } else {
        println!(
            "{:<28} {:>10} {:>14} {:>14} {:>10} {:>10}  verdict",
            "observable", "dt (s)", "candidate", "reference", "error", "tolerance"
        );
        for c in &checks {
            println!(
                "{:<28} {:>10.3e} {:>14.8e} {:>14.8e} {:>10.2e} {:>10.2e}  {}",
                c.observable,
                c.dt_s,
                c.candidate,
                c.reference,
                c.error,
                c.tolerance,
                if c.pass { "pass" } else { "FAIL" }
            );
        }
        println!(
            "pdamp verify {}: {} of {} checks pass{}",
            a.case,
            checks.iter().filter(|c| c.pass).count(),
            checks.len(),
            if pass { "" } else { " — the candidate FAILS" }
        );
    }
    Ok(if pass { 0 } else { 1 })
}

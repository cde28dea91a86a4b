//! `pdamp verify CASE CANDIDATE.csv` (issue 7, item 6): a faster variant of anything (another
//! integrator, f32, a GPU code, another DEM code) checked against pdamp's reference for a case
//! with the chart's tolerances. The candidate writes one row per time step it ran:
//!
//! - collision cases `pp-0.1`, `pp-1`, `pp-3`, `pw-0.1`, `pw-1`, `pw-3` (pair, approach speed in
//!   m/s; the paper's material and contact law, clamp on): columns `dt_s,e,contact_time_s`.
//!   Reference: the ODE solution (`accuracy::ode`). Tolerance at each δt: twice the error of
//!   pdamp's default integrator at that δt (computed now), at least 1e-9: the candidate must be
//!   about as accurate as velocity Verlet with predicted damping velocities.
//! - driven cases `driven-14.5`, `driven-21` (the paper scene coupled at that frequency, 0.6 s
//!   from the lumped steady state on the settled bed, analysed from 0.2 s as the sweep does):
//!   columns `dt_s,x_m,grain_power_w`. Reference: the finest δt of the committed chart
//!   (reference/accuracy/chart.csv). Tolerance: the sweep's accuracy (X 1 %, power 5 %) or the
//!   chart's measured chaotic spread, whichever is larger.

use crate::accuracy::{
    meets_sweep_accuracy, ode, Variant, PAPER_DT_S, SWEEP_POWER_TOLERANCE, SWEEP_X_TOLERANCE,
};
use crate::dem::collide::{collide, Pair};
use crate::io::series::{Column, Table};
use crate::scene::Scene;
use crate::study::error::Error;
use std::path::Path;

/// One checked value.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CheckedValue {
    pub observable: String,
    pub dt_s: f64,
    pub candidate: f64,
    pub reference: f64,
    pub error: f64,
    pub tolerance: f64,
    pub pass: bool,
}

/// The cases `pdamp verify` knows, for its help and its errors.
pub const CASES: [&str; 8] = [
    "pp-0.1",
    "pp-1",
    "pp-3",
    "pw-0.1",
    "pw-1",
    "pw-3",
    "driven-14.5",
    "driven-21",
];

/// Check the candidate table `text` (from the file `name`) for `case`; `chart_dir` holds the
/// committed chart (for the driven cases).
pub fn verify(
    case: &str,
    text: &str,
    name: &str,
    chart_dir: &Path,
) -> Result<Vec<CheckedValue>, Error> {
    let table = Table::parse(text).map_err(|e| Error::malformed(name, e.to_string()))?;
    let col = |c: &str| {
        table
            .column(&Column::Name(c.into()))
            .map_err(|e| Error::malformed(name, e.to_string()))
    };
    let dts = col("dt_s")?;
    if let Some(bad) = dts.iter().find(|d| !(**d > 0.0)) {
        return Err(Error::malformed(
            name,
            format!("dt_s = {bad}: a time step must be > 0"),
        ));
    }
    if let Some((pair, speed)) = case.split_once('-').and_then(|(p, v)| {
        let pair = match p {
            "pp" => Pair::Pp,
            "pw" => Pair::Pw,
            _ => return None,
        };
        v.parse::<f64>().ok().map(|v| (pair, v))
    }) {
        if !CASES[..6].contains(&case) {
            return Err(unknown(case));
        }
        let scene = Scene::paper();
        let want = ode::reference_for(&scene, pair == Pair::Pw, true, speed);
        let (e, t) = (col("e")?, col("contact_time_s")?);
        let mut out = Vec::new();
        for k in 0..dts.len() {
            let ours = collide(&Variant::VerletPredicted.apply(&scene), pair, speed, dts[k])
                .map_err(|err| {
                    Error::from(err).context(format!("pdamp itself fails at dt_s = {}", dts[k]))
                })?;
            for (obs, cand, reference, mine, rel) in [
                ("e", e[k], want.e, ours.e, false),
                (
                    "contact time",
                    t[k],
                    want.contact_time,
                    ours.contact_time,
                    true,
                ),
            ] {
                let scale = if rel { reference.abs() } else { 1.0 };
                let error = (cand - reference).abs() / scale;
                let tolerance = (2.0 * (mine - reference).abs() / scale).max(1e-9);
                out.push(CheckedValue {
                    observable: format!("{obs} {} m/s", case.replace('-', " ")),
                    dt_s: dts[k],
                    candidate: cand,
                    reference,
                    error,
                    tolerance,
                    pass: error <= tolerance,
                });
            }
        }
        return Ok(out);
    }
    let f = match case {
        "driven-14.5" => 14.5,
        "driven-21" => 21.0,
        _ => return Err(unknown(case)),
    };
    let (x, p) = (col("x_m")?, col("grain_power_w")?);
    let chart_csv = chart_dir.join("chart.csv");
    let chart = std::fs::read_to_string(&chart_csv).map_err(|e| {
        Error::File(crate::io::FileError::Io {
            action: "",
            path: chart_csv.clone(),
            message: format!(
                "{e} (the driven cases compare against the committed chart; --chart DIR)"
            ),
        })
    })?;
    if chart.lines().next().is_some_and(|l| l.contains("--quick")) {
        return Err(Error::option(
            "--chart",
            format!(
                "{}: written by `pdamp chart --quick` (60 grains, 0.1 s): the driven cases need \
                 the full chart's references (`pdamp chart --out {}`)",
                chart_csv.display(),
                chart_dir.display()
            ),
        ));
    }
    let mut out = Vec::new();
    for (obs, values, floor) in [
        (format!("X {f} Hz"), &x, SWEEP_X_TOLERANCE),
        (format!("grain power {f} Hz"), &p, SWEEP_POWER_TOLERANCE),
    ] {
        let (reference, spread) = chart_reference(&chart, &obs).ok_or_else(|| {
            Error::malformed(&chart_csv, format!("no row for {obs} at the paper's δt"))
        })?;
        for k in 0..dts.len() {
            let error = (values[k] - reference).abs() / reference.abs();
            out.push(CheckedValue {
                observable: obs.clone(),
                dt_s: dts[k],
                candidate: values[k],
                reference,
                error,
                tolerance: floor.max(spread.unwrap_or(0.0)),
                pass: meets_sweep_accuracy(&obs, error, spread),
            });
        }
    }
    Ok(out)
}

fn unknown(case: &str) -> Error {
    Error::option(
        "--case",
        format!("unknown case {case:?}; the cases are {}", CASES.join(", ")),
    )
}

/// The reference value and spread of `observable` in a chart.csv: the default variant's row at
/// the paper's δt.
fn chart_reference(chart: &str, observable: &str) -> Option<(f64, Option<f64>)> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(chart.as_bytes());
    for row in r.records().flatten() {
        let get = |k: usize| row.get(k).unwrap_or("");
        let dt: f64 = get(3).parse().ok()?;
        if get(1) == observable && get(2) == Variant::VerletPredicted.name() && dt == PAPER_DT_S {
            let value = get(5).parse().ok()?;
            return Some((value, get(8).parse().ok()));
        }
    }
    None
}

//! Committed LIGGGHTS reference data (`reference/liggghts/`) and the comparison with pdamp.
//!
//! One file per case, `<case>.csv`: a provenance header (LIGGGHTS version, input hash, pdamp
//! version, date, command) and rows `quantity,value`. The input hash is the FNV-1a hash of the
//! deck and the data file; the comparison recomputes it from pdamp's own setup and refuses
//! stale data instead of comparing different runs.

use crate::io::FileError;
use crate::liggghts::cases::{self, Case, Kind};
use crate::liggghts::setup::{Conventions, Setup, Shake};
use crate::liggghts::steady;
use crate::liggghts::PeerError;
use crate::scene::fnv1a;
use std::path::Path;

/// Hash of what LIGGGHTS is given for a case: every run's deck and data file.
pub fn input_hash(setups: &[Setup]) -> String {
    let text: String = setups
        .iter()
        .map(|s| cases::deck(s) + &cases::data(s))
        .collect();
    format!("{:016x}", fnv1a(text.as_bytes()))
}

pub struct Committed {
    pub input_hash: String,
    pub liggghts_version: String,
    pub values: Vec<(String, f64)>,
}

pub fn format(case: &Case, setups: &[Setup], version: &str, values: &[(String, f64)]) -> String {
    let mut s = format!(
        "# LIGGGHTS reference for pdamp case `{}` (issue 4)\n# liggghts: {version}\n# input_hash: {}\n# pdamp: {}\n# date: {}\n# command: pdamp liggghts regen --case {}\nquantity,value\n",
        case.name, input_hash(setups), env!("CARGO_PKG_VERSION"), crate::io::utc_now(), case.name
    );
    for (q, v) in values {
        s.push_str(&format!("{q},{v:e}\n"));
    }
    s
}

pub fn parse(path: &Path) -> Result<Committed, PeerError> {
    let text = std::fs::read_to_string(path).map_err(FileError::io("cannot read", path))?;
    parse_text(&text, &path.display().to_string())
}

/// A reference file from its text; `name` names the file in the error.
pub fn parse_text(text: &str, name: &str) -> Result<Committed, PeerError> {
    let mut r = Committed {
        input_hash: String::new(),
        liggghts_version: String::new(),
        values: vec![],
    };
    for (k, line) in text.lines().enumerate() {
        if let Some(h) = line.strip_prefix("# input_hash: ") {
            r.input_hash = h.trim().to_string();
        } else if let Some(v) = line.strip_prefix("# liggghts: ") {
            r.liggghts_version = v.trim().to_string();
        } else if line.starts_with('#') || line == "quantity,value" || line.trim().is_empty() {
            continue;
        } else {
            let (q, v) = line
                .split_once(',')
                .ok_or_else(|| PeerError::at(name, k, "expected `quantity,value`"))?;
            let v: f64 = v
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| PeerError::at(name, k, format!("`{v}` is not a finite number")))?;
            r.values.push((q.to_string(), v));
        }
    }
    if r.input_hash.is_empty() {
        return Err(PeerError::output(
            name,
            "no `# input_hash:` provenance line",
        ));
    }
    Ok(r)
}

/// One row of the comparison table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    pub case: String,
    pub quantity: String,
    pub conventions: String,
    pub pdamp: f64,
    pub liggghts: f64,
    pub difference: f64,
    pub tolerance: f64,
    pub pass: bool,
    /// Sample standard deviations over each code's ensemble (steady cases; 0 otherwise).
    pub pdamp_spread: f64,
    pub liggghts_spread: f64,
}

/// Absolute tolerance of a quantity. With LIGGGHTS' conventions pdamp reproduces LIGGGHTS to
/// round-off (measured: differences 0 to 4e-16 in every collision, the oblique impact and the
/// slide), so those rows get round-off tolerances. With pdamp's own conventions the remaining
/// difference is the two conventions, measured and explained:
/// - e: within 1e-4 (issue 4's bound; measured ≤ 1.9e-5);
/// - contact time: 1e-3 relative. LIGGGHTS' damping sees half-step velocities, a first-order
///   error: its contacts end 1.0–5.0e-4 (relative) early at the paper's δt, and the gap halves
///   with δt (tests/liggghts_reference.rs), while pdamp's durations are within 1e-5 of the
///   exact ODE (tests/restitution.rs). Issue 4's 1e-4 holds for durations only between the two
///   codes with the same conventions;
/// - oblique and sliding velocities and spins: 1e-2 relative; LIGGGHTS' lever arm R − α/2 and
///   half-step damping change the outgoing spin of the oblique impact by 5e-3 and vx by 1e-3
///   (measured), and leave its rolling speed 1e-6 off 5/7 v₀, which pdamp meets exactly;
/// - settled bed: 1 % of the value (bed height and mean wall force; measured 1e-7 and 5e-6).
pub fn tolerance(case: &Case, quantity: &str, value: f64, c: Conventions) -> f64 {
    let tight = c == Conventions::Liggghts;
    match (case.kind, quantity) {
        (Kind::HeadOn { .. }, "e") => {
            if tight {
                1e-9
            } else {
                1e-4
            }
        }
        (Kind::HeadOn { .. }, _) => value.abs() * if tight { 1e-9 } else { 1e-3 },
        (Kind::Oblique | Kind::Sliding, _) => {
            value.abs().max(1e-3) * if tight { 1e-8 } else { 1e-2 }
        }
        (Kind::SettledBed, _) => 0.01 * value.abs(),
        (Kind::Shaken { .. } | Kind::Coupled { grains: true, .. }, _) => {
            steady::tolerance(value, 0.0, 0.0)
        }
        // The empty coupled box is deterministic and linear: both codes integrate eq. 3 with
        // velocity Verlet, whose amplitude error (ωδt)²/24 ~ 1e-11 is far below the 1e-5 of
        // the first-harmonic fit over whole periods; SPEC §4 measured 4e-5 at 10 Hz.
        (Kind::Coupled { grains: false, .. }, _) => 1e-4 * value.abs(),
    }
}

/// Refuse a reference made from other inputs than pdamp writes now.
pub fn check_fresh(case: &Case, setups: &[Setup], reference: &Committed) -> Result<(), PeerError> {
    let hash = input_hash(setups);
    if hash != reference.input_hash {
        return Err(PeerError::Reference(format!(
            "reference for `{}` is stale: it was made from inputs {} but pdamp now writes {hash}; run `pdamp liggghts regen --case {}`",
            case.name, reference.input_hash, case.name
        )));
    }
    Ok(())
}

/// Compare pdamp with the committed reference of `case`: a deterministic case run once with
/// each convention, a steady case by the statistics of both ensembles.
pub fn compare(
    case: &Case,
    setups: &[Setup],
    reference: &Committed,
) -> Result<Vec<Comparison>, PeerError> {
    check_fresh(case, setups, reference)?;
    match setups[0].shake {
        Some(s) if s.grains => {
            let ours = steady_runs(setups)?;
            return compare_steady(case, &ours, &steady::runs_of(&reference.values)?);
        }
        Some(s) => return compare_empty(case, &setups[0], &s, reference),
        None => {}
    }
    let setup = &setups[0];
    let mut rows = Vec::new();
    let convs: &[Conventions] = if case.kind == Kind::SettledBed {
        &[Conventions::Pdamp]
    } else {
        &[Conventions::Pdamp, Conventions::Liggghts]
    };
    for &c in convs {
        let tr = cases::run_pdamp(setup, c)?;
        let ours = cases::evaluate(case, setup, &tr)?;
        for ((q, p), (rq, l)) in ours.iter().zip(&reference.values) {
            if q != rq {
                return Err(PeerError::Reference(format!(
                    "reference for `{}` lists `{rq}` where pdamp computes `{q}`",
                    case.name
                )));
            }
            if q == "weight_n" || q == "max_overlap_m" {
                continue;
            }
            let tol = tolerance(case, q, *l, c);
            let d = p - l;
            rows.push(Comparison {
                case: case.name.clone(),
                quantity: q.clone(),
                conventions: format!("{c:?}").to_lowercase(),
                pdamp: *p,
                liggghts: *l,
                difference: d,
                tolerance: tol,
                pass: d.abs() <= tol,
                pdamp_spread: 0.0,
                liggghts_spread: 0.0,
            });
        }
    }
    Ok(rows)
}

/// pdamp's statistics of every run of a steady case, the runs in parallel (one thread each).
pub fn steady_runs(setups: &[Setup]) -> Result<Vec<Vec<(String, f64)>>, PeerError> {
    crate::liggghts::each_at_once(setups, |s| {
        let shake = s
            .shake
            .as_ref()
            .ok_or_else(|| PeerError::Case("not a steady case".into()))?;
        steady::statistics(&steady::run_pdamp(s, Conventions::Pdamp)?, shake)
    })
    .into_iter()
    .collect()
}

/// Rows of a steady case: each quantity's ensemble means, their difference and the
/// tolerance made from both measured spreads ([`steady::tolerance`]).
pub fn compare_steady(
    case: &Case,
    ours: &[Vec<(String, f64)>],
    theirs: &[Vec<(String, f64)>],
) -> Result<Vec<Comparison>, PeerError> {
    let names = |runs: &[Vec<(String, f64)>]| -> Vec<String> {
        runs.first()
            .map(|r| r.iter().map(|(q, _)| q.clone()).collect())
            .unwrap_or_default()
    };
    if names(ours) != names(theirs) || ours.len() < 2 || theirs.len() < 2 {
        return Err(PeerError::Reference(format!(
            "reference for `{}` has quantities {:?} over {} runs; pdamp computes {:?} over {} runs",
            case.name,
            names(theirs),
            theirs.len(),
            names(ours),
            ours.len()
        )));
    }
    Ok(names(ours)
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let column =
                |runs: &[Vec<(String, f64)>]| runs.iter().map(|r| r[i].1).collect::<Vec<_>>();
            let (p, sp) = steady::mean_and_spread(&column(ours));
            let (l, sl) = steady::mean_and_spread(&column(theirs));
            let tol = steady::tolerance(l, sp, sl);
            Comparison {
                case: case.name.clone(),
                quantity: q.clone(),
                conventions: "pdamp".into(),
                pdamp: p,
                liggghts: l,
                difference: p - l,
                tolerance: tol,
                pass: (p - l).abs() <= tol,
                pdamp_spread: sp,
                liggghts_spread: sl,
            }
        })
        .collect())
}

/// Rows of the empty coupled box: LIGGGHTS' X against pdamp's and against eq. 4.
fn compare_empty(
    case: &Case,
    setup: &Setup,
    shake: &Shake,
    reference: &Committed,
) -> Result<Vec<Comparison>, PeerError> {
    let ours = steady::statistics(&steady::run_pdamp(setup, Conventions::Pdamp)?, shake)?;
    let theirs = reference
        .values
        .iter()
        .find(|(q, _)| q == "x_m")
        .ok_or_else(|| PeerError::Reference(format!("reference for `{}` has no x_m", case.name)))?
        .1;
    let eq4 = setup.scene.primary_system().empty_amplitude();
    let row = |conventions: &str, p: f64| {
        let tol = tolerance(case, "x_m", theirs, Conventions::Pdamp);
        Comparison {
            case: case.name.clone(),
            quantity: "x_m".into(),
            conventions: conventions.into(),
            pdamp: p,
            liggghts: theirs,
            difference: p - theirs,
            tolerance: tol,
            pass: (p - theirs).abs() <= tol,
            pdamp_spread: 0.0,
            liggghts_spread: 0.0,
        }
    };
    Ok(vec![row("pdamp", ours[0].1), row("eq. 4", eq4)])
}

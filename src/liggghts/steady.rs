//! The chaotic cross-check cases (issue 4 e, f): the paper's box and bed under prescribed
//! motion, and the coupled box carried by a proxy atom in LIGGGHTS, compared by steady-state
//! statistics, because a chaotic bed cannot be compared trajectory
//! by trajectory. Each code runs an ensemble of [`ENSEMBLE`] starts: the shared initial state
//! and the same with one grain moved by 1 nm, 2 nm (the chart's perturbation). The spread of
//! each code's ensemble is measured, and the tolerance of a comparison is made from it
//! ([`tolerance`]).
//!
//! Both codes write the same record every [`EVERY`] steps: the grains' centre-of-mass height
//! at that step, and the block means over every step since the last record of the grains'
//! z-force on the box F and of the power the box puts into the grains, −F ż_box.

use crate::dem::DemEngine;
use crate::dem::{ReferenceEngine, State};
use crate::io::FileError;
use crate::liggghts::setup::{with_conventions, Conventions, Setup, Shake, EVERY};
use crate::liggghts::PeerError;
use std::fmt::Write as _;

/// Starts per code: the unperturbed state and two perturbed ones.
pub const ENSEMBLE: usize = 3;

/// The perturbation of ensemble member `k`: grain 0 moved by k nm in x.
pub fn perturbed(state: &State, k: usize) -> State {
    let mut s = state.clone();
    s.positions[0].x += 1e-9 * k as f64;
    s
}

/// A steady run's record: at each record time t, the box height, the grains' centre-of-mass
/// height above the floor, and the block means of the force and the power.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SteadyTrace {
    pub t: Vec<f64>,
    pub box_z_m: Vec<f64>,
    pub z_com_m: Vec<f64>,
    pub force_n: Vec<f64>,
    pub power_w: Vec<f64>,
}

/// The LIGGGHTS outputs of a steady case, after its box motion: one `record.txt` line per
/// record (`step z_com F̄ P̄`, 15 significant digits; z_com absolute, 0 without grains; then
/// the box height in coupled mode, which the prescribed mode computes).
fn outputs(
    shake: &Shake,
    group: &str,
    velocity_line: &str,
    box_velocity: &str,
    steps: u64,
) -> String {
    let zc = if shake.grains {
        format!("xcm({group},z)")
    } else {
        "0".into()
    };
    let zb = if shake.coupled { " ${zb}" } else { "" };
    format!(
        "variable zc equal {zc}\n\
{velocity_line}\
variable fz equal f_box[3]\n\
variable pw equal -f_box[3]*{box_velocity}\n\
fix blocks all ave/time 1 {e} {e} v_fz v_pw\n\
variable fa equal f_blocks[1]\n\
variable pa equal f_blocks[2]\n\
variable st equal step\n\
fix rec all print {e} \"${{st}} ${{zc}} ${{fa}} ${{pa}}{zb}\" file record.txt screen no title none\n\
thermo 100000\nthermo_modify lost error norm no\nrun {steps}\n",
        e = EVERY,
    )
}

/// The prescribed box of a steady case (LIGGGHTS' `wiggle`, z = A sin ωt) and its outputs.
pub fn deck_outputs(shake: &Shake, steps: u64) -> String {
    let a = shake.amplitude_m;
    let w = shake.omega();
    format!(
        "fix shake all move/mesh mesh box wiggle amplitude 0 0 {a:e} period {period:e}\n\
fix integr all nve/sphere\n",
        period = 1.0 / shake.frequency_hz,
    ) + &outputs(
        shake,
        "all",
        &format!("variable vb equal {:e}*cos({w:e}*step*dt)\n", a * w),
        "v_vb",
        steps,
    )
}

/// The coupled box in LIGGGHTS (SPEC §4): the proxy atom `id` of mass M carries the box. Its
/// force is set every step to the spring and damper on the moving base plus the grains'
/// force on the walls, −K(z−u) − C(ż−u̇) + F (`fix setforce`, defined after gravity and the
/// walls), and the mesh moves with the proxy's velocity (`move/mesh linear/variable`, defined
/// after `nve/sphere`, so both move by the same half-step velocity times δt).
///
/// F is −(Σ f_z + m_grains g) over the grains (`fcm`, `mass`: the pair forces cancel in the
/// sum, what is left is the walls' and gravity's), not `f_box[3]` of `mesh/surface/stress`:
/// read in `post_force`, that is the previous step's total (measured: the proxy's force at step
/// n ≥ 2 was the spring and damper plus exactly F(n−1)), a one-step lag in the coupling. With
/// `fcm` the proxy's force is the spring and damper plus this step's F, checked to every digit
/// printed.
pub fn coupled_deck(
    scene: &crate::scene::Scene,
    shake: &Shake,
    proxy_id: usize,
    steps: u64,
) -> String {
    let p = &scene.primary;
    let (u, w) = (scene.excitation.amplitude_m, shake.omega());
    format!(
        "fix integr all nve/sphere\n\
variable zb equal z[{proxy_id}]\n\
variable vzb equal vz[{proxy_id}]\n\
variable zero equal 0.0\n\
variable u equal {u:e}*cos({w:e}*step*dt)\n\
variable ud equal -{uw:e}*sin({w:e}*step*dt)\n\
variable fs equal -{k:e}*(v_zb-v_u)-{c:e}*(v_vzb-v_ud)-fcm(grains,z)-mass(grains)*{g:e}\n\
fix spring proxy setforce 0.0 0.0 v_fs\n\
fix follow all move/mesh mesh box linear/variable v_zero v_zero v_vzb\n",
        uw = u * w,
        g = scene.physics.gravity_m_s2,
        k = p.stiffness_n_m,
        c = p.damping_n_s_m,
    ) + &outputs(shake, "grains", "", "v_vzb", steps)
}

/// Parse LIGGGHTS' `record.txt`; `name` names the file in errors.
pub fn parse_record(
    text: &str,
    name: &str,
    shake: &Shake,
    dt_s: f64,
) -> Result<SteadyTrace, PeerError> {
    let mut r = SteadyTrace::default();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<f64> = line
            .split_whitespace()
            .map(|c| c.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| PeerError::at(name, k, format!("non-numeric record `{line}`")))?;
        let columns = if shake.coupled { 5 } else { 4 };
        if f.len() != columns || f.iter().any(|x| !x.is_finite()) {
            return Err(PeerError::at(
                name,
                k,
                format!(
                    "expected {columns} finite numbers (step z_com F P{}), found `{line}`",
                    if shake.coupled { " z_box" } else { "" }
                ),
            ));
        }
        let t = f[0] * dt_s;
        let z_box = if shake.coupled {
            f[4]
        } else {
            shake.box_at(t).0
        };
        r.t.push(t);
        r.box_z_m.push(z_box);
        r.z_com_m
            .push(if shake.grains { f[1] - z_box } else { 0.0 });
        r.force_n.push(f[2]);
        r.power_w.push(f[3]);
    }
    Ok(r)
}

/// Read a finished LIGGGHTS steady run from `dir`.
pub fn read(setup: &Setup, shake: &Shake, dir: &std::path::Path) -> Result<SteadyTrace, PeerError> {
    let path = dir.join("record.txt");
    let text = std::fs::read_to_string(&path).map_err(FileError::io("cannot read", &path))?;
    let r = parse_record(
        &text,
        &path.display().to_string(),
        shake,
        setup.scene.run.dt_s,
    )?;
    let expected = (setup.steps / EVERY) as usize;
    if r.t.len() != expected {
        return Err(PeerError::output(
            path.display(),
            format!(
                "{} records, expected {expected} (run incomplete?)",
                r.t.len()
            ),
        ));
    }
    Ok(r)
}

/// Run a steady case with pdamp, recording as the LIGGGHTS deck does.
pub fn run_pdamp(setup: &Setup, conventions: Conventions) -> Result<SteadyTrace, PeerError> {
    let scene = with_conventions(&setup.scene, conventions);
    let mut e = ReferenceEngine::new(&scene, setup.state.clone())?;
    let mut r = SteadyTrace::default();
    let n = setup.state.positions.len().max(1) as f64;
    let (mut force, mut power) = (0.0, 0.0);
    for k in 1..=setup.steps {
        e.step()?;
        let f = e.particle_force_on_box();
        force += f;
        power -= f * e.state.box_v;
        if k % EVERY == 0 {
            let z = e.state.positions.iter().map(|p| p.z).sum::<f64>() / n;
            r.t.push(e.time());
            r.box_z_m.push(e.state.box_z);
            r.z_com_m.push(if setup.state.positions.is_empty() {
                0.0
            } else {
                z - e.state.box_z
            });
            r.force_n.push(force / EVERY as f64);
            r.power_w.push(power / EVERY as f64);
            force = 0.0;
            power = 0.0;
        }
    }
    Ok(r)
}

/// The compared statistics of one run, in a fixed order, over the window after the
/// transient: mean and RMS (about the mean) of the block-mean force and of z_com; the
/// envelope z_low, z_high (per-period minimum and maximum of z_com, averaged over the whole
/// periods of the window); the mean power into the grains (their dissipation, in steady state);
/// in coupled mode, the box amplitude X (first harmonic, `analysis::amplitude`). The empty
/// coupled box has X only.
pub fn statistics(r: &SteadyTrace, shake: &Shake) -> Result<Vec<(String, f64)>, PeerError> {
    let from = r.t.partition_point(|&t| t <= shake.transient_s + 1e-12);
    let idx: Vec<usize> = (from..r.t.len()).collect();
    if idx.len() < 10 {
        return Err(PeerError::Case(format!(
            "{} records after the transient of {} s; the run is too short",
            idx.len(),
            shake.transient_s
        )));
    }
    let mean = |v: &[f64]| idx.iter().map(|&k| v[k]).sum::<f64>() / idx.len() as f64;
    let rms = |v: &[f64], m: f64| {
        (idx.iter().map(|&k| (v[k] - m).powi(2)).sum::<f64>() / idx.len() as f64).sqrt()
    };
    let (fm, zm, pm) = (mean(&r.force_n), mean(&r.z_com_m), mean(&r.power_w));
    let periods = (shake.window_s * shake.frequency_hz).round() as usize;
    let (mut low, mut high) = (
        vec![f64::INFINITY; periods],
        vec![f64::NEG_INFINITY; periods],
    );
    for &k in &idx {
        let p = ((r.t[k] - shake.transient_s) * shake.frequency_hz - 1e-9).floor();
        if p >= 0.0 && (p as usize) < periods {
            low[p as usize] = low[p as usize].min(r.z_com_m[k]);
            high[p as usize] = high[p as usize].max(r.z_com_m[k]);
        }
    }
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let x = if shake.coupled {
        let t: Vec<f64> = idx.iter().map(|&k| r.t[k]).collect();
        let z: Vec<f64> = idx.iter().map(|&k| r.box_z_m[k]).collect();
        let a = crate::analysis::amplitude::amplitude(&t, &z, shake.omega())
            .map_err(|e| PeerError::Case(format!("box amplitude: {e}")))?;
        vec![("x_m".to_string(), a.first_harmonic)]
    } else {
        vec![]
    };
    if !shake.grains {
        return Ok(x);
    }
    Ok(vec![
        ("force_mean_n".into(), fm),
        ("force_rms_n".into(), rms(&r.force_n, fm)),
        ("z_com_mean_m".into(), zm),
        ("z_com_rms_m".into(), rms(&r.z_com_m, zm)),
        ("z_low_m".into(), avg(&low)),
        ("z_high_m".into(), avg(&high)),
        ("power_w".into(), pm),
    ]
    .into_iter()
    .chain(x)
    .collect())
}

/// Mean and sample standard deviation of one quantity over an ensemble.
pub fn mean_and_spread(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let m = values.iter().sum::<f64>() / n;
    let s = if values.len() > 1 {
        (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// Tolerance of the difference of the two codes' ensemble means: three standard deviations
/// of a single run of each code, 3 √(s_pdamp² + s_LIGGGHTS²), which is 3√3 ≈ 5.2 standard
/// errors of the difference of three-run means (a margin for spreads estimated from three
/// runs), plus 1e-3 of the value for the known convention differences (half-step damping,
/// lever arm R − α/2: up to 5e-4 relative in a single contact, reference.rs). Set before the
/// comparison was first run, not fitted to it.
pub fn tolerance(value: f64, spread_pdamp: f64, spread_liggghts: f64) -> f64 {
    3.0 * spread_pdamp.hypot(spread_liggghts) + 1e-3 * value.abs()
}

/// The reference-file rows of an ensemble: `run<k>.<quantity>`.
pub fn ensemble_rows(runs: &[Vec<(String, f64)>]) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        for (q, v) in run {
            out.push((format!("run{k}.{q}"), *v));
        }
    }
    out
}

/// Split reference rows back into runs; errors name what is missing.
pub fn runs_of(rows: &[(String, f64)]) -> Result<Vec<Vec<(String, f64)>>, PeerError> {
    let mut runs: Vec<Vec<(String, f64)>> = Vec::new();
    for (q, v) in rows {
        let (run, quantity) = q
            .strip_prefix("run")
            .and_then(|r| r.split_once('.'))
            .ok_or_else(|| {
                PeerError::Reference(format!("reference row `{q}` is not `run<k>.<quantity>`"))
            })?;
        let k: usize = run.parse().map_err(|_| {
            PeerError::Reference(format!("reference row `{q}`: `{run}` is not a run number"))
        })?;
        if k == runs.len() {
            runs.push(Vec::new());
        } else if k + 1 != runs.len() {
            return Err(PeerError::Reference(format!(
                "reference row `{q}` is out of order"
            )));
        }
        runs[k].push((quantity.to_string(), *v));
    }
    Ok(runs)
}

/// A short text of an ensemble for logs: `quantity mean ± spread`.
pub fn describe(runs: &[Vec<(String, f64)>]) -> String {
    let mut s = String::new();
    if let Some(first) = runs.first() {
        for (i, (q, _)) in first.iter().enumerate() {
            let v: Vec<f64> = runs.iter().map(|r| r[i].1).collect();
            let (m, sd) = mean_and_spread(&v);
            let _ = writeln!(s, "  {q}: {m:.6e} ± {sd:.2e}");
        }
    }
    s
}

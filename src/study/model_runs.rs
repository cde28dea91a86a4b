//! `pdamp run --model lumped|impact` and `pdamp sweep --model lumped|impact` (issue 7, item 5):
//! the damper as one lumped mass or one inelastic body instead of the DEM, for scenes and
//! frequencies where that is enough (`pdamp models` measures where). Writes CSV that the DEM's
//! readers and a spreadsheet read: a time series for a run, X(f) for a sweep.

use crate::models::{impact_damper, impact_response, model_amplitude, restitution_of, Model};
use crate::scene::Scene;
use crate::study::error::Error;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The impact model's time step, s (its bed moves on exact parabolas; the box by RK4).
pub const IMPACT_STEP_S: f64 = 2e-6;

/// One frequency of a cheap model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModelPoint {
    pub model: Model,
    pub frequency_hz: f64,
    /// First harmonic of the box motion over [transient, duration], m.
    pub x_first_harmonic_m: f64,
    pub floor_impacts_per_period: Option<f64>,
    pub ceiling_impacts_per_period: Option<f64>,
    pub wall_time_s: f64,
}

/// The top of the settled bed, m (the impact model's gap is measured from it).
fn bed_top(scene: &Scene, cache_dir: &Path) -> Result<f64, Error> {
    Ok(crate::study::bed::settled(scene, cache_dir, |_, _| true)?
        .1
        .top_m)
}

/// Run `model` for `scene` at its frequency into `out`: model.csv (t, z_box and, for the
/// impact model, the bed's height above the floor and the energy its impacts took) and
/// summary.json.
pub fn run(
    scene: &Scene,
    model: Model,
    transient_s: f64,
    out: &Path,
    cache_dir: &Path,
) -> Result<ModelPoint, Error> {
    std::fs::create_dir_all(out).map_err(Error::io("cannot create", out))?;
    let omega = scene.omega();
    let t0 = Instant::now();
    let interval = scene.run.output_interval_s;
    let mut csv = format!(
        "# pdamp run --model {} f = {} Hz; SI units\n",
        model.name(),
        scene.excitation.frequency_hz
    );
    let point = match model {
        Model::Lumped => {
            let x = model_amplitude(model, scene, None, omega, transient_s, IMPACT_STEP_S)?;
            let mut lumped = scene.primary_system();
            lumped.mass_kg += scene.particles.count as f64 * scene.particle_mass();
            csv.push_str("t,z_box\n");
            let rows = (scene.run.duration_s / interval).round() as u64;
            for k in 0..=rows {
                let t = k as f64 * interval;
                let _ = writeln!(csv, "{t},{}", lumped.steady_state(t).0);
            }
            ModelPoint {
                model,
                frequency_hz: scene.excitation.frequency_hz,
                x_first_harmonic_m: x,
                floor_impacts_per_period: None,
                ceiling_impacts_per_period: None,
                wall_time_s: t0.elapsed().as_secs_f64(),
            }
        }
        Model::Impact => {
            let d = impact_damper(
                scene,
                bed_top(scene, cache_dir)?,
                restitution_of(scene)?,
                omega,
            );
            let (x, rec) = impact_response(&d, scene.run.duration_s, transient_s, IMPACT_STEP_S)?;
            csv.push_str("t,z_box,bed_above_floor,impact_dissipated_j\n");
            for k in 0..rec.t.len() {
                let _ = writeln!(
                    csv,
                    "{},{},{},{}",
                    rec.t[k], rec.z[k], rec.y_rel[k], rec.dissipated_j[k]
                );
            }
            let periods = scene.run.duration_s * scene.excitation.frequency_hz;
            ModelPoint {
                model,
                frequency_hz: scene.excitation.frequency_hz,
                x_first_harmonic_m: x,
                floor_impacts_per_period: Some(rec.floor_impacts as f64 / periods),
                ceiling_impacts_per_period: Some(rec.ceiling_impacts as f64 / periods),
                wall_time_s: t0.elapsed().as_secs_f64(),
            }
        }
        Model::Dem | Model::Auto => {
            return Err(Error::option(
                "--model",
                "the dem and auto models run the engine (`pdamp run`)",
            ))
        }
    };
    let put = |name: &str, text: &str| {
        let path = out.join(name);
        crate::io::write_atomic(&path, text.as_bytes()).map_err(Error::io("cannot write", &path))
    };
    put("model.csv", &csv)?;
    put(
        "summary.json",
        &serde_json::to_string_pretty(&point).expect("serialises"),
    )?;
    Ok(point)
}

/// X(f) of `model` over `frequencies`; writes `sweep-MODEL.csv` into `out`.
pub fn sweep(
    scene: &Scene,
    model: Model,
    frequencies: &[f64],
    transient_s: f64,
    out: &Path,
    cache_dir: &Path,
) -> Result<Vec<ModelPoint>, Error> {
    std::fs::create_dir_all(out).map_err(Error::io("cannot create", out))?;
    let (top, restitution) = match model {
        Model::Impact => (
            Some(bed_top(scene, cache_dir)?),
            Some(restitution_of(scene)?),
        ),
        _ => (None, None),
    };
    let mut points = Vec::new();
    let name = model.name();
    let mut csv = format!(
        "# pdamp sweep --model {name}; transient {transient_s} s of {} s; SI units\n\
         frequency_hz,x_first_harmonic_m,floor_impacts_per_period,ceiling_impacts_per_period,wall_time_s\n",
        scene.run.duration_s
    );
    for &f in frequencies {
        let mut s = scene.clone();
        s.excitation.frequency_hz = f;
        let t0 = Instant::now();
        let omega = s.omega();
        let (x, floor, ceiling) = match (top, &restitution) {
            (Some(top), Some(r)) => {
                let d = impact_damper(&s, top, r.clone(), omega);
                let (x, rec) = impact_response(&d, s.run.duration_s, transient_s, IMPACT_STEP_S)?;
                let periods = s.run.duration_s * f;
                (
                    x,
                    Some(rec.floor_impacts as f64 / periods),
                    Some(rec.ceiling_impacts as f64 / periods),
                )
            }
            _ => (
                model_amplitude(model, &s, None, omega, transient_s, IMPACT_STEP_S)?,
                None,
                None,
            ),
        };
        let p = ModelPoint {
            model,
            frequency_hz: f,
            x_first_harmonic_m: x,
            floor_impacts_per_period: floor,
            ceiling_impacts_per_period: ceiling,
            wall_time_s: t0.elapsed().as_secs_f64(),
        };
        let o = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let _ = writeln!(
            csv,
            "{f},{x},{},{},{}",
            o(p.floor_impacts_per_period),
            o(p.ceiling_impacts_per_period),
            p.wall_time_s
        );
        points.push(p);
    }
    let path = out.join(format!("sweep-{name}.csv"));
    crate::io::write_atomic(&path, csv.as_bytes()).map_err(Error::io("cannot write", &path))?;
    Ok(points)
}

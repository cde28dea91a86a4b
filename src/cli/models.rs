//! `pdamp models`: the cheaper damper models (lumped, impact) against a DEM sweep: X(f) of
//! each, their cost, and the frequency ranges where each stays within a tolerance of `dem`.

use crate::io::plot::{save_panels, Figure};
use crate::models::{impact_damper, impact_response, model_amplitude, restitution_of, Model};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// A DEM sweep directory (from `pdamp sweep`), or its collected sweep.json; its scene and
    /// frequencies are used.
    pub sweep: PathBuf,
    /// A model agrees with `dem` where |X_model − X_dem| ≤ tolerance · X_dem.
    #[arg(long, default_value_t = 0.1)]
    pub tolerance: f64,
    /// Impact-model time step, s.
    #[arg(long, default_value_t = 2e-6)]
    pub step: f64,
    /// Output directory [default: SWEEP/models, or beside the .json in SWEEP-without-.json/models].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Settled-bed cache directory (for the bed height) [default: $PDAMP_CACHE or .pdamp-cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
}

pub fn main(a: Args) -> Result<i32, String> {
    if !(a.tolerance > 0.0 && a.step > 0.0 && a.step.is_finite()) {
        return Err(format!(
            "--tolerance ({}) and --step ({}) must be > 0",
            a.tolerance, a.step
        ));
    }
    // A collected sweep.json (as committed) stands in for its directory.
    let c = if a.sweep.is_file() {
        crate::study::sweep::read_collected(&a.sweep)?
    } else {
        crate::study::sweep::collect(&a.sweep, false)?
    };
    if c.rows.is_empty() {
        return Err(format!("{}: no finished frequencies", a.sweep.display()));
    }
    let scene = c.plan.scene()?;
    let cache = a.cache.unwrap_or_else(crate::io::cache::default_dir);
    let (_, report, _) = crate::study::bed::settled(&scene, &cache, |_, _| true)?;
    let gap = scene.enclosure.lz_m - report.top_m;
    let bed_mass = scene.particles.count as f64 * scene.particle_mass();
    let started = Instant::now();
    let restitution = restitution_of(&scene)?;
    let restitution_s = started.elapsed().as_secs_f64();
    let out = a
        .out
        .unwrap_or_else(|| a.sweep.with_extension("").join("models"));
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut csv = String::from(
        "# pdamp models against the DEM sweep; SI units; `pdamp models SWEEP`\n\
         frequency_hz,x_dem_m,x_lumped_m,x_impact_m,rel_lumped,rel_impact,dem_wall_s,impact_wall_s,impact_floor_per_period,impact_ceiling_per_period\n",
    );
    let (mut lumped_pts, mut impact_pts, mut dem_pts) = (vec![], vec![], vec![]);
    let mut verdicts = Vec::new();
    let duration = scene.run.duration_s;
    for row in &c.rows {
        let f = row.response.frequency_hz;
        let w = 2.0 * std::f64::consts::PI * f;
        let x_dem = row.response.x_first_harmonic_m;
        let x_lumped = model_amplitude(Model::Lumped, &scene, None, w, 0.0, a.step)?;
        let model = impact_damper(&scene, report.top_m, restitution.clone(), w);
        let t0 = Instant::now();
        let (x_impact, rec) = impact_response(&model, duration, c.plan.transient_s, a.step)?;
        let impact_wall = t0.elapsed().as_secs_f64();
        let periods = duration * f;
        let (rl, ri) = ((x_lumped - x_dem) / x_dem, (x_impact - x_dem) / x_dem);
        csv.push_str(&format!(
            "{f},{x_dem},{x_lumped},{x_impact},{rl},{ri},{},{impact_wall},{},{}\n",
            row.wall_time_s,
            rec.floor_impacts as f64 / periods,
            rec.ceiling_impacts as f64 / periods
        ));
        dem_pts.push((f, 1e3 * x_dem));
        lumped_pts.push((f, 1e3 * x_lumped));
        impact_pts.push((f, 1e3 * x_impact));
        verdicts.push((f, rl.abs() <= a.tolerance, ri.abs() <= a.tolerance));
    }
    crate::io::write_atomic(&out.join("models.csv"), csv.as_bytes())
        .map_err(|e| format!("cannot write models.csv: {e}"))?;
    let fig = Figure::new(
        "damper models against the DEM",
        "excitation frequency f (Hz)",
        "box amplitude X (mm)",
    )
    .with_size(900.0, 560.0)
    .line(
        &format!(
            "lumped: M + N m = {:.3} kg",
            scene.primary.mass_kg + bed_mass
        ),
        lumped_pts,
    )
    .line(
        &format!(
            "impact: one body, gap {:.1} mm, e(v) of the contact law",
            gap * 1e3
        ),
        impact_pts,
    )
    .scatter("dem (sweep)", dem_pts);
    save_panels(&[fig], 1, &out.join("models.svg"), true)?;
    let ranges = |pick: fn(&(f64, bool, bool)) -> bool| -> String {
        let mut parts = Vec::new();
        let mut start: Option<f64> = None;
        let mut prev = f64::NAN;
        for v in &verdicts {
            match (pick(v), start) {
                (true, None) => start = Some(v.0),
                (false, Some(s)) => {
                    parts.push(span(s, prev));
                    start = None;
                }
                _ => {}
            }
            prev = v.0;
        }
        if let Some(s) = start {
            parts.push(span(s, prev));
        }
        if parts.is_empty() {
            "nowhere".into()
        } else {
            parts.join(", ")
        }
    };
    println!(
        "pdamp models: within {:.0} % of dem — lumped: {}; impact: {}",
        100.0 * a.tolerance,
        ranges(|v| v.1),
        ranges(|v| v.2)
    );
    let t = &restitution.table;
    println!(
        "  restitution of the sphere–wall contact: e = {:.4} at {} m/s … {:.4} at {:.1} m/s ({:.2} s to compute); bed gap {:.1} mm",
        t[0].1,
        t[0].0,
        t[t.len() - 1].1,
        t[t.len() - 1].0,
        restitution_s,
        gap * 1e3
    );
    println!("  results in {}/models.csv, models.svg", out.display());
    Ok(0)
}

fn span(a: f64, b: f64) -> String {
    if a == b {
        format!("{a} Hz")
    } else {
        format!("{a}–{b} Hz")
    }
}

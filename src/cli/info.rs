use crate::dem::collide::{collide, Pair};
use crate::dem::stability;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file [default: the bundled paper scene].
    scene: Option<PathBuf>,
    /// Excitation frequency, Hz, for the impact-speed estimate [default: the scene's].
    #[arg(long)]
    freq: Option<f64>,
    #[arg(long)]
    json: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    let mut scene = super::load_scene(a.scene.as_deref())?;
    if let Some(f) = a.freq {
        scene.excitation.frequency_hz = f;
        scene.validate().map_err(|e| e.to_string())?;
    }
    let r = stability::report(&scene);
    let speeds = [1e-3, 0.1, 1.0, 3.0];
    let mut rows = Vec::new();
    for &v in &speeds {
        let pp = collide(&scene, Pair::Pp, v, scene.run.dt_s).map_err(|e| e.to_string())?;
        let pw = collide(&scene, Pair::Pw, v, scene.run.dt_s).map_err(|e| e.to_string())?;
        rows.push((v, pp, pw));
    }
    if a.json {
        let table: Vec<_> = rows.iter().map(|(v, pp, pw)| serde_json::json!({"speed": v, "e_pp": pp.e, "e_pw": pw.e, "contact_time_pp": pp.contact_time, "contact_time_pw": pw.contact_time})).collect();
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({"scene_hash": scene.hash(), "particle_mass_kg": scene.particle_mass(), "stability": r, "collisions": table})).expect("serialises"));
        return Ok(0);
    }
    let m = scene.particle_mass();
    println!(
        "scene {} ({})",
        super::scene_label(a.scene.as_ref()),
        scene.hash()
    );
    println!(
        "  particle mass m = {m:.5e} kg; N m = {:.5} kg",
        m * scene.particles.count as f64
    );
    println!(
        "  k_n pp = {:.5e} N m^-3/2, pw = {:.5e} N m^-3/2 (Hertz, SPEC §2)",
        r.pp.k_n, r.pw.k_n
    );
    println!(
        "  Rayleigh time {:.3e} s; paper dt is {:.2} % of it",
        r.rayleigh_time_s,
        100.0 * scene.run.dt_s / r.rayleigh_time_s
    );
    println!(
        "stability (SPEC §3) at the largest expected impact speed {:.2} m/s ({}):",
        r.impact_speed_m_s, r.impact_speed_reason
    );
    for (name, b) in [("pp", &r.pp), ("pw", &r.pw)] {
        println!(
            "  {name}: alpha_max {:.3e} m; Hertz 2/omega {:.3e} s; normal damping {:.3e} s (rate {:.3e}/s); tangential damping {:.3e} s; contact time {:.3e} s",
            b.max_overlap_m, b.hertz_dt_s, b.normal_damping_dt_s, b.normal_damping_rate_per_s, b.tangential_dt_s, b.contact_time_s
        );
    }
    println!("  bound {:.3e} s ({}); allowed dt = {} x bound = {:.3e} s; scene dt = {:e} s ({:.1}x below the bound)", r.bound_dt_s, r.limited_by, stability::SAFETY_FACTOR, r.allowed_dt_s, scene.run.dt_s, r.bound_dt_s / scene.run.dt_s);
    println!(
        "head-on collisions through the engine at the scene's dt ({:?} clamp):",
        scene.contact.clamp
    );
    println!(
        "  {:>8} {:>10} {:>12} {:>10} {:>12}",
        "v (m/s)", "e pp", "t_c pp (s)", "e pw", "t_c pw (s)"
    );
    for (v, pp, pw) in rows {
        println!(
            "  {v:>8} {:>10.6} {:>12.4e} {:>10.6} {:>12.4e}",
            pp.e, pp.contact_time, pw.e, pw.contact_time
        );
    }
    Ok(0)
}

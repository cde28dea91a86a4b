use crate::dem::collide::{collide, Pair};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// pp (two spheres) or pw (a sphere on the floor).
    #[arg(long, value_parser = ["pp", "pw"], default_value = "pp")]
    pair: String,
    /// Relative approach speed, m/s.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Clamp convention: on (no attraction) or off [default: the scene's].
    #[arg(long, value_parser = ["on", "off"])]
    clamp: Option<String>,
    /// Time step, s [default: the scene's run.dt_s].
    #[arg(long)]
    dt: Option<f64>,
    /// The DEM engine: reference or fast [default: the scene's run.engine, reference].
    #[arg(long, value_enum)]
    engine: Option<crate::scene::EngineKind>,
    /// Scene with the material and contact law [default: the bundled paper scene].
    #[arg(long)]
    scene: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    let mut scene = super::load_scene(a.scene.as_deref())?;
    if let Some(c) = &a.clamp {
        scene.contact.clamp = if c == "on" {
            crate::scene::Clamp::On
        } else {
            crate::scene::Clamp::Off
        };
    }
    if let Some(e) = a.engine {
        scene.run.engine = e;
    }
    if !(a.speed.is_finite() && a.speed > 0.0) {
        return Err(format!("--speed {} must be a finite number > 0", a.speed));
    }
    let dt = a.dt.unwrap_or(scene.run.dt_s);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("--dt {dt} must be a finite number > 0"));
    }
    let pair = if a.pair == "pp" { Pair::Pp } else { Pair::Pw };
    let c = collide(&scene, pair, a.speed, dt).map_err(|e| e.to_string())?;
    if !c.contact_time.is_finite() {
        return Err("the spheres did not separate within the simulated time".into());
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c).expect("serialises"));
    } else {
        println!(
            "{} head-on at {} m/s, dt = {:e} s, clamp {:?}:",
            a.pair, a.speed, dt, scene.contact.clamp
        );
        println!("  coefficient of restitution e = {:.6}", c.e);
        println!(
            "  contact duration            = {:.4e} s ({} steps; until the overlap returns to 0)",
            c.contact_time, c.steps_in_contact
        );
        println!(
            "  maximum overlap             = {:.4e} m ({:.3} % of R)",
            c.max_overlap,
            100.0 * c.max_overlap / scene.particles.radius_m
        );
    }
    Ok(0)
}

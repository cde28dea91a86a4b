//! `--model auto` (issue 17, item 1): the lumped model only where it is exact. Invariants: the
//! physics screen (lumped peak box acceleration below 0.95 g) passes exactly the frequencies at
//! which the committed 4-s DEM sweep has no floor impacts and X within 1e-3 of X_lumped; a
//! resting bed is proved by a DEM run and given to the lumped model; a bed that leaves the floor
//! runs the DEM. Catches: a screen that lets an impacting bed through (X off by percents at
//! 7.5 Hz), a proof run that does not look at every step, a lumped row without its reason.

mod support;

use pdamp::models::{lumped_acceleration_over_g, lumped_amplitude, Model};
use pdamp::scene::Scene;
use pdamp::study::auto::{choose, MARGIN, PROOF_X_TOLERANCE};
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

#[test]
fn the_screen_passes_where_the_committed_dem_sweep_rests_on_the_floor() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/reference/paper/sweep-4s.json"
    ))
    .unwrap();
    let sweep: serde_json::Value = serde_json::from_str(&text).unwrap();
    let scene = Scene::paper();
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let primary = scene.primary_system();
    let mut lumped = 0;
    for row in sweep["rows"].as_array().unwrap() {
        let r = &row["response"];
        let f = r["frequency_hz"].as_f64().unwrap();
        let x_dem = r["x_first_harmonic_m"].as_f64().unwrap();
        let w = 2.0 * PI * f;
        let a_g = lumped_acceleration_over_g(&primary, grains, w, scene.physics.gravity_m_s2);
        let x_lumped = lumped_amplitude(&primary, grains, w);
        let off = (x_dem / x_lumped - 1.0).abs();
        if a_g < MARGIN {
            lumped += 1;
            assert!(
                off <= PROOF_X_TOLERANCE,
                "{f} Hz passes the screen ({a_g:.3} g) but the DEM's X is {off:.1e} off"
            );
            // A bed at rest touches the floor all the time: the burst count sees one contact
            // for the whole window, never one per period.
            assert!(r["floor_impacts_per_period"].as_f64().unwrap() < 0.5, "{f} Hz");
        } else if a_g > 1.0 && f <= 9.0 {
            // Above g the bed hops: one floor impact per period (6.5 Hz, at 0.959 g, lies in
            // the margin: it still rests, and runs the DEM).
            assert!(r["floor_impacts_per_period"].as_f64().unwrap() > 0.9, "{f} Hz");
        }
    }
    assert_eq!(lumped, 3, "5, 5.5 and 6 Hz pass the screen");
}

#[test]
fn a_resting_bed_is_proved_and_lumped_a_hopping_bed_runs_the_dem() {
    let mut scene = support::small_scene(40);
    scene.primary.motion = pdamp::scene::Motion::Coupled;
    scene.run.dt_s = 3.5e-7;
    let (bed, _) = pdamp::dem::prepare::settle(&scene, |_, _| true).unwrap();
    let never = AtomicBool::new(false);
    let at = |f: f64| {
        let mut s = scene.clone();
        s.excitation.frequency_hz = f;
        choose(&s, &bed, &never).unwrap()
    };
    let low = at(4.0);
    assert_eq!(low.model, Model::Lumped, "{}", low.reason);
    assert!(low.reason.contains("proof") && low.proof_particle_steps > 0, "{}", low.reason);
    let high = at(9.0);
    assert_eq!(high.model, Model::Dem, "{}", high.reason);
    assert!(high.reason.contains("can leave the floor"), "{}", high.reason);
}

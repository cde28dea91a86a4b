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
            assert!(
                r["floor_impacts_per_period"].as_f64().unwrap() < 0.5,
                "{f} Hz"
            );
        } else if a_g > 1.0 && f <= 9.0 {
            // Above g the bed hops: one floor impact per period (6.5 Hz, at 0.959 g, lies in
            // the margin: it still rests, and runs the DEM).
            assert!(
                r["floor_impacts_per_period"].as_f64().unwrap() > 0.9,
                "{f} Hz"
            );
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
    assert!(
        low.reason.contains("proof") && low.proof_particle_steps > 0,
        "{}",
        low.reason
    );
    let high = at(9.0);
    assert_eq!(high.model, Model::Dem, "{}", high.reason);
    assert!(
        high.reason.contains("can leave the floor"),
        "{}",
        high.reason
    );
}

/// `pdamp sweep --estimate`: the particle-steps are the run's, the core-hours the probe's
/// throughput applied to them, `auto` costs only the proof where the screen passes, and the
/// wall time of a schedule is its longest core's.
#[test]
fn the_estimate_costs_the_run_at_the_probed_throughput() {
    use pdamp::study::estimate::{estimate, makespan};
    assert_eq!(makespan(&[3.0, 1.0, 2.0], 1), 6.0);
    assert_eq!(makespan(&[3.0, 1.0, 2.0], 2), 3.0);
    assert_eq!(makespan(&[3.0, 1.0, 2.0], 5), 3.0);
    let mut scene = support::small_scene(40);
    scene.primary.motion = pdamp::scene::Motion::Coupled;
    scene.run.dt_s = 3.5e-7;
    scene.run.duration_s = 6.0;
    let (bed, _) = pdamp::dem::prepare::settle(&scene, |_, _| true).unwrap();
    let e = estimate(
        &scene,
        &bed,
        &[4.0, 9.0],
        2,
        &AtomicBool::new(false),
        |_, _| {},
    )
    .unwrap();
    let steps = 40.0 * (6.0f64 / 3.5e-7).round();
    for r in &e.frequencies {
        assert_eq!(r.particle_steps, steps);
        let hours = steps / r.particle_steps_per_s / 3600.0;
        assert!((r.dem_core_hours / hours - 1.0).abs() < 1e-12);
    }
    let (low, high) = (&e.frequencies[0], &e.frequencies[1]);
    assert_eq!(
        (low.auto_model.as_str(), high.auto_model.as_str()),
        ("lumped", "dem")
    );
    assert!(
        low.auto_core_hours < 0.5 * low.dem_core_hours,
        "10 periods of 4 Hz (2.5 s) < half of 6 s"
    );
    assert_eq!(high.auto_core_hours, high.dem_core_hours);
    assert!((e.dem_core_hours - low.dem_core_hours - high.dem_core_hours).abs() < 1e-15);
    assert_eq!(
        e.dem_wall_hours,
        low.dem_core_hours.max(high.dem_core_hours)
    );
}

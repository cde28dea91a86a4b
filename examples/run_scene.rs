//! Load a scene, run the coupled damper for a few forcing periods from its settled bed (the
//! sweep's start: the bed on the lumped steady state), and print the box amplitude X and the
//! energy ledger's residual.
//!
//!     cargo run --release --example run_scene -- [SCENE.toml] [PERIODS]
//!
//! The scene defaults to the paper's (`scenes/paper.toml`), PERIODS to 5. The settled bed is
//! cached in `$PDAMP_CACHE` or `.pdamp-cache`, as `pdamp run` caches it.

use pdamp::dem::observe::SecondHalf;
use pdamp::dem::DemEngine;
use pdamp::dem::{prepare, ReferenceEngine};
use pdamp::scene::Scene;
use std::path::Path;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = match args.first() {
        Some(path) => Scene::load(Path::new(path)).map_err(|e| format!("{path}: {e}"))?,
        None => Scene::paper(),
    };
    let periods: f64 = match args.get(1) {
        Some(p) => p
            .parse()
            .map_err(|_| format!("PERIODS must be a number, got {p:?}"))?,
        None => 5.0,
    };
    let f_hz = scene.excitation.frequency_hz;
    let dt_s = scene.run.dt_s;
    let steps = (periods / f_hz / dt_s).round() as u64;

    let cache = pdamp::io::cache::default_dir();
    let (bed, _report, _from_cache) = pdamp::study::bed::settled(&scene, &cache, |_, _| true)?;
    let mut engine = ReferenceEngine::new(&scene, prepare::lumped_start(&scene, &bed))
        .map_err(|e| e.to_string())?;
    let at_start = engine.energies();
    // X as the run driver measures it: half peak-to-peak of z over the second half.
    let mut second_half = SecondHalf::new(steps / 2);
    for k in 1..=steps {
        engine.step().map_err(|e| e.to_string())?;
        second_half.observe(k, engine.state.box_z, engine.flows(), engine.time());
    }
    let last = engine.sample(&at_start);
    println!(
        "{} grains at {f_hz} Hz, {periods} periods ({steps} steps of {dt_s:e} s)",
        scene.particles.count
    );
    println!(
        "X = {:.4} mm over the second half (empty box in steady state: {:.4} mm; a few periods \
         from the lumped start are still transient)",
        1e3 * second_half.half_peak_to_peak(),
        1e3 * scene.primary_system().empty_amplitude()
    );
    println!(
        "ledger residual: {:.3e} J ({:.3e} of the energy turned over)",
        last.balance.residual_j, last.balance.relative
    );
    Ok(())
}

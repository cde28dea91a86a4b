//! The benchmark scenes run by a peer, from pdamp's settled state.

use crate::dem::{prepare, State};
use crate::io::FileError;
use crate::liggghts::{deck, runner, Peer, PeerError};
use crate::scene::Scene;
use std::path::Path;

/// Particle-steps per second of `peer` on `scene` starting from `settled`, timed by the
/// peer's own loop timer (set-up and file reading excluded, as for pdamp), on `np` MPI ranks.
pub fn run_peer(
    peer: Peer,
    scene: &Scene,
    settled: &State,
    duration: f64,
    work: &Path,
    np: usize,
) -> Result<f64, PeerError> {
    let dir = work.join(format!("{}-{}-np{np}", peer.name(), scene.hash()));
    std::fs::create_dir_all(&dir).map_err(FileError::io("cannot create", &dir))?;
    let s = scene.clone();
    if s.primary.motion == crate::scene::Motion::Prescribed
        && (s.primary.prescribed_phase_rad + std::f64::consts::FRAC_PI_2).abs() > 1e-12
    {
        return Err(PeerError::Case(
            "the peers' wiggle is z = A sin(ωt): set primary.prescribed_phase_rad = −π/2".into(),
        ));
    }
    let start = prepare::start_state(&s, settled);
    let steps = (duration / s.run.dt_s) as u64;
    let write = |name: &str, text: String| {
        std::fs::write(dir.join(name), text).map_err(FileError::io("cannot write", name))
    };
    write("particles.data", deck::data_file(&s, &start))?;
    write("box.stl", deck::box_stl(&s, 0.0))?;
    write("in.bench", deck::bench_deck(peer, &s, steps))?;
    let log = runner::run_np(peer, &dir, "in.bench", np)?;
    let (secs, n, atoms) = runner::loop_time(&log)
        .ok_or_else(|| PeerError::output(dir.join("log.txt").display(), "no 'Loop time' line"))?;
    if atoms as usize != start.positions.len() {
        return Err(PeerError::Run(format!(
            "{} lost particles: {atoms} of {} left",
            peer.name(),
            start.positions.len()
        )));
    }
    Ok(atoms as f64 * n as f64 / secs)
}

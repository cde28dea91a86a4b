//! The settled-state cache's format: runs at many frequencies start from the same bed without
//! re-settling (issue 2, item 5; [`crate::study::bed::settled`] loads or makes it). One JSON file per preparation hash, with a checksum of its
//! payload so that a truncated or edited file is refused rather than used.

use crate::dem::prepare::SettleReport;
use crate::dem::{State, Vec3};
use crate::io::FileError;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Serialize, Deserialize)]
struct Payload {
    preparation_hash: String,
    pdamp_version: String,
    report: SettleReport,
    /// Per particle: x y z vx vy vz wx wy wz.
    particles: Vec<[f64; 9]>,
    box_z: f64,
    box_v: f64,
}

/// Where the cache lives: `$PDAMP_CACHE`, else `.pdamp-cache` in the working directory.
pub fn default_dir() -> PathBuf {
    std::env::var_os("PDAMP_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(".pdamp-cache"))
}

pub fn path_for(dir: &Path, scene: &Scene) -> PathBuf {
    dir.join(format!(
        "settled-{}.json",
        crate::dem::prepare::preparation_hash(scene)
    ))
}

fn encode(state: &State, report: &SettleReport, scene: &Scene) -> String {
    let particles = particle_rows(state);
    let payload = Payload {
        preparation_hash: crate::dem::prepare::preparation_hash(scene),
        pdamp_version: env!("CARGO_PKG_VERSION").to_string(),
        report: *report,
        particles,
        box_z: state.box_z,
        box_v: state.box_v,
    };
    crate::io::checked_json(&payload)
}

/// Read a cached bed; `Err` says why it cannot be used.
pub fn read(path: &Path, scene: &Scene) -> Result<(State, SettleReport), FileError> {
    let p: Payload = crate::io::read_checked(path, "a settled-state file")?;
    if p.preparation_hash != crate::dem::prepare::preparation_hash(scene) {
        return Err(FileError::malformed(path, "prepared for another scene"));
    }
    if p.particles.len() != scene.particles.count {
        return Err(FileError::malformed(
            path,
            format!(
                "holds {} particles, the scene {}",
                p.particles.len(),
                scene.particles.count
            ),
        ));
    }
    let mut s = state_from_rows(&p.particles);
    s.box_z = p.box_z;
    s.box_v = p.box_v;
    Ok((s, p.report))
}

/// Per particle: x y z vx vy vz wx wy wz (the cache's and the checkpoint's layout).
pub(crate) fn particle_rows(state: &State) -> Vec<[f64; 9]> {
    (0..state.positions.len())
        .map(|i| {
            let (x, v, w) = (state.positions[i], state.velocities[i], state.spins[i]);
            [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z]
        })
        .collect()
}

/// The grains of [`particle_rows`], box at rest at step 0.
pub(crate) fn state_from_rows(rows: &[[f64; 9]]) -> State {
    let mut s = State::at_rest(rows.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect());
    s.velocities = rows.iter().map(|q| Vec3::new(q[3], q[4], q[5])).collect();
    s.spins = rows.iter().map(|q| Vec3::new(q[6], q[7], q[8])).collect();
    s
}

/// Store a settled bed at `path` (the directory is made if needed).
pub fn write(
    path: &Path,
    state: &State,
    report: &SettleReport,
    scene: &Scene,
) -> Result<(), FileError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(FileError::io("cannot create cache", dir))?;
    }
    crate::io::write_atomic(path, encode(state, report, scene).as_bytes())
        .map_err(FileError::io("cannot write", path))
}

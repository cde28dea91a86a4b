//! The settled bed a study starts from: read from the cache, or settled now and stored
//! (issue 2, item 5).

use crate::dem::prepare::{self, SettleReport};
use crate::dem::State;
use crate::io::cache;
use crate::scene::Scene;
use crate::study::error::Error;
use std::path::Path;

/// The settled bed of `scene`: from the cache in `dir` if a valid entry exists, else settled
/// now and stored. Returns whether it came from the cache.
pub fn settled(
    scene: &Scene,
    dir: &Path,
    progress: impl FnMut(f64, f64) -> bool,
) -> Result<(State, SettleReport, bool), Error> {
    let path = cache::path_for(dir, scene);
    if path.exists() {
        match cache::read(&path, scene) {
            Ok((s, r)) => return Ok((s, r, true)),
            Err(why) => eprintln!("pdamp: ignoring cached bed: {why}; settling again"),
        }
    }
    let (state, report) = prepare::settle(scene, progress)?;
    cache::write(&path, &state, &report, scene)?;
    Ok((state, report, false))
}

//! Before a run: the checks a scene must pass once a caller's overrides (the command line's
//! options, a Python call's keywords) are applied (issue 37, item 3; SPEC §3 for the time
//! step). One function for every study that starts runs, so that `run`, `sweep`, `twins` and
//! `gap-scan` refuse the same scenes with the same messages.

use super::error::Error;
use crate::dem::stability;
use crate::scene::Scene;

/// Which checks apply, and whether the overridable ones are overridden.
#[derive(Clone, Copy, Debug)]
pub struct Checks {
    /// Refuse a run shorter than one time step (never overridable). Off for studies whose
    /// length is not `run.duration_s` (the twins' horizon).
    pub duration: bool,
    /// `--force`: a time step above the stability bound, or a forcing the step or the record
    /// cannot follow ([`stability::check_forcing`]), is a warning instead of a refusal.
    pub force: bool,
}

/// Checks `scene` (already validated) at its own frequency, or at each of `sweep_hz` (then an
/// error names its frequency: the impact speed, and so the time-step bound, peaks at
/// resonance). Returns what `--force` overrode, for the caller to warn about.
pub fn admit(scene: &Scene, sweep_hz: Option<&[f64]>, checks: Checks) -> Result<Vec<Error>, Error> {
    if checks.duration {
        stability::check_duration(scene)?;
    }
    let own = [scene.excitation.frequency_hz];
    let mut overridden = Vec::new();
    for &f in sweep_hz.unwrap_or(&own) {
        let mut at = scene.clone();
        at.excitation.frequency_hz = f;
        let refusals = [
            stability::check_time_step(&at).map(|_| ()),
            stability::check_forcing(&at),
        ];
        for e in refusals.into_iter().filter_map(Result::err) {
            let e = match sweep_hz {
                Some(_) => Error::Scene(e).context(format!("{f} Hz")),
                None => Error::Scene(e),
            };
            if !checks.force {
                return Err(e);
            }
            overridden.push(e);
        }
    }
    Ok(overridden)
}

//! Which engine steps a scene: `run.engine` (issue 18). The one place that names every
//! engine; drivers call [`build`] and [`resume`] and see only [`DemEngine`].

use crate::dem::engine::{Carry, DemEngine, ResumeError, State, StepError};
use crate::scene::{EngineKind, Scene};

/// The engine the scene asks for (`run.engine`), started from `state` with its forces evaluated.
pub fn build(scene: &Scene, state: State) -> Result<Box<dyn DemEngine>, StepError> {
    Ok(match scene.run.engine {
        EngineKind::Reference => {
            Box::new(crate::dem::reference::ReferenceEngine::new(scene, state)?)
        }
        EngineKind::Fast => Box::new(crate::dem::fast::FastEngine::new(scene, state)?),
    })
}

/// The engine the scene asks for, continuing from a checkpointed state and carry.
pub fn resume(
    scene: &Scene,
    state: State,
    carry: Carry,
) -> Result<Box<dyn DemEngine>, ResumeError> {
    Ok(match scene.run.engine {
        EngineKind::Reference => Box::new(crate::dem::reference::ReferenceEngine::resume(
            scene, state, carry,
        )?),
        EngineKind::Fast => Box::new(crate::dem::fast::FastEngine::resume(scene, state, carry)?),
    })
}

//! The DEM core: contact law, neighbour list, walls, integrator, energy ledger, preparation
//! and stability bounds. No I/O happens here.

pub mod collide;
pub mod contact;
pub mod integrator;
pub mod ledger;
pub mod neighbours;
pub mod observe;
pub mod prepare;
pub mod rng;
pub mod stability;
pub mod walls;

/// Revision of the step's floating-point path, part of the settled-bed cache key. Settling is
/// chaotic, so any change to the order or form of the force arithmetic gives another bed; bump
/// this with such a change so that cached beds from older code are not reused.
pub const ENGINE_REVISION: u32 = 2;

/// Three-vector of f64 used throughout the core.
pub type Vec3 = nalgebra::Vector3<f64>;

pub use integrator::{Engine, State, StepError};

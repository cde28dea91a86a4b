//! The DEM core: contact law, neighbour list, walls, the two engines (the reference engine,
//! [`mod@reference`], and the fast one, [`fast`], which the reference checks), energy ledger,
//! preparation and stability bounds. No I/O happens here.
//!
//! ```
//! // A sphere dropped on the floor at 0.1 m/s rebounds with the restitution of eq. 1's law.
//! use pdamp::dem::collide::{collide, Pair};
//! use pdamp::scene::Scene;
//! let c = collide(&Scene::paper(), Pair::Pw, 0.1, 8.75e-8).unwrap();
//! assert!(c.e > 0.8 && c.e < 1.0, "e = {}", c.e);
//! ```

pub mod collide;
pub mod contact;
pub mod engine;
pub mod fast;
pub mod ledger;
pub mod neighbours;
pub mod observe;
pub mod pool;
pub mod prepare;
pub mod reference;
pub mod rng;
pub mod select;
pub mod stability;
pub mod walls;

/// Revision of the step's floating-point path, part of the settled-bed cache key. Settling is
/// chaotic, so any change to the order or form of the force arithmetic gives another bed; bump
/// this with such a change so that cached beds from older code are not reused.
pub const ENGINE_REVISION: u32 = 2;

/// Three-vector of f64 used throughout the core.
pub type Vec3 = nalgebra::Vector3<f64>;

pub use engine::DemEngine;
pub use engine::{State, StepError};
pub use reference::ReferenceEngine;

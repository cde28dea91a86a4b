//! pdamp: a particle damper simulated with the Discrete Element Method, and the nonlinear
//! time-series analysis of its motion (Sánchez & Carlevaro; SPEC.md).
//!
//! - [`dem`]: the physics core (contact law, neighbour list, walls, integrator, ledger,
//!   preparation, stability). No I/O.
//! - [`sdof`]: the primary system; [`models`]: the cheaper damper models (lumped, impact).
//! - [`analysis`]: the time-series methods, pure functions over `&[f64]`.
//! - [`scene`]: scene files and their validation.
//! - [`io`] and [`cli`]: files, plots and the command line, at the edge.

// `!(x > 0.0)` is how the code rejects NaN together with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod analysis;
pub mod cli;
pub mod dem;
pub mod io;
pub mod liggghts;
pub mod models;
pub mod scene;
pub mod sdof;
pub mod systems;

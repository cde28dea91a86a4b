//! pdamp: a particle damper simulated with the Discrete Element Method, and the nonlinear
//! time-series analysis of its motion (Sánchez & Carlevaro; SPEC.md).
//!
//! The layers read top-down; a module calls only those below it (`tests/layers.rs`):
//!
//! 1. [`cli`]: the command line, one file per subcommand.
//! 2. [`study`]: what drives the engine and the analysis through runs: the run driver, the
//!    sweep, the speed–accuracy chart, the gap scan, the cheaper models' runs, `verify`, the
//!    paper's figures, the settled bed.
//! 3. [`liggghts`]: the peers (LIGGGHTS, LAMMPS): decks written from pdamp's scenes, runs,
//!    parsers, the committed comparisons.
//! 4. [`io`]: formats only: series tables, snapshots, checkpoints, the bed cache, plots,
//!    progress bars.
//! 5. [`dem`] (the physics core: contact law, neighbour list, walls, integrator, ledger,
//!    preparation, stability; no I/O), [`analysis`] (pure functions over `&[f64]`, one file
//!    per method), [`models`] (the lumped and impact dampers), [`accuracy`] (the chart's
//!    variants and the collision ODE reference), [`systems`] (known dynamical systems).
//! 6. [`scene`] (scene files and their validation), [`sdof`] (the primary system),
//!    [`parallel`] (the one parallel map).
//!
//! ```
//! // The paper's scene, one collision of its contact law, and the empty box's response.
//! let scene = pdamp::scene::Scene::paper();
//! let hit = pdamp::dem::collide::collide(&scene, pdamp::dem::collide::Pair::Pp, 1.0, 8.75e-8).unwrap();
//! assert!(hit.e > 0.5 && hit.e < 1.0);
//! assert!(scene.primary_system().empty_amplitude() > 0.0);
//! ```

// `!(x > 0.0)` is how the code rejects NaN together with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod analysis;
pub mod cli;
pub mod dem;
pub mod io;
pub mod liggghts;
pub mod models;
pub mod parallel;
pub mod scene;
pub mod sdof;
pub mod study;
pub mod systems;

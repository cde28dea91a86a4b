//! Studies: what drives the engine and the analysis through one run or many — the run
//! driver, the frequency sweep, the speed–accuracy chart, the gap scan, the cheaper models'
//! runs, `pdamp verify` and the paper's figures. A study calls down into [`crate::dem`],
//! [`crate::analysis`], [`crate::models`] and [`crate::scene`], and writes through the
//! formats of [`crate::io`]; the command line ([`crate::cli`]) calls the studies.
//!
//! The run driver ([`run`]) lives here rather than in `io`: it steps an engine and decides
//! when to sample, checkpoint and stop, which is the work of a study; the files it writes are
//! `io`'s formats ([`crate::io::checkpoint`], [`crate::io::snapshot`], [`crate::io::series`]).
//!
//! Every study returns its errors as [`error::Error`], whose kinds (a file, an option, a
//! scene key, an analysis, a step, …) a caller matches; its message is what `pdamp` prints.
//!
//! ```
//! // The paper's protocol as a sweep plan: 0.5–30 Hz by 0.5 Hz, both ends included.
//! let f = pdamp::study::sweep::parse_frequencies("0.5:30:0.5").unwrap();
//! assert_eq!((f.len(), f[0], f[59]), (60, 0.5, 30.0));
//! // A bad list is an error of the option that gave it.
//! let e = pdamp::study::sweep::parse_frequencies("5:1:1").unwrap_err();
//! assert!(matches!(e, pdamp::study::error::Error::Option { ref option, .. } if option == "--freqs"));
//! ```

pub mod admit;
pub mod analyze;
pub mod auto;
pub mod bed;
pub mod chart;
pub mod error;
pub mod estimate;
pub mod figures;
pub mod gapscan;
pub mod model_runs;
pub mod run;
pub mod sweep;
pub mod twins;
pub mod verify;
pub mod windows;
pub mod witnesses;

//! Why a study could not be done (issue 36, item 3): one error type for the studies' public
//! API (a run, a sweep, twins, witnesses, windows, the model choice), whose kinds a caller
//! (a Rust program, the Python package) can match, each carrying what its message names.
//! The message ([`fmt::Display`]) is what `pdamp` prints; the command line turns it into its
//! `String` at the edge.

use std::fmt;
use std::path::Path;

use crate::analysis::AnalysisError;
use crate::dem::engine::{ResumeError, StepError};
use crate::dem::prepare::SettleError;
use crate::io::checkpoint::CheckpointError;
use crate::io::plot::PlotError;
use crate::io::record::RecordError;
use crate::io::FileError;
use crate::models::ModelError;
use crate::scene::SceneError;

/// What went wrong in a study, by kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A scene file or key (also after the command line's overrides).
    Scene(SceneError),
    /// A run's record (its compact per-period files).
    Record(RecordError),
    /// A run's checkpoint.
    Checkpoint(CheckpointError),
    /// An analysis method refused its input.
    Analysis(AnalysisError),
    /// The engine could not take a step.
    Step(StepError),
    /// The bed could not be settled.
    Settle(SettleError),
    /// A checkpoint's carry does not fit its state (the engine refused to resume).
    Resume(ResumeError),
    /// A file or directory that could not be used: not read, made or written, or not what
    /// pdamp writes there.
    File(FileError),
    /// A cheap model (lumped, impact) gave no amplitude.
    Model(ModelError),
    /// A figure that could not be drawn or saved.
    Plot(PlotError),
    /// A value of an option or a plan outside what it may be; `option` as the command line
    /// spells it (`--freqs`, `--band`) or the plan's field.
    Option { option: String, message: String },
    /// Something the study needs is not there or not so (no finished frequency, no twins,
    /// a run that is not driven); the message says what.
    Unavailable(String),
    /// Stopped by Ctrl-C or SIGTERM; what was written is kept.
    Interrupted(String),
    /// A run stopped before its end (a guard, a failed write); the run's summary says why,
    /// and what it wrote is kept.
    Stopped(String),
    /// A bug (a panic in one task of a study), caught so that the others go on.
    Bug(String),
    /// `source`, in the context `what` names (a frequency, a file, a step of the study).
    Context { what: String, source: Box<Error> },
}

impl Error {
    /// An I/O failure on `path` ([`FileError::Io`]), for `map_err`.
    pub fn io(
        action: &'static str,
        path: impl AsRef<Path>,
    ) -> impl FnOnce(std::io::Error) -> Error {
        let f = FileError::io(action, path);
        move |e| Error::File(f(e))
    }

    /// A file that is not what pdamp writes there ([`FileError::Malformed`]).
    pub fn malformed(path: impl AsRef<Path>, what: impl Into<String>) -> Error {
        Error::File(FileError::malformed(path, what))
    }

    /// A value outside its bounds.
    pub fn option(option: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Option {
            option: option.into(),
            message: message.into(),
        }
    }

    /// `self` in the context `what` (its message is "`what`: `self`").
    pub fn context(self, what: impl Into<String>) -> Error {
        Error::Context {
            what: what.into(),
            source: Box::new(self),
        }
    }

    /// The innermost error, under every [`Error::Context`].
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { source, .. } => source.root(),
            e => e,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Scene(e) => write!(f, "{e}"),
            Error::Record(e) => write!(f, "{e}"),
            Error::Checkpoint(e) => write!(f, "{e}"),
            Error::Analysis(e) => write!(f, "{e}"),
            Error::Step(e) => write!(f, "{e}"),
            Error::Settle(e) => write!(f, "{e}"),
            Error::Resume(e) => write!(f, "{e}"),
            Error::File(e) => write!(f, "{e}"),
            Error::Plot(e) => write!(f, "{e}"),
            Error::Model(e) => write!(f, "{e}"),
            Error::Option { message, .. } => write!(f, "{message}"),
            Error::Unavailable(m) | Error::Interrupted(m) | Error::Stopped(m) | Error::Bug(m) => {
                write!(f, "{m}")
            }
            Error::Context { what, source } => write!(f, "{what}: {source}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<Error> for String {
    fn from(e: Error) -> String {
        e.to_string()
    }
}

/// Each module's error as its kind of [`Error`], for `?`.
macro_rules! kinds {
    ($($source:ty => $kind:ident),* $(,)?) => {
        $(impl From<$source> for Error {
            fn from(e: $source) -> Error {
                Error::$kind(e)
            }
        })*
    };
}

kinds! {
    SceneError => Scene,
    RecordError => Record,
    CheckpointError => Checkpoint,
    AnalysisError => Analysis,
    StepError => Step,
    SettleError => Settle,
    ResumeError => Resume,
    FileError => File,
    PlotError => Plot,
    ModelError => Model,
}

//! The peers: LIGGGHTS 3.8 and LAMMPS decks written from pdamp's own scenes and states,
//! run beside pdamp, their logs parsed (SPEC §4). This is I/O at the edge; the mapping of
//! coefficients is in [`mapping`].
//!
//! ```
//! // The LIGGGHTS deck of a head-on collision case, written from pdamp's own scene.
//! use pdamp::liggghts::cases;
//! let case = cases::find("pp-0.1").unwrap();
//! let setup = cases::setup(&case, &pdamp::scene::Scene::paper(), None).unwrap();
//! let deck = cases::deck(&setup);
//! assert!(deck.contains("pair_style"));
//! ```

pub mod bench;
pub mod cases;
pub mod committed;
pub mod deck;
pub mod mapping;
pub mod runner;
pub mod setup;
pub mod steady;

/// Which peer program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Peer {
    Liggghts,
    Lammps,
}

impl Peer {
    pub fn name(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lammps",
        }
    }

    /// The executable (Debian packages `liggghts` and `lammps`).
    pub fn binary(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::Lammps => "lmp",
        }
    }
}

/// Why a comparison with a peer could not be made (issue 36, item 3); the message
/// ([`std::fmt::Display`]) is what `pdamp` prints.
#[derive(Clone, Debug, PartialEq)]
pub enum PeerError {
    /// The peer could not be started (not installed, not executable).
    Start(String),
    /// It ran and failed: its status and its own ERROR lines.
    Run(String),
    /// Its output or a reference table is not what the deck or pdamp writes: the file (or the
    /// name it was given), the line when one is wrong, and what.
    Output {
        name: String,
        line: Option<usize>,
        what: String,
    },
    /// The committed reference does not belong to this case (stale, other quantities).
    Reference(String),
    /// A case that does not exist or cannot be set up or evaluated so.
    Case(String),
    /// pdamp's side of the comparison could not be stepped.
    Step(crate::dem::StepError),
    /// pdamp's side of the comparison could not be analysed.
    Analysis(crate::analysis::AnalysisError),
    /// A file of the case could not be read or written.
    File(crate::io::FileError),
}

impl PeerError {
    /// A wrong line `line` (0-based) of `name`.
    pub fn at(name: &str, line: usize, what: impl Into<String>) -> PeerError {
        PeerError::Output {
            name: name.to_string(),
            line: Some(line + 1),
            what: what.into(),
        }
    }

    /// A wrong `name` as a whole.
    pub fn output(name: impl std::fmt::Display, what: impl Into<String>) -> PeerError {
        PeerError::Output {
            name: name.to_string(),
            line: None,
            what: what.into(),
        }
    }
}

impl std::fmt::Display for PeerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PeerError::Start(m)
            | PeerError::Run(m)
            | PeerError::Reference(m)
            | PeerError::Case(m) => {
                write!(f, "{m}")
            }
            PeerError::Output {
                name,
                line: Some(l),
                what,
            } => write!(f, "{name}:{l}: {what}"),
            PeerError::Output { name, what, .. } => write!(f, "{name}: {what}"),
            PeerError::Step(e) => write!(f, "{e}"),
            PeerError::Analysis(e) => write!(f, "{e}"),
            PeerError::File(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PeerError {}

impl From<PeerError> for String {
    fn from(e: PeerError) -> String {
        e.to_string()
    }
}

impl From<crate::dem::StepError> for PeerError {
    fn from(e: crate::dem::StepError) -> PeerError {
        PeerError::Step(e)
    }
}

impl From<crate::analysis::AnalysisError> for PeerError {
    fn from(e: crate::analysis::AnalysisError) -> PeerError {
        PeerError::Analysis(e)
    }
}

impl From<crate::io::FileError> for PeerError {
    fn from(e: crate::io::FileError) -> PeerError {
        PeerError::File(e)
    }
}

/// `f` over every item, one thread each, results in order: the few runs of a case (an
/// ensemble of LIGGGHTS processes, or pdamp's runs beside them) at once. A panic in one is
/// reported as that item's error.
pub fn each_at_once<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, PeerError> + Sync,
) -> Vec<Result<R, PeerError>> {
    let never = std::sync::atomic::AtomicBool::new(false);
    crate::parallel::map(items, items.len(), &never, |task| f(task.item), |_| {})
        .into_iter()
        .map(|r| match r {
            Some(Ok(r)) => r,
            Some(Err(p)) => Err(PeerError::Run(format!("a run panicked: {}", p.0))),
            None => Err(PeerError::Run("not run".into())),
        })
        .collect()
}

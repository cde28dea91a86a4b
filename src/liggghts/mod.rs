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

/// `f` over every item, one thread each, results in order: the few runs of a case (an
/// ensemble of LIGGGHTS processes, or pdamp's runs beside them) at once. A panic in one is
/// reported as that item's error.
pub fn each_at_once<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, String> + Sync,
) -> Vec<Result<R, String>> {
    let never = std::sync::atomic::AtomicBool::new(false);
    crate::parallel::map(items, items.len(), &never, |task| f(task.item), |_| {})
        .into_iter()
        .map(|r| match r {
            Some(Ok(r)) => r,
            Some(Err(p)) => Err(format!("a run panicked: {}", p.0)),
            None => Err("not run".into()),
        })
        .collect()
}

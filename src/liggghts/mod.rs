//! The peers: LIGGGHTS 3.8 and LAMMPS decks written from pdamp's own scenes and states,
//! run beside pdamp, their logs parsed (SPEC §4). This is I/O at the edge; the mapping of
//! coefficients is in [`mapping`].

pub mod bench;
pub mod cases;
pub mod deck;
pub mod mapping;
pub mod reference;
pub mod runner;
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
    std::thread::scope(|scope| {
        let f = &f;
        let handles: Vec<_> = items.iter().map(|x| scope.spawn(move || f(x))).collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("a run panicked".into())))
            .collect()
    })
}

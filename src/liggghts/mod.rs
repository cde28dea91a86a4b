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

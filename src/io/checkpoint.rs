//! Checkpoints of a run (issue 6, item 2): the state, the engine's carry and what the driver has
//! accumulated, so that `pdamp run --resume DIR` continues bit-identically. One JSON file with a
//! checksum of its payload, written atomically: a run killed while writing keeps the previous
//! checkpoint, and a damaged file is refused rather than resumed from.

use crate::dem::engine::Carry;
use crate::dem::ledger::Energies;
use crate::dem::prepare::SettleReport;
use crate::dem::State;
use crate::io::cache::{particle_rows, state_from_rows};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const FILE_NAME: &str = "checkpoint.json";
const FORMAT: &str = "pdamp-checkpoint 1";

/// What the driver has accumulated up to the checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Driver {
    /// Energies at t = 0, the ledger's reference.
    pub start: Energies,
    /// Box extremes and dissipation over the second half.
    pub stats: crate::dem::observe::SecondHalf,
    /// Length of series.csv at the checkpoint, bytes; rows after it are cut on resume.
    pub series_bytes: u64,
    pub files: Vec<String>,
    /// The compact record's accumulator (`analysis::record`), None for an undriven scene.
    /// The three record fields are left out of the file at their defaults, so a checkpoint
    /// written before them reads back with its checksum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recorder: Option<crate::analysis::record::Recorder>,
    /// Lengths of `record-periods.csv` and `record-resampled.csv` at the checkpoint, bytes.
    #[serde(default, skip_serializing_if = "no_bytes")]
    pub record_bytes: (u64, u64),
    /// Only the compact record is written, no series.csv (`--record analysis`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub record_only: bool,
}

fn no_bytes(b: &(u64, u64)) -> bool {
    *b == (0, 0)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: String,
    pub pdamp_version: String,
    /// [`crate::dem::ENGINE_REVISION`] of the writer: another revision would not continue
    /// bit-identically.
    pub engine_revision: u32,
    /// The scene of the run, whole: the resumed run needs no other input.
    pub scene_toml: String,
    pub scene_hash: String,
    pub snapshot_interval_s: Option<f64>,
    pub checkpoint_every_s: f64,
    pub settled: Option<SettleReport>,
    pub settled_from_cache: bool,
    pub step: u64,
    pub box_z: f64,
    pub box_v: f64,
    /// Per particle: x y z vx vy vz wx wy wz.
    pub particles: Vec<[f64; 9]>,
    pub carry: Carry,
    pub driver: Driver,
}

impl Checkpoint {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        scene_toml: String,
        scene_hash: String,
        snapshot_interval_s: Option<f64>,
        checkpoint_every_s: f64,
        settled: Option<(SettleReport, bool)>,
        state: &State,
        carry: Carry,
        driver: Driver,
    ) -> Checkpoint {
        Checkpoint {
            format: FORMAT.into(),
            pdamp_version: env!("CARGO_PKG_VERSION").into(),
            engine_revision: crate::dem::ENGINE_REVISION,
            scene_toml,
            scene_hash,
            snapshot_interval_s,
            checkpoint_every_s,
            settled: settled.map(|s| s.0),
            settled_from_cache: settled.is_some_and(|s| s.1),
            step: state.step,
            box_z: state.box_z,
            box_v: state.box_v,
            particles: particle_rows(state),
            carry,
            driver,
        }
    }

    pub fn state(&self) -> State {
        let mut s = state_from_rows(&self.particles);
        s.box_z = self.box_z;
        s.box_v = self.box_v;
        s.step = self.step;
        s
    }
}

pub fn path_in(dir: &Path) -> PathBuf {
    dir.join(FILE_NAME)
}

/// Why a checkpoint could not be read or written (issue 36, item 3). Each kind names its
/// file; the message ([`std::fmt::Display`]) is what `pdamp` prints, starting with the name.
#[derive(Clone, Debug, PartialEq)]
pub enum CheckpointError {
    /// No checkpoint in the run directory.
    Missing { path: PathBuf },
    /// The file could not be read (`writing` false) or written.
    Io {
        path: PathBuf,
        writing: bool,
        message: String,
    },
    /// Not a whole, unedited checkpoint (it does not parse, or its checksum fails).
    Damaged { name: String, what: String },
    /// Written by another pdamp or engine revision: a resume would not be bit-identical.
    OtherVersion {
        name: String,
        version: String,
        engine_revision: u32,
    },
    /// A payload that does not hang together (another format, a scene that does not parse,
    /// counts that disagree, a non-finite number).
    Inconsistent { name: String, what: String },
}

impl std::fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CheckpointError::Missing { path } => write!(
                f,
                "{}: no checkpoint (was the run started with --checkpoint-every?)",
                path.display()
            ),
            CheckpointError::Io {
                path,
                writing: true,
                message,
            } => write!(f, "cannot write {}: {message}", path.display()),
            CheckpointError::Io { path, message, .. } => {
                write!(f, "{}: {message}", path.display())
            }
            CheckpointError::Damaged { name, what } => write!(f, "{name}: {what}"),
            CheckpointError::OtherVersion {
                name,
                version,
                engine_revision,
            } => write!(
                f,
                "{name}: written by pdamp {version} (engine revision {engine_revision}), this is \
                 {} (revision {}); a resumed run would not be bit-identical",
                env!("CARGO_PKG_VERSION"),
                crate::dem::ENGINE_REVISION
            ),
            CheckpointError::Inconsistent { name, what } => write!(f, "{name}: {what}"),
        }
    }
}

impl std::error::Error for CheckpointError {}

impl From<CheckpointError> for String {
    fn from(e: CheckpointError) -> String {
        e.to_string()
    }
}

pub fn write(dir: &Path, cp: &Checkpoint) -> Result<(), CheckpointError> {
    let text = crate::io::checked_json(cp);
    let path = path_in(dir);
    crate::io::write_atomic(&path, text.as_bytes()).map_err(|e| CheckpointError::Io {
        path: path.clone(),
        writing: true,
        message: e.to_string(),
    })
}

/// The checkpoint in `dir`; `Err` names the file and what is wrong with it.
pub fn read(dir: &Path) -> Result<Checkpoint, CheckpointError> {
    let path = path_in(dir);
    if !path.exists() {
        return Err(CheckpointError::Missing { path });
    }
    let text = std::fs::read_to_string(&path).map_err(|e| CheckpointError::Io {
        path: path.clone(),
        writing: false,
        message: e.to_string(),
    })?;
    parse(&text, &path.display().to_string())
}

/// A checkpoint from its text; `name` names the file in the error. Refuses a damaged file
/// (checksum), another format or engine revision, and a payload that does not hang together
/// (a scene that does not parse, counts that disagree, a non-finite number).
pub fn parse(text: &str, name: &str) -> Result<Checkpoint, CheckpointError> {
    let inconsistent = |what: String| CheckpointError::Inconsistent {
        name: name.to_string(),
        what,
    };
    let cp: Checkpoint = crate::io::parse_checked(text, "a pdamp checkpoint").map_err(|what| {
        CheckpointError::Damaged {
            name: name.to_string(),
            what,
        }
    })?;
    if cp.format != FORMAT {
        return Err(inconsistent(format!(
            "format {:?}, this pdamp reads {FORMAT:?}",
            cp.format
        )));
    }
    if cp.pdamp_version != env!("CARGO_PKG_VERSION")
        || cp.engine_revision != crate::dem::ENGINE_REVISION
    {
        return Err(CheckpointError::OtherVersion {
            name: name.to_string(),
            version: cp.pdamp_version.clone(),
            engine_revision: cp.engine_revision,
        });
    }
    let scene = crate::scene::Scene::from_toml(&cp.scene_toml)
        .map_err(|e| inconsistent(format!("its scene does not parse: {e}")))?;
    let n = cp.particles.len();
    if n != scene.particles.count || cp.carry.force.len() != n || cp.carry.torque.len() != n {
        return Err(inconsistent(format!(
            "{n} particle rows, {} forces and {} torques for a scene of {} particles",
            cp.carry.force.len(),
            cp.carry.torque.len(),
            scene.particles.count
        )));
    }
    let finite = cp.particles.iter().flatten().all(|x| x.is_finite())
        && cp.box_z.is_finite()
        && cp.box_v.is_finite();
    if !finite {
        return Err(inconsistent("a non-finite position or velocity".into()));
    }
    Ok(cp)
}

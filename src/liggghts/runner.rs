//! Running a peer on a written case and reading its log.

use crate::io::FileError;
use crate::liggghts::{Peer, PeerError};
use std::path::Path;
use std::process::Command;

/// Run `peer` on `deck` (a file name inside `dir`), stdout to `log.txt` in `dir` (LIGGGHTS'
/// `-screen none` crashes this build once a mesh is read: SPEC §4). Returns the log text, or
/// an error quoting the peer's own ERROR lines.
pub fn run(peer: Peer, dir: &Path, deck: &str) -> Result<String, PeerError> {
    run_np(peer, dir, deck, 1)
}

/// As [`run`], with `mpirun -np N` when N > 1 (`--allow-run-as-root`: this machine runs as root).
pub fn run_np(peer: Peer, dir: &Path, deck: &str, np: usize) -> Result<String, PeerError> {
    let log = dir.join("log.txt");
    let out = std::fs::File::create(&log).map_err(FileError::io("cannot create", &log))?;
    let mut cmd = if np > 1 {
        let mut c = Command::new("mpirun");
        c.args(["--allow-run-as-root", "-np", &np.to_string(), peer.binary()]);
        c
    } else {
        Command::new(peer.binary())
    };
    let status = cmd
        .current_dir(dir)
        .args(["-in", deck, "-log", "none"])
        .stdout(out)
        .stderr(std::process::Stdio::piped())
        .output();
    let status = match status {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(PeerError::Start(format!(
                "`{}` not found: install it with `apt-get install -y {}`",
                peer.binary(),
                peer_package(peer)
            )))
        }
        Err(e) => {
            return Err(PeerError::Start(format!(
                "cannot start {}: {e}",
                peer.binary()
            )))
        }
    };
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let errors: Vec<&str> = text.lines().filter(|l| l.contains("ERROR")).collect();
    if !status.status.success() || !errors.is_empty() {
        let stderr = String::from_utf8_lossy(&status.stderr);
        return Err(PeerError::Run(format!(
            "{} failed ({}) in {}:\n{}{}",
            peer.binary(),
            status.status,
            dir.display(),
            errors.join("\n"),
            if errors.is_empty() {
                stderr.lines().rev().take(5).collect::<Vec<_>>().join("\n")
            } else {
                String::new()
            }
        )));
    }
    Ok(text)
}

fn peer_package(peer: Peer) -> &'static str {
    match peer {
        Peer::Liggghts => "liggghts",
        Peer::Lammps => "lammps",
    }
}

/// Seconds, steps and atoms from the log's "Loop time of S on P procs for N steps with A atoms".
pub fn loop_time(log: &str) -> Option<(f64, u64, u64)> {
    let line = log.lines().rev().find(|l| l.starts_with("Loop time of"))?;
    let w: Vec<&str> = line.split_whitespace().collect();
    let secs = w.get(3)?.parse().ok()?;
    let steps = w
        .iter()
        .position(|&x| x == "for")
        .and_then(|i| w.get(i + 1))
        .and_then(|s| s.parse().ok())?;
    let atoms = w
        .iter()
        .position(|&x| x == "with")
        .and_then(|i| w.get(i + 1))
        .and_then(|s| s.parse().ok())?;
    Some((secs, steps, atoms))
}

/// The version banner of a LIGGGHTS or LAMMPS log (its first line naming the version).
pub fn version(log: &str) -> String {
    log.lines()
        .find(|l| l.contains("Version") || l.starts_with("LAMMPS ("))
        .unwrap_or("unknown version")
        .trim()
        .to_string()
}

//! One writer per run directory (issue 17, item 3): a lock file beside it, created
//! atomically (`create_new`), naming its holder: PID, host, boot, the process's start time and
//! the wall-clock start. A second writer finds it and learns who holds it; a lock whose holder
//! is gone is taken over, with a message:
//! - same host and boot, and no process with that PID and start time: the holder is dead
//!   (SIGKILL, a crash, a node that lost power and came back has another boot id);
//! - another host (or a system without `/proc`, where no start time is known): the holder
//!   cannot be asked, so its lock is trusted for [`FOREIGN_STALE_S`] after it was taken (a
//!   cluster job longer than that must rerun), then taken over.
//!
//! The lock is released when the [`Lock`] is dropped, whatever the outcome of the run.

use crate::io::FileError;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// How long a lock taken on another host is trusted, s (a week: longer than any run of the
/// paper's protocol, 3 h at 8 Hz on one core).
pub const FOREIGN_STALE_S: u64 = 7 * 24 * 3600;

/// Who holds a lock.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    pub pid: u32,
    pub host: String,
    /// `/proc/sys/kernel/random/boot_id`: PIDs mean nothing across a reboot.
    pub boot_id: String,
    /// The holder's start time in clock ticks since boot (`/proc/PID/stat` field 22), so a
    /// reused PID is not mistaken for the holder.
    pub process_start: u64,
    /// When the lock was taken, s since 1970, and as ISO 8601.
    pub since_unix_s: u64,
    pub since_utc: String,
}

impl Holder {
    /// This process.
    pub fn me() -> Holder {
        let pid = std::process::id();
        Holder {
            pid,
            host: hostname(),
            boot_id: boot_id(),
            process_start: process_start(pid).unwrap_or(0),
            since_unix_s: now_unix_s(),
            since_utc: crate::io::utc_now(),
        }
    }

    /// Whether the holder is still running (see the module's rules).
    pub fn alive(&self) -> bool {
        // Another host, or a system without /proc (no process start time was recorded): the
        // holder cannot be asked, so its lock is trusted for FOREIGN_STALE_S.
        if self.host != hostname() || self.process_start == 0 {
            return now_unix_s().saturating_sub(self.since_unix_s) < FOREIGN_STALE_S;
        }
        self.boot_id == boot_id() && process_start(self.pid) == Some(self.process_start)
    }

    pub fn describe(&self) -> String {
        format!("pid {} on {} since {}", self.pid, self.host, self.since_utc)
    }
}

/// A held lock; dropping it removes the file.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
}

/// What became of an attempt to lock.
#[derive(Debug)]
pub enum Attempt {
    /// Ours; `took_over` names the dead holder whose lock was replaced.
    Taken {
        lock: Lock,
        took_over: Option<Holder>,
    },
    /// Another live process holds it.
    Busy(Holder),
}

/// Lock `path` for this process.
pub fn acquire(path: &Path) -> Result<Attempt, FileError> {
    let mut took_over = None;
    // Two rounds: the second after removing a dead holder's lock (another process may have
    // taken it in between; then it is busy).
    for _ in 0..2 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
        {
            Ok(mut f) => {
                let me = serde_json::to_string(&Holder::me()).expect("serialises");
                f.write_all(me.as_bytes())
                    .and_then(|_| f.sync_all())
                    .map_err(FileError::io("cannot write", path))?;
                return Ok(Attempt::Taken {
                    lock: Lock {
                        path: path.to_path_buf(),
                    },
                    took_over,
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                // A lock that does not read may be in the microseconds between its creation
                // and its write: look once more before calling it stale.
                let holder = read(path).or_else(|| {
                    std::thread::sleep(std::time::Duration::from_millis(50));
                    read(path)
                });
                match holder {
                    Some(h) if h.alive() => return Ok(Attempt::Busy(h)),
                    h => took_over = h.or(took_over),
                }
                match std::fs::remove_file(path) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(FileError::io("cannot remove stale", path)(e)),
                }
            }
            Err(e) => return Err(FileError::io("cannot create", path)(e)),
        }
    }
    match read(path) {
        Some(h) => Ok(Attempt::Busy(h)),
        None => Err(FileError::Io {
            action: "",
            path: path.to_path_buf(),
            message: "another process keeps taking this lock; try again".into(),
        }),
    }
}

/// The holder recorded in `path`, if it reads.
pub fn read(path: &Path) -> Option<Holder> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown-host".into())
}

fn boot_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// Field 22 of `/proc/PID/stat` (after the parenthesised command name, which may hold
/// spaces); None when there is no such process.
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = &stat[stat.rfind(')')? + 1..];
    // After ")": field 3 (state) is the first; starttime is field 22, the 20th here.
    after.split_whitespace().nth(19)?.parse().ok()
}

fn now_unix_s() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

//! Formats at the edge: time series tables, particle snapshots, checkpoints, the
//! settled-state cache, plots, and progress on a terminal. Nothing here steps an engine or
//! runs an analysis; the studies ([`crate::study`]) do, and write through these.
//!
//! ```
//! // A CSV series read by column name, as `pdamp analyze` reads its input.
//! use pdamp::io::series::{Column, Table};
//! let table = Table::parse("t,z\n0,1.5\n0.1,2.5\n").unwrap();
//! assert_eq!(table.column(&Column::Name("z".into())).unwrap(), vec![1.5, 2.5]);
//! ```

pub mod cache;
pub mod checkpoint;
pub mod lock;
pub mod plot;
pub mod progress;
pub mod record;
pub mod series;
pub mod shell;
pub mod snapshot;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file or directory that could not be used (issue 36, item 3): the error of this layer's
/// formats that have no error of their own (the cache, the locks, the checksummed JSON), and
/// the file kinds of [`crate::study::error::Error`]. The message ([`std::fmt::Display`]) is
/// what `pdamp` prints.
#[derive(Clone, Debug, PartialEq)]
pub enum FileError {
    /// It could not be read (`action` empty), or made, opened, written, removed (`action`
    /// says which: "cannot create", "cannot write").
    Io {
        action: &'static str,
        path: PathBuf,
        message: String,
    },
    /// It is not what pdamp writes there (`what` says how), or not for this scene.
    Malformed { path: PathBuf, what: String },
}

impl FileError {
    /// An I/O failure on `path`, for `map_err`.
    pub fn io(
        action: &'static str,
        path: impl AsRef<Path>,
    ) -> impl FnOnce(std::io::Error) -> FileError {
        let path = path.as_ref().to_path_buf();
        move |e| FileError::Io {
            action,
            path,
            message: e.to_string(),
        }
    }

    /// A file that is not what pdamp writes there.
    pub fn malformed(path: impl AsRef<Path>, what: impl Into<String>) -> FileError {
        FileError::Malformed {
            path: path.as_ref().to_path_buf(),
            what: what.into(),
        }
    }
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FileError::Io {
                action: "",
                path,
                message,
            } => write!(f, "{}: {message}", path.display()),
            FileError::Io {
                action,
                path,
                message,
            } => write!(f, "{action} {}: {message}", path.display()),
            FileError::Malformed { path, what } => write!(f, "{}: {what}", path.display()),
        }
    }
}

impl std::error::Error for FileError {}

impl From<FileError> for String {
    fn from(e: FileError) -> String {
        e.to_string()
    }
}

/// JSON of `payload` wrapped with an FNV-1a checksum of its serialisation (the settled-bed
/// cache and the checkpoints): a file cut short or edited is refused by [`read_checked`].
pub(crate) fn checked_json<T: serde::Serialize>(payload: &T) -> String {
    let body = serde_json::to_string(payload).expect("serialises");
    let checksum = format!("{:016x}", crate::scene::fnv1a(body.as_bytes()));
    format!(
        "{{\"checksum\":{},\"payload\":{body}}}",
        serde_json::Value::String(checksum)
    )
}

/// [`checked_json`] laid out for people (the sweep's analysis files): the same checksum of
/// the compact serialisation, so [`parse_checked`] reads both.
pub(crate) fn checked_json_pretty<T: serde::Serialize>(payload: &T) -> String {
    let body = serde_json::to_string(payload).expect("serialises");
    let checksum = format!("{:016x}", crate::scene::fnv1a(body.as_bytes()));
    format!(
        "{{\n\"checksum\": \"{checksum}\",\n\"payload\": {}\n}}\n",
        serde_json::to_string_pretty(payload).expect("serialises")
    )
}

/// The payload of a [`checked_json`] file; `what` names the kind of file in the error.
pub(crate) fn read_checked<T: serde::de::DeserializeOwned + serde::Serialize>(
    path: &Path,
    what: &str,
) -> Result<T, FileError> {
    let text = std::fs::read_to_string(path).map_err(FileError::io("", path))?;
    parse_checked(&text, what).map_err(|why| FileError::malformed(path, why))
}

/// The payload of the text of a checksummed JSON file (`checked_json`) holding `what`; the
/// error says why it is not one (the caller names the file).
pub fn parse_checked<T: serde::de::DeserializeOwned + serde::Serialize>(
    text: &str,
    what: &str,
) -> Result<T, String> {
    #[derive(serde::Deserialize)]
    struct Checked<T> {
        checksum: String,
        payload: T,
    }
    let file: Checked<T> = serde_json::from_str(text).map_err(|e| format!("not {what} ({e})"))?;
    let body = serde_json::to_string(&file.payload).map_err(|e| format!("not {what} ({e})"))?;
    if format!("{:016x}", crate::scene::fnv1a(body.as_bytes())) != file.checksum {
        return Err("checksum mismatch (file corrupted or edited)".into());
    }
    Ok(file.payload)
}

/// Write a text file atomically: to a temporary name, flushed and synced, then renamed. The
/// temporary name is this process's and thread's own, so two writers of one file (two sweeps
/// opening one plan) each rename a whole file and the last one wins.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}-{k}.tmp-write", std::process::id()));
    let tmp = path.with_file_name(name);
    {
        let mut f = BufWriter::new(File::create(&tmp)?);
        f.write_all(contents)?;
        f.flush()?;
        f.get_ref().sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The current UTC time as ISO 8601 (for provenance), from the system clock.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + if m <= 2 { 1 } else { 0 };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

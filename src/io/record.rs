//! The compact record's files (issue 16; the record is `analysis::record`): CSV a spreadsheet,
//! pandas or gnuplot reads, beside a small JSON header.
//! - `record-periods.csv`: one row per forcing period ([`Period::columns`]);
//! - `record-resampled.csv`: z_com at 40 samples per period, the k-th row at
//!   t = k · stride · output_interval_s (the header comment gives the interval);
//! - `record-tail.csv`: the last periods at full resolution ([`Row::COLUMNS`]);
//! - `record.json`: frequency, output interval, stride, quiet time, row counts.
//!
//! The first two are appended while the run goes (a checkpoint records their lengths, and a
//! resumed run cuts them back to those); the tail and the header are written at the end.
//! Numbers are written as Rust prints an f64 (shortest text that reads back the same value),
//! the resampled ones at 9 significant digits (the recorder rounds them first).

use crate::analysis::record::{Period, Record, Row};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const PERIODS_FILE: &str = "record-periods.csv";
pub const RESAMPLED_FILE: &str = "record-resampled.csv";
pub const TAIL_FILE: &str = "record-tail.csv";
pub const HEADER_FILE: &str = "record.json";
/// Format 2 dropped the resampled rows' time column (derivable, a third of the file); format 3
/// dropped their z column (read by nothing: half the file). [`upgrade`] converts format 2.
const FORMAT: &str = "pdamp-record 3";
const FORMAT_2: &str = "pdamp-record 2";
/// The column line of `record-resampled.csv`, and that of format 2.
const RESAMPLED_COLUMN: &str = "z_com";
const RESAMPLED_COLUMNS_2: &str = "z,z_com";

/// Why a record could not be read, written or upgraded (issue 36, item 3). Each kind names
/// its file, and where a line or a cell is wrong, which; the message ([`fmt::Display`]) is
/// what `pdamp` prints.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordError {
    /// The file could not be read (`writing` false) or written.
    Io {
        path: PathBuf,
        writing: bool,
        message: String,
    },
    /// The file is not what pdamp writes: at `line` (1-based) and, for one cell, `column`
    /// (1-based, with its name), or as a whole.
    Malformed {
        path: PathBuf,
        line: Option<usize>,
        column: Option<(usize, String)>,
        what: String,
    },
    /// Written by an older pdamp in format 2; `pdamp upgrade` converts it. `resuming`: the run
    /// in progress would append rows of the new format to it.
    OldFormat {
        path: PathBuf,
        dir: PathBuf,
        resuming: bool,
    },
    /// The run's checkpoint, read or written beside the record by [`upgrade`].
    Checkpoint(crate::io::checkpoint::CheckpointError),
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::Io {
                path,
                writing: true,
                message,
            } => write!(f, "cannot write {}: {message}", path.display()),
            RecordError::Io { path, message, .. } => write!(f, "{}: {message}", path.display()),
            RecordError::Malformed {
                path,
                line,
                column,
                what,
            } => {
                write!(f, "{}", path.display())?;
                if let Some(l) = line {
                    write!(f, " line {l}")?;
                }
                if let Some((c, name)) = column {
                    write!(f, " column {c} ({name})")?;
                }
                write!(f, ": {what}")
            }
            RecordError::OldFormat {
                path,
                dir,
                resuming: false,
            } => write!(
                f,
                "{}: format {FORMAT_2:?}, written by an older pdamp; `pdamp upgrade {}` converts \
                 it to {FORMAT:?}",
                path.display(),
                crate::io::shell::path_arg(dir)
            ),
            RecordError::OldFormat { path, dir, .. } => write!(
                f,
                "{}: record format 2 (columns z,z_com), written by an older pdamp; `pdamp \
                 upgrade {}` converts it, and the run then resumes",
                path.display(),
                crate::io::shell::path_arg(dir)
            ),
            RecordError::Checkpoint(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for RecordError {}

impl From<RecordError> for String {
    fn from(e: RecordError) -> String {
        e.to_string()
    }
}

fn reading(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError + '_ {
    move |e| RecordError::Io {
        path: path.to_path_buf(),
        writing: false,
        message: e.to_string(),
    }
}

fn writing(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError + '_ {
    move |e| RecordError::Io {
        path: path.to_path_buf(),
        writing: true,
        message: e.to_string(),
    }
}

fn malformed(path: &Path, line: Option<usize>, what: String) -> RecordError {
    RecordError::Malformed {
        path: path.to_path_buf(),
        line,
        column: None,
        what,
    }
}

/// `record.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub pdamp_version: String,
    pub scene_hash: String,
    pub frequency_hz: f64,
    pub output_interval_s: f64,
    pub stride: u64,
    pub quiet: u64,
    pub periods: usize,
    pub resampled: usize,
    pub tail: usize,
}

/// Whether `dir` holds a finished record (its header).
pub fn exists(dir: &Path) -> bool {
    dir.join(HEADER_FILE).exists()
}

fn comment(out: &mut impl Write, what: &str, f_hz: f64, scene_hash: &str) -> std::io::Result<()> {
    writeln!(
        out,
        "# pdamp {} compact record, {what}; scene {scene_hash} f = {f_hz} Hz; SI units; \
         columns in src/analysis/record.rs",
        env!("CARGO_PKG_VERSION")
    )
}

/// The first lines of `record-periods.csv`.
pub fn write_periods_header(
    out: &mut impl Write,
    f_hz: f64,
    scene_hash: &str,
) -> std::io::Result<()> {
    comment(out, "one row per forcing period", f_hz, scene_hash)?;
    writeln!(out, "{}", Period::columns().join(","))
}

/// The first lines of `record-resampled.csv`.
pub fn write_resampled_header(
    out: &mut impl Write,
    f_hz: f64,
    interval_s: f64,
    scene_hash: &str,
) -> std::io::Result<()> {
    comment(
        out,
        &format!("z_com at 40 samples per period, row k at t = k * {interval_s:e} s"),
        f_hz,
        scene_hash,
    )?;
    writeln!(out, "{RESAMPLED_COLUMN}")
}

fn write_values(out: &mut impl Write, v: &[f64]) -> std::io::Result<()> {
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.write_all(b",")?;
        }
        write!(out, "{x}")?;
    }
    out.write_all(b"\n")
}

pub fn write_period(out: &mut impl Write, p: &Period) -> std::io::Result<()> {
    write_values(out, &p.values())
}

pub fn write_resampled(out: &mut impl Write, z_com: f64) -> std::io::Result<()> {
    // 9 significant digits, as `record::nine_digits` rounded them.
    writeln!(out, "{z_com:.8e}")
}

/// Write the tail and the header: the end of a run's record.
pub fn finish(dir: &Path, header: &Header, tail: &[Row]) -> Result<(), RecordError> {
    let mut text = Vec::new();
    comment(
        &mut text,
        "the last periods at full resolution",
        header.frequency_hz,
        &header.scene_hash,
    )
    .and_then(|_| writeln!(text, "{}", Row::COLUMNS.join(",")))
    .expect("writes to memory");
    for r in tail {
        write_values(&mut text, &r.values()).expect("writes to memory");
    }
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        crate::io::write_atomic(&path, bytes).map_err(writing(&path))
    };
    write(TAIL_FILE, &text)?;
    let json = serde_json::to_string_pretty(header).expect("serialises");
    write(HEADER_FILE, json.as_bytes())
}

/// A whole record written at once (a run that is not stepped: the lumped model's,
/// `study::auto::lumped_rows`), in the files and bytes a run writes as it goes.
pub fn write(dir: &Path, rec: &Record, scene_hash: &str) -> Result<(), RecordError> {
    let f = rec.frequency_hz;
    let mut periods = Vec::new();
    let mut resampled = Vec::new();
    write_periods_header(&mut periods, f, scene_hash)
        .and_then(|_| {
            write_resampled_header(&mut resampled, f, rec.resampled_interval_s(), scene_hash)
        })
        .and_then(|_| {
            rec.periods
                .iter()
                .try_for_each(|p| write_period(&mut periods, p))
        })
        .and_then(|_| {
            rec.z_com_resampled
                .iter()
                .try_for_each(|&z| write_resampled(&mut resampled, z))
        })
        .expect("writes to memory");
    for (name, bytes) in [(PERIODS_FILE, &periods), (RESAMPLED_FILE, &resampled)] {
        let path = dir.join(name);
        crate::io::write_atomic(&path, bytes).map_err(writing(&path))?;
    }
    let h = header(
        scene_hash,
        f,
        rec.output_interval_s,
        rec.stride,
        rec.quiet,
        rec.periods.len(),
        rec.z_com_resampled.len(),
        rec.tail.len(),
    );
    finish(dir, &h, &rec.tail)
}

/// A new header for a record of these sizes.
#[allow(clippy::too_many_arguments)]
pub fn header(
    scene_hash: &str,
    frequency_hz: f64,
    output_interval_s: f64,
    stride: u64,
    quiet: u64,
    periods: usize,
    resampled: usize,
    tail: usize,
) -> Header {
    Header {
        format: FORMAT.into(),
        pdamp_version: env!("CARGO_PKG_VERSION").into(),
        scene_hash: scene_hash.into(),
        frequency_hz,
        output_interval_s,
        stride,
        quiet,
        periods,
        resampled,
        tail,
    }
}

/// The rows of a record file: '#' lines skipped, the header line checked against `columns`,
/// every cell a number (NaN allowed: a section point after the run's end). Errors name the
/// file, the line and the column.
fn rows(path: &Path, columns: &[String]) -> Result<Vec<Vec<f64>>, RecordError> {
    let text = std::fs::read_to_string(path).map_err(reading(path))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
    match lines.next() {
        Some((_, h)) if h.split(',').eq(columns.iter().map(|c| c.as_str())) => {}
        Some((k, _)) => {
            return Err(malformed(
                path,
                Some(k + 1),
                format!(
                    "not the header of a pdamp record ({} columns expected: {}…)",
                    columns.len(),
                    columns[..3.min(columns.len())].join(",")
                ),
            ))
        }
        None => return Err(malformed(path, None, "empty".into())),
    }
    let mut out = Vec::new();
    for (k, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != columns.len() {
            return Err(malformed(
                path,
                Some(k + 1),
                format!(
                    "{} columns, a record row has {} (a file cut short?)",
                    cells.len(),
                    columns.len()
                ),
            ));
        }
        let mut v = Vec::with_capacity(cells.len());
        for (j, c) in cells.iter().enumerate() {
            v.push(c.parse::<f64>().map_err(|_| RecordError::Malformed {
                path: path.to_path_buf(),
                line: Some(k + 1),
                column: Some((j + 1, columns[j].clone())),
                what: format!("{c:?} is not a number"),
            })?);
        }
        out.push(v);
    }
    Ok(out)
}

/// `record.json` of `dir`, as it stands (any format).
fn read_header(dir: &Path) -> Result<Header, RecordError> {
    let hp = dir.join(HEADER_FILE);
    let text = std::fs::read_to_string(&hp).map_err(reading(&hp))?;
    serde_json::from_str(&text).map_err(|e| malformed(&hp, None, e.to_string()))
}

/// The record in `dir` (written by a finished run).
pub fn read(dir: &Path) -> Result<Record, RecordError> {
    let hp = dir.join(HEADER_FILE);
    let h = read_header(dir)?;
    if h.format == FORMAT_2 {
        return Err(RecordError::OldFormat {
            path: hp,
            dir: dir.to_path_buf(),
            resuming: false,
        });
    }
    if h.format != FORMAT {
        let what = format!("format {:?}, this pdamp reads {FORMAT:?}", h.format);
        return Err(malformed(&hp, None, what));
    }
    let strings = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let periods: Vec<Period> = rows(&dir.join(PERIODS_FILE), &Period::columns())?
        .iter()
        .map(|v| Period::from_values(v))
        .collect();
    let z_com_resampled: Vec<f64> = rows(&dir.join(RESAMPLED_FILE), &strings(&[RESAMPLED_COLUMN]))?
        .iter()
        .map(|v| v[0])
        .collect();
    let tail: Vec<Row> = rows(&dir.join(TAIL_FILE), &strings(&Row::COLUMNS))?
        .iter()
        .map(|v| Row::from_values(v))
        .collect();
    let counts = (periods.len(), z_com_resampled.len(), tail.len());
    if counts != (h.periods, h.resampled, h.tail) {
        let what = format!(
            "the header counts {} periods, {} resampled and {} tail rows, the files hold {}, \
             {} and {}",
            h.periods, h.resampled, h.tail, counts.0, counts.1, counts.2
        );
        return Err(malformed(&hp, None, what));
    }
    Ok(Record {
        frequency_hz: h.frequency_hz,
        output_interval_s: h.output_interval_s,
        stride: h.stride,
        quiet: h.quiet,
        periods,
        z_com_resampled,
        tail,
    })
}

/// The formats of `record-resampled.csv` this pdamp knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ResampledFormat {
    /// Format 3, what this pdamp writes: z_com alone.
    Current,
    /// Format 2: z and z_com, converted by [`upgrade`].
    Two,
}

/// The format of a resampled file's text, told by its column line (its first line that is not
/// a comment); an error naming `path` if it is neither.
fn resampled_format(text: &str, path: &Path) -> Result<ResampledFormat, RecordError> {
    match text.lines().find(|l| !l.starts_with('#')) {
        Some(RESAMPLED_COLUMN) => Ok(ResampledFormat::Current),
        Some(RESAMPLED_COLUMNS_2) => Ok(ResampledFormat::Two),
        _ => Err(malformed(
            path,
            None,
            format!(
                "its column line is neither {RESAMPLED_COLUMN:?} (record format 3) nor \
                 {RESAMPLED_COLUMNS_2:?} (format 2); not a pdamp record"
            ),
        )),
    }
}

/// Refuse to continue a run whose `record-resampled.csv` is in format 2: the rows this pdamp
/// appends would not match it.
pub fn check_resumable(dir: &Path) -> Result<(), RecordError> {
    let path = dir.join(RESAMPLED_FILE);
    let text = std::fs::read_to_string(&path).map_err(reading(&path))?;
    match resampled_format(&text, &path)? {
        ResampledFormat::Current => Ok(()),
        ResampledFormat::Two => Err(RecordError::OldFormat {
            path,
            dir: dir.to_path_buf(),
            resuming: true,
        }),
    }
}

/// What [`upgrade`] found in a run directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Upgraded {
    /// Its record was already in the current format.
    Current,
    /// A finished run's record was converted.
    Finished,
    /// A run in progress: its record so far was converted and its checkpoint now points at the
    /// same resampled row as before.
    Partial,
}

/// Convert the record in the run directory `dir` from format 2 to the current format: drop the
/// resampled z column and restate the file's comment; then, for a finished run, the format in
/// `record.json`, and for a run in progress, its checkpoint's length of the resampled file. The
/// z_com column is kept as its text, so the result is byte for byte what this pdamp writes
/// (`tests/record.rs`). The checkpoint's length is derived from its recorder's count of
/// resampled rows, not from the old length, so an upgrade interrupted between its two writes
/// is finished by running it again.
pub fn upgrade(dir: &Path) -> Result<Upgraded, RecordError> {
    let path = dir.join(RESAMPLED_FILE);
    let old = std::fs::read_to_string(&path).map_err(reading(&path))?;
    let (text, converted) = match resampled_format(&old, &path)? {
        ResampledFormat::Current => (old, false),
        ResampledFormat::Two => {
            let new = drop_z(&old, &path)?;
            crate::io::write_atomic(&path, new.as_bytes()).map_err(writing(&path))?;
            (new, true)
        }
    };
    let header_path = dir.join(HEADER_FILE);
    if header_path.exists() {
        let mut h = read_header(dir)?;
        if h.format == FORMAT && !converted {
            return Ok(Upgraded::Current);
        }
        h.format = FORMAT.into();
        let json = serde_json::to_string_pretty(&h).expect("serialises");
        crate::io::write_atomic(&header_path, json.as_bytes()).map_err(writing(&header_path))?;
        return Ok(Upgraded::Finished);
    }
    let mut cp = crate::io::checkpoint::read(dir).map_err(RecordError::Checkpoint)?;
    let Some(recorder) = &cp.driver.recorder else {
        let what = "a compact record, but the checkpoint has no recorder".to_string();
        return Err(malformed(dir, None, what));
    };
    let rows = recorder.resampled_rows();
    let bytes = offset_after_row(&text, rows).ok_or_else(|| {
        let what = format!("fewer rows than the {rows} the checkpoint wrote");
        malformed(&path, None, what)
    })?;
    if !converted && cp.driver.record_bytes.1 == bytes {
        return Ok(Upgraded::Current);
    }
    cp.driver.record_bytes.1 = bytes;
    crate::io::checkpoint::write(dir, &cp).map_err(RecordError::Checkpoint)?;
    Ok(Upgraded::Partial)
}

/// A format-2 resampled file's text in the current format. A last line cut short (a run killed
/// while writing it, past its checkpoint) is dropped.
fn drop_z(text: &str, path: &Path) -> Result<String, RecordError> {
    let mut out = String::with_capacity(text.len() / 2);
    let mut columns_seen = false;
    for (k, line) in text.split_inclusive('\n').enumerate() {
        if line.starts_with('#') {
            out.push_str(&line.replacen("z and z_com at", "z_com at", 1));
        } else if !columns_seen {
            columns_seen = true;
            out.push_str(RESAMPLED_COLUMN);
            out.push('\n');
        } else if let Some((_, z_com)) = line.split_once(',') {
            if line.ends_with('\n') {
                out.push_str(z_com);
            }
        } else if line.ends_with('\n') {
            let what = format!("{line:?} is not a format-2 row (z,z_com)");
            return Err(malformed(path, Some(k + 1), what));
        }
    }
    Ok(out)
}

/// The byte offset just after the `rows`-th data row of a resampled file's text (after its
/// column line if `rows` is 0); None if it holds fewer whole rows.
fn offset_after_row(text: &str, rows: u64) -> Option<u64> {
    let mut offset = 0;
    let mut seen: Option<u64> = None; // data rows after the column line
    for line in text.split_inclusive('\n') {
        if !line.ends_with('\n') {
            break;
        }
        offset += line.len() as u64;
        if line.starts_with('#') {
            continue;
        }
        let n = seen.map_or(0, |n| n + 1);
        seen = Some(n);
        if n == rows {
            return Some(offset);
        }
    }
    None
}

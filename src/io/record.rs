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
use std::io::Write;
use std::path::Path;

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
pub fn finish(dir: &Path, header: &Header, tail: &[Row]) -> Result<(), String> {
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
        crate::io::write_atomic(&dir.join(name), bytes)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write(TAIL_FILE, &text)?;
    let json = serde_json::to_string_pretty(header).expect("serialises");
    write(HEADER_FILE, json.as_bytes())
}

/// A whole record written at once (a run that is not stepped: the lumped model's,
/// `study::auto::lumped_rows`), in the files and bytes a run writes as it goes.
pub fn write(dir: &Path, rec: &Record, scene_hash: &str) -> Result<(), String> {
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
        crate::io::write_atomic(&dir.join(name), bytes)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))?;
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
fn rows(path: &Path, columns: &[String]) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#') && !l.trim().is_empty());
    match lines.next() {
        Some((_, h)) if h.split(',').eq(columns.iter().map(|c| c.as_str())) => {}
        Some((k, _)) => {
            return Err(format!(
                "{} line {}: not the header of a pdamp record ({} columns expected: {}…)",
                path.display(),
                k + 1,
                columns.len(),
                columns[..3.min(columns.len())].join(",")
            ))
        }
        None => return Err(format!("{}: empty", path.display())),
    }
    let mut out = Vec::new();
    for (k, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != columns.len() {
            return Err(format!(
                "{} line {}: {} columns, a record row has {} (a file cut short?)",
                path.display(),
                k + 1,
                cells.len(),
                columns.len()
            ));
        }
        let mut v = Vec::with_capacity(cells.len());
        for (j, c) in cells.iter().enumerate() {
            v.push(c.parse::<f64>().map_err(|_| {
                format!(
                    "{} line {} column {} ({}): {c:?} is not a number",
                    path.display(),
                    k + 1,
                    j + 1,
                    columns[j]
                )
            })?);
        }
        out.push(v);
    }
    Ok(out)
}

/// `record.json` of `dir`, as it stands (any format).
fn read_header(dir: &Path) -> Result<Header, String> {
    let hp = dir.join(HEADER_FILE);
    let text = std::fs::read_to_string(&hp).map_err(|e| format!("{}: {e}", hp.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", hp.display()))
}

/// The record in `dir` (written by a finished run).
pub fn read(dir: &Path) -> Result<Record, String> {
    let hp = dir.join(HEADER_FILE);
    let h = read_header(dir)?;
    if h.format == FORMAT_2 {
        return Err(format!(
            "{}: format {FORMAT_2:?}, written by an older pdamp; `pdamp upgrade {}` converts it \
             to {FORMAT:?}",
            hp.display(),
            crate::io::shell::path_arg(dir)
        ));
    }
    if h.format != FORMAT {
        return Err(format!(
            "{}: format {:?}, this pdamp reads {FORMAT:?}",
            hp.display(),
            h.format
        ));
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
        return Err(format!(
            "{}: the header counts {} periods, {} resampled and {} tail rows, the files hold {}, \
             {} and {}",
            hp.display(),
            h.periods,
            h.resampled,
            h.tail,
            counts.0,
            counts.1,
            counts.2
        ));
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
fn resampled_format(text: &str, path: &Path) -> Result<ResampledFormat, String> {
    match text.lines().find(|l| !l.starts_with('#')) {
        Some(RESAMPLED_COLUMN) => Ok(ResampledFormat::Current),
        Some(RESAMPLED_COLUMNS_2) => Ok(ResampledFormat::Two),
        _ => Err(format!(
            "{}: its column line is neither {RESAMPLED_COLUMN:?} (record format 3) nor \
             {RESAMPLED_COLUMNS_2:?} (format 2); not a pdamp record",
            path.display()
        )),
    }
}

/// Refuse to continue a run whose `record-resampled.csv` is in format 2: the rows this pdamp
/// appends would not match it.
pub fn check_resumable(dir: &Path) -> Result<(), String> {
    let path = dir.join(RESAMPLED_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    match resampled_format(&text, &path)? {
        ResampledFormat::Current => Ok(()),
        ResampledFormat::Two => Err(format!(
            "{}: record format 2 (columns z,z_com), written by an older pdamp; `pdamp upgrade {}` \
             converts it, and the run then resumes",
            path.display(),
            crate::io::shell::path_arg(dir)
        )),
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
pub fn upgrade(dir: &Path) -> Result<Upgraded, String> {
    let path = dir.join(RESAMPLED_FILE);
    let old = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (text, converted) = match resampled_format(&old, &path)? {
        ResampledFormat::Current => (old, false),
        ResampledFormat::Two => {
            let new = drop_z(&old, &path)?;
            crate::io::write_atomic(&path, new.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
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
        crate::io::write_atomic(&header_path, json.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", header_path.display()))?;
        return Ok(Upgraded::Finished);
    }
    let mut cp = crate::io::checkpoint::read(dir)?;
    let Some(recorder) = &cp.driver.recorder else {
        return Err(format!(
            "{}: a compact record, but the checkpoint has no recorder",
            dir.display()
        ));
    };
    let rows = recorder.resampled_rows();
    let bytes = offset_after_row(&text, rows).ok_or_else(|| {
        format!(
            "{}: fewer rows than the {rows} the checkpoint wrote",
            path.display()
        )
    })?;
    if !converted && cp.driver.record_bytes.1 == bytes {
        return Ok(Upgraded::Current);
    }
    cp.driver.record_bytes.1 = bytes;
    crate::io::checkpoint::write(dir, &cp)?;
    Ok(Upgraded::Partial)
}

/// A format-2 resampled file's text in the current format. A last line cut short (a run killed
/// while writing it, past its checkpoint) is dropped.
fn drop_z(text: &str, path: &Path) -> Result<String, String> {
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
            return Err(format!(
                "{} line {}: {line:?} is not a format-2 row (z,z_com)",
                path.display(),
                k + 1
            ));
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

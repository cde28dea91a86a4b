//! The compact record's files (issue 16; the record is `analysis::record`): CSV a spreadsheet,
//! pandas or gnuplot reads, beside a small JSON header.
//! - `record-periods.csv`: one row per forcing period ([`Period::columns`]);
//! - `record-resampled.csv`: z, z_com at 40 samples per period, the k-th row at
//!   t = k · stride · output_interval_s (the header comment gives the interval);
//! - `record-tail.csv`: the last periods at full resolution ([`Row::COLUMNS`]);
//! - `record.json`: frequency, output interval, stride, quiet time, row counts.
//!
//! The first two are appended while the run goes (a checkpoint records their lengths, and a
//! resumed run cuts them back to those); the tail and the header are written at the end.
//! Numbers are written as Rust prints an f64 (shortest text that reads back the same value),
//! the resampled ones at 9 significant digits (the recorder rounds them first).

use crate::analysis::record::{Period, Record, Resampled, Row};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

pub const PERIODS_FILE: &str = "record-periods.csv";
pub const RESAMPLED_FILE: &str = "record-resampled.csv";
pub const TAIL_FILE: &str = "record-tail.csv";
pub const HEADER_FILE: &str = "record.json";
/// Format 2 dropped the resampled rows' time column (derivable, a third of the file).
const FORMAT: &str = "pdamp-record 2";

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
        &format!("z and z_com at 40 samples per period, row k at t = k * {interval_s:e} s"),
        f_hz,
        scene_hash,
    )?;
    writeln!(out, "{}", Resampled::COLUMNS.join(","))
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

pub fn write_resampled(out: &mut impl Write, r: &Resampled) -> std::io::Result<()> {
    // 9 significant digits, as `record::nine_digits` rounded them.
    writeln!(out, "{:.8e},{:.8e}", r.z, r.z_com)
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

/// The record in `dir` (written by a finished run).
pub fn read(dir: &Path) -> Result<Record, String> {
    let hp = dir.join(HEADER_FILE);
    let text = std::fs::read_to_string(&hp).map_err(|e| format!("{}: {e}", hp.display()))?;
    let h: Header = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", hp.display()))?;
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
    let resampled: Vec<Resampled> = rows(&dir.join(RESAMPLED_FILE), &strings(&Resampled::COLUMNS))?
        .iter()
        .map(|v| Resampled {
            z: v[0],
            z_com: v[1],
        })
        .collect();
    let tail: Vec<Row> = rows(&dir.join(TAIL_FILE), &strings(&Row::COLUMNS))?
        .iter()
        .map(|v| Row::from_values(v))
        .collect();
    let counts = (periods.len(), resampled.len(), tail.len());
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
        resampled,
        tail,
    })
}

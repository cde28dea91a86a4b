//! Reading a time series: CSV with or without a header, or whitespace-separated columns like
//! TISEAN's data files (a single unlabelled column included). Lines starting with `#` are
//! comments. A cell that does not parse is an error naming its line and column (SPEC §5:
//! TISEAN skips such lines silently; pdamp does not, unless asked to).

use std::fmt;

/// Which column to read: a header name, or a 1-based index.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Name(String),
    Index(usize),
}

impl Column {
    /// "3" is an index, anything else a name.
    pub fn parse(s: &str) -> Column {
        match s.parse::<usize>() {
            Ok(i) => Column::Index(i),
            Err(_) => Column::Name(s.to_string()),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum SeriesError {
    Empty,
    UnknownColumn {
        wanted: String,
        available: Vec<String>,
    },
    ColumnOutOfRange {
        index: usize,
        columns: usize,
        line: usize,
    },
    NotANumber {
        line: usize,
        column: usize,
        text: String,
    },
    NonFinite {
        line: usize,
        column: usize,
        text: String,
    },
}

impl fmt::Display for SeriesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SeriesError::Empty => write!(f, "no data rows in the input"),
            SeriesError::UnknownColumn { wanted, available } => {
                write!(
                    f,
                    "no column named `{wanted}`; the header has: {}",
                    available.join(", ")
                )
            }
            SeriesError::ColumnOutOfRange {
                index,
                columns,
                line,
            } => {
                write!(f, "column {index} requested but line {line} has {columns} column(s) (columns count from 1)")
            }
            SeriesError::NotANumber { line, column, text } => {
                write!(f, "line {line}, column {column}: `{text}` is not a number")
            }
            SeriesError::NonFinite { line, column, text } => {
                write!(
                    f,
                    "line {line}, column {column}: `{text}` is not a finite number"
                )
            }
        }
    }
}

impl std::error::Error for SeriesError {}

/// The cells of a line: comma-separated (trimmed) if it has a comma, else by whitespace.
fn split(line: &str, mut cell: impl FnMut(&str)) {
    if line.contains(',') {
        line.split(',').for_each(|c| cell(c.trim()));
    } else {
        line.split_whitespace().for_each(cell);
    }
}

/// A parsed table: optional header and the data rows, cells kept as byte ranges of the text
/// (no allocation per cell: a 1e6-row file reads in a fraction of a second).
#[derive(Debug)]
pub struct Table {
    pub header: Option<Vec<String>>,
    text: String,
    /// (1-based line number, first cell, number of cells) of each data row.
    rows: Vec<(usize, usize, usize)>,
    /// Byte ranges of the cells in `text`, row after row.
    cells: Vec<(usize, usize)>,
}

impl Table {
    pub fn parse(text: &str) -> Result<Table, SeriesError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let base = text.as_ptr() as usize;
        let mut header = None;
        let mut rows = Vec::new();
        let mut cells: Vec<(usize, usize)> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let first = cells.len();
            split(line, |c| {
                let at = c.as_ptr() as usize - base;
                cells.push((at, at + c.len()));
            });
            if header.is_none() && rows.is_empty() {
                let cell = |&(a, b): &(usize, usize)| &text[a..b];
                if !cells[first..]
                    .iter()
                    .all(|c| cell(c).parse::<f64>().is_ok())
                {
                    header = Some(cells.drain(first..).map(|c| cell(&c).to_string()).collect());
                    continue;
                }
            }
            rows.push((k + 1, first, cells.len() - first));
        }
        if rows.is_empty() {
            return Err(SeriesError::Empty);
        }
        Ok(Table {
            header,
            text: text.to_string(),
            rows,
            cells,
        })
    }

    fn index_of(&self, column: &Column) -> Result<usize, SeriesError> {
        match column {
            Column::Index(i) if *i >= 1 => Ok(i - 1),
            Column::Index(i) => Err(SeriesError::ColumnOutOfRange {
                index: *i,
                columns: self.rows[0].2,
                line: self.rows[0].0,
            }),
            Column::Name(name) => match &self.header {
                Some(h) => {
                    h.iter()
                        .position(|c| c == name)
                        .ok_or_else(|| SeriesError::UnknownColumn {
                            wanted: name.clone(),
                            available: h.clone(),
                        })
                }
                None => Err(SeriesError::UnknownColumn {
                    wanted: name.clone(),
                    available: vec![],
                }),
            },
        }
    }

    /// The values of one column, every cell checked.
    pub fn column(&self, column: &Column) -> Result<Vec<f64>, SeriesError> {
        let idx = self.index_of(column)?;
        let mut out = Vec::with_capacity(self.rows.len());
        for &(line, first, count) in &self.rows {
            if idx >= count {
                return Err(SeriesError::ColumnOutOfRange {
                    index: idx + 1,
                    columns: count,
                    line,
                });
            }
            let (a, b) = self.cells[first + idx];
            let cell = &self.text[a..b];
            let v: f64 = cell.parse().map_err(|_| SeriesError::NotANumber {
                line,
                column: idx + 1,
                text: cell.to_string(),
            })?;
            if !v.is_finite() {
                return Err(SeriesError::NonFinite {
                    line,
                    column: idx + 1,
                    text: cell.to_string(),
                });
            }
            out.push(v);
        }
        Ok(out)
    }
}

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

fn split(line: &str) -> Vec<&str> {
    if line.contains(',') {
        line.split(',').map(|c| c.trim()).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// A parsed table: optional header and the selected columns as f64.
#[derive(Debug)]
pub struct Table {
    pub header: Option<Vec<String>>,
    /// (1-based line number, cells) of each data row.
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    pub fn parse(text: &str) -> Result<Table, SeriesError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut header = None;
        let mut rows = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cells: Vec<String> = split(line).into_iter().map(String::from).collect();
            let numeric = cells.iter().all(|c| c.parse::<f64>().is_ok());
            if header.is_none() && rows.is_empty() && !numeric {
                header = Some(cells);
                continue;
            }
            rows.push((k + 1, cells));
        }
        if rows.is_empty() {
            return Err(SeriesError::Empty);
        }
        Ok(Table { header, rows })
    }

    fn index_of(&self, column: &Column) -> Result<usize, SeriesError> {
        match column {
            Column::Index(i) if *i >= 1 => Ok(i - 1),
            Column::Index(i) => Err(SeriesError::ColumnOutOfRange {
                index: *i,
                columns: self.rows[0].1.len(),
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
        for (line, cells) in &self.rows {
            let cell = cells.get(idx).ok_or(SeriesError::ColumnOutOfRange {
                index: idx + 1,
                columns: cells.len(),
                line: *line,
            })?;
            let v: f64 = cell.parse().map_err(|_| SeriesError::NotANumber {
                line: *line,
                column: idx + 1,
                text: cell.clone(),
            })?;
            if !v.is_finite() {
                return Err(SeriesError::NonFinite {
                    line: *line,
                    column: idx + 1,
                    text: cell.clone(),
                });
            }
            out.push(v);
        }
        Ok(out)
    }
}

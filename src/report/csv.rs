//! Reading the CSV files the tool itself writes (time series, study tables), for reports
//! that are rendered from stored results.

use std::path::Path;

use crate::error::{Error, Result};

/// A CSV file read as a header and rows of text cells.
pub struct Csv {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    /// Read `path` if it exists.
    pub fn read_optional(path: &Path) -> Result<Option<Self>> {
        if !path.is_file() {
            return Ok(None);
        }
        Self::read(path).map(Some)
    }

    /// Read `path`; every row must have as many cells as the header (the tool writes
    /// rectangular tables, so anything else is a damaged file).
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::json::read_text(path)?;
        let mut lines = text.lines();
        let header = split_csv_line(lines.next().unwrap_or_default());
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            rows.push(checked_row(path, i + 2, line, header.len())?);
        }
        Ok(Self { header, rows })
    }

    /// Hand the rows of `path` to `visit` one at a time with the header (a table too long to
    /// hold whole), if the file exists; returns the header. Rows are checked as by
    /// [`Csv::read`].
    pub fn scan_optional(
        path: &Path,
        mut visit: impl FnMut(&[String], Vec<String>),
    ) -> Result<Option<Vec<String>>> {
        use std::io::BufRead;
        if !path.is_file() {
            return Ok(None);
        }
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let mut lines = std::io::BufReader::with_capacity(1 << 16, file).lines();
        let first = lines.next().transpose().map_err(|e| Error::io(path, e))?;
        let header = split_csv_line(first.as_deref().unwrap_or_default());
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|e| Error::io(path, e))?;
            let row = checked_row(path, i + 2, &line, header.len())?;
            visit(&header, row);
        }
        Ok(Some(header))
    }

    /// Read a table of numbers (a time series): [`Csv::read`], every cell a number, and the
    /// columns `required` present.
    pub fn read_numbers(path: &Path, required: &[&str]) -> Result<Self> {
        let table = Self::read(path)?;
        for name in required {
            if table.column(name).is_none() {
                return Err(Error::input(
                    path.display().to_string(),
                    "line 1",
                    format!("expected a column '{name}', found none (a damaged file?)"),
                ));
            }
        }
        for (i, row) in table.rows.iter().enumerate() {
            if let Some(cell) = row.iter().find(|c| c.parse::<f64>().is_err()) {
                return Err(damaged(path, i + 2, format!("the cell '{cell}'"), 0));
            }
        }
        Ok(table)
    }

    /// Index of the column `name` (a header may add a unit: `name [unit]`).
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header
            .iter()
            .position(|h| h == name || h.split(" [").next() == Some(name))
    }

    /// The cell at `index` as a number.
    pub fn number(row: &[String], index: usize) -> Option<f64> {
        row.get(index).and_then(|c| c.parse::<f64>().ok())
    }
}

/// Line `number` of `path` split into cells, refused unless it has `width` of them (the
/// tool writes rectangular tables, so anything else is a damaged file).
fn checked_row(path: &Path, number: usize, line: &str, width: usize) -> Result<Vec<String>> {
    let row = split_csv_line(line);
    if row.len() != width {
        return Err(damaged(path, number, format!("{} cells", row.len()), width));
    }
    Ok(row)
}

/// The error for a damaged line of a table the tool wrote.
fn damaged(path: &Path, line: usize, found: String, cells: usize) -> Error {
    let expected = if cells > 0 {
        format!("{cells} cells")
    } else {
        "numbers".to_string()
    };
    Error::input(
        path.display().to_string(),
        format!("line {line}"),
        format!("expected {expected}, found {found} (a damaged file; run the study again)"),
    )
}

/// Split one CSV line, honouring double-quoted cells.
fn split_csv_line(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

impl Csv {
    /// Column `name` against the first column, as numbers (rows that do not parse skipped).
    pub fn series(&self, name: &str) -> Vec<(f64, f64)> {
        match self.column(name) {
            Some(j) => self
                .rows
                .iter()
                .filter_map(|r| Some((Self::number(r, 0)?, Self::number(r, j)?)))
                .collect(),
            None => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_lines_split_with_quotes() {
        assert_eq!(
            split_csv_line("a,\"b,c\",\"d\"\"e\""),
            vec!["a", "b,c", "d\"e"]
        );
        assert_eq!(split_csv_line(""), vec![""]);
    }
}

//! Parsing of tabulated spectral data: CSV files with a header line and a wavelength column.
//!
//! The embedded CIE tables and user-supplied illuminant files go through the same parser, so an
//! illuminant given with `--illuminant FILE.csv` is validated exactly like the built-in ones.

use thiserror::Error;

/// What went wrong reading a table, with the line number (1-based, counting the header).
#[derive(Debug, Error, PartialEq)]
pub enum TableError {
    /// The file has no header or no data rows.
    #[error("{source_name}: the table is empty (expected a header line and at least two rows)")]
    Empty { source_name: String },
    /// A row does not have the same number of columns as the header.
    #[error("{source_name}, line {line}: expected {expected} comma-separated columns, found {found}")]
    ColumnCount { source_name: String, line: usize, expected: usize, found: usize },
    /// A cell is not a number, or is NaN/infinite.
    #[error("{source_name}, line {line}: `{cell}` is not a finite number")]
    NotANumber { source_name: String, line: usize, cell: String },
    /// Wavelengths must strictly increase.
    #[error("{source_name}, line {line}: wavelength {lambda} nm does not increase (previous {previous} nm)")]
    NotIncreasing { source_name: String, line: usize, lambda: f64, previous: f64 },
}

/// A parsed table: the wavelength column and one or more value columns. Only [`parse_table`]
/// makes one, so the wavelengths strictly increase, there are at least two, every value is
/// finite, and each column has one value per wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    names: Vec<String>,
    lambda: Vec<f64>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// Column names after the wavelength column, from the header.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Wavelengths in nm, strictly increasing.
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }

    /// `columns()[c][i]` is column `c` at `lambda()[i]`.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }

    /// The wavelengths and the columns, taken apart.
    pub fn into_parts(self) -> (Vec<f64>, Vec<Vec<f64>>) {
        (self.lambda, self.columns)
    }
}

/// Parses `text` (header line, then `lambda,v1,v2,…` rows). `source_name` appears in errors.
pub fn parse_table(source_name: &str, text: &str) -> Result<Table, TableError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let empty = || TableError::Empty { source_name: source_name.to_string() };
    let (_, header) = lines.next().ok_or_else(empty)?;
    let header: Vec<&str> = header.split(',').map(str::trim).collect();
    let expected = header.len();
    let mut table = Table {
        names: header.iter().skip(1).map(|s| s.to_string()).collect(),
        lambda: Vec::new(),
        columns: vec![Vec::new(); expected.saturating_sub(1)],
    };
    for (index, line) in lines {
        let line_no = index + 1;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != expected || expected < 2 {
            return Err(TableError::ColumnCount {
                source_name: source_name.to_string(),
                line: line_no,
                expected,
                found: cells.len(),
            });
        }
        let mut numbers = Vec::with_capacity(cells.len());
        for cell in &cells {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => numbers.push(v),
                _ => {
                    return Err(TableError::NotANumber {
                        source_name: source_name.to_string(),
                        line: line_no,
                        cell: cell.to_string(),
                    })
                }
            }
        }
        if let Some(&previous) = table.lambda.last() {
            if numbers[0] <= previous {
                return Err(TableError::NotIncreasing {
                    source_name: source_name.to_string(),
                    line: line_no,
                    lambda: numbers[0],
                    previous,
                });
            }
        }
        table.lambda.push(numbers[0]);
        for (column, value) in table.columns.iter_mut().zip(&numbers[1..]) {
            column.push(*value);
        }
    }
    if table.lambda.len() < 2 {
        return Err(empty());
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_header_and_rows() {
        let t = parse_table("t", "wavelength,a,b\n400,1,2\n401,3.5,4e-1\n").unwrap();
        assert_eq!(t.names(), ["a", "b"]);
        assert_eq!(t.lambda(), [400.0, 401.0]);
        assert_eq!(t.columns(), [vec![1.0, 3.5], vec![2.0, 0.4]]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_table("f.csv", "w,v\n400,1\n400,2\n").unwrap_err();
        assert_eq!(e.to_string(), "f.csv, line 3: wavelength 400 nm does not increase (previous 400 nm)");
        let e = parse_table("f.csv", "w,v\n400,1\n401,nan\n").unwrap_err();
        assert_eq!(e.to_string(), "f.csv, line 3: `nan` is not a finite number");
        let e = parse_table("f.csv", "w,v\n400,1,3\n").unwrap_err();
        assert!(e.to_string().contains("line 2: expected 2"));
        assert!(matches!(parse_table("f.csv", "w,v\n"), Err(TableError::Empty { .. })));
    }
}

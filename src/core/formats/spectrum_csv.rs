//! The one CSV layout of spectra, written by `spectone spectrum` and by the viewer's export:
//! `#` comment lines, then a header `band,lo_nm,centre_nm,hi_nm,<name>…` and one row per band
//! with its index, its bin edges and centre in nm, and one value per spectrum column.
//!
//! Values are written with Rust's shortest round-trip formatting, so reading a value back gives
//! the same `f64` (and an `f32` band value widened to `f64` reads back exactly).

use std::fmt::Write as _;

use thiserror::Error;

use crate::core::spectral::bins::Bins;

/// Why a CSV could not be written.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum SpectrumCsvError {
    /// A column does not have one value per band.
    #[error("spectrum column `{name}` has {found} values for {bands} bands")]
    Length { name: String, found: usize, bands: usize },
    /// A column name would break the header (a comma, quote or line break in it, or empty).
    #[error("spectrum column name `{0}` is empty or holds a comma, quote or line break")]
    BadName(String),
    /// A comment holds a line break (it would start a data row).
    #[error("CSV comment `{0}` holds a line break")]
    BadComment(String),
}

/// One spectrum column: its header name and one value per band.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumColumn {
    name: String,
    values: Vec<f64>,
}

impl SpectrumColumn {
    /// A column named `name`; the name must be a plain CSV field (no comma, quote or line break).
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Result<Self, SpectrumCsvError> {
        let name = name.into();
        if name.is_empty() || name.contains([',', '"', '\n', '\r']) {
            return Err(SpectrumCsvError::BadName(name));
        }
        Ok(Self { name, values })
    }

    /// The header name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The values, one per band.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// The CSV of `columns` over `bins`, after `comments` (each written as a `# ` line).
pub fn spectra_csv(bins: &Bins, comments: &[String], columns: &[SpectrumColumn]) -> Result<String, SpectrumCsvError> {
    let bands = bins.len();
    if let Some(c) = columns.iter().find(|c| c.values.len() != bands) {
        return Err(SpectrumCsvError::Length { name: c.name.clone(), found: c.values.len(), bands });
    }
    if let Some(c) = comments.iter().find(|c| c.contains(['\n', '\r'])) {
        return Err(SpectrumCsvError::BadComment(c.clone()));
    }
    let mut out = String::new();
    for comment in comments {
        let _ = writeln!(out, "# {comment}");
    }
    out.push_str("band,lo_nm,centre_nm,hi_nm");
    for c in columns {
        let _ = write!(out, ",{}", c.name);
    }
    out.push('\n');
    for (i, bin) in bins.as_slice().iter().enumerate() {
        let _ = write!(out, "{i},{},{},{}", bin.lo(), bin.centre(), bin.hi());
        for c in columns {
            let _ = write!(out, ",{}", c.values[i]);
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bins() -> Bins {
        Bins::from_edges(&[495.0, 505.0, 515.0]).unwrap()
    }

    #[test]
    fn rows_carry_edges_centres_and_every_column() {
        let a = SpectrumColumn::new("pin x 1 y 2", vec![0.25, 1e-9]).unwrap();
        let b = SpectrumColumn::new("region mean", vec![f64::from(0.1f32), -3.0]).unwrap();
        let csv = spectra_csv(&bins(), &["unit: W".to_string()], &[a, b]).unwrap();
        // Edges 495, 505, 515: centres 500 and 510.
        let expected = "# unit: W\nband,lo_nm,centre_nm,hi_nm,pin x 1 y 2,region mean\n\
                        0,495,500,505,0.25,0.10000000149011612\n1,505,510,515,0.000000001,-3\n";
        assert_eq!(csv, expected);
        let back: f64 = "0.10000000149011612".parse().unwrap();
        assert_eq!(back as f32, 0.1f32, "an f32 band value reads back exactly");
    }

    #[test]
    fn bad_columns_and_comments_are_refused() {
        assert_eq!(SpectrumColumn::new("a,b", vec![]), Err(SpectrumCsvError::BadName("a,b".into())));
        assert!(SpectrumColumn::new("", vec![]).is_err());
        let short = SpectrumColumn::new("short", vec![1.0]).unwrap();
        assert_eq!(
            spectra_csv(&bins(), &[], &[short]),
            Err(SpectrumCsvError::Length { name: "short".into(), found: 1, bands: 2 })
        );
        assert!(matches!(spectra_csv(&bins(), &["a\nb".into()], &[]), Err(SpectrumCsvError::BadComment(_))));
    }
}

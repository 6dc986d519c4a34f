//! Illuminants for reflective images: CIE D65, CIE A (from `data/`), equal-energy E, or a CSV file.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use thiserror::Error;

use super::spectrum::{PiecewiseLinear, SpectrumError};
use super::tabulated::{parse_table, TableError};
use super::units::CMF_RANGE_NM;

/// Why an illuminant's spectrum could not be had.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IlluminantError {
    /// The CSV file could not be read.
    #[error("cannot read illuminant file {path}: {reason}")]
    Read { path: PathBuf, reason: std::io::Error },
    /// The CSV is malformed (the message names the table and line).
    #[error(transparent)]
    Table(#[from] TableError),
    /// The table has a wavelength column only.
    #[error("{name}: no value column")]
    NoValueColumn { name: String },
    /// The values are not a spectrum.
    #[error("{name}: {reason}")]
    Spectrum { name: String, reason: SpectrumError },
}

/// A name that is no illuminant.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("unknown illuminant `{0}`; expected d65, a, e or a FILE.csv")]
pub struct UnknownIlluminant(pub String);

/// The light a reflectance image is seen under.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Illuminant {
    /// CIE standard illuminant D65 (ISO/CIE 11664-2), 300–780 nm at 5 nm. The default.
    #[default]
    D65,
    /// CIE standard illuminant A (Planckian, ≈2856 K), 300–780 nm at 5 nm.
    A,
    /// Equal-energy illuminant E: 1 at every wavelength of [`CMF_RANGE_NM`] (360–830 nm).
    E,
    /// A `wavelength,value` CSV file.
    File(PathBuf),
}

impl Illuminant {
    /// The relative spectral power distribution, linear between samples, 0 outside.
    pub fn spectrum(&self) -> Result<PiecewiseLinear, IlluminantError> {
        let from_csv = |name: &str, text: &str| -> Result<PiecewiseLinear, IlluminantError> {
            let (lambda, columns) = parse_table(name, text)?.into_parts();
            let column =
                columns.into_iter().next().ok_or_else(|| IlluminantError::NoValueColumn { name: name.to_string() })?;
            PiecewiseLinear::new(lambda, column)
                .map_err(|reason| IlluminantError::Spectrum { name: name.to_string(), reason })
        };
        match self {
            Illuminant::D65 => from_csv("illuminant_d65.csv", include_str!("../../../data/illuminant_d65.csv")),
            Illuminant::A => from_csv("illuminant_a.csv", include_str!("../../../data/illuminant_a.csv")),
            Illuminant::E => PiecewiseLinear::constant(CMF_RANGE_NM.0, CMF_RANGE_NM.1, 1.0)
                .map_err(|reason| IlluminantError::Spectrum { name: "E".to_string(), reason }),
            Illuminant::File(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|reason| IlluminantError::Read { path: path.clone(), reason })?;
                from_csv(&path.display().to_string(), &text)
            }
        }
    }
}

impl fmt::Display for Illuminant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Illuminant::D65 => f.write_str("d65"),
            Illuminant::A => f.write_str("a"),
            Illuminant::E => f.write_str("e"),
            Illuminant::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl FromStr for Illuminant {
    type Err = UnknownIlluminant;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "d65" => Illuminant::D65,
            "a" => Illuminant::A,
            "e" => Illuminant::E,
            _ if s.ends_with(".csv") => Illuminant::File(PathBuf::from(s)),
            _ => return Err(UnknownIlluminant(s.to_string())),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_tables_have_their_published_values() {
        // data/SOURCES.md check values.
        let d65 = Illuminant::D65.spectrum().unwrap();
        assert_eq!(d65.eval(560.0), 100.0);
        assert_eq!(d65.eval(555.0), 102.023);
        let a = Illuminant::A.spectrum().unwrap();
        assert_eq!(a.eval(700.0), 198.261);
        assert_eq!(Illuminant::E.spectrum().unwrap().eval(555.5), 1.0);
    }

    #[test]
    fn parses_names_and_files() {
        assert_eq!("D65".parse::<Illuminant>(), Ok(Illuminant::D65));
        assert_eq!("my.csv".parse::<Illuminant>(), Ok(Illuminant::File("my.csv".into())));
        assert!("f2".parse::<Illuminant>().is_err());
        let e = Illuminant::File("/nonexistent/x.csv".into()).spectrum().unwrap_err();
        assert!(matches!(&e, IlluminantError::Read { path, .. } if path.as_os_str() == "/nonexistent/x.csv"), "{e}");
        assert!(e.to_string().starts_with("cannot read illuminant file /nonexistent/x.csv: "), "{e}");
    }
}

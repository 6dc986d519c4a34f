//! CIE colour-matching functions x̄, ȳ, z̄, embedded from `data/` (see `data/SOURCES.md`).
//!
//! Tables are parsed once on first use and validated (1 nm grid, finite values). Between table
//! samples each function is the linear interpolant; outside the table it is 0.

use std::sync::OnceLock;

use thiserror::Error;

use super::spectrum::{PiecewiseLinear, SpectrumError};
use super::tabulated::{parse_table, TableError};
use crate::core::choice::named_choice;

/// Why a table is not a set of colour-matching functions.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum CmfError {
    /// The CSV itself is malformed (the message names the table and line).
    #[error(transparent)]
    Table(#[from] TableError),
    /// Not exactly x̄, ȳ, z̄.
    #[error("{name}: expected 3 value columns, found {found}")]
    Columns { name: String, found: usize },
    /// Samples are not 1 nm apart.
    #[error("{name}: not a 1 nm grid at {from} → {to} nm")]
    Grid { name: String, from: f64, to: f64 },
    /// A column is not a spectrum.
    #[error("{name}: {reason}")]
    Spectrum { name: String, reason: SpectrumError },
}

/// A CIE standard observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Observer {
    /// CIE 1931 2° standard colorimetric observer (CIE 015:2018), 360–830 nm. The default.
    #[default]
    Cie1931,
    /// CIE 1964 10° supplementary standard observer, 360–830 nm.
    Cie1964,
    /// CIE 2015 2° cone-fundamental-based observer (CIE 170-2:2015), 390–830 nm.
    Cie2015,
}

impl Observer {
    /// All observers, in menu order.
    pub const ALL: [Observer; 3] = [Observer::Cie1931, Observer::Cie1964, Observer::Cie2015];

    /// The observer's colour-matching functions (parsed on first use).
    pub fn cmf(self) -> &'static Cmf {
        static TABLES: [OnceLock<Cmf>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
        let (index, name, text) = match self {
            Observer::Cie1931 => (0, "cie_1931_2deg_1nm.csv", include_str!("../../../data/cie_1931_2deg_1nm.csv")),
            Observer::Cie1964 => (1, "cie_1964_10deg_1nm.csv", include_str!("../../../data/cie_1964_10deg_1nm.csv")),
            Observer::Cie2015 => (2, "cie_2015_2deg_1nm.csv", include_str!("../../../data/cie_2015_2deg_1nm.csv")),
        };
        TABLES[index].get_or_init(|| {
            // The tables are compiled in and checked by `embedded_tables_are_valid`; a failure
            // here is a build defect, not user input.
            Cmf::from_csv(name, text).expect("embedded CIE table is valid (checked by unit tests)")
        })
    }

    /// Short name used on the command line and in metadata.
    pub fn id(self) -> &'static str {
        match self {
            Observer::Cie1931 => "1931",
            Observer::Cie1964 => "1964",
            Observer::Cie2015 => "2015",
        }
    }

    /// Human-readable name.
    pub fn label(self) -> &'static str {
        match self {
            Observer::Cie1931 => "CIE 1931 2°",
            Observer::Cie1964 => "CIE 1964 10°",
            Observer::Cie2015 => "CIE 2015 2°",
        }
    }
}

named_choice!(Observer, "observer");

/// The three colour-matching functions of one observer, on a common 1 nm grid (checked by
/// [`Cmf::from_csv`], the one way to make one).
#[derive(Debug, Clone)]
pub struct Cmf {
    xyz: [PiecewiseLinear; 3],
}

impl Cmf {
    /// x̄, ȳ, z̄ in that order.
    pub fn functions(&self) -> &[PiecewiseLinear; 3] {
        &self.xyz
    }

    /// Parses a `wavelength,xbar,ybar,zbar` table and checks the 1 nm grid.
    pub fn from_csv(name: &str, text: &str) -> Result<Self, CmfError> {
        Ok(Self { xyz: parse_1nm_triple(name, text)? })
    }

    /// Three functions sampled at `lambda` (a 1 nm grid), e.g. the XYZ functions a
    /// colour-vision simulation derives from cone fundamentals ([`super::cone`]).
    pub fn from_samples(name: &str, lambda: Vec<f64>, [x, y, z]: [Vec<f64>; 3]) -> Result<Self, CmfError> {
        Ok(Self { xyz: triple_on_1nm_grid(name, lambda, [x, y, z])? })
    }

    /// (x̄, ȳ, z̄) at `lambda` nm, linearly interpolated, 0 outside the table.
    pub fn at(&self, lambda: f64) -> [f64; 3] {
        self.xyz.each_ref().map(|f| f.eval(lambda))
    }

    /// (∫x̄, ∫ȳ, ∫z̄) over `[lo, hi]` nm, exact for the piecewise-linear CMF (no 683 factor).
    ///
    /// Example: ∫ȳ of CIE 1931 over its table, 360–830 nm, is pbrt-v4's `CIE_Y_integral`
    /// (106.856895, `src/pbrt/util/spectrum.h`), to 2·10⁻⁷.
    ///
    /// ```
    /// use spectone::core::spectral::cmf::Observer;
    /// let y = Observer::Cie1931.cmf().integral(360.0, 830.0)[1];
    /// assert!((y - 106.856895).abs() < 2e-7 * 106.856895, "{y}");
    /// ```
    pub fn integral(&self, lo: f64, hi: f64) -> [f64; 3] {
        self.xyz.each_ref().map(|f| f.integral(lo, hi))
    }

    /// The wavelength range covered by the table.
    pub fn domain(&self) -> (f64, f64) {
        self.xyz[1].domain()
    }
}

/// Parses a `wavelength,a,b,c` table on a 1 nm grid into its three functions (the one check of
/// every embedded observer table, CMF or cone fundamentals).
pub fn parse_1nm_triple(name: &str, text: &str) -> Result<[PiecewiseLinear; 3], CmfError> {
    let (lambda, columns) = parse_table(name, text)?.into_parts();
    let found = columns.len();
    let columns: [Vec<f64>; 3] = columns.try_into().map_err(|_| CmfError::Columns { name: name.to_string(), found })?;
    triple_on_1nm_grid(name, lambda, columns)
}

/// Three functions sampled at `lambda`, which must step by 1 nm.
fn triple_on_1nm_grid(name: &str, lambda: Vec<f64>, columns: [Vec<f64>; 3]) -> Result<[PiecewiseLinear; 3], CmfError> {
    if let Some(w) = lambda.windows(2).find(|w| w[1] - w[0] != 1.0) {
        return Err(CmfError::Grid { name: name.to_string(), from: w[0], to: w[1] });
    }
    let [a, b, c] = columns;
    let make = |v| {
        PiecewiseLinear::new(lambda.clone(), v).map_err(|reason| CmfError::Spectrum { name: name.to_string(), reason })
    };
    Ok([make(a)?, make(b)?, make(c)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_tables_are_valid() {
        for o in Observer::ALL {
            let (lo, hi) = o.cmf().domain();
            assert_eq!(hi, 830.0, "{o}");
            assert!(lo == 360.0 || lo == 390.0, "{o}");
        }
    }

    #[test]
    fn point_values_match_the_table() {
        // Published CIE 1931 values (data/SOURCES.md) and midpoint interpolation.
        let c = Observer::Cie1931.cmf();
        assert_eq!(c.at(555.0), [0.5120501, 1.0, 0.005749999]);
        let p = c.at(420.5);
        for (got, want) in p.iter().zip([0.1418691, 0.00427312, 0.6820419]) {
            assert!((got - want).abs() < 5e-8, "{got} vs {want}");
        }
        let p = c.at(599.7);
        for (got, want) in p.iter().zip([1.06241288, 0.63485344, 0.000812768]) {
            assert!((got - want).abs() < 5e-8, "{got} vs {want}");
        }
        assert_eq!(c.at(359.9), [0.0; 3]);
        assert_eq!(c.at(830.1), [0.0; 3]);
    }

    #[test]
    fn observer_parses_from_its_id() {
        assert_eq!("1964".parse::<Observer>(), Ok(Observer::Cie1964));
        assert!("1932".parse::<Observer>().unwrap_err().to_string().contains("1931, 1964, 2015"));
    }

    #[test]
    fn malformed_tables_are_refused_by_kind() {
        let two = "nm,x,y\n400,1,2\n401,1,2\n";
        assert_eq!(Cmf::from_csv("t", two).unwrap_err(), CmfError::Columns { name: "t".into(), found: 2 });
        let gap = "nm,x,y,z\n400,1,2,3\n402,1,2,3\n";
        assert_eq!(Cmf::from_csv("t", gap).unwrap_err().to_string(), "t: not a 1 nm grid at 400 → 402 nm");
        assert!(matches!(Cmf::from_csv("t", ""), Err(CmfError::Table(_))));
    }
}

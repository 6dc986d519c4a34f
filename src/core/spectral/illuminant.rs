//! Illuminants for reflective images (and white balance): the CIE daylight series D at any
//! CCT, Planckian radiators at any temperature, the CIE tables (D50, D55, D65, D75, A, F1–F12,
//! the LED series), equal-energy E, or a CSV file.
//!
//! The names are the command line's, the viewer's and Python's: `d65`, `d:5600`, `planck:3200`,
//! `f11`, `led-b3`, `FILE.csv` ([`Illuminant::from_str`] and [`fmt::Display`] are each other's
//! inverse).

mod cie_tables;
mod daylight;
mod planck;

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use thiserror::Error;

pub use self::cie_tables::{CieTable, Fluorescent, Led};
pub use self::daylight::{DaylightCct, DaylightCctError, DAYLIGHT_CCT_RANGE};
pub use self::planck::{PlanckTemperature, PlanckTemperatureError, C2_NM_K, PLANCK_RANGE};
use super::cmf::Observer;
use super::spectrum::{integrate_product, PiecewiseLinear, SpectrumError};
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
    /// The light has no luminance for the observer (∫S·ȳ ≤ 0), so it has no white.
    #[error("{name} has no luminance for the {observer} observer (∫S·ȳ = {y}), so it has no white")]
    NoLuminance { name: String, observer: &'static str, y: f64 },
}

/// A name that is no illuminant, or a temperature out of its range.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum UnknownIlluminant {
    /// Not a name of an illuminant.
    #[error(
        "unknown illuminant `{0}`; expected d50, d55, d65, d75, d:CCT (4000–25000 K), a, planck:KELVIN, e, \
         f1…f12, led-b1…led-b5, led-bh1, led-rgb1, led-v1, led-v2 or a FILE.csv"
    )]
    Name(String),
    /// `d:` or `planck:` with something that is not a number.
    #[error("`{0}`: the temperature is not a number of kelvin")]
    NotANumber(String),
    /// A daylight CCT outside the D series' range.
    #[error("`{text}`: {reason}")]
    Daylight { text: String, reason: DaylightCctError },
    /// A Planckian temperature outside its range.
    #[error("`{text}`: {reason}")]
    Planck { text: String, reason: PlanckTemperatureError },
}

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
    /// Another tabulated CIE illuminant (D50, D55, D75, F1–F12, LED-…).
    Cie(CieTable),
    /// The CIE daylight series at a correlated colour temperature (`d:CCT`).
    Daylight(DaylightCct),
    /// A Planckian radiator (`planck:KELVIN`).
    Planck(PlanckTemperature),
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
            Illuminant::Cie(table) => Ok(table.spectrum()),
            Illuminant::Daylight(cct) => Ok(cct.spectrum()),
            Illuminant::Planck(t) => Ok(t.spectrum()),
            Illuminant::File(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|reason| IlluminantError::Read { path: path.clone(), reason })?;
                from_csv(&path.display().to_string(), &text)
            }
        }
    }

    /// The white of this light for `observer`: the XYZ of a perfect white reflector under it,
    /// scaled to Y = 1, X = ∫S·x̄ / ∫S·ȳ, Z = ∫S·z̄ / ∫S·ȳ (CIE 015:2018 eq. 7.1 with
    /// k = 1/∫S·ȳ), integrated exactly over the observer's table.
    ///
    /// ```
    /// # use spectone::core::spectral::{cmf::Observer, illuminant::Illuminant};
    /// let [x, y, z] = Illuminant::D65.white(Observer::Cie1931).unwrap();
    /// assert!((x - 0.95047).abs() < 2e-4 && y == 1.0 && (z - 1.08883).abs() < 2e-4);
    /// ```
    pub fn white(&self, observer: Observer) -> Result<[f64; 3], IlluminantError> {
        let light = self.spectrum()?;
        let cmf = observer.cmf();
        let (lo, hi) = cmf.domain();
        let [x, y, z] = cmf.functions().each_ref().map(|c| integrate_product(c, Some(&light), lo, hi));
        if y.is_nan() || y <= 0.0 {
            return Err(IlluminantError::NoLuminance { name: self.to_string(), observer: observer.label(), y });
        }
        Ok([x / y, 1.0, z / y])
    }

    /// The named illuminants a menu lists, in order (D and Planck at any temperature, and files,
    /// come on top of these).
    pub fn named() -> impl Iterator<Item = Illuminant> {
        let tables = || CieTable::all().map(Illuminant::Cie);
        let daylight = tables().take(2).chain([Illuminant::D65]).chain(tables().skip(2).take(1));
        daylight.chain([Illuminant::A, Illuminant::E]).chain(tables().skip(3))
    }

    /// The daylight at `kelvin` (CCT).
    pub fn daylight(kelvin: f64) -> Result<Illuminant, DaylightCctError> {
        DaylightCct::new(kelvin).map(Illuminant::Daylight)
    }

    /// A Planckian radiator at `kelvin`.
    pub fn planck(kelvin: f64) -> Result<Illuminant, PlanckTemperatureError> {
        PlanckTemperature::new(kelvin).map(Illuminant::Planck)
    }
}

/// The prefix of a daylight at any CCT (`d:5600`).
const DAYLIGHT_PREFIX: &str = "d:";
/// The prefix of a Planckian radiator (`planck:3200`).
const PLANCK_PREFIX: &str = "planck:";

impl fmt::Display for Illuminant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Illuminant::D65 => f.write_str("d65"),
            Illuminant::A => f.write_str("a"),
            Illuminant::E => f.write_str("e"),
            Illuminant::Cie(table) => write!(f, "{table}"),
            Illuminant::Daylight(cct) => write!(f, "{DAYLIGHT_PREFIX}{cct}"),
            Illuminant::Planck(t) => write!(f, "{PLANCK_PREFIX}{t}"),
            Illuminant::File(p) => write!(f, "{}", p.display()),
        }
    }
}

impl FromStr for Illuminant {
    type Err = UnknownIlluminant;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.to_ascii_lowercase();
        let kelvin = |number: &str| -> Result<f64, UnknownIlluminant> {
            let number = number.trim().trim_end_matches('k');
            number.parse::<f64>().map_err(|_| UnknownIlluminant::NotANumber(s.to_string()))
        };
        if let Some(number) = lower.strip_prefix(DAYLIGHT_PREFIX) {
            return Illuminant::daylight(kelvin(number)?)
                .map_err(|reason| UnknownIlluminant::Daylight { text: s.to_string(), reason });
        }
        if let Some(number) = lower.strip_prefix(PLANCK_PREFIX) {
            return Illuminant::planck(kelvin(number)?)
                .map_err(|reason| UnknownIlluminant::Planck { text: s.to_string(), reason });
        }
        Ok(match lower.as_str() {
            "d65" => Illuminant::D65,
            "a" => Illuminant::A,
            "e" => Illuminant::E,
            _ if lower.ends_with(".csv") => Illuminant::File(PathBuf::from(s)),
            _ => {
                return CieTable::parse(&lower)
                    .map(Illuminant::Cie)
                    .ok_or_else(|| UnknownIlluminant::Name(s.to_string()))
            }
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
        assert!("f13".parse::<Illuminant>().is_err());
        let e = Illuminant::File("/nonexistent/x.csv".into()).spectrum().unwrap_err();
        assert!(matches!(&e, IlluminantError::Read { path, .. } if path.as_os_str() == "/nonexistent/x.csv"), "{e}");
        assert!(e.to_string().starts_with("cannot read illuminant file /nonexistent/x.csv: "), "{e}");
    }

    #[test]
    fn every_name_parses_back_from_its_display() {
        let mut all: Vec<Illuminant> = Illuminant::named().collect();
        all.extend([Illuminant::daylight(5600.0).unwrap(), Illuminant::planck(3200.5).unwrap()]);
        assert_eq!(all.len(), 4 + 2 + 12 + 9 + 2);
        for i in all {
            assert_eq!(i.to_string().parse::<Illuminant>(), Ok(i.clone()), "{i}");
            assert_eq!(i.to_string().to_uppercase().parse::<Illuminant>(), Ok(i.clone()), "{i}");
        }
        assert_eq!("d:5600K".parse::<Illuminant>(), Ok(Illuminant::daylight(5600.0).unwrap()));
        assert_eq!("LED-B3".parse::<Illuminant>().unwrap().to_string(), "led-b3");
    }

    #[test]
    fn bad_temperatures_say_what_and_why() {
        let e = "d:3000".parse::<Illuminant>().unwrap_err();
        assert_eq!(e.to_string(), "`d:3000`: daylight CCT 3000 K is outside the CIE D-series range 4000–25000 K");
        let e = "planck:hot".parse::<Illuminant>().unwrap_err();
        assert_eq!(e, UnknownIlluminant::NotANumber("planck:hot".into()));
        assert!(matches!("planck:-5".parse::<Illuminant>(), Err(UnknownIlluminant::Planck { .. })));
        assert!(matches!("d:nan".parse::<Illuminant>(), Err(UnknownIlluminant::Daylight { .. })));
    }

    #[test]
    fn a_light_without_luminance_has_no_white() {
        let dir = std::env::temp_dir().join(format!("spectone-illuminant-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("uv.csv");
        std::fs::write(&path, "wavelength,value\n300,1\n350,1\n").unwrap();
        let e = Illuminant::File(path.clone()).white(Observer::Cie1931).unwrap_err();
        assert!(matches!(e, IlluminantError::NoLuminance { y: 0.0, .. }), "{e}");
        assert!(e.to_string().starts_with(&format!("{} has no luminance", path.display())), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn whites_of_the_tables_match_data_sources() {
        // data/SOURCES.md: D65 and A whites with the 1931 observer by a 5 nm sum,
        // X/Y = 0.950465, Z/Y = 1.088970 and X/Y = 1.098495, Z/Y = 0.355851; the exact integral
        // of the linear interpolant differs from the 5 nm sum in the fourth decimal.
        let d65 = Illuminant::D65.white(Observer::Cie1931).unwrap();
        assert!((d65[0] - 0.950465).abs() < 3e-4 && (d65[2] - 1.088970).abs() < 3e-4, "{d65:?}");
        let a = Illuminant::A.white(Observer::Cie1931).unwrap();
        assert!((a[0] - 1.098495).abs() < 3e-4 && (a[2] - 0.355851).abs() < 3e-4, "{a:?}");
    }
}

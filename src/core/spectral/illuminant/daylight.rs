//! The CIE daylight series D at any correlated colour temperature, from the S₀, S₁, S₂ basis.
//!
//! CIE 015:2018 *Colorimetry* §4.1.2 (and its Table 6 for the basis, in `data/illuminant_d_basis.csv`):
//! the chromaticity of daylight at CCT T is on the daylight locus (eqs. 4.7–4.9), and its relative
//! spectral power distribution is S(λ) = S₀(λ) + M₁·S₁(λ) + M₂·S₂(λ), 100 at 560 nm (S₁ and S₂
//! are 0 there).

use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::OnceLock;

use thiserror::Error;

use crate::core::spectral::spectrum::PiecewiseLinear;
use crate::core::spectral::tabulated::{parse_table, Table};

/// The correlated colour temperatures the daylight locus formula covers, in K (CIE 015:2018 eq. 4.7).
pub const DAYLIGHT_CCT_RANGE: (f64, f64) = (4000.0, 25_000.0);

/// A temperature outside the daylight locus formula's range.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("daylight CCT {0} K is outside the CIE D-series range {lo}–{hi} K", lo = DAYLIGHT_CCT_RANGE.0, hi = DAYLIGHT_CCT_RANGE.1)]
pub struct DaylightCctError(pub f64);

/// A correlated colour temperature of daylight, in K, within [`DAYLIGHT_CCT_RANGE`] by construction.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "gui", serde(try_from = "f64", into = "f64"))]
pub struct DaylightCct(f64);

impl DaylightCct {
    /// Validates `kelvin`.
    pub fn new(kelvin: f64) -> Result<Self, DaylightCctError> {
        let (lo, hi) = DAYLIGHT_CCT_RANGE;
        if (lo..=hi).contains(&kelvin) {
            Ok(Self(kelvin))
        } else {
            Err(DaylightCctError(kelvin))
        }
    }

    /// The temperature in K.
    pub fn kelvin(self) -> f64 {
        self.0
    }

    /// The chromaticity of daylight at this CCT (CIE 015:2018 eqs. 4.7 and 4.8):
    /// x_D = a/T³ + b/T² + c/T + d with one set of coefficients below 7000 K and another above,
    /// y_D = −3.000·x_D² + 2.870·x_D − 0.275.
    ///
    /// ```
    /// # use spectone::core::spectral::illuminant::DaylightCct;
    /// let [x, y] = DaylightCct::new(6504.0).unwrap().xy();
    /// assert!((x - 0.312_714).abs() < 1e-6 && (y - 0.329_119).abs() < 1e-6);
    /// ```
    pub fn xy(self) -> [f64; 2] {
        let t = self.0;
        let x = if t <= 7000.0 {
            -4.6070e9 / t.powi(3) + 2.9678e6 / t.powi(2) + 0.09911e3 / t + 0.244063
        } else {
            -2.0064e9 / t.powi(3) + 1.9018e6 / t.powi(2) + 0.24748e3 / t + 0.237040
        };
        [x, -3.000 * x * x + 2.870 * x - 0.275]
    }

    /// The weights M₁, M₂ of S₁, S₂ (CIE 015:2018 eq. 4.9), rounded to three decimals as CIE 015
    /// rounds them for its tabulated D series (and colour-science's `sd_CIE_illuminant_D_series`
    /// does by default), so that `d:6504` gives D65's values, not ones a rounding away.
    ///
    /// ```
    /// # use spectone::core::spectral::illuminant::DaylightCct;
    /// assert_eq!(DaylightCct::new(6504.0).unwrap().m1_m2(), [-0.294, -0.689]);
    /// ```
    pub fn m1_m2(self) -> [f64; 2] {
        let [x, y] = self.xy();
        let m = 0.0241 + 0.2562 * x - 0.7341 * y;
        let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / m;
        let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / m;
        [m1, m2].map(|v| (v * 1000.0).round() / 1000.0)
    }

    /// The relative spectral power distribution S₀ + M₁S₁ + M₂S₂ on the basis' 5 nm grid
    /// (300–830 nm), linear in between.
    pub fn spectrum(self) -> PiecewiseLinear {
        let [m1, m2] = self.m1_m2();
        let basis = basis();
        let [s0, s1, s2] = [0, 1, 2].map(|c| &basis.columns()[c]);
        let values = (0..s0.len()).map(|i| s0[i] + m1 * s1[i] + m2 * s2[i]).collect();
        PiecewiseLinear::new(basis.lambda().to_vec(), values)
            .expect("finite weights of the checked basis table on its increasing grid")
    }
}

/// S₀, S₁, S₂ of CIE 015:2018 Table 6, parsed once.
fn basis() -> &'static Table {
    static BASIS: OnceLock<Table> = OnceLock::new();
    BASIS.get_or_init(|| {
        // Compiled in and checked by `the_basis_table_has_three_columns`: a failure is a build defect.
        parse_table("illuminant_d_basis.csv", include_str!("../../../../data/illuminant_d_basis.csv"))
            .expect("the embedded D-series basis is a valid table")
    })
}

impl TryFrom<f64> for DaylightCct {
    type Error = DaylightCctError;
    fn try_from(kelvin: f64) -> Result<Self, Self::Error> {
        Self::new(kelvin)
    }
}

impl From<DaylightCct> for f64 {
    fn from(t: DaylightCct) -> f64 {
        t.0
    }
}

impl Eq for DaylightCct {}

impl Hash for DaylightCct {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state); // finite by construction, and never −0
    }
}

impl fmt::Display for DaylightCct {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_basis_table_has_three_columns() {
        let b = basis();
        assert_eq!(b.names(), ["s0", "s1", "s2"]);
        assert_eq!((b.lambda()[0], *b.lambda().last().unwrap(), b.lambda().len()), (300.0, 830.0, 107));
        // CIE 015:2018 Table 6 at 560 nm: S₀ = 100, S₁ = S₂ = 0.
        let at = b.lambda().iter().position(|&l| l == 560.0).unwrap();
        assert_eq!([0, 1, 2].map(|c| b.columns()[c][at]), [100.0, 0.0, 0.0]);
    }

    #[test]
    fn the_range_is_checked() {
        assert!(DaylightCct::new(4000.0).is_ok() && DaylightCct::new(25_000.0).is_ok());
        for bad in [3999.0, 25_001.0, f64::NAN, f64::INFINITY, -6500.0] {
            let e = DaylightCct::new(bad).unwrap_err();
            assert!(e.to_string().contains("4000–25000 K"), "{e}");
        }
    }

    #[test]
    fn d65_from_the_formula_is_the_d65_table() {
        // CIE 015:2018 computes its D65 table from these M₁, M₂ (then rounds S to 6 digits).
        let formula = DaylightCct::new(6500.0 * 1.4388 / 1.4380).unwrap().spectrum();
        let table = crate::core::spectral::illuminant::Illuminant::D65.spectrum().unwrap();
        for l in (300..=780).step_by(5).map(f64::from) {
            let (f, t) = (formula.eval(l), table.eval(l));
            assert!((f - t).abs() <= 1e-3 * t.max(1.0), "{l} nm: formula {f}, table {t}");
        }
    }
}

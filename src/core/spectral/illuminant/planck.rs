//! Planckian (blackbody) radiators at any temperature, as CIE 015:2018 specifies them.
//!
//! Planck's law M(λ, T) = c₁·λ⁻⁵ / (exp(c₂/(λT)) − 1) with c₂ = 1.4388 × 10⁻² m·K, the value of
//! the International Temperature Scale of 1990 that CIE 015:2018 §4.1.1 prescribes (not CODATA's
//! 1.438777 × 10⁻² m·K); c₁ cancels in a relative spectrum.

use std::fmt;
use std::hash::{Hash, Hasher};

use thiserror::Error;

use crate::core::spectral::spectrum::PiecewiseLinear;

/// c₂ of the ITS-90 in nm·K (1.4388 × 10⁻² m·K).
pub const C2_NM_K: f64 = 1.4388e7;

/// The temperatures a Planckian radiator may have here, in K: from far below any lamp to far
/// above any star, where the relative spectrum is still finite at every wavelength in f64.
pub const PLANCK_RANGE: (f64, f64) = (100.0, 1.0e6);

/// The wavelengths the spectrum is sampled at: 300–830 nm at 1 nm (linear in between, within
/// 4e-6 relative of the law at every λ for T ≥ 1000 K).
const GRID: (u32, u32) = (300, 830);

/// A temperature outside [`PLANCK_RANGE`].
#[derive(Debug, Error, Clone, PartialEq)]
#[error("Planckian temperature {0} K is outside {lo}–{hi} K", lo = PLANCK_RANGE.0, hi = PLANCK_RANGE.1)]
pub struct PlanckTemperatureError(pub f64);

/// The temperature of a Planckian radiator, in K, within [`PLANCK_RANGE`] by construction.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "gui", serde(try_from = "f64", into = "f64"))]
pub struct PlanckTemperature(f64);

impl PlanckTemperature {
    /// Validates `kelvin`.
    pub fn new(kelvin: f64) -> Result<Self, PlanckTemperatureError> {
        let (lo, hi) = PLANCK_RANGE;
        if (lo..=hi).contains(&kelvin) {
            Ok(Self(kelvin))
        } else {
            Err(PlanckTemperatureError(kelvin))
        }
    }

    /// The temperature in K.
    pub fn kelvin(self) -> f64 {
        self.0
    }

    /// M(λ, T) / M(560 nm, T) × 100: the relative spectral power at `lambda` nm, normalised as
    /// CIE tables are. Written as exp(a − b)·(1 − e⁻ᵃ)/(1 − e⁻ᵇ) with a = c₂/(560 T),
    /// b = c₂/(λT), so that no exponential overflows at low T.
    ///
    /// CIE illuminant A is this at 2848 K with the older c₂ = 1.435 × 10⁻² m·K, i.e. at
    /// 2856 K with c₂ = 1.4388 × 10⁻² m·K (CIE 015:2018 §4.1.1); its table gives 9.7951 at 380 nm:
    /// ```
    /// # use spectone::core::spectral::illuminant::PlanckTemperature;
    /// let t = PlanckTemperature::new(2848.0 * 1.4388 / 1.435).unwrap();
    /// assert!((t.relative_power(380.0) - 9.7951).abs() < 1e-4);
    /// assert!((t.relative_power(560.0) - 100.0).abs() < 1e-12);
    /// ```
    pub fn relative_power(self, lambda: f64) -> f64 {
        let (a, b) = (C2_NM_K / (560.0 * self.0), C2_NM_K / (lambda * self.0));
        100.0 * (560.0 / lambda).powi(5) * (a - b).exp() * (-(-a).exp_m1()) / (-(-b).exp_m1())
    }

    /// The relative spectrum on a 1 nm grid from 300 to 830 nm, linear in between.
    pub fn spectrum(self) -> PiecewiseLinear {
        let lambda: Vec<f64> = (GRID.0..=GRID.1).map(f64::from).collect();
        let value = lambda.iter().map(|&l| self.relative_power(l)).collect();
        PiecewiseLinear::new(lambda, value).expect("finite powers within PLANCK_RANGE on an increasing grid")
    }
}

impl TryFrom<f64> for PlanckTemperature {
    type Error = PlanckTemperatureError;
    fn try_from(kelvin: f64) -> Result<Self, Self::Error> {
        Self::new(kelvin)
    }
}

impl From<PlanckTemperature> for f64 {
    fn from(t: PlanckTemperature) -> f64 {
        t.0
    }
}

impl Eq for PlanckTemperature {}

impl Hash for PlanckTemperature {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state); // finite and positive by construction
    }
}

impl fmt::Display for PlanckTemperature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_matches_the_a_table() {
        // CIE illuminant A's table (data/SOURCES.md: the defining formula within 4.1e-6).
        let t = PlanckTemperature::new(2848.0 * 1.4388 / 1.435).unwrap();
        let a = crate::core::spectral::illuminant::Illuminant::A.spectrum().unwrap();
        for l in (300..=780).step_by(5).map(f64::from) {
            let (law, table) = (t.relative_power(l), a.eval(l));
            assert!((law - table).abs() <= 1e-5 * table, "{l} nm: law {law}, table {table}");
        }
    }

    #[test]
    fn wien_displacement_moves_the_peak() {
        // Wien: λ_max·T = 2.8978e6 nm·K (with c₂ = 1.4388e7 nm·K: c₂/4.96511).
        let t = PlanckTemperature::new(5000.0).unwrap();
        let peak = (300..=830).map(f64::from).max_by(|a, b| t.relative_power(*a).total_cmp(&t.relative_power(*b)));
        assert_eq!(peak, Some((C2_NM_K / 4.965_114_231 / 5000.0).round()));
    }

    #[test]
    fn extreme_temperatures_stay_finite_and_ranges_are_checked() {
        for kelvin in [PLANCK_RANGE.0, PLANCK_RANGE.1] {
            let s = PlanckTemperature::new(kelvin).unwrap().spectrum();
            assert!(s.values().iter().all(|v| v.is_finite() && *v >= 0.0), "{kelvin} K");
            assert!((s.eval(560.0) - 100.0).abs() < 1e-12, "{kelvin} K");
        }
        for bad in [99.0, 1.1e6, f64::NAN, 0.0, -1.0] {
            assert!(PlanckTemperature::new(bad).unwrap_err().to_string().contains("100–1000000 K"));
        }
    }
}

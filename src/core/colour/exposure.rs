//! Exposure compensation in photographic stops, as a spectral EXR's `EV` attribute asks.
//!
//! Fichet, Pacanowski, Wilkie, "An OpenEXR Layout for Spectral Images" (JCGT 10(3), 2021) store
//! the radiance absolute and an `EV` attribute for showing it; the authors' reference
//! implementation (afichet/spectral-exr, `SpectralImage::getRGBImage`) multiplies the colour by
//! 2^EV. spectone does the same, before the tone map: XYZ_exposed = 2^EV · XYZ. `spectone xyz`
//! writes the unexposed, physical XYZ.
//!
//! The tone map depends on XYZ only through k·X, k·Y, k·Z (`tonemap::tone_map`), so exposing by
//! 2^EV is the same as tone mapping with k·2^EV — [`Exposure::scale_k`] — and costs no pass over
//! the pixels. For whole stops 2^EV is a power of two and both forms are bit-identical.

use std::fmt;

use thiserror::Error;

use super::tonemap::{AutoK, ToneK};
use crate::core::readable::Readable;

/// Largest |EV| accepted: 2^64 ≈ 1.8e19 already spans any real exposure range.
pub const MAX_STOPS: f64 = 64.0;

/// Why an exposure was refused.
#[derive(Debug, Error, PartialEq)]
#[error("exposure {} EV is not a finite number of stops within ±{MAX_STOPS}", Readable(*.0))]
pub struct ExposureError(pub f64);

/// An exposure in stops (EV); 0 leaves the image as it is.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "gui", serde(try_from = "f64", into = "f64"))]
pub struct Exposure(f64);

/// Persisted settings pass the same check as typed ones.
impl TryFrom<f64> for Exposure {
    type Error = ExposureError;
    fn try_from(stops: f64) -> Result<Self, ExposureError> {
        Self::new(stops)
    }
}

impl From<Exposure> for f64 {
    fn from(exposure: Exposure) -> f64 {
        exposure.0
    }
}

impl Exposure {
    /// No change (0 EV).
    pub const NONE: Exposure = Exposure(0.0);

    /// Validates `stops`.
    pub fn new(stops: f64) -> Result<Self, ExposureError> {
        if stops.is_finite() && stops.abs() <= MAX_STOPS {
            Ok(Self(stops))
        } else {
            Err(ExposureError(stops))
        }
    }

    /// The value in stops.
    pub fn stops(self) -> f64 {
        self.0
    }

    /// The factor 2^EV that multiplies XYZ.
    ///
    /// Example: +1.5 EV → 2^1.5 ≈ 2.828.
    pub fn factor(self) -> f64 {
        self.0.exp2()
    }

    /// The tone-map k that shows the exposed image: k·2^EV (kept positive and finite, so a
    /// typed k of 1e300 at +64 EV saturates instead of failing).
    pub fn scale_k(self, k: ToneK) -> ToneK {
        let scaled = (k.get() * self.factor()).clamp(f64::MIN_POSITIVE, f64::MAX);
        ToneK::new(scaled).unwrap_or(k)
    }

    /// The k that, once exposed, gives `exposed_k`: for `--k auto`, which is chosen on the
    /// exposed image, so that auto exposure lands on the same picture whatever the EV.
    pub fn unscale_k(self, exposed_k: ToneK) -> ToneK {
        Exposure(-self.0).scale_k(exposed_k)
    }

    /// The k to render with for `--k auto` at this exposure: `chosen` (picked on the image as
    /// exposed) unscaled, except a black image's fallback k = 1, which is kept as it is (any k
    /// renders it black). The pipeline and the Python module both ask here.
    ///
    /// Example: at +2 EV the render multiplies k by 4, so an auto k of 0.04 is given as 0.01.
    ///
    /// ```
    /// use spectone::core::colour::exposure::Exposure;
    /// use spectone::core::colour::tonemap::{AutoK, ToneK};
    /// let chosen = AutoK { k: ToneK::new(0.04).unwrap(), black: false };
    /// assert_eq!(Exposure::new(2.0).unwrap().unscale_auto(chosen).k.get(), 0.01);
    /// ```
    pub fn unscale_auto(self, chosen: AutoK) -> AutoK {
        if chosen.black {
            chosen
        } else {
            AutoK { k: self.unscale_k(chosen.k), black: false }
        }
    }
}

impl fmt::Display for Exposure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:+}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::tonemap::tone_map;

    fn k(v: f64) -> ToneK {
        ToneK::new(v).unwrap()
    }

    #[test]
    fn worked_examples() {
        assert_eq!(Exposure::new(1.0).unwrap().factor(), 2.0);
        assert_eq!(Exposure::new(-3.0).unwrap().factor(), 0.125);
        assert!((Exposure::new(1.5).unwrap().factor() - 2.0f64.sqrt() * 2.0).abs() < 1e-15);
        assert_eq!(Exposure::NONE.scale_k(k(0.01)), k(0.01));
        assert_eq!(Exposure::new(2.0).unwrap().scale_k(k(0.01)).get(), 0.04);
        assert_eq!(Exposure::new(1.5).unwrap().to_string(), "+1.5");
    }

    #[test]
    fn exposing_xyz_equals_scaling_k() {
        // Hand check: XYZ (1, 2, 3) at +1 EV is (2, 4, 6); with k = 0.5 the tone map gives
        // (1, 2, 3)/(1 + 2) — the same as k = 1 on the unexposed values.
        let exposed = tone_map([2.0, 4.0, 6.0], k(0.5));
        let scaled = tone_map([1.0, 2.0, 3.0], Exposure::new(1.0).unwrap().scale_k(k(0.5)));
        assert_eq!(exposed, scaled);
        for (got, want) in scaled.iter().zip([1.0 / 3.0, 2.0 / 3.0, 1.0]) {
            assert!((got - want).abs() < 1e-15, "{scaled:?}");
        }
        // Fractional stops agree to rounding.
        let e = Exposure::new(-0.7).unwrap();
        for xyz in [[0.2, 0.5, 0.9], [30.0, 100.0, 50.0], [-1.0, -0.5, 2.0]] {
            let a = tone_map(xyz.map(|v| v * e.factor()), k(0.03));
            let b = tone_map(xyz, e.scale_k(k(0.03)));
            for (a, b) in a.iter().zip(b) {
                assert!((a - b).abs() <= 1e-15 * a.abs().max(1.0), "{xyz:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn unscale_undoes_scale() {
        let e = Exposure::new(5.0).unwrap();
        assert_eq!(e.unscale_k(e.scale_k(k(0.001))), k(0.001));
    }

    #[test]
    fn auto_k_is_unscaled_unless_black() {
        // +2 EV multiplies k by 4 at render time, so the auto k 0.04 is given as 0.01; a black
        // image's k = 1 stays 1.
        let e = Exposure::new(2.0).unwrap();
        let lit = e.unscale_auto(AutoK { k: k(0.04), black: false });
        assert_eq!(lit, AutoK { k: k(0.01), black: false });
        let black = AutoK { k: k(1.0), black: true };
        assert_eq!(e.unscale_auto(black), black);
    }

    #[test]
    fn extreme_products_stay_valid() {
        let up = Exposure::new(MAX_STOPS).unwrap().scale_k(k(1e300));
        assert_eq!(up.get(), f64::MAX);
        let down = Exposure::new(-MAX_STOPS).unwrap().scale_k(k(1e-300));
        assert!(down.get() > 0.0);
    }

    #[test]
    fn refuses_non_finite_and_huge_stops() {
        for bad in [f64::NAN, f64::INFINITY, 64.5, -1000.0] {
            assert!(Exposure::new(bad).is_err(), "{bad}");
        }
        assert_eq!(
            Exposure::new(f64::NAN).unwrap_err().to_string(),
            "exposure NaN EV is not a finite number of stops within ±64"
        );
        assert_eq!(
            Exposure::new(f64::from(1e30_f32)).unwrap_err().to_string(),
            "exposure 1e30 EV is not a finite number of stops within ±64"
        );
    }
}

//! The seed page's one-parameter tone map and the automatic choice of k.
//!
//! X₀ = kX/(1+kY), Y₀ = kY/(1+kY), Z₀ = kZ/(1+kY). The page prints Z₀ = kY/(1+kY): a typo that
//! makes Z₀ = Y₀ and pulls every colour toward a fixed hue. Dividing all three by the same
//! 1 + kY keeps the chromaticity x, y of every pixel (Reinhard et al. 2002 applied to XYZ).

use std::fmt;

use thiserror::Error;

use crate::core::spectral::image::XyzImage;

/// Why a k value was refused.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ToneError {
    /// k must be a positive, finite number.
    #[error("k must be a positive finite number, got {0}")]
    InvalidK(f64),
    /// The image has no finite pixel to average for `--k auto`.
    #[error("cannot choose k automatically: the image has no finite, positive luminance")]
    NoLuminance,
}

/// The tone-map parameter k, positive and finite by construction.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub struct ToneK(f64);

impl ToneK {
    /// Validates `k`.
    pub fn new(k: f64) -> Result<Self, ToneError> {
        if k.is_finite() && k > 0.0 {
            Ok(Self(k))
        } else {
            Err(ToneError::InvalidK(k))
        }
    }

    /// The value.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl fmt::Display for ToneK {
    /// Plain decimals from 0.001 to 1e6 (`0.01`, as typed), scientific outside (`4.5e-13`, not
    /// thirteen zeros); both parse back with `f64::from_str`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if (1e-3..1e6).contains(&self.0) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Largest magnitude a tone-mapped channel may take. X₀, Z₀ are unbounded when Y ≈ 0; capping
/// them keeps the RGB matrix from producing ∞ − ∞ = NaN, and is far beyond any displayable value.
pub const TONE_CAP: f64 = 1e30;

/// Tone maps one XYZ triple.
///
/// The denominator is 1 + k·|Y|: for Y ≥ 0 this is the seed formula; for negative Y (noise,
/// negative radiance) it compresses symmetrically instead of dividing by 1 + kY ≤ 0, so a
/// negative luminance never turns into a bright colour. When k·|Y| overflows, Y₀ → ±1 and
/// X₀ = X/|Y|. A non-finite channel anywhere (NaN, ±∞ in X, Y or Z) gives NaN in all three,
/// so the caller marks the pixel; the cap below never turns an infinite X or Z into a finite,
/// displayable value.
///
/// Source: the seed page's tone map X₀ = kX/(1 + kY), Y₀ = kY/(1 + kY), Z₀ = kZ/(1 + kY)
/// (its printed Z₀ has X for Z, a typo). Example: k = 1, XYZ = (1, 1, 1) → (0.5, 0.5, 0.5);
/// the seed scene's top-left pixel (380 nm, k = 1), XYZ (0.93252, 0.026585, 4.39675), has
/// 1 + kY = 1.026585 → (0.908371, 0.025897, 4.282889).
///
/// ```
/// use spectone::core::colour::tonemap::{tone_map, ToneK};
/// assert_eq!(tone_map([1.0, 1.0, 1.0], ToneK::new(1.0).unwrap()), [0.5, 0.5, 0.5]);
/// let shown = tone_map([0.93252, 0.026585, 4.39675], ToneK::new(1.0).unwrap());
/// for (got, want) in shown.iter().zip([0.908371, 0.025897, 4.282889]) {
///     assert!((got - want).abs() < 1e-6, "{got} vs {want}");
/// }
/// ```
pub fn tone_map(xyz: [f64; 3], k: ToneK) -> [f64; 3] {
    let k = k.0;
    if xyz.iter().any(|v| !v.is_finite()) {
        return [f64::NAN; 3];
    }
    let [x, y, z] = xyz;
    let t = k * y.abs();
    let out = if t.is_finite() {
        let s = k / (1.0 + t);
        [x * s, y.signum() * saturate(t), z * s]
    } else {
        let inv = 1.0 / y.abs();
        [x * inv, y.signum(), z * inv]
    };
    out.map(|v| if v.is_nan() { v } else { v.clamp(-TONE_CAP, TONE_CAP) })
}

/// CIE chromaticity x = X/(X+Y+Z), y = Y/(X+Y+Z) (CIE 015:2018 eq. 7.4).
///
/// `None` where it is undefined: a non-finite channel, or X+Y+Z ≤ 0 (black, or noise with a
/// negative sum), so a colourless pixel is never given a colour. The channels are divided by
/// their largest magnitude first, so the sum neither overflows (f64::MAX) nor loses digits in
/// subnormals; X+Y+Z ≈ 1e-12 (the 780 nm end of the seed scene) is an ordinary case.
///
/// Example: XYZ (0.3, 0.6, 0.1) → (0.3, 0.6).
pub fn chromaticity(xyz: [f64; 3]) -> Option<[f64; 2]> {
    if xyz.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let largest = xyz.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if largest == 0.0 {
        return None;
    }
    let [x, y, z] = xyz.map(|v| v / largest);
    let sum = x + y + z;
    (sum > 0.0).then(|| [x / sum, y / sum])
}

/// t/(1 + t) for t ≥ 0, rounded so that it never decreases as t grows and never exceeds 1.
///
/// Computing Y₀ as Y·(k/(1+kY)) rounds twice and can land one ulp above 1 or below its
/// neighbour (found by `tests/stability.rs`). Here t ≤ 1 uses t/(1+t) (full relative precision
/// for tiny t) and t > 1 uses 1 − 1/(1+t), a chain of correctly rounded monotone operations.
/// Both give 0.5 at t = 1. In f64 the result reaches exactly 1 once t > 2⁵³ ≈ 9e15.
fn saturate(t: f64) -> f64 {
    if t <= 1.0 {
        t / (1.0 + t)
    } else {
        1.0 - 1.0 / (1.0 + t)
    }
}

/// Reinhard's key value, the default `--key` for `--k auto`.
pub const DEFAULT_KEY: f64 = 0.18;

/// k = key / Ȳ_log, with Ȳ_log = exp(mean ln(δ + Y)) over finite pixels, negative Y as 0.
///
/// Source: Reinhard, Stark, Shirley, Ferwerda, "Photographic Tone Reproduction for Digital
/// Images", SIGGRAPH 2002, eq. 1. Because k·Y plays the role of L/Ȳ_log·key, choosing
/// k = key/Ȳ_log maps the log-average luminance to key/(1 + key). δ is 1e-4 × the mean positive
/// Y, so exactly black pixels (a third of some renders) pull the average down only boundedly.
pub fn auto_k(xyz: &XyzImage, key: f64) -> Result<ToneK, ToneError> {
    let ys = || xyz.data().iter().map(|p| f64::from(p[1])).filter(|y| y.is_finite()).map(|y| y.max(0.0));
    let (sum, count) = ys().fold((0.0, 0usize), |(s, n), y| (s + y, n + 1));
    let positive = ys().filter(|y| *y > 0.0).count();
    if count == 0 || positive == 0 || sum <= 0.0 {
        return Err(ToneError::NoLuminance);
    }
    let delta = 1e-4 * sum / positive as f64;
    let mean_log = ys().map(|y| (delta + y).ln()).sum::<f64>() / count as f64;
    ToneK::new(key / mean_log.exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(v: f64) -> ToneK {
        ToneK::new(v).unwrap()
    }

    #[test]
    fn worked_examples() {
        assert_eq!(tone_map([1.0, 1.0, 1.0], k(1.0)), [0.5, 0.5, 0.5]);
        // k = 0.01, XYZ = (30, 100, 50): 1 + kY = 2 → (0.15, 0.5, 0.25).
        assert_eq!(tone_map([30.0, 100.0, 50.0], k(0.01)), [0.15, 0.5, 0.25]);
    }

    #[test]
    fn z_uses_z_not_the_page_typo() {
        // The page's Z₀ = kY/(1+kY) would give 0.5 here.
        let out = tone_map([0.0, 1.0, 3.0], k(1.0));
        assert_eq!(out[2], 1.5);
    }

    #[test]
    fn k_prints_short_and_parses_back() {
        for (v, text) in [(0.01, "0.01"), (1.0, "1"), (0.001, "0.001"), (6.7296e-5, "6.7296e-5"), (2e6, "2e6")] {
            assert_eq!(k(v).to_string(), text);
            assert_eq!(text.parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn refuses_bad_k() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(ToneK::new(bad).is_err(), "{bad}");
        }
        assert_eq!(ToneK::new(-2.0).unwrap_err().to_string(), "k must be a positive finite number, got -2");
    }

    #[test]
    fn overflow_saturates_to_one() {
        let out = tone_map([1e30, 3.4e38, 1e30], k(1e300));
        assert_eq!(out[1], 1.0);
        assert!(out.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn a_non_finite_channel_is_never_capped_into_a_colour() {
        for bad in [[f64::INFINITY, 1.0, 1.0], [1.0, 1.0, f64::NEG_INFINITY], [f64::NAN, 0.0, 0.0]] {
            assert!(tone_map(bad, k(1.0)).iter().all(|v| v.is_nan()), "{bad:?}");
        }
    }

    #[test]
    fn chromaticity_rules() {
        let [x, y] = chromaticity([0.3, 0.6, 0.1]).unwrap();
        assert!((x - 0.3).abs() < 1e-15 && (y - 0.6).abs() < 1e-15);
        assert_eq!(chromaticity([0.0; 3]), None);
        assert_eq!(chromaticity([-1.0, -1.0, 0.5]), None);
        assert_eq!(chromaticity([f64::NAN, 1.0, 1.0]), None);
        assert_eq!(chromaticity([f64::MAX, f64::MAX, 0.0]), Some([0.5, 0.5]));
        let sub = chromaticity([1e-310, 2e-310, 1e-310]).unwrap();
        assert!((sub[0] - 0.25).abs() < 1e-12 && (sub[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn auto_k_maps_uniform_image_to_key() {
        let img = XyzImage::new(2, 1, vec![[1.0, 50.0, 1.0]; 2]).unwrap();
        let kk = auto_k(&img, 0.18).unwrap().get();
        assert!((kk * 50.0 * (1.0 + 1e-4) - 0.18).abs() < 1e-9, "{kk}");
        let black = XyzImage::new(1, 1, vec![[0.0; 3]]).unwrap();
        assert_eq!(auto_k(&black, 0.18), Err(ToneError::NoLuminance));
    }
}

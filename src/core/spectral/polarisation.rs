//! Degree and angle of polarisation of a polarised emissive image (S0–S3 per band, as
//! `core::spectral::image::StokesBands` keeps them beside S0).
//!
//! With the Stokes vector (S0, S1, S2, S3) of a pixel (E. Collett, "Field Guide to
//! Polarization", SPIE FG05, 2005, pp. 10–12; D. Goldstein, "Polarized Light", 3rd ed., 2011,
//! §4.3):
//! - degree of polarisation DoP = √(S1² + S2² + S3²) / S0,
//! - degree of linear polarisation DoLP = √(S1² + S2²) / S0,
//! - angle of polarisation AoP = ½·atan2(S2, S1), in (−90°, 90°], measured from the S1 axis
//!   (the file's `polarisationHandedness` fixes the sense of S3, which AoP does not use).
//!
//! A map is taken either in one band, or over the whole spectrum weighted by luminance: Stokes
//! vectors of incoherent light add (Collett p. 12), so Sᵢ,Y = Σ_b ȳ_b·Sᵢ,b with ȳ_b = ∫_bin ȳ dλ
//! (CIE 1931) is the Stokes vector of what a luminance meter behind a polariser would see. A
//! pixel with S0 ≤ 0 or a non-finite component has no polarisation (NaN).

use rayon::prelude::*;
use thiserror::Error;

use super::bins::{bin_weights, Bins};
use super::cmf::Observer;
use crate::core::spectral::image::SpectralImage;

/// What a polarisation map shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PolarisationQuantity {
    /// √(S1² + S2² + S3²) / S0, 0–1 (more from noise).
    #[default]
    Degree,
    /// √(S1² + S2²) / S0, 0–1.
    LinearDegree,
    /// ½·atan2(S2, S1), degrees in (−90, 90].
    Angle,
}

impl PolarisationQuantity {
    /// Every quantity, in menu order.
    pub const ALL: [PolarisationQuantity; 3] = [Self::Degree, Self::LinearDegree, Self::Angle];

    /// Its name in the viewer.
    pub fn label(self) -> &'static str {
        match self {
            Self::Degree => "degree of polarisation (DoP)",
            Self::LinearDegree => "degree of linear polarisation (DoLP)",
            Self::Angle => "angle of polarisation (AoP)",
        }
    }

    /// The Stokes components it needs besides S0.
    fn needs(self) -> &'static [u8] {
        match self {
            Self::Degree => &[1, 2, 3],
            Self::LinearDegree | Self::Angle => &[1, 2],
        }
    }
}

/// Over which light a map is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Spectral {
    /// Band `b` alone.
    Band(usize),
    /// All bands weighted by the CIE 1931 ȳ integral of each bin.
    Luminance,
}

/// Why no map could be made.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum PolarisationError {
    /// The image has no S1–S3 at all.
    #[error("the image is not polarised: it has no Stokes components S1–S3")]
    NotPolarised,
    /// A needed component is missing.
    #[error("{quantity} needs Stokes component S{component}, which the file does not have")]
    Missing { quantity: &'static str, component: u8 },
    /// A component does not have S0's pixels or bands.
    #[error("Stokes component S{component} ({found}) does not match S0 ({s0})")]
    Mismatch { component: u8, found: String, s0: String },
    /// The band index is beyond the cube.
    #[error("band {band} does not exist: the image has {bands} bands")]
    NoBand { band: usize, bands: usize },
}

/// A polarisation map: one value per pixel, row-major, NaN where undefined.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarisationMap {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// DoP or DoLP (0–1), or AoP in degrees.
    pub values: Vec<f32>,
    /// What the values are.
    pub quantity: PolarisationQuantity,
    /// Over which light.
    pub spectral: Spectral,
}

/// DoP, DoLP or AoP of one Stokes vector `[S0, S1, S2, S3]` (S3 unused but by DoP); NaN when
/// S0 ≤ 0 or a used component is not finite.
pub fn of_stokes(s: [f64; 4], quantity: PolarisationQuantity) -> f64 {
    let [s0, s1, s2, s3] = s;
    let used = match quantity {
        PolarisationQuantity::Degree => [s0, s1, s2, s3],
        PolarisationQuantity::LinearDegree | PolarisationQuantity::Angle => [s0, s1, s2, 0.0],
    };
    if s0 <= 0.0 || used.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    match quantity {
        PolarisationQuantity::Degree => (s1 * s1 + s2 * s2 + s3 * s3).sqrt() / s0,
        PolarisationQuantity::LinearDegree => s1.hypot(s2) / s0,
        PolarisationQuantity::Angle => 0.5 * s2.atan2(s1).to_degrees(),
    }
}

/// The components S1–S3 that `quantity` needs, checked against S0 (`None` where unused).
fn components(
    s0: &SpectralImage,
    quantity: PolarisationQuantity,
) -> Result<[Option<&SpectralImage>; 3], PolarisationError> {
    let stokes = s0.stokes().ok_or(PolarisationError::NotPolarised)?;
    let describe = |c: &SpectralImage| format!("{}×{}, {}", c.width(), c.height(), band_summary(c.bins()));
    let mut out = [None; 3];
    for &n in quantity.needs() {
        let c = stokes.component(n).ok_or(PolarisationError::Missing { quantity: quantity.label(), component: n })?;
        if (c.width(), c.height()) != (s0.width(), s0.height()) || c.bins() != s0.bins() {
            return Err(PolarisationError::Mismatch { component: n, found: describe(c), s0: describe(s0) });
        }
        out[usize::from(n) - 1] = Some(c);
    }
    Ok(out)
}

/// "8 bands 400–680 nm" (centres).
fn band_summary(bins: &Bins) -> String {
    let s = bins.as_slice();
    match (s.first(), s.last()) {
        (Some(a), Some(b)) => format!("{} bands {}–{} nm", s.len(), a.centre(), b.centre()),
        _ => "no bands".to_string(),
    }
}

/// The map of `quantity` over `spectral` light of the polarised image whose S0 is `s0`.
pub fn polarisation_map(
    s0: &SpectralImage,
    quantity: PolarisationQuantity,
    spectral: Spectral,
) -> Result<PolarisationMap, PolarisationError> {
    let stokes = components(s0, quantity)?;
    let bands = s0.bins().len();
    // Per band weights: one band alone, or ȳ of each bin.
    let weights: Vec<f64> = match spectral {
        Spectral::Band(b) if b < bands => (0..bands).map(|i| f64::from(u8::from(i == b))).collect(),
        Spectral::Band(band) => return Err(PolarisationError::NoBand { band, bands }),
        Spectral::Luminance => {
            bin_weights(s0.bins(), Observer::Cie1931.cmf(), None, 1.0).iter().map(|w| w[1]).collect()
        }
    };
    let (w, h) = (s0.width(), s0.height());
    let weighted = |cube: Option<&SpectralImage>, col: usize, row: usize| -> f64 {
        cube.and_then(|c| c.pixel(col, row))
            .map_or(0.0, |v| v.iter().zip(&weights).filter(|(_, w)| **w != 0.0).map(|(v, w)| f64::from(*v) * w).sum())
    };
    let values = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let (col, row) = (i % w, i / w);
            let s = [
                weighted(Some(s0), col, row),
                weighted(stokes[0], col, row),
                weighted(stokes[1], col, row),
                weighted(stokes[2], col, row),
            ];
            of_stokes(s, quantity) as f32
        })
        .collect();
    Ok(PolarisationMap { width: w, height: h, values, quantity, spectral })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::image::Quantity;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn textbook_stokes_vectors() {
        use PolarisationQuantity::*;
        // Collett, Field Guide to Polarization, p. 11: linear +45° light is (1, 0, 1, 0), linear
        // horizontal (1, 1, 0, 0), vertical (1, −1, 0, 0), right circular (1, 0, 0, 1).
        assert!(close(of_stokes([1.0, 0.0, 1.0, 0.0], Degree), 1.0));
        assert!(close(of_stokes([1.0, 0.0, 1.0, 0.0], Angle), 45.0));
        assert!(close(of_stokes([1.0, 1.0, 0.0, 0.0], Angle), 0.0));
        assert!(close(of_stokes([1.0, -1.0, 0.0, 0.0], Angle), 90.0));
        assert!(close(of_stokes([1.0, 0.0, -1.0, 0.0], Angle), -45.0));
        assert!(close(of_stokes([1.0, 0.0, 0.0, 1.0], Degree), 1.0));
        assert!(close(of_stokes([1.0, 0.0, 0.0, 1.0], LinearDegree), 0.0), "circular light has no linear part");
        // Half polarised: (2, 0.6, 0.8, 0) → DoP = 1/2, AoP = ½·atan2(0.8, 0.6) = 26.565°.
        assert!(close(of_stokes([2.0, 0.6, 0.8, 0.0], Degree), 0.5));
        assert!((of_stokes([2.0, 0.6, 0.8, 0.0], Angle) - 26.565_051_177_077_99).abs() < 1e-9);
        // Unpolarised (1, 0, 0, 0): DoP 0; no light: undefined.
        assert_eq!(of_stokes([1.0, 0.0, 0.0, 0.0], Degree), 0.0);
        assert!(of_stokes([0.0, 0.0, 0.0, 0.0], Degree).is_nan());
        assert!(of_stokes([1.0, f64::NAN, 0.0, 0.0], Angle).is_nan());
    }

    /// 2×1 image, bands at 500 and 600 nm; `s[c]` gives component c's values per pixel and band.
    fn image(s: [[f32; 4]; 4]) -> SpectralImage {
        let bins = Bins::from_edges(&[450.0, 550.0, 650.0]).unwrap();
        let cube = |v: [f32; 4]| SpectralImage::new(2, 1, bins.clone(), Quantity::Radiance, v.to_vec()).unwrap();
        cube(s[0]).with_stokes(vec![(1, cube(s[1])), (2, cube(s[2])), (3, cube(s[3]))])
    }

    #[test]
    fn per_band_and_luminance_weighted_maps() {
        // Pixel 0: band 500 nm linear at +45° (1, 0, 1, 0), band 600 nm horizontal (1, 1, 0, 0).
        // Pixel 1: unpolarised in both bands, S0 = 2.
        let img = image([[1.0, 1.0, 2.0, 2.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0; 4]]);
        let aop = polarisation_map(&img, PolarisationQuantity::Angle, Spectral::Band(0)).unwrap();
        assert_eq!(aop.values[0], 45.0);
        let aop = polarisation_map(&img, PolarisationQuantity::Angle, Spectral::Band(1)).unwrap();
        assert_eq!(aop.values[0], 0.0);
        let dop = polarisation_map(&img, PolarisationQuantity::Degree, Spectral::Band(1)).unwrap();
        assert_eq!(dop.values, [1.0, 0.0]);
        // Over luminance: with ȳ weights a = ∫450–550 ȳ, b = ∫550–650 ȳ the sum is
        // (a + b, b, a, 0): DoP = √(a² + b²)/(a + b), AoP = ½·atan2(a, b).
        let w = bin_weights(img.bins(), Observer::Cie1931.cmf(), None, 1.0);
        let (a, b) = (w[0][1], w[1][1]);
        let dop = polarisation_map(&img, PolarisationQuantity::Degree, Spectral::Luminance).unwrap();
        assert!((f64::from(dop.values[0]) - a.hypot(b) / (a + b)).abs() < 1e-6);
        let aop = polarisation_map(&img, PolarisationQuantity::Angle, Spectral::Luminance).unwrap();
        assert!((f64::from(aop.values[0]) - 0.5 * a.atan2(b).to_degrees()).abs() < 1e-4);
        assert!(b > a, "ȳ peaks at 555 nm: the 550–650 nm bin weighs more, so AoP leans to 0°");
    }

    #[test]
    fn missing_or_mismatched_components_are_named() {
        let bins = Bins::from_edges(&[450.0, 550.0]).unwrap();
        let cube = |w: usize| SpectralImage::new(w, 1, bins.clone(), Quantity::Radiance, vec![1.0; w]).unwrap();
        assert_eq!(
            polarisation_map(&cube(1), PolarisationQuantity::Degree, Spectral::Band(0)),
            Err(PolarisationError::NotPolarised)
        );
        let linear = cube(1).with_stokes(vec![(1, cube(1)), (2, cube(1))]);
        assert!(polarisation_map(&linear, PolarisationQuantity::Angle, Spectral::Band(0)).is_ok());
        let e = polarisation_map(&linear, PolarisationQuantity::Degree, Spectral::Band(0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "degree of polarisation (DoP) needs Stokes component S3, which the file does not have"
        );
        let wrong = cube(1).with_stokes(vec![(1, cube(2)), (2, cube(1))]);
        let e = polarisation_map(&wrong, PolarisationQuantity::Angle, Spectral::Band(0)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "Stokes component S1 (2×1, 1 bands 500–500 nm) does not match S0 (1×1, 1 bands 500–500 nm)"
        );
        assert_eq!(
            polarisation_map(&linear, PolarisationQuantity::Angle, Spectral::Band(3)),
            Err(PolarisationError::NoBand { band: 3, bands: 1 })
        );
    }
}

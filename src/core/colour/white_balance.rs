//! White balance: which colour of an image is to look white. For an emissive image (radiance,
//! or a colour image) nothing is white by itself, so the user says what is: a named light, a
//! chromaticity, or a pixel or region of the image ("this is white", the viewer's eyedropper).
//! Reflective images have a white already, their illuminant's, and need none.
//!
//! The text form, on the command line and in Python: an illuminant name (`d50`, `f11`,
//! `planck:3200`, …, see [`Illuminant`]), `x,y` (a chromaticity: numbers with a decimal point),
//! `COL,ROW` (a pixel: whole numbers) or `COL,ROW,COL,ROW` (the region between two corners,
//! included).

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::{Illuminant, IlluminantError, UnknownIlluminant};
use crate::core::spectral::image::XyzImage;
use crate::core::spectral::region::{Region, RegionError};

/// The white an image's XYZ is adapted from, with the observer its XYZ was integrated for (the
/// observer picks the von Kries cone space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceWhite {
    /// Its chromaticity.
    pub xy: [f64; 2],
    /// The observer of the image's XYZ.
    pub observer: Observer,
}

/// A source white that is no chromaticity.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("the white ({x}, {y}) is not a chromaticity: x and y must be finite, y > 0 and x + y < 1")]
pub struct BadWhite {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

impl SourceWhite {
    /// Checks that `xy` is a chromaticity with y > 0 (so XYZ = (x/y, 1, (1−x−y)/y) exists).
    pub fn new(xy: [f64; 2], observer: Observer) -> Result<Self, BadWhite> {
        let [x, y] = xy;
        if x.is_finite() && y.is_finite() && x >= 0.0 && y > 0.0 && x + y < 1.0 {
            Ok(Self { xy, observer })
        } else {
            Err(BadWhite { x, y })
        }
    }

    /// The white of XYZ `xyz` (a picked pixel, an illuminant's white).
    pub fn of_xyz(xyz: [f64; 3], observer: Observer) -> Result<Self, BadWhite> {
        let sum = xyz[0] + xyz[1] + xyz[2];
        Self::new([xyz[0] / sum, xyz[1] / sum], observer)
    }
}

/// Where a white balance takes its white from, as written.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum WhiteBalance {
    /// The white of a light (its XYZ for the image's observer).
    Illuminant(Illuminant),
    /// A chromaticity.
    Xy([f64; 2]),
    /// The mean XYZ of the pixels between two corners, included (one pixel: both the same).
    Pixels {
        /// Top-left corner (column, row).
        from: (usize, usize),
        /// Bottom-right corner (column, row).
        to: (usize, usize),
    },
}

/// Why a white balance has no white.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WhiteBalanceError {
    /// The illuminant's spectrum could not be had, or it has no luminance.
    #[error("white balance: {0}")]
    Illuminant(#[from] IlluminantError),
    /// The pixels are not in the image.
    #[error("white balance: {0}")]
    Region(#[from] RegionError),
    /// The pixels have no finite value.
    #[error("white balance: the pixels ({}, {})–({}, {}) have no finite XYZ", .from.0, .from.1, .to.0, .to.1)]
    NoFinitePixel {
        /// Top-left corner.
        from: (usize, usize),
        /// Bottom-right corner.
        to: (usize, usize),
    },
    /// The white is no chromaticity (black, or negative values).
    #[error("white balance {given}: {reason}")]
    NotAWhite {
        /// The white balance as written.
        given: String,
        /// What is wrong with it.
        reason: BadWhite,
    },
}

/// A white balance for one observer: an illuminant's white is a chromaticity once the observer
/// is known. Small and `Copy`, so the display settings can carry it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WhiteFrom {
    /// A chromaticity.
    Xy([f64; 2]),
    /// The mean XYZ of the pixels between two corners, included.
    Pixels {
        /// Top-left corner (column, row).
        from: (usize, usize),
        /// Bottom-right corner (column, row).
        to: (usize, usize),
    },
}

impl WhiteBalance {
    /// This balance for `observer`: an illuminant becomes its white's chromaticity.
    pub fn for_observer(&self, observer: Observer) -> Result<WhiteFrom, WhiteBalanceError> {
        Ok(match self {
            WhiteBalance::Illuminant(light) => {
                let white = SourceWhite::of_xyz(light.white(observer)?, observer)
                    .map_err(|reason| WhiteBalanceError::NotAWhite { given: self.to_string(), reason })?;
                WhiteFrom::Xy(white.xy)
            }
            WhiteBalance::Xy(xy) => WhiteFrom::Xy(*xy),
            WhiteBalance::Pixels { from, to } => WhiteFrom::Pixels { from: *from, to: *to },
        })
    }

    /// The white of this balance in `xyz` (integrated for `observer`).
    pub fn source_white(&self, xyz: &XyzImage, observer: Observer) -> Result<SourceWhite, WhiteBalanceError> {
        self.for_observer(observer)?.source_white(xyz, observer)
    }
}

impl WhiteFrom {
    /// The white in `xyz` (integrated for `observer`).
    pub fn source_white(&self, xyz: &XyzImage, observer: Observer) -> Result<SourceWhite, WhiteBalanceError> {
        let not_a_white = |reason| WhiteBalanceError::NotAWhite { given: self.to_string(), reason };
        match self {
            WhiteFrom::Xy(xy) => SourceWhite::new(*xy, observer).map_err(not_a_white),
            WhiteFrom::Pixels { from, to } => {
                let region = Region::new(*from, *to, (xyz.width(), xyz.height()))?;
                let mean = mean_xyz(xyz, &region).ok_or(WhiteBalanceError::NoFinitePixel { from: *from, to: *to })?;
                SourceWhite::of_xyz(mean, observer).map_err(not_a_white)
            }
        }
    }
}

impl fmt::Display for WhiteFrom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            WhiteFrom::Xy(xy) => write!(f, "{}", WhiteBalance::Xy(xy)),
            WhiteFrom::Pixels { from, to } => write!(f, "{}", WhiteBalance::Pixels { from, to }),
        }
    }
}

/// The mean XYZ of the region's finite pixels; `None` when it has none.
fn mean_xyz(xyz: &XyzImage, region: &Region) -> Option<[f64; 3]> {
    let ((x0, y0), (x1, y1)) = (region.start(), region.end());
    let mut sum = [0.0; 3];
    let mut n = 0usize;
    for row in y0..=y1 {
        for col in x0..=x1 {
            let p = xyz.pixel(col, row)?.map(f64::from);
            if p.iter().all(|v| v.is_finite()) {
                (0..3).for_each(|c| sum[c] += p[c]);
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum.map(|s| s / n as f64))
}

/// A text that is no white balance.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum WhiteBalanceParseError {
    /// Numbers, but not two chromaticities, a pixel or a region.
    #[error(
        "white balance `{0}`: expected x,y (a chromaticity, e.g. 0.3457,0.3585), COL,ROW (a pixel), \
         COL,ROW,COL,ROW (a region) or an illuminant name"
    )]
    Numbers(String),
    /// Not numbers, and no illuminant.
    #[error("white balance: {0}")]
    Illuminant(#[from] UnknownIlluminant),
}

impl FromStr for WhiteBalance {
    type Err = WhiteBalanceParseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() == 1 || parts[0].parse::<f64>().is_err() {
            return Ok(WhiteBalance::Illuminant(s.parse()?));
        }
        let numbers = || WhiteBalanceParseError::Numbers(s.to_string());
        let whole: Option<Vec<usize>> = parts.iter().map(|p| p.parse::<usize>().ok()).collect();
        match (parts.len(), whole) {
            (2, Some(p)) => Ok(WhiteBalance::Pixels { from: (p[0], p[1]), to: (p[0], p[1]) }),
            (4, Some(p)) => Ok(WhiteBalance::Pixels { from: (p[0], p[1]), to: (p[2], p[3]) }),
            (2, None) => {
                let xy: Vec<f64> =
                    parts.iter().map(|p| p.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| numbers())?;
                Ok(WhiteBalance::Xy([xy[0], xy[1]]))
            }
            _ => Err(numbers()),
        }
    }
}

impl fmt::Display for WhiteBalance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WhiteBalance::Illuminant(light) => write!(f, "{light}"),
            WhiteBalance::Xy([x, y]) => write!(f, "{x:?},{y:?}"),
            WhiteBalance::Pixels { from, to } if from == to => write!(f, "{},{}", from.0, from.1),
            WhiteBalance::Pixels { from, to } => write!(f, "{},{},{},{}", from.0, from.1, to.0, to.1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_whites_are_refused() {
        for xy in [[0.5, 0.0], [0.7, 0.4], [f64::NAN, 0.3], [-0.1, 0.3]] {
            assert!(SourceWhite::new(xy, Observer::Cie1931).is_err(), "{xy:?}");
        }
        let e = SourceWhite::of_xyz([0.0; 3], Observer::Cie1931).unwrap_err();
        assert!(e.to_string().contains("is not a chromaticity"), "{e}");
    }

    #[test]
    fn texts_parse_and_print_back() {
        for (text, want) in [
            ("d50", WhiteBalance::Illuminant("d50".parse().unwrap())),
            ("0.3457,0.3585", WhiteBalance::Xy([0.3457, 0.3585])),
            ("12,3", WhiteBalance::Pixels { from: (12, 3), to: (12, 3) }),
            ("1,2,3,4", WhiteBalance::Pixels { from: (1, 2), to: (3, 4) }),
        ] {
            let got: WhiteBalance = text.parse().unwrap();
            assert_eq!(got, want, "{text}");
            assert_eq!(got.to_string().parse::<WhiteBalance>().unwrap(), want, "{text}");
        }
        assert!(matches!("0.3,0.3,0.3".parse::<WhiteBalance>(), Err(WhiteBalanceParseError::Numbers(_))));
        assert!(matches!("1,2,3".parse::<WhiteBalance>(), Err(WhiteBalanceParseError::Numbers(_))));
        assert!(matches!("0.3,x".parse::<WhiteBalance>(), Err(WhiteBalanceParseError::Numbers(_))));
        assert!(matches!("nonsense".parse::<WhiteBalance>(), Err(WhiteBalanceParseError::Illuminant(_))));
    }

    #[test]
    fn a_region_s_mean_is_its_white_and_bad_pixels_are_errors() {
        let nan = [f32::NAN; 3];
        let xyz = XyzImage::new(2, 2, vec![[1.0, 1.0, 1.0], [3.0, 1.0, 1.0], nan, nan]).unwrap();
        let o = Observer::Cie1931;
        let region = WhiteBalance::Pixels { from: (0, 0), to: (1, 1) };
        let w = region.source_white(&xyz, o).unwrap();
        assert!((w.xy[0] - 2.0 / 4.0).abs() < 1e-12 && (w.xy[1] - 1.0 / 4.0).abs() < 1e-12, "{w:?}");
        let e = WhiteBalance::Pixels { from: (0, 1), to: (1, 1) }.source_white(&xyz, o).unwrap_err();
        assert!(matches!(e, WhiteBalanceError::NoFinitePixel { .. }), "{e}");
        let e = WhiteBalance::Pixels { from: (5, 0), to: (5, 0) }.source_white(&xyz, o).unwrap_err();
        assert!(e.to_string().contains("outside the 2×2 image"), "{e}");
        let black = XyzImage::new(1, 1, vec![[0.0; 3]]).unwrap();
        let e = WhiteBalance::Pixels { from: (0, 0), to: (0, 0) }.source_white(&black, o).unwrap_err();
        assert!(e.to_string().starts_with("white balance 0,0: the white (NaN, NaN)"), "{e}");
    }

    #[test]
    fn an_illuminant_s_white_is_its_chromaticity() {
        let xyz = XyzImage::new(1, 1, vec![[0.0; 3]]).unwrap();
        let w = WhiteBalance::Illuminant(Illuminant::D65).source_white(&xyz, Observer::Cie1931).unwrap();
        // CIE 015:2018 Table T.3: D65 with the 2° observer, (0.31272, 0.32903).
        assert!((w.xy[0] - 0.31272).abs() < 1e-4 && (w.xy[1] - 0.32903).abs() < 1e-4, "{w:?}");
        assert!(WhiteBalance::Xy([0.9, 0.3]).source_white(&xyz, Observer::Cie1931).is_err());
    }
}

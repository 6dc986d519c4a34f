//! Seeing as a colour-deficient observer: protan, deutan or tritan at a severity 0–1.
//!
//! For spectra ([`Vision::for_spectra`]) the image is integrated against the CIE 2006 cone
//! fundamentals: a severity below 1 moves the L or M cone toward the other by up to
//! [`MAX_SHIFT_NM`] (Machado, Oliveira & Fernandes 2009); severity 1 is dichromacy, the missing
//! cone rebuilt from the other two ([`Dichromat`]). Colour images have no spectra, so
//! [`Vision::for_colour`] is the matrix path: XYZ to LMS for dichromacy, Machado's linear-sRGB
//! matrices for anomalous trichromacy. Either way the result is the XYZ a normal observer needs
//! to see what the deficient one sees.

use std::fmt;
use std::str::FromStr;

use rayon::prelude::*;
use thiserror::Error;

use super::colorspace::{invert, mat_mul, mul, Mat3, Primaries};
use super::dichromacy::{Deficiency, DichromacyModel, Dichromat};
use super::machado::machado_rgb_matrix;
use crate::core::spectral::cmf::Cmf;
use crate::core::spectral::cone::{cone_observer, lms_of, Cone, ConeShift, XYZ_FROM_LMS};
use crate::core::spectral::image::XyzImage;
use crate::core::spectral::spectrum::PiecewiseLinear;

/// The largest move of an anomalous L or M cone toward the other, nm: Machado et al. (2009,
/// §3.1) model protanomaly and deuteranomaly as shifts of up to 20 nm.
pub const MAX_SHIFT_NM: f64 = 20.0;

/// Why a vision was refused.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum VisionError {
    /// The severity is not a number from 0 to 1.
    #[error("severity `{0}` is not a number from 0 (normal) to 1 (dichromat)")]
    Severity(String),
    /// The name before the colon is no deficiency.
    #[error(
        "unknown vision `{0}`; expected protan, deutan or tritan, optionally with :SEVERITY (0–1), e.g. deutan:0.6"
    )]
    Deficiency(String),
}

/// How strong a deficiency is: 0 is normal vision, 1 a dichromat. Only [`Severity::new`]
/// makes one, so it is finite and within 0–1 (and so `Eq` and `Hash` by its bits).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "gui", serde(try_from = "f64", into = "f64"))]
pub struct Severity(f64);

impl Severity {
    /// A dichromat.
    pub const FULL: Severity = Severity(1.0);

    /// `value` if it is within 0–1 (−0 becomes 0).
    pub fn new(value: f64) -> Result<Self, VisionError> {
        if (0.0..=1.0).contains(&value) {
            Ok(Severity(value + 0.0))
        } else {
            Err(VisionError::Severity(value.to_string()))
        }
    }

    /// The severity, 0–1.
    pub fn value(self) -> f64 {
        self.0
    }
}

impl Eq for Severity {}

impl std::hash::Hash for Severity {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state);
    }
}

impl TryFrom<f64> for Severity {
    type Error = VisionError;
    fn try_from(value: f64) -> Result<Self, Self::Error> {
        Severity::new(value)
    }
}

impl From<Severity> for f64 {
    fn from(s: Severity) -> f64 {
        s.0
    }
}

/// A colour-vision deficiency to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub struct Vision {
    /// Which cone.
    pub deficiency: Deficiency,
    /// 0 (normal) to 1 (dichromat).
    pub severity: Severity,
    /// The dichromat's surface (severity 1, and the tritan blend below it).
    pub model: DichromacyModel,
}

/// A vision made ready for a spectral image: what to integrate against, then what to do per pixel.
#[derive(Debug, Clone)]
pub struct SpectralVision {
    /// The XYZ functions of the cone observer (one cone shifted for an anomalous L or M).
    pub observer: Cmf,
    /// What follows integration.
    pub step: VisionStep,
}

/// The per-pixel part of a vision, XYZ to XYZ.
#[derive(Debug, Clone)]
pub enum VisionStep {
    /// Nothing (normal vision, or an anomalous observer already in the integration).
    None,
    /// Through LMS: `lms' = (1 − amount)·lms + amount·dichromat(lms)`.
    Lms {
        /// The dichromat's projection.
        dichromat: Dichromat,
        /// 1 for dichromacy; the severity for the tritan blend.
        amount: f64,
        /// LMS from XYZ, the inverse of [`XYZ_FROM_LMS`].
        lms_from_xyz: Mat3,
    },
    /// One XYZ → XYZ matrix (Machado's matrix conjugated by the sRGB primaries).
    Matrix(Mat3),
}

impl Vision {
    /// A dichromat of `deficiency` by Brettel et al. (1997).
    pub fn dichromat(deficiency: Deficiency) -> Self {
        Vision { deficiency, severity: Severity::FULL, model: DichromacyModel::default() }
    }

    /// Prepared for spectra whose neutral is `white` (the illuminant of a reflective image;
    /// equal-energy E, as Brettel et al. used, when `None`).
    pub fn for_spectra(&self, white: Option<&PiecewiseLinear>) -> SpectralVision {
        let s = self.severity.value();
        let step = if s > 0.0 && (s == 1.0 || self.deficiency == Deficiency::Tritan) {
            self.lms_step(lms_of(white), s)
        } else {
            VisionStep::None
        };
        SpectralVision { observer: cone_observer(self.cone_shift(), white), step }
    }

    /// The anomalous cone of this vision, if its integration needs one: an L or M cone below
    /// severity 1 moves toward the other by `MAX_SHIFT_NM · severity` (L down, M up). A
    /// dichromat and every tritan integrate with the normal cones: only the per-pixel step
    /// differs, so the pipeline keeps their integration when only that changes.
    pub fn cone_shift(&self) -> Option<ConeShift> {
        let s = self.severity.value();
        match self.deficiency.cone() {
            _ if s == 0.0 || s == 1.0 => None,
            Cone::L => Some(ConeShift { cone: Cone::L, nm: -MAX_SHIFT_NM * s }),
            Cone::M => Some(ConeShift { cone: Cone::M, nm: MAX_SHIFT_NM * s }),
            Cone::S => None,
        }
    }

    /// The matrix path for a colour image (XYZ, no spectra): dichromacy through LMS around
    /// equal-energy white; anomalous trichromacy by Machado's linear-sRGB matrix.
    pub fn for_colour(&self) -> VisionStep {
        let s = self.severity.value();
        if s == 1.0 {
            return self.lms_step(lms_of(None), 1.0);
        }
        let srgb = Primaries::Srgb.space();
        let m = machado_rgb_matrix(self.deficiency, s);
        VisionStep::Matrix(mat_mul(srgb.xyz_from_rgb(), &mat_mul(&m, srgb.rgb_from_xyz())))
    }

    fn lms_step(&self, white_lms: [f64; 3], amount: f64) -> VisionStep {
        VisionStep::Lms {
            dichromat: Dichromat::new(self.deficiency, self.model, white_lms),
            amount,
            lms_from_xyz: invert(&XYZ_FROM_LMS).expect("the CIE 170-2 matrix is invertible (det ≈ 1.9)"),
        }
    }

    /// What this vision does, for stage names and metadata, e.g. "deutan, severity 0.6 (M cone
    /// 12 nm toward L)".
    pub fn describe(&self, spectral: bool) -> String {
        let s = self.severity.value();
        let how = if s == 1.0 {
            format!("dichromat, {}", self.model.label())
        } else if !spectral {
            "Machado et al. 2009 linear-sRGB matrix".to_string()
        } else if self.deficiency == Deficiency::Tritan {
            format!("{s} of the way to the dichromat, {}", self.model.label())
        } else {
            let toward = if self.deficiency == Deficiency::Protan { "L cone toward M" } else { "M cone toward L" };
            format!("{toward} by {} nm, Machado et al. 2009", MAX_SHIFT_NM * s)
        };
        let path = if spectral { "from the spectra" } else { "matrix path" };
        format!("{self} ({how}; {path})")
    }
}

impl VisionStep {
    /// The step on one XYZ triple.
    pub fn apply(&self, xyz: [f64; 3]) -> [f64; 3] {
        match self {
            VisionStep::None => xyz,
            VisionStep::Matrix(m) => mul(m, xyz),
            VisionStep::Lms { dichromat, amount, lms_from_xyz } => {
                let lms = mul(lms_from_xyz, xyz);
                let seen = dichromat.project(lms);
                let mixed = std::array::from_fn(|i| lms[i] + amount * (seen[i] - lms[i]));
                mul(&XYZ_FROM_LMS, mixed)
            }
        }
    }

    /// The step on every pixel, into a new image (a non-finite pixel stays NaN).
    pub fn apply_image(&self, image: &XyzImage) -> XyzImage {
        let (width, height) = (image.width(), image.height());
        let data = image.data().par_iter().map(|p| self.apply(p.map(f64::from)).map(|v| v as f32)).collect();
        XyzImage::new(width, height, data).expect("same size as the input")
    }
}

impl fmt::Display for Vision {
    /// `deutan` for a dichromat, `deutan:0.6` otherwise (what [`Vision::from_str`] reads).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.severity == Severity::FULL {
            write!(f, "{}", self.deficiency)
        } else {
            write!(f, "{}:{}", self.deficiency, self.severity.value())
        }
    }
}

impl FromStr for Vision {
    type Err = VisionError;
    /// `protan`, `deutan` or `tritan`, optionally `:SEVERITY` (0–1; default 1, a dichromat).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, severity) = s.split_once(':').map_or((s, None), |(n, v)| (n, Some(v)));
        let deficiency = name.parse::<Deficiency>().map_err(|_| VisionError::Deficiency(s.to_string()))?;
        let severity = match severity {
            None => Severity::FULL,
            Some(v) => Severity::new(v.trim().parse().map_err(|_| VisionError::Severity(v.to_string()))?)?,
        };
        Ok(Vision { deficiency, severity, model: DichromacyModel::default() })
    }
}

#[cfg(test)]
mod tests;

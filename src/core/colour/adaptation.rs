//! Chromatic adaptation: the colour a surface or light would have if the eye had adapted to the
//! display's white instead of the scene's.
//!
//! Every transform here is of von Kries' form (von Kries 1905; CIE 160:2004 §2): go to a cone-like
//! space by a matrix M, scale each channel by the ratio of the destination white to the source
//! white there, come back:
//!
//! ```text
//! XYZ_dst = M⁻¹ · diag(M·W_dst / M·W_src) · M · XYZ_src
//! ```
//!
//! with full adaptation (D = 1). The transforms differ only in M:
//! - **von Kries** in the observer's own cone space: for the CIE 2015 observer the CIE 2006 LMS
//!   cone fundamentals it is built from (the inverse of CIE 170-2:2015's LMS → XYZ matrix); for the
//!   CIE 1931 and 1964 observers, which predate cone fundamentals, the Hunt–Pointer–Estévez LMS
//!   (Hunt & Pointer 1985, normalised to D65 as colour-science's `"Von Kries"` transform is);
//! - **Bradford** (Lam 1985; the linear form ICC.1 recommends): the sharpened "cone" space
//!   ICC profiles use for their D50 connection space, so a spectone PNG matches what colour
//!   managed software does for the same change of white;
//! - **CAT16** (Li et al. 2017, "Comprehensive color solutions: CAM16, CAT16, and CAM16-UCS",
//!   Color Res. Appl. 42(6); CIE 248:2022): the newer CIE transform of CIECAM16.
//!
//! The default is Bradford: it is the one colour management uses, so a PNG matches what colour
//! managed software shows for the same change of white; CAT16 is its modern alternative.

use rayon::prelude::*;

use crate::core::choice::named_choice;
use crate::core::colour::colorspace::{invert, mat_mul, mul, xyz_from_xy, Mat3, RgbSpace};
use crate::core::colour::white_balance::{SourceWhite, WhiteFrom};
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::image::XyzImage;

/// The Bradford matrix (Lam 1985; ICC.1 Annex E), rows L, M, S from X, Y, Z.
pub const BRADFORD: Mat3 = [[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]];

/// The CAT16 matrix (Li et al. 2017), rows R, G, B from X, Y, Z.
pub const CAT16: Mat3 =
    [[0.401288, 0.650173, -0.051461], [-0.250268, 1.204414, 0.045854], [-0.002079, 0.048952, 0.953127]];

/// Hunt–Pointer–Estévez LMS from CIE 1931 XYZ, normalised to D65 (Hunt & Pointer 1985; the
/// `"Von Kries"` transform of colour-science 0.4.7).
pub const HUNT_POINTER_ESTEVEZ: Mat3 = [[0.40024, 0.7076, -0.08081], [-0.2263, 1.16532, 0.0457], [0.0, 0.0, 0.91822]];

/// CIE 2015 2° XYZ from the CIE 2006 2° LMS cone fundamentals (CIE 170-2:2015, as CVRL lists it:
/// x̄ = 1.94735469 l̄ − 1.41445123 m̄ + 0.36476327 s̄, ȳ = 0.68990272 l̄ + 0.34832189 m̄,
/// z̄ = 1.93485343 s̄).
pub const XYZ2015_FROM_LMS2006: Mat3 =
    [[1.94735469, -1.41445123, 0.36476327], [0.68990272, 0.34832189, 0.0], [0.0, 0.0, 1.93485343]];

/// A chromatic adaptation transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Cat {
    /// No adaptation: XYZ is shown through the primaries as it is.
    None,
    /// Von Kries scaling in the observer's cone space.
    VonKries,
    /// The Bradford transform, linear (the default: see the module documentation).
    #[default]
    Bradford,
    /// CAT16 (CIECAM16's transform).
    Cat16,
}

impl Cat {
    /// Every transform, in menu order.
    pub const ALL: [Cat; 4] = [Cat::None, Cat::VonKries, Cat::Bradford, Cat::Cat16];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Cat::None => "none",
            Cat::VonKries => "von-kries",
            Cat::Bradford => "bradford",
            Cat::Cat16 => "cat16",
        }
    }

    /// The cone-like space M of this transform for `observer` (`None` for no adaptation).
    pub fn cone_from_xyz(self, observer: Observer) -> Option<Mat3> {
        match self {
            Cat::None => None,
            Cat::VonKries => Some(match observer {
                Observer::Cie2015 => {
                    invert(&XYZ2015_FROM_LMS2006).expect("the CIE 170-2 matrix is invertible (det ≈ 2.5)")
                }
                Observer::Cie1931 | Observer::Cie1964 => HUNT_POINTER_ESTEVEZ,
            }),
            Cat::Bradford => Some(BRADFORD),
            Cat::Cat16 => Some(CAT16),
        }
    }

    /// The matrix that takes XYZ seen under the white `from` to XYZ seen under the white `to`
    /// (both XYZ, any scale: only their ratios in cone space count, so Y of `to` is kept for a
    /// colour whose Y equals `from`'s). `None` for [`Cat::None`], or where a white has a cone
    /// response of 0 (black, or a white outside the spectral locus).
    ///
    /// Bradford from D65 to D50 (colour-science 0.4.7's `matrix_chromatic_adaptation_VonKries`
    /// with `transform="Bradford"` gives 1.0478112 in the corner):
    /// ```
    /// # use spectone::core::colour::adaptation::Cat;
    /// # use spectone::core::spectral::cmf::Observer;
    /// let m = Cat::Bradford.matrix(Observer::Cie1931, [0.95047, 1.0, 1.08883], [0.96422, 1.0, 0.82521]).unwrap();
    /// assert!((m[0][0] - 1.0478112).abs() < 1e-7);
    /// ```
    pub fn matrix(self, observer: Observer, from: [f64; 3], to: [f64; 3]) -> Option<Mat3> {
        let cone = self.cone_from_xyz(observer)?;
        let xyz_from_cone = invert(&cone)?;
        let (f, t) = (mul(&cone, from), mul(&cone, to));
        if f.iter().chain(&t).any(|v| !v.is_finite() || v.abs() < 1e-12) {
            return None;
        }
        Some(von_kries_scaling(&cone, &xyz_from_cone, f, t))
    }
}

/// M⁻¹·diag(t / f)·M: von Kries scaling of the cone responses `f` (of the source white) to `t`
/// (of the target white) in the cone space `cone` = M. Unguarded: [`Cat::matrix`] refuses a zero
/// response first; `oklab::bradford_adaptation` takes a display white, which has none.
pub fn von_kries_scaling(cone: &Mat3, xyz_from_cone: &Mat3, f: [f64; 3], t: [f64; 3]) -> Mat3 {
    let gain = [t[0] / f[0], t[1] / f[1], t[2] / f[2]];
    let scaled = [0, 1, 2].map(|r| cone[r].map(|v| v * gain[r]));
    mat_mul(xyz_from_cone, &scaled)
}

named_choice!(Cat, "chromatic adaptation");

/// The display stage that adapts: a transform and the white it adapts from (none for an emissive
/// image without a white balance). It is one 3×3 matrix on XYZ ([`Self::matrix_to`],
/// [`adapt_image`]), so a change of it reruns only the display stages, never the integration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Adaptation {
    /// The transform.
    pub cat: Cat,
    /// The white balance asked for; `None`: the illuminant's white for a reflective or bispectral
    /// image, nothing for an emissive one.
    pub white_balance: Option<WhiteFrom>,
    /// The white that is to look white, resolved from the two above and the image: the pipeline
    /// fills it in for each frame.
    pub source_white: Option<SourceWhite>,
}

impl Adaptation {
    /// No adaptation.
    pub const NONE: Adaptation = Adaptation { cat: Cat::None, white_balance: None, source_white: None };

    /// The XYZ → XYZ matrix from the source white to `space`'s white, where there is one.
    pub fn matrix_to(&self, space: &RgbSpace) -> Option<Mat3> {
        let white = self.source_white.filter(|_| self.cat != Cat::None)?;
        self.cat.matrix(white.observer, xyz_from_xy(white.xy), xyz_from_xy(space.white_xy()))
    }
}

/// `xyz_dst_from_xyz_src · XYZ` for every pixel, in f64 and rounded to f32 as XYZ is stored; a
/// non-finite pixel stays non-finite.
pub fn adapt_image(xyz: &XyzImage, xyz_dst_from_xyz_src: &Mat3) -> XyzImage {
    let data = xyz.data().par_iter().map(|p| mul(xyz_dst_from_xyz_src, p.map(f64::from)).map(|v| v as f32)).collect();
    XyzImage::new(xyz.width(), xyz.height(), data).expect("the same size as the image it came from")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;

    const D65: [f64; 3] = [0.95047, 1.0, 1.08883];
    const A: [f64; 3] = [1.09850, 1.0, 0.35585];

    #[test]
    fn names_round_trip() {
        for c in Cat::ALL {
            assert_eq!(c.id().parse::<Cat>(), Ok(c));
        }
        assert!("cat02".parse::<Cat>().unwrap_err().to_string().contains("von-kries, bradford, cat16"));
        assert_eq!(Cat::default(), Cat::Bradford);
    }

    #[test]
    fn the_source_white_goes_to_the_destination_white() {
        for cat in [Cat::VonKries, Cat::Bradford, Cat::Cat16] {
            for observer in Observer::ALL {
                let m = cat.matrix(observer, A, D65).unwrap();
                let w = mul(&m, A);
                for c in 0..3 {
                    assert!((w[c] - D65[c]).abs() < 1e-12, "{cat} {observer:?}: {w:?}");
                }
                // Back again is the inverse.
                let back = mat_mul(&cat.matrix(observer, D65, A).unwrap(), &m);
                for (r, row) in back.iter().enumerate() {
                    for (c, v) in row.iter().enumerate() {
                        assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12, "{cat}: {back:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_same_white_is_the_identity_and_none_is_none() {
        let m = Cat::Cat16.matrix(Observer::Cie1931, D65, D65).unwrap();
        assert!(m.iter().enumerate().all(|(r, row)| row.iter().enumerate().all(|(c, v)| (v - f64::from(u8::from(
            r == c
        )))
        .abs()
            < 1e-15)));
        assert_eq!(Cat::None.matrix(Observer::Cie1931, A, D65), None);
        assert_eq!(Cat::Bradford.matrix(Observer::Cie1931, [0.0; 3], D65), None);
    }

    #[test]
    fn the_2015_cone_space_is_the_inverse_of_cie_170_2() {
        // CIE 170-2:2015: z̄ is s̄ alone, so S is Z / 1.93485343 and nothing else.
        let lms = Cat::VonKries.cone_from_xyz(Observer::Cie2015).unwrap();
        assert!(lms[2][0].abs() < 1e-15 && lms[2][1].abs() < 1e-15);
        assert!((lms[2][2] - 1.0 / 1.93485343).abs() < 1e-12);
        let back = mat_mul(&XYZ2015_FROM_LMS2006, &lms);
        for (r, row) in back.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12, "{back:?}");
            }
        }
        assert_eq!(Cat::VonKries.cone_from_xyz(Observer::Cie1964), Some(HUNT_POINTER_ESTEVEZ));
    }

    #[test]
    fn the_source_white_lands_at_rgb_one() {
        let white = SourceWhite::of_xyz(A, Observer::Cie1931).unwrap();
        let space = Primaries::Srgb.space();
        let adaptation = Adaptation { cat: Cat::Bradford, source_white: Some(white), ..Adaptation::NONE };
        let m = adaptation.matrix_to(&space).unwrap();
        let image = XyzImage::new(2, 1, vec![A.map(|v| v as f32), [f32::NAN; 3]]).unwrap();
        let adapted = adapt_image(&image, &m);
        let rgb = mul(space.rgb_from_xyz(), adapted.data()[0].map(f64::from));
        for c in rgb {
            assert!((c - 1.0).abs() < 1e-6, "{rgb:?}");
        }
        assert!(adapted.data()[1].iter().all(|v| v.is_nan()));
        assert_eq!(Adaptation::NONE.matrix_to(&space), None);
        assert_eq!(Adaptation { cat: Cat::Cat16, ..Adaptation::NONE }.matrix_to(&space), None);
    }
}

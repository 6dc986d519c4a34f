//! OKLab and OKLCh, and the Bradford chromatic adaptation that feeds them.
//!
//! OKLab (Björn Ottosson, "A perceptual color space for image processing", 2020,
//! <https://bottosson.github.io/posts/oklab/>) is defined on XYZ relative to a D65 white, here
//! with the matrices CSS Color Module Level 4 §9.2 and colorjs.io use: Ottosson's, recalculated
//! for the CSS D65 white (0.3127, 0.3290) and 64-bit precision (csswg-drafts issue 6642), with
//! which D65 white is exactly OKLab (1, 0, 0); the 2020 post's M₁ gives (0.9999988, −2e-5,
//! −1.2e-4), at most 0.0003 ΔEOK from these. The
//! seed primaries have white E, so their XYZ is first adapted E → D65 with the linear Bradford
//! transform (Lam 1985; von Kries scaling in the Bradford cone space, as in CIE 160:2004 and
//! colour-science's `chromatic_adaptation_VonKries(..., transform="Bradford")`). sRGB's white is
//! already D65, so its adaptation is the identity.
//!
//! For speed, [`OklabSpace`] folds RGB → XYZ → (adapted) XYZ → LMS into one matrix per space.

use super::adaptation::{von_kries_scaling, BRADFORD};
use super::colorspace::{invert, mat_mul, mul, xyz_from_xy, Mat3, RgbSpace, D65_WHITE_XY};

/// M₁: XYZ (D65-relative) → LMS, CSS Color 4 §18 sample code (`XYZ_to_OKLab`) and colorjs.io
/// `src/spaces/oklab.js` (`XYZtoLMS_M`), Ottosson's matrix recalculated (csswg-drafts #6642);
/// digit for digit as published, some digits beyond what an f64 keeps.
#[allow(clippy::excessive_precision)]
pub const LMS_FROM_XYZ: Mat3 = [
    [0.8190224379967030, 0.3619062600528904, -0.1288737815209879],
    [0.0329836539323885, 0.9292868615863434, 0.0361446663506424],
    [0.0481771893596242, 0.2642395317527308, 0.6335478284694309],
];

/// M₂: cube-rooted LMS (l′, m′, s′) → OKLab (L, a, b), from the same sources (`LMStoLab_M`);
/// its rows sum to (1, 0, 0), so LMS (1, 1, 1), D65 white, is OKLab (1, 0, 0).
#[allow(clippy::excessive_precision)]
pub const OKLAB_FROM_LMS_PRIME: Mat3 = [
    [0.2104542683093140, 0.7936177747023054, -0.0040720430116193],
    [1.9779985324311684, -2.4285922420485799, 0.4505937096174110],
    [0.0259040424655478, 0.7827717124575296, -0.8086757549230774],
];

/// A colour in OKLab.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oklab {
    /// Lightness, 0 (black) to 1 (the white).
    pub l: f64,
    /// Green (−) to red (+).
    pub a: f64,
    /// Blue (−) to yellow (+).
    pub b: f64,
}

/// A colour in OKLCh, the polar form of OKLab.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oklch {
    /// Lightness, as in OKLab.
    pub l: f64,
    /// Chroma √(a² + b²) ≥ 0.
    pub c: f64,
    /// Hue angle atan2(b, a) in radians.
    pub h: f64,
}

impl Oklab {
    /// Polar form. Example: (0.5, 0.1, −0.1) → L 0.5, C 0.141421…, h −π/4.
    pub fn to_lch(self) -> Oklch {
        Oklch { l: self.l, c: self.a.hypot(self.b), h: self.b.atan2(self.a) }
    }

    /// ΔEOK: the Euclidean distance in OKLab, as CSS Color Module Level 4 §13.1 defines it (no
    /// scale factor; 0.02 is its just-noticeable difference). Example: (0.5, 0, 0) to (0.5, 0.03,
    /// 0.04) is 0.05.
    pub fn delta_eok(self, other: Oklab) -> f64 {
        let (dl, da, db) = (self.l - other.l, self.a - other.a, self.b - other.b);
        (dl * dl + da * da + db * db).sqrt()
    }
}

impl Oklch {
    /// Cartesian form: a = C·cos h, b = C·sin h.
    pub fn to_lab(self) -> Oklab {
        Oklab { l: self.l, a: self.c * self.h.cos(), b: self.c * self.h.sin() }
    }
}

/// The von Kries/Bradford matrix that adapts XYZ seen under `source_white` to `target_white`
/// (both XYZ, any scale): M⁻¹·diag(ργβ_target / ργβ_source)·M with M = the Bradford matrix of
/// [`super::adaptation`] (its one definition).
///
/// Example: E (1, 1, 1) → D65 (0.3127, 0.3290) gives a first row (0.953147, −0.026611,
/// 0.023919), as colour-science's `matrix_chromatic_adaptation_VonKries(..., "Bradford")`.
pub fn bradford_adaptation(source_white: [f64; 3], target_white: [f64; 3]) -> Mat3 {
    let inverse = invert(&BRADFORD).expect("the Bradford matrix is invertible (det ≈ 1.79)");
    von_kries_scaling(&BRADFORD, &inverse, mul(&BRADFORD, source_white), mul(&BRADFORD, target_white))
}

/// OKLab ↔ linear RGB for one RGB space, with the white adapted to D65 (Bradford). The fields
/// are private so that each matrix stays the inverse of its partner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OklabSpace {
    /// Linear RGB → LMS: M₁ · adapt(white → D65) · `xyz_from_rgb`.
    lms_from_rgb: Mat3,
    /// Its inverse.
    rgb_from_lms: Mat3,
    /// The inverse of M₂.
    lms_prime_from_oklab: Mat3,
}

impl OklabSpace {
    /// Builds the matrices for `space`. Its white is `xyz_from_rgb · (1, 1, 1)`; when that is
    /// already D65 (sRGB) the Bradford step is the identity to rounding.
    pub fn new(space: &RgbSpace) -> Self {
        let white = mul(space.xyz_from_rgb(), [1.0; 3]);
        let adapt = bradford_adaptation(white, xyz_from_xy(D65_WHITE_XY));
        let lms_from_rgb = mat_mul(&LMS_FROM_XYZ, &mat_mul(&adapt, space.xyz_from_rgb()));
        Self {
            lms_from_rgb,
            rgb_from_lms: invert(&lms_from_rgb).expect("a product of invertible matrices is invertible"),
            lms_prime_from_oklab: invert(&OKLAB_FROM_LMS_PRIME).expect("M2 is invertible (determinant ≈ 0.69)"),
        }
    }

    /// Linear RGB → LMS (for the slider's f32 kernels, `core::slider`).
    pub fn lms_from_rgb(&self) -> &Mat3 {
        &self.lms_from_rgb
    }

    /// LMS → linear RGB.
    pub fn rgb_from_lms(&self) -> &Mat3 {
        &self.rgb_from_lms
    }

    /// OKLab → cube-rooted LMS (the inverse of M₂).
    pub fn lms_prime_from_oklab(&self) -> &Mat3 {
        &self.lms_prime_from_oklab
    }

    /// Linear RGB → OKLab (the cube root keeps the sign of negative LMS, as Ottosson's code).
    pub fn oklab_from_rgb(&self, rgb: [f64; 3]) -> Oklab {
        let lms = mul(&self.lms_from_rgb, rgb).map(f64::cbrt);
        let [l, a, b] = mul(&OKLAB_FROM_LMS_PRIME, lms);
        Oklab { l, a, b }
    }

    /// OKLab → linear RGB (not clipped).
    pub fn rgb_from_oklab(&self, lab: Oklab) -> [f64; 3] {
        let lms = mul(&self.lms_prime_from_oklab, [lab.l, lab.a, lab.b]).map(|v| v * v * v);
        mul(&self.rgb_from_lms, lms)
    }
}

/// XYZ (D65-relative) → OKLab with M₁ and M₂ (Ottosson 2020; CSS Color 4 §9.2): the cube root of
/// M₁·XYZ, then M₂.
///
/// Example: D65 white, XYZ (0.3127/0.3290, 1, 0.3583/0.3290), is OKLab (1, 0, 0) as in CSS
/// Color 4 and colorjs.io; XYZ (1, 0, 0) is (0.449937, 1.235758, −0.018982) (colorjs.io 0.7.1),
/// Ottosson's table rounding it to (0.450, 1.236, −0.019).
///
/// ```
/// use spectone::core::colour::colorspace::{xyz_from_xy, D65_WHITE_XY};
/// use spectone::core::colour::oklab::oklab_from_xyz_d65;
/// let white = oklab_from_xyz_d65(xyz_from_xy(D65_WHITE_XY));
/// assert!((white.l - 1.0).abs() < 1e-15 && white.a.abs() < 1e-15 && white.b.abs() < 1e-15);
/// let red = oklab_from_xyz_d65([1.0, 0.0, 0.0]);
/// assert!((red.l - 0.449937).abs() < 1e-6 && (red.a - 1.235758).abs() < 1e-6 && (red.b + 0.018982).abs() < 1e-6);
/// ```
pub fn oklab_from_xyz_d65(xyz: [f64; 3]) -> Oklab {
    let lms = mul(&LMS_FROM_XYZ, xyz).map(f64::cbrt);
    let [l, a, b] = mul(&OKLAB_FROM_LMS_PRIME, lms);
    Oklab { l, a, b }
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // colorjs's values, as it prints them
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;

    fn close3(got: [f64; 3], want: [f64; 3], tol: f64) {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= tol, "got {got:?}, want {want:?}");
        }
    }

    fn lab3(l: Oklab) -> [f64; 3] {
        [l.l, l.a, l.b]
    }

    #[test]
    fn d65_white_is_exactly_oklab_white_as_in_css_color_4() {
        // CSS Color 4 §9.2 and colorjs.io 0.7.1 `new Color("xyz-d65", D65).to("oklab")`:
        // (1.0000000000000002, −5.0e-16, 0). Ottosson's 2020 M₁ gave (0.9999988, −2.2e-5, −1.2e-4).
        let white = oklab_from_xyz_d65(xyz_from_xy(D65_WHITE_XY));
        close3(lab3(white), [1.0, 0.0, 0.0], 1e-15);
    }

    #[test]
    fn xyz_to_oklab_matches_colorjs_and_ottossons_table() {
        // colorjs.io 0.7.1, `new Color("xyz-d65", xyz).to("oklab").coords`, full precision, and
        // Ottosson 2020, "Table of example XYZ and OKLab pairs" (3 decimals, his own M₁).
        let table = [
            ([1.0, 0.0, 0.0], [0.44993670717466977, 1.2357583799754628, -0.018981916810331623], [0.450, 1.236, -0.019]),
            ([0.0, 1.0, 0.0], [0.92181568907758316, -0.6712112751817052, 0.26340027916664455], [0.922, -0.671, 0.263]),
            (
                [0.0, 0.0, 1.0],
                [0.15259691129845748, -1.4150876020499517, -0.44881898386393582],
                [0.153, -1.415, -0.449],
            ),
        ];
        for (xyz, colorjs, ottosson) in table {
            close3(lab3(oklab_from_xyz_d65(xyz)), colorjs, 1e-13);
            close3(lab3(oklab_from_xyz_d65(xyz)), ottosson, 5e-4);
        }
        let mixed = [0.75025283399143916, 0.10627970807725695, 0.044026725668057654];
        close3(lab3(oklab_from_xyz_d65([0.5, 0.4, 0.3])), mixed, 1e-13);
    }

    #[test]
    fn bradford_e_to_d65_matches_colour_science() {
        // colour-science 0.4.7: matrix_chromatic_adaptation_VonKries([1,1,1], xy_to_XYZ([0.3127,
        // 0.3290]), transform="Bradford").
        let want = [
            [0.953147369433, -0.026610879525, 0.023919437144],
            [-0.038272660028, 1.028850947426, 0.009421712603],
            [0.002615395, -0.003047356931, 1.089489712691],
        ];
        let got = bradford_adaptation([1.0; 3], xyz_from_xy(D65_WHITE_XY));
        for r in 0..3 {
            close3(got[r], want[r], 1e-11);
        }
    }

    #[test]
    fn seed_rgb_to_oklab_matches_colour_science_and_colorjs() {
        // numpy: XYZ = inv(seed matrix)·rgb, then colour-science 0.4.7's Bradford E→D65
        // (`matrix_chromatic_adaptation_VonKries`), then colorjs.io 0.7.1's xyz-d65 → oklab.
        let s = OklabSpace::new(&Primaries::Seed.space());
        let cases = [
            ([1.0, 1.0, 1.0], [1.0, 0.0, 0.0]),
            ([0.5, 0.2, 0.1], [0.6548584375917, 0.07082307374222, 0.07237784081003]),
            ([1.0, 0.0, 0.0], [0.6650730943173, 0.2331593260675, 0.1303226077398]),
            ([0.0, 0.0, 1.0], [0.4430483018832, -0.04484355238002, -0.3117308050833]),
            ([-0.3, 0.8, 0.2], [0.7408260639071, -0.3419730521342, 0.0713627612931]),
        ];
        for (rgb, lab) in cases {
            close3(lab3(s.oklab_from_rgb(rgb)), lab, 1e-9);
        }
    }

    #[test]
    fn srgb_to_oklab_matches_colorjs() {
        // colorjs.io 0.7.1, `new Color("srgb-linear", rgb).to("oklab").coords`: its sRGB matrix is
        // derived from the same chromaticities as ours (Rec.709 primaries, D65 (0.3127, 0.3290)).
        let s = OklabSpace::new(&Primaries::Srgb.space());
        let cases = [
            ([1.0, 1.0, 1.0], [1.0, 0.0, 0.0]),
            ([1.0, 0.0, 0.0], [0.62795536392143114, 0.2248630684262744, 0.12584627733058501]),
            ([0.0, 1.0, 0.0], [0.86643961752343679, -0.23388758093655815, 0.1794984451609376]),
            ([0.0, 0.0, 1.0], [0.45201371817442365, -0.032456975170797708, -0.3115281656775778]),
            ([0.2, 0.5, 0.9], [0.77212239099750379, -0.042188506534390102, -0.094975953583189998]),
        ];
        for (rgb, lab) in cases {
            close3(lab3(s.oklab_from_rgb(rgb)), lab, 1e-9);
        }
    }

    #[test]
    fn roundtrip_and_polar_form() {
        let s = OklabSpace::new(&Primaries::Seed.space());
        for rgb in [[0.2, 0.7, 0.1], [-0.5, 1.3, 0.0], [0.0; 3], [1e-9, 2e-9, 0.0]] {
            close3(s.rgb_from_oklab(s.oklab_from_rgb(rgb)), rgb, 1e-12);
        }
        let lch = Oklab { l: 0.5, a: 0.1, b: -0.1 }.to_lch();
        assert!((lch.c - 0.02f64.sqrt()).abs() < 1e-15 && (lch.h + std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        close3(lab3(lch.to_lab()), [0.5, 0.1, -0.1], 1e-15);
        let d = Oklab { l: 0.5, a: 0.0, b: 0.0 }.delta_eok(Oklab { l: 0.5, a: 0.03, b: 0.04 });
        assert!((d - 0.05).abs() < 1e-15);
    }
}

//! OKLab and OKLCh, and the Bradford chromatic adaptation that feeds them.
//!
//! OKLab (Björn Ottosson, "A perceptual color space for image processing", 2020,
//! <https://bottosson.github.io/posts/oklab/>) is defined on XYZ relative to a D65 white. The
//! seed primaries have white E, so their XYZ is first adapted E → D65 with the linear Bradford
//! transform (Lam 1985; von Kries scaling in the Bradford cone space, as in CIE 160:2004 and
//! colour-science's `chromatic_adaptation_VonKries(..., transform="Bradford")`). sRGB's white is
//! already D65, so its adaptation is the identity.
//!
//! For speed, [`OklabSpace`] folds RGB → XYZ → (adapted) XYZ → LMS into one matrix per space.

use super::colorspace::{invert, mat_mul, mul, xyz_from_xy, Mat3, RgbSpace, D65_WHITE_XY};

/// Ottosson's M₁: XYZ (D65-relative) → LMS, as published in the 2020 post.
pub const LMS_FROM_XYZ: Mat3 = [
    [0.8189330101, 0.3618667424, -0.1288597137],
    [0.0329845436, 0.9293118715, 0.0361456387],
    [0.0482003018, 0.2643662691, 0.6338517070],
];

/// Ottosson's M₂: cube-rooted LMS (l′, m′, s′) → OKLab (L, a, b), as published.
pub const OKLAB_FROM_LMS_PRIME: Mat3 = [
    [0.2104542553, 0.7936177850, -0.0040720468],
    [1.9779984951, -2.4285922050, 0.4505937099],
    [0.0259040371, 0.7827717662, -0.8086757660],
];

/// The Bradford cone response matrix (Lam 1985; CIE 160:2004 eq. 2), XYZ → ρ, γ, β.
pub const BRADFORD: Mat3 = [[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]];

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
/// (both XYZ, any scale): M⁻¹·diag(ργβ_target / ργβ_source)·M with M = [`BRADFORD`].
///
/// Example: E (1, 1, 1) → D65 (0.3127, 0.3290) gives a first row (0.953147, −0.026611,
/// 0.023919), as colour-science's `matrix_chromatic_adaptation_VonKries(..., "Bradford")`.
pub fn bradford_adaptation(source_white: [f64; 3], target_white: [f64; 3]) -> Mat3 {
    let src = mul(&BRADFORD, source_white);
    let dst = mul(&BRADFORD, target_white);
    let scale = [[dst[0] / src[0], 0.0, 0.0], [0.0, dst[1] / src[1], 0.0], [0.0, 0.0, dst[2] / src[2]]];
    let inverse = invert(&BRADFORD).expect("the Bradford matrix is invertible");
    mat_mul(&inverse, &mat_mul(&scale, &BRADFORD))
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
            lms_prime_from_oklab: invert(&OKLAB_FROM_LMS_PRIME).expect("Ottosson's M2 is invertible"),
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

    /// OKLab → cube-rooted LMS (the inverse of Ottosson's M₂).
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

/// XYZ (D65-relative) → OKLab with Ottosson's M₁ and M₂. Example (Ottosson's table):
/// XYZ (0.950, 1.000, 1.089) → (1.000, 0.000, 0.000).
pub fn oklab_from_xyz_d65(xyz: [f64; 3]) -> Oklab {
    let lms = mul(&LMS_FROM_XYZ, xyz).map(f64::cbrt);
    let [l, a, b] = mul(&OKLAB_FROM_LMS_PRIME, lms);
    Oklab { l, a, b }
}

#[cfg(test)]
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
    fn ottosson_published_table() {
        // Ottosson 2020, "Table of example XYZ and OKLab pairs" (3 decimals as published).
        let table = [
            ([0.950, 1.000, 1.089], [1.000, 0.000, 0.000]),
            ([1.000, 0.000, 0.000], [0.450, 1.236, -0.019]),
            ([0.000, 1.000, 0.000], [0.922, -0.671, 0.263]),
            ([0.000, 0.000, 1.000], [0.153, -1.415, -0.449]),
        ];
        for (xyz, lab) in table {
            close3(lab3(oklab_from_xyz_d65(xyz)), lab, 5e-4);
        }
        // colour-science 0.4.7 `XYZ_to_Oklab([1, 0, 0])`, full precision.
        close3(lab3(oklab_from_xyz_d65([1.0, 0.0, 0.0])), [0.449931581486, 1.235710210108, -0.019027581087], 1e-9);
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
    fn seed_rgb_to_oklab_matches_colour_science() {
        // numpy: XYZ = inv(seed matrix)·rgb, then Bradford E→D65, then colour.XYZ_to_Oklab.
        let s = OklabSpace::new(&Primaries::Seed.space());
        let cases = [
            ([1.0, 1.0, 1.0], [9.999988020106e-01, -2.175555316539e-05, -1.231550565937e-04]),
            ([0.5, 0.2, 0.1], [0.65485729719, 0.070798754468, 0.072309968592]),
            ([1.0, 0.0, 0.0], [0.665071262326, 0.233123266324, 0.130264809343]),
            ([0.0, 0.0, 1.0], [0.443048331134, -0.044818328706, -0.31183768193]),
            ([-0.3, 0.8, 0.2], [0.740826363153, -0.341985636198, 0.071279821571]),
        ];
        for (rgb, lab) in cases {
            close3(lab3(s.oklab_from_rgb(rgb)), lab, 1e-9);
        }
    }

    #[test]
    fn srgb_to_oklab_matches_colour_science() {
        // colour.XYZ_to_Oklab(normalised_primary_matrix(Rec.709 primaries, D65 (0.3127, 0.3290))
        // @ rgb), colour-science 0.4.7: the matrix derived from the chromaticities, as ours.
        let s = OklabSpace::new(&Primaries::Srgb.space());
        let cases = [
            ([1.0, 1.0, 1.0], [0.9999988020105659, -2.1755553165390996e-05, -0.00012315505659374508]),
            ([1.0, 0.0, 0.0], [0.6279536130288479, 0.2248285671974247, 0.12579221904949675]),
            ([0.0, 1.0, 0.0], [0.8664392260535221, -0.23391802061156955, 0.17941914883598714]),
            ([0.0, 0.0, 1.0], [0.45201369026739663, -0.032432372380517216, -0.3116359835541917]),
            ([0.2, 0.5, 0.9], [0.7721217434521731, -0.04219374718452446, -0.09508728066586829]),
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

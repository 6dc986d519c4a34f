//! RGB colour spaces: primaries, white point, and the matrices `rgb_from_xyz` / `xyz_from_rgb`.

use thiserror::Error;

use crate::core::choice::named_choice;
use crate::core::colour::tonemap::chromaticity;

/// A 3×3 matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// `m · v`.
pub fn mul(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

/// `a · b`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|i| a[r][i] * b[i][c]).sum();
        }
    }
    out
}

/// The inverse by the adjugate; `None` when the matrix is singular.
pub fn invert(m: &Mat3) -> Option<Mat3> {
    let cof = |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
        [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
        [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
    ];
    let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
    (det.abs() > 1e-300).then(|| adj.map(|row| row.map(|v| v / det)))
}

/// XYZ (Y = 1) of chromaticity (x, y).
pub fn xyz_from_xy([x, y]: [f64; 2]) -> [f64; 3] {
    [x / y, 1.0, (1.0 - x - y) / y]
}

/// The seed page's XYZ→RGB matrix, read row by row from its column-major listing
/// `{2.5623, -1.0215, 0.0752, -1.1661, 1.9778, -0.2562, -0.3962, 0.0437, 1.1810}`.
/// Each row sums to 1, so equal-energy white XYZ = (1, 1, 1) maps to RGB = (1, 1, 1).
pub const SEED_RGB_FROM_XYZ: Mat3 = [[2.5623, -1.1661, -0.3962], [-1.0215, 1.9778, 0.0437], [0.0752, -0.2562, 1.1810]];

/// ITU-R BT.709 primaries (shared by sRGB, IEC 61966-2-1:1999) and the D65 white point.
pub const SRGB_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];
/// CIE D65 white chromaticity as used by sRGB (IEC 61966-2-1:1999).
pub const D65_WHITE_XY: [f64; 2] = [0.3127, 0.3290];

/// Which RGB primaries (and white) the display uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Primaries {
    /// The seed page's matrix: primaries close to EBU/PAL, white = illuminant E. The default.
    #[default]
    Seed,
    /// sRGB / Rec.709 primaries with D65 white, derived from the chromaticities.
    Srgb,
}

impl Primaries {
    /// Both choices, in menu order.
    pub const ALL: [Primaries; 2] = [Primaries::Seed, Primaries::Srgb];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Primaries::Seed => "seed",
            Primaries::Srgb => "srgb",
        }
    }

    /// The colour space with its matrices.
    pub fn space(self) -> RgbSpace {
        let space = match self {
            Primaries::Seed => RgbSpace::from_rgb_from_xyz(SEED_RGB_FROM_XYZ),
            Primaries::Srgb => RgbSpace::from_chromaticities(SRGB_PRIMARIES_XY, D65_WHITE_XY),
        };
        space.expect("both built-in spaces are valid (tested in `built_in_spaces_are_valid`)")
    }
}

named_choice!(Primaries, "primaries");

/// Why primaries and a white point (or a matrix) make no RGB space.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ColourSpaceError {
    /// A chromaticity is not finite, or has y = 0 (XYZ = (x/y, 1, (1 − x − y)/y) is undefined).
    #[error("{which} ({x}, {y}) is not a chromaticity: x and y must be finite and y must not be 0")]
    BadChromaticity { which: &'static str, x: f64, y: f64 },
    /// The three primaries lie on one line (or coincide), so they cannot span XYZ.
    #[error("the primaries red ({}, {}), green ({}, {}), blue ({}, {}) lie on one line, so they make no colour space", .primaries[0][0], .primaries[0][1], .primaries[1][0], .primaries[1][1], .primaries[2][0], .primaries[2][1])]
    CollinearPrimaries { primaries: [[f64; 2]; 3] },
    /// The white lies on the line through two primaries: the third primary would get weight 0.
    #[error("the white ({}, {}) lies on the line through two primaries, so RGB (1, 1, 1) cannot be it", .white[0], .white[1])]
    DegenerateWhite { white: [f64; 2] },
    /// A primary (a column of the RGB→XYZ matrix) or the white has no chromaticity: X+Y+Z ≤ 0
    /// ([`chromaticity`] is undefined there).
    #[error("the {which} of this matrix, XYZ ({}, {}, {}), has no chromaticity: X+Y+Z must be positive", .xyz[0], .xyz[1], .xyz[2])]
    NoChromaticity { which: &'static str, xyz: [f64; 3] },
    /// The XYZ→RGB matrix is singular or not finite.
    #[error("the XYZ→RGB matrix {0:?} is singular or not finite")]
    SingularMatrix(Mat3),
}

/// Below this |sin| of the angle at a primary, or |barycentric weight| of the white, a
/// triangle counts as degenerate: f32 header values carry ~1e-7 relative rounding, so a
/// collinear triple read from a file is within ~1e-7 of collinear, and real gamuts (even ACES
/// AP0, whose blue has y < 0) are far above it.
const DEGENERATE: f64 = 1e-6;

/// A linear RGB space: `rgb_from_xyz` and `xyz_from_rgb` are each other's inverse, and the
/// primaries and white are the ones the matrices were built from or derived from. Fields are
/// private so that the two matrices cannot disagree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgbSpace {
    rgb_from_xyz: Mat3,
    xyz_from_rgb: Mat3,
    primaries_xy: [[f64; 2]; 3],
    white_xy: [f64; 2],
}

impl RgbSpace {
    /// Builds a space from primaries and white (SMPTE RP 177-1993 §3.3): the columns of
    /// `xyz_from_rgb` are the primaries' XYZ, scaled so that RGB (1,1,1) is the white with Y = 1.
    ///
    /// Refuses a non-finite chromaticity or one with y = 0, collinear primaries, and a white on
    /// the line through two primaries.
    ///
    /// Example: Rec.709 primaries with D65 white give the sRGB matrices of IEC 61966-2-1:1999
    /// (eq. F.7 to four decimals, RGB → XYZ; its XYZ → RGB, eq. F.8, is the inverse of that
    /// rounded matrix and differs from ours, 3.24097, −1.53738, in the fourth decimal).
    ///
    /// ```
    /// use spectone::core::colour::colorspace::{RgbSpace, D65_WHITE_XY, SRGB_PRIMARIES_XY};
    /// let srgb = RgbSpace::from_chromaticities(SRGB_PRIMARIES_XY, D65_WHITE_XY).unwrap();
    /// let published = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
    /// for (row, want) in srgb.xyz_from_rgb().iter().zip(published) {
    ///     for (got, want) in row.iter().zip(want) {
    ///         assert!((got - want).abs() < 5e-5, "{got} vs {want}");
    ///     }
    /// }
    /// let to_rgb = srgb.rgb_from_xyz()[0];
    /// assert!((to_rgb[0] - 3.2406).abs() < 5e-4 && (to_rgb[1] + 1.5372).abs() < 5e-4);
    /// ```
    pub fn from_chromaticities(primaries_xy: [[f64; 2]; 3], white_xy: [f64; 2]) -> Result<Self, ColourSpaceError> {
        for (which, [x, y]) in
            ["red", "green", "blue", "white"].into_iter().zip(primaries_xy.iter().chain([&white_xy]).copied())
        {
            if !(x.is_finite() && y.is_finite()) || y == 0.0 {
                return Err(ColourSpaceError::BadChromaticity { which, x, y });
            }
        }
        let weights = barycentric(primaries_xy, white_xy)
            .ok_or(ColourSpaceError::CollinearPrimaries { primaries: primaries_xy })?;
        if weights.iter().any(|w| w.abs() < DEGENERATE) {
            return Err(ColourSpaceError::DegenerateWhite { white: white_xy });
        }
        let p = primaries_xy.map(xyz_from_xy);
        let columns: Mat3 = [[p[0][0], p[1][0], p[2][0]], [p[0][1], p[1][1], p[2][1]], [p[0][2], p[1][2], p[2][2]]];
        let inverse = invert(&columns).ok_or(ColourSpaceError::CollinearPrimaries { primaries: primaries_xy })?;
        let s = mul(&inverse, xyz_from_xy(white_xy));
        let xyz_from_rgb = columns.map(|row| [row[0] * s[0], row[1] * s[1], row[2] * s[2]]);
        let rgb_from_xyz = checked_inverse(&xyz_from_rgb)?;
        Ok(Self { rgb_from_xyz, xyz_from_rgb, primaries_xy, white_xy })
    }

    /// Builds a space from a given XYZ→RGB matrix (kept exactly as given, so the seed table's
    /// bytes do not move), deriving primaries and white from its inverse.
    pub fn from_rgb_from_xyz(rgb_from_xyz: Mat3) -> Result<Self, ColourSpaceError> {
        Self::from_matrices(rgb_from_xyz, checked_inverse(&rgb_from_xyz)?)
    }

    /// Builds a space from a given RGB→XYZ matrix (kept exactly as given), deriving primaries and
    /// white from it.
    pub fn from_xyz_from_rgb(xyz_from_rgb: Mat3) -> Result<Self, ColourSpaceError> {
        Self::from_matrices(checked_inverse(&xyz_from_rgb)?, xyz_from_rgb)
    }

    /// The space of two matrices already known to be each other's inverse; refused where a
    /// primary or the white has no chromaticity.
    fn from_matrices(rgb_from_xyz: Mat3, xyz_from_rgb: Mat3) -> Result<Self, ColourSpaceError> {
        let xy = |which, xyz| chromaticity(xyz).ok_or(ColourSpaceError::NoChromaticity { which, xyz });
        let column = |c: usize| [xyz_from_rgb[0][c], xyz_from_rgb[1][c], xyz_from_rgb[2][c]];
        let primaries_xy =
            [xy("red primary", column(0))?, xy("green primary", column(1))?, xy("blue primary", column(2))?];
        let white_xy = xy("white", mul(&xyz_from_rgb, [1.0; 3]))?;
        Ok(Self { rgb_from_xyz, xyz_from_rgb, primaries_xy, white_xy })
    }

    /// XYZ → linear RGB.
    pub fn rgb_from_xyz(&self) -> &Mat3 {
        &self.rgb_from_xyz
    }

    /// Linear RGB → XYZ.
    pub fn xyz_from_rgb(&self) -> &Mat3 {
        &self.xyz_from_rgb
    }

    /// xy chromaticities of the R, G, B primaries.
    pub fn primaries_xy(&self) -> [[f64; 2]; 3] {
        self.primaries_xy
    }

    /// xy chromaticity of RGB = (1, 1, 1).
    pub fn white_xy(&self) -> [f64; 2] {
        self.white_xy
    }

    /// Relative luminance of linear RGB: the Y row of `xyz_from_rgb`.
    pub fn luminance(&self, rgb: [f64; 3]) -> f64 {
        let y = self.xyz_from_rgb[1];
        y[0] * rgb[0] + y[1] * rgb[1] + y[2] * rgb[2]
    }
}

/// The inverse of `m`, refused when singular or not finite.
fn checked_inverse(m: &Mat3) -> Result<Mat3, ColourSpaceError> {
    let finite = |m: &Mat3| m.iter().flatten().all(|v| v.is_finite());
    match invert(m) {
        Some(inverse) if finite(m) && finite(&inverse) => Ok(inverse),
        _ => Err(ColourSpaceError::SingularMatrix(*m)),
    }
}

/// Barycentric weights of `point` in the xy triangle `t`; `None` when the triangle is degenerate
/// (|sin| of its angle at the first vertex below [`DEGENERATE`], or an edge of length 0).
fn barycentric(t: [[f64; 2]; 3], point: [f64; 2]) -> Option<[f64; 3]> {
    let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let area = cross(e1, e2);
    let lengths = e1[0].hypot(e1[1]) * e2[0].hypot(e2[1]);
    if !(lengths > 0.0 && area.is_finite()) || (area / lengths).abs() < DEGENERATE {
        return None;
    }
    let q = sub(point, t[0]);
    let (w1, w2) = (cross(q, e2) / area, cross(e1, q) / area);
    Some([1.0 - w1 - w2, w1, w2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_rows_sum_to_one() {
        for row in SEED_RGB_FROM_XYZ {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // Read row-major by mistake, the listing's rows would sum to 1.6160, 0.5556, 0.8285.
        let listing = [2.5623, -1.0215, 0.0752, -1.1661, 1.9778, -0.2562, -0.3962, 0.0437, 1.1810];
        let wrong_row_sum: f64 = listing[0..3].iter().sum();
        assert!((wrong_row_sum - 1.0).abs() > 0.5);
    }

    #[test]
    fn seed_space_has_white_e_and_ebu_like_primaries() {
        let s = Primaries::Seed.space();
        let white = s.white_xy();
        assert!((white[0] - 1.0 / 3.0).abs() < 1e-4 && (white[1] - 1.0 / 3.0).abs() < 1e-4);
        // EBU Tech 3213: R (0.64, 0.33), G (0.29, 0.60), B (0.15, 0.06); the seed matrix is close.
        let ebu = [[0.64, 0.33], [0.29, 0.60], [0.15, 0.06]];
        for (p, e) in s.primaries_xy().iter().zip(ebu) {
            assert!((p[0] - e[0]).abs() < 0.01 && (p[1] - e[1]).abs() < 0.01, "{p:?} vs {e:?}");
        }
    }

    #[test]
    fn srgb_matrix_matches_the_published_one() {
        // IEC 61966-2-1:1999 eq. (F.8) inverse, 4 decimals as published.
        let published = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
        let m = *Primaries::Srgb.space().rgb_from_xyz();
        for (got, want) in m.iter().flatten().zip(published.iter().flatten()) {
            assert!((got - want).abs() < 6e-4, "{got} vs {want}");
        }
        // Forward matrix's Y row is the Rec.709 luma (0.2126, 0.7152, 0.0722).
        let y = Primaries::Srgb.space().xyz_from_rgb()[1];
        for (g, w) in y.iter().zip([0.2126, 0.7152, 0.0722]) {
            assert!((g - w).abs() < 1e-4);
        }
    }

    #[test]
    fn inverse_roundtrips() {
        let m = SEED_RGB_FROM_XYZ;
        let i = invert(&m).unwrap();
        let id = mat_mul(&m, &i);
        for (r, row) in id.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12);
            }
        }
        assert_eq!(invert(&[[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]), None);
    }

    #[test]
    fn built_in_spaces_are_valid() {
        for p in Primaries::ALL {
            let seed = match p {
                Primaries::Seed => RgbSpace::from_rgb_from_xyz(SEED_RGB_FROM_XYZ),
                Primaries::Srgb => RgbSpace::from_chromaticities(SRGB_PRIMARIES_XY, D65_WHITE_XY),
            };
            assert!(seed.is_ok(), "{p}");
        }
    }

    #[test]
    fn the_seed_matrix_is_kept_bit_for_bit() {
        assert_eq!(*Primaries::Seed.space().rgb_from_xyz(), SEED_RGB_FROM_XYZ);
    }

    #[test]
    fn the_two_matrices_are_inverses() {
        for space in [Primaries::Seed.space(), Primaries::Srgb.space()] {
            let id = mat_mul(space.rgb_from_xyz(), space.xyz_from_rgb());
            for (r, row) in id.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    assert!((v - f64::from(u8::from(r == c))).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn aces_ap0_with_a_negative_blue_y_is_a_space() {
        // SMPTE ST 2065-1:2012: AP0 red (0.7347, 0.2653), green (0, 1), blue (0.0001, −0.0770),
        // white (0.32168, 0.33767). Its published XYZ→AP0 matrix has first row
        // (1.0498110175, 0, −0.0000974845).
        let ap0 = [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.0770]];
        let space = RgbSpace::from_chromaticities(ap0, [0.32168, 0.33767]).unwrap();
        let row = space.rgb_from_xyz()[0];
        for (g, w) in row.iter().zip([1.0498110175, 0.0, -0.0000974845]) {
            assert!((g - w).abs() < 1e-6, "{row:?}");
        }
    }

    #[test]
    fn degenerate_chromaticities_are_refused_by_kind() {
        let white = D65_WHITE_XY;
        let srgb = SRGB_PRIMARIES_XY;
        let on_a_line = [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3]];
        assert_eq!(
            RgbSpace::from_chromaticities(on_a_line, white),
            Err(ColourSpaceError::CollinearPrimaries { primaries: on_a_line })
        );
        let same = [[0.64, 0.33], [0.64, 0.33], [0.15, 0.06]];
        assert!(matches!(RgbSpace::from_chromaticities(same, white), Err(ColourSpaceError::CollinearPrimaries { .. })));
        let y0 = [[0.64, 0.0], [0.30, 0.60], [0.15, 0.06]];
        assert_eq!(
            RgbSpace::from_chromaticities(y0, white),
            Err(ColourSpaceError::BadChromaticity { which: "red", x: 0.64, y: 0.0 })
        );
        let nan = [[0.64, 0.33], [f64::NAN, 0.60], [0.15, 0.06]];
        assert!(matches!(
            RgbSpace::from_chromaticities(nan, white),
            Err(ColourSpaceError::BadChromaticity { which: "green", .. })
        ));
        assert!(matches!(
            RgbSpace::from_chromaticities(srgb, [0.3127, f64::INFINITY]),
            Err(ColourSpaceError::BadChromaticity { which: "white", .. })
        ));
        // The midpoint of green and blue: red's weight is 0.
        let edge = [(0.30 + 0.15) / 2.0, (0.60 + 0.06) / 2.0];
        assert_eq!(RgbSpace::from_chromaticities(srgb, edge), Err(ColourSpaceError::DegenerateWhite { white: edge }));
        assert_eq!(
            RgbSpace::from_chromaticities(on_a_line, white).unwrap_err().to_string(),
            "the primaries red (0.1, 0.1), green (0.2, 0.2), blue (0.3, 0.3) lie on one line, so they make no colour space"
        );
        assert!(matches!(
            RgbSpace::from_rgb_from_xyz([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]),
            Err(ColourSpaceError::SingularMatrix(_))
        ));
        assert!(matches!(RgbSpace::from_xyz_from_rgb([[f64::NAN; 3]; 3]), Err(ColourSpaceError::SingularMatrix(_))));
        // Invertible, but the green primary is XYZ (0, −1, 0): X+Y+Z < 0 has no chromaticity.
        let negative_green = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(
            RgbSpace::from_xyz_from_rgb(negative_green),
            Err(ColourSpaceError::NoChromaticity { which: "green primary", xyz: [0.0, -1.0, 0.0] })
        );
    }
}

//! RGB colour spaces: primaries, white point, and the matrices `rgb_from_xyz` / `xyz_from_rgb`.

use super::choice::named_choice;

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
        match self {
            Primaries::Seed => RgbSpace::from_rgb_from_xyz(SEED_RGB_FROM_XYZ),
            Primaries::Srgb => RgbSpace::from_chromaticities(SRGB_PRIMARIES_XY, D65_WHITE_XY),
        }
    }
}

named_choice!(Primaries, "primaries");

/// A linear RGB space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RgbSpace {
    /// XYZ → linear RGB.
    pub rgb_from_xyz: Mat3,
    /// Linear RGB → XYZ.
    pub xyz_from_rgb: Mat3,
    /// xy chromaticities of the R, G, B primaries.
    pub primaries_xy: [[f64; 2]; 3],
    /// xy chromaticity of RGB = (1, 1, 1).
    pub white_xy: [f64; 2],
}

impl RgbSpace {
    /// Builds a space from primaries and white (SMPTE RP 177-1993 §3.3): the columns of
    /// `xyz_from_rgb` are the primaries' XYZ, scaled so that RGB (1,1,1) is the white with Y = 1.
    pub fn from_chromaticities(primaries_xy: [[f64; 2]; 3], white_xy: [f64; 2]) -> Self {
        let p = primaries_xy.map(xyz_from_xy);
        let columns: Mat3 = [[p[0][0], p[1][0], p[2][0]], [p[0][1], p[1][1], p[2][1]], [p[0][2], p[1][2], p[2][2]]];
        let inverse = invert(&columns).expect("distinct primaries span XYZ");
        let s = mul(&inverse, xyz_from_xy(white_xy));
        let xyz_from_rgb = columns.map(|row| [row[0] * s[0], row[1] * s[1], row[2] * s[2]]);
        let rgb_from_xyz = invert(&xyz_from_rgb).expect("scaled primaries span XYZ");
        Self { rgb_from_xyz, xyz_from_rgb, primaries_xy, white_xy }
    }

    /// Builds a space from a given XYZ→RGB matrix, deriving primaries and white from its inverse.
    pub fn from_rgb_from_xyz(rgb_from_xyz: Mat3) -> Self {
        let xyz_from_rgb = invert(&rgb_from_xyz).expect("the seed matrix is invertible");
        let xy = |v: [f64; 3]| {
            let s = v[0] + v[1] + v[2];
            [v[0] / s, v[1] / s]
        };
        let column = |c: usize| [xyz_from_rgb[0][c], xyz_from_rgb[1][c], xyz_from_rgb[2][c]];
        let primaries_xy = [xy(column(0)), xy(column(1)), xy(column(2))];
        let white_xy = xy(mul(&xyz_from_rgb, [1.0; 3]));
        Self { rgb_from_xyz, xyz_from_rgb, primaries_xy, white_xy }
    }

    /// Relative luminance of linear RGB: the Y row of `xyz_from_rgb`.
    pub fn luminance(&self, rgb: [f64; 3]) -> f64 {
        let y = self.xyz_from_rgb[1];
        y[0] * rgb[0] + y[1] * rgb[1] + y[2] * rgb[2]
    }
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
        assert!((s.white_xy[0] - 1.0 / 3.0).abs() < 1e-4 && (s.white_xy[1] - 1.0 / 3.0).abs() < 1e-4);
        // EBU Tech 3213: R (0.64, 0.33), G (0.29, 0.60), B (0.15, 0.06); the seed matrix is close.
        let ebu = [[0.64, 0.33], [0.29, 0.60], [0.15, 0.06]];
        for (p, e) in s.primaries_xy.iter().zip(ebu) {
            assert!((p[0] - e[0]).abs() < 0.01 && (p[1] - e[1]).abs() < 0.01, "{p:?} vs {e:?}");
        }
    }

    #[test]
    fn srgb_matrix_matches_the_published_one() {
        // IEC 61966-2-1:1999 eq. (F.8) inverse, 4 decimals as published.
        let published = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
        let m = Primaries::Srgb.space().rgb_from_xyz;
        for (got, want) in m.iter().flatten().zip(published.iter().flatten()) {
            assert!((got - want).abs() < 6e-4, "{got} vs {want}");
        }
        // Forward matrix's Y row is the Rec.709 luma (0.2126, 0.7152, 0.0722).
        let y = Primaries::Srgb.space().xyz_from_rgb[1];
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
}

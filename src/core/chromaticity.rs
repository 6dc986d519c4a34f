//! The image's chromaticities as a 2-D histogram over the CIE xy diagram, each cell marked when
//! its pixels lie outside the triangle of the display primaries.
//!
//! xy is [`chromaticity`] (CIE 015:2018 eq. 7.4). The tone map divides X, Y, Z by the same
//! 1 + kY, so a pixel's xy does not depend on k: the histogram depends only on the XYZ image and
//! the primaries, and the pipeline caches it per primaries. Drawing it is the viewer's business.

use super::colorspace::RgbSpace;
use super::image::XyzImage;
use super::tonemap::chromaticity;

/// Histogram cells per axis.
pub const CELLS: usize = 160;
/// The binned x range [0, X_MAX].
pub const X_MAX: f64 = 0.8;
/// The binned y range [0, Y_MAX].
pub const Y_MAX: f64 = 0.9;

/// Whether `p` lies inside (or on) the triangle `t`, by the signs of the three edge cross products.
pub fn inside_triangle(p: [f64; 2], t: &[[f64; 2]; 3]) -> bool {
    let cross = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    let d = [cross(t[0], t[1]), cross(t[1], t[2]), cross(t[2], t[0])];
    d.iter().all(|v| *v >= 0.0) || d.iter().all(|v| *v <= 0.0)
}

/// The image's chromaticities binned on a [`CELLS`]² grid over [0, X_MAX] × [0, Y_MAX].
#[derive(Debug, Clone, PartialEq)]
pub struct ChromaHistogram {
    /// `counts[row·CELLS + col]`, row 0 at y = Y_MAX (top, as textures are stored).
    pub counts: Vec<u32>,
    /// Whether a cell's pixels lie outside the primaries' triangle.
    pub outside: Vec<bool>,
    /// Pixels with a chromaticity (X+Y+Z > 0 and finite).
    pub with_chromaticity: usize,
    /// Of those, pixels outside the triangle.
    pub outside_triangle: usize,
}

impl ChromaHistogram {
    /// Bins every pixel of `xyz` and classifies it against `space`'s triangle.
    pub fn compute(xyz: &XyzImage, space: &RgbSpace) -> Self {
        let mut counts = vec![0u32; CELLS * CELLS];
        let mut outside = vec![false; CELLS * CELLS];
        let (mut with_chromaticity, mut outside_triangle) = (0, 0);
        for p in xyz.data() {
            let Some(xy) = chromaticity(p.map(f64::from)) else { continue };
            with_chromaticity += 1;
            let out = !inside_triangle(xy, &space.primaries_xy());
            outside_triangle += usize::from(out);
            if let Some(i) = cell(xy) {
                counts[i] = counts[i].saturating_add(1);
                outside[i] |= out;
            }
        }
        Self { counts, outside, with_chromaticity, outside_triangle }
    }

    /// Share of pixels (with a chromaticity) outside the triangle, 0–1.
    pub fn outside_share(&self) -> f64 {
        if self.with_chromaticity == 0 {
            0.0
        } else {
            self.outside_triangle as f64 / self.with_chromaticity as f64
        }
    }
}

/// The index of the cell holding `xy`, `None` outside the binned range.
pub fn cell(xy: [f64; 2]) -> Option<usize> {
    let col = (xy[0] / X_MAX * CELLS as f64).floor();
    let row = ((1.0 - xy[1] / Y_MAX) * CELLS as f64).floor();
    let range = 0.0..CELLS as f64;
    (range.contains(&col) && range.contains(&row)).then(|| row as usize * CELLS + col as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colorspace::Primaries;

    #[test]
    fn triangle_membership() {
        let srgb = Primaries::Srgb.space();
        assert!(inside_triangle([0.3127, 0.3290], &srgb.primaries_xy()));
        // 520 nm on the 1931 locus is (0.0743, 0.8338): far outside sRGB.
        assert!(!inside_triangle([0.0743, 0.8338], &srgb.primaries_xy()));
        assert!(inside_triangle([0.64, 0.33], &srgb.primaries_xy()), "a vertex counts as inside");
    }

    #[test]
    fn histogram_counts_and_marks_pixels_outside() {
        // One white pixel (inside sRGB), two 520 nm-like pixels (outside), one black (no xy).
        let green = [0.0743f32 / 0.8338, 1.0, (1.0 - 0.0743 - 0.8338) / 0.8338];
        let img = XyzImage::new(4, 1, vec![[1.0; 3], green, green, [0.0; 3]]).unwrap();
        let h = ChromaHistogram::compute(&img, &Primaries::Srgb.space());
        assert_eq!(h.with_chromaticity, 3);
        assert_eq!(h.outside_triangle, 2);
        assert!((h.outside_share() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(h.counts.iter().sum::<u32>(), 3);
        // Cells by hand: x = 0.0743 → col ⌊0.0743/0.8·160⌋ = 14; y = 0.8338 → row ⌊(1 − 0.8338/0.9)·160⌋ = 11.
        assert_eq!(cell([0.0743, 0.8338]), Some(11 * CELLS + 14));
        assert_eq!(h.counts[11 * CELLS + 14], 2);
        assert!(h.outside[11 * CELLS + 14]);
        // x = y = 1/3 → col 66, row 100.
        assert_eq!(cell([1.0 / 3.0, 1.0 / 3.0]), Some(100 * CELLS + 66));
        assert_eq!(h.counts[100 * CELLS + 66], 1);
        assert!(!h.outside[100 * CELLS + 66]);
        assert_eq!(cell([0.9, 0.1]), None);
    }
}

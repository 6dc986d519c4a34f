//! The image's chromaticities as a 2-D histogram over the CIE xy diagram, each cell marked when
//! its pixels lie outside the triangle of the display primaries.
//!
//! xy is [`chromaticity`] (CIE 015:2018 eq. 7.4). The tone map divides X, Y, Z by the same
//! 1 + kY, so a pixel's xy does not depend on k: the histogram depends only on the XYZ image and
//! the primaries, and the pipeline caches it per primaries. Drawing it is the viewer's business.
//!
//! The colours *after* gamut handling ([`ChromaHistogram::after_gamut`]) do depend on k: clamping
//! a channel at 1 moves a pixel's xy only when the tone map made it bright enough to reach 1. Each
//! pixel runs through the display stages (`display::trace_exposed`), and its mapped linear RGB
//! goes back to XYZ by the primaries' matrix (XYZ = M⁻¹·RGB) before it is binned; the pipeline
//! caches this histogram per display settings.
//!
//! The plot around the histogram is drawn against [`spectral_locus`], the xy of monochromatic
//! light for the observer that made the XYZ.

use rayon::prelude::*;

use crate::core::colour::colorspace::{mul, RgbSpace};
use crate::core::colour::gamut::out_of_gamut;
use crate::core::colour::tonemap::chromaticity;
use crate::core::render::display::{trace_exposed, DisplaySettings};
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::image::XyzImage;

/// Histogram cells per axis.
pub const CELLS: usize = 160;
/// The binned x range [0, X_MAX].
pub const X_MAX: f64 = 0.8;
/// The binned y range [0, Y_MAX].
pub const Y_MAX: f64 = 0.9;
/// Pixels binned per parallel task.
const PIXELS_PER_TASK: usize = 16 * 1024;

/// The spectral locus of `observer`: (λ, xy) at every whole nm of its colour-matching table
/// (360–830 nm, the 2015 observer from 390), xy = (x̄, ȳ)/(x̄ + ȳ + z̄) (CIE 015:2018 eq. 7.4),
/// skipping a wavelength where the sum is 0.
///
/// Example: the CIE 1931 locus passes through (0.07430, 0.83380) at 520 nm (CIE 015:2018 Table 6).
///
/// ```
/// use spectone::core::render::chromaticity::spectral_locus;
/// use spectone::core::spectral::cmf::Observer;
/// let locus = spectral_locus(Observer::Cie1931);
/// let (_, xy) = locus.iter().find(|(nm, _)| *nm == 520).unwrap();
/// assert!((xy[0] - 0.07430).abs() < 5e-6 && (xy[1] - 0.83380).abs() < 5e-6);
/// ```
pub fn spectral_locus(observer: Observer) -> Vec<(u32, [f64; 2])> {
    let cmf = observer.cmf();
    let (lo, hi) = cmf.domain();
    // The tables are on a whole-nm grid (checked by `Cmf::from_csv`), within 360–830 nm.
    let (lo, hi) = (lo.ceil() as u32, hi.floor() as u32);
    (lo..=hi).filter_map(|nm| chromaticity(cmf.at(f64::from(nm))).map(|xy| (nm, xy))).collect()
}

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
    /// Pixels with finite XYZ (black ones too).
    pub finite: usize,
    /// Of those, pixels with a channel outside [0, 1] before gamut handling (counted by
    /// [`Self::after_gamut`] only; 0 in [`Self::compute`]'s histogram).
    pub out_of_gamut_before: usize,
}

/// What binning takes from one pixel of finite XYZ: its xy (`None` for black), whether it lies
/// outside the triangle, and whether it was out of gamut before gamut handling.
struct Binned {
    xy: Option<[f64; 2]>,
    outside: bool,
    out_of_gamut_before: bool,
}

impl ChromaHistogram {
    /// An empty histogram.
    fn empty() -> Self {
        Self {
            counts: vec![0; CELLS * CELLS],
            outside: vec![false; CELLS * CELLS],
            with_chromaticity: 0,
            outside_triangle: 0,
            finite: 0,
            out_of_gamut_before: 0,
        }
    }

    /// Bins every pixel of `xyz` and classifies it against `space`'s triangle.
    pub fn compute(xyz: &XyzImage, space: &RgbSpace) -> Self {
        let triangle = space.primaries_xy();
        Self::binned(xyz.data(), |p| {
            let xy = chromaticity(p.map(f64::from));
            let outside = xy.is_some_and(|xy| !inside_triangle(xy, &triangle));
            p.iter().all(|c| c.is_finite()).then_some(Binned { xy, outside, out_of_gamut_before: false })
        })
    }

    /// The chromaticities of the XYZ pixels `xyz` (an image's, or a level of its pyramid: the
    /// density need not see every pixel) after the display stages of `settings` (tone map, matrix,
    /// gamut handling), taken back to XYZ by the primaries' matrix. A colour is outside the
    /// triangle when a channel of its mapped RGB is negative: mapped colours often lie on an edge
    /// (a clamped channel is 0), where the xy test would decide by rounding.
    pub fn after_gamut(xyz: &[[f32; 3]], settings: &DisplaySettings) -> Self {
        let space = settings.primaries.space();
        let exposed = settings.exposure_in_k();
        let gamut = settings.gamut.mapper(&space);
        Self::binned(xyz, |p| {
            let t = trace_exposed(p.map(f64::from), &exposed, &gamut);
            if t.encoded[0].is_nan() {
                return None; // a non-finite pixel, as `display::render` counts it
            }
            let mapped = t.rgb_mapped;
            let xy = chromaticity(mul(space.xyz_from_rgb(), mapped));
            let outside = xy.is_some() && mapped.iter().any(|c| *c < 0.0);
            Some(Binned { xy, outside, out_of_gamut_before: out_of_gamut(t.rgb_linear) })
        })
    }

    /// Bins every pixel by `xy_of` (its xy and whether it lies outside the triangle; chunks in
    /// parallel, each folded into its own histogram, then summed: the counts do not depend on
    /// the split).
    fn binned(xyz: &[[f32; 3]], sort: impl Fn(&[f32; 3]) -> Option<Binned> + Sync) -> Self {
        let add = |mut part: Self, chunk: &[[f32; 3]]| {
            for p in chunk {
                let Some(binned) = sort(p) else { continue };
                part.finite += 1;
                part.out_of_gamut_before += usize::from(binned.out_of_gamut_before);
                let (Some(xy), out) = (binned.xy, binned.outside) else { continue };
                part.with_chromaticity += 1;
                part.outside_triangle += usize::from(out);
                if let Some(i) = cell(xy) {
                    part.counts[i] = part.counts[i].saturating_add(1);
                    part.outside[i] |= out;
                }
            }
            part
        };
        xyz.par_chunks(PIXELS_PER_TASK).fold(Self::empty, add).reduce(Self::empty, Self::merged)
    }

    /// The sum of two histograms.
    fn merged(mut self, other: Self) -> Self {
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a = a.saturating_add(*b);
        }
        for (a, b) in self.outside.iter_mut().zip(&other.outside) {
            *a |= *b;
        }
        self.with_chromaticity += other.with_chromaticity;
        self.outside_triangle += other.outside_triangle;
        self.finite += other.finite;
        self.out_of_gamut_before += other.out_of_gamut_before;
        self
    }

    /// Share of the finite pixels that were out of gamut before gamut handling, 0–1 (as
    /// `display::DisplayStats::out_of_gamut_share`, over the pixels [`Self::after_gamut`] binned).
    pub fn out_of_gamut_before_share(&self) -> f64 {
        if self.finite == 0 {
            0.0
        } else {
            self.out_of_gamut_before as f64 / self.finite as f64
        }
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
    use crate::core::colour::colorspace::Primaries;

    #[test]
    fn each_observer_has_its_own_locus_through_its_published_points() {
        // xy of the tables in colour-science 0.4.7's `MSDS_CMFS` (CVRL's files, as ours).
        let published = [
            (Observer::Cie1931, 360, [(520, [0.07430242, 0.83380309]), (600, [0.6270366, 0.37249115])]),
            (Observer::Cie1964, 360, [(520, [0.12523625, 0.81019448]), (600, [0.63062922, 0.36937078])]),
            (Observer::Cie2015, 390, [(520, [0.09321833, 0.84063487]), (600, [0.62456896, 0.37541178])]),
        ];
        for (observer, first, points) in published {
            let locus = spectral_locus(observer);
            assert_eq!((locus[0].0, locus[locus.len() - 1].0), (first, 830), "{observer}");
            for (nm, want) in points {
                let xy = locus.iter().find(|(l, _)| *l == nm).unwrap().1;
                assert!((xy[0] - want[0]).abs() < 1e-7 && (xy[1] - want[1]).abs() < 1e-7, "{observer} {nm}: {xy:?}");
            }
        }
    }

    #[test]
    fn the_after_gamut_pass_counts_out_of_gamut_pixels_as_the_display_pass_does() {
        use crate::core::colour::tonemap::ToneK;
        use crate::core::render::display::render;
        // Black, non-finite, in gamut and out of gamut (a saturated violet and a huge Y).
        let pixels = vec![[0.0; 3], [f32::NAN, 1.0, 1.0], [0.2, 0.2, 0.2], [0.3, 0.01, 1.5], [5e3, 1e4, 2e3]];
        let xyz = XyzImage::new(5, 1, pixels.clone()).unwrap();
        let settings = DisplaySettings::seed_page(ToneK::new(0.8).unwrap());
        let (_, stats) = render(&xyz, &settings);
        let histogram = ChromaHistogram::after_gamut(&pixels, &settings);
        assert_eq!(histogram.finite, stats.pixels - stats.nonfinite);
        assert_eq!(histogram.out_of_gamut_before, stats.out_of_gamut);
        assert!(stats.out_of_gamut > 0 && histogram.out_of_gamut_before_share() == stats.out_of_gamut_share());
        assert_eq!(ChromaHistogram::compute(&xyz, &settings.primaries.space()).finite, 4);
    }

    #[test]
    fn triangle_membership() {
        let srgb = Primaries::Srgb.space();
        assert!(inside_triangle([0.3127, 0.3290], &srgb.primaries_xy()));
        // 520 nm on the 1931 locus is (0.0743, 0.8338): far outside sRGB.
        assert!(!inside_triangle([0.0743, 0.8338], &srgb.primaries_xy()));
        assert!(inside_triangle([0.64, 0.33], &srgb.primaries_xy()), "a vertex counts as inside");
    }

    #[test]
    fn clamping_moves_a_pixel_to_the_xy_of_its_clamped_rgb() {
        // sRGB at k = 1: aim the tone-mapped pixel at linear RGB (1.2, 0.3, 0.1). With the
        // published matrix (IEC 61966-2-1), XYZ_t = M⁻¹·rgb; the tone map gives Y_t = Y/(1 + Y),
        // so the pixel's XYZ is XYZ_t·(1 + Y) with Y = Y_t/(1 − Y_t). Clamping makes the RGB
        // (1, 0.3, 0.1), whose xy is M⁻¹·(1, 0.3, 0.1) normalised.
        const M_INV: [[f64; 3]; 3] = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        let srgb_xyz = |rgb: [f64; 3]| M_INV.map(|r| r[0] * rgb[0] + r[1] * rgb[1] + r[2] * rgb[2]);
        let xyz_t = srgb_xyz([1.2, 0.3, 0.1]);
        let y = xyz_t[1] / (1.0 - xyz_t[1]);
        let pixel = xyz_t.map(|v| (v * (1.0 + y)) as f32);
        let image = XyzImage::new(1, 1, vec![pixel]).unwrap();
        let settings = DisplaySettings {
            primaries: Primaries::Srgb,
            ..DisplaySettings::seed_page(crate::core::colour::tonemap::ToneK::new(1.0).unwrap())
        };
        let before = ChromaHistogram::compute(&image, &Primaries::Srgb.space());
        let after = ChromaHistogram::after_gamut(image.data(), &settings);
        // All channels positive: inside the triangle before and after, but not at the same xy.
        assert_eq!((before.outside_triangle, after.outside_triangle, after.with_chromaticity), (0, 0, 1));
        let clamped = srgb_xyz([1.0, 0.3, 0.1]);
        let sum: f64 = clamped.iter().sum();
        let expected = [clamped[0] / sum, clamped[1] / sum];
        let full = after.counts.iter().position(|n| *n == 1).expect("one binned pixel");
        let (col, row) = (full % CELLS, full / CELLS);
        let centre = [(col as f64 + 0.5) * X_MAX / CELLS as f64, (1.0 - (row as f64 + 0.5) / CELLS as f64) * Y_MAX];
        let cell_size = X_MAX / CELLS as f64;
        assert!((centre[0] - expected[0]).abs() <= cell_size && (centre[1] - expected[1]).abs() <= cell_size);
        assert_ne!(before.counts, after.counts, "the clamp moved it");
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

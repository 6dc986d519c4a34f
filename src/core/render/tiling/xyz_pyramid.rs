//! The XYZ image and its halvings in the tiles of a [`TileGrid`]: what the viewer's shader reads,
//! built once per XYZ (per image, observer, illuminant, method), never per k. A halving averages
//! XYZ, i.e. radiance, the correct downsampling of light (Lindbloom's and every renderer's box
//! filter on linear values); the display stages then run on the mean, as a camera's coarser pixel
//! would. A block with a non-finite pixel has a non-finite mean, so the coarse texel is marked
//! as its pixel would be.
//!
//! Level 1 is three quarters of the halvings' memory (201 MB for an 8192² image), so it is kept
//! only when it is the coarsest level: otherwise each of its tiles is halved from level 0 when
//! it is asked for, and level 2 is built from level 0 a strip of level 1 at a time. Halving
//! works on 2×2 blocks at even coordinates, so a region of a level halves to the same bits as
//! the whole level does.

use std::ops::Range;
use std::sync::Arc;

use rayon::prelude::*;

use super::downsample::halved_size;
use super::grid::{TileGrid, TileId};
use crate::core::spectral::image::XyzImage;

/// The image a pyramid's level 0 is: an [`XyzImage`] or whatever holds one (the pipeline's
/// `XyzStage`), shared, so the full resolution is never copied.
pub type FullXyz = Arc<dyn AsRef<XyzImage> + Send + Sync>;

/// An XYZ image and every halving down to one tile, row-major levels.
pub struct XyzPyramid {
    grid: TileGrid,
    /// Level 0 is the image itself (shared, not copied).
    full: FullXyz,
    /// The levels held whole beside level 0: [`Self::first_kept`] to the coarsest.
    kept: Vec<Vec<[f32; 3]>>,
}

impl XyzPyramid {
    /// The pyramid of `xyz` in tiles of `side`; `None` for a side of 0.
    pub fn build(full: FullXyz, side: usize) -> Option<Self> {
        let xyz = (*full).as_ref();
        let grid = TileGrid::new([xyz.width(), xyz.height()], side)?;
        let first_kept = if grid.levels() > 2 { 2 } else { 1 };
        let mut kept: Vec<Vec<[f32; 3]>> = Vec::new();
        for level in first_kept..grid.levels() {
            let [w, h] = grid.level_size(level - 1);
            kept.push(match kept.last() {
                Some(above) => halve_xyz(w, h, above),
                None if level == 2 => halve_twice(grid.level_size(0), xyz.data()),
                None => halve_xyz(w, h, xyz.data()),
            });
        }
        Some(Self { grid, full, kept })
    }

    /// The first level held whole after level 0: 2, or 1 when level 1 is the coarsest (or
    /// there is none); the levels between are halved per tile.
    fn first_kept(&self) -> usize {
        self.grid.levels() - self.kept.len()
    }

    /// Level 0's pixels: the image itself.
    fn full(&self) -> &[[f32; 3]] {
        (*self.full).as_ref().data()
    }

    /// The grid of levels and tiles.
    pub fn grid(&self) -> &TileGrid {
        &self.grid
    }

    /// The pixels of `level`, row-major, [`TileGrid::level_size`] of them, if it is held whole
    /// (every level but level 1 of a pyramid whose coarsest level is 2 or more).
    pub fn level(&self, level: usize) -> Option<&[[f32; 3]]> {
        match level {
            0 => Some(self.full()),
            l if l < self.first_kept() => None,
            l => Some(&self.kept[(l - self.first_kept()).min(self.kept.len() - 1)]),
        }
    }

    /// The pixels of tile `id`, row-major, [`TileGrid::tile_box`]'s size.
    pub fn tile(&self, id: TileId) -> Vec<[f32; 3]> {
        let b = self.grid.tile_box(id);
        let (cols, rows) = (b.origin[0]..b.origin[0] + b.size[0], b.origin[1]..b.origin[1] + b.size[1]);
        let Some(level) = self.level(id.level) else {
            let [w, h] = self.grid.level_size(0);
            return halve_region(w, h, self.full(), cols, rows);
        };
        let width = self.grid.level_size(id.level)[0];
        rows.flat_map(|y| &level[y * width + cols.start..y * width + cols.end]).copied().collect()
    }

    /// The level held whole with the pixel count nearest `pixels` (in log scale): where a
    /// whole-image statistic that need not see every pixel (the after-gamut chromaticity
    /// density) is taken, and its pixels.
    pub fn level_nearest(&self, pixels: usize) -> (usize, &[[f32; 3]]) {
        let count = |l: usize| self.grid.level_size(l).iter().product::<usize>() as f64;
        let nearest = (0..self.grid.levels())
            .filter(|&l| self.level(l).is_some())
            .min_by(|&a, &b| {
                let d = |l| (count(l) / pixels.max(1) as f64).ln().abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0);
        (nearest, self.level(nearest).unwrap_or_default())
    }
}

impl std::fmt::Debug for XyzPyramid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("XyzPyramid").field("grid", &self.grid).finish_non_exhaustive()
    }
}

/// The `width × height` XYZ pixels halved: each output pixel the mean of the (up to) 2×2 pixels
/// it covers, a last odd row or column averaged on its own pixels. Rows run in parallel.
///
/// ```
/// use spectone::core::render::tiling::xyz_pyramid::halve_xyz;
/// let out = halve_xyz(3, 1, &[[1.0, 2.0, 3.0], [3.0, 4.0, 5.0], [7.0, 7.0, 7.0]]);
/// assert_eq!(out, [[2.0, 3.0, 4.0], [7.0, 7.0, 7.0]]);
/// ```
pub fn halve_xyz(width: usize, height: usize, xyz: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let (w2, h2) = halved_size(width, height);
    halve_region(width, height, xyz, 0..w2, 0..h2)
}

/// The pixels `cols` × `rows` of the halving of the `width × height` pixels `xyz` (as
/// [`halve_xyz`] gives them), row-major: each reads only the 2×2 block it averages.
///
/// ```
/// use spectone::core::render::tiling::xyz_pyramid::{halve_region, halve_xyz};
/// let xyz: Vec<[f32; 3]> = (0..15).map(|i| [i as f32 * 0.1, 1.0, 3.0]).collect();
/// let whole = halve_xyz(5, 3, &xyz); // 3×2
/// assert_eq!(halve_region(5, 3, &xyz, 1..3, 1..2), whole[4..6]);
/// ```
pub fn halve_region(
    width: usize,
    height: usize,
    xyz: &[[f32; 3]],
    cols: Range<usize>,
    rows: Range<usize>,
) -> Vec<[f32; 3]> {
    let n = cols.len();
    let mut out = vec![[0f32; 3]; n * rows.len()];
    if n == 0 {
        return out;
    }
    out.par_chunks_mut(n).zip(rows).for_each(|(row, y2)| {
        let ys = (2 * y2)..(2 * y2 + 2).min(height);
        for (x2, slot) in cols.clone().zip(row.iter_mut()) {
            let xs = (2 * x2)..(2 * x2 + 2).min(width);
            let mut sum = [0f64; 3];
            let mut n = 0.0;
            for y in ys.clone() {
                for p in &xyz[y * width + xs.start..y * width + xs.end] {
                    sum = [0, 1, 2].map(|c| sum[c] + f64::from(p[c]));
                    n += 1.0;
                }
            }
            *slot = sum.map(|s| (s / n) as f32);
        }
    });
    out
}

/// The halving of the halving of the `size` pixels `xyz`, each row from the two rows of the
/// first halving it averages, so the first is never held whole: the same bits as
/// [`halve_xyz`] twice.
fn halve_twice([width, height]: [usize; 2], xyz: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let (w1, h1) = halved_size(width, height);
    let (w2, h2) = halved_size(w1, h1);
    let mut out = vec![[0f32; 3]; w2 * h2];
    out.par_chunks_mut(w2.max(1)).enumerate().for_each(|(y2, row)| {
        let strip = (2 * y2)..(2 * y2 + 2).min(h1);
        let strip_height = strip.len();
        let first = halve_region(width, height, xyz, 0..w1, strip);
        row.copy_from_slice(&halve_region(w1, strip_height, &first, 0..w2, 0..1));
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_average_radiance_and_tiles_cut_them() {
        // 5×3 in tiles of 2: levels 5×3, 3×2, 2×1 (the first to fit one tile).
        let pixels = (0..15).map(|i| [i as f32, 1.0, 2.0 * i as f32]).collect();
        let xyz = Arc::new(XyzImage::new(5, 3, pixels).unwrap());
        let pyramid = XyzPyramid::build(xyz.clone(), 2).unwrap();
        assert_eq!(pyramid.grid().levels(), 3);
        assert!(pyramid.level(1).is_none(), "level 1 is not the coarsest: halved per tile");
        // Level 1 (0, 0) is the mean of X 0, 1, 5, 6 = 3; (2, 0) of 4 and 9; (2, 1) is pixel 14 alone.
        assert_eq!(pyramid.tile(TileId { level: 1, col: 0, row: 0 })[0], [3.0, 1.0, 6.0]);
        assert_eq!(pyramid.tile(TileId { level: 1, col: 1, row: 0 }), [[6.5, 1.0, 13.0], [14.0, 1.0, 28.0]]);
        assert_eq!(pyramid.tile(TileId { level: 0, col: 2, row: 1 }), [[14.0, 1.0, 28.0]]);
        assert_eq!(pyramid.tile(TileId { level: 0, col: 1, row: 0 }).len(), 4);
        assert!(std::ptr::eq(pyramid.level(0).unwrap(), xyz.data()), "level 0 is shared");
    }

    #[test]
    fn every_tile_has_the_bits_of_the_levels_halved_whole() {
        // Odd sizes at every level (37×23 → 19×12 → 10×6 → 5×3 → 3×2), values that round.
        let pixels: Vec<[f32; 3]> =
            (0..37 * 23).map(|i| [(i as f32 * 0.37).sin() * 3.1, (i % 7) as f32 / 3.0, 1.0 / (1 + i) as f32]).collect();
        let mut whole = vec![pixels.clone()];
        let mut size = [37, 23];
        while size[0] > 4 || size[1] > 4 {
            let halved = halve_xyz(size[0], size[1], whole.last().unwrap());
            let (w, h) = halved_size(size[0], size[1]);
            size = [w, h];
            whole.push(halved);
        }
        let pyramid = XyzPyramid::build(Arc::new(XyzImage::new(37, 23, pixels).unwrap()), 4).unwrap();
        assert_eq!(pyramid.grid().levels(), whole.len());
        for (level, whole) in whole.iter().enumerate() {
            let width = pyramid.grid().level_size(level)[0];
            for id in pyramid.grid().all_tiles(level) {
                let b = pyramid.grid().tile_box(id);
                let expected: Vec<[f32; 3]> = (b.origin[1]..b.origin[1] + b.size[1])
                    .flat_map(|y| whole[y * width + b.origin[0]..][..b.size[0]].iter().copied())
                    .collect();
                let bits = |v: &[[f32; 3]]| v.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&pyramid.tile(id)), bits(&expected), "{id:?}");
            }
            if let Some(kept) = pyramid.level(level) {
                assert_eq!(kept, &whole[..], "level {level} held whole");
            }
        }
    }

    #[test]
    fn a_bad_pixel_marks_its_block_and_the_density_level_is_nearest_in_log() {
        let out = halve_xyz(2, 1, &[[f32::NAN, 1.0, 1.0], [1.0, 1.0, 1.0]]);
        assert!(out[0][0].is_nan() && out[0][1] == 1.0);
        let xyz = Arc::new(XyzImage::new(4000, 2000, vec![[0.0; 3]; 8_000_000]).unwrap());
        let pyramid = XyzPyramid::build(xyz, 1024).unwrap();
        // 8 Mpx, (2 Mpx, halved per tile), 0.5 Mpx: 1.2 Mpx is nearest 0.5 Mpx in log among the
        // levels held whole (0.88 against 1.9).
        assert_eq!(pyramid.level_nearest(1_200_000).0, 2);
        assert_eq!(pyramid.level_nearest(8_000_000).0, 0);
        assert_eq!(pyramid.level_nearest(1_200_000).1.len(), 500_000);
    }
}

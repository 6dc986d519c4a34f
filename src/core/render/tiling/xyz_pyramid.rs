//! The XYZ image and its halvings in the tiles of a [`TileGrid`]: what the viewer's shader reads,
//! built once per XYZ (per image, observer, illuminant, method), never per k. A halving averages
//! XYZ, i.e. radiance, the correct downsampling of light (Lindbloom's and every renderer's box
//! filter on linear values); the display stages then run on the mean, as a camera's coarser pixel
//! would. A block with a non-finite pixel has a non-finite mean, so the coarse texel is marked
//! as its pixel would be.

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
    /// Levels 1 and up.
    halvings: Vec<Vec<[f32; 3]>>,
}

impl XyzPyramid {
    /// The pyramid of `xyz` in tiles of `side`; `None` for a side of 0.
    pub fn build(full: FullXyz, side: usize) -> Option<Self> {
        let xyz = (*full).as_ref();
        let grid = TileGrid::new([xyz.width(), xyz.height()], side)?;
        let mut halvings: Vec<Vec<[f32; 3]>> = Vec::new();
        for level in 1..grid.levels() {
            let [w, h] = grid.level_size(level - 1);
            let above = halvings.last().map_or(xyz.data(), Vec::as_slice);
            halvings.push(halve_xyz(w, h, above));
        }
        Some(Self { grid, full, halvings })
    }

    /// The grid of levels and tiles.
    pub fn grid(&self) -> &TileGrid {
        &self.grid
    }

    /// The pixels of `level`, row-major, [`TileGrid::level_size`] of them.
    pub fn level(&self, level: usize) -> &[[f32; 3]] {
        match level {
            0 => (*self.full).as_ref().data(),
            l => &self.halvings[(l - 1).min(self.halvings.len() - 1)],
        }
    }

    /// The pixels of tile `id`, row-major, [`TileGrid::tile_box`]'s size.
    pub fn tile(&self, id: TileId) -> Vec<[f32; 3]> {
        let b = self.grid.tile_box(id);
        let width = self.grid.level_size(id.level)[0];
        let level = self.level(id.level);
        (b.origin[1]..b.origin[1] + b.size[1])
            .flat_map(|y| &level[y * width + b.origin[0]..y * width + b.origin[0] + b.size[0]])
            .copied()
            .collect()
    }

    /// The level with the pixel count nearest `pixels` (in log scale): where a whole-image
    /// statistic that need not see every pixel (the after-gamut chromaticity density) is taken.
    pub fn level_nearest(&self, pixels: usize) -> usize {
        let count = |l: usize| self.grid.level_size(l).iter().product::<usize>() as f64;
        (0..self.grid.levels())
            .min_by(|&a, &b| {
                let d = |l| (count(l) / pixels.max(1) as f64).ln().abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0)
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
    let mut out = vec![[0f32; 3]; w2 * h2];
    out.par_chunks_mut(w2).enumerate().for_each(|(y2, row)| {
        let ys = (2 * y2)..(2 * y2 + 2).min(height);
        for (x2, slot) in row.iter_mut().enumerate() {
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
        // Level 1 (0, 0) is the mean of X 0, 1, 5, 6 = 3; (2, 1) is pixel 14 alone.
        assert_eq!(pyramid.level(1)[0], [3.0, 1.0, 6.0]);
        assert_eq!(pyramid.level(1)[5], [14.0, 1.0, 28.0]);
        assert_eq!(pyramid.tile(TileId { level: 0, col: 2, row: 1 }), [[14.0, 1.0, 28.0]]);
        assert_eq!(pyramid.tile(TileId { level: 0, col: 1, row: 0 }).len(), 4);
        assert!(std::ptr::eq(pyramid.level(0), xyz.data()), "level 0 is shared");
    }

    #[test]
    fn a_bad_pixel_marks_its_block_and_the_density_level_is_nearest_in_log() {
        let out = halve_xyz(2, 1, &[[f32::NAN, 1.0, 1.0], [1.0, 1.0, 1.0]]);
        assert!(out[0][0].is_nan() && out[0][1] == 1.0);
        let xyz = Arc::new(XyzImage::new(4000, 2000, vec![[0.0; 3]; 8_000_000]).unwrap());
        let pyramid = XyzPyramid::build(xyz, 1024).unwrap();
        // 8 Mpx, 2 Mpx, 0.5 Mpx …: 1.2 Mpx is nearest 2 Mpx in log (0.51 against 0.88).
        assert_eq!(pyramid.level_nearest(1_200_000), 1);
        assert_eq!(pyramid.level_nearest(8_000_000), 0);
    }
}

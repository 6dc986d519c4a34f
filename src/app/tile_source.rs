//! Where the image texture gets its tiles: a [`TileSource`] gives the pixels of any tile of its
//! [`TileGrid`]. [`ImagePyramid`] is the one for a converted image: the full-resolution pixels
//! and every halving down to one tile, built off the UI thread (by the worker, or by the thread
//! that made an overlay) so that the UI thread only copies tiles out of it.

use std::sync::Arc;

use egui::ColorImage;

use crate::core::render::tiling::downsample::{halve_into, halved_size};
use crate::core::render::tiling::grid::{TileGrid, TileId};

/// Pixels by tile, for [`ImageTexture`](super::image_texture::ImageTexture).
pub trait TileSource: Send + Sync {
    /// The image's size, levels and tiles.
    fn grid(&self) -> &TileGrid;
    /// The pixels of tile `id` (of the size [`TileGrid::tile_box`] gives).
    fn tile(&self, id: TileId) -> Arc<ColorImage>;
}

/// An image and its halvings, each level a [`ColorImage`].
pub struct ImagePyramid {
    grid: TileGrid,
    levels: Vec<Arc<ColorImage>>,
}

impl ImagePyramid {
    /// The pyramid of `image` in tiles of `tile_side`; `None` for an empty image. An image that
    /// fits one tile is its own only level: nothing is computed or copied.
    pub fn build(image: Arc<ColorImage>, tile_side: usize) -> Option<Self> {
        let grid = TileGrid::new(image.size, tile_side)?;
        let mut levels = vec![image];
        while levels.len() < grid.levels() {
            let above = &levels[levels.len() - 1];
            // Halved straight into the level's image (egui keeps premultiplied RGBA, as `halve`).
            let (w, h) = halved_size(above.size[0], above.size[1]);
            let mut level = ColorImage::filled([w, h], egui::Color32::TRANSPARENT);
            halve_into(above.size[0], above.size[1], above.as_raw(), level.as_raw_mut());
            levels.push(Arc::new(level));
        }
        Some(Self { grid, levels })
    }

    /// Level `level` whole (0: the image itself).
    pub fn level(&self, level: usize) -> &Arc<ColorImage> {
        &self.levels[level.min(self.levels.len() - 1)]
    }
}

impl TileSource for ImagePyramid {
    fn grid(&self) -> &TileGrid {
        &self.grid
    }

    fn tile(&self, id: TileId) -> Arc<ColorImage> {
        let level = self.level(id.level);
        let b = self.grid.tile_box(id);
        if b.size == level.size {
            Arc::clone(level) // the whole level: shared, not copied
        } else {
            Arc::new(level.region_by_pixels(b.origin, b.size))
        }
    }
}

impl std::fmt::Debug for ImagePyramid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImagePyramid").field("grid", &self.grid).finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Color32;

    #[test]
    fn a_small_image_is_shared_not_copied() {
        let image = Arc::new(ColorImage::filled([512, 512], Color32::RED));
        let pyramid = ImagePyramid::build(Arc::clone(&image), 2048).unwrap();
        assert_eq!(pyramid.grid().levels(), 1);
        assert!(Arc::ptr_eq(&pyramid.tile(TileId { level: 0, col: 0, row: 0 }), &image));
    }

    #[test]
    fn tiles_hold_the_pixels_of_their_part_of_each_level() {
        // 10×3 in tiles of 4: level 0 has tiles at x 0, 4, 8; pixel (x, y) is coded (x, y, 0).
        let pixels = (0..3).flat_map(|y| (0..10).map(move |x| Color32::from_rgb(x, y, 0))).collect();
        let pyramid = ImagePyramid::build(Arc::new(ColorImage::new([10, 3], pixels)), 4).unwrap();
        let last = pyramid.tile(TileId { level: 0, col: 2, row: 0 });
        assert_eq!(last.size, [2, 3]);
        assert_eq!(last.pixels[3], Color32::from_rgb(9, 1, 0), "(1, 1) of the tile is pixel (9, 1)");
        // Level 1 is 5×2, two tiles wide; level 2 is 3×1, the first to fit one tile.
        assert_eq!(pyramid.grid().levels(), 3);
        assert_eq!(pyramid.level(2).size, [3, 1]);
    }
}

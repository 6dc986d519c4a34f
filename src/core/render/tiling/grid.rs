//! The tile grid of an image: level `L` is the image halved `L` times (each side
//! `⌈side / 2^L⌉`, as a 2×2 box filter that keeps a last odd row or column produces it), cut
//! into `side × side` tiles from the top-left; the last level is the first that fits one tile.

/// Largest tile side used, whatever the GPU allows: a 2048² RGBA8 tile is 16 MiB, small enough
/// to upload within a frame, and every wgpu adapter (even WebGL2's downlevel limits) allows it.
pub const MAX_TILE_SIDE: usize = 2048;

/// One tile: its level (0 = full resolution) and its column and row in that level's grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TileId {
    /// 0 is full resolution; each level halves both sides.
    pub level: usize,
    /// Tile column, from the left.
    pub col: usize,
    /// Tile row, from the top.
    pub row: usize,
}

/// A rectangle of pixels: top-left corner and size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelBox {
    /// Left column and top row.
    pub origin: [usize; 2],
    /// Width and height.
    pub size: [usize; 2],
}

/// The levels and tiles of an image of a given size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileGrid {
    size: [usize; 2],
    side: usize,
    levels: usize,
}

impl TileGrid {
    /// The grid of a `size` image in tiles of `side`; `None` for an empty image or a zero side.
    pub fn new(size: [usize; 2], side: usize) -> Option<Self> {
        if size[0] == 0 || size[1] == 0 || side == 0 {
            return None;
        }
        let mut levels = 1;
        let fits = |level: usize| halved(size, level).iter().all(|&s| s <= side);
        while !fits(levels - 1) {
            levels += 1;
        }
        Some(Self { size, side, levels })
    }

    /// Full-resolution width and height.
    pub fn size(&self) -> [usize; 2] {
        self.size
    }

    /// The tile side (pixels of the level the tile belongs to).
    pub fn side(&self) -> usize {
        self.side
    }

    /// How many levels: 1 for an image that fits one tile.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// The coarsest level, one tile.
    pub fn coarsest(&self) -> usize {
        self.levels - 1
    }

    /// Width and height of `level`.
    pub fn level_size(&self, level: usize) -> [usize; 2] {
        halved(self.size, level)
    }

    /// Columns and rows of tiles at `level`.
    pub fn tiles(&self, level: usize) -> [usize; 2] {
        self.level_size(level).map(|s| s.div_ceil(self.side))
    }

    /// Every tile of `level`, row by row.
    pub fn all_tiles(&self, level: usize) -> impl Iterator<Item = TileId> {
        let [cols, rows] = self.tiles(level);
        (0..rows).flat_map(move |row| (0..cols).map(move |col| TileId { level, col, row }))
    }

    /// The pixels of `level` that tile `id` holds (the last column and row of tiles are cut short).
    pub fn tile_box(&self, id: TileId) -> PixelBox {
        let level = self.level_size(id.level);
        let origin = [id.col * self.side, id.row * self.side];
        let size = [0, 1].map(|i| self.side.min(level[i].saturating_sub(origin[i])));
        PixelBox { origin, size }
    }

    /// Bytes of tile `id` as an RGBA8 texture.
    pub fn tile_bytes(&self, id: TileId) -> usize {
        let [w, h] = self.tile_box(id).size;
        w * h * 4
    }

    /// The part of the full-resolution image tile `id` shows, in full-resolution pixel units:
    /// `[x0, x1)` and `[y0, y1)`, cut at the image's edge (a coarse level's last pixel may
    /// stand for fewer than `2^level` pixels).
    pub fn footprint(&self, id: TileId) -> [[f64; 2]; 2] {
        let texels = self.texel_span(id);
        [0, 1].map(|i| [texels[i][0], texels[i][1].min(self.size[i] as f64)])
    }

    /// The span of full-resolution pixels the tile's texels cover, not cut at the image's edge
    /// (texture coordinate 0 to 1).
    pub fn texel_span(&self, id: TileId) -> [[f64; 2]; 2] {
        let b = self.tile_box(id);
        let scale = (1u64 << id.level) as f64;
        [0, 1].map(|i| [b.origin[i] as f64 * scale, (b.origin[i] + b.size[i]) as f64 * scale])
    }
}

/// `size` halved `level` times, rounding up: ⌈s / 2^level⌉, at least 1.
fn halved(size: [usize; 2], level: usize) -> [usize; 2] {
    size.map(|s| if level >= usize::BITS as usize { 1 } else { s.div_ceil(1 << level) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_image_is_one_tile_of_one_level() {
        let g = TileGrid::new([512, 512], MAX_TILE_SIDE).unwrap();
        assert_eq!((g.levels(), g.tiles(0)), (1, [1, 1]));
        let only = TileId { level: 0, col: 0, row: 0 };
        assert_eq!(g.tile_box(only), PixelBox { origin: [0, 0], size: [512, 512] });
        assert_eq!(g.footprint(only), [[0.0, 512.0], [0.0, 512.0]]);
        assert_eq!(g.tile_bytes(only), 512 * 512 * 4);
        assert!(TileGrid::new([0, 5], 8).is_none() && TileGrid::new([5, 5], 0).is_none());
    }

    #[test]
    fn a_wide_image_halves_until_it_fits() {
        // 17000 → 8500 → 4250 → 2125 → 1063 (⌈2125/2⌉); 600 → 300 → 150 → 75 → 38.
        let g = TileGrid::new([17000, 600], 2048).unwrap();
        assert_eq!(g.levels(), 5);
        assert_eq!(g.level_size(4), [1063, 38]);
        assert_eq!(g.tiles(0), [9, 1], "⌈17000 / 2048⌉ = 9");
        let last = TileId { level: 0, col: 8, row: 0 };
        assert_eq!(g.tile_box(last), PixelBox { origin: [16384, 0], size: [616, 600] });
        assert_eq!(g.all_tiles(0).count(), 9);
        let total: usize = g.all_tiles(0).map(|t| g.tile_bytes(t)).sum();
        assert_eq!(total, 17000 * 600 * 4, "the tiles of a level cover it exactly once");
    }

    #[test]
    fn a_coarse_levels_last_pixel_is_cut_at_the_image_edge() {
        // 5 pixels wide, tiles of 2: level 1 is 3 wide (pixels 0-1, 2-3, 4), level 2 is 2 wide.
        let g = TileGrid::new([5, 1], 2).unwrap();
        assert_eq!((g.levels(), g.level_size(1), g.level_size(2)), (3, [3, 1], [2, 1]));
        let t = TileId { level: 1, col: 1, row: 0 };
        assert_eq!(g.tile_box(t).size, [1, 1]);
        assert_eq!(g.texel_span(t)[0], [4.0, 6.0], "its one texel stands for pixels 4 and 5");
        assert_eq!(g.footprint(t)[0], [4.0, 5.0], "but pixel 5 is past the edge");
    }

    #[test]
    fn a_one_pixel_wide_strip_of_100000_fits_in_seven_levels() {
        // 100000 / 2^6 = 1562.5 → 1563 ≤ 2048; 100000 / 2^5 = 3125 > 2048.
        let g = TileGrid::new([1, 100_000], 2048).unwrap();
        assert_eq!((g.levels(), g.level_size(6)), (7, [1, 1563]));
        assert_eq!(g.tiles(0), [1, 49]);
    }
}

//! What a view of a tiled image draws: the level (the coarsest with at least one texel per
//! physical screen pixel, so minification stays under 2:1, as mipmap level selection does), the
//! tiles of that level it sees, where each goes on screen and which part of its texture shows
//! there, and which resident tiles to let go of when texture memory runs over a budget.

use super::grid::{TileGrid, TileId};
use super::placement::{Placement, ScreenRect};

/// The level to draw at when one image pixel covers `physical_per_pixel` physical screen pixels:
/// ⌊log2(1 / s)⌋, so a texel of that level covers between ½ and 1 physical pixels; 0 when zoomed
/// in (s ≥ 1), and never past the grid's coarsest level.
pub fn level_for(grid: &TileGrid, physical_per_pixel: f64) -> usize {
    if physical_per_pixel >= 1.0 {
        return 0;
    }
    if physical_per_pixel.is_nan() || physical_per_pixel <= 0.0 {
        return grid.coarsest(); // NaN or no size: the cheapest level
    }
    let level = (1.0 / physical_per_pixel).log2().floor();
    (level as usize).min(grid.coarsest())
}

/// The tiles of `level` that overlap `visible` (image pixel units, as [`Placement::visible`]
/// gives), row by row.
pub fn visible_tiles(grid: &TileGrid, level: usize, visible: ScreenRect) -> Vec<TileId> {
    let span = (grid.side() as f64) * (1u64 << level.min(63)) as f64;
    let [cols, rows] = grid.tiles(level);
    let range = |i: usize, count: usize| {
        let first = (visible.min[i] / span).floor().max(0.0) as usize;
        let end = ((visible.max[i] / span).ceil().max(0.0) as usize).min(count);
        first.min(end)..end
    };
    let (cols, rows) = (range(0, cols), range(1, rows));
    rows.flat_map(|row| cols.clone().map(move |col| TileId { level, col, row })).collect()
}

/// One textured rectangle: where on screen, and which part of the tile's texture (0 to 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TileDraw {
    /// The tile whose texture is drawn.
    pub tile: TileId,
    /// Where, in screen points.
    pub screen: ScreenRect,
    /// Which part of the texture, in texture coordinates.
    pub uv: ScreenRect,
}

/// Tile `id` drawn with `placement`, cut to `clip` (the view, or the part a finer tile would
/// have covered); `None` when nothing of it is inside. Cutting keeps every vertex on screen, so
/// f32 vertex coordinates stay exact whatever the zoom.
pub fn draw(grid: &TileGrid, placement: &Placement, id: TileId, clip: ScreenRect) -> Option<TileDraw> {
    let [fx, fy] = grid.footprint(id);
    let on_screen = ScreenRect { min: placement.to_screen([fx[0], fy[0]]), max: placement.to_screen([fx[1], fy[1]]) };
    let screen = on_screen.intersect(&clip)?;
    let texels = grid.texel_span(id);
    let uv_of = |p: [f64; 2]| {
        let q = placement.to_image(p);
        [0, 1].map(|i| (q[i] - texels[i][0]) / (texels[i][1] - texels[i][0]))
    };
    Some(TileDraw { tile: id, screen, uv: ScreenRect { min: uv_of(screen.min), max: uv_of(screen.max) } })
}

/// Where tile `id` would be drawn, shown from the coarsest level instead (its texture not
/// uploaded yet): the coarsest tiles' parts inside the tile's footprint and `view`.
pub fn fallback(grid: &TileGrid, placement: &Placement, id: TileId, view: ScreenRect) -> Vec<TileDraw> {
    let [fx, fy] = grid.footprint(id);
    let footprint = ScreenRect { min: placement.to_screen([fx[0], fy[0]]), max: placement.to_screen([fx[1], fy[1]]) };
    let Some(clip) = footprint.intersect(&view) else { return Vec::new() };
    grid.all_tiles(grid.coarsest()).filter_map(|coarse| draw(grid, placement, coarse, clip)).collect()
}

/// A tile holding texture memory: when it was last drawn (a frame counter) and its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resident {
    /// The tile.
    pub tile: TileId,
    /// The last frame it was drawn in.
    pub used: u64,
    /// Its texture's bytes.
    pub bytes: usize,
}

/// The tiles to free so the rest fit in `budget` bytes: least recently drawn first, never one
/// drawn in frame `now` (what is on screen stays, even over budget).
pub fn evictions(resident: &[Resident], now: u64, budget: usize) -> Vec<TileId> {
    let mut total: usize = resident.iter().map(|r| r.bytes).sum();
    let mut old: Vec<&Resident> = resident.iter().filter(|r| r.used < now).collect();
    old.sort_by_key(|r| (r.used, r.tile));
    let mut freed = Vec::new();
    for r in old {
        if total <= budget {
            break;
        }
        total -= r.bytes;
        freed.push(r.tile);
    }
    freed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::render::tiling::grid::MAX_TILE_SIDE;

    fn huge() -> TileGrid {
        TileGrid::new([20000, 20000], MAX_TILE_SIDE).unwrap()
    }

    fn view() -> ScreenRect {
        ScreenRect { min: [0.0, 0.0], max: [700.0, 700.0] }
    }

    /// Texture bytes of what a view of `grid` with `placement` at 1 physical pixel per point draws.
    fn drawn_bytes(grid: &TileGrid, placement: &Placement) -> usize {
        let level = level_for(grid, placement.scale);
        let seen = placement.visible(view()).unwrap();
        visible_tiles(grid, level, seen).iter().map(|t| grid.tile_bytes(*t)).sum()
    }

    #[test]
    fn the_level_gives_at_least_one_texel_per_screen_pixel() {
        let g = huge(); // levels 0..=4 (20000 → 1250)
        assert_eq!(level_for(&g, 2.0), 0);
        assert_eq!(level_for(&g, 1.0), 0);
        assert_eq!(level_for(&g, 0.5), 1);
        assert_eq!(level_for(&g, 0.26), 1, "1/0.26 = 3.8 → ⌊log2⌋ = 1");
        assert_eq!(level_for(&g, 0.25), 2);
        assert_eq!(level_for(&g, 0.001), 4, "never past the coarsest");
        assert_eq!(level_for(&g, f64::NAN), 4);
    }

    #[test]
    fn a_fitted_20000_square_draws_a_few_mebibytes_not_1_6_gigabytes() {
        // Fit in 700×700: 0.035 points per pixel → level 4 (1/0.035 = 28.6, ⌊log2⌋ = 4), one
        // 1250² tile: 6.25 MB.
        let g = huge();
        let fit = Placement::fit(view(), g.size());
        assert_eq!(level_for(&g, fit.scale), 4);
        assert_eq!(drawn_bytes(&g, &fit), 1250 * 1250 * 4);
    }

    #[test]
    fn at_one_to_one_only_the_tiles_under_the_view_are_drawn() {
        // 1 point per pixel, view over pixels 10000..10700: the tiles of column and row
        // 10000/2048 = 4 and 10700/2048 = 5, i.e. 2×2 tiles of 2048².
        let g = huge();
        let p = Placement { min: [-10000.0, -10000.0], scale: 1.0, size: g.size() };
        let seen = p.visible(view()).unwrap();
        let tiles = visible_tiles(&g, 0, seen);
        let at = |col, row| TileId { level: 0, col, row };
        assert_eq!(tiles, vec![at(4, 4), at(5, 4), at(4, 5), at(5, 5)]);
        assert_eq!(drawn_bytes(&g, &p), 4 * 2048 * 2048 * 4);
    }

    #[test]
    fn drawn_bytes_stay_bounded_at_every_zoom() {
        // Whatever the zoom, a 700-point view sees at most (2·700 + 2048)² texels at its level
        // (each texel covers at least ½ pixel, plus one tile of slack each side): 47 MB.
        let g = huge();
        let bound = (2 * 700 + 2 * MAX_TILE_SIDE).pow(2) * 4;
        for step in 0..40 {
            let scale = 0.03 * 1.25f64.powi(step);
            let p = Placement { min: [-3000.0 * scale, -7000.0 * scale], scale, size: g.size() };
            assert!(drawn_bytes(&g, &p) <= bound, "scale {scale}: {} bytes", drawn_bytes(&g, &p));
        }
    }

    #[test]
    fn a_tile_is_cut_to_the_view_and_its_texture_coordinates_follow() {
        // Tiles of 4 pixels, 2 points per pixel, image at x = 0: tile 1 covers pixels 4..8,
        // points 8..16; a view starting at point 12 shows its right half.
        let g = TileGrid::new([8, 4], 4).unwrap();
        let p = Placement { min: [0.0, 0.0], scale: 2.0, size: [8, 4] };
        let clip = ScreenRect { min: [12.0, 0.0], max: [100.0, 100.0] };
        let d = draw(&g, &p, TileId { level: 0, col: 1, row: 0 }, clip).unwrap();
        assert_eq!((d.screen.min, d.screen.max), ([12.0, 0.0], [16.0, 8.0]));
        assert_eq!((d.uv.min, d.uv.max), ([0.5, 0.0], [1.0, 1.0]));
        assert_eq!(draw(&g, &p, TileId { level: 0, col: 0, row: 0 }, clip), None, "tile 0 is left of the view");
    }

    #[test]
    fn an_odd_coarse_level_shows_only_the_image_part_of_its_last_texel() {
        // 5×1 image, level 2 is 2×1 texels for pixels 0-3 and 4-7 across, rows 0-3 down; only
        // column 4 and row 0 exist, so the texture is drawn up to u = 5/8, v = 1/4 over the
        // image's 5×1 points.
        let g = TileGrid::new([5, 1], 2).unwrap();
        let p = Placement { min: [0.0, 0.0], scale: 1.0, size: [5, 1] };
        let big = ScreenRect { min: [-1e9, -1e9], max: [1e9, 1e9] };
        let d = draw(&g, &p, TileId { level: 2, col: 0, row: 0 }, big).unwrap();
        assert_eq!((d.screen.max, d.uv.max), ([5.0, 1.0], [5.0 / 8.0, 0.25]));
    }

    #[test]
    fn a_missing_tile_is_covered_from_the_coarsest_level() {
        // 8×4 in tiles of 4: level 1 (4×2) is the coarsest. Tile (1, 0) of level 0 is pixels
        // 4..8: the right half of the coarse texture.
        let g = TileGrid::new([8, 4], 4).unwrap();
        let p = Placement { min: [0.0, 0.0], scale: 1.0, size: [8, 4] };
        let view = ScreenRect { min: [0.0, 0.0], max: [100.0, 100.0] };
        let f = fallback(&g, &p, TileId { level: 0, col: 1, row: 0 }, view);
        assert_eq!(f.len(), 1);
        assert_eq!(f[0].tile, TileId { level: 1, col: 0, row: 0 });
        assert_eq!((f[0].screen.min, f[0].screen.max), ([4.0, 0.0], [8.0, 4.0]));
        assert_eq!((f[0].uv.min, f[0].uv.max), ([0.5, 0.0], [1.0, 1.0]));
    }

    #[test]
    fn eviction_frees_the_least_recently_drawn_until_under_budget() {
        let t = |col| TileId { level: 0, col, row: 0 };
        let resident = [
            Resident { tile: t(0), used: 5, bytes: 10 },
            Resident { tile: t(1), used: 2, bytes: 10 },
            Resident { tile: t(2), used: 3, bytes: 10 },
            Resident { tile: t(3), used: 5, bytes: 10 },
        ];
        assert_eq!(evictions(&resident, 5, 40), Vec::<TileId>::new());
        assert_eq!(evictions(&resident, 5, 25), vec![t(1), t(2)], "oldest first");
        assert_eq!(evictions(&resident, 5, 0), vec![t(1), t(2)], "the frame's own tiles stay");
    }
}

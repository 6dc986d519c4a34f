//! An image texture of any size: the pixels come from a [`TileSource`] (the image and its
//! halvings), and only the tiles a view draws are uploaded, each no larger than the GPU allows
//! (see `core::tiling`). An image that fits one tile is one texture, as before tiling.
//!
//! Written from two threads: by the conversion worker for every update of an image already on
//! screen (a slider move reaches the texture without waiting for the UI thread to finish
//! painting its current frame), and by the UI thread for the first frame of a new image,
//! together with fitting the view to it. Each write carries its job id and an older frame never
//! replaces a newer one, so whoever writes last, the texture holds the newest frame. A write
//! uploads again the tiles the last frame drew (so the next frame shows the new pixels
//! everywhere at once), and an image of one tile at once; it frees the others. Drawing uploads
//! what is missing, a few tiles a frame, showing the coarsest level in their place meanwhile.
//!
//! On the GPU path the texture holds an [`XyzPyramid`] instead, drawn by the display shader's
//! paint callback ([`XyzView`]) with the settings' uniform: a settings change sets the uniform
//! ([`ImageTexture::set_uniforms`]) and uploads nothing; the renderer keeps the XYZ tiles.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use egui::{Color32, Pos2, Rect, TextureHandle, TextureOptions};

use super::gpu::image_view::XyzView;
use super::gpu::uniforms::Uniforms;
use super::tile_source::TileSource;
use crate::core::render::tiling::grid::{TileId, MAX_TILE_SIDE};
use crate::core::render::tiling::placement::{Placement, ScreenRect};
use crate::core::render::tiling::plan::{self, Resident, TileDraw};
use crate::core::render::tiling::xyz_pyramid::XyzPyramid;

/// Colour of pixels whose XYZ is not finite (NaN/∞ input): magenta, never a plausible colour.
pub const NONFINITE_MARKER: [u8; 3] = [255, 0, 255];

/// Sampling of the image's tiles: nearest when zoomed in (pixels stay visible), linear when
/// zoomed out (the level drawn has 1 to 2 texels a screen pixel).
pub const IMAGE_SAMPLING: TextureOptions = TextureOptions {
    magnification: egui::TextureFilter::Nearest,
    minification: egui::TextureFilter::Linear,
    wrap_mode: egui::TextureWrapMode::ClampToEdge,
    mipmap_mode: None,
};

/// Texture memory kept for tiles off screen (recently drawn ones, for panning back): what is on
/// screen stays whatever its size, the rest is freed least recently drawn first above this.
pub const TEXTURE_BUDGET_BYTES: usize = 256 << 20;

/// New tiles uploaded per painted frame at most (16 MiB each at most): a zoom into a huge image
/// refines over a few frames instead of stalling one.
const UPLOADS_PER_FRAME: usize = 4;

/// A tiled texture and the id of the job whose pixels it holds.
pub struct ImageTexture {
    ctx: egui::Context,
    name: &'static str,
    tile_side: usize,
    state: Mutex<State>,
}

/// What the lock guards.
#[derive(Default)]
struct State {
    /// The job whose pixels `source` holds (0: none yet).
    id: u64,
    source: Option<Arc<dyn TileSource>>,
    resident: HashMap<TileId, Tile>,
    /// Painted frames so far.
    frame: u64,
    /// The tiles the last painted frame drew.
    drawn: Vec<TileId>,
    /// On the GPU path: the XYZ the shader draws, instead of `source`.
    xyz: Option<GpuSource>,
    /// Tiles of RGBA pixels uploaded so far (set or loaded).
    uploads: u64,
}

/// The GPU path's image: the XYZ pyramid, the settings' uniform, and when it changed.
struct GpuSource {
    pyramid: Arc<XyzPyramid>,
    uniforms: Option<Uniforms>,
    /// The frame that first paints the newest uniform (the next one when it was set).
    changed_at: u64,
    /// Painted frames from the newest change to the first frame that drew it, once drawn.
    painted_after: Option<u64>,
}

/// An uploaded tile.
struct Tile {
    handle: TextureHandle,
    used: u64,
    bytes: usize,
}

impl ImageTexture {
    /// An empty texture named `name` whose tiles are at most `max_side` texels a side (the GPU's
    /// limit) and at most [`MAX_TILE_SIDE`].
    pub fn new(ctx: &egui::Context, name: &'static str, max_side: usize) -> Arc<Self> {
        let tile_side = max_side.clamp(1, MAX_TILE_SIDE);
        Arc::new(Self { ctx: ctx.clone(), name, tile_side, state: Mutex::default() })
    }

    /// The side of the tiles, for building a source of this texture.
    pub fn tile_side(&self) -> usize {
        self.tile_side
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The full-resolution size of the image held, if any.
    pub fn size(&self) -> Option<[usize; 2]> {
        let state = self.lock();
        match &state.xyz {
            Some(gpu) => Some(gpu.pyramid.grid().size()),
            None => state.source.as_ref().map(|s| s.grid().size()),
        }
    }

    /// Shows the XYZ pyramid of job `id` through the display shader, unless a newer job's pixels
    /// are already there; says whether it did. The RGBA tiles are freed. The shader draws it once
    /// [`Self::set_uniforms`] gave the settings.
    pub fn set_xyz_if_newer(&self, id: u64, pyramid: Arc<XyzPyramid>) -> bool {
        let mut state = self.lock();
        if id <= state.id {
            return false;
        }
        let uniforms = state.xyz.as_ref().and_then(|gpu| gpu.uniforms);
        let changed_at = state.frame + 1;
        state.xyz = Some(GpuSource { pyramid, uniforms, changed_at, painted_after: None });
        state.source = None;
        state.resident.clear();
        state.drawn.clear();
        state.id = id;
        drop(state);
        self.ctx.request_repaint();
        true
    }

    /// The settings the shader draws the XYZ pyramid with (the one thing a k, gamut, primaries,
    /// transfer or exposure change sets); nothing happens without a pyramid. Repaints on a change.
    pub fn set_uniforms(&self, uniforms: Uniforms) {
        let mut state = self.lock();
        let next = state.frame + 1;
        let Some(gpu) = state.xyz.as_mut().filter(|gpu| gpu.uniforms != Some(uniforms)) else { return };
        gpu.uniforms = Some(uniforms);
        gpu.changed_at = next;
        gpu.painted_after = None;
        drop(state);
        self.ctx.request_repaint();
    }

    /// Whether the image is drawn by the display shader, and after how many painted frames the
    /// newest settings were on screen (`None` until they were).
    pub fn on_gpu(&self) -> Option<Option<u64>> {
        self.lock().xyz.as_ref().map(|gpu| gpu.painted_after)
    }

    /// Tiles of RGBA pixels uploaded so far (the GPU path uploads none; its XYZ tiles are
    /// counted by `GpuImages::uploads`).
    pub fn uploads(&self) -> u64 {
        self.lock().uploads
    }

    /// Sets the pixels of job `id` unless a newer job's are already there; says whether it did.
    /// A source whose tile side is not this texture's is refused (it could not be drawn).
    pub fn set_if_newer(&self, id: u64, source: Arc<dyn TileSource>) -> bool {
        if source.grid().side() != self.tile_side {
            return false;
        }
        let mut state = self.lock();
        if id <= state.id {
            return false;
        }
        let same_grid = state.source.as_ref().is_some_and(|s| s.grid() == source.grid());
        let State { resident, drawn, uploads, .. } = &mut *state;
        if same_grid {
            // The tiles on screen get the new pixels now; the rest are freed, not refreshed.
            resident.retain(|id, _| drawn.contains(id));
            for (id, tile) in resident.iter_mut() {
                tile.handle.set(source.tile(*id), IMAGE_SAMPLING);
            }
            *uploads += resident.len() as u64;
        } else {
            resident.clear();
            drawn.clear();
        }
        // An image of one tile is uploaded now, by whoever sets it, as before tiling.
        let only = TileId { level: 0, col: 0, row: 0 };
        if source.grid().levels() == 1 {
            self.upload(&mut state, &*source, only);
        }
        state.source = Some(source);
        state.xyz = None;
        state.id = id;
        drop(state);
        // Paint the new pixels now, not when the worker's reply (after its histograms) wakes the UI.
        self.ctx.request_repaint();
        true
    }

    /// Sets new pixels whatever job they belong to (for overlays, which have no job id).
    pub fn set(&self, source: Arc<dyn TileSource>) {
        let next = self.lock().id + 1;
        self.set_if_newer(next, source);
    }

    /// Forgets the image and frees its textures.
    pub fn clear(&self) {
        let mut state = self.lock();
        state.source = None;
        state.xyz = None;
        state.resident.clear();
        state.drawn.clear();
    }

    /// Texture memory held now, in bytes.
    pub fn texture_bytes(&self) -> usize {
        self.lock().resident.values().map(|t| t.bytes).sum()
    }

    /// Draws the image placed at `placement` into `painter`'s clip rectangle, tinted by `tint`.
    pub fn paint(&self, painter: &egui::Painter, placement: &Placement, tint: Color32) {
        let mut state = self.lock();
        if state.xyz.is_some() {
            return paint_xyz(&mut state, painter, placement);
        }
        let Some(source) = state.source.clone() else { return };
        let grid = *source.grid();
        state.frame += 1;
        let now = state.frame;
        let clip = painter.clip_rect();
        let view =
            ScreenRect { min: [clip.min.x, clip.min.y].map(f64::from), max: [clip.max.x, clip.max.y].map(f64::from) };
        let level = plan::level_for(&grid, placement.scale * f64::from(painter.pixels_per_point()));
        let seen = placement.visible(view).map(|v| plan::visible_tiles(&grid, level, v)).unwrap_or_default();
        let mut uploads = UPLOADS_PER_FRAME;
        let mut waiting = false;
        let mut draws = Vec::new();
        for &id in &seen {
            let resident = state.resident.contains_key(&id);
            if resident || uploads > 0 {
                if !resident {
                    uploads -= 1;
                    self.upload(&mut state, &*source, id);
                }
                draws.extend(plan::draw(&grid, placement, id, view));
            } else {
                waiting = true;
                for coarse in grid.all_tiles(grid.coarsest()) {
                    self.upload(&mut state, &*source, coarse); // no-op once resident
                }
                draws.extend(plan::fallback(&grid, placement, id, view));
            }
        }
        for d in &draws {
            if let Some(tile) = state.resident.get_mut(&d.tile) {
                tile.used = now;
                painter.image(tile.handle.id(), rect(d), uv(d), tint);
            }
        }
        state.drawn = draws.iter().map(|d| d.tile).collect();
        self.evict(&mut state, now);
        if waiting {
            self.ctx.request_repaint();
        }
    }

    /// Uploads tile `id` unless it is resident.
    fn upload(&self, state: &mut State, source: &dyn TileSource, id: TileId) {
        if state.resident.contains_key(&id) {
            return;
        }
        let bytes = source.grid().tile_bytes(id);
        let name = format!("{} tile {}/{},{}", self.name, id.level, id.col, id.row);
        let handle = self.ctx.load_texture(name, source.tile(id), IMAGE_SAMPLING);
        state.resident.insert(id, Tile { handle, used: 0, bytes });
        state.uploads += 1;
    }

    /// Frees tiles off screen while over [`TEXTURE_BUDGET_BYTES`].
    fn evict(&self, state: &mut State, now: u64) {
        let resident: Vec<Resident> =
            state.resident.iter().map(|(id, t)| Resident { tile: *id, used: t.used, bytes: t.bytes }).collect();
        for id in plan::evictions(&resident, now, TEXTURE_BUDGET_BYTES) {
            state.resident.remove(&id);
        }
    }
}

impl std::fmt::Debug for ImageTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImageTexture")
            .field("name", &self.name)
            .field("tile_side", &self.tile_side)
            .finish_non_exhaustive()
    }
}

/// The GPU path's frame: the tiles the view sees at the level `plan` picks, as one paint callback
/// (the renderer uploads a tile the first time it is drawn and keeps it, `gpu::image_view`).
fn paint_xyz(state: &mut State, painter: &egui::Painter, placement: &Placement) {
    state.frame += 1;
    let now = state.frame;
    let Some(gpu) = state.xyz.as_mut() else { return };
    let Some(uniforms) = gpu.uniforms else { return };
    let grid = *gpu.pyramid.grid();
    let clip = painter.clip_rect();
    let view =
        ScreenRect { min: [clip.min.x, clip.min.y].map(f64::from), max: [clip.max.x, clip.max.y].map(f64::from) };
    let level = plan::level_for(&grid, placement.scale * f64::from(painter.pixels_per_point()));
    let seen = placement.visible(view).map(|v| plan::visible_tiles(&grid, level, v)).unwrap_or_default();
    let draws = seen.into_iter().filter_map(|id| plan::draw(&grid, placement, id, view)).collect();
    let callback = XyzView { pyramid: Arc::clone(&gpu.pyramid), uniforms, draws };
    painter.add(eframe::egui_wgpu::Callback::new_paint_callback(clip, callback));
    if gpu.painted_after.is_none() {
        gpu.painted_after = Some(now + 1 - gpu.changed_at.min(now));
    }
}

fn rect(d: &TileDraw) -> Rect {
    Rect::from_min_max(pos(d.screen.min), pos(d.screen.max))
}

fn uv(d: &TileDraw) -> Rect {
    Rect::from_min_max(pos(d.uv.min), pos(d.uv.max))
}

fn pos(p: [f64; 2]) -> Pos2 {
    Pos2::new(p[0] as f32, p[1] as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::tile_source::ImagePyramid;
    use egui::ColorImage;

    fn pyramid(w: usize, side: usize) -> Arc<dyn TileSource> {
        Arc::new(ImagePyramid::build(Arc::new(ColorImage::filled([w, 1], Color32::WHITE)), side).unwrap())
    }

    #[test]
    fn an_older_frame_never_replaces_a_newer_one() {
        let ctx = egui::Context::default();
        let texture = ImageTexture::new(&ctx, "image", 2048);
        assert!(texture.set_if_newer(2, pyramid(2, 2048)));
        assert_eq!(texture.size(), Some([2, 1]));
        assert!(!texture.set_if_newer(1, pyramid(1, 2048)), "job 1 arrives late");
        assert!(!texture.set_if_newer(2, pyramid(3, 2048)), "the same job twice");
        assert_eq!(texture.size(), Some([2, 1]));
        assert!(texture.set_if_newer(3, pyramid(4, 2048)));
        assert_eq!(texture.size(), Some([4, 1]));
        assert!(!texture.set_if_newer(4, pyramid(4, 1024)), "tiles of another side");
    }
}

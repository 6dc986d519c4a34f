//! The image view drawn by the shader: an `egui_wgpu` paint callback ([`XyzView`]) that draws
//! the tiles of an [`XyzPyramid`] a view sees, at the level `core::tiling::plan` picks, with the
//! display settings' uniform. The XYZ tiles are uploaded once per pyramid and kept in the
//! renderer's callback resources ([`GpuImages`]), each with its bind group and placement buffer
//! made at its upload; a frame with other settings writes the uniform and the tiles'
//! placements, and uploads and creates nothing. Tiles off screen are kept up to
//! [`XYZ_BUDGET_BYTES`] (least recently drawn freed first), so GPU memory is bounded by the
//! tiles the view draws plus that budget. [`GpuImages::uploads`] counts the tile uploads. A
//! tile has one placement buffer, so the image is drawn by one [`XyzView`] a frame (the
//! viewer's one image view).

use std::collections::HashMap;
use std::sync::Arc;

use eframe::egui_wgpu::{self, wgpu};

use super::display_pipeline::{DisplayPipeline, GpuTile, Placement};
use super::uniforms::Uniforms;
use super::xyz_texture::XyzTexture;
use crate::core::render::tiling::grid::TileId;
use crate::core::render::tiling::plan::TileDraw;
use crate::core::render::tiling::xyz_pyramid::XyzPyramid;

/// GPU memory kept for XYZ tiles the last frame did not draw (four 2048² `Rgba32Float` tiles):
/// panning back shows them without an upload; beyond it the least recently drawn are freed.
pub const XYZ_BUDGET_BYTES: usize = 256 << 20;

/// What the renderer keeps between frames: the pipeline for its target format and the resident
/// XYZ tiles of one pyramid.
pub struct GpuImages {
    pipeline: DisplayPipeline,
    /// The settings the pipeline's uniform holds: a frame with the same ones writes nothing.
    written: Option<Uniforms>,
    /// The pyramid whose tiles are resident (by address: a new pyramid is a new image).
    pyramid: usize,
    resident: HashMap<TileId, ResidentTile>,
    /// This frame's tiles, in drawing order.
    draws: Vec<TileId>,
    /// Frames prepared so far (the clock of [`ResidentTile::drawn`]).
    frame: u64,
    uploads: u64,
    /// Bytes kept for tiles off screen ([`XYZ_BUDGET_BYTES`] unless set).
    budget: usize,
}

/// An uploaded tile, ready to draw, and the frame that last drew it.
struct ResidentTile {
    tile: GpuTile,
    drawn: u64,
}

impl GpuImages {
    /// Builds the pipeline for `render_state`'s target format and keeps it in its callback
    /// resources, where [`XyzView`] finds it.
    pub fn install(render_state: &egui_wgpu::RenderState) {
        let pipeline = DisplayPipeline::new(&render_state.device, render_state.target_format);
        let images = GpuImages {
            pipeline,
            written: None,
            pyramid: 0,
            resident: HashMap::new(),
            draws: Vec::new(),
            frame: 0,
            uploads: 0,
            budget: XYZ_BUDGET_BYTES,
        };
        render_state.renderer.write().callback_resources.insert(images);
    }

    /// XYZ tiles uploaded so far (a k change adds none).
    pub fn uploads(&self) -> u64 {
        self.uploads
    }

    /// Keeps at most `bytes` of tiles off screen from the next upload on (tests: 0 keeps only
    /// what the view draws).
    pub fn set_budget(&mut self, bytes: usize) {
        self.budget = bytes;
    }

    /// GPU bytes of the resident XYZ tiles.
    pub fn resident_bytes(&self) -> usize {
        self.resident.values().map(|r| r.tile.bytes()).sum()
    }

    /// Tile `id` of `pyramid`, uploaded (with its bind group) unless it is resident, marked drawn.
    fn resident_tile(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pyramid: &XyzPyramid,
        id: TileId,
    ) -> &mut GpuTile {
        let frame = self.frame;
        let resident = self.resident.entry(id).or_insert_with(|| {
            let size = pyramid.grid().tile_box(id).size.map(|v| v as u32);
            let texture = XyzTexture::upload(device, queue, size, &pyramid.tile(id));
            self.uploads += 1;
            ResidentTile { tile: self.pipeline.tile(device, &texture), drawn: frame }
        });
        resident.drawn = frame;
        &mut resident.tile
    }

    /// Frees the least recently drawn tiles not drawn this frame while those exceed the budget.
    fn evict(&mut self) {
        let mut off_screen: Vec<(u64, TileId, usize)> = (self.resident.iter())
            .filter(|(_, r)| r.drawn != self.frame)
            .map(|(id, r)| (r.drawn, *id, r.tile.bytes()))
            .collect();
        let mut kept: usize = off_screen.iter().map(|t| t.2).sum();
        off_screen.sort_unstable_by_key(|t| t.0);
        for (_, id, bytes) in off_screen {
            if kept <= self.budget {
                break;
            }
            self.resident.remove(&id);
            kept -= bytes;
        }
    }
}

/// One frame of the image view: the pyramid, the settings and the tiles to draw, in points.
pub struct XyzView {
    /// The image's XYZ and halvings.
    pub pyramid: Arc<XyzPyramid>,
    /// The display settings as the shader reads them.
    pub uniforms: Uniforms,
    /// The tiles and where (`core::tiling::plan::draw`).
    pub draws: Vec<TileDraw>,
}

impl XyzView {
    /// Where draw `d` lies on a target of `screen` pixels at `ppp` pixels per point.
    fn placement(&self, d: &TileDraw, screen: [u32; 2], ppp: f32) -> Placement {
        let size = self.pyramid.grid().tile_box(d.tile).size.map(|v| v as f64);
        let ppp = f64::from(ppp);
        let (min, max) = (d.screen.min.map(|v| v * ppp), d.screen.max.map(|v| v * ppp));
        let per_pixel: [f64; 2] = [0, 1].map(|i| (d.uv.max[i] - d.uv.min[i]) * size[i] / (max[i] - min[i]));
        let origin = [0, 1].map(|i| (min[i] - d.uv.min[i] * size[i] / per_pixel[i]) as f32);
        let first = self.pyramid.grid().tile_box(d.tile).origin.map(|v| v as u32);
        Placement {
            rect: [min[0], min[1], max[0], max[1]].map(|v| v as f32),
            target: screen.map(|v| v as f32),
            origin,
            texels_per_pixel: per_pixel.map(|v| v as f32),
            first,
            level: d.tile.level as u32,
        }
    }
}

impl egui_wgpu::CallbackTrait for XyzView {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(images) = resources.get_mut::<GpuImages>() else { return Vec::new() };
        let id = Arc::as_ptr(&self.pyramid) as usize;
        if images.pyramid != id {
            images.resident.clear();
            images.pyramid = id;
        }
        images.frame += 1;
        if images.written != Some(self.uniforms) {
            images.pipeline.write_settings(queue, &self.uniforms);
            images.written = Some(self.uniforms);
        }
        images.draws.clear();
        let uploads = images.uploads;
        for d in &self.draws {
            let placement = self.placement(d, screen.size_in_pixels, screen.pixels_per_point);
            images.resident_tile(device, queue, &self.pyramid, d.tile).place(queue, &placement);
            images.draws.push(d.tile);
        }
        if images.uploads != uploads {
            images.evict(); // only an upload adds memory
        }
        Vec::new()
    }

    fn paint(
        &self,
        info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(images) = resources.get::<GpuImages>() else { return };
        let [w, h] = info.screen_size_px.map(|v| v as f32);
        // The placements are in whole-target pixels; egui's scissor keeps the clip rectangle.
        pass.set_viewport(0.0, 0.0, w, h, 0.0, 1.0);
        let tiles = images.draws.iter().filter_map(|id| images.resident.get(id)).map(|r| &r.tile);
        images.pipeline.draw(pass, tiles);
    }
}

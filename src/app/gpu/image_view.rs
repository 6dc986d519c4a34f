//! The image view drawn by the shader: an `egui_wgpu` paint callback ([`XyzView`]) that draws
//! the tiles of an [`XyzPyramid`] a view sees, at the level `core::tiling::plan` picks, with the
//! display settings' uniform. The XYZ tiles are uploaded once per pyramid and kept in the
//! renderer's callback resources ([`GpuImages`]); a frame with other settings writes the uniform
//! and the tiles' placements, and uploads nothing. [`GpuImages::uploads`] counts the tile uploads.

use std::collections::HashMap;
use std::sync::Arc;

use eframe::egui_wgpu::{self, wgpu};

use super::display_pipeline::{DisplayPipeline, GpuTile, Placement};
use super::tables::Tables;
use super::uniforms::Uniforms;
use super::xyz_texture::XyzTexture;
use crate::core::render::tiling::grid::TileId;
use crate::core::render::tiling::plan::TileDraw;
use crate::core::render::tiling::xyz_pyramid::XyzPyramid;

/// What the renderer keeps between frames: the pipeline for its target format and the resident
/// XYZ tiles of one pyramid.
pub struct GpuImages {
    pipeline: DisplayPipeline,
    /// The pyramid whose tiles are resident (by address: a new pyramid is a new image).
    pyramid: usize,
    resident: HashMap<TileId, XyzTexture>,
    /// This frame's draws: a bind group each, with its own placement.
    draws: Vec<GpuTile>,
    uploads: u64,
}

impl GpuImages {
    /// Builds the pipeline for `render_state`'s target format and keeps it in its callback
    /// resources, where [`XyzView`] finds it.
    pub fn install(render_state: &egui_wgpu::RenderState) {
        let tables = Tables::upload(&render_state.device, &render_state.queue);
        let pipeline = DisplayPipeline::new(&render_state.device, render_state.target_format, &tables);
        let images = GpuImages { pipeline, pyramid: 0, resident: HashMap::new(), draws: Vec::new(), uploads: 0 };
        render_state.renderer.write().callback_resources.insert(images);
    }

    /// XYZ tiles uploaded so far (a k change adds none).
    pub fn uploads(&self) -> u64 {
        self.uploads
    }

    /// Uploads tile `id` of `pyramid` unless it is resident.
    fn resident_tile(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, pyramid: &XyzPyramid, id: TileId) {
        if self.resident.contains_key(&id) {
            return;
        }
        let size = pyramid.grid().tile_box(id).size.map(|v| v as u32);
        self.resident.insert(id, XyzTexture::upload(device, queue, size, &pyramid.tile(id)));
        self.uploads += 1;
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
        images.pipeline.write_settings(queue, &self.uniforms);
        images.draws.clear();
        for d in &self.draws {
            images.resident_tile(device, queue, &self.pyramid, d.tile);
            let Some(texture) = images.resident.get(&d.tile) else { continue };
            let tile = images.pipeline.tile(device, texture);
            tile.place(queue, &self.placement(d, screen.size_in_pixels, screen.pixels_per_point));
            images.draws.push(tile);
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
        images.pipeline.draw(pass, &images.draws);
    }
}

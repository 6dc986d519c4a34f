//! A whole XYZ image through the shader into a texture of its size, read back: what the
//! window shows at 1:1, for the tests against `core::display` and for the benches. The image is
//! one tile, so it must fit one texture.

use std::sync::mpsc;
use std::time::Duration;

use eframe::wgpu;
use thiserror::Error;

use super::display_pipeline::{DisplayPipeline, Placement};
use super::uniforms::Uniforms;
use super::xyz_texture::XyzTexture;
use crate::core::spectral::image::XyzImage;

/// How long a read-back waits for the device (a software rasteriser is slow on big images).
const WAIT: Duration = Duration::from_secs(120);

/// Why an offscreen render gave no pixels.
#[derive(Debug, Error)]
pub enum OffscreenError {
    /// The image is larger than one texture of this device.
    #[error("a {width}×{height} image does not fit one texture of this GPU (at most {max} a side)")]
    TooLarge {
        /// Image width.
        width: usize,
        /// Image height.
        height: usize,
        /// The device's largest texture side.
        max: u32,
    },
    /// The device did not finish or could not map the read-back buffer.
    #[error("reading the rendered image back failed: {0}")]
    ReadBack(String),
}

/// Renders `xyz` with `uniforms` through `pipeline` into a `format` texture (the pipeline's) and
/// returns its texels, row-major, tightly packed (4 bytes a pixel for `Rgba8Unorm`, 16 for
/// `Rgba32Float`).
pub fn render(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pipeline: &DisplayPipeline,
    format: wgpu::TextureFormat,
    uniforms: &Uniforms,
    xyz: &XyzImage,
) -> Result<Vec<u8>, OffscreenError> {
    let max = device.limits().max_texture_dimension_2d;
    let (width, height) = (xyz.width(), xyz.height());
    if width > max as usize || height > max as usize {
        return Err(OffscreenError::TooLarge { width, height, max });
    }
    let size = [width as u32, height as u32];
    let mut tile = pipeline.tile(device, &XyzTexture::upload(device, queue, size, xyz.data()));
    tile.place(queue, &Placement::whole(size));
    pipeline.write_settings(queue, uniforms);
    let extent = wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 };
    let target = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen display"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = target.create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen display") });
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("offscreen display"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pipeline.draw(&mut pass, [&tile]);
    }
    read_back(device, queue, encoder, &target)
}

/// Copies `target` into a mappable buffer after the commands in `encoder`, waits, and returns its
/// rows without the copy's padding.
fn read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    target: &wgpu::Texture,
) -> Result<Vec<u8>, OffscreenError> {
    let texel = target.format().block_copy_size(None).unwrap_or(4) as usize;
    let row = target.width() as usize * texel;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
    let padded = row.div_ceil(align) * align;
    let height = target.height() as usize;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("offscreen read-back"),
        size: (padded * height) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded as u32), rows_per_image: None },
        },
        target.size(),
    );
    let submission = queue.submit([encoder.finish()]);
    let (sender, receiver) = mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| drop(sender.send(result)));
    device
        .poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: Some(WAIT) })
        .map_err(|e| OffscreenError::ReadBack(e.to_string()))?;
    receiver
        .recv_timeout(WAIT)
        .map_err(|e| OffscreenError::ReadBack(e.to_string()))?
        .map_err(|e| OffscreenError::ReadBack(e.to_string()))?;
    let mapped = buffer.slice(..).get_mapped_range().map_err(|e| OffscreenError::ReadBack(e.to_string()))?;
    Ok(mapped.chunks_exact(padded).flat_map(|r| &r[..row]).copied().collect())
}

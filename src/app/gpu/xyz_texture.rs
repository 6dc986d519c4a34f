//! XYZ on the GPU: one tile of an image (or of one of its halvings) as an `Rgba32Float` texture,
//! which every wgpu backend has and the shader reads texel by texel with `textureLoad` (a float
//! texture is not filterable without an optional feature, and needs no filter: the pyramid does
//! the minification). 16 bytes a pixel, the fourth channel unused; f32 keeps XYZ as the core has
//! it, so the shader's only error is its own f32 arithmetic.

use eframe::wgpu;

/// Bytes per texel of an XYZ tile.
pub const XYZ_TEXEL_BYTES: usize = 16;

/// An uploaded XYZ tile.
pub struct XyzTexture {
    /// Its view, for a tile bind group (`display_pipeline::DisplayPipeline::tile`).
    pub view: wgpu::TextureView,
    /// Width and height in texels.
    pub size: [u32; 2],
}

impl XyzTexture {
    /// Uploads `width` × `height` XYZ pixels, row-major (`pixels.len()` must be their number).
    pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue, [width, height]: [u32; 2], pixels: &[[f32; 3]]) -> Self {
        let bytes: Vec<u8> = pixels.iter().flat_map(|p| [p[0], p[1], p[2], 0.0]).flat_map(f32::to_le_bytes).collect();
        let (_, view) =
            float_texture(device, queue, "xyz tile", wgpu::TextureFormat::Rgba32Float, [width, height], &bytes);
        Self { view, size: [width, height] }
    }

    /// GPU bytes of a tile of `size` texels.
    pub fn bytes_for([width, height]: [u32; 2]) -> usize {
        width as usize * height as usize * XYZ_TEXEL_BYTES
    }
}

/// A sampled 2D texture of `size` texels of `format` holding `bytes` (row-major, tightly
/// packed), and its view.
pub fn float_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    format: wgpu::TextureFormat,
    [width, height]: [u32; 2],
    bytes: &[u8],
) -> (wgpu::Texture, wgpu::TextureView) {
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let texel = format.block_copy_size(None).unwrap_or(4);
    queue.write_texture(
        texture.as_image_copy(),
        bytes,
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(width * texel), rows_per_image: None },
        size,
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

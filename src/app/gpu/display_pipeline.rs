//! The render pipeline of `display.wgsl`: group 0 holds the settings uniform (one per device and
//! target format), group 1 one XYZ tile and where it lies ([`GpuTile`], made once per tile).
//! Drawing a tile is six vertices of a quad over its rectangle.

use eframe::wgpu;

use super::shader_source;
use super::uniforms::{Uniforms, SETTINGS_BYTES};
use super::xyz_texture::XyzTexture;

/// Bytes of the `Placement` struct: four vec4s.
const PLACEMENT_BYTES: usize = 64;

/// Where a tile is drawn, in the target's pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The rectangle the tile covers: left, top, right, bottom, target pixels.
    pub rect: [f32; 4],
    /// The target's width and height, pixels.
    pub target: [f32; 2],
    /// Where the tile's texel (0, 0) begins, target pixels (outside `rect` when it is cut).
    pub origin: [f32; 2],
    /// Tile texels per target pixel (the tile's texels over the rectangle's width and height).
    pub texels_per_pixel: [f32; 2],
    /// The tile's first texel in its level (for the zebra's image coordinates).
    pub first: [u32; 2],
    /// The level: its texels are 2^level image pixels a side.
    pub level: u32,
}

impl Placement {
    /// A tile of `size` texels drawn 1:1 at the top-left of a target of the same size.
    pub fn whole(size: [u32; 2]) -> Self {
        let [w, h] = size.map(|v| v as f32);
        Self {
            rect: [0.0, 0.0, w, h],
            target: [w, h],
            origin: [0.0; 2],
            texels_per_pixel: [1.0; 2],
            first: [0; 2],
            level: 0,
        }
    }

    fn bytes(&self, size: [u32; 2]) -> [u8; PLACEMENT_BYTES] {
        let [l, t, r, b] = self.rect;
        let [w, h] = self.target;
        // Target pixels to clip space: x right, y up.
        let clip = [2.0 * l / w - 1.0, 1.0 - 2.0 * t / h, 2.0 * r / w - 1.0, 1.0 - 2.0 * b / h];
        let to_texel = [self.origin[0], self.origin[1], self.texels_per_pixel[0], self.texels_per_pixel[1]];
        let tile = [size[0], size[1], self.first[0], self.first[1], self.level, 0, 0, 0];
        let mut out = [0u8; PLACEMENT_BYTES];
        let words = clip.iter().chain(&to_texel).map(|v| v.to_le_bytes());
        let words = words.chain(tile.iter().map(|v| v.to_le_bytes()));
        for (slot, word) in out.chunks_exact_mut(4).zip(words) {
            slot.copy_from_slice(&word);
        }
        out
    }
}

/// The pipeline, its settings buffer and the settings' bind group.
pub struct DisplayPipeline {
    pipeline: wgpu::RenderPipeline,
    settings: wgpu::Buffer,
    settings_group: wgpu::BindGroup,
    tile_layout: wgpu::BindGroupLayout,
}

/// One XYZ tile ready to draw: its bind group and its placement buffer.
pub struct GpuTile {
    placement: wgpu::Buffer,
    /// Where `placement` puts it: a frame that does not move it writes nothing.
    placed: Option<Placement>,
    group: wgpu::BindGroup,
    size: [u32; 2],
}

impl GpuTile {
    /// Moves the tile to `placement` (a buffer write: panning and zooming upload no pixels);
    /// where it already lies, nothing is written.
    pub fn place(&mut self, queue: &wgpu::Queue, placement: &Placement) {
        if self.placed != Some(*placement) {
            queue.write_buffer(&self.placement, 0, &placement.bytes(self.size));
            self.placed = Some(*placement);
        }
    }

    /// GPU bytes of its texture.
    pub fn bytes(&self) -> usize {
        XyzTexture::bytes_for(self.size)
    }
}

impl DisplayPipeline {
    /// The pipeline drawing into targets of `format` (`Rgba8Unorm`-like for codes, a float format
    /// for [`super::uniforms::Look::linear_output`]).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("display stages"),
            source: wgpu::ShaderSource::Wgsl(shader_source().into()),
        });
        let settings_layout = layout(device, "display settings", &[uniform_entry(0)]);
        let tile_layout = layout(device, "xyz tile", &[uniform_entry(0), texture_entry(1)]);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("display stages"),
            bind_group_layouts: &[Some(&settings_layout), Some(&tile_layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("display stages"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let settings = uniform_buffer(device, "display settings", SETTINGS_BYTES);
        let settings_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("display settings"),
            layout: &settings_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: settings.as_entire_binding() }],
        });
        Self { pipeline, settings, settings_group, tile_layout }
    }

    /// Writes the settings every tile is drawn with: the one write a k change makes.
    pub fn write_settings(&self, queue: &wgpu::Queue, uniforms: &Uniforms) {
        queue.write_buffer(&self.settings, 0, uniforms.bytes());
    }

    /// A bind group for `xyz` and its placement buffer, made once per tile and placed by
    /// [`GpuTile::place`] every frame.
    pub fn tile(&self, device: &wgpu::Device, xyz: &XyzTexture) -> GpuTile {
        let placement = uniform_buffer(device, "tile placement", PLACEMENT_BYTES);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("xyz tile"),
            layout: &self.tile_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: placement.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&xyz.view) },
            ],
        });
        GpuTile { placement, placed: None, group, size: xyz.size }
    }

    /// Draws `tiles` into `pass`.
    pub fn draw<'a>(&self, pass: &mut wgpu::RenderPass<'_>, tiles: impl IntoIterator<Item = &'a GpuTile>) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.settings_group, &[]);
        for tile in tiles {
            pass.set_bind_group(1, &tile.group, &[]);
            pass.draw(0..6, 0..1);
        }
    }
}

fn uniform_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn layout(device: &wgpu::Device, label: &str, entries: &[wgpu::BindGroupLayoutEntry]) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries })
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A float texture read with `textureLoad`: unfilterable, so `Rgba32Float` needs no feature.
fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

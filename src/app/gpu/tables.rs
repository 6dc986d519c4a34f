//! The CSS Color 4 oklch stopping-chroma tables (`colour::gamut_boundary`) of every primaries as
//! two textures the shader reads with `textureLoad`: c* and the cell's search bracket per node
//! (`Rg32Float`, [`NODES`] wide, [`HUES`] rows per primaries), and each hue column's cusp
//! (`R32Float`, [`HUES`] wide, one row per primaries). Uploaded once per device, so a change of
//! primaries or gamut uploads nothing.

use eframe::wgpu;

use super::xyz_texture::float_texture;
use crate::core::colour::colorspace::Primaries;
use crate::core::colour::gamut_boundary::{StoppingChroma, HUES, NODES};

/// The two table textures' views.
pub struct Tables {
    /// c* (r) and the bracket (g) per node.
    pub chroma: wgpu::TextureView,
    /// The cusp's lightness per hue column.
    pub cusp: wgpu::TextureView,
}

impl Tables {
    /// Builds every primaries' table (the first use in a process runs the bisections, about
    /// 0.3 s a table on one core) and uploads them.
    pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let tables: Vec<&StoppingChroma> = Primaries::ALL.iter().map(|&p| StoppingChroma::of(p)).collect();
        let mut chroma = Vec::with_capacity(tables.len() * HUES * NODES * 8);
        let mut cusp = Vec::with_capacity(tables.len() * HUES * 4);
        for table in &tables {
            let bracket = table.cell_uncertainty();
            for (c, b) in table.node_chroma().iter().zip(&bracket) {
                chroma.extend(c.to_le_bytes());
                chroma.extend(b.to_le_bytes());
            }
            cusp.extend(table.cusp_lightness().iter().flat_map(|l| l.to_le_bytes()));
        }
        let rows = (tables.len() * HUES) as u32;
        Self {
            chroma: float_texture(
                device,
                queue,
                "oklch stopping chroma",
                wgpu::TextureFormat::Rg32Float,
                [NODES as u32, rows],
                &chroma,
            )
            .1,
            cusp: float_texture(
                device,
                queue,
                "oklch cusps",
                wgpu::TextureFormat::R32Float,
                [HUES as u32, tables.len() as u32],
                &cusp,
            )
            .1,
        }
    }
}

//! Turning XYZ into pixels: the staged f64 reference render, the viewer's texture paths, the tile
//! grid of large images, the chromaticity histograms of a render, and PNG/JPEG export.

pub mod chromaticity;
pub mod display;
pub mod export;
pub mod slider;
pub mod texture;
pub mod tiling;

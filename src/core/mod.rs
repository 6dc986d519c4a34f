//! The GUI-free colour core: spectral image → CIE XYZ → tone map → RGB → gamut → code values.
//!
//! Data flow: [`input::Input`] → [`source::Source`] (seed scene, spectral cube, or colour image)
//! → XYZ (closed form, or bin weights × bands) → display stages (tone map, matrix, gamut,
//! transfer) → texture bytes or [`export`] (PNG/JPEG, atomically). [`pipeline::Pipeline`] runs
//! them and caches each stage for its own key; see docs/architecture.md.

pub mod band_folder;
pub mod band_stack;
pub mod bins;
pub mod bispectral;
pub mod choice;
pub mod chromaticity;
pub mod cmf;
pub mod colorspace;
pub mod compare;
pub mod delta_e;
pub mod display;
pub mod envi;
pub mod error_stats;
pub mod export;
pub mod exposure;
pub mod exr;
pub mod gamut;
pub mod gamut_boundary;
pub mod heatmap;
pub mod illuminant;
pub mod image;
pub mod input;
pub mod method;
pub mod multiband_tiff;
pub mod npy;
pub mod npy_stream;
pub mod oklab;
pub mod pipeline;
pub mod polarisation;
pub mod readable;
pub mod region;
pub mod scene;
pub mod slider;
pub mod source;
pub mod spectrum;
pub mod spectrum_csv;
pub mod streamed;
pub mod tabulated;
pub mod texture;
pub mod tiling;
pub mod tonemap;
pub mod transfer;
pub mod units;
pub mod watch;
pub mod xyz;

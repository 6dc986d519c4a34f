//! The GUI-free colour core: spectral image → CIE XYZ → tone map → RGB → gamut → code values.
//!
//! Data flow: [`input::Input`] → [`source::Source`] (seed scene, spectral cube, or colour image)
//! → XYZ (closed form, or bin weights × bands) → display stages (tone map, matrix, gamut,
//! transfer) → texture bytes or [`render::export`] (PNG/JPEG, atomically). [`pipeline::Pipeline`] runs
//! them and caches each stage for its own key; see docs/architecture.md.

pub mod choice;
pub mod colour;
pub mod compare;
pub mod fix;
pub mod font;
pub mod formats;
pub mod huge_pages;
pub mod input;
pub mod look;
pub mod pipeline;
pub mod readable;
pub mod render;
pub mod source;
pub mod spectral;
pub mod streamed;
pub mod watch;

//! Spectra and their integrals: bins, spectral functions, colour-matching functions,
//! illuminants, integration methods, the per-pixel XYZ kernel, the seed scene, and what is read
//! off a cube's spectra (regions, fluorescence, polarisation).

pub mod bins;
pub mod bispectral;
pub mod cmf;
pub mod cone;
pub mod illuminant;
pub mod image;
pub mod method;
pub mod polarisation;
pub mod region;
pub mod scene;
pub mod spectrum;
pub mod tabulated;
pub mod units;
pub mod xyz;

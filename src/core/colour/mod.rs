//! Colour from XYZ: the tone map and exposure, RGB spaces, OKLab, gamut handling, transfer
//! functions and colour differences.

pub mod adaptation;
pub mod colorspace;
pub mod delta_e;
pub mod dichromacy;
pub mod exposure;
pub mod gamut;
pub mod gamut_boundary;
pub mod machado;
pub mod oklab;
pub mod tonemap;
pub mod transfer;
pub mod vision;
pub mod white_balance;

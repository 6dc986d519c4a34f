//! Reading OpenEXR files: spectral (Fichet, Pacanowski, Wilkie, "An OpenEXR Layout for Spectral
//! Images", JCGT 10(3), 2021) or colour (R,G,B / X,Y,Z), with a memory guard and a
//! progress-and-cancel hook.
//!
//! The file's header is read first; a file whose declared size would need more than
//! [`ReadOptions::max_memory`] is refused before any pixel buffer is allocated. Pixels are then
//! decoded by the `exr` crate (HALF/FLOAT/UINT, every compression it supports, scanline or tiled,
//! several parts) and placed into the *display* window: pixels outside the data window are 0.
//!
//! Attribute semantics (Fichet et al. §3.2 and colour-science 0.4.7 `fichet2021.py`):
//! `spectralLayoutVersion` marks the layout, `emissiveUnits` the radiance unit (default
//! W·m⁻²·sr⁻¹·nm⁻¹), `polarisationHandedness` the Stokes convention, `lensTransmission` and
//! `cameraResponse` are spectra describing the capture. `EV` is an exposure compensation in
//! stops: the layout authors' reference implementation (afichet/spectral-exr,
//! `SpectralImage::getRGBImage`) multiplies the colour by 2^EV. This reader only reports it
//! ([`ExrInfo::ev`]) and returns the spectral data absolute, as stored; the display stage
//! applies 2^EV to XYZ before tone mapping, and `spectone xyz` writes the absolute XYZ.
//!
//! Files: [`channels`] parses band names, `read` decodes, `spectral_plan` and `colour_plan`
//! decide which channels build which image, `placer` copies channels into the display window,
//! `info` holds the header facts, [`write`] writes, and `bins_attribute` is the `spectoneBins`
//! attribute by which spectone's own files keep their exact bin limits.

mod bins_attribute;
pub mod channels;
mod colour_plan;
mod error;
mod info;
mod options;
mod placer;
mod read;
mod spectral_plan;
pub mod write;

pub use error::ExrError;
pub use info::{ChannelInfo, ExrInfo, LayoutKind, Window};
pub use options::{default_max_memory, ReadOptions};
pub use read::{read_exr, read_exr_bytes, read_exr_with_progress, ExrContent, ExrImage};

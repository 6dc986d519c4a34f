//! Reading OpenEXR files: spectral (Fichet, Pacanowski, Wilkie, "An OpenEXR Layout for Spectral
//! Images", JCGT 10(3), 2021) or colour (R,G,B / X,Y,Z / Y / Y,RY,BY), with a memory guard and a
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
//! Files: this one holds the types the others share ([`ExrImage`], [`ExrContent`], `ChannelRef`);
//! [`channels`] parses band names (what a channel means), `read` runs the steps (group layers,
//! choose the layer, check memory, decode, gather info), `spectral_plan` and `colour_plan` decide
//! which channels build which image (`colour_plan`: the colour layers, with `yca` turning
//! luminance/chroma back into RGB and `subsampled` decoding parts whose chroma is subsampled),
//! `file_bounds` checks the header's claims against the file's length before anything is
//! allocated, `placer` copies channels into the display window, `stream` integrates a file block by block
//! (and reads a region on demand) without holding its cube, `info`
//! holds the header facts, [`write`] writes (with a [`compression::OutputCompression`]), and `bins_attribute` is the `spectoneBins`
//! attribute by which spectone's own files keep their exact bin limits.

mod b44;
mod bins_attribute;
pub mod channels;
mod chunk_table;
mod colour_plan;
pub mod compression;
mod error;
mod file_bounds;
mod info;
mod options;
mod placer;
mod read;
mod scanline_blocks;
mod spectral_plan;
mod stream;
mod subsampled;
pub mod write;
mod xyz_while_reading;
mod yca;

pub use error::{AttributeProblem, BlockAt, BlockProblem, ExrError, InvalidContent, LayoutProblem, Unsupported};
pub use info::{ChannelInfo, ExrInfo, LayoutKind, Window};
pub use options::ReadOptions;
pub use read::{read_exr, read_exr_bytes, read_exr_with_progress};
pub use stream::{open_exr_stream, BlockPaths, ExrStream};
pub use xyz_while_reading::XyzFileError;

use exr::meta::header::Header;

use crate::core::spectral::bispectral::BispectralImage;
use crate::core::spectral::image::{ColourImage, SpectralImage};

/// A read OpenEXR image.
#[derive(Debug, Clone)]
pub struct ExrImage {
    /// Header facts.
    pub info: ExrInfo,
    /// The pixels.
    pub content: ExrContent,
}

/// The pixels of the chosen layer, in the display window.
#[derive(Debug, Clone)]
pub enum ExrContent {
    /// S0 radiance, plus S1–S3 when present (same bins; shown by `info`, unused for colour).
    Emissive { s0: SpectralImage, stokes: Vec<(u8, SpectralImage)> },
    /// Reflectance.
    Reflective(SpectralImage),
    /// Reflectance with fluorescent off-diagonal terms.
    Bispectral(BispectralImage),
    /// An image that already is colour, converted to XYZ.
    Colour(ColourImage),
}

/// Where a channel is: its part, and its index in that part's channel list (sorted by name, in
/// the header and in the decoded image alike). What it means is told apart, by
/// [`channels::SpectralKind`] for spectral bands and by the plan for R,G,B or X,Y,Z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ChannelRef {
    part: usize,
    channel: usize,
}

impl ChannelRef {
    /// The channel's name as the header declares it (for messages).
    fn name(&self, headers: &[Header]) -> String {
        headers
            .get(self.part)
            .and_then(|h| h.channels.list.get(self.channel))
            .map_or_else(|| format!("{} of part {}", self.channel, self.part), |c| c.name.to_string())
    }
}

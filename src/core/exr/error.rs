//! Why an OpenEXR file could not be read: one variant per kind of failure, each naming the file.

use std::path::PathBuf;

use thiserror::Error;

use super::channels::ChannelError;
use crate::core::colorspace::ColourSpaceError;
use crate::core::readable::Bytes;

/// Why an OpenEXR file could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExrError {
    /// The bytes are not a valid OpenEXR file (truncated, damaged, contradicting header).
    #[error("{path}: not a valid OpenEXR file: {message}")]
    Invalid { path: PathBuf, message: String },
    /// Valid OpenEXR, but a feature spectone (or the `exr` crate) does not read.
    #[error("{path}: unsupported OpenEXR content: {message}")]
    Unsupported { path: PathBuf, message: String },
    /// The file could not be opened or read (the cause is the error's `source()`).
    #[error("{path}: cannot read the file")]
    Io { path: PathBuf, source: std::io::Error },
    /// The progress hook asked to stop.
    #[error("{path}: reading was cancelled")]
    Cancelled { path: PathBuf },
    /// A channel name looks spectral but is malformed.
    #[error("{path}: {reason}")]
    Channel { path: PathBuf, reason: ChannelError },
    /// Neither spectral nor colour channels.
    #[error(
        "{path}: no spectral channels (S0.<λ>, T.<λ>, T.<λi>.<λo>) and no R,G,B or X,Y,Z; channels found: {found}"
    )]
    NoSpectralChannels { path: PathBuf, found: String },
    /// The declared size would need more memory than allowed.
    #[error("{path}: the image would need {} of memory, more than the limit of {}", Bytes(*.needed), Bytes(*.limit))]
    TooLarge { path: PathBuf, needed: u64, limit: u64 },
    /// The `chromaticities` attribute of an RGB file makes no colour space.
    #[error("{path}: attribute `chromaticities`: {reason}")]
    Chromaticities { path: PathBuf, reason: ColourSpaceError },
    /// A header attribute the reader interprets has an unusable type or value.
    #[error("{path}: attribute `{name}`: {problem}")]
    Attribute { path: PathBuf, name: &'static str, problem: String },
    /// Several spectral layers and no choice among them.
    #[error("{path}: several spectral layers: {layers}; choose one by name")]
    SeveralLayers { path: PathBuf, layers: String },
    /// A block of pixels could not be read or decoded while streaming (the file ends early, or
    /// the block is damaged).
    #[error("{path}: {block}: {message}")]
    Block { path: PathBuf, block: String, message: String },
    /// The spectral layout is readable but cannot be turned into an image.
    #[error("{path}: {message}")]
    Layout { path: PathBuf, message: String },
}

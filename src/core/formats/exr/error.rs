//! Why an OpenEXR file could not be read: one variant per kind of failure, each naming the file.

use std::ops::Range;
use std::path::PathBuf;

use thiserror::Error;

use super::bins_attribute::{BinsTextError, BINS_ATTRIBUTE};
use super::channels::ChannelError;
use crate::core::colour::colorspace::ColourSpaceError;
use crate::core::fix::{Fix, OpenOption};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::{Bin, BinError};
use crate::core::spectral::bispectral::BispectralError;
use crate::core::spectral::image::ImageError;

/// Why an OpenEXR file could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExrError {
    /// The bytes are not a valid OpenEXR file (truncated, damaged, contradicting header).
    #[error("{path}: not a valid OpenEXR file: {reason}")]
    Invalid { path: PathBuf, reason: InvalidContent },
    /// Valid OpenEXR, but a feature spectone (or the `exr` crate) does not read.
    #[error("{path}: unsupported OpenEXR content: {feature}")]
    Unsupported { path: PathBuf, feature: Unsupported },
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
    #[error("{path}: {memory}")]
    TooLarge { path: PathBuf, memory: OverMemoryLimit },
    /// The `chromaticities` attribute of an RGB file makes no colour space.
    #[error("{path}: attribute `chromaticities`: {reason}")]
    Chromaticities { path: PathBuf, reason: ColourSpaceError },
    /// A header attribute the reader interprets has an unusable type or value.
    #[error("{path}: attribute `{name}`: {problem}")]
    Attribute { path: PathBuf, name: &'static str, problem: AttributeProblem },
    /// Several spectral layers and no choice among them.
    #[error("{path}: several spectral layers: {}; choose one by name", list_layers(.layers))]
    SeveralLayers { path: PathBuf, layers: Vec<String> },
    /// A block of pixels could not be read or decoded while streaming (the file ends early, or
    /// the block is damaged).
    #[error("{path}: {block}: {problem}")]
    Block { path: PathBuf, block: BlockAt, problem: BlockProblem },
    /// The spectral layout is readable but cannot be turned into an image.
    #[error("{path}: {reason}")]
    Layout { path: PathBuf, reason: LayoutProblem },
}

impl ExrError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            ExrError::TooLarge { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            ExrError::SeveralLayers { .. } => Some(Fix::Open(OpenOption::Layer)),
            _ => None,
        }
    }
}

/// What spectone does not read in a valid OpenEXR file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Unsupported {
    /// What the `exr` crate does not read, in its words (its errors carry no more than the text).
    #[error("{0}")]
    Decoder(String),
    /// A channel stored at a coarser grid than the image (one sample per `x`×`y` pixels).
    #[error("channel `{channel}` is subsampled ({x}×{y})")]
    Subsampled { channel: String, x: usize, y: usize },
}

/// Why a header attribute the reader interprets is unusable; [`ExrError::Attribute`] names it.
#[derive(Debug, Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum AttributeProblem {
    /// A text attribute that should be a number of stops (`EV`) and does not parse as one.
    #[error("`{0}` is not a number of stops")]
    NotStops(String),
    /// An attribute of a type that holds no number of stops (its OpenEXR type name).
    #[error("must be a number of stops, not {0}")]
    NotANumber(String),
    /// An attribute that must be text, of another type (its OpenEXR type name).
    #[error("must be text, not {0}")]
    NotText(String),
}

/// Which block of a streamed file failed: its index (from 1) among `total`, and, once its
/// header is read, where it lies (`rows 16–31`, as the chunk describes itself).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockAt {
    /// The block's position in the file, from 1.
    pub number: usize,
    /// Blocks in the file.
    pub total: usize,
    /// Where the block lies, when its header was read.
    pub at: Option<String>,
}

impl std::fmt::Display for BlockAt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "block {} of {}", self.number, self.total)?;
        match &self.at {
            Some(at) => write!(f, " ({at})"),
            None => Ok(()),
        }
    }
}

/// Why a block of a streamed file could not be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BlockProblem {
    /// The file ends before the block does (a file still being written, or cut short).
    #[error("the file ends before this block does")]
    EndsEarly,
    /// The block's bytes are damaged, in the `exr` crate's words.
    #[error("damaged: {0}")]
    Damaged(String),
    /// The block uses a feature the `exr` crate does not read, in its words.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// Reading the block's bytes failed.
    #[error("cannot be read: {0}")]
    Io(std::io::Error),
    /// The progress hook asked to stop.
    #[error("cancelled")]
    Cancelled,
}

/// What makes the bytes not a valid OpenEXR file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InvalidContent {
    /// What the `exr` crate found wrong, in its words (its errors carry no more than the text).
    #[error("{0}")]
    Decoder(String),
    /// The header lists no parts at all.
    #[error("the file declares no parts")]
    NoParts,
    /// The first part's display window is empty.
    #[error("the display window has no pixels")]
    EmptyDisplayWindow,
    /// A channel the header declares is absent from the decoded pixels.
    #[error("channel {channel} of part {part} has no pixel data")]
    NoPixelData { part: usize, channel: usize },
    /// A channel decoded to another number of samples than its data window holds.
    #[error("channel `{channel}` has {found} samples, expected {width}×{height}")]
    SampleCount { channel: String, found: usize, width: usize, height: usize },
}

/// Why a readable layout (spectral or colour) cannot be turned into an image.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LayoutProblem {
    /// `--layer` names a layer the file does not have.
    #[error("no spectral layer `{wanted}`; layers found: {}", list_layers(.found))]
    NoSuchLayer { wanted: String, found: Vec<String> },
    /// Two channels of one cube name the same wavelength (`S0.550nm` and `S0.0,55um`).
    #[error("channels `{first}` and `{second}` have the same wavelength {nm} nm")]
    SameWavelength { first: String, second: String, nm: f64 },
    /// Stokes channels but no intensity to show.
    #[error("Stokes components S1–S3 without S0 (the intensity) cannot be shown")]
    StokesWithoutS0,
    /// One band and no declared bin: no width to integrate over.
    #[error("only one spectral band ({nm} nm): a single band has no width to integrate over")]
    SingleBand { nm: f64 },
    /// Two channels name the same off-diagonal bispectral term.
    #[error("two channels name the same reradiation {lambda_in} nm → {lambda_out} nm")]
    SameReradiation { lambda_in: f64, lambda_out: f64 },
    /// The `spectoneBins` attribute is not text.
    #[error("attribute `{BINS_ATTRIBUTE}` must be text such as `400-410;500-520`")]
    BinsNotText,
    /// The `spectoneBins` text declares no bins.
    #[error("attribute `{BINS_ATTRIBUTE}`: {0}")]
    BinsText(BinsTextError),
    /// The `spectoneBins` attribute has another number of bins than the cube has bands.
    #[error("attribute `{BINS_ATTRIBUTE}`: the number of bins ({bins}) differs from the number of bands ({bands})")]
    BinCount { bins: usize, bands: usize },
    /// A declared bin is not centred on its band's wavelength.
    #[error(
        "attribute `{BINS_ATTRIBUTE}`: bin [{}, {}] nm is centred on {} nm, but channel `{channel}` is at {lambda} nm",
        .bin.lo(), .bin.hi(), .bin.centre()
    )]
    BinOffCentre { bin: Bin, channel: String, lambda: f64 },
    /// The bands' wavelengths make no bins.
    #[error("{0}")]
    Bins(BinError),
    /// The pixels make no image of the declared size.
    #[error("{0}")]
    Image(ImageError),
    /// The diagonal and reradiation terms make no bispectral image.
    #[error("{0}")]
    Bispectral(BispectralError),
    /// A region asked of a streamed image lies (partly) outside it.
    #[error("region {cols:?} × {rows:?} is not inside the {width}×{height} image")]
    RegionOutside { cols: Range<usize>, rows: Range<usize>, width: usize, height: usize },
}

/// Layer ids for messages: `` `diffuse`, `specular` ``, the unnamed layer as ``` `` (no prefix)```.
pub(super) fn list_layers(ids: &[String]) -> String {
    ids.iter()
        .map(|id| if id.is_empty() { "`` (no prefix)".to_string() } else { format!("`{id}`") })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sentences as the readers wrote them before the reasons had fields.
    #[test]
    fn the_structured_reasons_read_as_the_sentences_they_replace() {
        let path = PathBuf::from("a.exr");
        let invalid = |reason| ExrError::Invalid { path: path.clone(), reason }.to_string();
        assert_eq!(invalid(InvalidContent::NoParts), "a.exr: not a valid OpenEXR file: the file declares no parts");
        assert_eq!(
            invalid(InvalidContent::NoPixelData { part: 1, channel: 3 }),
            "a.exr: not a valid OpenEXR file: channel 3 of part 1 has no pixel data"
        );
        assert_eq!(
            invalid(InvalidContent::SampleCount { channel: "S0.500nm".into(), found: 5, width: 2, height: 3 }),
            "a.exr: not a valid OpenEXR file: channel `S0.500nm` has 5 samples, expected 2×3"
        );
        let layout = |reason| ExrError::Layout { path: path.clone(), reason }.to_string();
        assert_eq!(
            layout(LayoutProblem::NoSuchLayer {
                wanted: "glossy".into(),
                found: vec![String::new(), "diffuse".into()]
            }),
            "a.exr: no spectral layer `glossy`; layers found: `` (no prefix), `diffuse`"
        );
        assert_eq!(
            layout(LayoutProblem::RegionOutside { cols: 0..5, rows: 2..3, width: 4, height: 4 }),
            "a.exr: region 0..5 × 2..3 is not inside the 4×4 image"
        );
        let bin = Bin::new(500.0, 522.0).unwrap();
        assert_eq!(
            layout(LayoutProblem::BinOffCentre { bin, channel: "S0.510nm".into(), lambda: 510.0 }),
            "a.exr: attribute `spectoneBins`: bin [500, 522] nm is centred on 511 nm, but channel `S0.510nm` is at 510 nm"
        );
    }
}

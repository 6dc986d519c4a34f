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
//! `cameraResponse` are spectra describing the capture. `EV` is the exposure of the file's RGB
//! *preview*: colour-science writes `EV = log2(mean(RGB) / 0.18)` and divides the preview by
//! 2^EV, leaving the spectral channels absolute. spectone therefore reports EV but does not
//! scale the spectral data by it (doing so would change the physical XYZ that `spectone xyz`
//! writes); use `--k` / `--k auto` for exposure.

pub mod channels;
pub mod write;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Cursor, Read, Seek, SeekFrom};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use exr::meta::attribute::{AttributeValue, SampleType};
use exr::meta::header::Header;
use exr::meta::MetaData;
use exr::prelude::{FlatSamples, ReadChannels, ReadLayers};
use thiserror::Error;

use self::channels::{parse_channel_name, ChannelError, SpectralKind};
use super::bins::Bins;
use super::bispectral::BispectralImage;
use super::colorspace::{mul, RgbSpace, D65_WHITE_XY, SRGB_PRIMARIES_XY};
use super::image::{Quantity, SpectralImage, XyzImage};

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
    #[error("{path}: {source}")]
    Channel { path: PathBuf, source: ChannelError },
    /// Neither spectral nor colour channels.
    #[error(
        "{path}: no spectral channels (S0.<λ>, T.<λ>, T.<λi>.<λo>) and no R,G,B or X,Y,Z; channels found: {found}"
    )]
    NoSpectralChannels { path: PathBuf, found: String },
    /// The declared size would need more memory than allowed.
    #[error("{path}: the image would need {needed} bytes of memory, more than the limit of {limit} bytes (raise it with --max-memory)")]
    TooLarge { path: PathBuf, needed: u64, limit: u64 },
    /// The spectral layout is readable but cannot be turned into an image.
    #[error("{path}: {message}")]
    Layout { path: PathBuf, message: String },
}

/// Choices for reading.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Which layer (channel prefix, or part name) to read when there are several.
    pub layer: Option<String>,
    /// Refuse files whose decoded size would exceed this many bytes.
    pub max_memory: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self { layer: None, max_memory: default_max_memory() }
    }
}

/// Half of the machine's physical memory (from `/proc/meminfo`), or 4 GiB when unknown.
pub fn default_max_memory() -> u64 {
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        text.lines().find(|l| l.starts_with("MemTotal:"))?.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    total_kib.map_or(4 << 30, |kib| kib * 1024 / 2)
}

/// What kind of content the chosen layer has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayoutKind {
    /// `S0` (and optionally `S1`–`S3`).
    Emissive { polarised: bool },
    /// `T.<λ>`.
    Reflective,
    /// `T.<λi>.<λo>` with off-diagonal terms.
    Bispectral,
    /// `R,G,B` channels.
    Rgb,
    /// `X,Y,Z` channels.
    Xyz,
}

impl std::fmt::Display for LayoutKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LayoutKind::Emissive { polarised: false } => "emissive (S0)",
            LayoutKind::Emissive { polarised: true } => "emissive, polarised (S0–S3)",
            LayoutKind::Reflective => "reflective (T)",
            LayoutKind::Bispectral => "bispectral (T.λi.λo, with fluorescence)",
            LayoutKind::Rgb => "RGB colour",
            LayoutKind::Xyz => "XYZ colour",
        })
    }
}

/// An integer pixel rectangle, inclusive corners as OpenEXR prints them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Top-left pixel.
    pub min: (i32, i32),
    /// Width and height.
    pub size: (usize, usize),
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let max = |m: i32, s: usize| i64::from(m) + s as i64 - 1;
        write!(
            f,
            "({}, {})–({}, {}), {}×{}",
            self.min.0,
            self.min.1,
            max(self.min.0, self.size.0),
            max(self.min.1, self.size.1),
            self.size.0,
            self.size.1
        )
    }
}

/// A channel as the file declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// Full name, prefix included.
    pub name: String,
    /// `HALF`, `FLOAT` or `UINT`.
    pub pixel_type: &'static str,
    /// Index of the part it belongs to.
    pub part: usize,
}

/// Everything `spectone info` shows besides pixel statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct ExrInfo {
    /// The file.
    pub path: PathBuf,
    /// Number of parts.
    pub parts: usize,
    /// The display window (the image's extent).
    pub display_window: Window,
    /// The data window of the chosen part.
    pub data_window: Window,
    /// Tiled (true) or scanline.
    pub tiled: bool,
    /// Compression of the chosen part.
    pub compression: String,
    /// Every channel of every part.
    pub channels: Vec<ChannelInfo>,
    /// Spectral layers found (`""` is the unprefixed one).
    pub layers: Vec<String>,
    /// The layer read.
    pub layer: String,
    /// What the layer holds.
    pub kind: LayoutKind,
    /// Units of the band names as written (`nm`, `THz`, …).
    pub units: Vec<String>,
    /// Pixel types of the channels read.
    pub pixel_types: Vec<&'static str>,
    /// Header attributes, name and value as text (long values shortened), sorted by name.
    pub attributes: Vec<(String, String)>,
    /// `EV` attribute (exposure of the RGB preview), if present.
    pub ev: Option<f64>,
    /// `emissiveUnits`, or the layout's default W·m⁻²·sr⁻¹·nm⁻¹ for emissive files.
    pub emissive_units: Option<String>,
}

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
    Colour(XyzImage),
}

/// Reads `path` with no progress reporting.
pub fn read_exr(path: &Path, options: &ReadOptions) -> Result<ExrImage, ExrError> {
    read_exr_with_progress(path, options, &mut |_| ControlFlow::Continue(()))
}

/// Reads `path`; `on_progress` gets the decoded fraction 0…1 and may return `Break` to cancel
/// (the read then ends with [`ExrError::Cancelled`]).
pub fn read_exr_with_progress(
    path: &Path,
    options: &ReadOptions,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<ExrImage, ExrError> {
    let file = File::open(path).map_err(|source| ExrError::Io { path: path.to_path_buf(), source })?;
    read_exr_from(BufReader::new(file), path, options, on_progress)
}

/// Reads an OpenEXR file held in memory (tests, fuzzing); `name` is used in messages.
pub fn read_exr_bytes(bytes: &[u8], name: &Path, options: &ReadOptions) -> Result<ExrImage, ExrError> {
    read_exr_from(Cursor::new(bytes), name, options, &mut |_| ControlFlow::Continue(()))
}

/// A reader that fails once `cancel` is set, so the `exr` crate stops mid-file.
struct CancellableReader<R> {
    inner: R,
    cancel: Arc<AtomicBool>,
}

impl<R: Read> Read for CancellableReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.cancel.load(Ordering::Relaxed) {
            return Err(std::io::Error::other("cancelled"));
        }
        self.inner.read(buf)
    }
}

impl<R: Seek> Seek for CancellableReader<R> {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.inner.seek(pos)
    }
}

fn map_exr_error(path: &Path, error: exr::error::Error, cancelled: bool) -> ExrError {
    let path = path.to_path_buf();
    if cancelled {
        return ExrError::Cancelled { path };
    }
    match error {
        exr::error::Error::Aborted => ExrError::Cancelled { path },
        exr::error::Error::NotSupported(m) => ExrError::Unsupported { path, message: m.to_string() },
        exr::error::Error::Invalid(m) => ExrError::Invalid { path, message: m.to_string() },
        exr::error::Error::Io(source) => ExrError::Io { path, source },
    }
}

fn pixel_type_name(t: SampleType) -> &'static str {
    match t {
        SampleType::F16 => "HALF",
        SampleType::F32 => "FLOAT",
        SampleType::U32 => "UINT",
    }
}

fn bytes_per_sample(t: SampleType) -> u64 {
    match t {
        SampleType::F16 => 2,
        SampleType::F32 | SampleType::U32 => 4,
    }
}

/// A channel chosen for the image: where it is and what it is.
#[derive(Debug, Clone, Copy)]
struct Band {
    part: usize,
    channel: usize,
    kind: SpectralKind,
}

/// The channels of one candidate layer.
#[derive(Debug, Default)]
struct LayerChannels {
    bands: Vec<Band>,
    units: Vec<String>,
}

fn read_exr_from<R: Read + Seek + Send>(
    mut reader: R,
    path: &Path,
    options: &ReadOptions,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<ExrImage, ExrError> {
    let meta = MetaData::read_from_buffered(&mut reader, false).map_err(|e| map_exr_error(path, e, false))?;
    reader.seek(SeekFrom::Start(0)).map_err(|source| ExrError::Io { path: path.to_path_buf(), source })?;
    let headers = &meta.headers;
    let first = headers.first().ok_or_else(|| ExrError::Invalid {
        path: path.to_path_buf(),
        message: "the file declares no parts".to_string(),
    })?;
    let display = first.shared_attributes.display_window;
    let display_window =
        Window { min: (display.position.x(), display.position.y()), size: (display.size.x(), display.size.y()) };

    // Parse every channel name; group spectral ones by layer id.
    let mut channels = Vec::new();
    let mut layers: BTreeMap<String, LayerChannels> = BTreeMap::new();
    for (part, header) in headers.iter().enumerate() {
        let part_name = header.own_attributes.layer_name.as_ref().map(|t| t.to_string()).unwrap_or_default();
        for (index, ch) in header.channels.list.iter().enumerate() {
            let name = ch.name.to_string();
            channels.push(ChannelInfo { name: name.clone(), pixel_type: pixel_type_name(ch.sample_type), part });
            let parsed =
                parse_channel_name(&name).map_err(|source| ExrError::Channel { path: path.to_path_buf(), source })?;
            if let Some(parsed) = parsed {
                if ch.sampling.x() != 1 || ch.sampling.y() != 1 {
                    return Err(ExrError::Unsupported {
                        path: path.to_path_buf(),
                        message: format!("channel `{name}` is subsampled ({}×{})", ch.sampling.x(), ch.sampling.y()),
                    });
                }
                let id = [part_name.as_str(), parsed.layer.as_str()]
                    .iter()
                    .filter(|s| !s.is_empty())
                    .copied()
                    .collect::<Vec<_>>()
                    .join(".");
                let entry = layers.entry(id).or_default();
                entry.bands.push(Band { part, channel: index, kind: parsed.kind });
                if !entry.units.contains(&parsed.unit) {
                    entry.units.push(parsed.unit);
                }
            }
        }
    }
    let layer_ids: Vec<String> = layers.keys().cloned().collect();

    let chosen: Option<(String, LayerChannels)> = match &options.layer {
        Some(wanted) => {
            let key = layer_ids
                .iter()
                .find(|id| *id == wanted || id.rsplit('.').next() == Some(wanted.as_str()))
                .cloned()
                .ok_or_else(|| ExrError::Layout {
                    path: path.to_path_buf(),
                    message: format!("no spectral layer `{wanted}`; layers found: {}", list_layers(&layer_ids)),
                })?;
            layers.remove_entry(&key)
        }
        None if layers.len() > 1 => {
            return Err(ExrError::Layout {
                path: path.to_path_buf(),
                message: format!("several spectral layers: {}; choose one with --layer", list_layers(&layer_ids)),
            })
        }
        None => layers.pop_first(),
    };

    let plan = match chosen {
        Some((layer, chans)) => Plan::Spectral(plan_spectral(path, headers, layer, chans)?),
        None => Plan::Colour(plan_colour(path, headers, &channels)?),
    };

    // Memory guard: decoded parts (native sample size) + the f32 cube in the display window.
    let decoded: u64 = headers
        .iter()
        .map(|h| {
            let area = (h.layer_size.x() as u64).saturating_mul(h.layer_size.y() as u64);
            h.channels
                .list
                .iter()
                .map(|c| area.saturating_mul(bytes_per_sample(c.sample_type)))
                .fold(0u64, u64::saturating_add)
        })
        .fold(0u64, u64::saturating_add);
    let bands = match &plan {
        Plan::Spectral(s) => s.values_per_pixel as u64,
        Plan::Colour(_) => 3,
    };
    let cube = (display_window.size.0 as u64)
        .saturating_mul(display_window.size.1 as u64)
        .saturating_mul(bands)
        .saturating_mul(4);
    let needed = decoded.saturating_add(cube);
    if needed > options.max_memory {
        return Err(ExrError::TooLarge { path: path.to_path_buf(), needed, limit: options.max_memory });
    }
    if display_window.size.0 == 0 || display_window.size.1 == 0 {
        return Err(ExrError::Invalid { path: path.to_path_buf(), message: "the display window has no pixels".into() });
    }

    // Decode.
    let cancel = Arc::new(AtomicBool::new(false));
    let reader = CancellableReader { inner: reader, cancel: Arc::clone(&cancel) };
    let flag = Arc::clone(&cancel);
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .on_progress(|p| {
            if on_progress(p).is_break() {
                flag.store(true, Ordering::Relaxed);
            }
        })
        .from_buffered(reader)
        .map_err(|e| map_exr_error(path, e, cancel.load(Ordering::Relaxed)))?;
    if cancel.load(Ordering::Relaxed) {
        return Err(ExrError::Cancelled { path: path.to_path_buf() });
    }
    let placer = Placer::new(&image, headers, display_window);

    let (kind, content, part, units, layer) = match plan {
        Plan::Spectral(plan) => {
            let content = plan.build(&placer, path)?;
            (plan.kind, content, plan.part, plan.units, plan.layer)
        }
        Plan::Colour(plan) => {
            let content = plan.build(&placer, headers, path)?;
            (plan.kind, content, plan.part, Vec::new(), String::new())
        }
    };

    let header = &headers[part];
    let dw = header.data_window();
    let mut attributes = collect_attributes(header);
    attributes.sort();
    let attr = |name: &str| {
        let key = exr::prelude::Text::from(name);
        header.own_attributes.other.get(&key).or_else(|| header.shared_attributes.other.get(&key)).cloned()
    };
    let text_attr = |name: &str| {
        attr(name).and_then(|v| match v {
            AttributeValue::Text(t) => Some(t.to_string()),
            _ => None,
        })
    };
    let ev = attr("EV").and_then(|v| match v {
        AttributeValue::F32(f) => Some(f64::from(f)),
        AttributeValue::F64(f) => Some(f),
        AttributeValue::Text(t) => t.to_string().trim().parse().ok(),
        _ => None,
    });
    let emissive_units = match kind {
        LayoutKind::Emissive { .. } => {
            Some(text_attr("emissiveUnits").unwrap_or_else(|| "W.m^-2.sr^-1 (default)".into()))
        }
        _ => text_attr("emissiveUnits"),
    };
    let pixel_types = {
        let mut t: Vec<&'static str> = Vec::new();
        for c in channels.iter().filter(|c| c.part == part) {
            if !t.contains(&c.pixel_type) {
                t.push(c.pixel_type);
            }
        }
        t
    };
    let info = ExrInfo {
        path: path.to_path_buf(),
        parts: headers.len(),
        display_window,
        data_window: Window { min: (dw.position.x(), dw.position.y()), size: (dw.size.x(), dw.size.y()) },
        tiled: matches!(header.blocks, exr::meta::BlockDescription::Tiles(_)),
        compression: format!("{:?}", header.compression),
        channels,
        layers: layer_ids,
        layer,
        kind,
        units,
        pixel_types,
        attributes,
        ev,
        emissive_units,
    };
    Ok(ExrImage { info, content })
}

fn list_layers(ids: &[String]) -> String {
    ids.iter()
        .map(|id| if id.is_empty() { "`` (no prefix)".to_string() } else { format!("`{id}`") })
        .collect::<Vec<_>>()
        .join(", ")
}

/// What the header says to build.
enum Plan {
    /// Bands of the chosen spectral layer.
    Spectral(SpectralPlan),
    /// R,G,B or X,Y,Z channels.
    Colour(ColourPlan),
}

/// Sorted bands of one kind: (wavelength, band).
type SortedBands = Vec<(f64, Band)>;

/// What to build from the chosen spectral layer.
struct SpectralPlan {
    layer: String,
    kind: LayoutKind,
    part: usize,
    units: Vec<String>,
    /// Stokes component → bands sorted by λ (emissive), or the reflective diagonal in slot 0.
    stokes: Vec<(u8, SortedBands)>,
    reflective: SortedBands,
    /// Off-diagonal bispectral terms: (λi, λo, band).
    reradiation: Vec<(f64, f64, Band)>,
    /// Floats per pixel the decoded cube needs.
    values_per_pixel: usize,
}

/// Two wavelengths closer than this are the same band (covers `550nm` vs `0,55um` rounding).
const SAME_WAVELENGTH_NM: f64 = 1e-6;

fn sort_bands(path: &Path, headers: &[Header], mut bands: SortedBands) -> Result<SortedBands, ExrError> {
    bands.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in bands.windows(2) {
        if (w[1].0 - w[0].0).abs() < SAME_WAVELENGTH_NM {
            let name = |b: &Band| headers[b.part].channels.list[b.channel].name.to_string();
            return Err(ExrError::Layout {
                path: path.to_path_buf(),
                message: format!(
                    "channels `{}` and `{}` have the same wavelength {} nm",
                    name(&w[0].1),
                    name(&w[1].1),
                    w[0].0
                ),
            });
        }
    }
    Ok(bands)
}

fn plan_spectral(
    path: &Path,
    headers: &[Header],
    layer: String,
    chans: LayerChannels,
) -> Result<SpectralPlan, ExrError> {
    let mut stokes: BTreeMap<u8, SortedBands> = BTreeMap::new();
    let mut reflective = Vec::new();
    let mut reradiation = Vec::new();
    for band in &chans.bands {
        match band.kind {
            SpectralKind::Stokes { component, lambda } => stokes.entry(component).or_default().push((lambda, *band)),
            SpectralKind::Reflective { lambda } => reflective.push((lambda, *band)),
            SpectralKind::Bispectral { lambda_in, lambda_out } => {
                if (lambda_in - lambda_out).abs() < SAME_WAVELENGTH_NM {
                    reflective.push((lambda_in, *band));
                } else {
                    reradiation.push((lambda_in, lambda_out, *band));
                }
            }
        }
    }
    let part = chans.bands.first().map_or(0, |b| b.part);
    let mut stokes_sorted = Vec::new();
    for (component, bands) in stokes {
        stokes_sorted.push((component, sort_bands(path, headers, bands)?));
    }
    let reflective = sort_bands(path, headers, reflective)?;
    let kind = if !stokes_sorted.is_empty() {
        if !stokes_sorted.iter().any(|(c, _)| *c == 0) {
            return Err(ExrError::Layout {
                path: path.to_path_buf(),
                message: "Stokes components S1–S3 without S0 (the intensity) cannot be shown".into(),
            });
        }
        LayoutKind::Emissive { polarised: stokes_sorted.len() > 1 }
    } else if !reradiation.is_empty() {
        LayoutKind::Bispectral
    } else {
        LayoutKind::Reflective
    };
    let values_per_pixel = match kind {
        LayoutKind::Emissive { .. } => stokes_sorted.iter().map(|(_, b)| b.len()).sum(),
        _ => reflective.len() + reradiation.len(),
    };
    Ok(SpectralPlan {
        layer,
        kind,
        part,
        units: chans.units,
        stokes: stokes_sorted,
        reflective,
        reradiation,
        values_per_pixel,
    })
}

/// Copies decoded channels into display-window cubes.
struct Placer<'a> {
    image: &'a DecodedImage,
    headers: &'a [Header],
    display: Window,
}

/// What the `exr` crate decodes: every part, every channel, flat samples.
type DecodedImage = exr::image::Image<exr::image::Layers<exr::image::AnyChannels<FlatSamples>>>;

impl<'a> Placer<'a> {
    fn new(image: &'a DecodedImage, headers: &'a [Header], display: Window) -> Self {
        Self { image, headers, display }
    }

    /// Writes channel `channel` of `part` into `out[pixel·stride + offset]` (display window).
    fn place(&self, path: &Path, band: &Band, out: &mut [f32], stride: usize, offset: usize) -> Result<(), ExrError> {
        let missing = || ExrError::Invalid {
            path: path.to_path_buf(),
            message: format!("channel {} of part {} has no pixel data", band.channel, band.part),
        };
        let layer = self.image.layer_data.get(band.part).ok_or_else(missing)?;
        // The decoded channel list is the header's list (both sorted by name), so indices agree.
        let channel = layer.channel_data.list.get(band.channel).ok_or_else(missing)?;
        let name = channel.name.to_string();
        let declared =
            self.headers.get(band.part).and_then(|h| h.channels.list.get(band.channel)).map(|c| c.name.to_string());
        if declared.as_deref() != Some(name.as_str()) {
            return Err(missing());
        }
        let (lw, lh) = (layer.size.x(), layer.size.y());
        let pos = layer.attributes.layer_position;
        let expected = lw * lh;
        if channel.sample_data.len() != expected {
            return Err(ExrError::Invalid {
                path: path.to_path_buf(),
                message: format!("channel `{name}` has {} samples, expected {lw}×{lh}", channel.sample_data.len()),
            });
        }
        let (dw, dh) = self.display.size;
        // Data-window pixel (x, y) sits at display pixel (pos.x - display.min.x + x, …).
        let dx0 = i64::from(pos.x()) - i64::from(self.display.min.0);
        let dy0 = i64::from(pos.y()) - i64::from(self.display.min.1);
        let sample = |i: usize| -> f32 {
            match &channel.sample_data {
                FlatSamples::F16(v) => v[i].to_f32(),
                FlatSamples::F32(v) => v[i],
                FlatSamples::U32(v) => v[i] as f32,
            }
        };
        for y in 0..lh {
            let row = dy0 + y as i64;
            if row < 0 || row >= dh as i64 {
                continue;
            }
            // Columns of this data row that fall inside the display window.
            let x_start = (-dx0).max(0) as usize;
            let x_end = ((dw as i64 - dx0).min(lw as i64)).max(0) as usize;
            for x in x_start..x_end {
                let col = (dx0 + x as i64) as usize;
                out[(row as usize * dw + col) * stride + offset] = sample(y * lw + x);
            }
        }
        Ok(())
    }
}

impl SpectralPlan {
    fn bins(path: &Path, centres: &[f64]) -> Result<Bins, ExrError> {
        if let [only] = centres {
            return Err(ExrError::Layout {
                path: path.to_path_buf(),
                message: format!("only one spectral band ({only} nm): a single band has no width to integrate over"),
            });
        }
        Bins::from_centres(centres, None)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), message: e.to_string() })
    }

    /// A band-interleaved cube of `bands` in the display window.
    fn cube(
        placer: &Placer<'_>,
        path: &Path,
        bands: &SortedBands,
        quantity: Quantity,
    ) -> Result<SpectralImage, ExrError> {
        let centres: Vec<f64> = bands.iter().map(|(l, _)| *l).collect();
        let bins = Self::bins(path, &centres)?;
        let (w, h) = placer.display.size;
        let b = bands.len();
        let mut data = vec![0.0f32; w * h * b];
        for (i, (_, band)) in bands.iter().enumerate() {
            placer.place(path, band, &mut data, b, i)?;
        }
        SpectralImage::new(w, h, bins, quantity, data)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), message: e.to_string() })
    }

    fn build(&self, placer: &Placer<'_>, path: &Path) -> Result<ExrContent, ExrError> {
        match self.kind {
            LayoutKind::Emissive { .. } => {
                let mut s0 = None;
                let mut stokes = Vec::new();
                for (component, bands) in &self.stokes {
                    let cube = Self::cube(placer, path, bands, Quantity::Radiance)?;
                    if *component == 0 {
                        s0 = Some(cube);
                    } else {
                        stokes.push((*component, cube));
                    }
                }
                let s0 =
                    s0.ok_or_else(|| ExrError::Layout { path: path.to_path_buf(), message: "no S0 bands".into() })?;
                Ok(ExrContent::Emissive { s0, stokes })
            }
            LayoutKind::Reflective => {
                Ok(ExrContent::Reflective(Self::cube(placer, path, &self.reflective, Quantity::Reflectance)?))
            }
            _ => self.build_bispectral(placer, path),
        }
    }

    /// Diagonal + off-diagonal terms; every wavelength named anywhere becomes a band, and a
    /// diagonal entry the file omits is 0.
    fn build_bispectral(&self, placer: &Placer<'_>, path: &Path) -> Result<ExrContent, ExrError> {
        let mut lambdas: Vec<f64> = self.reflective.iter().map(|(l, _)| *l).collect();
        for (li, lo, _) in &self.reradiation {
            lambdas.extend([*li, *lo]);
        }
        lambdas.sort_by(f64::total_cmp);
        lambdas.dedup_by(|a, b| (*a - *b).abs() < SAME_WAVELENGTH_NM);
        let index =
            |l: f64| lambdas.iter().position(|x| (x - l).abs() < SAME_WAVELENGTH_NM).expect("every λ was collected");
        let bins = Self::bins(path, &lambdas)?;
        let (w, h) = placer.display.size;
        let b = lambdas.len();
        let mut diagonal = vec![0.0f32; w * h * b];
        for (lambda, band) in &self.reflective {
            placer.place(path, band, &mut diagonal, b, index(*lambda))?;
        }
        let entries: Vec<(usize, usize)> =
            self.reradiation.iter().map(|(li, lo, _)| (index(*li), index(*lo))).collect();
        let e = entries.len();
        let mut values = vec![0.0f32; w * h * e];
        for (k, (_, _, band)) in self.reradiation.iter().enumerate() {
            placer.place(path, band, &mut values, e, k)?;
        }
        let mut seen = entries.clone();
        seen.sort_unstable();
        if let Some(d) = seen.windows(2).find(|p| p[0] == p[1]) {
            return Err(ExrError::Layout {
                path: path.to_path_buf(),
                message: format!(
                    "two channels name the same reradiation {} nm → {} nm",
                    lambdas[d[0].0], lambdas[d[0].1]
                ),
            });
        }
        let diagonal = SpectralImage::new(w, h, bins, Quantity::Reflectance, diagonal)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), message: e.to_string() })?;
        let image = BispectralImage::new(diagonal, entries, values)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), message: e.to_string() })?;
        Ok(ExrContent::Bispectral(image))
    }
}

/// What to build from R,G,B or X,Y,Z channels.
struct ColourPlan {
    kind: LayoutKind,
    part: usize,
    bands: [Band; 3],
}

fn plan_colour(path: &Path, headers: &[Header], channels: &[ChannelInfo]) -> Result<ColourPlan, ExrError> {
    for (kind, names) in [(LayoutKind::Rgb, ["R", "G", "B"]), (LayoutKind::Xyz, ["X", "Y", "Z"])] {
        for (part, header) in headers.iter().enumerate() {
            let find = |n: &str| {
                header
                    .channels
                    .list
                    .iter()
                    .position(|c| c.name.to_string() == n && c.sampling.x() == 1 && c.sampling.y() == 1)
            };
            if let [Some(a), Some(b), Some(c)] = names.map(find) {
                let band = |channel| Band { part, channel, kind: SpectralKind::Reflective { lambda: 0.0 } };
                return Ok(ColourPlan { kind, part, bands: [band(a), band(b), band(c)] });
            }
        }
    }
    let found = if channels.is_empty() {
        "none".to_string()
    } else {
        channels.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", ")
    };
    Err(ExrError::NoSpectralChannels { path: path.to_path_buf(), found })
}

impl ColourPlan {
    /// RGB is converted with the file's `chromaticities` (default Rec.709 primaries, D65 white,
    /// OpenEXR `ImfChromaticities.h`) by the SMPTE RP 177 matrix, so RGB (1,1,1) has Y = 1.
    fn build(&self, placer: &Placer<'_>, headers: &[Header], path: &Path) -> Result<ExrContent, ExrError> {
        let (w, h) = placer.display.size;
        let mut data = vec![0.0f32; w * h * 3];
        for (i, band) in self.bands.iter().enumerate() {
            placer.place(path, band, &mut data, 3, i)?;
        }
        let matrix = match self.kind {
            LayoutKind::Rgb => {
                let (primaries, white) = match headers[self.part].shared_attributes.chromaticities {
                    Some(c) => {
                        let xy = |v: exr::math::Vec2<f32>| [f64::from(v.x()), f64::from(v.y())];
                        ([xy(c.red), xy(c.green), xy(c.blue)], xy(c.white))
                    }
                    None => (SRGB_PRIMARIES_XY, D65_WHITE_XY),
                };
                Some(RgbSpace::from_chromaticities(primaries, white).xyz_from_rgb)
            }
            _ => None,
        };
        let xyz: Vec<[f32; 3]> = data
            .chunks_exact(3)
            .map(|p| {
                let v = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
                match &matrix {
                    Some(m) => mul(m, v).map(|c| c as f32),
                    None => [p[0], p[1], p[2]],
                }
            })
            .collect();
        let image = XyzImage::new(w, h, xyz)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), message: e.to_string() })?;
        Ok(ExrContent::Colour(image))
    }
}

/// Header attributes as (name, text), long values shortened to 120 characters.
fn collect_attributes(header: &Header) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let shared = &header.shared_attributes;
    if let Some(c) = shared.chromaticities {
        out.push((
            "chromaticities".into(),
            format!(
                "red ({}, {}), green ({}, {}), blue ({}, {}), white ({}, {})",
                c.red.x(),
                c.red.y(),
                c.green.x(),
                c.green.y(),
                c.blue.x(),
                c.blue.y(),
                c.white.x(),
                c.white.y()
            ),
        ));
    }
    for (name, value) in shared.other.iter().chain(header.own_attributes.other.iter()) {
        let text = match value {
            AttributeValue::Text(t) => t.to_string(),
            AttributeValue::F32(v) => v.to_string(),
            AttributeValue::F64(v) => v.to_string(),
            AttributeValue::I32(v) => v.to_string(),
            other => format!("{other:?}"),
        };
        let short = if text.chars().count() > 120 {
            format!("{}… ({} characters)", text.chars().take(120).collect::<String>(), text.chars().count())
        } else {
            text
        };
        out.push((name.to_string(), short));
    }
    out
}

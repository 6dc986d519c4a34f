//! The reader: header first (group layers, choose the layer, plan, check memory), then the
//! pixels, decoded by the `exr` crate with a progress-and-cancel hook and placed into the display
//! window, then the header facts.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Cursor, Read, Seek, SeekFrom};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use exr::meta::attribute::SampleType;
use exr::meta::header::Header;
use exr::meta::MetaData;
use exr::prelude::{ReadChannels, ReadLayers};

use super::channels::parse_channel_name;
use super::colour_plan::{plan_colour, ColourPlan};
use super::error::{map_exr_error, ExrError, InvalidContent, Unsupported};
use super::file_bounds::{check_claims, Counted};
use super::info::{ChannelInfo, ChosenLayer, ExrInfo, Window};
use super::options::ReadOptions;
use super::placer::{DecodedImage, Placer};
use super::spectral_plan::{plan_spectral, LayerChannels, SpectralPlan};
use super::subsampled::{is_subsampled, read_planes};
use super::{ChannelRef, ExrImage};
use crate::core::readable::OverMemoryLimit;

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

/// What the header says to read, before any pixel: the parts, the image's extent, every
/// channel, the spectral layers, and the plan for the chosen one.
pub(super) struct HeaderPlan {
    pub(super) meta: MetaData,
    pub(super) display: Window,
    pub(super) channels: Vec<ChannelInfo>,
    pub(super) layer_ids: Vec<String>,
    pub(super) plan: Plan,
    /// Where the offset tables start: the byte after the headers.
    pub(super) tables_start: u64,
}

impl HeaderPlan {
    /// Reads the headers (the reader is left at the start) and plans: group layers, choose the
    /// layer, plan its image.
    pub(super) fn read<R: Read + Seek>(reader: &mut R, path: &Path, options: &ReadOptions) -> Result<Self, ExrError> {
        let io = |source| ExrError::Io { path: path.to_path_buf(), source };
        let file_len = reader.seek(SeekFrom::End(0)).map_err(io)?;
        reader.seek(SeekFrom::Start(0)).map_err(io)?;
        let mut counted = Counted { inner: &mut *reader, bytes: 0 };
        let meta = MetaData::read_from_buffered(&mut counted, false).map_err(|e| map_exr_error(path, e, false))?;
        let header_end = counted.bytes;
        reader.seek(SeekFrom::Start(0)).map_err(io)?;
        check_claims(path, &meta.headers, header_end, file_len)?;
        let headers = &meta.headers;
        let display = display_window(path, headers)?;
        let Grouped { channels, mut layers } = group_layers(path, headers)?;
        let layer_ids: Vec<String> = layers.keys().cloned().collect();
        let plan = match choose_layer(path, options, &mut layers, &layer_ids)? {
            Some((layer, chans)) => Plan::Spectral(plan_spectral(path, headers, layer, chans)?),
            None => Plan::Colour(plan_colour(path, headers, &channels, options.layer.as_deref(), &layer_ids)?),
        };
        Ok(Self { meta, display, channels, layer_ids, plan, tables_start: header_end })
    }

    /// What the plan chose, for [`ExrInfo::gather`].
    pub(super) fn chosen(&self) -> ChosenLayer {
        match &self.plan {
            Plan::Spectral(plan) => {
                ChosenLayer { kind: plan.kind, part: plan.part, units: plan.units.clone(), layer: plan.layer.clone() }
            }
            Plan::Colour(plan) => {
                ChosenLayer { kind: plan.kind, part: plan.part, units: Vec::new(), layer: plan.layer.clone() }
            }
        }
    }

    /// The header facts of the chosen layer.
    pub(super) fn info(&self, path: &Path) -> Result<ExrInfo, ExrError> {
        let (channels, layer_ids) = (self.channels.clone(), self.layer_ids.clone());
        ExrInfo::gather(path, &self.meta.headers, self.display, channels, layer_ids, self.chosen())
    }

    /// Bytes the whole read holds: every decoded part at its native sample size, and the f32
    /// cube (or colour image) in the display window.
    pub(super) fn whole_read_bytes(&self) -> u64 {
        let decoded: u64 = self
            .meta
            .headers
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
        let (bands, planes) = match &self.plan {
            Plan::Spectral(s) => (s.values_per_pixel as u64, 0),
            // The colour path also holds R, G, B and X, Y, Z over the data window.
            Plan::Colour(c) => {
                let h = &self.meta.headers[c.part];
                (3, (h.layer_size.x() as u64).saturating_mul(h.layer_size.y() as u64).saturating_mul(6 * 4))
            }
        };
        let (w, h) = self.display.size;
        let cube = (w as u64).saturating_mul(h as u64).saturating_mul(bands).saturating_mul(4);
        decoded.saturating_add(cube).saturating_add(planes)
    }
}

/// The steps, in order: headers and plan, check memory, decode, build the image, gather the
/// header facts.
fn read_exr_from<R: Read + Seek + Send>(
    mut reader: R,
    path: &Path,
    options: &ReadOptions,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<ExrImage, ExrError> {
    let header = HeaderPlan::read(&mut reader, path, options)?;
    OverMemoryLimit::check(header.whole_read_bytes(), options.max_memory)
        .map_err(|memory| ExrError::TooLarge { path: path.to_path_buf(), memory })?;
    let headers = &header.meta.headers;
    let content = match &header.plan {
        Plan::Spectral(plan) => {
            let decoded = decode(reader, path, on_progress)?;
            plan.build(&Placer::new(&decoded, headers, header.display), path)?
        }
        Plan::Colour(plan) => {
            let refs = plan.channels.refs();
            let planes = if is_subsampled(&headers[plan.part]) {
                read_planes(reader, path, headers, header.tables_start, &refs, on_progress)?
            } else {
                let decoded = decode(reader, path, on_progress)?;
                let placer = Placer::new(&decoded, headers, header.display);
                refs.iter().map(|r| placer.plane(path, r)).collect::<Result<Vec<_>, _>>()?
            };
            plan.build(path, &planes, header.display)?
        }
    };
    Ok(ExrImage { info: header.info(path)?, content })
}

/// The first part's display window, which is the image's extent; refused when it has no pixels.
fn display_window(path: &Path, headers: &[Header]) -> Result<Window, ExrError> {
    let first = headers
        .first()
        .ok_or_else(|| ExrError::Invalid { path: path.to_path_buf(), reason: InvalidContent::NoParts })?;
    let display = first.shared_attributes.display_window;
    let window =
        Window { min: (display.position.x(), display.position.y()), size: (display.size.x(), display.size.y()) };
    if window.size.0 == 0 || window.size.1 == 0 {
        return Err(ExrError::Invalid { path: path.to_path_buf(), reason: InvalidContent::EmptyDisplayWindow });
    }
    Ok(window)
}

/// Every channel of every part, and the spectral ones grouped by layer id (part name and
/// channel prefix joined by `.`).
struct Grouped {
    channels: Vec<ChannelInfo>,
    layers: BTreeMap<String, LayerChannels>,
}

fn group_layers(path: &Path, headers: &[Header]) -> Result<Grouped, ExrError> {
    let mut channels = Vec::new();
    let mut layers: BTreeMap<String, LayerChannels> = BTreeMap::new();
    for (part, header) in headers.iter().enumerate() {
        let part_name = header.own_attributes.layer_name.as_ref().map(|t| t.to_string()).unwrap_or_default();
        for (index, ch) in header.channels.list.iter().enumerate() {
            let name = ch.name.to_string();
            channels.push(ChannelInfo { name: name.clone(), pixel_type: pixel_type_name(ch.sample_type), part });
            let parsed =
                parse_channel_name(&name).map_err(|reason| ExrError::Channel { path: path.to_path_buf(), reason })?;
            let Some(parsed) = parsed else { continue };
            if ch.sampling.x() != 1 || ch.sampling.y() != 1 {
                return Err(ExrError::Unsupported {
                    path: path.to_path_buf(),
                    feature: Unsupported::Subsampled { channel: name, x: ch.sampling.x(), y: ch.sampling.y() },
                });
            }
            let id = [part_name.as_str(), parsed.layer.as_str()]
                .iter()
                .filter(|s| !s.is_empty())
                .copied()
                .collect::<Vec<_>>()
                .join(".");
            let entry = layers.entry(id).or_default();
            entry.bands.push((ChannelRef { part, channel: index }, parsed.kind));
            if !entry.units.contains(&parsed.unit) {
                entry.units.push(parsed.unit);
            }
        }
    }
    Ok(Grouped { channels, layers })
}

/// The spectral layer to read: the one named in the options (full id or last component), the
/// only one, or none (then the file is read as colour).
fn choose_layer(
    path: &Path,
    options: &ReadOptions,
    layers: &mut BTreeMap<String, LayerChannels>,
    layer_ids: &[String],
) -> Result<Option<(String, LayerChannels)>, ExrError> {
    match &options.layer {
        Some(wanted) => {
            // Not a spectral layer: the colour plan looks for it (a view of a multi-view file),
            // and names every layer when it is nowhere.
            let key = layer_ids.iter().find(|id| *id == wanted || id.rsplit('.').next() == Some(wanted.as_str()));
            Ok(key.and_then(|key| layers.remove_entry(key)))
        }
        None if layers.len() > 1 => {
            Err(ExrError::SeveralLayers { path: path.to_path_buf(), layers: layer_ids.to_vec() })
        }
        None => Ok(layers.pop_first()),
    }
}

/// Decodes every part and channel with the `exr` crate, reporting progress; a `Break` from
/// `on_progress` stops the reader at its next read.
fn decode<R: Read + Seek + Send>(
    reader: R,
    path: &Path,
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<DecodedImage, ExrError> {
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
    Ok(image)
}

/// What the header says to build.
pub(super) enum Plan {
    /// Bands of the chosen spectral layer.
    Spectral(SpectralPlan),
    /// R,G,B or X,Y,Z channels.
    Colour(ColourPlan),
}

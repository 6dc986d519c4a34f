//! Decoding a scan-line part whose channels are subsampled (the chroma of a luminance/chroma
//! image), which the `exr` crate's image reader does not: its chunks are read one by one and
//! decompressed by the crate's own codecs, told the chunk's true size, and split into each
//! channel's rows by the OpenEXR rule (Technical Introduction, "Image Channels and Sampling
//! Rates": a channel sampled `sx × sy` has a sample at the pixels whose x is a multiple of `sx`
//! and whose y is a multiple of `sy`; a chunk stores, row by row, each channel's samples of
//! that row in channel order).

use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;
use std::path::Path;

use exr::compression::Compression;
use exr::meta::attribute::SampleType;
use exr::meta::header::Header;
use exr::meta::BlockDescription;

use super::b44::{undo_b44, B44Channel};
use super::chunk_table::part_offsets;
use super::error::{map_exr_error, ExrError, InvalidContent, Unsupported};
use super::file_bounds::multiples_in;
use super::placer::Plane;
use super::ChannelRef;

/// The compressions whose codec keeps subsampled rows apart: the `exr` crate's byte-wise ones
/// and PIZ (which sizes each channel by its sampling), and B44/B44A decoded here ([`super::b44`]).
fn handles_subsampling(c: Compression) -> bool {
    matches!(
        c,
        Compression::Uncompressed
            | Compression::RLE
            | Compression::ZIP1
            | Compression::ZIP16
            | Compression::PIZ
            | Compression::B44
            | Compression::B44A
    )
}

/// Whether a part has a channel sampled other than 1×1.
pub(super) fn is_subsampled(header: &Header) -> bool {
    header.channels.list.iter().any(|c| c.sampling.x() != 1 || c.sampling.y() != 1)
}

/// The planes of `wanted` (channels of one part), in that order, read chunk by chunk; the
/// offset tables start at `tables_start`.
pub(super) fn read_planes<R: Read + Seek>(
    mut reader: R,
    path: &Path,
    headers: &[Header],
    tables_start: u64,
    wanted: &[ChannelRef],
    on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<Vec<Plane>, ExrError> {
    let Some(part) = wanted.first().map(|c| c.part) else { return Ok(Vec::new()) };
    let header = &headers[part];
    let unsupported = |feature: Unsupported| ExrError::Unsupported { path: path.to_path_buf(), feature };
    if matches!(header.blocks, BlockDescription::Tiles(_)) {
        return Err(unsupported(Unsupported::SubsampledTiles));
    }
    if !handles_subsampling(header.compression) {
        return Err(unsupported(Unsupported::SubsampledCompression(format!("{:?}", header.compression))));
    }
    let part_layout = PartLayout::of(header);
    let mut planes: Vec<Plane> = wanted.iter().map(|c| part_layout.empty_plane(c.channel)).collect();
    // The crate's block reader validates the headers, which refuses subsampling: the offset
    // tables and chunks are read here (OpenEXR file layout: after the headers, one table of u64
    // chunk positions per part; a chunk is [part number if multi-part], y, size, bytes).
    let io = |source| ExrError::Io { path: path.to_path_buf(), source };
    let file_len = reader.seek(SeekFrom::End(0)).map_err(io)?;
    let offsets =
        part_offsets(&mut reader, headers, tables_start, part).map_err(|e| map_exr_error(path, e.into(), false))?;
    let total = offsets.len().max(1) as f64;
    let mut sized = header.clone();
    for (done, offset) in offsets.into_iter().enumerate() {
        let chunk = Chunk { offset, file_len, multi_part: headers.len() > 1, part };
        let (y0, lines, raw) = chunk.read(&mut reader, path, &part_layout, &mut sized)?;
        let bytes = part_layout.chunk_bytes(y0, lines);
        split_rows(&raw, &part_layout.channels, wanted, &mut planes, y0, lines).ok_or_else(|| {
            invalid(path, format!("the scan-line block at y = {y0} holds {} bytes, not {bytes}", raw.len()))
        })?;
        if on_progress((done + 1) as f64 / total).is_break() {
            return Err(ExrError::Cancelled { path: path.to_path_buf() });
        }
    }
    Ok(planes)
}

/// Where a part's samples are: its data window and each channel's layout.
struct PartLayout {
    origin: (i64, i64),
    size: (i64, i64),
    compression: Compression,
    channels: Vec<ChannelLayout>,
}

impl PartLayout {
    fn of(header: &Header) -> Self {
        let origin =
            (i64::from(header.own_attributes.layer_position.x()), i64::from(header.own_attributes.layer_position.y()));
        let (w, h) = (header.layer_size.x() as i64, header.layer_size.y() as i64);
        let first = |o: i64, step: usize| (o + step as i64 - 1).div_euclid(step as i64) * step as i64;
        let channels = header
            .channels
            .list
            .iter()
            .map(|c| {
                let step = (c.sampling.x().max(1), c.sampling.y().max(1));
                let cols = multiples_in(origin.0, w, step.0) as usize;
                ChannelLayout {
                    step,
                    cols,
                    first: (first(origin.0, step.0), first(origin.1, step.1)),
                    sample_type: c.sample_type,
                    p_linear: c.quantize_linearly,
                }
            })
            .collect();
        Self { origin, size: (w, h), compression: header.compression, channels }
    }

    /// A zeroed plane for channel `index`.
    fn empty_plane(&self, index: usize) -> Plane {
        let l = &self.channels[index];
        let rows = multiples_in(self.origin.1, self.size.1, l.step.1) as usize;
        Plane { origin: l.first, step: l.step, cols: l.cols, rows, data: vec![0.0; l.cols * rows] }
    }

    /// The channels as B44 decodes them.
    fn b44_channels(&self) -> Vec<B44Channel> {
        let channel = |l: &ChannelLayout| B44Channel {
            cols: l.cols,
            y_step: l.step.1,
            sample_bytes: l.sample_type.bytes_per_sample(),
            p_linear: l.p_linear,
        };
        self.channels.iter().map(channel).collect()
    }

    /// The bytes of a block of `lines` rows from `y0`: each channel's samples of each row it has.
    fn chunk_bytes(&self, y0: i64, lines: i64) -> usize {
        self.channels
            .iter()
            .map(|l| multiples_in(y0, lines, l.step.1) as usize * l.cols * l.sample_type.bytes_per_sample())
            .sum()
    }
}

/// One chunk of a part, at `offset` in a file of `file_len` bytes.
struct Chunk {
    offset: u64,
    file_len: u64,
    multi_part: bool,
    part: usize,
}

impl Chunk {
    /// Reads and decompresses the chunk: its first row, its row count, and its raw bytes.
    fn read<R: Read + Seek>(
        &self,
        reader: &mut R,
        path: &Path,
        layout: &PartLayout,
        sized: &mut Header,
    ) -> Result<(i64, i64, Vec<u8>), ExrError> {
        let unsupported = |feature: Unsupported| ExrError::Unsupported { path: path.to_path_buf(), feature };
        let eof = |e: std::io::Error| map_exr_error(path, e.into(), false);
        reader
            .seek(SeekFrom::Start(self.offset))
            .map_err(|source| ExrError::Io { path: path.to_path_buf(), source })?;
        let mut int = || -> Result<i32, ExrError> {
            let mut b = [0u8; 4];
            reader.read_exact(&mut b).map_err(eof)?;
            Ok(i32::from_le_bytes(b))
        };
        if self.multi_part && int()? as i64 != self.part as i64 {
            return Err(invalid(path, format!("the chunk at byte {} belongs to another part", self.offset)));
        }
        let y0 = i64::from(int()?);
        let size = int()?;
        let (w, h) = layout.size;
        let lines = (layout.compression.scan_lines_per_block() as i64).min(layout.origin.1 + h - y0);
        if y0 < layout.origin.1 || lines <= 0 {
            return Err(invalid(path, format!("scan-line block at y = {y0} lies outside the data window")));
        }
        let bytes = layout.chunk_bytes(y0, lines);
        // OpenEXR stores a chunk raw where compressing would not shrink it.
        if size < 0 || size as usize > bytes || self.offset.saturating_add(size as u64) > self.file_len {
            return Err(invalid(path, format!("the scan-line block at y = {y0} claims {size} bytes")));
        }
        let mut compressed = vec![0u8; size as usize];
        reader.read_exact(&mut compressed).map_err(eof)?;
        if matches!(layout.compression, Compression::B44 | Compression::B44A) && compressed.len() < bytes {
            let raw = undo_b44(&compressed, &layout.b44_channels(), y0, lines).ok_or_else(|| {
                invalid(
                    path,
                    format!("the B44 block at y = {y0} ends before its {} channels do", layout.channels.len()),
                )
            })?;
            return Ok((y0, lines, raw));
        }
        let section = exr::meta::attribute::IntegerBounds {
            position: exr::math::Vec2(0, (y0 - layout.origin.1) as i32),
            size: exr::math::Vec2(w as usize, lines as usize),
        };
        let area = section.size.area();
        // PIZ sizes each channel as (block size / sampling), which is the OpenEXR rule only
        // where the sampling divides the block; elsewhere it would misread.
        if layout.compression == Compression::PIZ && piz_bytes(&layout.channels, w as usize, lines as usize) != bytes {
            return Err(unsupported(Unsupported::SubsampledPizBlock { width: w, lines }));
        }
        if area == 0 || !bytes.is_multiple_of(area) {
            return Err(unsupported(Unsupported::SubsampledBlockBytes { width: w, lines, bytes }));
        }
        // The codec sizes its output by bytes per pixel × area: tell it the chunk's true size.
        sized.channels.bytes_per_pixel = bytes / area;
        let raw = layout
            .compression
            .decompress_image_section_from_le(sized, compressed, section, false)
            .map_err(|e| map_exr_error(path, e, false))?;
        Ok((y0, lines, raw))
    }
}

fn invalid(path: &Path, what: String) -> ExrError {
    ExrError::Invalid { path: path.to_path_buf(), reason: InvalidContent::Decoder(what) }
}

/// Where a channel's samples are.
struct ChannelLayout {
    step: (usize, usize),
    cols: usize,
    first: (i64, i64),
    sample_type: SampleType,
    /// OpenEXR's `pLinear` flag, which B44 uses.
    p_linear: bool,
}

/// The bytes PIZ's decoder expects of a `w × lines` block: each channel (w / sx) × (lines / sy).
fn piz_bytes(layout: &[ChannelLayout], w: usize, lines: usize) -> usize {
    layout.iter().map(|l| (w / l.step.0) * (lines / l.step.1) * l.sample_type.bytes_per_sample()).sum()
}

/// Copies the wanted channels' rows of a decompressed block into their planes; `None` when the
/// block is shorter than its rows.
fn split_rows(
    raw: &[u8],
    layout: &[ChannelLayout],
    wanted: &[ChannelRef],
    planes: &mut [Plane],
    y0: i64,
    lines: i64,
) -> Option<()> {
    let mut at = 0usize;
    for y in y0..y0 + lines {
        for (index, l) in layout.iter().enumerate() {
            if y.rem_euclid(l.step.1 as i64) != 0 {
                continue;
            }
            let size = l.sample_type.bytes_per_sample();
            let row_bytes = raw.get(at..at + l.cols * size)?;
            at += l.cols * size;
            for (_, plane) in wanted.iter().zip(planes.iter_mut()).filter(|(c, _)| c.channel == index) {
                let row = ((y - plane.origin.1) / plane.step.1 as i64) as usize;
                let out = plane.data.get_mut(row * plane.cols..(row + 1) * plane.cols)?;
                for (v, b) in out.iter_mut().zip(row_bytes.chunks_exact(size)) {
                    *v = match l.sample_type {
                        SampleType::F16 => exr::prelude::f16::from_ne_bytes([b[0], b[1]]).to_f32(),
                        SampleType::F32 => f32::from_ne_bytes([b[0], b[1], b[2], b[3]]),
                        SampleType::U32 => u32::from_ne_bytes([b[0], b[1], b[2], b[3]]) as f32,
                    };
                }
            }
        }
    }
    (at == raw.len()).then_some(())
}

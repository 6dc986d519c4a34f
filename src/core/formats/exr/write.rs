//! Writing OpenEXR files, atomically: spectral cubes in the Fichet et al. (JCGT 10(3), 2021)
//! layout, with their exact bin limits in the `spectoneBins` attribute, and float XYZ images
//! with the XYZ `chromaticities` of OpenEXR's `ImfChromaticities.h` convention (red (1, 0),
//! green (0, 1), blue (0, 0), white (1/3, 1/3)).
//!
//! Blocks are cut straight from the image and compressed on every core, so writing never copies
//! the image into per-channel planes first: the extra memory is the blocks in flight.
//! Uncompressed, ZIP and ZIPS blocks are encoded by spectone ([`super::scanline_blocks`], ZIP by
//! libdeflate), the others by the `exr` crate's block API (`ChunksWriter::compress_all_blocks_parallel`).

use std::fs::File;
use std::io::BufWriter;
use std::ops::Range;
use std::path::Path;

use exr::block::writer::{ChunkWriter, ChunksWriter};
use exr::block::UncompressedBlock;
use exr::error::UnitResult;
use exr::math::Vec2;
use exr::meta::attribute::{AttributeValue, ChannelDescription, Chromaticities, LineOrder, SampleType, Text};
use exr::meta::header::{Header, ImageAttributes, LayerAttributes};
use exr::meta::BlockDescription;
use exr::meta::MetaData;
use exr::prelude::SmallVec;

use super::bins_attribute::{bins_text, BINS_ATTRIBUTE};
use super::compression::OutputCompression;
use super::scanline_blocks::{encodes, write_scanline_blocks};
use crate::core::render::export::{write_atomically, EncodeError, ExportError};
use crate::core::spectral::bins::Bins;
use crate::core::spectral::bispectral::BispectralImage;
use crate::core::spectral::image::{Quantity, SpectralImage, XyzImage};

/// A band name's wavelength: six decimals with a decimal comma, as ART writes (`550,000000nm`).
///
/// Example: 380.5 → `380,500000nm`.
pub fn wavelength_text(lambda_nm: f64) -> String {
    format!("{lambda_nm:.6}nm").replace('.', ",")
}

/// How to write: overwrite or not, and the compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WriteOptions {
    /// Replace an existing file.
    pub force: bool,
    /// The file's compression.
    pub compression: OutputCompression,
}

/// Writes `image` as a spectral EXR: `S0.<λ>` (radiance) or `T.<λ>` (reflectance) at the bin
/// centres, FLOAT, and the bin limits as `spectoneBins`, so that spectone reads back exactly
/// these bins even when they have gaps or uneven widths (other readers see only the centres).
pub fn write_spectral_exr(image: &SpectralImage, path: &Path, options: WriteOptions) -> Result<u64, ExportError> {
    let prefix = match image.quantity() {
        Quantity::Radiance => "S0",
        Quantity::Reflectance => "T",
    };
    let names =
        image.bins().as_slice().iter().map(|bin| format!("{prefix}.{}", wavelength_text(bin.centre()))).collect();
    let (w, b, data) = (image.width(), image.bins().len(), image.data());
    let emissive = image.quantity() == Quantity::Radiance;
    let layout = FileLayout::Spectral { emissive, bins: image.bins() };
    let line = |band: usize, pixels: Range<usize>, bytes: &mut Vec<u8>| {
        append_le(bytes, data[pixels.start * b..pixels.end * b].iter().skip(band).step_by(b).copied());
    };
    let planes = Planes { size: (w, image.height()), names, line: &line };
    write_float_exr(path, options, planes, layout)
}

/// Writes a bispectral image: `T.<λ>` diagonal channels plus `T.<λi>.<λo>` reradiation channels,
/// and the diagonal's bin limits as `spectoneBins`.
pub fn write_bispectral_exr(image: &BispectralImage, path: &Path, options: WriteOptions) -> Result<u64, ExportError> {
    let diag = image.diagonal();
    let bins = diag.bins().as_slice();
    let b = bins.len();
    let mut names: Vec<String> = bins.iter().map(|bin| format!("T.{}", wavelength_text(bin.centre()))).collect();
    for &(i, o) in image.entries() {
        names.push(format!("T.{}.{}", wavelength_text(bins[i].centre()), wavelength_text(bins[o].centre())));
    }
    let e = image.entries().len();
    let (diagonal, values) = (diag.data(), image.values());
    let line = |channel: usize, pixels: Range<usize>, bytes: &mut Vec<u8>| {
        let (samples, stride, slot) = if channel < b { (diagonal, b, channel) } else { (values, e, channel - b) };
        append_le(
            bytes,
            samples[pixels.start * stride..pixels.end * stride].iter().skip(slot).step_by(stride).copied(),
        );
    };
    let layout = FileLayout::Spectral { emissive: false, bins: diag.bins() };
    write_float_exr(path, options, Planes { size: (diag.width(), diag.height()), names, line: &line }, layout)
}

/// Writes float `X`, `Y`, `Z` channels with the XYZ chromaticities.
pub fn write_xyz_exr(xyz: &XyzImage, path: &Path, options: WriteOptions) -> Result<u64, ExportError> {
    let line = xyz_line(xyz.data());
    let planes = Planes { size: (xyz.width(), xyz.height()), names: xyz_names(), line: &line };
    write_float_exr(path, options, planes, xyz_layout())
}

/// The channel names of an XYZ file.
fn xyz_names() -> Vec<String> {
    ["X", "Y", "Z"].map(String::from).to_vec()
}

/// The XYZ file's chromaticities (see the module's documentation).
fn xyz_layout() -> FileLayout<'static> {
    FileLayout::Xyz(Chromaticities {
        red: Vec2(1.0, 0.0),
        green: Vec2(0.0, 1.0),
        blue: Vec2(0.0, 0.0),
        white: Vec2(1.0 / 3.0, 1.0 / 3.0),
    })
}

/// The lines of XYZ pixels `data` as float planes: X, Y or Z (channel 0, 1, 2) at `pixels`.
fn xyz_line(data: &[[f32; 3]]) -> impl Fn(usize, Range<usize>, &mut Vec<u8>) + Sync + '_ {
    move |c, pixels, bytes| append_le(bytes, data[pixels].iter().map(|p| p[c]))
}

/// The header [`write_xyz_exr`] writes for a `size` image in `compression`, and the order of
/// its channels (as [`append_xyz_block`] takes it).
pub(super) fn xyz_header(size: (usize, usize), compression: OutputCompression) -> (Header, Vec<usize>) {
    header(size, &xyz_names(), compression, xyz_layout())
}

/// Appends the bytes of the XYZ lines `xyz` (rows of `width` pixels) as a block of an XYZ file
/// holds them, with `order` from [`xyz_header`]: the bytes [`write_xyz_exr`] writes for them.
pub(super) fn append_xyz_block(xyz: &[[f32; 3]], width: usize, order: &[usize], bytes: &mut Vec<u8>) {
    block_bytes(&xyz_line(xyz), width, order, 0..xyz.len() / width.max(1), bytes);
}

/// What the header declares besides the channels.
enum FileLayout<'a> {
    /// Spectral layout: radiance (`emissiveUnits`) or reflectance, and the bins of the bands.
    Spectral { emissive: bool, bins: &'a Bins },
    /// Colour: X, Y, Z with these chromaticities.
    Xyz(Chromaticities),
}

/// `line(channel, pixels, bytes)` appends the little-endian samples of `channel` at the pixel
/// indices (y·width + x) `pixels`, which lie on one line.
type LineBytes<'a> = &'a (dyn Fn(usize, Range<usize>, &mut Vec<u8>) + Sync);

/// An image seen as float planes, a line of a channel at a time.
struct Planes<'a> {
    size: (usize, usize),
    names: Vec<String>,
    line: LineBytes<'a>,
}

/// Appends `samples` to `bytes` as little-endian f32, as OpenEXR stores FLOAT samples.
fn append_le(bytes: &mut Vec<u8>, samples: impl ExactSizeIterator<Item = f32>) {
    // Sized first and filled by slot: `extend_from_slice` per sample checks the capacity each
    // time, and that loop was most of the time an uncompressed XYZ file took to write.
    let start = bytes.len();
    bytes.resize(start + 4 * samples.len(), 0);
    for (slot, sample) in bytes[start..].chunks_exact_mut(4).zip(samples) {
        slot.copy_from_slice(&sample.to_le_bytes());
    }
}

/// The one header of a FLOAT scanline file of `size` with channels `names` sorted by name (as
/// OpenEXR requires), and the plane index of each sorted channel.
fn header(
    size: (usize, usize),
    names: &[String],
    compression: OutputCompression,
    layout: FileLayout<'_>,
) -> (Header, Vec<usize>) {
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by(|&a, &b| names[a].cmp(&names[b]));
    let channels: SmallVec<[ChannelDescription; 5]> =
        order.iter().map(|&i| ChannelDescription::new(Text::from(names[i].as_str()), SampleType::F32, true)).collect();
    let mut attributes = LayerAttributes::default();
    let mut text = |name: &str, value: &str| {
        attributes.other.insert(Text::from(name), AttributeValue::Text(Text::from(value)));
    };
    let mut shared = ImageAttributes::with_size(size);
    match layout {
        FileLayout::Spectral { emissive, bins } => {
            text("spectralLayoutVersion", "1.0");
            if emissive {
                text("emissiveUnits", "W.m^-2.sr^-1");
            }
            text(BINS_ATTRIBUTE, &bins_text(bins));
        }
        FileLayout::Xyz(chromaticities) => shared.chromaticities = Some(chromaticities),
    }
    let header = Header::new(Text::from(""), size, channels)
        .with_encoding(compression.to_exr(), BlockDescription::ScanLines, LineOrder::Increasing)
        .with_attributes(attributes)
        .with_shared_attributes(shared);
    (header, order)
}

/// Appends the bytes of `lines` (of `width` pixels) as OpenEXR lays them out in a scanline
/// block: for each line, its samples of each channel in name order (`order`, from [`header`]).
fn block_bytes(line: LineBytes<'_>, width: usize, order: &[usize], lines: Range<usize>, bytes: &mut Vec<u8>) {
    for y in lines {
        for &plane in order {
            line(plane, y * width..(y + 1) * width, bytes);
        }
    }
}

/// Writes the one-part file of `header` atomically (see [`write_atomically`]), its chunks
/// handed to the file by `chunks`.
pub(super) fn write_exr_file(
    path: &Path,
    force: bool,
    header: Header,
    chunks: impl FnOnce(MetaData, &mut ChunkWriter<&mut BufWriter<File>>) -> UnitResult,
) -> Result<u64, ExportError> {
    write_atomically(path, force, |writer| {
        exr::block::write(writer, std::iter::once(header).collect(), true, chunks)
            .map_err(|e| EncodeError::Io(std::io::Error::other(e.to_string())))
    })
}

fn write_float_exr(
    path: &Path,
    options: WriteOptions,
    planes: Planes<'_>,
    layout: FileLayout<'_>,
) -> Result<u64, ExportError> {
    let (header, order) = header(planes.size, &planes.names, options.compression, layout);
    let width = planes.size.0;
    write_exr_file(path, options.force, header, |meta, chunks| {
        if encodes(options.compression) {
            let fill = |lines: Range<usize>, bytes: &mut Vec<u8>| block_bytes(planes.line, width, &order, lines, bytes);
            return write_scanline_blocks(chunks, planes.size.1, options.compression, &fill);
        }
        let channels = &meta.headers[0].channels;
        let mut line_bytes = Vec::new();
        let blocks = meta.collect_ordered_block_data(|index| {
            UncompressedBlock::collect_block_data_from_lines(channels, index, |line| {
                let (x, y) = (line.location.position.x(), line.location.position.y());
                let start = y * width + x;
                line_bytes.clear();
                (planes.line)(order[line.location.channel], start..start + line.location.sample_count, &mut line_bytes);
                line.value.copy_from_slice(&line_bytes);
            })
        });
        chunks.on_progress(|_| ()).compress_all_blocks_parallel(&meta, blocks)
    })
}

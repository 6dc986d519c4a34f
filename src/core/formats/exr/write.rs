//! Writing OpenEXR files, atomically: spectral cubes in the Fichet et al. (JCGT 10(3), 2021)
//! layout, with their exact bin limits in the `spectoneBins` attribute, and float XYZ images
//! with the XYZ `chromaticities` of OpenEXR's `ImfChromaticities.h` convention (red (1, 0),
//! green (0, 1), blue (0, 0), white (1/3, 1/3)).
//!
//! Blocks are cut straight from the image and compressed on every core, so writing never copies
//! the image into per-channel planes first: the extra memory is the blocks in flight. ZIP and
//! ZIPS blocks are deflated by libdeflate ([`super::zip_blocks`]), the others by the `exr`
//! crate's block API (`ChunksWriter::compress_all_blocks_parallel`).

use std::path::Path;

use exr::block::writer::ChunksWriter;
use exr::block::UncompressedBlock;
use exr::math::Vec2;
use exr::meta::attribute::{AttributeValue, ChannelDescription, Chromaticities, LineOrder, SampleType, Text};
use exr::meta::header::{Header, ImageAttributes, LayerAttributes};
use exr::meta::BlockDescription;
use exr::prelude::SmallVec;

use super::bins_attribute::{bins_text, BINS_ATTRIBUTE};
use super::compression::OutputCompression;
use super::zip_blocks::write_zip_blocks;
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
    let planes = Planes { size: (w, image.height()), names, sample: &|band, i| data[i * b + band] };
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
    let sample = |channel: usize, i: usize| {
        if channel < b {
            diagonal[i * b + channel]
        } else {
            values[i * e + channel - b]
        }
    };
    let layout = FileLayout::Spectral { emissive: false, bins: diag.bins() };
    write_float_exr(path, options, Planes { size: (diag.width(), diag.height()), names, sample: &sample }, layout)
}

/// Writes float `X`, `Y`, `Z` channels with the XYZ chromaticities.
pub fn write_xyz_exr(xyz: &XyzImage, path: &Path, options: WriteOptions) -> Result<u64, ExportError> {
    let chromaticities = Chromaticities {
        red: Vec2(1.0, 0.0),
        green: Vec2(0.0, 1.0),
        blue: Vec2(0.0, 0.0),
        white: Vec2(1.0 / 3.0, 1.0 / 3.0),
    };
    let names = ["X", "Y", "Z"].map(String::from).to_vec();
    let data = xyz.data();
    let planes = Planes { size: (xyz.width(), xyz.height()), names, sample: &|c, i| data[i][c] };
    write_float_exr(path, options, planes, FileLayout::Xyz(chromaticities))
}

/// What the header declares besides the channels.
enum FileLayout<'a> {
    /// Spectral layout: radiance (`emissiveUnits`) or reflectance, and the bins of the bands.
    Spectral { emissive: bool, bins: &'a Bins },
    /// Colour: X, Y, Z with these chromaticities.
    Xyz(Chromaticities),
}

/// An image seen as float planes: `sample(channel, pixel index y·width + x)`.
struct Planes<'a> {
    size: (usize, usize),
    names: Vec<String>,
    sample: &'a (dyn Fn(usize, usize) -> f32 + Sync),
}

/// The one header of a FLOAT scanline file with `planes`' channels sorted by name (as OpenEXR
/// requires), and the plane index of each sorted channel.
fn header(planes: &Planes<'_>, compression: OutputCompression, layout: FileLayout<'_>) -> (Header, Vec<usize>) {
    let mut order: Vec<usize> = (0..planes.names.len()).collect();
    order.sort_by(|&a, &b| planes.names[a].cmp(&planes.names[b]));
    let channels: SmallVec<[ChannelDescription; 5]> = order
        .iter()
        .map(|&i| ChannelDescription::new(Text::from(planes.names[i].as_str()), SampleType::F32, true))
        .collect();
    let mut attributes = LayerAttributes::default();
    let mut text = |name: &str, value: &str| {
        attributes.other.insert(Text::from(name), AttributeValue::Text(Text::from(value)));
    };
    let mut shared = ImageAttributes::with_size(planes.size);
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
    let header = Header::new(Text::from(""), planes.size, channels)
        .with_encoding(compression.to_exr(), BlockDescription::ScanLines, LineOrder::Increasing)
        .with_attributes(attributes)
        .with_shared_attributes(shared);
    (header, order)
}

fn write_float_exr(
    path: &Path,
    options: WriteOptions,
    planes: Planes<'_>,
    layout: FileLayout<'_>,
) -> Result<u64, ExportError> {
    let (header, order) = header(&planes, options.compression, layout);
    let width = planes.size.0;
    write_atomically(path, options.force, |writer| {
        exr::block::write(writer, std::iter::once(header).collect(), true, |meta, chunks| {
            if options.compression.is_zip() {
                let lines_per_block = options.compression.to_exr().scan_lines_per_block();
                let fill = |lines: std::ops::Range<usize>, bytes: &mut Vec<u8>| {
                    for y in lines {
                        for &plane in &order {
                            let row = (y * width..(y + 1) * width).map(|i| (planes.sample)(plane, i));
                            bytes.extend(row.flat_map(f32::to_le_bytes));
                        }
                    }
                };
                return write_zip_blocks(chunks, planes.size.1, lines_per_block, &fill);
            }
            let channels = &meta.headers[0].channels;
            let mut line_buffer = Vec::new();
            let blocks = meta.collect_ordered_block_data(|index| {
                UncompressedBlock::collect_block_data_from_lines(channels, index, |line| {
                    let (x, y) = (line.location.position.x(), line.location.position.y());
                    let plane = order[line.location.channel];
                    let start = y * width + x;
                    line_buffer.clear();
                    line_buffer.extend((start..start + line.location.sample_count).map(|i| (planes.sample)(plane, i)));
                    line.write_samples_from_slice(&line_buffer).expect("a line holds sample_count samples");
                })
            });
            chunks.on_progress(|_| ()).compress_all_blocks_parallel(&meta, blocks)
        })
        .map_err(|e| EncodeError::Io(std::io::Error::other(e.to_string())))
    })
}

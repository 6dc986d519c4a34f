//! A one-page calibrated TIFF (a GeoTIFF with GDAL's band metadata, an EnMAP image) integrated
//! from its file a row of chunks at a time, never held whole: the `tiff` crate decodes one strip or tile at a time
//! (`Decoder::read_chunk`); chunky chunks hold every band, planar ones one band each (TIFF 6.0,
//! PlanarConfiguration 2: all of band 0's chunks, then band 1's, …), so only the kept bands'
//! chunks are read. Each sample goes through the whole read's own conversion
//! ([`multiband_tiff::calibrated`]) and the rows are integrated in parallel by the row kernel, so
//! both paths give the same bits. Several pages, or a TIFF without GDAL's band metadata (whose
//! samples are scaled page by page), are read whole.

use std::fs::File;
use std::io::BufReader;
use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};

use ::tiff::decoder::{Decoder, Limits};
use ::tiff::tags::Tag;
use rayon::prelude::*;

use super::band_stack::{BandStackError, BandStackOptions, LayoutError};
use super::envi::band_plan::BandPlan;
use super::gdal_metadata::{nodata, GdalMetadata};
use super::multiband_tiff::{self, as_stored, calibrated, gdal_conversion, gdal_tags, Calibration};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::image::{Quantity, XyzImage};
use crate::core::spectral::xyz::RowKernel;

/// TIFF 6.0's PlanarConfiguration value of planar (one band a chunk) storage.
const PLANAR: u16 = 2;

/// A GeoTIFF opened for streaming.
#[derive(Debug, Clone)]
pub struct TiffStream {
    path: PathBuf,
    /// Width and height.
    size: (usize, usize),
    bins: Bins,
    quantity: Quantity,
    /// The file band of each kept band, in the bins' order.
    file_bands: Vec<usize>,
    /// The calibration of each kept band.
    calibrations: Vec<Calibration>,
    /// The unit factor after the calibration.
    factor: f64,
    /// The raw no-data value.
    nodata: Option<f32>,
    /// Bands per pixel in the file.
    samples: usize,
    /// Whether each chunk holds one band.
    planar: bool,
    /// A chunk's width and height (strips: the image's width and the rows per strip).
    chunk: (usize, usize),
    /// The memory budget (for regions).
    limit: u64,
}

/// Opens the TIFF at `path` for streaming, checking what [`multiband_tiff::read_multiband_tiff`]
/// checks before it reads a sample; `None` for a TIFF that is read whole (several pages, no
/// GDAL band metadata).
pub fn open_tiff_stream(path: &Path, options: &BandStackOptions) -> Result<Option<TiffStream>, BandStackError> {
    let (metadata, nodata_text) = gdal_tags(path)?;
    let tag_error = |tag, reason| BandStackError::GdalTag { path: path.to_path_buf(), tag, reason };
    let metadata =
        metadata.map(|xml| GdalMetadata::parse(&xml)).transpose().map_err(|e| tag_error("GDAL_METADATA", e))?;
    let nodata = nodata_text.as_deref().map(nodata).transpose().map_err(|e| tag_error("GDAL_NODATA", e))?;
    let Some(metadata) = metadata.filter(GdalMetadata::describes_bands) else { return Ok(None) };
    let Some(chunks) = Chunks::probe(path)? else { return Ok(None) };
    let conversion = gdal_conversion(path, options, &metadata, chunks.samples)?;
    let values = Conversion {
        plan: conversion.plan,
        calibrations: conversion.calibrations,
        factor: 1.0,
        nodata,
        quantity: options.quantity,
    };
    Ok(Some(TiffStream::new(path, chunks, values, options.max_memory)))
}

/// How a calibrated TIFF's samples become values (as [`multiband_tiff::calibrate`] takes them).
#[derive(Debug, Clone)]
pub struct Conversion {
    /// The bands kept and their bins.
    pub plan: BandPlan,
    /// Each file band's calibration.
    pub calibrations: Vec<Calibration>,
    /// The unit factor after the calibration.
    pub factor: f64,
    /// The raw no-data value.
    pub nodata: Option<f64>,
    /// Radiance or reflectance.
    pub quantity: Quantity,
}

/// How a one-page TIFF stores its samples.
#[derive(Debug, Clone, Copy)]
pub struct Chunks {
    /// Width and height.
    size: (usize, usize),
    /// Bands per pixel.
    pub samples: usize,
    /// Whether each chunk holds one band.
    planar: bool,
    /// A chunk's width and height.
    chunk: (usize, usize),
}

impl Chunks {
    /// The layout of the TIFF at `path`, its length checked against its chunks; `None` for one
    /// of several pages or a palette (read whole).
    pub fn probe(path: &Path) -> Result<Option<Chunks>, BandStackError> {
        let mut decoder = open_decoder(path)?;
        let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
        let colour = decoder.colortype().map_err(decode)?;
        if decoder.more_images() || matches!(colour, ::tiff::ColorType::Palette(_)) {
            return Ok(None);
        }
        let (w, h) = decoder.dimensions().map_err(decode)?;
        let planar = decoder.find_tag_unsigned::<u16>(Tag::PlanarConfiguration).map_err(decode)? == Some(PLANAR);
        let (cw, ch) = decoder.chunk_dimensions();
        if w == 0 || h == 0 || cw == 0 || ch == 0 {
            let reason = LayoutError::NoPixels { width: w, height: h, chunk_width: cw, chunk_height: ch };
            return Err(BandStackError::Layout { path: path.to_path_buf(), reason });
        }
        check_length(path, &mut decoder)?;
        let samples = usize::from(colour.num_samples());
        Ok(Some(Chunks { size: (w as usize, h as usize), samples, planar, chunk: (cw as usize, ch as usize) }))
    }
}

/// Refuses a file that ends before the last byte of a strip or tile its offset and byte-count
/// tags give (a decoder may not notice a cut compressed chunk).
fn check_length(path: &Path, decoder: &mut Decoder<BufReader<File>>) -> Result<(), BandStackError> {
    let decode = |e: ::tiff::TiffError| BandStackError::Decode { path: path.to_path_buf(), reason: e.into() };
    let (offsets, counts) = match decoder.get_chunk_type() {
        ::tiff::decoder::ChunkType::Strip => (Tag::StripOffsets, Tag::StripByteCounts),
        ::tiff::decoder::ChunkType::Tile => (Tag::TileOffsets, Tag::TileByteCounts),
    };
    let offsets = decoder.get_tag_u64_vec(offsets).map_err(decode)?;
    let counts = decoder.get_tag_u64_vec(counts).map_err(decode)?;
    let needed = offsets.iter().zip(&counts).map(|(o, c)| o.saturating_add(*c)).max().unwrap_or(0);
    let length = std::fs::metadata(path)
        .map_err(|source| BandStackError::Io {
            path: path.to_path_buf(),
            action: "cannot read the TIFF file's length",
            source,
        })?
        .len();
    if needed > length {
        return Err(BandStackError::Truncated { path: path.to_path_buf(), length, needed });
    }
    Ok(())
}

fn open_decoder(path: &Path) -> Result<Decoder<BufReader<File>>, BandStackError> {
    multiband_tiff::decoder(path, Limits::default())
}

impl TiffStream {
    /// The TIFF at `path`, stored as `chunks`, its samples made values by `conversion`, under the
    /// memory budget `limit`.
    pub fn new(path: &Path, chunks: Chunks, conversion: Conversion, limit: u64) -> Self {
        let calibrations = conversion.plan.file_bands.iter().map(|&b| conversion.calibrations[b]).collect();
        TiffStream {
            path: path.to_path_buf(),
            size: chunks.size,
            bins: conversion.plan.bins,
            quantity: conversion.quantity,
            file_bands: conversion.plan.file_bands,
            calibrations,
            factor: conversion.factor,
            nodata: conversion.nodata.map(|v| v as f32),
            samples: chunks.samples,
            planar: chunks.planar,
            chunk: chunks.chunk,
            limit,
        }
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Width and height.
    pub fn size(&self) -> (usize, usize) {
        self.size
    }

    /// The bins of the visible bands.
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// Radiance or reflectance (as the open options say).
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// Bytes reading the whole cube would hold (what `band_stack::check_memory` checks).
    pub fn whole_read_bytes(&self) -> u64 {
        let pixels = (self.size.0 as u64).saturating_mul(self.size.1 as u64);
        pixels.saturating_mul(self.samples as u64).saturating_mul(8).saturating_add(pixels.saturating_mul(12))
    }

    /// Bytes [`Self::integrate`] holds: the XYZ image and one row of chunks, decoded (as f32, every
    /// band of a chunky file, the kept ones of a planar one) and as values.
    pub fn streaming_bytes(&self) -> u64 {
        let pixels = (self.size.0 as u64).saturating_mul(self.size.1 as u64);
        pixels.saturating_mul(12).saturating_add(self.chunk_row_bytes())
    }

    /// Bytes of one row of chunks: one chunk decoded (at most 8 bytes a sample) and as f32, and
    /// the row's values.
    fn chunk_row_bytes(&self) -> u64 {
        let stored = if self.planar { 1 } else { self.samples } as u64;
        let chunk = (self.chunk.0 as u64).saturating_mul(self.chunk.1 as u64).saturating_mul(stored * 12);
        let values =
            (self.size.0 as u64).saturating_mul(self.chunk.1 as u64).saturating_mul(self.bins.len() as u64 * 4);
        chunk.saturating_add(values)
    }

    /// XYZ of every pixel by `kernel`, a row of chunks at a time (rows in parallel); `on_progress`
    /// gets the fraction of rows done and may cancel (then `None`).
    pub fn integrate<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Option<(XyzImage, K::Totals)>, BandStackError> {
        assert_eq!(kernel.values_per_pixel(), self.bins.len(), "kernel built for these bands");
        let (w, h) = self.size;
        let mut decoder = open_decoder(&self.path)?;
        let mut data = vec![[0.0f32; 3]; w * h];
        let mut totals = K::Totals::default();
        for (down, out) in data.chunks_mut(w * self.chunk.1).enumerate() {
            let values = self.chunk_row(&mut decoder, down, 0..w)?;
            let part = out
                .par_chunks_mut(w)
                .zip(values.par_chunks(w * self.bins.len()))
                .map(|(out, row)| kernel.integrate_row(row, out))
                .reduce(K::Totals::default, K::merge);
            totals = K::merge(totals, part);
            let done = down * self.chunk.1 + out.len() / w;
            if on_progress((done as f64 / h as f64).min(1.0)).is_break() {
                return Ok(None);
            }
        }
        let xyz = XyzImage::new(w, h, data)
            .map_err(|e| BandStackError::Layout { path: self.path.clone(), reason: e.into() })?;
        Ok(Some((xyz, totals)))
    }

    /// The values of `cols` × `rows`, band-interleaved, row-major; refused when they and a row
    /// of chunks would hold more than the budget.
    pub fn read_region(&self, cols: Range<usize>, rows: Range<usize>) -> Result<Vec<f32>, BandStackError> {
        let (width, height) = self.size;
        if cols.start >= cols.end || rows.start >= rows.end || cols.end > width || rows.end > height {
            let reason = LayoutError::RegionOutside { cols, rows, width, height };
            return Err(BandStackError::Layout { path: self.path.clone(), reason });
        }
        let region = (cols.len() as u64).saturating_mul(rows.len() as u64).saturating_mul(self.bins.len() as u64 * 4);
        OverMemoryLimit::check(region.saturating_add(self.chunk_row_bytes()), self.limit)
            .map_err(|memory| BandStackError::TooLarge { path: self.path.clone(), memory })?;
        let mut decoder = open_decoder(&self.path)?;
        let bands = self.bins.len();
        let mut out = Vec::with_capacity(cols.len() * rows.len() * bands);
        for down in rows.start / self.chunk.1..=(rows.end - 1) / self.chunk.1 {
            let values = self.chunk_row(&mut decoder, down, cols.clone())?;
            let first = down * self.chunk.1;
            let row_values = cols.len() * bands;
            for r in rows.start.max(first)..rows.end.min(first + self.chunk.1) {
                out.extend_from_slice(&values[(r - first) * row_values..(r - first + 1) * row_values]);
            }
        }
        Ok(out)
    }

    /// The values of columns `cols` of the rows of the `down`-th row of chunks, band-interleaved.
    fn chunk_row(
        &self,
        decoder: &mut Decoder<BufReader<File>>,
        down: usize,
        cols: Range<usize>,
    ) -> Result<Vec<f32>, BandStackError> {
        let (w, h) = self.size;
        let (cw, ch) = self.chunk;
        let (across, downs) = (w.div_ceil(cw), h.div_ceil(ch));
        let rows = ch.min(h - down * ch);
        let bands = self.bins.len();
        let mut values = vec![0.0f32; rows * cols.len() * bands];
        let planes: Vec<(usize, usize)> =
            if self.planar { self.file_bands.iter().map(|&b| (b, b * across * downs)).collect() } else { vec![(0, 0)] };
        for (plane, first_chunk) in planes {
            for a in cols.start / cw..=(cols.end - 1) / cw {
                let index = first_chunk + down * across + a;
                let chunk = decoder.read_chunk(index as u32).map_err(|e| BandStackError::Chunk {
                    path: self.path.clone(),
                    chunk: index,
                    reason: e.into(),
                })?;
                let decoded =
                    Decoded { index, raw: as_stored(chunk), width: cw.min(w - a * cw), rows, x0: a * cw, plane };
                self.place(&decoded, &cols, &mut values)?;
            }
        }
        Ok(values)
    }

    /// Converts `chunk`'s samples into `values`, the band-interleaved pixels of columns `cols`:
    /// every kept band of a chunky chunk, or the kept band that is a planar chunk's plane.
    fn place(&self, chunk: &Decoded, cols: &Range<usize>, values: &mut [f32]) -> Result<(), BandStackError> {
        let per_pixel = if self.planar { 1 } else { self.samples };
        let needed = chunk.width * chunk.rows * per_pixel;
        if chunk.raw.len() < needed {
            let reason = LayoutError::ShortChunk { chunk: chunk.index, found: chunk.raw.len(), needed };
            return Err(BandStackError::Layout { path: self.path.clone(), reason });
        }
        let bands = self.bins.len();
        for r in 0..chunk.rows {
            for x in chunk.x0.max(cols.start)..(chunk.x0 + chunk.width).min(cols.end) {
                let pixel = &chunk.raw[(r * chunk.width + x - chunk.x0) * per_pixel..][..per_pixel];
                let out = &mut values[(r * cols.len() + x - cols.start) * bands..][..bands];
                for (k, &b) in self.file_bands.iter().enumerate() {
                    let sample = match (self.planar, chunk.plane) {
                        (false, _) => pixel[b],
                        (true, plane) if plane == b => pixel[0],
                        (true, _) => continue,
                    };
                    out[k] = calibrated(sample, self.nodata, self.calibrations[k], self.factor).unwrap_or(f32::NAN);
                }
            }
        }
        Ok(())
    }
}

/// A decoded strip or tile: its index, samples as f32, width and rows of data, first column,
/// and the file band it holds when planar.
struct Decoded {
    index: usize,
    raw: Vec<f32>,
    width: usize,
    rows: usize,
    x0: usize,
    plane: usize,
}

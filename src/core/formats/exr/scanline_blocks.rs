//! The scanline blocks spectone encodes itself: uncompressed blocks (their bytes as they are)
//! and ZIP/ZIPS blocks deflated by libdeflate on every core.
//!
//! OpenEXR's ZIP compressor (`ImfZip.cpp`, `Zip::compress`; OpenEXRCore `internal_zip.c`): a
//! block's bytes (for each line, for each channel in name order, that line's samples in
//! little-endian) are split into the bytes at even and at odd positions, the two halves put one
//! after the other, each byte replaced by its difference to the byte before plus 128 (mod 256),
//! and the result deflated into a zlib stream at level 4 (`EXR_DEFAULT_ZLIB_COMPRESS_LEVEL`,
//! OpenEXRCore `compression.c`). A block that deflate cannot make smaller is stored as it is;
//! readers know it by its size (OpenEXR Technical Introduction, "Data Compression").
//!
//! The `exr` crate does the same with miniz_oxide, half as fast as libdeflate, the library that
//! OpenEXR itself compresses with since 3.2; the crate's compressor cannot be exchanged, so
//! spectone deflates the blocks and hands the crate finished chunks to place in the file. The crate
//! lays out uncompressed blocks one line at a time through a per-line callback; here each
//! block is filled whole, on the thread that writes it (a copy of its lines, too little work to
//! share out), and ZIP blocks on every core.

use std::ops::Range;

use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
use exr::block::writer::ChunksWriter;
use exr::error::UnitResult;
use libdeflater::{CompressionLvl, Compressor};
use rayon::prelude::*;

use super::compression::OutputCompression;

/// OpenEXR's zlib level for ZIP and ZIPS (`EXR_DEFAULT_ZLIB_COMPRESS_LEVEL`).
const ZLIB_LEVEL: i32 = 4;

/// Blocks compressed together before they are written, per core: enough to keep every core
/// busy, few enough that only a sliver of the output is held at once.
const BLOCKS_IN_FLIGHT_PER_CORE: usize = 8;

/// One thread's encoder and its scratch buffers, reused from block to block; `compressor` is
/// `None` for uncompressed blocks.
pub(super) struct Encoder {
    compressor: Option<Compressor>,
    raw: Vec<u8>,
    predicted: Vec<u8>,
    /// The raw bytes of the last block.
    last_len: usize,
}

impl Encoder {
    /// An encoder of `compression`'s blocks (one for which [`encodes`] holds).
    pub(super) fn new(compression: OutputCompression) -> Self {
        debug_assert!(encodes(compression), "{compression} blocks are the exr crate's to encode");
        let level = CompressionLvl::new(ZLIB_LEVEL).expect("4 is one of libdeflate's levels (0–12)");
        let compressor = (compression != OutputCompression::None).then(|| Compressor::new(level));
        Self { compressor, raw: Vec::new(), predicted: Vec::new(), last_len: 0 }
    }

    /// The stored bytes of the block whose little-endian bytes `fill` writes, in a new buffer
    /// the size of the last block's bytes (so that it is not grown by doublings).
    pub(super) fn block(&mut self, fill: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
        self.block_into(Vec::with_capacity(self.last_len), fill)
    }

    /// [`Self::block`] in `out` (its contents replaced): a buffer the caller chose, e.g. one
    /// allocated by the thread that will free it, whose allocator then reuses the memory
    /// instead of faulting in fresh pages for every block.
    pub(super) fn block_into(&mut self, mut out: Vec<u8>, fill: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
        out.clear();
        let Some(compressor) = &mut self.compressor else {
            fill(&mut out);
            self.last_len = out.len();
            return out;
        };
        self.raw.clear();
        fill(&mut self.raw);
        self.last_len = self.raw.len();
        reorder_and_predict(&self.raw, &mut self.predicted);
        out.resize(compressor.zlib_compress_bound(self.predicted.len()), 0);
        match compressor.zlib_compress(&self.predicted, &mut out) {
            Ok(length) if length < self.raw.len() => out.truncate(length),
            _ => {
                out.clear();
                out.extend_from_slice(&self.raw);
            }
        }
        out
    }
}

/// OpenEXR's byte transform before deflate: the bytes at even positions, then those at odd
/// positions, then each byte as its difference to the previous one plus 128.
///
/// ```text
/// [1, 2, 3, 4, 5] → reordered [1, 3, 5, 2, 4] → predicted [1, 130, 130, 125, 130]
/// ```
fn reorder_and_predict(raw: &[u8], out: &mut Vec<u8>) {
    out.clear();
    out.extend(raw.iter().step_by(2));
    out.extend(raw.iter().skip(1).step_by(2));
    let mut previous = out.first().copied().unwrap_or(0);
    for byte in out.iter_mut().skip(1) {
        let current = *byte;
        *byte = current.wrapping_sub(previous).wrapping_add(128);
        previous = current;
    }
}

/// Whether spectone encodes blocks of `compression` itself (see the module's documentation).
pub(super) fn encodes(compression: OutputCompression) -> bool {
    matches!(compression, OutputCompression::None | OutputCompression::Zip | OutputCompression::Zips)
}

/// Writes the `height` lines of a single-part scanline file whose data window starts at (0, 0),
/// in `compression`'s blocks (one for which [`encodes`] holds) in increasing y.
/// `fill(lines, bytes)` appends the little-endian bytes of `lines` as OpenEXR lays out a block.
pub(super) fn write_scanline_blocks(
    chunks: &mut (impl ChunksWriter + Send),
    height: usize,
    compression: OutputCompression,
    fill: &(dyn Fn(Range<usize>, &mut Vec<u8>) + Sync),
) -> UnitResult {
    let lines_per_block = lines_per_block(compression);
    let block_count = height.div_ceil(lines_per_block);
    let lines_of = |index: usize| index * lines_per_block..((index + 1) * lines_per_block).min(height);
    if compression == OutputCompression::None {
        // An uncompressed block is a copy of its lines: one thread fills each block and hands it
        // to the file, which is quicker than waking other threads for so little work.
        let mut encoder = Encoder::new(compression);
        for index in 0..block_count {
            let block = encoder.block(|bytes| fill(lines_of(index), bytes));
            write_blocks(chunks, lines_per_block, [(index, block)])?;
        }
        return Ok(());
    }
    let batch = rayon::current_num_threads() * BLOCKS_IN_FLIGHT_PER_CORE;
    let encode = |first: usize| -> Vec<(usize, Vec<u8>)> {
        (first..(first + batch).min(block_count))
            .into_par_iter()
            .map_init(
                || Encoder::new(compression),
                |encoder, index| (index, encoder.block(|bytes| fill(lines_of(index), bytes))),
            )
            .collect()
    };
    // Each batch is written while the next one is encoded.
    let mut encoded = Vec::new();
    for first in (0..block_count).step_by(batch) {
        let (written, next) = rayon::join(|| write_blocks(chunks, lines_per_block, encoded), || encode(first));
        written?;
        encoded = next;
    }
    write_blocks(chunks, lines_per_block, encoded)
}

/// Lines in one of `compression`'s blocks.
pub(super) fn lines_per_block(compression: OutputCompression) -> usize {
    compression.to_exr().scan_lines_per_block()
}

/// Hands encoded blocks, `(index, stored bytes)` in increasing index, to the file.
fn write_blocks(
    chunks: &mut impl ChunksWriter,
    lines_per_block: usize,
    blocks: impl IntoIterator<Item = (usize, Vec<u8>)>,
) -> UnitResult {
    blocks.into_iter().try_for_each(|(index, bytes)| write_block(chunks, lines_per_block, index, bytes))
}

/// Hands block `index`'s stored bytes to the file (blocks go in increasing index).
pub(super) fn write_block(
    chunks: &mut impl ChunksWriter,
    lines_per_block: usize,
    index: usize,
    compressed_pixels_le: Vec<u8>,
) -> UnitResult {
    let y_coordinate = i32::try_from(index * lines_per_block).expect("the header's height fits an i32");
    let block = CompressedBlock::ScanLine(CompressedScanLineBlock { y_coordinate, compressed_pixels_le });
    chunks.write_chunk(index, Chunk { layer_index: 0, compressed_block: block })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transform_reorders_then_predicts() {
        let mut out = Vec::new();
        reorder_and_predict(&[1, 2, 3, 4, 5], &mut out);
        assert_eq!(out, [1, 130, 130, 125, 130]);
        reorder_and_predict(&[], &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn flat_blocks_deflate_and_noise_is_stored_raw() {
        let mut deflater = Encoder::new(OutputCompression::Zip);
        let flat = deflater.block(|b| b.extend(std::iter::repeat_n(7u8, 4096)));
        assert!(flat.len() < 100, "{}", flat.len());
        // A xorshift sequence: deflate cannot shrink it, so the raw bytes are stored.
        let mut state = 0x2545_f491_u32;
        let noise: Vec<u8> = (0..4096)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                state as u8
            })
            .collect();
        assert_eq!(deflater.block(|b| b.extend_from_slice(&noise)), noise);
    }
}

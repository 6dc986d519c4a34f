//! What a file can hold: the header's claims checked against the file's length before any pixel
//! buffer is allocated, so a few hundred bytes that claim a large image cost nothing.
//!
//! OpenEXR (Technical Introduction, "Scan Lines" and "Tiles"; `openexr.com` file layout): after
//! the headers come one offset table per part, 8 bytes per chunk, then the chunks. So the tables
//! must lie in the file, and the pixels a part claims must fit in what is left after them,
//! expanded by at most the largest ratio its compression can reach. Each chunk's own size is
//! then checked by the decoder as it is read.

use std::io::Read;
use std::path::Path;

use exr::compression::Compression;
use exr::meta::header::Header;

use super::error::{ExrError, InvalidContent};

/// Bytes of one offset-table entry (a `u64` file position per chunk).
const OFFSET_BYTES: u64 = 8;

/// The largest factor by which `compression` can expand its stored bytes into pixel bytes.
///
/// - none: 1;
/// - RLE (`ImfRle.cpp`): a run of at most 128 equal bytes is stored in 2, so 64;
/// - ZIP, ZIPS, PXR24 (deflate after a byte transform) and PIZ (Huffman with a run code of up
///   to 255 repeats, `ImfHuf.cpp`, so at most ≈ 455): deflate's limit of 1032 (zlib technical
///   details, "maximum compression factor");
/// - B44, B44A: 32 bytes of a 4×4 half block in at least 3, so 11;
/// - DWAA, DWAB, HTJ2K (transforms whose flat 8×8 block is one deflated coefficient): 64 × 1032.
pub(super) fn max_expansion(compression: Compression) -> u64 {
    match compression {
        Compression::Uncompressed => 1,
        Compression::RLE => 64,
        Compression::ZIP1 | Compression::ZIP16 | Compression::PXR24 | Compression::PIZ => 1032,
        Compression::B44 | Compression::B44A => 11,
        _ => 64 * 1032,
    }
}

/// The bytes a part's pixels take uncompressed at full resolution (level 0), each channel at its
/// own sampling: the samples of a channel sampled `sx × sy` are the pixels whose coordinates are
/// multiples of `sx` and `sy` (OpenEXR Technical Introduction, "Image Channels and Sampling
/// Rates").
pub(super) fn claimed_pixel_bytes(header: &Header) -> u64 {
    let (x0, y0) =
        (i64::from(header.own_attributes.layer_position.x()), i64::from(header.own_attributes.layer_position.y()));
    let (w, h) = (header.layer_size.x() as i64, header.layer_size.y() as i64);
    header
        .channels
        .list
        .iter()
        .map(|c| {
            let cols = multiples_in(x0, w, c.sampling.x());
            let rows = multiples_in(y0, h, c.sampling.y());
            cols.saturating_mul(rows).saturating_mul(c.sample_type.bytes_per_sample() as u64)
        })
        .fold(0, u64::saturating_add)
}

/// How many multiples of `step` lie in `start .. start + len`.
pub(super) fn multiples_in(start: i64, len: i64, step: usize) -> u64 {
    let step = step.max(1) as i64;
    let end = start + len - 1;
    if len <= 0 {
        return 0;
    }
    (end.div_euclid(step) - (start - 1).div_euclid(step)).max(0) as u64
}

/// Refuses headers that claim more than a file of `file_len` bytes, whose headers end at
/// `header_end`, can hold.
pub(super) fn check_claims(path: &Path, headers: &[Header], header_end: u64, file_len: u64) -> Result<(), ExrError> {
    let invalid = |reason| ExrError::Invalid { path: path.to_path_buf(), reason };
    let after_headers = file_len.saturating_sub(header_end);
    let chunks: u64 = headers.iter().map(|h| h.chunk_count as u64).fold(0, u64::saturating_add);
    let table_bytes = chunks.saturating_mul(OFFSET_BYTES);
    if table_bytes > after_headers {
        return Err(invalid(InvalidContent::OffsetTablesOutsideFile { chunks, table_bytes, after_headers }));
    }
    let stored = after_headers - table_bytes;
    for (part, header) in headers.iter().enumerate().filter(|(_, h)| !h.deep) {
        let claimed = claimed_pixel_bytes(header);
        let expansion = max_expansion(header.compression);
        if claimed > stored.saturating_mul(expansion) {
            return Err(invalid(InvalidContent::PixelsBeyondFile {
                part,
                claimed,
                stored,
                compression: format!("{:?}", header.compression),
                expansion,
            }));
        }
    }
    Ok(())
}

/// A reader that counts the bytes it passes on (where the headers end).
pub(super) struct Counted<R> {
    pub(super) inner: R,
    pub(super) bytes: u64,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_the_multiples_of_the_sampling() {
        // 0..=5 holds 0, 2, 4; 1..=5 holds 2, 4; −3..=0 holds −2, 0.
        assert_eq!(multiples_in(0, 6, 2), 3);
        assert_eq!(multiples_in(1, 5, 2), 2);
        assert_eq!(multiples_in(-3, 4, 2), 2);
        assert_eq!(multiples_in(7, 10, 1), 10);
        assert_eq!(multiples_in(0, 0, 2), 0);
    }
}

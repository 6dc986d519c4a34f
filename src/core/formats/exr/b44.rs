//! B44 and B44A decoding of a scan-line block whose channels are subsampled (the chroma of a
//! luminance/chroma image such as OpenEXR's LuminanceChroma/CrissyField), which the `exr`
//! crate's B44 decoder sizes as if every channel were sampled at every pixel.
//!
//! OpenEXRCore `internal_b44.c` (`uncompress_b44_impl`, `unpack14`, `unpack3`): each channel in
//! turn, over its own samples in the block (`cols × rows`); a HALF channel as 4×4 blocks, each
//! 14 bytes (a first value and 15 six-bit differences scaled by a shared shift) or, when its
//! third byte is ≥ 13 << 2, 3 bytes (a flat block: one value); the blocks at the right and
//! bottom edges are cut to the channel. Other sample types are stored as they are. A channel
//! flagged `pLinear` (RY and BY as OpenEXR's RGBA interface writes them) is mapped back through
//! `8 · ln(x)` (`internal_b44_table_init.c`, `b44_convertToLinear`). The result is laid out as
//! every decompressed block is: row by row, each channel's samples of that row.

use exr::prelude::f16;

use super::file_bounds::multiples_in;

/// One channel of a block as B44 stores it.
#[derive(Debug, Clone, Copy)]
pub(super) struct B44Channel {
    /// Samples per row in the block.
    pub(super) cols: usize,
    /// Every how many pixel rows the channel has a row.
    pub(super) y_step: usize,
    /// Bytes per sample (2 for HALF, which alone is compressed).
    pub(super) sample_bytes: usize,
    /// Whether the samples went through B44's perceptual mapping (`pLinear`).
    pub(super) p_linear: bool,
}

/// The decompressed bytes (native-endian) of the block of `lines` rows from `y0`; `None` when
/// `stored` ends before the block does.
pub(super) fn undo_b44(stored: &[u8], channels: &[B44Channel], y0: i64, lines: i64) -> Option<Vec<u8>> {
    let mut at = 0usize;
    let mut planes = Vec::with_capacity(channels.len());
    for c in channels {
        let rows = multiples_in(y0, lines, c.y_step) as usize;
        planes.push(if c.sample_bytes == 2 {
            half_plane(stored, &mut at, c, rows)?
        } else {
            let n = c.cols * rows * c.sample_bytes;
            let raw = stored.get(at..at + n)?;
            at += n;
            // FLOAT and UINT samples, little-endian in the file.
            raw.chunks_exact(4).flat_map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")).to_ne_bytes()).collect()
        });
    }
    let mut out = Vec::new();
    let mut next_row = vec![0usize; channels.len()];
    for y in y0..y0 + lines {
        for ((c, plane), row) in channels.iter().zip(&planes).zip(&mut next_row) {
            if y.rem_euclid(c.y_step as i64) == 0 {
                let bytes = c.cols * c.sample_bytes;
                out.extend_from_slice(plane.get(*row * bytes..(*row + 1) * bytes)?);
                *row += 1;
            }
        }
    }
    Some(out)
}

/// A HALF channel's `cols × rows` samples from the 4×4 blocks at `stored[*at..]`.
fn half_plane(stored: &[u8], at: &mut usize, c: &B44Channel, rows: usize) -> Option<Vec<u8>> {
    let mut plane = vec![0u16; c.cols * rows];
    for by in (0..rows).step_by(4) {
        for bx in (0..c.cols).step_by(4) {
            let mut s = if *stored.get(*at + 2)? >= 13 << 2 {
                let b = stored.get(*at..*at + 3)?;
                *at += 3;
                unpack3(b)
            } else {
                let b = stored.get(*at..*at + 14)?;
                *at += 14;
                unpack14(b.try_into().expect("14 bytes"))
            };
            if c.p_linear {
                s = s.map(to_linear);
            }
            for (dy, block_row) in s.chunks_exact(4).enumerate().take(rows - by) {
                let width = (c.cols - bx).min(4);
                let start = (by + dy) * c.cols + bx;
                plane[start..start + width].copy_from_slice(&block_row[..width]);
            }
        }
    }
    Some(plane.into_iter().flat_map(u16::to_ne_bytes).collect())
}

/// The 16 values of a flat block: one value, in B44's ordered form.
fn unpack3(b: &[u8]) -> [u16; 16] {
    [from_ordered(u16::from_be_bytes([b[0], b[1]])); 16]
}

/// The 16 values of a 14-byte block: `s[0]`, then each column's first value from the one above
/// and each next value from the one before, as six-bit differences `<< shift` less a bias.
fn unpack14(b: &[u8; 14]) -> [u16; 16] {
    let mut s = [0u32; 16];
    s[0] = u32::from(u16::from_be_bytes([b[0], b[1]]));
    let shift = u32::from(b[2] >> 2);
    let bias = 0x20u32 << shift;
    let d = |hi: u8, hi_shift: u32, lo: u8, lo_shift: u32| -> u32 {
        (((u32::from(hi) << hi_shift) | (u32::from(lo) >> lo_shift)) & 0x3f) << shift
    };
    let step = |base: u32, diff: u32| (base + diff).wrapping_sub(bias) & 0xffff;
    // Down the first column (s[4], s[8], s[12]), then each row's next value from the left.
    s[4] = step(s[0], d(b[2], 4, b[3], 4));
    s[8] = step(s[4], d(b[3], 2, b[4], 6));
    s[12] = step(s[8], (u32::from(b[4]) & 0x3f) << shift);
    s[1] = step(s[0], u32::from(b[5] >> 2) << shift);
    s[5] = step(s[4], d(b[5], 4, b[6], 4));
    s[9] = step(s[8], d(b[6], 2, b[7], 6));
    s[13] = step(s[12], (u32::from(b[7]) & 0x3f) << shift);
    s[2] = step(s[1], u32::from(b[8] >> 2) << shift);
    s[6] = step(s[5], d(b[8], 4, b[9], 4));
    s[10] = step(s[9], d(b[9], 2, b[10], 6));
    s[14] = step(s[13], (u32::from(b[10]) & 0x3f) << shift);
    s[3] = step(s[2], u32::from(b[11] >> 2) << shift);
    s[7] = step(s[6], d(b[11], 4, b[12], 4));
    s[11] = step(s[10], d(b[12], 2, b[13], 6));
    s[15] = step(s[14], (u32::from(b[13]) & 0x3f) << shift);
    s.map(|v| from_ordered(v as u16))
}

/// HALF bits from B44's ordered form, in which a larger integer is a larger number.
fn from_ordered(t: u16) -> u16 {
    if t & 0x8000 != 0 {
        t & 0x7fff
    } else {
        !t
    }
}

/// B44's inverse perceptual mapping of a `pLinear` sample: `8 · ln(x)`, with infinities, NaN
/// and negative numbers (but −0) as 0.
fn to_linear(bits: u16) -> u16 {
    if bits & 0x7c00 == 0x7c00 || bits > 0x8000 {
        return 0;
    }
    f16::from_f32(8.0 * f16::from_bits(bits).to_f32().ln()).to_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_block_is_one_value_and_the_ordered_form_round_trips() {
        // 1.0 is 0x3c00; its ordered form sets the sign bit of a positive number.
        assert_eq!(unpack3(&[0xbc, 0x00, 0xff]), [0x3c00; 16]);
        // Negative numbers are stored inverted: −1.0 (0xbc00) as !0xbc00 = 0x43ff.
        assert_eq!(from_ordered(0x43ff), 0xbc00);
    }

    #[test]
    fn fourteen_bytes_with_zero_differences_repeat_the_first_value() {
        // Differences of 32 (the bias at shift 0) add nothing: every value is s[0].
        let mut b = [0u8; 14];
        b[..2].copy_from_slice(&0xbc00u16.to_be_bytes());
        // Bytes 2..14 are 96 bits: the 6-bit shift (0), then fifteen 6-bit differences of 32.
        let bits: u128 = (0..15).fold(0u128, |acc, _| (acc << 6) | 32);
        b[2..].copy_from_slice(&bits.to_be_bytes()[4..]);
        assert_eq!(unpack14(&b), [0x3c00; 16]);
    }

    #[test]
    fn the_inverse_mapping_is_eight_times_the_log() {
        let e = f16::from_f32(1.0f32.exp()).to_bits();
        assert!((f16::from_bits(to_linear(e)).to_f32() - 8.0).abs() < 0.01);
        assert_eq!(to_linear(0x7c00), 0);
        assert_eq!(to_linear(0xbc00), 0);
    }
}

//! One level of the pyramid from the one above: each output pixel is the mean of the (up to)
//! 2×2 input pixels it covers, a box filter. The bytes are RGBA8 as egui's textures hold them:
//! sRGB-encoded, premultiplied alpha. The GPU filters such textures in linear light, so an
//! opaque block is averaged in linear light too (decode with the sRGB EOTF, mean, encode),
//! which keeps a fine black-and-white pattern at its true mean brightness (0.5 linear, code
//! 188) instead of code 128. A block with any transparency (the zebra overlay) is averaged on
//! the bytes, which keeps premultiplied colour ≤ alpha.

use std::sync::OnceLock;

use rayon::prelude::*;

use crate::core::colour::transfer::{srgb_decode, srgb_encode};

/// Entries of the linear → code table: with 2^14 steps of linear light, decode-then-encode
/// gives every code back (the table's step is 0.2 codes where sRGB is steepest, near black).
const ENCODE_STEPS: usize = 1 << 14;

/// Code → linear light, for the 256 codes.
fn decode_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|code| srgb_decode(code as f64 / 255.0) as f32))
}

/// Linear light in steps of 1/(ENCODE_STEPS − 1) → code.
fn encode_table() -> &'static [u8] {
    static TABLE: OnceLock<Vec<u8>> = OnceLock::new();
    TABLE.get_or_init(|| {
        (0..ENCODE_STEPS).map(|i| (srgb_encode(i as f64 / (ENCODE_STEPS - 1) as f64) * 255.0).round() as u8).collect()
    })
}

/// The code of linear value `v` in [0, 1].
fn encode(v: f32) -> u8 {
    let i = (v.clamp(0.0, 1.0) * (ENCODE_STEPS - 1) as f32).round() as usize;
    encode_table()[i]
}

/// The mean of `block` (1 to 4 RGBA8 pixels), as the module doc says.
fn mean(block: &[[u8; 4]]) -> [u8; 4] {
    let n = block.len() as f32;
    if block.iter().all(|p| p[3] == 255) {
        let decode = decode_table();
        let channel = |c: usize| encode(block.iter().map(|p| decode[usize::from(p[c])]).sum::<f32>() / n);
        [channel(0), channel(1), channel(2), 255]
    } else {
        let len = block.len() as u32;
        std::array::from_fn(|c| ((block.iter().map(|p| u32::from(p[c])).sum::<u32>() + len / 2) / len) as u8)
    }
}

/// The size of a `width × height` image halved: ⌈width/2⌉ × ⌈height/2⌉.
pub fn halved_size(width: usize, height: usize) -> (usize, usize) {
    (width.div_ceil(2), height.div_ceil(2))
}

/// The `width × height` RGBA8 image `rgba` halved: ⌈width/2⌉ × ⌈height/2⌉ pixels, a last odd
/// row or column averaged on its own pixels. Rows run in parallel.
pub fn halve(width: usize, height: usize, rgba: &[u8]) -> (usize, usize, Vec<u8>) {
    let (w2, h2) = halved_size(width, height);
    let mut out = vec![0u8; w2 * h2 * 4];
    halve_into(width, height, rgba, &mut out);
    (w2, h2, out)
}

/// As [`halve`], into `out` (4 bytes a pixel of the [`halved_size`]): for a caller that keeps
/// the level in its own image type, so the level is not made twice.
pub fn halve_into(width: usize, height: usize, rgba: &[u8], out: &mut [u8]) {
    assert_eq!(rgba.len(), width * height * 4, "halve: {width}×{height} RGBA8 needs {} bytes", width * height * 4);
    let (w2, h2) = halved_size(width, height);
    assert_eq!(out.len(), w2 * h2 * 4, "halve: the {w2}×{h2} output needs {} bytes", w2 * h2 * 4);
    let pixel = |x: usize, y: usize| -> [u8; 4] {
        let i = (y * width + x) * 4;
        [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
    };
    out.par_chunks_mut((w2 * 4).max(1)).enumerate().for_each(|(y, row)| {
        let rows = 2 * y..(2 * y + 2).min(height);
        for (x, texel) in row.chunks_exact_mut(4).enumerate() {
            let mut block = [[0u8; 4]; 4];
            let mut n = 0;
            for r in rows.clone() {
                for c in 2 * x..(2 * x + 2).min(width) {
                    block[n] = pixel(c, r);
                    n += 1;
                }
            }
            texel.copy_from_slice(&mean(&block[..n]));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_survives_decode_then_encode() {
        let decode = decode_table();
        for code in 0..=255u8 {
            assert_eq!(encode(decode[usize::from(code)]), code, "code {code}");
        }
    }

    #[test]
    fn black_and_white_average_to_half_the_light() {
        // Linear mean 0.5; sRGB OETF: 1.055·0.5^(1/2.4) − 0.055 = 0.735357 → 187.52 → 188.
        let (b, w) = ([0, 0, 0, 255], [255, 255, 255, 255]);
        let image: Vec<u8> = [b, w, w, b].concat();
        let (w2, h2, out) = halve(2, 2, &image);
        assert_eq!((w2, h2), (1, 1));
        assert_eq!(out, [188, 188, 188, 255]);
    }

    #[test]
    fn odd_sides_keep_their_last_column_and_row() {
        // 3×3: the right column averages 2 pixels, the corner is itself.
        let grey = |v: u8| [v, v, v, 255];
        let image: Vec<u8> =
            [grey(10), grey(10), grey(200), grey(10), grey(10), grey(200), grey(50), grey(50), grey(7)].concat();
        let (w2, h2, out) = halve(3, 3, &image);
        assert_eq!((w2, h2), (2, 2));
        assert_eq!(&out[0..4], &grey(10), "a uniform block keeps its code");
        assert_eq!(&out[4..8], &grey(200), "the last column alone");
        assert_eq!(&out[8..12], &grey(50), "the last row alone");
        assert_eq!(&out[12..16], &grey(7), "the corner is the corner");
    }

    #[test]
    fn a_transparent_block_is_averaged_on_the_bytes() {
        // The zebra's stripe (128, 0, 128, 128) next to transparent: (64, 0, 64, 64), still
        // premultiplied (colour ≤ alpha).
        let image: Vec<u8> = [[128, 0, 128, 128], [0, 0, 0, 0]].concat();
        assert_eq!(halve(2, 1, &image).2, [64, 0, 64, 64]);
    }
}

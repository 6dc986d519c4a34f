//! The slider path: cached XYZ → tone map → matrix → gamut → transfer → RGBA8, in one pass.
//!
//! [`crate::core::render::display::render`] keeps every stage's values (for exports at 16 bits and the
//! inspector); a viewer texture needs only the 8-bit codes. [`render_rgba8`] writes them directly,
//! with no intermediate image, and gives byte-for-byte the result of
//! `render(xyz, settings).0.to_rgba8(invalid)` (tested below). The sRGB curve is not evaluated per
//! pixel: the 255 linear thresholds where its 8-bit code steps up are found once (bisection on the
//! exact per-pixel function), and a code is found by comparing against them.

use std::sync::OnceLock;

use rayon::prelude::*;

use super::display::{DisplaySettings, DisplayStats};
use crate::core::colour::colorspace::mul;
use crate::core::colour::gamut::{out_of_gamut, GamutMapper};
use crate::core::colour::tonemap::{tone_map, ToneK};
use crate::core::colour::transfer::Transfer;
use crate::core::spectral::image::XyzImage;

/// An 8-bit RGBA image, row-major, 4 bytes per pixel, alpha 255: what a texture is made of.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rgba8Image {
    width: usize,
    height: usize,
    /// `4 × width × height` bytes.
    bytes: Vec<u8>,
}

impl Rgba8Image {
    /// `bytes` as a `width × height` image; `None` unless there are exactly 4 bytes per pixel.
    pub fn new(width: usize, height: usize, bytes: Vec<u8>) -> Option<Self> {
        let pixels = width.checked_mul(height)?;
        (pixels.checked_mul(4)? == bytes.len()).then_some(Self { width, height, bytes })
    }

    /// Pixels per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The RGBA bytes, row-major.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// Renders `xyz` with `settings` into opaque RGBA8 (row-major); non-finite pixels get `invalid`.
///
/// The returned statistics count pixels, out-of-gamut and non-finite pixels; the ΔE2000 of the
/// mapping is left empty (`delta_e.count == 0`): it costs more than the whole slider budget, so
/// callers that need it use [`crate::core::render::display::render`].
pub fn render_rgba8(xyz: &XyzImage, settings: &DisplaySettings, invalid: [u8; 3]) -> (Vec<u8>, DisplayStats) {
    let mut out = vec![0u8; xyz.data().len() * 4];
    let stats = render_rgba8_into(xyz, settings, invalid, &mut out);
    (out, stats)
}

/// As [`render_rgba8`], into a caller-owned buffer of `4 × pixels` bytes (a texture kept between
/// frames, so a slider move allocates nothing).
pub fn render_rgba8_into(xyz: &XyzImage, settings: &DisplaySettings, invalid: [u8; 3], out: &mut [u8]) -> DisplayStats {
    assert_eq!(out.len(), xyz.data().len() * 4, "the RGBA8 buffer holds 4 bytes per pixel");
    let space = settings.primaries.space();
    let gamut = settings.gamut.mapper(&space);
    let k = settings.exposure_in_k().k;
    // One monomorphised loop per transfer, so the per-channel encoding inlines (a shared closure
    // behind an enum cost a call per channel: half the frame time, measured with perf).
    match Encoder::new(settings.transfer) {
        Encoder::Linear => fill(xyz, k, &gamut, invalid, out, |v| round_code(v as f32)),
        Encoder::Thresholds(t) => fill(xyz, k, &gamut, invalid, out, |v| threshold_code(t, v)),
    }
}

/// The per-pixel loop, split across threads in chunks of 16 k pixels (large enough to amortise
/// rayon, small enough to balance the cores).
#[inline(always)]
fn fill(
    xyz: &XyzImage,
    k: ToneK,
    gamut: &GamutMapper<'_>,
    invalid: [u8; 3],
    out: &mut [u8],
    encode: impl Fn(f64) -> u8 + Sync,
) -> DisplayStats {
    const CHUNK: usize = 16_384;
    out.par_chunks_mut(CHUNK * 4)
        .zip(xyz.data().par_chunks(CHUNK))
        .map(|(out, pixels)| {
            let mut stats = DisplayStats { pixels: pixels.len(), ..DisplayStats::default() };
            for (o, p) in out.chunks_exact_mut(4).zip(pixels) {
                let code = match pixel_rgb(*p, k, gamut) {
                    Some((linear, mapped)) => {
                        stats.out_of_gamut += usize::from(out_of_gamut(linear));
                        [encode(mapped[0]), encode(mapped[1]), encode(mapped[2])]
                    }
                    None => {
                        stats.nonfinite += 1;
                        invalid
                    }
                };
                o.copy_from_slice(&[code[0], code[1], code[2], 255]);
            }
            stats
        })
        .reduce(DisplayStats::default, |mut a, b| {
            a.pixels += b.pixels;
            a.out_of_gamut += b.out_of_gamut;
            a.nonfinite += b.nonfinite;
            a
        })
}

/// Linear RGB before and after gamut handling, as in [`crate::core::render::display::trace_pixel`];
/// `None` for a pixel that is not finite after the matrix.
#[inline(always)]
fn pixel_rgb(xyz: [f32; 3], k: ToneK, gamut: &GamutMapper<'_>) -> Option<([f64; 3], [f64; 3])> {
    let linear = mul(gamut.space().rgb_from_xyz(), tone_map(xyz.map(f64::from), k));
    linear.iter().all(|c| c.is_finite()).then(|| (linear, gamut.map(linear)))
}

/// Linear [0, 1] → 8-bit code, exactly as `to_u8(transfer.encode(v) as f32)`.
enum Encoder {
    /// Code = round(v·255).
    Linear,
    /// `thresholds[c − 1]` is the smallest linear value whose code is ≥ c.
    Thresholds(&'static [f64; 255]),
}

impl Encoder {
    fn new(transfer: Transfer) -> Self {
        match transfer {
            Transfer::Linear => Encoder::Linear,
            Transfer::Srgb => {
                static SRGB: OnceLock<[f64; 255]> = OnceLock::new();
                Encoder::Thresholds(SRGB.get_or_init(|| thresholds(Transfer::Srgb)))
            }
        }
    }
}

/// The code of linear `v` from the thresholds: a branch-free binary search, 8 steps over 256 slots
/// (slot 0 = below `t[0]`).
#[inline(always)]
fn threshold_code(t: &[f64; 255], v: f64) -> u8 {
    let mut code = 0usize;
    let mut step = 128;
    while step > 0 {
        if code + step <= 255 && v >= t[code + step - 1] {
            code += step;
        }
        step /= 2;
    }
    code as u8
}

/// `to_u8` without a call to `roundf`: for s = clamp(v)·255 ∈ [0, 255] (f32, as `to_u8` computes
/// it), `⌊s + ½⌋` in f64 (exact: f32 + ½ fits f64) equals `s.round()`, halves rounding up.
#[inline(always)]
fn round_code(v: f32) -> u8 {
    let s = v.clamp(0.0, 1.0) * 255.0;
    (f64::from(s) + 0.5) as u8
}

/// For each code 1–255 the smallest linear v in [0, 1] with `to_u8(encode(v) as f32) ≥ code`,
/// by bisection on the bits of non-negative f64 (whose order is the order of the values).
fn thresholds(transfer: Transfer) -> [f64; 255] {
    let code = |v: f64| super::display::to_u8(transfer.encode(v) as f32);
    let mut out = [0.0; 255];
    for (i, t) in out.iter_mut().enumerate() {
        let want = (i + 1) as u8;
        let (mut lo, mut hi) = (0u64, 1.0f64.to_bits());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if code(f64::from_bits(mid)) >= want {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        *t = f64::from_bits(lo);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;
    use crate::core::colour::exposure::Exposure;
    use crate::core::colour::gamut::GamutStrategy;
    use crate::core::colour::tonemap::ToneK;
    use crate::core::render::display::{render, to_u8};

    #[test]
    fn an_rgba8_image_has_four_bytes_per_pixel() {
        assert!(Rgba8Image::new(2, 3, vec![0; 24]).is_some());
        assert!(Rgba8Image::new(2, 3, vec![0; 23]).is_none());
        assert!(Rgba8Image::new(usize::MAX, 2, Vec::new()).is_none(), "the size overflows");
        let image = Rgba8Image::new(1, 1, vec![1, 2, 3, 255]).unwrap();
        assert_eq!((image.width(), image.height(), image.bytes()), (1, 1, &[1u8, 2, 3, 255][..]));
    }

    fn ramp_image() -> XyzImage {
        // A spread of luminances and chromaticities, plus NaN and infinite pixels.
        let mut data = Vec::new();
        for i in 0..4096u32 {
            let t = i as f32 / 4095.0;
            data.push([t * 3.0, t * t * 2.0 + 1e-3, (1.0 - t) * 4.0]);
        }
        data.extend([[f32::NAN; 3], [f32::INFINITY, 1.0, 0.0], [0.0, 0.0, 0.0], [-1.0, -2.0, 0.5], [1e30, 1e-30, 0.0]]);
        XyzImage::new(data.len(), 1, data).unwrap()
    }

    #[test]
    fn same_bytes_as_the_staged_render() {
        let img = ramp_image();
        for transfer in Transfer::ALL {
            for primaries in Primaries::ALL {
                for gamut in GamutStrategy::ALL {
                    for (k, ev) in [(1.0, 0.0), (0.01, 0.0), (100.0, 0.0), (0.01, 1.5), (1.0, -2.0)] {
                        let exposure = Exposure::new(ev).unwrap();
                        let s = DisplaySettings {
                            k: ToneK::new(k).unwrap(),
                            exposure,
                            primaries,
                            gamut,
                            transfer,
                            ..DisplaySettings::seed_page(ToneK::new(1.0).unwrap())
                        };
                        let (staged, staged_stats) = render(&img, &s);
                        let (fast, stats) = render_rgba8(&img, &s, [255, 0, 255]);
                        assert_eq!(
                            fast,
                            staged.to_rgba8([255, 0, 255]),
                            "{transfer} {primaries} {gamut} k={k} EV {ev}"
                        );
                        // The fast path leaves ΔE out (see `render_rgba8`); every count must agree.
                        assert_eq!(stats, DisplayStats { delta_e: Default::default(), ..staged_stats });
                    }
                }
            }
        }
    }

    #[test]
    fn srgb_thresholds_step_the_code() {
        let t = thresholds(Transfer::Srgb);
        // Code 1 starts where 12.92·v·255 reaches 0.5: v = 0.5/(255·12.92) = 1.5177e-4.
        assert!((t[0] - 0.5 / (255.0 * 12.92)).abs() < 1e-9, "{}", t[0]);
        for (i, &v) in t.iter().enumerate() {
            let below = f64::from_bits(v.to_bits() - 1);
            assert_eq!(to_u8(Transfer::Srgb.encode(v) as f32), (i + 1) as u8);
            assert!(to_u8(Transfer::Srgb.encode(below) as f32) <= i as u8);
        }
    }

    #[test]
    fn rounding_matches_to_u8_at_halves() {
        for v in [0.0f32, 0.5 / 255.0, 0.499_999_97 / 255.0, 127.5 / 255.0, 1.0, 2.0, -1.0] {
            assert_eq!(round_code(v), to_u8(v), "{v}");
        }
        for i in 0..=100_000u32 {
            let v = i as f32 / 100_000.0;
            assert_eq!(round_code(v), to_u8(v), "{v}");
        }
    }
}

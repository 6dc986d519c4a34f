//! The slider's display path: per-pixel quantities cached once per image and primaries, so a move
//! of k costs a division, a few multiplies, the gamut step and the encoding per pixel.
//!
//! The tone map keeps chromaticity: X₀Y₀Z₀ = s·XYZ with s = k/(1 + k|Y|) (see `tonemap`), so
//! linear RGB(k) = s·(M·XYZ). [`SliderImage`] keeps M·XYZ and Y as planar f32, and each strategy
//! uses that the rest of its work is also independent of k:
//!
//! * desaturate: the luminance of s·M·XYZ is s·Y; only its ratios to the channels are computed;
//! * compress (ACES): each distance d = (a − c)/a is unchanged by scaling, so the compressed colour
//!   C is cached; the display colour is s·C / max(1, s·max C);
//! * oklch: OKLab(s·XYZ) = ∛s·OKLab(XYZ), so hue and C/L are fixed and only L moves. L₀, C₀ and
//!   the hue are cached, and the chroma where the CSS Color 4 search stops is read from a table
//!   per primaries ([`StoppingChroma`]) instead of bisecting.
//!
//! Accuracy (tested in `slider/tests.rs`): clamp, desaturate and compress give the codes of the
//! staged f64 render within 1 on every pixel; oklch is within ΔEOK 0.002 of the CSS bisection. The
//! staged `render` stays the reference for exports. Frames whose k would overflow f32 or reach the
//! tone map's cap (`tonemap::TONE_CAP`) go through the exact fused path in `texture` instead.

use std::sync::OnceLock;

use rayon::prelude::*;

use super::display::{to_u8, DisplaySettings, DisplayStats};
use super::texture::render_rgba8_into;
use crate::core::colour::colorspace::{mul, Mat3, Primaries, RgbSpace};
use crate::core::colour::gamut::{
    aces_compress_distance, compress_aces, GamutStrategy, ACES_LIMITS, ACES_POWER, ACES_THRESHOLDS, OKLCH_EPSILON,
    OKLCH_JND,
};
use crate::core::colour::gamut_boundary::{StoppingChroma, TableChroma};
use crate::core::colour::oklab::{OklabSpace, OKLAB_FROM_LMS_PRIME};
use crate::core::colour::transfer::Transfer;
use crate::core::spectral::image::XyzImage;

/// Pixels per parallel task: large enough to amortise rayon, small enough to balance two cores.
const CHUNK: usize = 16_384;
/// Largest |k|·|value| the f32 path takes: far below f32's 3.4e38 and the tone map's cap.
const F32_SAFE: f64 = 1e29;

/// M·XYZ and Y: four f32 planes.
const BASE_BYTES_PER_PIXEL: usize = 16;
/// The compressed colour C: three f32 planes.
const COMPRESS_HELD_BYTES_PER_PIXEL: usize = 12;
/// L₀ in f64 and f32, C, cos h, sin h and the hue coordinate.
const OKLCH_HELD_BYTES_PER_PIXEL: usize = 28;

/// Per pixel, the planes `strategy` adds to the base ones while they are built: the held planes
/// and the interleaved scratch they are split from (12 B for compress, 24 B for oklch).
fn strategy_bytes_per_pixel(strategy: GamutStrategy) -> usize {
    match strategy {
        GamutStrategy::Clamp | GamutStrategy::Desaturate => 0,
        GamutStrategy::Compress => COMPRESS_HELD_BYTES_PER_PIXEL + 12,
        GamutStrategy::Oklch => OKLCH_HELD_BYTES_PER_PIXEL + 24,
    }
}

/// The cached per-pixel quantities of one XYZ image for one set of primaries.
#[derive(Debug)]
pub struct SliderImage {
    primaries: Primaries,
    /// M·XYZ, one plane per channel; 0 for non-finite and negative-luminance pixels.
    rgb: [Vec<f32>; 3],
    /// Y, the luminance of M·XYZ; 0 where `rgb` is.
    y: Vec<f32>,
    /// Indices of pixels with non-finite XYZ (painted with the caller's marker).
    nonfinite: Vec<usize>,
    /// Pixels of negative luminance: black and out of gamut at every k (`gamut::map`'s rule).
    negative: usize,
    /// The largest |X|, |Y|, |Z| or |RGB| of a finite pixel, for the f32 range check.
    largest: f64,
    compress: OnceLock<[Vec<f32>; 3]>,
    oklch: OnceLock<OklchPlanes>,
}

/// What oklch caches per pixel: OKLab of M·XYZ in polar form, hue as a table coordinate.
#[derive(Debug)]
struct OklchPlanes {
    /// L₀ in f64: CSS maps L ≥ 1 to white, a jump, so L near 1 is decided as the f64 render does.
    l: Vec<f64>,
    /// L₀ rounded to f32, for the block kernel.
    l32: Vec<f32>,
    c: Vec<f32>,
    cos: Vec<f32>,
    sin: Vec<f32>,
    hue: Vec<f32>,
}

impl SliderImage {
    /// Caches M·XYZ and Y of `xyz` for `primaries` (one pass, f64 arithmetic rounded to f32).
    pub fn new(xyz: &XyzImage, primaries: Primaries) -> Self {
        let space = primaries.space();
        let n = xyz.data().len();
        let (mut r, mut g, mut b, mut y) = (vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]);
        let chunks: Vec<(Vec<usize>, usize, f64)> =
            (r.par_chunks_mut(CHUNK), g.par_chunks_mut(CHUNK), b.par_chunks_mut(CHUNK))
                .into_par_iter()
                .zip(y.par_chunks_mut(CHUNK))
                .zip(xyz.data().par_chunks(CHUNK))
                .enumerate()
                .map(|(chunk, (((r, g, b), y), pixels))| {
                    let (mut nonfinite, mut negative, mut largest) = (Vec::new(), 0, 0f64);
                    for (i, p) in pixels.iter().enumerate() {
                        let xyz = p.map(f64::from);
                        // Finite f32 XYZ times a 3×3 matrix cannot overflow f64.
                        if xyz.iter().any(|v| !v.is_finite()) {
                            nonfinite.push(chunk * CHUNK + i);
                            continue;
                        }
                        let rgb = mul(space.rgb_from_xyz(), xyz);
                        let widest = rgb.iter().fold(0f64, |m, c| m.max(c.abs()));
                        if space.luminance(rgb) < -1e-12 * widest {
                            negative += 1;
                            continue;
                        }
                        largest = xyz.iter().fold(largest.max(widest), |m, c| m.max(c.abs()));
                        (r[i], g[i], b[i], y[i]) = (rgb[0] as f32, rgb[1] as f32, rgb[2] as f32, xyz[1] as f32);
                    }
                    (nonfinite, negative, largest)
                })
                .collect();
        let negative = chunks.iter().map(|c| c.1).sum();
        let largest = chunks.iter().fold(0f64, |m, c| m.max(c.2));
        let nonfinite = chunks.into_iter().flat_map(|c| c.0).collect();
        Self {
            primaries,
            rgb: [r, g, b],
            y,
            nonfinite,
            negative,
            largest,
            compress: OnceLock::new(),
            oklch: OnceLock::new(),
        }
    }

    /// The primaries it was built for.
    pub fn primaries(&self) -> Primaries {
        self.primaries
    }

    /// Bytes a cache of `pixels` pixels needs at its peak to render `strategy`: the M·XYZ and Y
    /// planes, the strategy's own planes and the per-pixel scratch they are built from (counted
    /// from the `Vec`s of [`Self::new`], `compressed_planes` and `oklch_planes`).
    pub fn bytes_for(pixels: usize, strategy: GamutStrategy) -> usize {
        pixels.saturating_mul(BASE_BYTES_PER_PIXEL + strategy_bytes_per_pixel(strategy))
    }

    /// Bytes held once `strategy` has rendered from this cache: what it holds now plus the peak
    /// of the planes `strategy` still has to build.
    pub fn bytes_to_render(&self, strategy: GamutStrategy) -> usize {
        let pixels = self.y.len();
        let built = |planes: bool, per_pixel: usize| if planes { pixels * per_pixel } else { 0 };
        let compress = built(self.compress.get().is_some(), COMPRESS_HELD_BYTES_PER_PIXEL);
        let oklch = built(self.oklch.get().is_some(), OKLCH_HELD_BYTES_PER_PIXEL);
        let missing = match strategy {
            GamutStrategy::Compress if compress == 0 => strategy_bytes_per_pixel(strategy),
            GamutStrategy::Oklch if oklch == 0 => strategy_bytes_per_pixel(strategy),
            _ => 0,
        };
        pixels * (BASE_BYTES_PER_PIXEL + missing) + compress + oklch + self.nonfinite.len() * 8
    }

    /// Renders into `out` (4 bytes per pixel, opaque RGBA8) what
    /// `render(xyz, settings).0.to_rgba8(invalid)` gives, within 1 code value (oklch: within
    /// ΔEOK 0.002 of it). `xyz` must be the image this was built from; the statistics count
    /// pixels, out-of-gamut and non-finite ones (ΔE left empty, as `texture::render_rgba8`).
    ///
    /// A k at which f32 could overflow, or other primaries than the cached ones, take the exact
    /// fused path instead (`texture::render_rgba8_into`).
    pub fn render_rgba8_into(
        &self,
        xyz: &XyzImage,
        settings: &DisplaySettings,
        invalid: [u8; 3],
        out: &mut [u8],
    ) -> DisplayStats {
        assert_eq!(out.len(), self.y.len() * 4, "the RGBA8 buffer holds 4 bytes per pixel");
        if !self.takes_f32_path(settings) || xyz.data().len() != self.y.len() {
            return render_rgba8_into(xyz, settings, invalid, out);
        }
        let k = settings.exposure_in_k().k.get();
        let out_of_gamut = match settings.transfer {
            Transfer::Linear => self.with_gamut(xyz, settings.gamut, k, LinearCode, out),
            Transfer::Srgb => self.with_gamut(xyz, settings.gamut, k, SrgbCode(srgb_codes()), out),
        };
        for &i in &self.nonfinite {
            out[4 * i..4 * i + 3].copy_from_slice(&invalid);
        }
        let pixels = self.y.len();
        DisplayStats {
            pixels,
            out_of_gamut: out_of_gamut + self.negative,
            nonfinite: self.nonfinite.len(),
            ..Default::default()
        }
    }

    /// Whether [`Self::render_rgba8_into`] takes the f32 path for `settings` (the cached
    /// primaries, and a k, exposure folded in, at which f32 is safe), not the exact fused one.
    pub fn takes_f32_path(&self, settings: &DisplaySettings) -> bool {
        settings.primaries == self.primaries && self.f32_safe(settings.exposure_in_k().k.get())
    }

    /// Whether every s·M·XYZ at this k stays far inside f32 and below the tone map's cap.
    fn f32_safe(&self, k: f64) -> bool {
        (1e-30..=1e30).contains(&k) && self.largest <= F32_SAFE && k * self.largest <= F32_SAFE
    }

    /// The per-pixel loop for `strategy`, with its cached planes.
    fn with_gamut(
        &self,
        xyz: &XyzImage,
        strategy: GamutStrategy,
        k64: f64,
        encode: impl Encode,
        out: &mut [u8],
    ) -> usize {
        let [r, g, b] = &self.rgb;
        let k = k64 as f32;
        match strategy {
            GamutStrategy::Clamp => self.fill([r, g, b], k, Clamp, encode, out),
            GamutStrategy::Desaturate => self.fill([r, g, b], k, Desaturate, encode, out),
            GamutStrategy::Compress => {
                let [r, g, b] = self.compress.get_or_init(|| compressed_planes(&self.rgb));
                self.fill([r, g, b], k, Compress::new(), encode, out)
            }
            GamutStrategy::Oklch => {
                let planes = self.oklch.get_or_init(|| oklch_planes(xyz, &self.rgb, &self.primaries.space()));
                let mapper = Oklch::new(planes, &self.y, k64, self.primaries);
                self.fill([r, g, b], k, mapper, encode, out)
            }
        }
    }

    /// Splits the image into chunks over the cores; returns the out-of-gamut count.
    fn fill<G: Gamut, E: Encode>(&self, planes: [&Vec<f32>; 3], k: f32, gamut: G, encode: E, out: &mut [u8]) -> usize {
        out.par_chunks_mut(CHUNK * 4)
            .enumerate()
            .map(|(chunk, out)| {
                let start = chunk * CHUNK;
                let range = start..start + out.len() / 4;
                let (r, g, b) = (&planes[0][range.clone()], &planes[1][range.clone()], &planes[2][range.clone()]);
                let y = &self.y[range];
                let mut outside = 0;
                for (block, o) in out.chunks_mut(4 * LANES).enumerate() {
                    let at = block * LANES;
                    let lanes = [lanes(r, at), lanes(g, at), lanes(b, at), lanes(y, at)];
                    let (codes, count) = block_codes(&gamut, encode, start + at, k, lanes);
                    outside += count as usize;
                    for (o, code) in o.chunks_exact_mut(4).zip(codes) {
                        o.copy_from_slice(&code.to_le_bytes());
                    }
                }
                outside
            })
            .sum()
    }
}

/// Pixels per block of the inner loop: straight-line code over fixed-size arrays, which the
/// compiler turns into SIMD (SSE2: two 4-lane registers per plane).
const LANES: usize = 8;

/// `plane[at..at + LANES]`, padded with 0 (an in-gamut black) past the end.
#[inline(always)]
fn lanes(plane: &[f32], at: usize) -> [f32; LANES] {
    if let Some(full) = plane.get(at..at + LANES) {
        // A constant-length copy: registers, not a call to memmove (18% of the time in perf).
        let mut v = [0.0; LANES];
        v.copy_from_slice(full);
        return v;
    }
    let mut v = [0.0; LANES];
    v[..plane.len() - at].copy_from_slice(&plane[at..]);
    v
}

/// One block: tone scale, gamut step and encoding; packed RGBA8 codes and the out-of-gamut count
/// (padding lanes are black, in gamut, so they count 0).
#[inline(always)]
fn block_codes<G: Gamut, E: Encode>(
    gamut: &G,
    encode: E,
    first: usize,
    k: f32,
    [r, g, b, y]: [[f32; LANES]; 4],
) -> ([u32; LANES], u32) {
    let s: [f32; LANES] = std::array::from_fn(|l| k / (1.0 + k * y[l].abs()));
    let pack = |mapped: [f32; 3]| {
        let [cr, cg, cb] = mapped.map(|v| u32::from(encode.code(v)));
        cr | cg << 8 | cb << 16 | 0xff00_0000
    };
    let scaled = [r, g, b].map(|plane| std::array::from_fn(|l| s[l] * plane[l]));
    if let Some((mapped, count)) = gamut.map_block(first, scaled, s) {
        return (std::array::from_fn(|l| pack([mapped[0][l], mapped[1][l], mapped[2][l]])), count);
    }
    let mut codes = [0u32; LANES];
    let mut count = 0;
    for l in 0..LANES {
        let (mapped, outside) = gamut.map(first + l, [s[l] * r[l], s[l] * g[l], s[l] * b[l]], s[l], s[l] * y[l]);
        count += u32::from(outside);
        codes[l] = pack(mapped);
    }
    (codes, count)
}

/// A block's channels, one array of lanes per channel.
type Block = [[f32; LANES]; 3];

/// One gamut strategy on the cached planes scaled by s: the mapped colour (any range; the
/// encoding clips) and whether the unmapped colour was out of gamut.
trait Gamut: Sync {
    fn map(&self, i: usize, rgb: [f32; 3], s: f32, y0: f32) -> ([f32; 3], bool);

    /// [`Self::map`] on the whole block of pixels from `first` on (tone scales `s`), for a
    /// strategy with a block form: the mapped block and its out-of-gamut count. `None`: map
    /// pixel by pixel (which the compiler vectorises for the branch-free strategies).
    #[inline(always)]
    fn map_block(&self, _first: usize, _rgb: Block, _s: [f32; LANES]) -> Option<(Block, u32)> {
        None
    }
}

/// Whether a channel lies outside [0, 1] (no short circuit, so it vectorises).
#[inline(always)]
fn outside(rgb: [f32; 3]) -> bool {
    let [r, g, b] = rgb.map(|c| !(0.0..=1.0).contains(&c));
    r | g | b
}

struct Clamp;

impl Gamut for Clamp {
    #[inline(always)]
    fn map(&self, _: usize, rgb: [f32; 3], _: f32, _: f32) -> ([f32; 3], bool) {
        (rgb, outside(rgb))
    }
}

/// `gamut::desaturate` with the luminance y₀ = s·Y, branch-free so the loop vectorises.
struct Desaturate;

impl Gamut for Desaturate {
    #[inline(always)]
    fn map(&self, _: usize, rgb: [f32; 3], _: f32, y: f32) -> ([f32; 3], bool) {
        // Per channel the one ratio that applies, y/(y − c) below 0 or (1 − y)/(c − y) above 1,
        // else 1/1: one division a channel instead of two, the same values bit for bit.
        let mut t: f32 = 1.0;
        for c in rgb {
            let (numerator, denominator) = if c < 0.0 {
                (y, y - c)
            } else if c > 1.0 {
                (1.0 - y, c - y)
            } else {
                (1.0, 1.0)
            };
            let ratio = numerator / denominator;
            t = if ratio < t { ratio } else { t }; // minps: the planes are finite
        }
        let mapped = rgb.map(|c| {
            if y >= 1.0 {
                1.0
            } else if y <= 0.0 {
                0.0
            } else {
                y + t * (c - y)
            }
        });
        let out = outside(rgb);
        (if out { mapped } else { rgb }, out)
    }
}

/// ACES compression on the cached compressed colour C: s·C / max(1, s·max C). The original was
/// out of gamut when its largest channel exceeds 1 or a channel was negative, i.e. its distance
/// exceeded 1, i.e. the compressed distance exceeds the compression of 1 (the curve increases).
struct Compress {
    /// 1 − compress(1) per channel: C_c/a below this means the original channel was negative.
    negative_below: [f32; 3],
}

impl Compress {
    fn new() -> Self {
        let one = |ch: usize| 1.0 - aces_compress_distance(1.0, ACES_LIMITS[ch], ACES_THRESHOLDS[ch], ACES_POWER);
        Self { negative_below: [one(0) as f32, one(1) as f32, one(2) as f32] }
    }
}

impl Gamut for Compress {
    #[inline(always)]
    fn map(&self, _: usize, c: [f32; 3], _: f32, _: f32) -> ([f32; 3], bool) {
        // maxps, not f32::max's NaN rule (the planes are finite), so the loop vectorises.
        let larger = |p: f32, q: f32| if p > q { p } else { q };
        let a = larger(larger(c[0], c[1]), c[2]);
        let [r, g, b] = [0, 1, 2].map(|ch| c[ch] < self.negative_below[ch] * a);
        let negative = r | g | b;
        let scale = if a > 1.0 { 1.0 / a } else { 1.0 };
        (c.map(|v| v * scale), a > 1.0 || negative)
    }
}

/// The compressed colour of every cached pixel (ACES is scale-invariant; see [`Compress`]).
fn compressed_planes(rgb: &[Vec<f32>; 3]) -> [Vec<f32>; 3] {
    let compressed: Vec<[f32; 3]> = (0..rgb[0].len())
        .into_par_iter()
        .map(|i| {
            let c = [rgb[0][i], rgb[1][i], rgb[2][i]].map(f64::from);
            let a = c[0].max(c[1]).max(c[2]);
            // compress_aces divides by a when a > 1; undo it, so C keeps the scale of M·XYZ.
            let out = compress_aces(c).map(|v| if a > 1.0 { v * a } else { v });
            out.map(|v| v as f32)
        })
        .collect();
    [0, 1, 2].map(|ch| compressed.iter().map(|p| p[ch]).collect())
}

/// CSS Color 4 oklch through the stopping-chroma table; see [`StoppingChroma`].
struct Oklch<'a> {
    planes: &'a OklchPlanes,
    /// Y of every pixel and k, to recompute L in f64 where it is within rounding of 1.
    y: &'a [f32],
    k: f64,
    table: &'static StoppingChroma,
    lms_prime_from_oklab: [[f32; 3]; 3],
    rgb_from_lms: [[f32; 3]; 3],
    lms_from_rgb: [[f32; 3]; 3],
    oklab_from_lms_prime: [[f32; 3]; 3],
}

impl<'a> Oklch<'a> {
    fn new(planes: &'a OklchPlanes, y: &'a [f32], k: f64, primaries: Primaries) -> Self {
        let oklab = OklabSpace::new(&primaries.space());
        let f32s = |m: Mat3| m.map(|row| row.map(|v| v as f32));
        Self {
            planes,
            y,
            k,
            table: StoppingChroma::of(primaries),
            lms_prime_from_oklab: f32s(*oklab.lms_prime_from_oklab()),
            rgb_from_lms: f32s(*oklab.rgb_from_lms()),
            lms_from_rgb: f32s(*oklab.lms_from_rgb()),
            oklab_from_lms_prime: f32s(OKLAB_FROM_LMS_PRIME),
        }
    }

    /// L of pixel `i` in f64: ∛s·L₀ with s = k/(1 + k|Y|), as the tone map computes it.
    fn lightness_f64(&self, i: usize) -> f64 {
        let y = f64::from(self.y[i]).abs();
        (self.k / (1.0 + self.k * y)).cbrt() * self.planes.l[i]
    }

    /// Linear RGB of OKLab (L, c·cos h, c·sin h).
    #[inline(always)]
    fn rgb_at(&self, l: f32, c: f32, cos: f32, sin: f32) -> [f32; 3] {
        let lms = mul_f32(&self.lms_prime_from_oklab, [l, c * cos, c * sin]).map(|v| v * v * v);
        mul_f32(&self.rgb_from_lms, lms)
    }

    /// Whether the clip of (L, c, h) is within the JND of it (`gamut::oklch_css`'s test).
    fn clip_within_jnd(&self, l: f32, c: f32, cos: f32, sin: f32) -> bool {
        let clipped = self.rgb_at(l, c, cos, sin).map(|v| v.clamp(0.0, 1.0));
        let lab = mul_f32(&self.oklab_from_lms_prime, mul_f32(&self.lms_from_rgb, clipped).map(f32::cbrt));
        let (dl, da, db) = (lab[0] - l, lab[1] - c * cos, lab[2] - c * sin);
        dl * dl + da * da + db * db < (OKLCH_JND * OKLCH_JND) as f32
    }

    /// The stopping chroma at (L, h): the table's, searched again (bisection down to the
    /// reference's ε) in the cells where the table is uncertain.
    #[inline(always)]
    fn stopping(&self, l: f32, i: usize) -> f32 {
        let p = self.planes;
        let table = self.table.at(l, p.hue[i]);
        if table.uncertainty == 0.0 {
            return table.chroma;
        }
        let (mut lo, mut hi) = ((table.chroma - table.uncertainty).max(0.0), table.chroma + table.uncertainty);
        while hi - lo > OKLCH_EPSILON as f32 {
            let mid = 0.5 * (lo + hi);
            if self.clip_within_jnd(l, mid, p.cos[i], p.sin[i]) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

impl Gamut for Oklch<'_> {
    /// Every lane the same straight-line way (cube root, table, OKLab → RGB), which vectorises
    /// but for the table reads; lanes near white or in an uncertain table cell go through
    /// [`Self::map`] (the L ≥ 1 test in f64, the bisection) instead.
    #[inline(always)]
    fn map_block(&self, first: usize, rgb: Block, s: [f32; LANES]) -> Option<(Block, u32)> {
        let out: [bool; LANES] = std::array::from_fn(|l| outside([rgb[0][l], rgb[1][l], rgb[2][l]]));
        let count = out.iter().map(|&o| u32::from(o)).sum();
        if count == 0 {
            return Some((rgb, 0));
        }
        let p = self.planes;
        let [l0, c0, cos, sin, hue] = [&p.l32, &p.c, &p.cos, &p.sin, &p.hue].map(|plane| lanes(plane, first));
        let u = s.map(cbrt);
        let l: [f32; LANES] = std::array::from_fn(|i| u[i] * l0[i]);
        let c: [f32; LANES] = std::array::from_fn(|i| u[i] * c0[i]);
        let table: [TableChroma; LANES] = std::array::from_fn(|i| self.table.at(l[i], hue[i]));
        let exact: [bool; LANES] =
            std::array::from_fn(|i| out[i] && (table[i].uncertainty > 0.0 || !(l[i] > 0.0 && l[i] < 1.0 - 1e-5)));
        let at: [[f32; 3]; LANES] = std::array::from_fn(|i| self.rgb_at(l[i], table[i].chroma, cos[i], sin[i]));
        let mut mapped: Block = std::array::from_fn(|ch| {
            std::array::from_fn(|i| if out[i] && c[i] > table[i].chroma { at[i][ch] } else { rgb[ch][i] })
        });
        for i in (0..LANES).filter(|&i| exact[i]) {
            let m = self.map(first + i, [rgb[0][i], rgb[1][i], rgb[2][i]], s[i], 0.0).0;
            for (plane, v) in mapped.iter_mut().zip(m) {
                plane[i] = v;
            }
        }
        Some((mapped, count))
    }

    #[inline(always)]
    fn map(&self, i: usize, rgb: [f32; 3], s: f32, _: f32) -> ([f32; 3], bool) {
        if !outside(rgb) {
            return (rgb, false);
        }
        let p = self.planes;
        let u = cbrt(s);
        let l = u * p.l[i] as f32;
        if l >= 1.0 - 1e-5 && self.lightness_f64(i) >= 1.0 {
            return ([1.0; 3], true);
        }
        let l = l.min(1.0 - f32::EPSILON);
        if l <= 0.0 {
            return ([0.0; 3], true);
        }
        let stop = self.stopping(l, i);
        if u * p.c[i] <= stop {
            return (rgb, true);
        }
        (self.rgb_at(l, stop, p.cos[i], p.sin[i]), true)
    }
}

/// ∛x for a tone scale x ∈ [1e-37, 1e37] (`f32_safe` keeps s = k/(1 + k|Y|) there), in
/// straight-line code that vectorises: an exponent-thirding guess from the bits (within 4 %;
/// W. Kahan, "Computing a Real Cube Root", 1991) and two Halley steps y ← y·(y³ + 2x)/(2y³ + x),
/// which triple the correct digits each (4e-2 → 6e-5 → f32 rounding). Within 4 ulp of the f64
/// cube root (tested); `f32::cbrt` is a libm call per lane.
#[inline(always)]
fn cbrt(x: f32) -> f32 {
    // The bits of x read as an integer are ≈ 2²³·(log₂ x + 127); a third of them plus 2²³·(127 −
    // 127/3), tuned by Kahan's constant, are the bits of ≈ ∛x. As f32 arithmetic, so it vectorises
    // (SSE2 has no 32-bit integer division or high multiply).
    let third = (x.to_bits() as i32 as f32 * (1.0 / 3.0)) as i32;
    let mut y = f32::from_bits((third + 709_921_077) as u32);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + x + x) / (y3 + y3 + x);
    }
    y
}

#[inline(always)]
fn mul_f32(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

/// OKLab of every cached M·XYZ (f64, rounded to f32), in polar form.
fn oklch_planes(xyz: &XyzImage, rgb: &[Vec<f32>; 3], space: &RgbSpace) -> OklchPlanes {
    let oklab = OklabSpace::new(space);
    let lch: Vec<(f64, [f32; 4])> = (0..rgb[0].len())
        .into_par_iter()
        .map(|i| {
            let mut lab = oklab.oklab_from_rgb([rgb[0][i], rgb[1][i], rgb[2][i]].map(f64::from));
            // L decides CSS's jump to white at L ≥ 1, so it comes from M·XYZ in f64 as the
            // reference's does, not from the f32 planes (1e-8 off: a colour at L = 1 + 3e-9
            // would not turn white).
            let exact = xyz.data()[i].map(f64::from);
            if exact.iter().all(|v| v.is_finite()) {
                lab.l = oklab.oklab_from_rgb(mul(space.rgb_from_xyz(), exact)).l;
            }
            let c = lab.a.hypot(lab.b);
            let (cos, sin) = if c > 0.0 { (lab.a / c, lab.b / c) } else { (1.0, 0.0) };
            (lab.l, [c as f32, cos as f32, sin as f32, StoppingChroma::hue_coordinate(lab.a, lab.b)])
        })
        .collect();
    let plane = |j: usize| lch.iter().map(|p| p.1[j]).collect();
    OklchPlanes {
        l: lch.iter().map(|p| p.0).collect(),
        l32: lch.iter().map(|p| p.0 as f32).collect(),
        c: plane(0),
        cos: plane(1),
        sin: plane(2),
        hue: plane(3),
    }
}

/// Linear [0, 1] (clipped here) → 8-bit code.
trait Encode: Copy + Sync {
    fn code(self, v: f32) -> u8;
}

/// round(v·255), as `display::to_u8` (halves to even, not up: at most 1 code apart). Adding 2²³
/// to x ∈ [0, 255] leaves round(x) in the low mantissa bits, with no float-to-int conversion.
#[derive(Clone, Copy)]
struct LinearCode;

impl Encode for LinearCode {
    #[inline(always)]
    fn code(self, v: f32) -> u8 {
        ((v.clamp(0.0, 1.0) * 255.0 + 8_388_608.0).to_bits() & 0xff) as u8
    }
}

/// The sRGB code from a table indexed by the top bits of the f32 (exponent and 7 mantissa bits):
/// within one bucket v varies by 2⁻⁷ of itself, which moves the sRGB code by at most 0.42, so the
/// code of the bucket's middle is within 1 of the exact one. Below 2⁻¹⁴ every code is 0.
#[derive(Clone, Copy)]
struct SrgbCode(&'static [u8; SRGB_BUCKETS]);

/// f32 bits of 2⁻¹⁴ and of 1.0, shifted right by 16.
const SRGB_FIRST: u32 = 0x3880;
const SRGB_LAST: u32 = 0x3f80;
const SRGB_BUCKETS: usize = (SRGB_LAST - SRGB_FIRST + 1) as usize;

impl Encode for SrgbCode {
    #[inline(always)]
    fn code(self, v: f32) -> u8 {
        let bits = v.clamp(0.0, 1.0).to_bits() >> 16;
        let i = bits.saturating_sub(SRGB_FIRST) as usize;
        self.0[i.min(SRGB_BUCKETS - 1)]
    }
}

/// The sRGB code table, built on first use.
fn srgb_codes() -> &'static [u8; SRGB_BUCKETS] {
    static CODES: OnceLock<[u8; SRGB_BUCKETS]> = OnceLock::new();
    CODES.get_or_init(|| {
        let mut t = [0u8; SRGB_BUCKETS];
        for (i, code) in t.iter_mut().enumerate() {
            let bits = (SRGB_FIRST + i as u32) << 16;
            let middle = if i == SRGB_BUCKETS - 1 { 1.0 } else { f32::from_bits(bits | 0x8000) };
            *code = to_u8(Transfer::Srgb.encode(f64::from(middle)) as f32);
        }
        t
    })
}

#[cfg(test)]
mod tests;

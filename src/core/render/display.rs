//! The display stages: tone map → XYZ→RGB matrix → gamut handling → transfer → code values.
//!
//! These are the stages a k or gamut change reruns; XYZ stays cached (see `pipeline`).
//! A pixel whose XYZ is not finite stays NaN through every stage: exports write it black,
//! the viewer paints it with a marker colour, and it is counted, never averaged in.

use rayon::prelude::*;

use crate::core::colour::adaptation::Adaptation;
use crate::core::colour::colorspace::{mul, Primaries, RgbSpace};
use crate::core::colour::delta_e::{mapping_delta_e, DeltaEStats};
use crate::core::colour::exposure::Exposure;
use crate::core::colour::gamut::{out_of_gamut, GamutMapper, GamutStrategy};
use crate::core::colour::tonemap::{tone_map, ToneK};
use crate::core::colour::transfer::Transfer;
use crate::core::spectral::image::{ImageError, XyzImage};

/// Everything the display stages need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplaySettings {
    /// Tone-map parameter, applied to the exposed XYZ.
    pub k: ToneK,
    /// Exposure before the tone map (a file's `EV`, or the user's).
    pub exposure: Exposure,
    /// RGB primaries and white.
    pub primaries: Primaries,
    /// Gamut handling.
    pub gamut: GamutStrategy,
    /// Encoding of the written values.
    pub transfer: Transfer,
    /// Chromatic adaptation from the image's white to the primaries' white. The pipeline applies
    /// it to the XYZ before these stages (its adapted-XYZ stage, cached per XYZ, transform and
    /// white), so the functions here take XYZ as given.
    pub adaptation: Adaptation,
}

impl DisplaySettings {
    /// The seed page's look at tone-map parameter `k`: its matrix, per-channel clamp, v·255, no
    /// exposure (also the command line's defaults).
    pub fn seed_page(k: ToneK) -> DisplaySettings {
        DisplaySettings {
            k,
            exposure: Exposure::NONE,
            primaries: Primaries::Seed,
            gamut: GamutStrategy::Clamp,
            transfer: Transfer::Linear,
            adaptation: Adaptation::default(),
        }
    }

    /// The same settings with the exposure folded into k (k·2^EV, exposure 0): what the per-pixel
    /// loops use, so 2^EV is computed once per image, not per pixel (see `exposure`).
    pub fn exposure_in_k(&self) -> DisplaySettings {
        DisplaySettings { k: self.exposure.scale_k(self.k), exposure: Exposure::NONE, ..*self }
    }
}

/// One pixel through every display stage, for the inspector and for tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelTrace {
    /// Tone-mapped XYZ.
    pub tone_mapped: [f64; 3],
    /// Linear RGB before gamut handling.
    pub rgb_linear: [f64; 3],
    /// Linear RGB after gamut handling, in [0, 1].
    pub rgb_mapped: [f64; 3],
    /// Encoded values in [0, 1] (NaN for a non-finite pixel).
    pub encoded: [f64; 3],
}

/// Runs one XYZ triple through the display stages.
pub fn trace_pixel(xyz: [f64; 3], settings: &DisplaySettings, space: &RgbSpace) -> PixelTrace {
    trace_exposed(xyz, &settings.exposure_in_k(), &settings.gamut.mapper(space))
}

/// [`trace_pixel`] for settings whose exposure is already in k
/// ([`DisplaySettings::exposure_in_k`]), with the gamut strategy prepared for the space once per
/// image (for whole-image loops).
pub fn trace_exposed(xyz: [f64; 3], settings: &DisplaySettings, gamut: &GamutMapper<'_>) -> PixelTrace {
    let tone_mapped = tone_map(xyz, settings.k);
    let rgb_linear = mul(gamut.space().rgb_from_xyz(), tone_mapped);
    if rgb_linear.iter().any(|c| !c.is_finite()) {
        let nan = [f64::NAN; 3];
        return PixelTrace { tone_mapped, rgb_linear, rgb_mapped: nan, encoded: nan };
    }
    let rgb_mapped = gamut.map(rgb_linear);
    let encoded = rgb_mapped.map(|c| settings.transfer.encode(c));
    PixelTrace { tone_mapped, rgb_linear, rgb_mapped, encoded }
}

/// Counts gathered while rendering.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DisplayStats {
    /// All pixels.
    pub pixels: usize,
    /// Finite pixels with a channel outside [0, 1] before gamut handling.
    pub out_of_gamut: usize,
    /// Pixels with non-finite XYZ.
    pub nonfinite: usize,
    /// ΔE2000 between unmapped and mapped colour over the finite pixels (mean, max).
    pub delta_e: DeltaEStats,
}

impl DisplayStats {
    /// Share of finite pixels that were out of gamut, 0–1.
    pub fn out_of_gamut_share(&self) -> f64 {
        let finite = self.pixels - self.nonfinite;
        if finite == 0 {
            0.0
        } else {
            self.out_of_gamut as f64 / finite as f64
        }
    }
}

/// Encoded RGB in [0, 1], row-major; NaN marks a non-finite pixel. One pixel per width × height
/// (checked by [`DisplayImage::new`]), so the encoders get the bytes their header promises.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayImage {
    width: usize,
    height: usize,
    rgb: Vec<[f32; 3]>,
}

impl DisplayImage {
    /// The image of `width` × `height` pixels `rgb`, row-major.
    pub fn new(width: usize, height: usize, rgb: Vec<[f32; 3]>) -> Result<Self, ImageError> {
        if width == 0 || height == 0 {
            return Err(ImageError::ZeroSize { width, height });
        }
        if width.checked_mul(height) != Some(rgb.len()) {
            let expected = width.saturating_mul(height);
            return Err(ImageError::DataLength { width, height, bands: 1, expected, found: rgb.len() });
        }
        Ok(Self { width, height, rgb })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The encoded values, row-major.
    pub fn rgb(&self) -> &[[f32; 3]] {
        &self.rgb
    }

    /// Interleaved 8-bit RGB; non-finite pixels become `invalid`.
    pub fn to_rgb8(&self, invalid: [u8; 3]) -> Vec<u8> {
        self.rgb.iter().flat_map(|&p| rgb8(p, invalid)).collect()
    }

    /// Interleaved 8-bit RGBA (opaque); non-finite pixels become `invalid`. For textures.
    pub fn to_rgba8(&self, invalid: [u8; 3]) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.rgb.len() * 4);
        for p in &self.rgb {
            let c = rgb8(*p, invalid);
            out.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
        out
    }

    /// Interleaved 16-bit RGB; non-finite pixels become black.
    pub fn to_rgb16(&self) -> Vec<u16> {
        self.rgb.iter().flat_map(|&p| rgb16(p)).collect()
    }
}

/// Renders the whole image.
pub fn render(xyz: &XyzImage, settings: &DisplaySettings) -> (DisplayImage, DisplayStats) {
    let width = xyz.width();
    let rows: Vec<(Vec<[f32; 3]>, DisplayStats)> = with_prepared(settings, |settings, gamut| {
        xyz.data()
            .par_chunks(width)
            .map(|row| {
                let mut out = Vec::with_capacity(row.len());
                let stats = render_row(row, settings, gamut, |p| out.push(p));
                (out, stats)
            })
            .collect()
    });
    let mut rgb = Vec::with_capacity(xyz.data().len());
    let stats = merge_row_stats(rows.into_iter().map(|(row, s)| {
        rgb.extend(row);
        s
    }));
    // XYZ images are never empty and the rows hold every pixel, so the size always fits.
    (DisplayImage { width, height: xyz.height(), rgb }, stats)
}

/// Renders the whole image straight into `out`, `bytes_per_pixel` bytes a pixel, row-major:
/// `write` turns each pixel's encoded values (what [`render`] would store in the
/// [`DisplayImage`], NaN for a non-finite pixel) into its bytes. The same stages and the same
/// statistics as [`render`] (the rows' counts merged in row order, so even the ΔE sum is the
/// same float), without holding the f32 image: an export holds its 3 or 6 bytes a pixel, not
/// 12 more (issue 11 §2).
///
/// # Panics
/// If `out` is not `bytes_per_pixel` bytes for every pixel of `xyz` (a caller's bug).
pub fn render_into(
    xyz: &XyzImage,
    settings: &DisplaySettings,
    bytes_per_pixel: usize,
    out: &mut [u8],
    write: impl Fn([f32; 3], &mut [u8]) + Sync,
) -> DisplayStats {
    assert_eq!(out.len(), xyz.data().len() * bytes_per_pixel, "one slot per pixel");
    let width = xyz.width();
    let rows: Vec<DisplayStats> = with_prepared(settings, |settings, gamut| {
        xyz.data()
            .par_chunks(width)
            .zip(out.par_chunks_mut(width * bytes_per_pixel))
            .map(|(row, out)| {
                let mut slots = out.chunks_exact_mut(bytes_per_pixel);
                render_row(row, settings, gamut, |p| {
                    if let Some(slot) = slots.next() {
                        write(p, slot);
                    }
                })
            })
            .collect()
    });
    merge_row_stats(rows)
}

/// Runs `run` with `settings`' exposure folded into k and its gamut strategy prepared for its
/// primaries: the once-per-image work of [`render`] and [`render_into`].
fn with_prepared<R>(settings: &DisplaySettings, run: impl FnOnce(&DisplaySettings, &GamutMapper<'_>) -> R) -> R {
    let space = settings.primaries.space();
    let settings = settings.exposure_in_k();
    let gamut = settings.gamut.mapper(&space);
    run(&settings, &gamut)
}

/// One row through the display stages: every pixel's encoded values (f32, NaN for a non-finite
/// pixel) go to `emit` in order; returns the row's counts.
fn render_row(
    row: &[[f32; 3]],
    settings: &DisplaySettings,
    gamut: &GamutMapper<'_>,
    mut emit: impl FnMut([f32; 3]),
) -> DisplayStats {
    let mut stats = DisplayStats { pixels: row.len(), ..DisplayStats::default() };
    for p in row {
        let t = trace_exposed(p.map(f64::from), settings, gamut);
        if t.encoded[0].is_nan() {
            stats.nonfinite += 1;
        } else {
            stats.out_of_gamut += usize::from(out_of_gamut(t.rgb_linear));
            stats.delta_e.add(mapping_delta_e(t.rgb_linear, t.rgb_mapped, gamut.space()));
        }
        emit(t.encoded.map(|c| c as f32));
    }
    stats
}

/// The image's counts from its rows' counts, merged in row order.
fn merge_row_stats(rows: impl IntoIterator<Item = DisplayStats>) -> DisplayStats {
    let mut stats = DisplayStats::default();
    for s in rows {
        stats.pixels += s.pixels;
        stats.out_of_gamut += s.out_of_gamut;
        stats.nonfinite += s.nonfinite;
        stats.delta_e.merge(&s.delta_e);
    }
    stats
}

/// One pixel's encoded values to 8-bit codes; a non-finite pixel (NaN) becomes `invalid`.
pub fn rgb8(encoded: [f32; 3], invalid: [u8; 3]) -> [u8; 3] {
    if encoded[0].is_nan() {
        invalid
    } else {
        encoded.map(to_u8)
    }
}

/// One pixel's encoded values to 16-bit codes; a non-finite pixel (NaN) becomes black.
pub fn rgb16(encoded: [f32; 3]) -> [u16; 3] {
    if encoded[0].is_nan() {
        [0; 3]
    } else {
        encoded.map(to_u16)
    }
}

/// Marker for non-finite pixels in exports: black.
pub const EXPORT_INVALID: [u8; 3] = [0, 0, 0];

/// A value in [0, 1] to an 8-bit code: round(v·255), as the seed page wrote its images.
pub fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// A value in [0, 1] to a 16-bit code: round(v·65535).
pub fn to_u16(v: f32) -> u16 {
    (v.clamp(0.0, 1.0) * 65535.0).round() as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(k: f64) -> DisplaySettings {
        DisplaySettings::seed_page(ToneK::new(k).unwrap())
    }

    #[test]
    fn a_display_image_has_one_pixel_per_place() {
        let short = DisplayImage::new(2, 2, vec![[0.0; 3]; 3]);
        assert!(matches!(short, Err(ImageError::DataLength { expected: 4, found: 3, .. })), "{short:?}");
        assert!(matches!(DisplayImage::new(0, 2, vec![]), Err(ImageError::ZeroSize { .. })));
        assert!(matches!(DisplayImage::new(usize::MAX, 2, vec![]), Err(ImageError::DataLength { .. })));
        assert_eq!(DisplayImage::new(2, 1, vec![[0.5; 3]; 2]).unwrap().to_rgb8([9; 3]), [128; 6]);
    }

    #[test]
    fn equal_energy_white_maps_to_grey() {
        // k = 1, XYZ = (1,1,1): tone → (0.5, 0.5, 0.5); seed rows sum to 1 → RGB 0.5 → code 128.
        let s = settings(1.0);
        let t = trace_pixel([1.0; 3], &s, &s.primaries.space());
        for c in t.encoded {
            assert!((c - 0.5).abs() < 1e-12);
        }
        let img = XyzImage::new(1, 1, vec![[1.0; 3]]).unwrap();
        let (d, stats) = render(&img, &s);
        assert_eq!(d.to_rgb8(EXPORT_INVALID), [128, 128, 128]);
        assert_eq!(stats.out_of_gamut, 0);
    }

    #[test]
    fn nonfinite_pixels_are_marked_and_counted() {
        let img = XyzImage::new(2, 1, vec![[f32::NAN; 3], [0.0, 5.0, 0.0]]).unwrap();
        let (d, stats) = render(&img, &settings(1.0));
        assert_eq!(stats.nonfinite, 1);
        assert_eq!(stats.out_of_gamut, 1);
        assert_eq!(&d.to_rgba8([255, 0, 255])[0..4], &[255, 0, 255, 255]);
        assert_eq!(stats.out_of_gamut_share(), 1.0);
    }

    #[test]
    fn code_values_round() {
        assert_eq!(to_u8(0.5), 128);
        assert_eq!(to_u8(1.5), 255);
        assert_eq!(to_u8(-1.0), 0);
        assert_eq!(to_u16(1.0), 65535);
    }
}

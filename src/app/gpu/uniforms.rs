//! The display settings as the shader's `Settings` uniform reads them: one struct of f32 and u32
//! words, written with `queue.write_buffer` on every change of k, gamut, primaries, transfer,
//! exposure or zebra, and nothing else.
//!
//! The shader tone maps as X/(1/k + |Y|) (the same X₀ = kX/(1 + kY), divided through by k), so
//! no product k·Y can overflow f32; 1/k must then be a normal f32, which holds for k (exposure
//! folded in) in [`GPU_K`]. Outside it the caller renders on the CPU (`core::display`).

use std::ops::RangeInclusive;

use crate::core::colour::colorspace::Mat3;
use crate::core::colour::gamut::{aces_scale, ACES_LIMITS, ACES_POWER, ACES_THRESHOLDS};
use crate::core::colour::oklab::{OklabSpace, OKLAB_FROM_LMS_PRIME};
use crate::core::render::display::DisplaySettings;

use super::{gamut_number, transfer_number, FLAG_LINEAR_OUTPUT, FLAG_ZEBRA};

/// The k (exposure folded in) the shader takes: 1/k is then a normal f32 (2⁻¹²⁶ ≈ 1.2e-38 to
/// 3.4e38) with room to spare, and every X/(1/k + |Y|) is finite or capped.
pub const GPU_K: RangeInclusive<f64> = 1e-37..=1e37;

/// Bytes of the `Settings` struct: five 3×4 matrices, four vec4s.
pub const SETTINGS_BYTES: usize = (5 * 12 + 4 * 4) * 4;

/// What the shader draws besides the settings' colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// The colour of a pixel whose XYZ is not finite.
    pub invalid: [u8; 3],
    /// The zebra's premultiplied RGBA stripe colour over out-of-gamut pixels, if shown.
    pub zebra: Option<[u8; 4]>,
    /// Write the mapped linear colour (before the transfer) instead of codes: for a float target.
    pub linear_output: bool,
}

/// The `Settings` uniform's bytes for one look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniforms {
    bytes: [u8; SETTINGS_BYTES],
}

/// Whether the shader takes `settings` (k with its exposure in [`GPU_K`]); else the caller renders
/// on the CPU.
pub fn on_gpu(settings: &DisplaySettings) -> bool {
    GPU_K.contains(&settings.exposure_in_k().k.get())
}

impl Uniforms {
    /// The uniform for `settings` and `look`; `None` for a k the shader does not take ([`on_gpu`]).
    pub fn new(settings: &DisplaySettings, look: &Look) -> Option<Self> {
        if !on_gpu(settings) {
            return None;
        }
        let k = settings.exposure_in_k().k.get();
        let space = settings.primaries.space();
        let oklab = OklabSpace::new(&space);
        let mut words = Words::default();
        for m in [space.rgb_from_xyz(), oklab.lms_from_rgb(), oklab.rgb_from_lms(), oklab.lms_prime_from_oklab()] {
            words.matrix(m);
        }
        words.matrix(&OKLAB_FROM_LMS_PRIME);
        let unit = |c: u8| f32::from(c) / 255.0;
        let [r, g, b] = look.invalid.map(unit);
        words.floats([r, g, b, 1.0]);
        words.floats(look.zebra.unwrap_or([0; 4]).map(unit));
        let scale = |ch: usize| aces_scale(ACES_LIMITS[ch], ACES_THRESHOLDS[ch], ACES_POWER) as f32;
        words.floats([scale(0), scale(1), scale(2), (1.0 / k) as f32]);
        let flags = u32::from(look.zebra.is_some()) * FLAG_ZEBRA + u32::from(look.linear_output) * FLAG_LINEAR_OUTPUT;
        words.uints([gamut_number(settings.gamut), transfer_number(settings.transfer), flags, 0]);
        Some(Self { bytes: words.bytes() })
    }

    /// The bytes to write into the uniform buffer.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// The uniform's words in order, little-endian as the GPU reads them.
#[derive(Default)]
struct Words(Vec<u8>);

impl Words {
    /// A matrix as three rows of vec4 (the fourth word unused), so the shader reads rows.
    fn matrix(&mut self, m: &Mat3) {
        for row in m {
            self.floats([row[0] as f32, row[1] as f32, row[2] as f32, 0.0]);
        }
    }

    fn floats(&mut self, v: [f32; 4]) {
        self.0.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    }

    fn uints(&mut self, v: [u32; 4]) {
        self.0.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    }

    fn bytes(self) -> [u8; SETTINGS_BYTES] {
        let mut out = [0; SETTINGS_BYTES];
        out.copy_from_slice(&self.0);
        out
    }
}

//! The display stages on the GPU: a WGSL fragment shader doing per pixel what
//! `core::render::display` does in f64, fed by XYZ tiles, so that a k, gamut, primaries,
//! transfer or exposure change writes one uniform buffer and nothing else (issue 20).
//!
//! One file per concept: [`uniforms`] (the settings as the shader reads them, and the k it
//! takes), [`xyz_texture`] (an XYZ tile as `Rgba32Float`), [`display_pipeline`] (the render pipeline and its bind groups),
//! [`image_view`] (the paint callback drawing an XYZ pyramid's tiles in the image view),
//! [`offscreen`] (a whole image rendered into a texture and read back, for tests and benches).
//! `display.wgsl` is the shader; [`shader_source`] puts the core's constants in front of it.

pub mod display_pipeline;
pub mod image_view;
pub mod offscreen;
pub mod uniforms;
pub mod xyz_texture;

use crate::core::colour::gamut::{
    GamutStrategy, ACES_POWER, ACES_THRESHOLDS, LUMINANCE_ROUNDING, OKLCH_EPSILON, OKLCH_JND,
};
use crate::core::colour::tonemap::TONE_CAP;
use crate::core::colour::transfer::{Transfer, SRGB_GAMMA, SRGB_LINEAR_END, SRGB_OFFSET, SRGB_SLOPE};

/// Width of one zebra stripe, image pixels (the stripes run diagonally: (x + y)/STRIPE even).
pub const STRIPE: u32 = 4;
/// Flag: draw the zebra over out-of-gamut pixels.
pub const FLAG_ZEBRA: u32 = 1;
/// Flag: write the mapped linear colour instead of codes (a float target, for tests).
pub const FLAG_LINEAR_OUTPUT: u32 = 2;

/// The shader's number for a gamut strategy (its place in `GamutStrategy::ALL`).
pub fn gamut_number(gamut: GamutStrategy) -> u32 {
    GamutStrategy::ALL.iter().position(|&g| g == gamut).unwrap_or(0) as u32
}

/// The shader's number for a transfer (its place in `Transfer::ALL`).
pub fn transfer_number(transfer: Transfer) -> u32 {
    Transfer::ALL.iter().position(|&t| t == transfer).unwrap_or(0) as u32
}

/// `display.wgsl` with its constants in front, each from its one definition.
pub fn shader_source() -> String {
    let f = |v: f64| format!("{v:?}");
    let consts = [
        ("TONE_CAP", format!("{TONE_CAP:e}")),
        ("LUMINANCE_ROUNDING", format!("{LUMINANCE_ROUNDING:e}")),
        ("OKLCH_JND", f(OKLCH_JND)),
        ("OKLCH_EPSILON", f(OKLCH_EPSILON)),
        ("ACES_POWER", f(ACES_POWER)),
        (
            "ACES_THRESHOLDS",
            format!("array<f32, 3>({}, {}, {})", ACES_THRESHOLDS[0], ACES_THRESHOLDS[1], ACES_THRESHOLDS[2]),
        ),
        ("SRGB_LINEAR_END", f(SRGB_LINEAR_END)),
        ("SRGB_SLOPE", f(SRGB_SLOPE)),
        ("SRGB_GAMMA", f(SRGB_GAMMA)),
        ("SRGB_OFFSET", f(SRGB_OFFSET)),
        ("STRIPE", format!("{STRIPE}u")),
        ("FLAG_ZEBRA", format!("{FLAG_ZEBRA}u")),
        ("FLAG_LINEAR_OUTPUT", format!("{FLAG_LINEAR_OUTPUT}u")),
        ("GAMUT_DESATURATE", format!("{}u", gamut_number(GamutStrategy::Desaturate))),
        ("GAMUT_OKLCH", format!("{}u", gamut_number(GamutStrategy::Oklch))),
        ("GAMUT_COMPRESS", format!("{}u", gamut_number(GamutStrategy::Compress))),
        ("TRANSFER_SRGB", format!("{}u", transfer_number(Transfer::Srgb))),
    ];
    let mut source: String = consts.iter().map(|(name, value)| format!("const {name} = {value};\n")).collect();
    source.push_str(include_str!("display.wgsl"));
    source
}

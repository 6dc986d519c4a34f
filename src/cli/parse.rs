//! Typed values from command-line text. clap prints a refusal with the flag it was given to.

use thiserror::Error;

use crate::core::colour::exposure::{Exposure, ExposureError};
use crate::core::look::{KChoice, KChoiceError};
use crate::core::render::export::BitDepth;
use crate::core::spectral::bins::{BinError, Bins};
use crate::core::spectral::scene::SeedScene;

/// Why a value was refused.
#[derive(Debug, Error)]
pub enum ArgError {
    /// Not a number.
    #[error("`{0}` is not a number of stops")]
    Stops(String),
    /// A number, but not an exposure.
    #[error(transparent)]
    Exposure(#[from] ExposureError),
    /// Not a k.
    #[error(transparent)]
    K(#[from] KChoiceError),
    /// Not `WxH` with sides 1–65535.
    #[error("`{0}` is not a size like 512x512 (width and height 1–65535)")]
    Size(String),
    /// Not a positive finite number.
    #[error("`{0}` is not a positive finite number")]
    Positive(String),
    /// Neither 8 nor 16.
    #[error("bit depth must be 8 or 16, got `{0}`")]
    BitDepth(String),
    /// Not `start:stop:step`.
    #[error("`{0}` is not start:stop:step in nm with stop > start, step > 0 (at most 100000 bands)")]
    Bands(String),
    /// `start:stop:step` that gives no valid bins.
    #[error("`{text}`: {source}")]
    Bins {
        /// What was typed.
        text: String,
        /// Why the bins were refused.
        source: BinError,
    },
    /// Not a memory size.
    #[error("`{0}` is not a memory size like 4G, 512M or 1000000")]
    Memory(String),
}

/// Stops of exposure, e.g. `-1.5`.
pub fn exposure(s: &str) -> Result<Exposure, ArgError> {
    let stops: f64 = s.trim().parse().map_err(|_| ArgError::Stops(s.to_string()))?;
    Ok(Exposure::new(stops)?)
}

/// One k of a list, with the text it was written as (for the file name).
pub fn labelled_k(s: &str) -> Result<(String, KChoice), ArgError> {
    let label = s.trim();
    Ok((label.to_string(), label.parse::<KChoice>()?))
}

/// `WIDTHxHEIGHT`, each 1–65535.
pub fn size(s: &str) -> Result<SeedScene, ArgError> {
    let bad = || ArgError::Size(s.to_string());
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let parse = |v: &str| v.trim().parse::<usize>().ok();
    SeedScene::new(parse(w).ok_or_else(bad)?, parse(h).ok_or_else(bad)?).map_err(|_| bad())
}

/// A positive finite number.
pub fn positive(s: &str) -> Result<f64, ArgError> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(ArgError::Positive(s.to_string())),
    }
}

/// `8` or `16`.
pub fn bit_depth(s: &str) -> Result<BitDepth, ArgError> {
    match s {
        "8" => Ok(BitDepth::Eight),
        "16" => Ok(BitDepth::Sixteen),
        _ => Err(ArgError::BitDepth(s.to_string())),
    }
}

/// Uniform bins `start:stop:step` in nm, at most 100 000 of them.
pub fn bands(s: &str) -> Result<Bins, ArgError> {
    let bad = || ArgError::Bands(s.to_string());
    let parts: Vec<f64> = s.split(':').map(|t| t.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    let [lo, hi, step] = parts[..] else { return Err(bad()) };
    if !(hi > lo && step > 0.0 && (hi - lo) / step <= 100_000.0) {
        return Err(bad());
    }
    Bins::uniform(lo, hi, step).map_err(|source| ArgError::Bins { text: s.to_string(), source })
}

/// `123`, `512K`, `2M`, `4G` (powers of 1024).
pub fn memory(s: &str) -> Result<u64, ArgError> {
    let t = s.trim();
    let (digits, factor) = match t.char_indices().last() {
        Some((i, 'k' | 'K')) => (&t[..i], 1u64 << 10),
        Some((i, 'm' | 'M')) => (&t[..i], 1 << 20),
        Some((i, 'g' | 'G')) => (&t[..i], 1 << 30),
        _ => (t, 1),
    };
    digits.parse::<u64>().ok().and_then(|v| v.checked_mul(factor)).ok_or_else(|| ArgError::Memory(s.to_string()))
}

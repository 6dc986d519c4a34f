//! Typed values from command-line text. clap prints a refusal with the flag it was given to.

use std::str::FromStr;

use thiserror::Error;

use crate::core::colour::exposure::{Exposure, ExposureError};
use crate::core::colour::tonemap::{ToneError, ToneK};
use crate::core::input::Input;
use crate::core::pipeline::{Pipeline, PipelineError, XyzOptions};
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
    /// Neither a number nor `auto`.
    #[error("`{0}` is not a number (or `auto`)")]
    K(String),
    /// A number, but not a k.
    #[error(transparent)]
    Tone(#[from] ToneError),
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

/// A `--k` value: a positive number, or `auto`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KChoice {
    /// A fixed k.
    Fixed(ToneK),
    /// key / log-average luminance of the image.
    Auto,
}

impl KChoice {
    /// Resolves `auto` against `input` as exposed by `exposure`, so the log-average luminance
    /// lands on the key whatever the EV.
    pub fn resolve(
        self,
        pipeline: &mut Pipeline,
        input: &Input,
        options: &XyzOptions,
        key: f64,
        exposure: Exposure,
    ) -> Result<ToneK, PipelineError> {
        match self {
            KChoice::Fixed(k) => Ok(k),
            KChoice::Auto => {
                let chosen = pipeline.auto_k(input, options, key, exposure)?;
                if let Some(notice) = chosen.notice() {
                    eprintln!("{}: {notice}", input.name());
                }
                Ok(chosen.k)
            }
        }
    }
}

impl FromStr for KChoice {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "auto" {
            return Ok(KChoice::Auto);
        }
        let v: f64 = s.parse().map_err(|_| ArgError::K(s.to_string()))?;
        Ok(KChoice::Fixed(ToneK::new(v)?))
    }
}

/// One k of a list, with the text it was written as (for the file name).
pub fn labelled_k(s: &str) -> Result<(String, KChoice), ArgError> {
    let label = s.trim();
    label.parse::<KChoice>().map(|k| (label.to_string(), k))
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

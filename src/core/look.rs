//! A look given for one run: the choices of what is shown that a caller typed (the viewer's
//! command line), each `None` where the viewer keeps its saved choice; and [`KChoice`], a k or
//! `auto`, which `render`, `table`, `compare` and the viewer all take.
//!
//! The command line fills a [`Look`] with what was typed and the viewer applies it to its
//! controls, so neither knows the other: `main.rs` hands one to the other. A new look option is a
//! field here named like its flag; the steps are listed once, in `cli::look`.

use std::str::FromStr;

use thiserror::Error;

use crate::core::colour::adaptation::Cat;
use crate::core::colour::colorspace::Primaries;
use crate::core::colour::exposure::Exposure;
use crate::core::colour::gamut::GamutStrategy;
use crate::core::colour::tonemap::{AutoK, ToneError, ToneK};
use crate::core::colour::transfer::Transfer;
use crate::core::colour::white_balance::WhiteBalance;
use crate::core::input::Input;
use crate::core::pipeline::{Pipeline, PipelineError, XyzOptions};
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::method::IntegrationMethod;

/// What was given for each choice of what is shown; `None`: not given. One field per look
/// option, named like the option.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Look {
    /// The tone-map parameter, or `auto`.
    pub k: Option<KChoice>,
    /// The key `auto` maps the log-average luminance to.
    pub key: Option<f64>,
    /// Stops of exposure (instead of the file's `EV` attribute).
    pub exposure: Option<Exposure>,
    /// Gamut handling.
    pub gamut: Option<GamutStrategy>,
    /// RGB primaries and white.
    pub primaries: Option<Primaries>,
    /// Encoding of the displayed values.
    pub transfer: Option<Transfer>,
    /// Colour-matching functions.
    pub observer: Option<Observer>,
    /// Light for reflectance images.
    pub illuminant: Option<Illuminant>,
    /// How spectral bins become XYZ.
    pub method: Option<IntegrationMethod>,
    /// Chromatic adaptation to the primaries' white.
    pub adapt: Option<Cat>,
    /// What is white in the image.
    pub white_balance: Option<WhiteBalance>,
}

/// A k as given: a fixed value, or `auto`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KChoice {
    /// A fixed k.
    Fixed(ToneK),
    /// key / log-average luminance of the image (Reinhard et al. 2002).
    Auto,
}

/// Why a text is not a [`KChoice`].
#[derive(Debug, Error)]
pub enum KChoiceError {
    /// Neither a number nor `auto`.
    #[error("`{0}` is not a number (or `auto`)")]
    NotANumber(String),
    /// A number, but not a k.
    #[error(transparent)]
    Tone(#[from] ToneError),
}

impl KChoice {
    /// Resolves `auto` against `input` as exposed by `exposure`, so the log-average luminance
    /// lands on the key whatever the EV (k = 1 for a black image, with its notice).
    pub fn resolve(
        self,
        pipeline: &mut Pipeline,
        input: &Input,
        options: &XyzOptions,
        key: f64,
        exposure: Exposure,
    ) -> Result<AutoK, PipelineError> {
        match self {
            KChoice::Fixed(k) => Ok(AutoK { k, black: false }),
            KChoice::Auto => pipeline.auto_k(input, options, key, exposure),
        }
    }
}

impl FromStr for KChoice {
    type Err = KChoiceError;

    /// `auto`, or a positive finite number: `"0.05".parse()` is `Fixed(0.05)`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "auto" {
            return Ok(KChoice::Auto);
        }
        let v: f64 = s.parse().map_err(|_| KChoiceError::NotANumber(s.to_string()))?;
        Ok(KChoice::Fixed(ToneK::new(v)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_choices_parse_auto_and_positive_numbers_only() {
        assert_eq!("auto".parse::<KChoice>().unwrap(), KChoice::Auto);
        assert_eq!("0.05".parse::<KChoice>().unwrap(), KChoice::Fixed(ToneK::new(0.05).unwrap()));
        assert!(matches!("x".parse::<KChoice>(), Err(KChoiceError::NotANumber(_))));
        assert!(matches!("0".parse::<KChoice>(), Err(KChoiceError::Tone(ToneError::InvalidK(_)))));
        assert!(matches!("-1".parse::<KChoice>(), Err(KChoiceError::Tone(_))));
        assert!(matches!("inf".parse::<KChoice>(), Err(KChoiceError::Tone(_))));
    }
}

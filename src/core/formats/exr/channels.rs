//! Spectral channel names of the OpenEXR layout of Fichet, Pacanowski and Wilkie, "An OpenEXR
//! Layout for Spectral Images", JCGT 10(3), 2021, §3: `S<k>.<λ>` (Stokes component k of an
//! emissive image), `T.<λ>` (reflective), `T.<λi>.<λo>` (bispectral), optionally under a layer
//! prefix (`diffuse.S0.550,000000nm`).
//!
//! A wavelength is `<number><SI prefix><unit>`: the number uses a decimal comma and may carry an
//! exponent (`5,5E+02nm`), the unit is `m` or `Hz` (colour-science's `PATTERN_FICHET2021`,
//! `(\d*,?\d*([eE][-+]?\d+)?)(Y|Z|E|P|T|G|M|k|h|da|d|c|m|u|n|p|f|a|z|y)?(m|Hz)`). Writers differ in
//! the digits: ART writes `S0.550,000000nm`, pbrt-v4 `S0.374,688nm`, colour-science `S0.300,0nm`.

use thiserror::Error;

use crate::core::spectral::units::SPEED_OF_LIGHT;

/// Why a channel name that looks spectral is not a valid one.
#[derive(Debug, Error, PartialEq)]
pub enum ChannelError {
    /// The wavelength has no digits (`S0.nm`, `S0.,nm`, the empty λi of `T..550nm`).
    #[error("channel `{channel}`: the wavelength `{text}` has no digits")]
    EmptyNumber { channel: String, text: String },
    /// The number part is not a decimal-comma number.
    #[error("channel `{channel}`: `{text}` is not a number (expected e.g. 550,0 or 5,5E+02)")]
    BadNumber { channel: String, text: String },
    /// Digits without a unit (`S0.550`).
    #[error("channel `{channel}`: the wavelength `{text}` has no unit (expected m or Hz with an SI prefix, e.g. nm)")]
    NoUnit { channel: String, text: String },
    /// Zero, negative, or so large or small it overflows.
    #[error("channel `{channel}`: `{text}` is not a positive finite wavelength")]
    NotPositive { channel: String, text: String },
}

/// What a spectral channel holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectralKind {
    /// Stokes component `component` (0–3) of emitted radiance at `lambda` nm; S0 is the intensity.
    Stokes { component: u8, lambda: f64 },
    /// Reflectance (or the bispectral diagonal) at `lambda` nm.
    Reflective { lambda: f64 },
    /// Reradiation from `lambda_in` to `lambda_out` nm (fluorescence when they differ).
    Bispectral { lambda_in: f64, lambda_out: f64 },
}

/// A parsed spectral channel name.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralName {
    /// The layer prefix without its trailing dot (`""` when none).
    pub layer: String,
    /// What the channel holds.
    pub kind: SpectralKind,
    /// The unit as written (`nm`, `um`, `THz`, …), for reports.
    pub unit: String,
}

/// Parses a channel name. `Ok(None)`: not spectral (`R`, `Y`, `T.alpha`); `Err`: it looks
/// spectral (an `S0`–`S3` or `T` component followed by digits or a unit) but is malformed.
///
/// Example: `S0.5,5E+02nm` is Stokes 0 at 550 nm; `T.5,00E+14Hz` is 599.584916 nm (λ = c/ν).
pub fn parse_channel_name(name: &str) -> Result<Option<SpectralName>, ChannelError> {
    let tokens: Vec<&str> = name.split('.').collect();
    let n = tokens.len();
    // Bispectral: …T.<λi>.<λo>; an empty λi (`T..550nm`, `T..nm`) is a malformed bispectral name.
    let input_token = |t: &str| t.is_empty() || looks_like_wavelength(t);
    if n >= 3 && tokens[n - 3] == "T" && input_token(tokens[n - 2]) && looks_like_wavelength(tokens[n - 1]) {
        let (lambda_in, unit) = parse_wavelength(name, tokens[n - 2])?;
        let (lambda_out, _) = parse_wavelength(name, tokens[n - 1])?;
        let layer = tokens[..n - 3].join(".");
        return Ok(Some(SpectralName { layer, kind: SpectralKind::Bispectral { lambda_in, lambda_out }, unit }));
    }
    if n >= 2 && looks_like_wavelength(tokens[n - 1]) {
        let component = match tokens[n - 2] {
            "T" => None,
            "S0" => Some(0),
            "S1" => Some(1),
            "S2" => Some(2),
            "S3" => Some(3),
            _ => return Ok(None),
        };
        let (lambda, unit) = parse_wavelength(name, tokens[n - 1])?;
        let layer = tokens[..n - 2].join(".");
        let kind = match component {
            Some(component) => SpectralKind::Stokes { component, lambda },
            None => SpectralKind::Reflective { lambda },
        };
        return Ok(Some(SpectralName { layer, kind, unit }));
    }
    Ok(None)
}

/// Whether a name token is meant as a wavelength: it starts with a digit or comma, or ends in a
/// wavelength/frequency unit.
fn looks_like_wavelength(token: &str) -> bool {
    token.starts_with(|c: char| c.is_ascii_digit() || c == ',') || token.ends_with('m') || token.ends_with("Hz")
}

/// SI prefixes and their powers of ten (BIPM SI Brochure, 9th ed., Table 7); `da` first so it wins over `a`.
const SI_PREFIXES: [(&str, i32); 20] = [
    ("da", 1),
    ("Y", 24),
    ("Z", 21),
    ("E", 18),
    ("P", 15),
    ("T", 12),
    ("G", 9),
    ("M", 6),
    ("k", 3),
    ("h", 2),
    ("d", -1),
    ("c", -2),
    ("m", -3),
    ("u", -6),
    ("n", -9),
    ("p", -12),
    ("f", -15),
    ("a", -18),
    ("z", -21),
    ("y", -24),
];

/// `<number><prefix><m|Hz>` → (nm, unit text). A frequency ν becomes λ = c/ν (Fichet et al. §3.1).
fn parse_wavelength(channel: &str, text: &str) -> Result<(f64, String), ChannelError> {
    let err_text = || text.to_string();
    if text.is_empty() {
        return Err(ChannelError::EmptyNumber { channel: channel.to_string(), text: err_text() });
    }
    let (rest, is_hz) = if let Some(r) = text.strip_suffix("Hz") {
        (r, true)
    } else if let Some(r) = text.strip_suffix('m') {
        (r, false)
    } else {
        return Err(ChannelError::NoUnit { channel: channel.to_string(), text: err_text() });
    };
    let base = if is_hz { "Hz" } else { "m" };
    // Longest matching prefix whose remainder is a number; else no prefix.
    let (number, factor, prefix) = SI_PREFIXES
        .iter()
        .filter_map(|(p, f)| rest.strip_suffix(p).map(|num| (num, *f, *p)))
        .find(|(num, _, _)| is_number(num))
        .unwrap_or((rest, 0, ""));
    if !number.chars().any(|c| c.is_ascii_digit()) {
        return Err(ChannelError::EmptyNumber { channel: channel.to_string(), text: err_text() });
    }
    if !is_number(number) {
        return Err(ChannelError::BadNumber { channel: channel.to_string(), text: number.to_string() });
    }
    let value: f64 = number
        .replace(',', ".")
        .parse()
        .map_err(|_| ChannelError::BadNumber { channel: channel.to_string(), text: number.to_string() })?;
    // Powers of ten combined first, so `550nm` is exactly 550 (10^(−9+9) = 1).
    let nm = if is_hz { SPEED_OF_LIGHT * 10f64.powi(9 - factor) / value } else { value * 10f64.powi(factor + 9) };
    if !(nm.is_finite() && nm > 0.0) {
        return Err(ChannelError::NotPositive { channel: channel.to_string(), text: err_text() });
    }
    Ok((nm, format!("{prefix}{base}")))
}

/// `\d*,?\d*([eE][-+]?\d+)?` with at least one mantissa digit.
fn is_number(s: &str) -> bool {
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let mut parts = mantissa.splitn(2, ',');
    let int = parts.next().unwrap_or("");
    let frac = parts.next().unwrap_or("");
    let digits = |t: &str| t.chars().all(|c| c.is_ascii_digit());
    let mantissa_ok = digits(int) && digits(frac) && !(int.is_empty() && frac.is_empty());
    let exponent_ok = match exponent {
        None => true,
        Some(e) => {
            let e = e.strip_prefix(['+', '-']).unwrap_or(e);
            !e.is_empty() && digits(e)
        }
    };
    mantissa_ok && exponent_ok
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lambda(name: &str) -> f64 {
        match parse_channel_name(name).unwrap().unwrap().kind {
            SpectralKind::Stokes { lambda, .. } | SpectralKind::Reflective { lambda } => lambda,
            SpectralKind::Bispectral { .. } => panic!("bispectral"),
        }
    }

    #[test]
    fn every_writers_spelling() {
        assert_eq!(lambda("S0.550,000000nm"), 550.0);
        assert_eq!(lambda("S0.374,688nm"), 374.688);
        assert_eq!(lambda("S0.300,0nm"), 300.0);
        assert_eq!(lambda("S0.5,5E+02nm"), 550.0);
        assert_eq!(lambda("T.550nm"), 550.0);
        assert_eq!(lambda("T.0,55um"), 550.0);
        assert!((lambda("T.5,5e-7m") - 550.0).abs() < 1e-9);
        assert_eq!(lambda("S0.55dam"), 550e9);
        // λ = c/ν: 299 792 458 / 5e14 Hz = 599.584916 nm.
        assert!((lambda("S0.500THz") - 599.584916).abs() < 1e-9);
        assert!((lambda("S0.5E+14Hz") - 599.584916).abs() < 1e-9);
    }

    #[test]
    fn components_layers_and_kinds() {
        let p = parse_channel_name("diffuse.light.S2.400,0nm").unwrap().unwrap();
        assert_eq!(p.layer, "diffuse.light");
        assert_eq!(p.kind, SpectralKind::Stokes { component: 2, lambda: 400.0 });
        assert_eq!(p.unit, "nm");
        let b = parse_channel_name("T.400,0nm.500,0nm").unwrap().unwrap();
        assert_eq!(b.kind, SpectralKind::Bispectral { lambda_in: 400.0, lambda_out: 500.0 });
        assert_eq!(b.layer, "");
        for name in ["R", "G", "A", "Y", "T.alpha", "S4.500nm", "diffuse.R", "ST.500nm"] {
            assert_eq!(parse_channel_name(name), Ok(None), "{name}");
        }
    }

    #[test]
    fn malformed_names_have_exact_errors() {
        let msg = |n: &str| parse_channel_name(n).unwrap_err().to_string();
        assert_eq!(msg("S0.nm"), "channel `S0.nm`: the wavelength `nm` has no digits");
        assert_eq!(msg("S0.,nm"), "channel `S0.,nm`: the wavelength `,nm` has no digits");
        assert_eq!(msg("T.m"), "channel `T.m`: the wavelength `m` has no digits");
        assert_eq!(msg("T..nm"), "channel `T..nm`: the wavelength `` has no digits");
        assert_eq!(msg("T..550nm"), "channel `T..550nm`: the wavelength `` has no digits");
        assert_eq!(
            msg("S0.550"),
            "channel `S0.550`: the wavelength `550` has no unit (expected m or Hz with an SI prefix, e.g. nm)"
        );
        assert_eq!(
            msg("S0.5,5,5nm"),
            "channel `S0.5,5,5nm`: `5,5,5n` is not a number (expected e.g. 550,0 or 5,5E+02)"
        );
        assert_eq!(msg("S0.5E+nm"), "channel `S0.5E+nm`: `5E+n` is not a number (expected e.g. 550,0 or 5,5E+02)");
        assert_eq!(msg("S0.0nm"), "channel `S0.0nm`: `0nm` is not a positive finite wavelength");
        assert_eq!(msg("S0.0Hz"), "channel `S0.0Hz`: `0Hz` is not a positive finite wavelength");
        assert_eq!(msg("S0.1E999nm"), "channel `S0.1E999nm`: `1E999nm` is not a positive finite wavelength");
    }
}

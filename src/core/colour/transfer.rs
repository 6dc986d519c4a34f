//! Transfer (encoding) functions from linear [0, 1] to display code values.

use crate::core::choice::named_choice;

/// How linear values become code values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum Transfer {
    /// Code = linear value, as the seed page wrote its images. The default.
    #[default]
    Linear,
    /// The sRGB piecewise curve (IEC 61966-2-1:1999 §5.2).
    Srgb,
}

impl Transfer {
    /// Both choices, in menu order.
    pub const ALL: [Transfer; 2] = [Transfer::Linear, Transfer::Srgb];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            Transfer::Linear => "linear",
            Transfer::Srgb => "srgb",
        }
    }

    /// Encodes a linear value in [0, 1].
    pub fn encode(self, v: f64) -> f64 {
        match self {
            Transfer::Linear => v,
            Transfer::Srgb => srgb_encode(v),
        }
    }
}

/// The sRGB curve's constants (IEC 61966-2-1:1999 eq. 5): the linear segment's end and slope,
/// and the power segment's exponent and offset (also read by the viewer's shader).
pub const SRGB_LINEAR_END: f64 = 0.0031308;
/// Slope of the linear segment.
pub const SRGB_SLOPE: f64 = 12.92;
/// Exponent γ of the power segment, 1.055·v^(1/γ) − 0.055.
pub const SRGB_GAMMA: f64 = 2.4;
/// Offset of the power segment.
pub const SRGB_OFFSET: f64 = 0.055;

/// sRGB OETF (IEC 61966-2-1:1999 eq. 5): 12.92·v for v ≤ 0.0031308, else 1.055·v^(1/2.4) − 0.055.
///
/// Example: `srgb_encode(0.18) = 0.46135612…` (colour-science `eotf_inverse_sRGB(0.18)`).
pub fn srgb_encode(v: f64) -> f64 {
    if v <= SRGB_LINEAR_END {
        SRGB_SLOPE * v
    } else {
        (1.0 + SRGB_OFFSET) * v.powf(1.0 / SRGB_GAMMA) - SRGB_OFFSET
    }
}

/// sRGB EOTF, the inverse of [`srgb_encode`] (IEC 61966-2-1:1999 eq. 3).
pub fn srgb_decode(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

named_choice!(Transfer, "transfer");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_values() {
        assert!((srgb_encode(0.18) - 0.461_356_129_500_4).abs() < 1e-12);
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12);
        assert!((srgb_decode(srgb_encode(0.5)) - 0.5).abs() < 1e-12);
        assert_eq!(Transfer::Linear.encode(0.25), 0.25);
    }
}

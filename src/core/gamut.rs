//! Gamut handling: bringing linear RGB with channels outside [0, 1] into the display cube.

use std::fmt;
use std::str::FromStr;

use super::colorspace::RgbSpace;

/// How out-of-gamut colours are brought into [0, 1]³.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum GamutStrategy {
    /// Per-channel clip to [0, 1], as the seed page did "so that I didn't have to mess with the
    /// gamut mapping". The default, so the seed table is reproducible.
    #[default]
    Clamp,
}

impl GamutStrategy {
    /// Every strategy, in menu order.
    pub const ALL: [GamutStrategy; 1] = [GamutStrategy::Clamp];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            GamutStrategy::Clamp => "clamp",
        }
    }

    /// Maps linear RGB (finite) into [0, 1]³.
    pub fn map(self, rgb: [f64; 3], _space: &RgbSpace) -> [f64; 3] {
        match self {
            GamutStrategy::Clamp => clamp(rgb),
        }
    }
}

/// Whether any channel lies outside [0, 1].
pub fn out_of_gamut(rgb: [f64; 3]) -> bool {
    rgb.iter().any(|c| !(0.0..=1.0).contains(c))
}

/// Per-channel clip to [0, 1]. Example: (1.3, −0.2, 0.5) → (1, 0, 0.5).
pub fn clamp(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(|c| c.clamp(0.0, 1.0))
}

impl fmt::Display for GamutStrategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

impl FromStr for GamutStrategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        GamutStrategy::ALL.into_iter().find(|g| g.id() == s).ok_or_else(|| {
            let names: Vec<&str> = GamutStrategy::ALL.iter().map(|g| g.id()).collect();
            format!("unknown gamut strategy `{s}`; expected one of {}", names.join(", "))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_clips_each_channel() {
        assert_eq!(clamp([1.3, -0.2, 0.5]), [1.0, 0.0, 0.5]);
        assert!(out_of_gamut([1.0001, 0.5, 0.5]));
        assert!(!out_of_gamut([1.0, 0.0, 0.5]));
    }
}

//! Physical constants and the wavelength conventions every other module shares.

/// Maximum luminous efficacy of radiation at 555 nm, in lm/W.
///
/// Source: CIE 015:2018, §7.1 (K_m = 683 lm·W⁻¹); the seed page's `X = 683 · ∫ x̄ L dλ`.
/// Multiplying a spectral radiance integral by `K_M` gives luminance in cd/m².
pub const K_M: f64 = 683.0;

/// The wavelengths, in nm, the CIE colour-matching tables cover (CIE 015:2018, Table 6:
/// 360–830 nm; the 2015 observer starts at 390): the equal-energy illuminant's span, and the
/// range outside which a band carries no colour.
pub const CMF_RANGE_NM: (f64, f64) = (360.0, 830.0);

/// Speed of light in vacuum, m/s (exact, SI 2019); converts `Hz` channel names to wavelengths.
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// The wavelength range of the seed scene, 380–800 nm (λ = 380 + 420·x/n_x).
pub const SEED_LAMBDA_MIN: f64 = 380.0;
/// Width of the seed scene's wavelength ramp in nm.
pub const SEED_LAMBDA_SPAN: f64 = 420.0;

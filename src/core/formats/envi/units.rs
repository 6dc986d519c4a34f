//! Units in ENVI headers: `wavelength units` (a length, or wavenumber in cm⁻¹) and the radiance
//! `data units`, converted to spectone's W·m⁻²·sr⁻¹·nm⁻¹.
//!
//! The unit words are those of the ENVI header documentation ("wavelength units") and of the
//! files of NASA's imaging spectrometers (EMIT L1B: "microWatts per (steradian nanometer
//! [centimeter squared])"; AVIRIS-NG: "uW/(cm^2 sr nm)").

use super::ValueError;

/// The unit of the `wavelength` and `fwhm` lists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WavelengthUnit {
    /// nm.
    Nanometres,
    /// Another length, given as nm per unit (µm: 1000).
    Length {
        /// The header's word, for messages.
        name: &'static str,
        /// Nanometres per unit.
        nm: f64,
    },
    /// Wavenumber in cm⁻¹: λ/nm = 10⁷ / ν.
    Wavenumber,
}

impl WavelengthUnit {
    /// Reads the header word (case-insensitive); `Index`, `Unknown`, GHz and MHz are refused.
    pub fn parse(word: &str) -> Result<Self, ValueError> {
        let length = |name, nm| Ok(WavelengthUnit::Length { name, nm });
        match word.trim().to_lowercase().as_str() {
            "nanometers" | "nanometer" | "nanometres" | "nm" => Ok(WavelengthUnit::Nanometres),
            "micrometers" | "micrometer" | "micrometres" | "microns" | "micron" | "um" | "µm" | "μm" => {
                length("micrometers", 1e3)
            }
            "millimeters" | "millimeter" | "millimetres" | "mm" => length("millimeters", 1e6),
            "centimeters" | "centimeter" | "centimetres" | "cm" => length("centimeters", 1e7),
            "meters" | "meter" | "metres" | "m" => length("meters", 1e9),
            "wavenumber" | "wavenumbers" | "cm-1" | "1/cm" => Ok(WavelengthUnit::Wavenumber),
            _ => Err(ValueError::UnknownWavelengthUnit(word.trim().to_string())),
        }
    }

    /// A name for messages.
    pub fn name(self) -> &'static str {
        match self {
            WavelengthUnit::Nanometres => "nanometers",
            WavelengthUnit::Length { name, .. } => name,
            WavelengthUnit::Wavenumber => "wavenumber (cm⁻¹)",
        }
    }

    /// The wavelength in nm of `value` in this unit (a wavenumber ≤ 0 gives +∞).
    ///
    /// Example: 0.55 µm → 550 nm; 20 000 cm⁻¹ → 500 nm.
    pub fn to_nm(self, value: f64) -> f64 {
        match self {
            WavelengthUnit::Nanometres => value,
            WavelengthUnit::Length { nm, .. } => value * nm,
            WavelengthUnit::Wavenumber if value > 0.0 => 1e7 / value,
            WavelengthUnit::Wavenumber => f64::INFINITY,
        }
    }

    /// Whether increasing values mean increasing wavelengths (false for wavenumber).
    pub fn increases_with_wavelength(self) -> bool {
        !matches!(self, WavelengthUnit::Wavenumber)
    }
}

/// A spectral radiance unit: power / (area · solid angle · wavelength).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadianceUnits {
    to_si_nm: f64,
}

/// One word of a units text.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Word {
    /// Watts: the power of ten of the unit in W (µW: −6).
    Power(i32),
    /// A length: the power of ten of the unit in m (cm: −2); `squared` with an exponent 2.
    Length { metres: i32, squared: bool },
    /// Steradians.
    SolidAngle,
    /// `squared` or `square`: makes the length before (or after) it an area.
    Squared,
    /// `per`, which adds nothing: every unit but the power is a denominator.
    Filler,
}

impl RadianceUnits {
    /// Reads a radiance unit text, or `None` if it is not one. The power is the numerator and
    /// area, steradian and wavelength the denominator, whichever way the text writes them.
    ///
    /// Example: "microWatts per (steradian nanometer [centimeter squared])" (EMIT) is
    /// 10⁻⁶ W / (sr · nm · 10⁻⁴ m²) = 0.01 W·m⁻²·sr⁻¹·nm⁻¹.
    pub fn parse(text: &str) -> Option<Self> {
        let lower = text.to_lowercase();
        let words: Vec<Word> = lower
            .split(|c: char| c.is_whitespace() || "/()[]{}*·.,".contains(c))
            .filter(|t| !t.is_empty())
            .map(word)
            .collect::<Option<_>>()?;
        // Each dimension appears exactly once: a second power, area or wavelength is refused.
        let (mut power, mut area, mut wavelength, mut solid_angle) = (Vec::new(), Vec::new(), Vec::new(), 0);
        for (i, w) in words.iter().enumerate() {
            match *w {
                Word::Power(watts) => power.push(watts),
                Word::Length { metres, squared } => {
                    let next_to_squared =
                        [i.wrapping_sub(1), i + 1].iter().any(|&j| words.get(j) == Some(&Word::Squared));
                    if squared || next_to_squared {
                        area.push(metres)
                    } else {
                        wavelength.push(metres)
                    }
                }
                Word::SolidAngle => solid_angle += 1,
                Word::Squared | Word::Filler => {}
            }
        }
        let (&[power], &[area], &[wavelength], 1) = (&power[..], &area[..], &wavelength[..], solid_angle) else {
            return None;
        };
        Some(Self { to_si_nm: 10f64.powi(power - 2 * area - (wavelength + 9)) })
    }

    /// The factor from this unit to W·m⁻²·sr⁻¹·nm⁻¹.
    pub fn to_si_nm(self) -> f64 {
        self.to_si_nm
    }
}

/// One word, its exponent (`m2`, `m^2`, `m-2`, `m²`, `nm-1`) taken off first.
fn word(token: &str) -> Option<Word> {
    let base = token.trim_end_matches(|c: char| c.is_ascii_digit() || "^-+²¹⁻".contains(c));
    let exponent = &token[base.len()..];
    let squared = exponent.contains('2') || exponent.contains('²');
    let prefix = |p: &str| -> Option<i32> {
        Some(match p {
            "" => 0,
            "c" | "centi" => -2,
            "m" | "milli" => -3,
            "u" | "µ" | "μ" | "micro" => -6,
            "n" | "nano" => -9,
            _ => return None,
        })
    };
    let split = |units: &[&str]| units.iter().find_map(|u| base.strip_suffix(u).and_then(prefix));
    match base {
        "per" => return Some(Word::Filler),
        "squared" | "square" | "sq" => return Some(Word::Squared),
        "sr" | "steradian" | "steradians" | "str" => return Some(Word::SolidAngle),
        "micron" | "microns" => return Some(Word::Length { metres: -6, squared }),
        _ => {}
    }
    if let Some(watts) = split(&["watts", "watt", "w"]) {
        return Some(Word::Power(watts));
    }
    let metres = split(&["meters", "meter", "metres", "metre", "m"])?;
    Some(Word::Length { metres, squared })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factor(text: &str) -> Option<f64> {
        RadianceUnits::parse(text).map(RadianceUnits::to_si_nm)
    }

    #[test]
    fn radiance_units_convert() {
        // Hand-derived: µW/(cm²·sr·nm) = 1e-6 W / (1e-4 m² · sr · nm) = 1e-2.
        let cases = [
            ("microWatts per (steradian nanometer [centimeter squared])", 1e-2),
            ("uW/(cm^2 sr nm)", 1e-2),
            ("µW cm-2 sr-1 nm-1", 1e-2),
            ("W/(m2 sr nm)", 1.0),
            ("W m-2 sr-1 nm-1", 1.0),
            ("Watts/(m^2 * sr * micron)", 1e-3),
            ("W/(m² sr µm)", 1e-3),
            // mW/(cm²·sr·µm) = 1e-3 / (1e-4 · 1e3) = 1e-2.
            ("mW/(cm2 sr um)", 1e-2),
            ("nW/(cm2 sr nm)", 1e-5),
        ];
        for (text, want) in cases {
            let got = factor(text).unwrap_or_else(|| panic!("{text} not understood"));
            assert!((got - want).abs() <= 1e-12 * want, "{text}: {got} vs {want}");
        }
    }

    #[test]
    fn non_radiance_units_are_refused() {
        for text in
            ["DN", "counts", "reflectance", "W/(m2 nm)", "W/(sr nm)", "W/(m2 sr sr nm)", "W W/(m2 sr nm)", "furlongs"]
        {
            assert_eq!(factor(text), None, "{text}");
        }
    }

    #[test]
    fn wavelength_units() {
        assert_eq!(WavelengthUnit::parse("Micrometers").unwrap().to_nm(0.55), 550.0);
        assert_eq!(WavelengthUnit::parse("Wavenumber").unwrap().to_nm(20_000.0), 500.0);
        assert_eq!(WavelengthUnit::parse(" nm ").unwrap(), WavelengthUnit::Nanometres);
        assert!(WavelengthUnit::parse("Unknown").is_err());
        assert!(WavelengthUnit::parse("GHz").is_err());
    }
}

//! The `units` attributes of the products' variables (CF conventions, which NetCDF products
//! follow): band centres and widths in a length unit, radiance in a spectral radiance unit,
//! reflectance unitless; each converted to what spectone integrates, an unknown one refused.

use super::file::H5;
use super::HdfError;
use crate::core::formats::envi::units::{RadianceUnits, WavelengthUnit};

/// The words of a unitless reflectance's `units` (CF's "1" among them).
const UNITLESS: [&str; 5] = ["", "1", "unitless", "none", "reflectance"];

/// The unit of the band centres in `dataset`: its `units` attribute, or nm where it has none
/// (what every product's document gives); and how `info` names it.
pub fn wavelength_unit(file: &H5, dataset: &str) -> Result<(WavelengthUnit, String), HdfError> {
    match file.text(dataset, "units")? {
        None => Ok((WavelengthUnit::Nanometres, "nm, the product's".to_string())),
        Some(text) => WavelengthUnit::parse(&text)
            .map(|unit| (unit, text.clone()))
            .map_err(|_| unit_error(file, dataset, &text, "a wavelength unit (nm, µm, …)")),
    }
}

/// The factor from `dataset`'s radiance unit (its `units`, else `default`) to
/// W·m⁻²·sr⁻¹·nm⁻¹, and the unit's text.
pub fn radiance_factor(file: &H5, dataset: &str, default: &str) -> Result<(f64, String), HdfError> {
    let text = file.text(dataset, "units")?.unwrap_or_else(|| default.to_string());
    let units =
        RadianceUnits::parse(&text).ok_or_else(|| unit_error(file, dataset, &text, "a spectral radiance unit"))?;
    Ok((units.to_si_nm(), text))
}

/// Refuses a reflectance `dataset` whose `units` is not unitless.
pub fn check_unitless(file: &H5, dataset: &str) -> Result<(), HdfError> {
    match file.text(dataset, "units")? {
        Some(text) if !UNITLESS.contains(&text.to_lowercase().as_str()) => {
            Err(unit_error(file, dataset, &text, "unitless (reflectance)"))
        }
        _ => Ok(()),
    }
}

fn unit_error(file: &H5, dataset: &str, unit: &str, expected: &'static str) -> HdfError {
    HdfError::Unit {
        path: file.path().to_path_buf(),
        object: format!("dataset `{dataset}`"),
        unit: unit.to_string(),
        expected,
    }
}

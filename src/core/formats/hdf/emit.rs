//! NASA EMIT L1B radiance and L2A reflectance (NetCDF4), as the EMIT Data Product User Guide
//! (LP DAAC, with its EMITL1BRAD and EMITL2ARFL product pages) lays them out: the root variable
//! `radiance` (µW·cm⁻²·sr⁻¹·nm⁻¹, its `units` attribute) or `reflectance` (unitless), stored
//! downtrack × crosstrack × bands with the fill value −9999; `sensor_band_parameters/wavelengths`
//! and `fwhm` (nm); L2A's `sensor_band_parameters/good_wavelengths` (1 good, 0 a band in water
//! absorption, left out); and the geometry lookup table `location/glt_x`, `glt_y` (1-based
//! crosstrack and downtrack index of the sensor pixel at each orthorectified pixel, 0 none),
//! which NASA's `emit_tools.ortho_xr` applies and `--ortho` applies here.

use super::cube::{Axes, Glt, Layout, Values};
use super::file::H5;
use super::units::{check_unitless, radiance_factor, wavelength_unit};
use super::{HdfError, Product};
use crate::core::formats::multiband_tiff::TiffReport;
use crate::core::spectral::image::Quantity;

/// L1B's radiance variable.
pub const RADIANCE: &str = "radiance";
/// L2A's reflectance variable.
pub const REFLECTANCE: &str = "reflectance";
/// The band centres.
pub const WAVELENGTHS: &str = "sensor_band_parameters/wavelengths";
/// The band widths.
const FWHM: &str = "sensor_band_parameters/fwhm";
/// L2A's good-band flags.
const GOOD: &str = "sensor_band_parameters/good_wavelengths";
/// The GLT's sensor columns and rows.
const GLT_X: &str = "location/glt_x";
const GLT_Y: &str = "location/glt_y";
/// The fill value of EMIT's science variables where the file's `_FillValue` does not say.
const FILL: f64 = -9999.0;
/// L1B radiance's unit, as the user guide gives it, where the variable has no `units`.
const RADIANCE_UNIT: &str = "uW/cm^2/SR/nm";

/// Where an EMIT file's cube is (downtrack × crosstrack × bands) and what it holds.
pub fn layout(file: &H5, product: Product, ortho: bool) -> Result<Layout, HdfError> {
    let dataset = if product == Product::EmitL1bRadiance { RADIANCE } else { REFLECTANCE };
    let (gain, scaling, quantity) = values(file, dataset)?;
    let (unit, unit_text) = wavelength_unit(file, WAVELENGTHS)?;
    let centres = file.vector(WAVELENGTHS)?;
    let (used, notes) = good_bands(file, product, centres.len())?;
    let (fill, fill_source) = match file.number(dataset, "_FillValue")? {
        Some(v) => (v, format!("`{dataset}@_FillValue`")),
        None => (FILL, "the user guide's fill value".to_string()),
    };
    let report = TiffReport {
        wavelengths: format!("`{WAVELENGTHS}` ± `{FWHM}`/2 ({unit_text})"),
        scaling,
        nodata: Some((fill, fill_source)),
        ..TiffReport::default()
    };
    let mut notes = notes;
    let glt = if ortho { Some(glt(file)?) } else { None };
    if !ortho {
        notes.push("grid: the sensor's (downtrack × crosstrack); --ortho shows the orthorectified grid".to_string());
    }
    Ok(Layout {
        dataset: dataset.to_string(),
        axes: Axes { rows: 0, cols: 1, bands: 2 },
        centres: (centres, format!("dataset `{WAVELENGTHS}`")),
        fwhm: (file.vector(FWHM)?, format!("dataset `{FWHM}`")),
        unit,
        used,
        values: Values { gain, offset: 0.0, fill: Some(fill), quantity },
        report,
        notes,
        glt,
    })
}

/// The gain from the variable's unit to spectone's, `info`'s line, and the quantity.
fn values(file: &H5, dataset: &str) -> Result<(f64, String, Quantity), HdfError> {
    if dataset == REFLECTANCE {
        check_unitless(file, dataset)?;
        return Ok((1.0, format!("reflectance: `{dataset}` as stored (unitless)"), Quantity::Reflectance));
    }
    let (factor, text) = radiance_factor(file, dataset, RADIANCE_UNIT)?;
    Ok((factor, format!("radiance: `{dataset}` × {factor} from {text} to W·m⁻²·sr⁻¹·nm⁻¹"), Quantity::Radiance))
}

/// The bands to read: all of L1B's; L2A's whose `good_wavelengths` is 1; and a note of those left out.
fn good_bands(file: &H5, product: Product, bands: usize) -> Result<(Vec<usize>, Vec<String>), HdfError> {
    if product == Product::EmitL1bRadiance || !file.has(GOOD) {
        return Ok(((0..bands).collect(), Vec::new()));
    }
    let good = file.vector(GOOD)?;
    if good.len() != bands {
        return Err(HdfError::BandCount {
            path: file.path().to_path_buf(),
            list: format!("dataset `{GOOD}`"),
            found: good.len(),
            cube: REFLECTANCE.to_string(),
            bands,
        });
    }
    let used: Vec<usize> = (0..bands).filter(|&b| good[b] != 0.0).collect();
    let note = format!("bad bands: {} (`{GOOD}` = 0), left out", bands - used.len());
    Ok((used, vec![note]))
}

/// The orthorectified grid of `location/glt_x` and `glt_y`.
fn glt(file: &H5) -> Result<Glt, HdfError> {
    let (x, size) = file.table(GLT_X, "ortho rows × ortho columns")?;
    let (y, size_y) = file.table(GLT_Y, "ortho rows × ortho columns")?;
    if size != size_y {
        return Err(HdfError::Value {
            path: file.path().to_path_buf(),
            object: format!("dataset `{GLT_Y}`"),
            text: format!("shape {size_y:?}"),
            reason: "differs from `location/glt_x`'s",
        });
    }
    Ok(Glt { x, y, size: (size.1, size.0), source: "location/glt_x, glt_y" })
}

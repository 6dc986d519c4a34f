//! AVIRIS-3 and AVIRIS-5 L2A orthorectified reflectance (`…_L2A_OE_…_RFL_ORT.nc`, NetCDF4), as
//! JPL and ORNL DAAC distribute it (collections AV3_L2A_RFL and AV5_L2A_RFL): a `reflectance`
//! group holding `reflectance` (wavelength × northing × easting, unitless, fill −9999 in its
//! `_FillValue`), `wavelength` and `fwhm` (nm). JPL's AVIRIS-3 distribution document describes
//! the ENVI products; the NetCDF group layout is that of the files as distributed (read the
//! same way by JPL's `SpectralUtil nc-to-envi`), an assumption docs/formats.md names.

use super::cube::{Axes, Layout, Values};
use super::file::H5;
use super::units::{check_unitless, wavelength_unit};
use super::HdfError;
use crate::core::formats::multiband_tiff::TiffReport;
use crate::core::spectral::image::Quantity;

/// The reflectance cube.
pub const CUBE: &str = "reflectance/reflectance";
/// The band centres.
const WAVELENGTH: &str = "reflectance/wavelength";
/// The band widths.
const FWHM: &str = "reflectance/fwhm";
/// The fill value where the cube's `_FillValue` does not say.
const FILL: f64 = -9999.0;

/// Where an AVIRIS-3/5 reflectance file's cube is (bands × rows × columns) and what it holds.
pub fn layout(file: &H5) -> Result<Layout, HdfError> {
    check_unitless(file, CUBE)?;
    let (unit, unit_text) = wavelength_unit(file, WAVELENGTH)?;
    let centres = file.vector(WAVELENGTH)?;
    let (fill, fill_source) = match file.number(CUBE, "_FillValue")? {
        Some(v) => (v, format!("`{CUBE}@_FillValue`")),
        None => (FILL, "AVIRIS's fill value −9999".to_string()),
    };
    let report = TiffReport {
        wavelengths: format!("`{WAVELENGTH}` ± `{FWHM}`/2 ({unit_text})"),
        scaling: format!("reflectance: `{CUBE}` as stored (unitless)"),
        nodata: Some((fill, fill_source)),
        ..TiffReport::default()
    };
    Ok(Layout {
        dataset: CUBE.to_string(),
        axes: Axes { bands: 0, rows: 1, cols: 2 },
        used: (0..centres.len()).collect(),
        centres: (centres, format!("dataset `{WAVELENGTH}`")),
        fwhm: (file.vector(FWHM)?, format!("dataset `{FWHM}`")),
        unit,
        values: Values { gain: 1.0, offset: 0.0, fill: Some(fill), quantity: Quantity::Reflectance },
        report,
        notes: vec!["grid: orthorectified (northing × easting), as stored".to_string()],
        glt: None,
    })
}

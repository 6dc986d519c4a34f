//! PRISMA L2D geocoded surface reflectance (HDF-EOS5, `PRS_L2D_STD_…he5`), as ASI's "PRISMA
//! Product Specification Document" lays it out (the document itself is behind ASI's
//! registration; the readers that follow it, EnMAP-Box, prismaread and HyperCoast, agree on
//! this): the cube `HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields/VNIR_Cube`, stored rows × bands ×
//! columns as uint16; its band centres and widths in the root attributes `List_Cw_Vnir` and
//! `List_Fwhm_Vnir` (nm, listed from long to short wavelengths; 0 marks an unused band, as does
//! 0 in `List_Cw_Vnir_Flags` where present); reflectance = `L2ScaleVnirMin` + DN ·
//! (`L2ScaleVnirMax` − `L2ScaleVnirMin`) / 65535. Only the VNIR cube is read: it holds the
//! visible range (the SWIR cube starts near 920 nm).

use super::cube::{Axes, Layout, Values};
use super::file::H5;
use super::HdfError;
use crate::core::formats::envi::units::WavelengthUnit;
use crate::core::formats::multiband_tiff::TiffReport;
use crate::core::spectral::image::Quantity;

/// The VNIR cube.
pub const VNIR_CUBE: &str = "HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields/VNIR_Cube";
/// The root attributes of the band centres, widths and flags.
const CENTRES: &str = "List_Cw_Vnir";
const WIDTHS: &str = "List_Fwhm_Vnir";
const FLAGS: &str = "List_Cw_Vnir_Flags";
/// The root attributes of the scaling.
const SCALE_MIN: &str = "L2ScaleVnirMin";
const SCALE_MAX: &str = "L2ScaleVnirMax";
/// The largest DN of the uint16 cube, which `L2ScaleVnirMax` maps to.
const DN_MAX: f64 = 65535.0;

/// Where a PRISMA L2D file's VNIR cube is (rows × bands × columns) and what it holds.
pub fn layout(file: &H5) -> Result<Layout, HdfError> {
    let stored = file.type_name(VNIR_CUBE)?;
    if stored != "uint16" {
        return Err(value_error(file, format!("dataset `{VNIR_CUBE}`"), stored, "is not uint16 (L2D's DN)"));
    }
    let centres = root_list(file, CENTRES)?;
    let flags = file.numbers("", FLAGS)?;
    let used: Vec<usize> = (0..centres.len())
        .filter(|&b| centres[b] != 0.0 && flags.as_ref().is_none_or(|f| f.get(b).is_some_and(|&v| v != 0.0)))
        .collect();
    let (min, max) = (root_number(file, SCALE_MIN)?, root_number(file, SCALE_MAX)?);
    if max <= min {
        return Err(value_error(
            file,
            format!("attribute `@{SCALE_MAX}`"),
            max.to_string(),
            "is not above L2ScaleVnirMin",
        ));
    }
    let fill = file.number(VNIR_CUBE, "_FillValue")?;
    let report = TiffReport {
        wavelengths: format!("root attributes `{CENTRES}` ± `{WIDTHS}`/2 (nm), 0 = unused band"),
        scaling: format!(
            "reflectance: {SCALE_MIN} + DN·({SCALE_MAX} − {SCALE_MIN})/65535 = {min} + DN·{}",
            (max - min) / DN_MAX
        ),
        nodata: fill.map(|v| (v, format!("`{VNIR_CUBE}@_FillValue`"))),
        ..TiffReport::default()
    };
    let unused = centres.len() - used.len();
    Ok(Layout {
        dataset: VNIR_CUBE.to_string(),
        axes: Axes { rows: 0, bands: 1, cols: 2 },
        centres: (centres, format!("attribute `@{CENTRES}`")),
        fwhm: (root_list(file, WIDTHS)?, format!("attribute `@{WIDTHS}`")),
        unit: WavelengthUnit::Nanometres,
        used,
        values: Values { gain: (max - min) / DN_MAX, offset: min, fill, quantity: Quantity::Reflectance },
        report,
        notes: vec![format!("unused bands: {unused} (centre 0), left out; the SWIR cube is not read")],
        glt: None,
    })
}

fn root_list(file: &H5, name: &str) -> Result<Vec<f64>, HdfError> {
    file.numbers("", name)?.ok_or_else(|| missing(file, name))
}

fn root_number(file: &H5, name: &str) -> Result<f64, HdfError> {
    file.number("", name)?.ok_or_else(|| missing(file, name))
}

fn missing(file: &H5, name: &str) -> HdfError {
    HdfError::Missing { path: file.path().to_path_buf(), object: format!("root attribute `{name}`") }
}

fn value_error(file: &H5, object: String, text: String, reason: &'static str) -> HdfError {
    HdfError::Value { path: file.path().to_path_buf(), object, text, reason }
}

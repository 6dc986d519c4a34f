//! PRISMA L1 top-of-atmosphere radiance and L2D geocoded surface reflectance (HDF-EOS5,
//! `PRS_L1_STD_OFFL_…he5`, `PRS_L2D_STD_…he5`), as ASI's "PRISMA Product Specification
//! Document" lays them out (the document itself is behind ASI's registration; the readers that
//! follow it, EnMAP-Box, prismaread, HyperCoast and satpy, agree on this): the cube
//! `HDFEOS/SWATHS/PRS_L1_HCO/Data Fields/VNIR_Cube` or `…/PRS_L2D_HCO/…`, stored rows × bands ×
//! columns as uint16; its band centres and widths in the root attributes `List_Cw_Vnir` and
//! `List_Fwhm_Vnir` (nm, listed from long to short wavelengths; 0 marks an unused band, as does
//! 0 in `List_Cw_Vnir_Flags` where present). L1: radiance = DN / `ScaleFactor_Vnir` −
//! `Offset_Vnir` in W·m⁻²·sr⁻¹·µm⁻¹ (so satpy's PRISMA reader and GRASS's `i.hyper.import`;
//! ACOLITE's disabled code adds the offset instead: the document would settle it). L2D: reflectance =
//! `L2ScaleVnirMin` + DN · (`L2ScaleVnirMax` − `L2ScaleVnirMin`) / 65535. Only the VNIR cube is
//! read: it holds the visible range (the SWIR cube starts near 920 nm).

use super::cube::{Axes, Layout, Values};
use super::file::H5;
use super::HdfError;
use crate::core::formats::envi::units::{RadianceUnits, WavelengthUnit};
use crate::core::formats::multiband_tiff::TiffReport;
use crate::core::spectral::image::Quantity;

/// The VNIR cube of L2D.
pub const VNIR_CUBE: &str = "HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields/VNIR_Cube";
/// The VNIR cube of L1.
pub const L1_VNIR_CUBE: &str = "HDFEOS/SWATHS/PRS_L1_HCO/Data Fields/VNIR_Cube";
/// The root attributes of L1's calibration.
const L1_SCALE: &str = "ScaleFactor_Vnir";
const L1_OFFSET: &str = "Offset_Vnir";
/// The unit of L1's radiance.
const L1_RADIANCE_UNIT: &str = "W m-2 sr-1 um-1";
/// The root attributes of the band centres, widths and flags.
const CENTRES: &str = "List_Cw_Vnir";
const WIDTHS: &str = "List_Fwhm_Vnir";
const FLAGS: &str = "List_Cw_Vnir_Flags";
/// The root attributes of the scaling.
const SCALE_MIN: &str = "L2ScaleVnirMin";
const SCALE_MAX: &str = "L2ScaleVnirMax";
/// The largest DN of the uint16 cube, which `L2ScaleVnirMax` maps to.
const DN_MAX: f64 = 65535.0;

/// Which PRISMA product: its cube and how its DN become values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// L1 top-of-atmosphere radiance.
    L1,
    /// L2D geocoded surface reflectance.
    L2d,
}

impl Level {
    /// The VNIR cube's dataset.
    pub fn cube(self) -> &'static str {
        match self {
            Level::L1 => L1_VNIR_CUBE,
            Level::L2d => VNIR_CUBE,
        }
    }
}

/// Where a PRISMA file's VNIR cube is (rows × bands × columns) and what it holds.
pub fn layout(file: &H5, level: Level) -> Result<Layout, HdfError> {
    let cube = level.cube();
    let stored = file.type_name(cube)?;
    if stored != "uint16" {
        return Err(value_error(file, format!("dataset `{cube}`"), stored, "is not uint16 (PRISMA's DN)"));
    }
    let centres = root_list(file, CENTRES)?;
    let flags = file.numbers("", FLAGS)?;
    let used: Vec<usize> = (0..centres.len())
        .filter(|&b| centres[b] != 0.0 && flags.as_ref().is_none_or(|f| f.get(b).is_some_and(|&v| v != 0.0)))
        .collect();
    let (values, scaling) = match level {
        Level::L1 => l1_values(file)?,
        Level::L2d => l2d_values(file)?,
    };
    let fill = file.number(cube, "_FillValue")?;
    let report = TiffReport {
        wavelengths: format!("root attributes `{CENTRES}` ± `{WIDTHS}`/2 (nm), 0 = unused band"),
        scaling,
        nodata: fill.map(|v| (v, format!("`{cube}@_FillValue`"))),
        ..TiffReport::default()
    };
    let unused = centres.len() - used.len();
    Ok(Layout {
        dataset: cube.to_string(),
        axes: Axes { rows: 0, bands: 1, cols: 2 },
        centres: (centres, format!("attribute `@{CENTRES}`")),
        fwhm: (root_list(file, WIDTHS)?, format!("attribute `@{WIDTHS}`")),
        unit: WavelengthUnit::Nanometres,
        used,
        values: Values { fill, ..values },
        report,
        notes: vec![format!("unused bands: {unused} (centre 0), left out; the SWIR cube is not read")],
        glt: None,
    })
}

/// L1's radiance, DN / `ScaleFactor_Vnir` − `Offset_Vnir` in W·m⁻²·sr⁻¹·µm⁻¹, in spectone's unit.
fn l1_values(file: &H5) -> Result<(Values, String), HdfError> {
    let (scale, offset) = (root_number(file, L1_SCALE)?, root_number(file, L1_OFFSET)?);
    if scale <= 0.0 {
        return Err(value_error(file, format!("attribute `@{L1_SCALE}`"), scale.to_string(), "is not above 0"));
    }
    let unit = RadianceUnits::parse(L1_RADIANCE_UNIT)
        .expect("PRISMA's L1 radiance unit is one RadianceUnits reads (tested below)")
        .to_si_nm();
    let values = Values { gain: unit / scale, offset: -offset * unit, fill: None, quantity: Quantity::Radiance };
    let line = format!(
        "radiance: (DN / {L1_SCALE} − {L1_OFFSET}) × {unit} from {L1_RADIANCE_UNIT} to W·m⁻²·sr⁻¹·nm⁻¹ = DN·{} − {}",
        values.gain, -values.offset
    );
    Ok((values, line))
}

/// L2D's reflectance, `L2ScaleVnirMin` + DN·(`L2ScaleVnirMax` − `L2ScaleVnirMin`)/65535.
fn l2d_values(file: &H5) -> Result<(Values, String), HdfError> {
    let (min, max) = (root_number(file, SCALE_MIN)?, root_number(file, SCALE_MAX)?);
    if max <= min {
        return Err(value_error(
            file,
            format!("attribute `@{SCALE_MAX}`"),
            max.to_string(),
            "is not above L2ScaleVnirMin",
        ));
    }
    let values = Values { gain: (max - min) / DN_MAX, offset: min, fill: None, quantity: Quantity::Reflectance };
    let line = format!("reflectance: {SCALE_MIN} + DN·({SCALE_MAX} − {SCALE_MIN})/65535 = {min} + DN·{}", values.gain);
    Ok((values, line))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn l1_radiance_per_micrometre_is_a_thousandth_per_nanometre() {
        let unit = RadianceUnits::parse(L1_RADIANCE_UNIT).unwrap().to_si_nm();
        assert!((unit - 1e-3).abs() < 1e-18, "{unit}");
    }
}

//! EnMAP L1B, L1C and L2A products: a GeoTIFF of digital numbers (`…-SPECTRAL_IMAGE.TIF`; L1B's
//! visible detector `…-SPECTRAL_IMAGE_VNIR.TIF`) beside `…-METADATA.XML`, which gives each band's
//! centre, FWHM, gain and offset (`level_X/specific/bandCharacterisation/bandID[@number]/
//! wavelengthCenterOfBand`, `FWHMOfBand`, `GainOfBand`, `OffsetOfBand`, in nm), the processing
//! level (`level_X/base/level`) and the background value (`level_X/specific/backgroundValue`).
//!
//! Source: DLR, "EnMAP HSI Level 1 Product Specification" (EN-PCV-ICD-2009-2) and "EnMAP HSI
//! Level 2A Product Specification": value = GainOfBand·DN + OffsetOfBand, radiance in
//! mW·m⁻²·sr⁻¹·nm⁻¹ at L1B and L1C, surface reflectance (0…1) at L2A, whose background is −32768.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::band_stack::BandStackError;
use super::envi::band_plan::plan_bands;
use super::envi::units::{RadianceUnits, WavelengthUnit};
use super::envi::BandsError;
use super::multiband_tiff::{calibrate, read_planes, Calibration, SampleScale, TiffReport};
use super::registry::EnmapProduct;
use super::tiff_stream::{Chunks, Conversion, TiffStream};
use super::xml_leaves::{leaves, Leaf, XmlError};
use crate::core::fix::Fix;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// The metadata's root element.
const ROOT: &str = "level_X";
/// The unit of L1B and L1C radiance (gain·DN + offset), as the product specification gives it.
pub const L1_RADIANCE_UNIT: &str = "mW m-2 sr-1 nm-1";
/// The background (no-data) value of L2A images where the metadata gives none.
const L2A_BACKGROUND: f64 = -32768.0;
/// Metadata files larger than this are refused before being read (real ones are about 1 MiB).
const MAX_METADATA_BYTES: u64 = 64 << 20;
/// The band elements, in the order a band lists them.
const BAND_FIELDS: [&str; 4] = ["wavelengthCenterOfBand", "FWHMOfBand", "GainOfBand", "OffsetOfBand"];

/// Why an EnMAP product could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EnmapError {
    /// The metadata file could not be read.
    #[error("{path}: {action}")]
    Io { path: PathBuf, action: &'static str, source: std::io::Error },
    /// The metadata is not a whole XML document.
    #[error("{path}: {reason}")]
    Xml { path: PathBuf, reason: XmlError },
    /// The metadata is larger than any EnMAP product's.
    #[error("{path}: {bytes} bytes is more than EnMAP metadata holds (at most {MAX_METADATA_BYTES} bytes are read)")]
    TooLarge { path: PathBuf, bytes: u64 },
    /// The metadata's root element is not EnMAP's.
    #[error("{path}: the root element is <{root}>, not <{ROOT}>: not EnMAP metadata")]
    NotEnmap { path: PathBuf, root: String },
    /// An element the reader needs is missing.
    #[error("{path}: element `{element}` is missing")]
    Missing { path: PathBuf, element: String },
    /// An element's text was refused.
    #[error("{path}: element `{element}`: `{text}` {reason}")]
    Value { path: PathBuf, element: String, text: String, reason: &'static str },
    /// The image does not hold the metadata's bands.
    #[error("{path}: the image has {image} bands, but {metadata} describes {described}")]
    BandCount { path: PathBuf, image: usize, metadata: PathBuf, described: usize },
    /// The bands' centres and widths do not make bins with a visible one.
    #[error("{path}: {reason}")]
    Bands { path: PathBuf, reason: BandsError },
    /// The image could not be read.
    #[error(transparent)]
    Image(#[from] BandStackError),
}

impl EnmapError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            EnmapError::Image(e) => e.fix(),
            _ => None,
        }
    }
}

/// An EnMAP processing level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Radiance in sensor geometry.
    L1B,
    /// Radiance, orthorectified.
    L1C,
    /// Surface reflectance, orthorectified.
    L2A,
}

/// One band of `bandCharacterisation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Centre, nm.
    pub centre: f64,
    /// Full width at half maximum, nm.
    pub fwhm: f64,
    /// value = gain·DN + offset.
    pub gain: f64,
    /// See `gain`.
    pub offset: f64,
}

/// What the reader takes from `METADATA.XML`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnmapMetadata {
    /// The processing level.
    pub level: Level,
    /// The bands, by `number` (1, 2, …).
    pub bands: Vec<Band>,
    /// `backgroundValue`, if given.
    pub background: Option<f64>,
}

/// A read EnMAP image.
#[derive(Debug, Clone)]
pub struct EnmapImage {
    /// The metadata file.
    pub metadata_path: PathBuf,
    /// What it gave.
    pub metadata: EnmapMetadata,
    /// The visible bands as radiance (W·m⁻²·sr⁻¹·nm⁻¹) or reflectance.
    pub image: SpectralImage,
    /// Where the wavelengths, values and no-data came from.
    pub report: TiffReport,
}

/// Reads the EnMAP image at `path`, whose metadata `product` names (`registry::enmap_product`).
pub fn read_enmap(path: &Path, product: &EnmapProduct, max_memory: u64) -> Result<EnmapImage, EnmapError> {
    let metadata_path = product.metadata.clone();
    let metadata = read_metadata(&metadata_path)?;
    let planes = read_planes(path, max_memory, SampleScale::AsStored)?;
    let EnmapValues { conversion, scaling, nodata } = conversion(path, product, &metadata, planes.planes.len())?;
    let Conversion { plan, calibrations, factor, quantity, .. } = &conversion;
    let (image, nodata_pixels) = calibrate(path, planes, plan, calibrations, *factor, conversion.nodata, *quantity)?;
    let report = TiffReport {
        wavelengths: "METADATA.XML's wavelengthCenterOfBand ± FWHMOfBand/2 (nm)".to_string(),
        scaling,
        nodata,
        nodata_pixels,
        invisible_bands: conversion.plan.invisible,
        overlapping_bands: conversion.plan.overlapping,
        sidecar_not_used: None,
    };
    Ok(EnmapImage { metadata_path, metadata, image, report })
}

/// Opens the EnMAP image at `path` for streaming (`tiff_stream`), checking what [`read_enmap`]
/// checks before it reads a sample; `None` for an image that is read whole (several pages).
pub fn open_enmap_stream(
    path: &Path,
    product: &EnmapProduct,
    max_memory: u64,
) -> Result<Option<TiffStream>, EnmapError> {
    let metadata = read_metadata(&product.metadata)?;
    let Some(chunks) = Chunks::probe(path)? else { return Ok(None) };
    let values = conversion(path, product, &metadata, chunks.samples)?;
    Ok(Some(TiffStream::new(path, chunks, values.conversion, max_memory)))
}

/// How the `image_bands` of the image at `path` become values by `metadata`: the band plan, each
/// band's gain and offset, the level's unit factor, quantity and `info` line, and the no-data
/// value and where it came from.
fn conversion(
    path: &Path,
    product: &EnmapProduct,
    metadata: &EnmapMetadata,
    image_bands: usize,
) -> Result<EnmapValues, EnmapError> {
    let described = metadata.bands.len();
    let fits = if product.first_detector { image_bands <= described } else { image_bands == described };
    if !fits || image_bands == 0 {
        return Err(EnmapError::BandCount {
            path: path.to_path_buf(),
            image: image_bands,
            metadata: product.metadata.clone(),
            described,
        });
    }
    let bands = &metadata.bands[..image_bands];
    let centres: Vec<f64> = bands.iter().map(|b| b.centre).collect();
    let fwhm: Vec<f64> = bands.iter().map(|b| b.fwhm).collect();
    let plan = plan_bands(&centres, Some(&fwhm), WavelengthUnit::Nanometres)
        .map_err(|reason| EnmapError::Bands { path: product.metadata.clone(), reason })?;
    let calibrations: Vec<Calibration> = bands.iter().map(|b| Calibration { gain: b.gain, offset: b.offset }).collect();
    let (quantity, factor, scaling) = values(metadata.level);
    let nodata = match (metadata.background, metadata.level) {
        (Some(v), _) => Some((v, "METADATA.XML's backgroundValue".to_string())),
        (None, Level::L2A) => Some((L2A_BACKGROUND, "the L2A specification's background −32768".to_string())),
        (None, _) => None,
    };
    let conversion = Conversion { plan, calibrations, factor, nodata: nodata.as_ref().map(|n| n.0), quantity };
    Ok(EnmapValues { conversion, scaling, nodata })
}

/// What [`conversion`] finds: how samples become values, and for `info` the scaling's line and
/// the no-data value with where it came from.
struct EnmapValues {
    conversion: Conversion,
    scaling: String,
    nodata: Option<(f64, String)>,
}

/// The quantity of a level, the factor from gain·DN + offset to spectone's unit, and a line for `info`.
fn values(level: Level) -> (Quantity, f64, String) {
    match level {
        Level::L1B | Level::L1C => {
            let factor = RadianceUnits::parse(L1_RADIANCE_UNIT)
                .expect("the L1 radiance unit is one RadianceUnits reads (tested below)")
                .to_si_nm();
            let line = format!(
                "radiance: (GainOfBand·DN + OffsetOfBand) × {factor} from {L1_RADIANCE_UNIT} to W·m⁻²·sr⁻¹·nm⁻¹"
            );
            (Quantity::Radiance, factor, line)
        }
        Level::L2A => (Quantity::Reflectance, 1.0, "reflectance: GainOfBand·DN + OffsetOfBand".to_string()),
    }
}

/// Reads and checks `METADATA.XML`.
pub fn read_metadata(path: &Path) -> Result<EnmapMetadata, EnmapError> {
    let io = |action, source| EnmapError::Io { path: path.to_path_buf(), action, source };
    let len = std::fs::metadata(path).map_err(|e| io("cannot read the metadata file's size", e))?.len();
    if len > MAX_METADATA_BYTES {
        return Err(EnmapError::TooLarge { path: path.to_path_buf(), bytes: len });
    }
    let bytes = std::fs::read(path).map_err(|e| io("cannot read the metadata file", e))?;
    parse_metadata(path, &String::from_utf8_lossy(&bytes))
}

/// Parses the text of `METADATA.XML` (`path` names it in errors).
pub fn parse_metadata(path: &Path, xml: &str) -> Result<EnmapMetadata, EnmapError> {
    let xml_error = |reason| EnmapError::Xml { path: path.to_path_buf(), reason };
    let (root, leaves) = leaves(xml).map_err(xml_error)?;
    if root != ROOT {
        return Err(EnmapError::NotEnmap { path: path.to_path_buf(), root });
    }
    let missing = |element: &str| EnmapError::Missing { path: path.to_path_buf(), element: element.to_string() };
    let find = |names: &[&str]| leaves.iter().find(|l| l.is_at(names));
    let level_leaf = find(&[ROOT, "base", "level"]).ok_or_else(|| missing("level_X/base/level"))?;
    let level = match level_leaf.text.as_str() {
        "L1B" => Level::L1B,
        "L1C" => Level::L1C,
        "L2A" => Level::L2A,
        other => return Err(value_error(path, "level_X/base/level", other, "is not L1B, L1C or L2A")),
    };
    let background = find(&[ROOT, "specific", "backgroundValue"])
        .map(|l| number(path, "level_X/specific/backgroundValue", &l.text))
        .transpose()?;
    Ok(EnmapMetadata { level, bands: band_characterisation(path, &leaves)?, background })
}

/// The bands of `bandCharacterisation`, numbered 1, 2, … with every field.
fn band_characterisation(path: &Path, leaves: &[Leaf]) -> Result<Vec<Band>, EnmapError> {
    let mut found: BTreeMap<usize, [Option<f64>; 4]> = BTreeMap::new();
    let band_path = [ROOT, "specific", "bandCharacterisation", "bandID"];
    let in_band = |l: &&Leaf| l.path.len() == 5 && l.path[..4].iter().map(|e| e.name.as_str()).eq(band_path);
    for leaf in leaves.iter().filter(in_band) {
        let Some(field) = BAND_FIELDS.iter().position(|f| *f == leaf.element().name) else { continue };
        let number_text = leaf.path[3].attribute("number").unwrap_or_default();
        let element = format!("bandID number=\"{number_text}\"/{}", BAND_FIELDS[field]);
        let band_number = number_text
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| value_error(path, "bandID", number_text, "is not a band number (1, 2, …)"))?;
        found.entry(band_number).or_default()[field] = Some(number(path, &element, &leaf.text)?);
    }
    if found.is_empty() {
        return Err(EnmapError::Missing {
            path: path.to_path_buf(),
            element: "level_X/specific/bandCharacterisation/bandID".to_string(),
        });
    }
    let mut bands = Vec::with_capacity(found.len());
    for (expected, (number, fields)) in (1..).zip(found) {
        let element = |field: usize| format!("bandID number=\"{expected}\"/{}", BAND_FIELDS[field]);
        if number != expected {
            return Err(EnmapError::Missing {
                path: path.to_path_buf(),
                element: format!("bandID number=\"{expected}\""),
            });
        }
        let get =
            |f: usize| fields[f].ok_or_else(|| EnmapError::Missing { path: path.to_path_buf(), element: element(f) });
        let band = Band { centre: get(0)?, fwhm: get(1)?, gain: get(2)?, offset: get(3)? };
        if band.fwhm <= 0.0 {
            return Err(value_error(path, &element(1), &band.fwhm.to_string(), "is not a positive width"));
        }
        if band.gain == 0.0 {
            return Err(value_error(path, &element(2), "0", "cannot scale values"));
        }
        bands.push(band);
    }
    Ok(bands)
}

fn value_error(path: &Path, element: &str, text: &str, reason: &'static str) -> EnmapError {
    EnmapError::Value { path: path.to_path_buf(), element: element.to_string(), text: text.to_string(), reason }
}

fn number(path: &Path, element: &str, text: &str) -> Result<f64, EnmapError> {
    let parsed = text.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    parsed.ok_or_else(|| value_error(path, element, text, "is not a finite number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<level_X><base><level>L1B</level></base><specific>
<bandCharacterisation>
<bandID number="1"><wavelengthCenterOfBand>423.03</wavelengthCenterOfBand><FWHMOfBand>6.93</FWHMOfBand><GainOfBand>5.16e-06</GainOfBand><OffsetOfBand>0.0459</OffsetOfBand></bandID>
<bandID number="2"><wavelengthCenterOfBand>428.8</wavelengthCenterOfBand><FWHMOfBand>6.8</FWHMOfBand><GainOfBand>5e-06</GainOfBand><OffsetOfBand>0.04</OffsetOfBand></bandID>
</bandCharacterisation><backgroundValue>0</backgroundValue></specific></level_X>"#;

    #[test]
    fn the_band_characterisation_is_read_by_number() {
        let m = parse_metadata(Path::new("m.xml"), XML).unwrap();
        assert_eq!((m.level, m.background, m.bands.len()), (Level::L1B, Some(0.0), 2));
        assert_eq!(m.bands[0], Band { centre: 423.03, fwhm: 6.93, gain: 5.16e-06, offset: 0.0459 });
        // mW·m⁻²·sr⁻¹·nm⁻¹ = 10⁻³ W·m⁻²·sr⁻¹·nm⁻¹.
        assert_eq!(values(Level::L1C).1, 1e-3);
    }

    #[test]
    fn bad_metadata_names_the_element() {
        let err = |xml: &str| parse_metadata(Path::new("m.xml"), xml).unwrap_err().to_string();
        assert_eq!(
            err(&XML.replace("5e-06", "NaN")),
            "m.xml: element `bandID number=\"2\"/GainOfBand`: `NaN` is not a finite number"
        );
        assert_eq!(
            err(&XML.replace("<FWHMOfBand>6.8</FWHMOfBand>", "")),
            "m.xml: element `bandID number=\"2\"/FWHMOfBand` is missing"
        );
        assert!(err(&XML[..XML.len() - 30]).contains("truncated"));
        assert!(err(&XML.replace("L1B", "L3")).contains("is not L1B, L1C or L2A"));
        assert_eq!(
            err(&XML.replace("number=\"2\"", "number=\"3\"")),
            "m.xml: element `bandID number=\"2\"` is missing"
        );
    }
}

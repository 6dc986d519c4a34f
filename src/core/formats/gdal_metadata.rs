//! GDAL's metadata in a TIFF: the XML of tag 42112 (`GDAL_METADATA`), a flat list
//! `<GDALMetadata><Item name="…" sample="N" role="…" domain="…">value</Item>…` (GDAL's GTiff
//! driver, `frmts/gtiff`: `sample` counts bands from 0, items without it are the dataset's), and
//! the no-data value of tag 42113 (`GDAL_NODATA`, ASCII).
//!
//! Read from it, per band: the wavelength and FWHM, from the `IMAGERY` domain's
//! `CENTRAL_WAVELENGTH_UM` and `FWHM_UM` (in µm; the band-level "IMAGERY domain" of GDAL's Raster
//! Data Model, GDAL ≥ 3.10), else from the `wavelength`, `fwhm` and `wavelength_units` items GDAL's ENVI driver gives each band
//! (a dataset-level `wavelength_units` stands in for a band's own); and the `scale` and `offset`
//! roles (GDAL's data model: value = raw × scale + offset).

use thiserror::Error;

use super::envi::units::WavelengthUnit;
use super::xml_leaves::{leaves, Leaf, XmlError};
use crate::core::readable::Readable;

/// TIFF tag 42112, GDAL's metadata XML.
pub const GDAL_METADATA_TAG: u16 = 42112;
/// TIFF tag 42113, GDAL's no-data value as text.
pub const GDAL_NODATA_TAG: u16 = 42113;
/// The root element of the metadata XML.
const ROOT: &str = "GDALMetadata";

/// Why GDAL's metadata was refused; the reader adds the file and the tag.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GdalMetadataError {
    /// Not well-formed XML.
    #[error(transparent)]
    Xml(#[from] XmlError),
    /// Another root element.
    #[error("the root element is <{0}>, not <GDALMetadata>")]
    NotGdalMetadata(String),
    /// A `sample` attribute that is not a band index.
    #[error("item `{item}`: sample `{sample}` is not a band index")]
    NotASample { item: String, sample: String },
    /// A `sample` beyond the TIFF's bands.
    #[error("item `{item}` is for sample {sample}, but the TIFF has {bands} bands (samples 0–{})", .bands.saturating_sub(1))]
    SampleBeyond { item: String, sample: usize, bands: usize },
    /// An item that is not a finite number.
    #[error("item `{item}` of sample {sample}: `{text}` is not a finite number")]
    NotANumber { item: String, sample: usize, text: String },
    /// Some bands give the item and others do not.
    #[error("item `{item}` is given for {given} of the TIFF's {bands} bands (not for sample {missing})")]
    Partial { item: String, given: usize, bands: usize, missing: usize },
    /// A `wavelength_units` word that is not a length.
    #[error(
        "item `wavelength_units` of sample {sample}: `{text}` is not a wavelength unit (nanometers, micrometers, …)"
    )]
    UnknownUnits { sample: usize, text: String },
    /// Band `wavelength` items without `wavelength_units`.
    #[error("item `wavelength` of sample {0} has no `wavelength_units` (of the band or the dataset)")]
    NoUnits(usize),
    /// A `GDAL_NODATA` text that is not a number.
    #[error("{0}")]
    NotNoData(String),
    /// A band width of 0 or less, or a scale of 0.
    #[error("item `{item}` of sample {sample}: {} is not positive", Readable(*.value))]
    NotPositive { item: String, sample: usize, value: f64 },
}

/// One `<Item>`.
#[derive(Debug, Clone, PartialEq)]
struct Item {
    name: String,
    sample: Option<usize>,
    role: Option<String>,
    domain: Option<String>,
    value: String,
}

/// Where the band centres came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WavelengthSource {
    /// `CENTRAL_WAVELENGTH_UM` (and `FWHM_UM`) of the `IMAGERY` domain.
    Imagery,
    /// The bands' `wavelength` (and `fwhm`) items with `wavelength_units`.
    BandItems,
}

/// The bands' centres (and widths) as the metadata gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct BandSpectra {
    /// One centre per band, in `unit`.
    pub centres: Vec<f64>,
    /// One width per band, in `unit`, if every band gives one.
    pub fwhm: Option<Vec<f64>>,
    /// Their unit.
    pub unit: WavelengthUnit,
    /// Which items gave them.
    pub source: WavelengthSource,
}

impl BandSpectra {
    /// Where they came from, for `info`.
    pub fn describe(&self) -> String {
        let widths = if self.fwhm.is_some() { " and widths" } else { "" };
        match self.source {
            WavelengthSource::Imagery => format!(
                "GDAL_METADATA, IMAGERY domain: CENTRAL_WAVELENGTH_UM{} (µm)",
                if self.fwhm.is_some() { ", FWHM_UM" } else { "" }
            ),
            WavelengthSource::BandItems => {
                format!("GDAL_METADATA: each band's `wavelength`{widths} in {}", self.unit.name())
            }
        }
    }
}

/// GDAL's metadata of a TIFF.
#[derive(Debug, Clone, PartialEq)]
pub struct GdalMetadata {
    items: Vec<Item>,
}

impl GdalMetadata {
    /// Parses the tag's XML.
    pub fn parse(xml: &str) -> Result<Self, GdalMetadataError> {
        let (root, leaves) = leaves(xml)?;
        if root != ROOT {
            return Err(GdalMetadataError::NotGdalMetadata(root));
        }
        let items = leaves.iter().filter(|l| l.is_at(&[ROOT, "Item"])).map(item).collect::<Result<_, _>>()?;
        Ok(Self { items })
    }

    /// Whether it gives band wavelengths or scale factors: then the TIFF's values are GDAL's
    /// (raw × scale + offset), not image samples scaled to 0…1.
    pub fn describes_bands(&self) -> bool {
        self.items.iter().any(|i| {
            ["CENTRAL_WAVELENGTH_UM", "wavelength"].iter().any(|n| i.name.eq_ignore_ascii_case(n))
                || matches!(i.role.as_deref(), Some("scale" | "offset"))
        })
    }

    /// Refuses an item for a sample beyond the TIFF's `bands`.
    fn check_samples(&self, bands: usize) -> Result<(), GdalMetadataError> {
        match self.items.iter().find(|i| i.sample.is_some_and(|s| s >= bands)) {
            Some(i) => {
                Err(GdalMetadataError::SampleBeyond { item: i.name.clone(), sample: i.sample.unwrap_or(0), bands })
            }
            None => Ok(()),
        }
    }

    /// The centres and widths of a TIFF's `bands` bands, if the metadata gives any.
    pub fn spectra(&self, bands: usize) -> Result<Option<BandSpectra>, GdalMetadataError> {
        self.check_samples(bands)?;
        if let Some(centres) = self.per_band("CENTRAL_WAVELENGTH_UM", Some("IMAGERY"), bands)? {
            let fwhm = self.per_band("FWHM_UM", Some("IMAGERY"), bands)?;
            let unit = WavelengthUnit::parse("um").expect("`um` is one of WavelengthUnit's words");
            return self.checked(BandSpectra { centres, fwhm, unit, source: WavelengthSource::Imagery }).map(Some);
        }
        let Some(centres) = self.per_band("wavelength", None, bands)? else { return Ok(None) };
        let fwhm = self.per_band("fwhm", None, bands)?;
        let mut unit = None;
        for sample in 0..bands {
            let text =
                self.text("wavelength_units", Some(sample), None).or_else(|| self.text("wavelength_units", None, None));
            let text = text.ok_or(GdalMetadataError::NoUnits(sample))?;
            let parsed = WavelengthUnit::parse(text)
                .map_err(|_| GdalMetadataError::UnknownUnits { sample, text: text.to_string() })?;
            if unit.is_some_and(|u| u != parsed) {
                return Err(GdalMetadataError::UnknownUnits { sample, text: format!("{text} (another band's unit)") });
            }
            unit = Some(parsed);
        }
        let unit = unit.ok_or(GdalMetadataError::NoUnits(0))?;
        self.checked(BandSpectra { centres, fwhm, unit, source: WavelengthSource::BandItems }).map(Some)
    }

    /// Each of `bands` bands' (scale, offset) from the `scale` and `offset` roles (1 and 0 where
    /// absent), or `None` when no band gives either.
    pub fn scaling(&self, bands: usize) -> Result<Option<Vec<(f64, f64)>>, GdalMetadataError> {
        self.check_samples(bands)?;
        let role = |role: &str, sample: usize, default: f64| -> Result<f64, GdalMetadataError> {
            let found = self.items.iter().find(|i| i.sample == Some(sample) && i.role.as_deref() == Some(role));
            found.map_or(Ok(default), |i| number(&i.name, sample, &i.value))
        };
        if !self.items.iter().any(|i| matches!(i.role.as_deref(), Some("scale" | "offset"))) {
            return Ok(None);
        }
        let pairs = (0..bands).map(|s| Ok((role("scale", s, 1.0)?, role("offset", s, 0.0)?)));
        let pairs: Vec<(f64, f64)> = pairs.collect::<Result<_, GdalMetadataError>>()?;
        if let Some((sample, &(value, _))) = pairs.iter().enumerate().find(|(_, (s, _))| *s == 0.0) {
            return Err(GdalMetadataError::NotPositive { item: "SCALE".to_string(), sample, value });
        }
        Ok(Some(pairs))
    }

    /// The item `name` of each of `bands` bands as numbers; `None` when no band has it, an error
    /// when some lack it.
    fn per_band(&self, name: &str, domain: Option<&str>, bands: usize) -> Result<Option<Vec<f64>>, GdalMetadataError> {
        let texts: Vec<Option<&str>> = (0..bands).map(|s| self.text(name, Some(s), domain)).collect();
        let given = texts.iter().filter(|t| t.is_some()).count();
        match texts.iter().position(Option::is_none) {
            _ if given == 0 => Ok(None),
            Some(missing) => Err(GdalMetadataError::Partial { item: name.to_string(), given, bands, missing }),
            None => texts
                .iter()
                .enumerate()
                .map(|(s, t)| number(name, s, t.unwrap_or_default()))
                .collect::<Result<_, _>>()
                .map(Some),
        }
    }

    /// The value of the item `name` (any case) of `sample` in `domain` (none: the default domain).
    fn text(&self, name: &str, sample: Option<usize>, domain: Option<&str>) -> Option<&str> {
        let found = self.items.iter().find(|i| {
            i.name.eq_ignore_ascii_case(name)
                && i.sample == sample
                && i.domain.as_deref().filter(|d| !d.is_empty()) == domain
        });
        found.map(|i| i.value.as_str())
    }

    /// Widths must be positive.
    fn checked(&self, spectra: BandSpectra) -> Result<BandSpectra, GdalMetadataError> {
        let item = match spectra.source {
            WavelengthSource::Imagery => "FWHM_UM",
            WavelengthSource::BandItems => "fwhm",
        };
        if let Some((sample, &value)) = spectra.fwhm.iter().flatten().enumerate().find(|(_, w)| **w <= 0.0) {
            return Err(GdalMetadataError::NotPositive { item: item.to_string(), sample, value });
        }
        Ok(spectra)
    }
}

fn item(leaf: &Leaf) -> Result<Item, GdalMetadataError> {
    let element = leaf.element();
    let name = element.attribute("name").unwrap_or_default().to_string();
    let sample = match element.attribute("sample") {
        None => None,
        Some(text) => Some(
            text.trim()
                .parse::<usize>()
                .map_err(|_| GdalMetadataError::NotASample { item: name.clone(), sample: text.to_string() })?,
        ),
    };
    let (role, domain) =
        (element.attribute("role").map(str::to_string), element.attribute("domain").map(str::to_string));
    Ok(Item { name, sample, role, domain, value: leaf.text.clone() })
}

fn number(item: &str, sample: usize, text: &str) -> Result<f64, GdalMetadataError> {
    let not = || GdalMetadataError::NotANumber { item: item.to_string(), sample, text: text.to_string() };
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(not)
}

/// The no-data value of a `GDAL_NODATA` tag's text (`-9999`, `nan`), or why not.
///
/// ```
/// use spectone::core::formats::gdal_metadata::nodata;
/// assert_eq!(nodata("-9999\0"), Ok(-9999.0));
/// assert!(nodata("nan").unwrap().is_nan());
/// assert!(nodata("none").is_err());
/// ```
pub fn nodata(text: &str) -> Result<f64, GdalMetadataError> {
    let trimmed = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
    trimmed.parse::<f64>().map_err(|_| GdalMetadataError::NotNoData(format!("`{trimmed}` is not a number")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// As GDAL 3.10's GTiff driver writes a 3-band float file converted from ENVI.
    const ENVI_LIKE: &str = r#"<GDALMetadata>
  <Item name="wavelength_units">Micrometers</Item>
  <Item name="OFFSET" sample="0" role="offset">0</Item>
  <Item name="SCALE" sample="0" role="scale">0.0001</Item>
  <Item name="wavelength" sample="0">0.45</Item>
  <Item name="fwhm" sample="0">0.01</Item>
  <Item name="wavelength" sample="1">0.55</Item>
  <Item name="fwhm" sample="1">0.01</Item>
  <Item name="wavelength" sample="2">0.65</Item>
  <Item name="fwhm" sample="2">0.01</Item>
</GDALMetadata>"#;

    #[test]
    fn band_items_with_the_datasets_units() {
        let m = GdalMetadata::parse(ENVI_LIKE).unwrap();
        assert!(m.describes_bands());
        let s = m.spectra(3).unwrap().unwrap();
        assert_eq!(
            (s.centres, s.fwhm, s.source),
            (vec![0.45, 0.55, 0.65], Some(vec![0.01; 3]), WavelengthSource::BandItems)
        );
        assert_eq!(s.unit.to_nm(0.55), 550.0);
        assert_eq!(m.scaling(3).unwrap(), Some(vec![(0.0001, 0.0), (1.0, 0.0), (1.0, 0.0)]));
    }

    #[test]
    fn the_imagery_domain_wins() {
        let xml = r#"<GDALMetadata><Item name="CENTRAL_WAVELENGTH_UM" sample="0" domain="IMAGERY">0.5</Item>
            <Item name="wavelength" sample="0">480</Item><Item name="wavelength_units">nm</Item></GDALMetadata>"#;
        let s = GdalMetadata::parse(xml).unwrap().spectra(1).unwrap().unwrap();
        assert_eq!((s.centres, s.fwhm, s.source), (vec![0.5], None, WavelengthSource::Imagery));
    }

    #[test]
    fn bad_metadata_names_the_item() {
        let err = |xml: &str, bands| GdalMetadata::parse(xml).and_then(|m| m.spectra(bands)).unwrap_err().to_string();
        assert_eq!(err(ENVI_LIKE, 4), "item `wavelength` is given for 3 of the TIFF's 4 bands (not for sample 3)");
        assert_eq!(err(ENVI_LIKE, 2), "item `wavelength` is for sample 2, but the TIFF has 2 bands (samples 0–1)");
        assert!(err(&ENVI_LIKE.replace("Micrometers", "Index"), 3).contains("`Index` is not a wavelength unit"));
        assert!(err(&ENVI_LIKE.replace("0.55", "abc"), 3).contains("`abc` is not a finite number"));
        assert!(err(&ENVI_LIKE[..ENVI_LIKE.len() - 20], 3).contains("truncated"));
        assert!(err("<Other/>", 3).contains("not <GDALMetadata>"));
    }
}

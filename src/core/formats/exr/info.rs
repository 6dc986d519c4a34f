//! What a read OpenEXR file declares: its layout, windows, channels and header attributes, as
//! `spectone info` shows them.

use std::path::{Path, PathBuf};

use exr::meta::attribute::{AttributeValue, Text};
use exr::meta::header::Header;

use super::bins_attribute::{bins_summary, BINS_ATTRIBUTE};
use super::error::{AttributeProblem, ExrError};

/// What kind of content the chosen layer has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayoutKind {
    /// `S0` (and optionally `S1`–`S3`).
    Emissive { polarised: bool },
    /// `T.<λ>`.
    Reflective,
    /// `T.<λi>.<λo>` with off-diagonal terms.
    Bispectral,
    /// `R,G,B` channels.
    Rgb,
    /// `X,Y,Z` channels.
    Xyz,
}

impl std::fmt::Display for LayoutKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LayoutKind::Emissive { polarised: false } => "emissive (S0)",
            LayoutKind::Emissive { polarised: true } => "emissive, polarised (S0–S3)",
            LayoutKind::Reflective => "reflective (T)",
            LayoutKind::Bispectral => "bispectral (T.λi.λo, with fluorescence)",
            LayoutKind::Rgb => "RGB colour",
            LayoutKind::Xyz => "XYZ colour",
        })
    }
}

/// An integer pixel rectangle, inclusive corners as OpenEXR prints them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Top-left pixel.
    pub min: (i32, i32),
    /// Width and height.
    pub size: (usize, usize),
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let max = |m: i32, s: usize| i64::from(m) + s as i64 - 1;
        write!(
            f,
            "({}, {})–({}, {}), {}×{}",
            self.min.0,
            self.min.1,
            max(self.min.0, self.size.0),
            max(self.min.1, self.size.1),
            self.size.0,
            self.size.1
        )
    }
}

/// A channel as the file declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// Full name, prefix included.
    pub name: String,
    /// `HALF`, `FLOAT` or `UINT`.
    pub pixel_type: &'static str,
    /// Index of the part it belongs to.
    pub part: usize,
}

/// Everything `spectone info` shows besides pixel statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct ExrInfo {
    /// The file.
    pub path: PathBuf,
    /// Number of parts.
    pub parts: usize,
    /// The display window (the image's extent).
    pub display_window: Window,
    /// The data window of the chosen part.
    pub data_window: Window,
    /// Tiled (true) or scanline.
    pub tiled: bool,
    /// Compression of the chosen part.
    pub compression: String,
    /// Every channel of every part.
    pub channels: Vec<ChannelInfo>,
    /// Spectral layers found (`""` is the unprefixed one).
    pub layers: Vec<String>,
    /// The layer read.
    pub layer: String,
    /// What the layer holds.
    pub kind: LayoutKind,
    /// Units of the band names as written (`nm`, `THz`, …).
    pub units: Vec<String>,
    /// Pixel types of the channels read.
    pub pixel_types: Vec<&'static str>,
    /// Header attributes, name and value as text (long values shortened), sorted by name.
    pub attributes: Vec<(String, String)>,
    /// `EV` attribute (exposure compensation in stops; the data stay absolute), if present.
    pub ev: Option<f64>,
    /// `emissiveUnits`, or the layout's default W·m⁻²·sr⁻¹·nm⁻¹ for emissive files.
    pub emissive_units: Option<String>,
}

/// What the plan chose to read.
pub(super) struct ChosenLayer {
    pub(super) kind: LayoutKind,
    pub(super) part: usize,
    pub(super) units: Vec<String>,
    pub(super) layer: String,
}

impl ExrInfo {
    /// The header facts of the chosen part. The attributes the reader interprets must have a
    /// usable type: `EV` a number (float, integer, or text such as afichet/spectral-exr writes),
    /// `emissiveUnits` and `spectralLayoutVersion` text.
    pub(super) fn gather(
        path: &Path,
        headers: &[Header],
        display_window: Window,
        channels: Vec<ChannelInfo>,
        layers: Vec<String>,
        chosen: ChosenLayer,
    ) -> Result<ExrInfo, ExrError> {
        let header = &headers[chosen.part];
        let dw = header.data_window();
        let mut attributes = collect_attributes(header);
        attributes.sort();
        let ev = header_attribute(header, "EV").map(|v| ev_stops(path, v)).transpose()?;
        let units = text_attribute(path, header, "emissiveUnits")?;
        text_attribute(path, header, "spectralLayoutVersion")?;
        let emissive_units = match chosen.kind {
            LayoutKind::Emissive { .. } => Some(units.unwrap_or_else(|| "W.m^-2.sr^-1 (default)".into())),
            _ => units,
        };
        let mut pixel_types: Vec<&'static str> = Vec::new();
        for c in channels.iter().filter(|c| c.part == chosen.part) {
            if !pixel_types.contains(&c.pixel_type) {
                pixel_types.push(c.pixel_type);
            }
        }
        Ok(ExrInfo {
            path: path.to_path_buf(),
            parts: headers.len(),
            display_window,
            data_window: Window { min: (dw.position.x(), dw.position.y()), size: (dw.size.x(), dw.size.y()) },
            tiled: matches!(header.blocks, exr::meta::BlockDescription::Tiles(_)),
            compression: format!("{:?}", header.compression),
            channels,
            layers,
            layer: chosen.layer,
            kind: chosen.kind,
            units: chosen.units,
            pixel_types,
            attributes,
            ev,
            emissive_units,
        })
    }
}

/// The stops of an `EV` attribute; its range is checked where it becomes an exposure.
fn ev_stops(path: &Path, value: &AttributeValue) -> Result<f64, ExrError> {
    let bad = |problem| ExrError::Attribute { path: path.to_path_buf(), name: "EV", problem };
    match value {
        AttributeValue::F32(f) => Ok(f64::from(*f)),
        AttributeValue::F64(f) => Ok(*f),
        AttributeValue::I32(i) => Ok(f64::from(*i)),
        AttributeValue::Text(t) => {
            let text = t.to_string();
            text.trim().parse().map_err(|_| bad(AttributeProblem::NotStops(text)))
        }
        other => Err(bad(AttributeProblem::NotANumber(attribute_type(other)))),
    }
}

/// A text attribute, or `None` when absent; another type is refused.
fn text_attribute(path: &Path, header: &Header, name: &'static str) -> Result<Option<String>, ExrError> {
    match header_attribute(header, name) {
        None => Ok(None),
        Some(AttributeValue::Text(t)) => Ok(Some(t.to_string())),
        Some(other) => Err(ExrError::Attribute {
            path: path.to_path_buf(),
            name,
            problem: AttributeProblem::NotText(attribute_type(other)),
        }),
    }
}

/// The OpenEXR type name of an attribute value, for messages.
fn attribute_type(value: &AttributeValue) -> String {
    let debug = format!("{value:?}");
    debug.split(['(', ' ', '{']).next().unwrap_or("another type").to_string()
}

/// The attribute `name` of a part: its own, else the one all parts share.
pub(super) fn header_attribute<'h>(header: &'h Header, name: &str) -> Option<&'h AttributeValue> {
    let key = Text::from(name);
    header.own_attributes.other.get(&key).or_else(|| header.shared_attributes.other.get(&key))
}

/// Header attributes as (name, text), long values shortened to 120 characters; `spectoneBins`
/// is summarised (bin count, first and last bins) rather than cut mid-number.
pub(super) fn collect_attributes(header: &Header) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let shared = &header.shared_attributes;
    if let Some(c) = shared.chromaticities {
        out.push((
            "chromaticities".into(),
            format!(
                "red ({}, {}), green ({}, {}), blue ({}, {}), white ({}, {})",
                c.red.x(),
                c.red.y(),
                c.green.x(),
                c.green.y(),
                c.blue.x(),
                c.blue.y(),
                c.white.x(),
                c.white.y()
            ),
        ));
    }
    for (name, value) in shared.other.iter().chain(header.own_attributes.other.iter()) {
        let text = match value {
            AttributeValue::Text(t) if *name == *BINS_ATTRIBUTE => {
                bins_summary(&t.to_string()).unwrap_or_else(|| t.to_string())
            }
            AttributeValue::Text(t) => t.to_string(),
            AttributeValue::F32(v) => v.to_string(),
            AttributeValue::F64(v) => v.to_string(),
            AttributeValue::I32(v) => v.to_string(),
            other => format!("{other:?}"),
        };
        let short = if text.chars().count() > 120 {
            format!("{}… ({} characters)", text.chars().take(120).collect::<String>(), text.chars().count())
        } else {
            text
        };
        out.push((name.to_string(), short));
    }
    out
}

//! The ENVI header (`.hdr`): a text file that starts with `ENVI`, then `key = value` lines.
//! A value in braces `{…}` is a list and may span lines; a line starting with `;` is a comment.
//! Keys are case-insensitive.
//!
//! Source: "ENVI Header Files", ENVI documentation (L3Harris Geospatial / NV5), which defines
//! every field read here and the data type codes.

use std::path::Path;

use super::units::{RadianceUnits, WavelengthUnit};
use super::{EnviError, SyntaxError, ValueError};

/// How the samples of one pixel and one band are laid out in the data file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interleave {
    /// Band sequential: all of band 0, then all of band 1, …
    Bsq,
    /// Band interleaved by line: line 0 of every band, then line 1 …
    Bil,
    /// Band interleaved by pixel: every band of pixel 0, then pixel 1 …
    Bip,
}

impl Interleave {
    /// The header word (`bsq`, `bil`, `bip`).
    pub fn word(self) -> &'static str {
        match self {
            Interleave::Bsq => "bsq",
            Interleave::Bil => "bil",
            Interleave::Bip => "bip",
        }
    }

    /// Index (in samples, not bytes) of (`row`, `col`, `band`) in a `lines`×`samples`×`bands` file.
    pub fn index(self, (row, col, band): (usize, usize, usize), samples: usize, lines: usize, bands: usize) -> usize {
        match self {
            Interleave::Bsq => (band * lines + row) * samples + col,
            Interleave::Bil => (row * bands + band) * samples + col,
            Interleave::Bip => (row * samples + col) * bands + band,
        }
    }
}

/// The `data type` codes ENVI defines that hold real numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// 1: 8-bit unsigned.
    U8,
    /// 2: 16-bit signed.
    I16,
    /// 3: 32-bit signed.
    I32,
    /// 4: 32-bit float.
    F32,
    /// 5: 64-bit float.
    F64,
    /// 12: 16-bit unsigned.
    U16,
    /// 13: 32-bit unsigned.
    U32,
    /// 14: 64-bit signed.
    I64,
    /// 15: 64-bit unsigned.
    U64,
}

impl DataType {
    /// The type of code `code`; complex (6, 9) and unknown codes are refused.
    fn from_code(code: &str) -> Result<Self, ValueError> {
        Ok(match code {
            "1" => DataType::U8,
            "2" => DataType::I16,
            "3" => DataType::I32,
            "4" => DataType::F32,
            "5" => DataType::F64,
            "12" => DataType::U16,
            "13" => DataType::U32,
            "14" => DataType::I64,
            "15" => DataType::U64,
            "6" | "9" => return Err(ValueError::ComplexType(code.to_string())),
            _ => return Err(ValueError::UnknownDataType(code.to_string())),
        })
    }

    /// The ENVI code.
    pub fn code(self) -> u8 {
        match self {
            DataType::U8 => 1,
            DataType::I16 => 2,
            DataType::I32 => 3,
            DataType::F32 => 4,
            DataType::F64 => 5,
            DataType::U16 => 12,
            DataType::U32 => 13,
            DataType::I64 => 14,
            DataType::U64 => 15,
        }
    }

    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            DataType::U8 => 1,
            DataType::I16 | DataType::U16 => 2,
            DataType::I32 | DataType::U32 | DataType::F32 => 4,
            DataType::F64 | DataType::I64 | DataType::U64 => 8,
        }
    }

    /// A name for `info`, e.g. `4 (32-bit float)`.
    pub fn describe(self) -> String {
        let name = match self {
            DataType::U8 => "8-bit unsigned",
            DataType::I16 => "16-bit signed",
            DataType::I32 => "32-bit signed",
            DataType::F32 => "32-bit float",
            DataType::F64 => "64-bit float",
            DataType::U16 => "16-bit unsigned",
            DataType::U32 => "32-bit unsigned",
            DataType::I64 => "64-bit signed",
            DataType::U64 => "64-bit unsigned",
        };
        format!("{} ({name})", self.code())
    }
}

/// `byte order`: 0 is little-endian (least significant byte first), 1 big-endian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// 0.
    Little,
    /// 1.
    Big,
}

/// A header's fields, each checked: sizes positive, every per-band list `bands` long,
/// wavelengths and band widths finite, scale factors finite and non-zero.
#[derive(Debug, Clone, PartialEq)]
pub struct EnviHeader {
    samples: usize,
    lines: usize,
    bands: usize,
    header_offset: u64,
    data_type: DataType,
    interleave: Interleave,
    byte_order: ByteOrder,
    wavelengths: Option<(Vec<f64>, WavelengthUnit)>,
    fwhm: Option<Vec<f64>>,
    data_ignore_value: Option<f64>,
    reflectance_scale_factor: Option<f64>,
    data_units: Option<String>,
    gains: Option<Vec<f64>>,
    offsets: Option<Vec<f64>>,
    band_names: Option<Vec<String>>,
    default_bands: Option<Vec<usize>>,
    description: Option<String>,
    file_type: Option<String>,
}

/// The `key = value` pairs of a header, keys lower-cased with single spaces, values without
/// their braces.
struct Fields<'a> {
    path: &'a Path,
    pairs: Vec<(String, String)>,
}

impl EnviHeader {
    /// Parses and checks the header text read from `path` (named in every error).
    pub fn parse(path: &Path, text: &str) -> Result<Self, EnviError> {
        let f = Fields::parse(path, text)?;
        let samples = f.positive("samples")?;
        let lines = f.positive("lines")?;
        let bands = f.positive("bands")?;
        let data_type = DataType::from_code(f.required("data type")?).map_err(|e| f.error("data type", e))?;
        let interleave = match f.required("interleave")?.to_ascii_lowercase().as_str() {
            "bsq" => Interleave::Bsq,
            "bil" => Interleave::Bil,
            "bip" => Interleave::Bip,
            other => return Err(f.error("interleave", ValueError::UnknownInterleave(other.to_string()))),
        };
        let byte_order = match f.get("byte order") {
            Some("0") => ByteOrder::Little,
            Some("1") => ByteOrder::Big,
            None if data_type.size() == 1 => ByteOrder::Little,
            None => return Err(f.missing("byte order")),
            Some(other) => return Err(f.error("byte order", ValueError::UnknownByteOrder(other.to_string()))),
        };
        let header_offset = match f.get("header offset") {
            None => 0,
            Some(v) => {
                v.parse::<u64>().map_err(|_| f.error("header offset", ValueError::NotByteCount(v.to_string())))?
            }
        };
        let wavelengths = match f.numbers("wavelength", bands)? {
            None => None,
            Some(values) => {
                let unit = f.get("wavelength units").ok_or_else(|| f.missing("wavelength units"))?;
                let unit = WavelengthUnit::parse(unit).map_err(|e| f.error("wavelength units", e))?;
                Some((values, unit))
            }
        };
        if let Some((values, _)) = &wavelengths {
            if let Some(i) = (1..values.len()).find(|&i| values[i] <= values[i - 1]) {
                let reason = ValueError::NotIncreasing { band: i + 1, value: values[i], previous: values[i - 1] };
                return Err(f.error("wavelength", reason));
            }
        }
        let fwhm = f.numbers("fwhm", bands)?;
        if let Some((i, &width)) = fwhm.iter().flatten().enumerate().find(|(_, &v)| v <= 0.0) {
            return Err(f.error("fwhm", ValueError::NotPositiveWidth { band: i + 1, width }));
        }
        let header = Self {
            samples,
            lines,
            bands,
            header_offset,
            data_type,
            interleave,
            byte_order,
            wavelengths,
            fwhm,
            data_ignore_value: f.number("data ignore value")?,
            reflectance_scale_factor: f.scale("reflectance scale factor")?,
            data_units: f.get("data units").map(str::to_string),
            gains: f.numbers("data gain values", bands)?,
            offsets: f.numbers("data offset values", bands)?,
            band_names: f.strings("band names", bands)?,
            default_bands: f.default_bands(bands)?,
            description: f.get("description").map(|d| d.split_whitespace().collect::<Vec<_>>().join(" ")),
            file_type: f.get("file type").map(str::to_string),
        };
        Ok(header)
    }

    /// Pixels per line (width).
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Lines (height).
    pub fn lines(&self) -> usize {
        self.lines
    }
    /// Bands.
    pub fn bands(&self) -> usize {
        self.bands
    }
    /// Bytes before the first sample in the data file.
    pub fn header_offset(&self) -> u64 {
        self.header_offset
    }
    /// Sample type.
    pub fn data_type(&self) -> DataType {
        self.data_type
    }
    /// Sample layout.
    pub fn interleave(&self) -> Interleave {
        self.interleave
    }
    /// Byte order of multi-byte samples.
    pub fn byte_order(&self) -> ByteOrder {
        self.byte_order
    }
    /// Band centres with their unit, in file order (increasing).
    pub fn wavelengths(&self) -> Option<(&[f64], WavelengthUnit)> {
        self.wavelengths.as_ref().map(|(v, u)| (v.as_slice(), *u))
    }
    /// Band widths (full width at half maximum), in the wavelength unit.
    pub fn fwhm(&self) -> Option<&[f64]> {
        self.fwhm.as_deref()
    }
    /// The value that marks a pixel as having no data.
    pub fn data_ignore_value(&self) -> Option<f64> {
        self.data_ignore_value
    }
    /// The value that stands for reflectance 1.
    pub fn reflectance_scale_factor(&self) -> Option<f64> {
        self.reflectance_scale_factor
    }
    /// The `data units` text.
    pub fn data_units(&self) -> Option<&str> {
        self.data_units.as_deref()
    }
    /// Per-band gain (value = gain·DN + offset).
    pub fn gains(&self) -> Option<&[f64]> {
        self.gains.as_deref()
    }
    /// Per-band offset.
    pub fn offsets(&self) -> Option<&[f64]> {
        self.offsets.as_deref()
    }
    /// The byte length the header describes: offset + samples·lines·bands·size, or `None` past
    /// 2⁶⁴.
    pub fn data_bytes(&self) -> Option<u64> {
        [self.lines, self.bands, self.data_type.size()]
            .iter()
            .try_fold(self.samples as u64, |n, &m| n.checked_mul(m as u64))?
            .checked_add(self.header_offset)
    }

    /// The fields as (name, value) lines for `spectone info`, in header order of importance.
    pub fn summary(&self) -> Vec<(&'static str, String)> {
        let mut out = vec![
            ("samples × lines × bands", format!("{} × {} × {}", self.samples, self.lines, self.bands)),
            ("data type", self.data_type.describe()),
            ("interleave", self.interleave.word().to_string()),
            ("byte order", format!("{:?}-endian", self.byte_order).to_lowercase()),
            ("header offset", format!("{} bytes", self.header_offset)),
        ];
        let range = |v: &[f64]| match v {
            [a] => format!("{a}"),
            _ => format!("{} … {} ({} values)", v[0], v[v.len() - 1], v.len()),
        };
        if let Some((values, unit)) = &self.wavelengths {
            out.push(("wavelength", format!("{} {}", range(values), unit.name())));
        }
        if let Some(w) = &self.fwhm {
            let (lo, hi) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            out.push(("fwhm", if lo == hi { format!("{lo}") } else { format!("{lo} … {hi}") }));
        }
        let optional = [
            ("data ignore value", self.data_ignore_value.map(|v| v.to_string())),
            ("reflectance scale factor", self.reflectance_scale_factor.map(|v| v.to_string())),
            ("data units", self.data_units.as_ref().map(|u| units_line(u))),
            ("data gain values", self.gains.as_deref().map(range)),
            ("data offset values", self.offsets.as_deref().map(range)),
            ("band names", self.band_names.as_ref().map(|n| names_line(n))),
            ("default bands", self.default_bands.as_ref().map(|b| format!("{b:?}"))),
            ("description", self.description.clone()),
            ("file type", self.file_type.clone()),
        ];
        out.extend(optional.into_iter().filter_map(|(k, v)| Some((k, v?))));
        out
    }
}

fn units_line(units: &str) -> String {
    match RadianceUnits::parse(units) {
        Some(u) => format!("{units} (× {} to W·m⁻²·sr⁻¹·nm⁻¹)", u.to_si_nm()),
        None => format!("{units} (not a radiance unit spectone knows)"),
    }
}

fn names_line(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(4).map(String::as_str).collect();
    let more = if names.len() > 4 { format!(", … ({} names)", names.len()) } else { String::new() };
    format!("{}{more}", shown.join(", "))
}

impl<'a> Fields<'a> {
    /// Splits the text into fields; a brace list runs until its closing brace.
    fn parse(path: &'a Path, text: &str) -> Result<Self, EnviError> {
        let mut lines = text.lines().enumerate();
        let first = lines.next().map_or("", |(_, l)| l.trim());
        if first != "ENVI" {
            let found: String = first.chars().take(40).collect();
            return Err(EnviError::NotEnvi { path: path.to_path_buf(), found });
        }
        let mut pairs = Vec::new();
        while let Some((number, line)) = lines.next() {
            let line = line.trim();
            if line.is_empty() || line.starts_with(';') {
                continue;
            }
            let syntax = |reason: SyntaxError| EnviError::Syntax { path: path.to_path_buf(), line: number + 1, reason };
            let (key, value) = line
                .split_once('=')
                .ok_or_else(|| syntax(SyntaxError::NotKeyValue(line.chars().take(40).collect())))?;
            let key = key.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
            let mut value = value.trim().to_string();
            if let Some(open) = value.strip_prefix('{') {
                let mut list = open.to_string();
                while !list.contains('}') {
                    let (_, more) = lines.next().ok_or_else(|| syntax(SyntaxError::Unclosed(key.clone())))?;
                    list.push('\n');
                    list.push_str(more);
                }
                let (inside, after) = list.split_once('}').unwrap_or((&list, ""));
                if !after.trim().is_empty() {
                    return Err(syntax(SyntaxError::AfterBrace(key)));
                }
                value = inside.trim().to_string();
            }
            pairs.push((key, value));
        }
        Ok(Self { path, pairs })
    }

    /// The last value given for `key`.
    fn get(&self, key: &str) -> Option<&str> {
        self.pairs.iter().rev().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn error(&self, field: &str, reason: ValueError) -> EnviError {
        EnviError::Field { path: self.path.to_path_buf(), field: field.to_string(), reason }
    }

    fn missing(&self, field: &str) -> EnviError {
        EnviError::Missing { path: self.path.to_path_buf(), field: field.to_string() }
    }

    fn required(&self, key: &str) -> Result<&str, EnviError> {
        self.get(key).ok_or_else(|| self.missing(key))
    }

    fn positive(&self, key: &str) -> Result<usize, EnviError> {
        let v = self.required(key)?;
        v.parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| self.error(key, ValueError::NotPositiveWhole(v.to_string())))
    }

    fn number(&self, key: &str) -> Result<Option<f64>, EnviError> {
        self.get(key).map(|v| parse_number(v).map_err(|e| self.error(key, e))).transpose()
    }

    /// A scale factor: finite and non-zero, since values are divided by it.
    fn scale(&self, key: &str) -> Result<Option<f64>, EnviError> {
        match self.number(key)? {
            Some(v) if !(v.is_finite() && v != 0.0) => Err(self.error(key, ValueError::CannotScale(v))),
            other => Ok(other),
        }
    }

    /// A list of `bands` finite numbers.
    fn numbers(&self, key: &str, bands: usize) -> Result<Option<Vec<f64>>, EnviError> {
        let Some(text) = self.get(key) else { return Ok(None) };
        let values = split_list(text)
            .enumerate()
            .map(|(i, t)| {
                parse_number(t)
                    .and_then(|v| if v.is_finite() { Ok(v) } else { Err(ValueError::NotFinite(t.to_string())) })
                    .map_err(|e| self.error(key, ValueError::Item { number: i + 1, reason: Box::new(e) }))
            })
            .collect::<Result<Vec<f64>, _>>()?;
        self.count(key, values.len(), bands)?;
        Ok(Some(values))
    }

    fn strings(&self, key: &str, bands: usize) -> Result<Option<Vec<String>>, EnviError> {
        let Some(text) = self.get(key) else { return Ok(None) };
        let names: Vec<String> = split_list(text).map(str::to_string).collect();
        self.count(key, names.len(), bands)?;
        Ok(Some(names))
    }

    fn count(&self, key: &str, found: usize, bands: usize) -> Result<(), EnviError> {
        if found == bands {
            return Ok(());
        }
        Err(self.error(key, ValueError::Count { found, bands }))
    }

    /// `default bands`: one (grey) or three (RGB) band numbers, counted from 1.
    fn default_bands(&self, bands: usize) -> Result<Option<Vec<usize>>, EnviError> {
        let Some(text) = self.get("default bands") else { return Ok(None) };
        let numbers: Vec<usize> = split_list(text)
            .map(|t| t.parse::<usize>().ok().filter(|n| (1..=bands).contains(n)))
            .collect::<Option<_>>()
            .ok_or_else(|| self.error("default bands", ValueError::NotBandNumbers { text: text.to_string(), bands }))?;
        if !matches!(numbers.len(), 1 | 3) {
            return Err(self.error("default bands", ValueError::BandNumberCount(numbers.len())));
        }
        Ok(Some(numbers))
    }
}

/// Comma-separated items of a brace list, trimmed, empty ones (a trailing comma) dropped.
fn split_list(text: &str) -> impl Iterator<Item = &str> {
    text.split(',').map(str::trim).filter(|t| !t.is_empty())
}

fn parse_number(text: &str) -> Result<f64, ValueError> {
    text.trim().parse::<f64>().map_err(|_| ValueError::NotANumber(text.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<EnviHeader, EnviError> {
        EnviHeader::parse(Path::new("x.hdr"), text)
    }

    const MINIMAL: &str = "ENVI\nsamples = 3\nlines = 2\nbands = 2\ndata type = 4\ninterleave = bsq\nbyte order = 0\n";

    #[test]
    fn braces_span_lines_and_comments_are_skipped() {
        let text = format!(
            "{MINIMAL}; a comment\nwavelength units = Nanometers\nwavelength = {{\n 400.0,\n 500.5 }}\n\
             Band Names = {{ first, second }}\ndescription = {{ two\n  lines }}\n"
        );
        let h = parse(&text).unwrap();
        assert_eq!(h.wavelengths(), Some((&[400.0, 500.5][..], WavelengthUnit::Nanometres)));
        assert_eq!(h.band_names, Some(vec!["first".to_string(), "second".to_string()]));
        assert_eq!(h.description.as_deref(), Some("two lines"));
        assert_eq!(h.data_bytes(), Some(3 * 2 * 2 * 4));
    }

    #[test]
    fn bad_fields_are_named() {
        let cases = [
            (
                "data type = 4",
                "data type = 6",
                "x.hdr: field `data type`: `6` is a complex type, which has no colour; only real types are read",
            ),
            (
                "data type = 4",
                "data type = 7",
                "x.hdr: field `data type`: `7` is not an ENVI data type (1, 2, 3, 4, 5, 12, 13, 14 or 15)",
            ),
            ("interleave = bsq", "interleave = bis", "x.hdr: field `interleave`: `bis` is not bsq, bil or bip"),
            ("samples = 3", "samples = 0", "x.hdr: field `samples`: `0` is not a positive whole number"),
            ("lines = 2\n", "", "x.hdr: field `lines` is missing"),
            (
                "byte order = 0",
                "byte order = 2",
                "x.hdr: field `byte order`: `2` is not 0 (little-endian) or 1 (big-endian)",
            ),
        ];
        for (from, to, want) in cases {
            assert_eq!(parse(&MINIMAL.replace(from, to)).unwrap_err().to_string(), want);
        }
    }

    #[test]
    fn lists_are_checked_against_bands() {
        let units = "wavelength units = nm\n";
        let cases = [
            ("wavelength = {400, 500, 600}", "x.hdr: field `wavelength`: 3 values for 2 bands"),
            ("wavelength = {500, 400}", "x.hdr: field `wavelength`: values must increase, but band 2 is 400 after 500"),
            ("wavelength = {400, x}", "x.hdr: field `wavelength`: value 2: `x` is not a number"),
            ("fwhm = {10, 0}", "x.hdr: field `fwhm`: band 2 has width 0, not positive"),
            ("default bands = {1, 3}", "x.hdr: field `default bands`: `1, 3` is not band numbers 1–2"),
            ("reflectance scale factor = 0", "x.hdr: field `reflectance scale factor`: 0 cannot scale values"),
        ];
        for (line, want) in cases {
            assert_eq!(parse(&format!("{MINIMAL}{units}{line}\n")).unwrap_err().to_string(), want, "{line}");
        }
        assert_eq!(
            parse(&format!("{MINIMAL}wavelength = {{400, 500}}\n")).unwrap_err().to_string(),
            "x.hdr: field `wavelength units` is missing"
        );
        assert_eq!(
            parse(&format!("{MINIMAL}wavelength units = Index\nwavelength = {{1, 2}}\n")).unwrap_err().to_string(),
            "x.hdr: field `wavelength units`: `Index` is not a wavelength unit (nanometers, micrometers, millimeters, \
             centimeters, meters or wavenumber)"
        );
    }

    #[test]
    fn syntax_errors_give_the_line() {
        assert_eq!(
            parse("ENV\n").unwrap_err().to_string(),
            "x.hdr: not an ENVI header (the first line is `ENV`, expected `ENVI`)"
        );
        assert_eq!(
            parse("ENVI\nsamples 3\n").unwrap_err().to_string(),
            "x.hdr: line 2: `samples 3` is not `key = value`"
        );
        assert_eq!(
            parse("ENVI\nwavelength = { 1,\n2\n").unwrap_err().to_string(),
            "x.hdr: line 2: the `{` of `wavelength` is never closed"
        );
    }
}

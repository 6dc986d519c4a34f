//! Writing images: PNG (8/16-bit, settings in text chunks) and JPEG, always atomically.
//!
//! Every file is written to a temporary file in the target folder and renamed into place, so an
//! error or an interrupted run never leaves a partial file, and an existing file is replaced only
//! when the caller allows it.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::display::{render_into, rgb16, rgb8, DisplayImage, DisplaySettings, DisplayStats, EXPORT_INVALID};
use crate::core::colour::vision::Vision;
use crate::core::fix::Fix;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::image::XyzImage;

/// The seven k values of the original page's table, in its order.
pub const SEED_KS: [f64; 7] = [100.0, 10.0, 1.0, 0.1, 0.01, 0.005, 0.001];

/// The file of one k-table entry: `folder/k_<label>.<extension>`, with k as written
/// (`k_0.005.png`; a seed k's label is its `Display`, e.g. `0.005`).
pub fn k_table_file(folder: &Path, label: &str, extension: &str) -> PathBuf {
    folder.join(format!("k_{label}.{extension}"))
}

/// The tEXt chunks that let a PNG say how it was made: program, source, and every setting
/// (the observer and illuminant its XYZ was integrated with; `vision`: the colour-deficient
/// observer it was seen as, if any; the adaptation as the frame resolved it: its white balance
/// and the white it adapted from).
pub fn settings_metadata(
    settings: &DisplaySettings,
    observer: Observer,
    illuminant: &Illuminant,
    vision: Option<&Vision>,
    source: &str,
    depth: BitDepth,
) -> Vec<(String, String)> {
    let bits = match depth {
        BitDepth::Eight => "8",
        BitDepth::Sixteen => "16",
    };
    let adaptation = &settings.adaptation;
    let source_white = match adaptation.source_white {
        Some(w) => format!("{:.6},{:.6}", w.xy[0], w.xy[1]),
        None => "none".to_string(),
    };
    let balance = adaptation.white_balance.map_or_else(|| "none".to_string(), |w| w.to_string());
    [
        ("Software", format!("spectone {}", env!("CARGO_PKG_VERSION"))),
        ("Source", source.to_string()),
        ("k", settings.k.to_string()),
        ("exposure EV", settings.exposure.to_string()),
        ("gamut", settings.gamut.to_string()),
        ("primaries", settings.primaries.to_string()),
        ("transfer", settings.transfer.to_string()),
        ("observer", observer.id().to_string()),
        ("illuminant", illuminant.to_string()),
        ("adaptation", adaptation.cat.to_string()),
        ("white balance", balance),
        ("source white xy", source_white),
        ("bit depth", bits.to_string()),
        ("vision", vision.map_or_else(|| "normal".to_string(), |v| format!("{v} ({})", v.model))),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// Why a file could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The target exists and overwriting was not allowed.
    #[error("{0} already exists")]
    Exists(PathBuf),
    /// The extension names no format we write.
    #[error("{0}: unknown image format; use a .png, .jpg or .jpeg file name")]
    UnknownFormat(PathBuf),
    /// The folder is missing or not writable, or the disk is full.
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// The encoder refused the data.
    #[error("cannot encode {path}: {source}")]
    Encode { path: PathBuf, source: EncodeError },
}

impl ExportError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        matches!(self, ExportError::Exists(_)).then_some(Fix::Overwrite)
    }
}

/// Why the bytes of a file could not be produced (the path is added by [`ExportError::Encode`]).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EncodeError {
    /// The PNG encoder failed.
    #[error(transparent)]
    Png(#[from] png::EncodingError),
    /// The JPEG encoder failed.
    #[error(transparent)]
    Jpeg(#[from] image::ImageError),
    /// Writing the bytes failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A side is longer than the format can store.
    #[error("image dimension {0} is too large for the format")]
    TooLarge(usize),
    /// The OpenEXR encoder failed.
    #[error(transparent)]
    Exr(#[from] exr::error::Error),
    /// JPEG stores 8 bits a channel and the image has 16 ([`file_depth`] says which to render).
    #[error("JPEG stores 8 bits per channel, not 16")]
    SixteenBitJpeg,
}

/// Output image formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Lossless, 8- or 16-bit.
    Png,
    /// Lossy, 8-bit.
    Jpeg,
}

impl ImageFormat {
    /// The format named by `path`'s extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, ExportError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(ImageFormat::Png),
            Some("jpg" | "jpeg") => Ok(ImageFormat::Jpeg),
            _ => Err(ExportError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// Bits per channel of a PNG.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum BitDepth {
    /// 8 bits per channel (JPEG always uses this).
    #[default]
    Eight,
    /// 16 bits per channel (PNG only).
    Sixteen,
}

impl BitDepth {
    /// Bytes of one RGB pixel at this depth.
    pub fn bytes_per_pixel(self) -> usize {
        match self {
            BitDepth::Eight => 3,
            BitDepth::Sixteen => 6,
        }
    }
}

/// How to write an image.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// PNG bit depth.
    pub bit_depth: BitDepth,
    /// JPEG quality 1–100.
    pub jpeg_quality: u8,
    /// Replace an existing file.
    pub force: bool,
    /// `(keyword, text)` pairs stored as PNG tEXt chunks (k, gamut, primaries, source, …).
    pub metadata: Vec<(String, String)>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self { bit_depth: BitDepth::Eight, jpeg_quality: 95, force: false, metadata: Vec::new() }
    }
}

/// Writes `image` to `path` in the format its extension names. Returns the file size in bytes.
pub fn export_image(image: &DisplayImage, path: &Path, options: &ExportOptions) -> Result<u64, ExportError> {
    let format = ImageFormat::from_path(path)?;
    write_atomically(path, options.force, |file| match format {
        ImageFormat::Png => write_png(image, options, file),
        ImageFormat::Jpeg => write_jpeg(image, options.jpeg_quality, file),
    })
}

/// The bit depth the file at `path` stores when `bit_depth` is asked for: a PNG's is the one
/// asked for, a JPEG's always 8.
pub fn file_depth(path: &Path, bit_depth: BitDepth) -> Result<BitDepth, ExportError> {
    Ok(match ImageFormat::from_path(path)? {
        ImageFormat::Png => bit_depth,
        ImageFormat::Jpeg => BitDepth::Eight,
    })
}

/// Bytes a pixel that writing an [`EncodedImage`] of `depth` holds at most: its code values, and
/// as much again of the PNG's compressed stream, which the encoder builds whole before writing
/// it (deflate stores incompressible data with 5 bytes of header per 64 KiB, RFC 1951 §3.2.4,
/// which with a row's filter byte is far less than a job's fixed overhead). A JPEG encoder writes
/// as it goes, so this is an upper bound there.
pub fn encoding_bytes_per_pixel(depth: BitDepth) -> u64 {
    2 * depth.bytes_per_pixel() as u64
}

/// An image as the code values a file stores: interleaved RGB, 8-bit, or 16-bit big-endian (the
/// byte order of PNG). What [`encode_xyz`] renders straight from XYZ, so an export never holds
/// the f32 [`DisplayImage`] (12 bytes a pixel) beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodedImage {
    width: usize,
    height: usize,
    depth: BitDepth,
    bytes: Vec<u8>,
}

impl EncodedImage {
    /// Width and height in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Bits per channel.
    pub fn depth(&self) -> BitDepth {
        self.depth
    }

    /// The code values, row-major, [`BitDepth::bytes_per_pixel`] bytes a pixel.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// The display stages of `settings` on `xyz`, straight to `depth`-bit code values (non-finite
/// pixels black), with the statistics: byte for byte what [`crate::core::render::display::render`] and
/// then [`DisplayImage::to_rgb8`] or [`DisplayImage::to_rgb16`] give, holding only the
/// 3 or 6 bytes a pixel the file needs (issue 11 §2: `render` holds what the job holds).
pub fn encode_xyz(xyz: &XyzImage, settings: &DisplaySettings, depth: BitDepth) -> (EncodedImage, DisplayStats) {
    let mut bytes = vec![0u8; xyz.data().len() * depth.bytes_per_pixel()];
    let stats = match depth {
        BitDepth::Eight => {
            render_into(xyz, settings, 3, &mut bytes, |p, out| out.copy_from_slice(&rgb8(p, EXPORT_INVALID)))
        }
        BitDepth::Sixteen => render_into(xyz, settings, 6, &mut bytes, |p, out| {
            for (slot, code) in out.chunks_exact_mut(2).zip(rgb16(p)) {
                slot.copy_from_slice(&code.to_be_bytes());
            }
        }),
    };
    (EncodedImage { width: xyz.width(), height: xyz.height(), depth, bytes }, stats)
}

/// Writes `image` to `path` in the format its extension names, atomically, with `options`'
/// metadata, JPEG quality and `force` (its depth is the image's: see [`file_depth`]). The same
/// bytes [`export_image`] writes for the display image the code values came from. Returns the
/// file size in bytes.
pub fn export_encoded(image: &EncodedImage, path: &Path, options: &ExportOptions) -> Result<u64, ExportError> {
    let format = ImageFormat::from_path(path)?;
    let size = image.size();
    write_atomically(path, options.force, |file| match (format, image.depth) {
        (ImageFormat::Png, BitDepth::Eight) => {
            encode_png(file, size, png::BitDepth::Eight, &image.bytes, &options.metadata)
        }
        (ImageFormat::Png, BitDepth::Sixteen) => {
            encode_png(file, size, png::BitDepth::Sixteen, &image.bytes, &options.metadata)
        }
        (ImageFormat::Jpeg, BitDepth::Eight) => encode_jpeg(file, size, options.jpeg_quality, &image.bytes),
        (ImageFormat::Jpeg, BitDepth::Sixteen) => Err(EncodeError::SixteenBitJpeg),
    })
}

/// What a written file is handed to the kernel in: one call per MiB instead of two per EXR
/// block (`BufWriter`'s 8 KiB passes every larger write straight through).
const WRITE_BUFFER: usize = 1 << 20;

/// Runs `write` on a temporary file beside `path`, then renames it to `path`.
///
/// Without `force` an existing `path` is an error before anything is written, and the final
/// rename refuses to replace a file that appeared meanwhile. Returns the size written.
pub fn write_atomically(
    path: &Path,
    force: bool,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), EncodeError>,
) -> Result<u64, ExportError> {
    let io = |source| ExportError::Io { path: path.to_path_buf(), source };
    if !force && path.exists() {
        return Err(ExportError::Exists(path.to_path_buf()));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let temp = tempfile::Builder::new().prefix(".spectone-").suffix(".tmp").tempfile_in(&dir).map_err(io)?;
    let (file, temp_path) = temp.into_parts();
    let mut writer = BufWriter::with_capacity(WRITE_BUFFER, file);
    write(&mut writer).map_err(|source| ExportError::Encode { path: path.to_path_buf(), source })?;
    writer.flush().map_err(io)?;
    let file = writer.into_inner().map_err(|e| io(e.into_error()))?;
    file.sync_all().map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    let temp = tempfile::NamedTempFile::from_parts(file, temp_path);
    if force {
        temp.persist(path).map_err(|e| io(e.error))?;
    } else {
        temp.persist_noclobber(path).map_err(|e| {
            if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                ExportError::Exists(path.to_path_buf())
            } else {
                io(e.error)
            }
        })?;
    }
    Ok(size)
}

/// Writes an already-packed 8-bit RGB buffer (a contact sheet, a plot) as PNG, atomically.
pub fn export_rgb8_png(
    path: &Path,
    (width, height): (usize, usize),
    rgb8: &[u8],
    metadata: &[(String, String)],
    force: bool,
) -> Result<u64, ExportError> {
    write_atomically(path, force, |out| encode_png(out, (width, height), png::BitDepth::Eight, rgb8, metadata))
}

fn write_png(image: &DisplayImage, options: &ExportOptions, out: &mut BufWriter<File>) -> Result<(), EncodeError> {
    let size = (image.width(), image.height());
    match options.bit_depth {
        BitDepth::Eight => {
            encode_png(out, size, png::BitDepth::Eight, &image.to_rgb8(EXPORT_INVALID), &options.metadata)
        }
        BitDepth::Sixteen => {
            let bytes: Vec<u8> = image.to_rgb16().iter().flat_map(|v| v.to_be_bytes()).collect();
            encode_png(out, size, png::BitDepth::Sixteen, &bytes, &options.metadata)
        }
    }
}

fn encode_png(
    out: &mut BufWriter<File>,
    (width, height): (usize, usize),
    depth: png::BitDepth,
    data: &[u8],
    metadata: &[(String, String)],
) -> Result<(), EncodeError> {
    let mut encoder = png::Encoder::new(out, dim(width)?, dim(height)?);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(depth);
    for (key, value) in metadata {
        encoder.add_text_chunk(key.clone(), value.clone())?;
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(data)?;
    Ok(writer.finish()?)
}

fn write_jpeg(image: &DisplayImage, quality: u8, out: &mut BufWriter<File>) -> Result<(), EncodeError> {
    encode_jpeg(out, (image.width(), image.height()), quality, &image.to_rgb8(EXPORT_INVALID))
}

fn encode_jpeg(
    out: &mut BufWriter<File>,
    (width, height): (usize, usize),
    quality: u8,
    rgb8: &[u8],
) -> Result<(), EncodeError> {
    let (w, h) = (dim(width)?, dim(height)?);
    let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(out, quality.clamp(1, 100));
    Ok(image::ImageEncoder::write_image(encoder, rgb8, w, h, image::ExtendedColorType::Rgb8)?)
}

fn dim(v: usize) -> Result<u32, EncodeError> {
    u32::try_from(v).map_err(|_| EncodeError::TooLarge(v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::tonemap::ToneK;

    fn tiny() -> DisplayImage {
        DisplayImage::new(2, 1, vec![[1.0, 0.5, 0.0], [f32::NAN; 3]]).unwrap()
    }

    #[test]
    fn png_roundtrips_with_metadata_and_no_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.png");
        let options = ExportOptions { metadata: vec![("k".into(), "0.5".into())], ..ExportOptions::default() };
        export_image(&tiny(), &path, &options).unwrap();
        let decoder = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let text = &reader.info().uncompressed_latin1_text;
        assert_eq!((text[0].keyword.as_str(), text[0].text.as_str()), ("k", "0.5"));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        assert_eq!(&buf[..6], &[255, 128, 0, 0, 0, 0]);
        assert!(matches!(export_image(&tiny(), &path, &options), Err(ExportError::Exists(_))));
        let forced = ExportOptions { force: true, ..options };
        export_image(&tiny(), &path, &forced).unwrap();
        let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 1, "no temporary file left behind");
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.png");
        let result = write_atomically(&path, false, |_| Err(EncodeError::TooLarge(1 << 40)));
        assert_eq!(
            result.unwrap_err().to_string(),
            format!("cannot encode {}: image dimension 1099511627776 is too large for the format", path.display())
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn seed_ks_are_named_as_the_page_wrote_them() {
        let names: Vec<String> =
            SEED_KS.iter().map(|k| k_table_file(Path::new("t"), &k.to_string(), "png").display().to_string()).collect();
        let page = ["100", "10", "1", "0.1", "0.01", "0.005", "0.001"].map(|k| format!("t/k_{k}.png"));
        assert_eq!(names, page);
    }

    #[test]
    fn code_values_are_rounded_big_endian_and_black_where_not_finite() {
        // k = 1, XYZ = (1,1,1) through the seed matrix: 0.5 → 8-bit round(127.5) = 128,
        // 16-bit round(32767.5) = 32768 = 0x8000, high byte first; NaN → 0.
        let xyz = XyzImage::new(2, 1, vec![[1.0; 3], [f32::NAN; 3]]).unwrap();
        let settings = DisplaySettings::seed_page(ToneK::new(1.0).unwrap());
        let (eight, stats) = encode_xyz(&xyz, &settings, BitDepth::Eight);
        assert_eq!(eight.bytes(), [128, 128, 128, 0, 0, 0]);
        assert_eq!((stats.pixels, stats.nonfinite, stats.delta_e.count), (2, 1, 1));
        let (sixteen, _) = encode_xyz(&xyz, &settings, BitDepth::Sixteen);
        assert_eq!(sixteen.bytes(), [0x80, 0, 0x80, 0, 0x80, 0, 0, 0, 0, 0, 0, 0]);
        let dir = tempfile::tempdir().unwrap();
        let jpeg = dir.path().join("a.jpg");
        let e = export_encoded(&sixteen, &jpeg, &ExportOptions::default()).unwrap_err();
        assert_eq!(e.to_string(), format!("cannot encode {}: JPEG stores 8 bits per channel, not 16", jpeg.display()));
        assert!(!jpeg.exists());
    }

    #[test]
    fn unknown_extension_is_refused() {
        let e = ImageFormat::from_path(Path::new("x.tiff")).unwrap_err();
        assert_eq!(e.to_string(), "x.tiff: unknown image format; use a .png, .jpg or .jpeg file name");
    }
}

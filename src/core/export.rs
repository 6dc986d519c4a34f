//! Writing images: PNG (8/16-bit, settings in text chunks) and JPEG, always atomically.
//!
//! Every file is written to a temporary file in the target folder and renamed into place, so an
//! error or an interrupted run never leaves a partial file, and an existing file is replaced only
//! when the caller asks for it (`--force`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::display::{DisplayImage, EXPORT_INVALID};

/// Why a file could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The target exists and overwriting was not allowed.
    #[error("{0} already exists (use --force to overwrite)")]
    Exists(PathBuf),
    /// The extension names no format we write.
    #[error("{0}: unknown image format; use a .png, .jpg or .jpeg file name")]
    UnknownFormat(PathBuf),
    /// The folder is missing or not writable, or the disk is full.
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// The encoder refused the data.
    #[error("cannot encode {path}: {message}")]
    Encode { path: PathBuf, message: String },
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

/// Runs `write` on a temporary file beside `path`, then renames it to `path`.
///
/// Without `force` an existing `path` is an error before anything is written, and the final
/// rename refuses to replace a file that appeared meanwhile. Returns the size written.
pub fn write_atomically(
    path: &Path,
    force: bool,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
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
    let mut writer = BufWriter::new(file);
    write(&mut writer).map_err(|message| ExportError::Encode { path: path.to_path_buf(), message })?;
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

fn write_png(image: &DisplayImage, options: &ExportOptions, out: &mut BufWriter<File>) -> Result<(), String> {
    let size = (image.width, image.height);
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
) -> Result<(), String> {
    let mut encoder = png::Encoder::new(out, dim(width)?, dim(height)?);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(depth);
    for (key, value) in metadata {
        encoder.add_text_chunk(key.clone(), value.clone()).map_err(|e| e.to_string())?;
    }
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(data).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

fn write_jpeg(image: &DisplayImage, quality: u8, out: &mut BufWriter<File>) -> Result<(), String> {
    let (w, h) = (dim(image.width)?, dim(image.height)?);
    let encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(out, quality.clamp(1, 100));
    let data = image.to_rgb8(EXPORT_INVALID);
    image::ImageEncoder::write_image(encoder, &data, w, h, image::ExtendedColorType::Rgb8).map_err(|e| e.to_string())
}

fn dim(v: usize) -> Result<u32, String> {
    u32::try_from(v).map_err(|_| format!("image dimension {v} is too large for the format"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> DisplayImage {
        DisplayImage { width: 2, height: 1, rgb: vec![[1.0, 0.5, 0.0], [f32::NAN; 3]] }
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
        let result = write_atomically(&path, false, |_| Err("boom".to_string()));
        assert_eq!(result.unwrap_err().to_string(), format!("cannot encode {}: boom", path.display()));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn unknown_extension_is_refused() {
        let e = ImageFormat::from_path(Path::new("x.tiff")).unwrap_err();
        assert_eq!(e.to_string(), "x.tiff: unknown image format; use a .png, .jpg or .jpeg file name");
    }
}

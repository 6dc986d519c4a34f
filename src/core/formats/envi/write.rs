//! Writing a [`SpectralImage`] as ENVI: 32-bit float (data type 4), little-endian, band
//! interleaved by pixel (the order spectone holds), with each bin as `wavelength` ± `fwhm`/2 in
//! nanometers, so that spectone reads back exactly these bins.
//!
//! Both files are written to temporary names beside the targets and renamed only when both are
//! complete, so a failed write leaves no partial image.

use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{EnviError, EnviPair};
use crate::core::formats::registry::{is_envi_header, ENVI_DATA, ENVI_HEADER};
use crate::core::spectral::image::{Quantity, SpectralImage};

impl EnviPair {
    /// The files to write for `path`: `x.hdr` → (`x.hdr`, `x.img`); `x.img` or `x` → (`x.hdr`, that).
    pub fn for_output(path: &Path) -> Self {
        if is_envi_header(path) {
            Self { header: path.to_path_buf(), data: path.with_extension(ENVI_DATA[0]) }
        } else {
            Self { header: path.with_extension(ENVI_HEADER), data: path.to_path_buf() }
        }
    }
}

/// Writes `image` as the ENVI pair for `path`; without `force` an existing file of the pair is
/// an error before anything is written. Returns the bytes written (data + header).
pub fn write_envi(image: &SpectralImage, path: &Path, force: bool) -> Result<u64, EnviError> {
    let pair = EnviPair::for_output(path);
    if !force {
        if let Some(existing) = [&pair.header, &pair.data].into_iter().find(|p| p.exists()) {
            return Err(EnviError::Exists(existing.clone()));
        }
    }
    let data = temp_file(&pair.data, |w| {
        for v in image.data() {
            w.write_all(&v.to_le_bytes())?;
        }
        Ok(())
    })?;
    let header = temp_file(&pair.header, |w| w.write_all(header_text(image).as_bytes()))?;
    let size = data.1 + header.1;
    for (temp, target) in [(data.0, &pair.data), (header.0, &pair.header)] {
        let result = if force { temp.persist(target).map(|_| ()) } else { temp.persist_noclobber(target).map(|_| ()) };
        result.map_err(|e| match e.error.kind() {
            std::io::ErrorKind::AlreadyExists => EnviError::Exists(target.clone()),
            _ => EnviError::Io { path: target.clone(), action: "cannot write the file", source: e.error },
        })?;
    }
    Ok(size)
}

/// The header for `image`.
fn header_text(image: &SpectralImage) -> String {
    let bins = image.bins().as_slice();
    let list = |f: &dyn Fn(&crate::core::spectral::bins::Bin) -> f64| {
        bins.iter().map(|b| f(b).to_string()).collect::<Vec<_>>().join(", ")
    };
    let mut text = String::from("ENVI\ndescription = {written by spectone}\n");
    let fields = [
        ("samples", image.width().to_string()),
        ("lines", image.height().to_string()),
        ("bands", bins.len().to_string()),
        ("header offset", "0".into()),
        ("file type", "ENVI Standard".into()),
        ("data type", "4".into()),
        ("interleave", "bip".into()),
        ("byte order", "0".into()),
        ("wavelength units", "Nanometers".into()),
        ("wavelength", format!("{{{}}}", list(&|b| b.centre()))),
        ("fwhm", format!("{{{}}}", list(&|b| b.width()))),
    ];
    for (key, value) in fields {
        let _ = writeln!(text, "{key} = {value}");
    }
    match image.quantity() {
        Quantity::Radiance => text.push_str("data units = W/(m2 sr nm)\n"),
        Quantity::Reflectance => text.push_str("reflectance scale factor = 1\n"),
    }
    text
}

/// Writes a temporary file beside `target` with `write`; returns it (not yet renamed) and its size.
fn temp_file(
    target: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(tempfile::NamedTempFile, u64), EnviError> {
    let io = |source| EnviError::Io { path: target.to_path_buf(), action: "cannot write the file", source };
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let temp = tempfile::Builder::new().prefix(".spectone-").suffix(".tmp").tempfile_in(&dir).map_err(io)?;
    let (file, temp_path) = temp.into_parts();
    let mut writer = BufWriter::new(file);
    write(&mut writer).map_err(io)?;
    let file = writer.into_inner().map_err(|e| io(e.into_error()))?;
    file.sync_all().map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    Ok((tempfile::NamedTempFile::from_parts(file, temp_path), size))
}

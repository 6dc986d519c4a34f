//! The one table of the file formats spectone reads (and the spectral ones `convert` writes):
//! each format's extensions, its reader, whether its cube can stay in the file, whether a folder
//! watch follows it, what a batch job holding it counts in memory, and the open options it reads.
//! Every caller that decides by a file's name (or, failing it, its first bytes) asks here (`source`, `watch`, the viewer's open
//! dialog, `info`, `spectrum`, `batch`, `convert`); no other module compares extensions of
//! spectral files. Adding a format is one entry in [`FORMATS`] plus its reader module (and the
//! reader's arm in `source::Opened::open`, which the compiler asks for).
//!
//! The PNG and JPEG that `render::export` writes are display images, not spectral files: their
//! two extensions stay with their encoder in `render`, below this layer.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use crate::core::fix::OpenOption;

/// Which reader opens a format: the arm of `source::Opened::open` that reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reader {
    /// OpenEXR, spectral (the spectral-image convention of Fichet et al. 2021) or colour.
    Exr,
    /// A NumPy H×W×B cube (`formats::npy`, streamed by `formats::npy_stream`).
    Npy,
    /// An ENVI header and its raw data file (`formats::envi`).
    Envi,
    /// A multi-band TIFF, or a GeoTIFF with GDAL's band metadata (`formats::multiband_tiff`).
    MultibandTiff,
    /// An EnMAP L1B, L1C or L2A product: its spectral image TIFF and its `METADATA.XML`
    /// (`formats::enmap`).
    Enmap,
    /// A folder of greyscale band images (`formats::band_folder`).
    BandFolder,
    /// An HDF5 (NetCDF4, HDF-EOS5) product of EMIT, AVIRIS-3/5 or PRISMA, known by what it holds
    /// (`formats::hdf`).
    Hdf,
}

/// What a batch job holding a whole cube of the format counts in memory (its output aside).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WholeMemory {
    /// What the reader holds, from the file's header (cheap: no pixel is read): an OpenEXR's
    /// decoded samples and f32 cube of every part; an HDF5 product's cube of the bands kept, a
    /// block of samples and the XYZ image (its samples may be compressed, so the bytes on disk
    /// say little).
    FromHeader,
    /// Twice the bytes on disk (a folder: the sum of its files): the file's samples and the
    /// cube made of them.
    TwiceOnDisk,
}

/// One format spectone reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Format {
    /// Its name in messages.
    pub name: &'static str,
    /// The extensions that name it, lower case, without the dot (none: a folder).
    pub extensions: &'static [&'static str],
    /// Its reader.
    pub reader: Reader,
    /// Whether its cube can be left in the file and integrated as it is read
    /// (`source::CubeHolding`).
    pub streams: bool,
    /// Whether a folder watch shows a file of it when it is the folder's newest.
    pub watchable: bool,
    /// What a job reading it whole holds.
    pub memory: WholeMemory,
    /// The open options its reader takes.
    pub options: &'static [OpenOption],
    /// Whether `spectone convert` writes it.
    pub written: bool,
}

/// The ENVI header's extension; the others of the ENVI entry are its data files'.
pub const ENVI_HEADER: &str = "hdr";
const ENVI_EXTENSIONS: [&str; 8] = [ENVI_HEADER, "img", "raw", "bin", "dat", "bsq", "bil", "bip"];
/// Extensions a data file beside an ENVI header may have (tried in this order, then none).
pub const ENVI_DATA: &[&str] = ENVI_EXTENSIONS.split_at(1).1;
const TIFF_EXTENSIONS: [&str; 2] = ["tif", "tiff"];
/// Extensions of the band images of a band folder: PNG, and TIFF pages read as a multi-band TIFF.
const BAND_IMAGE_EXTENSIONS: [&str; 3] = ["png", TIFF_EXTENSIONS[0], TIFF_EXTENSIONS[1]];

/// The ends of the names of EnMAP's spectral images (before `.TIF`, any case): L1C and L2A's
/// one cube, and L1B's visible-and-near-infrared detector (its SWIR cube holds no visible band).
/// Source: DLR, "EnMAP HSI Level 1 Product Specification" and "Level 2A Product Specification".
const ENMAP_IMAGES: [&str; 2] = ["-SPECTRAL_IMAGE", "-SPECTRAL_IMAGE_VNIR"];
/// The end of the name of an EnMAP product's metadata, beside its images.
const ENMAP_METADATA: &str = "-METADATA";

/// Every format spectone reads, in the order messages list them.
pub const FORMATS: [Format; 7] = [
    Format {
        name: "spectral or colour OpenEXR (.exr)",
        extensions: &["exr"],
        reader: Reader::Exr,
        streams: true,
        watchable: true,
        memory: WholeMemory::FromHeader,
        options: &[OpenOption::Layer, OpenOption::MaxMemory],
        written: true,
    },
    Format {
        name: "NumPy H×W×B cube (.npy)",
        extensions: &["npy"],
        reader: Reader::Npy,
        streams: true,
        watchable: true,
        memory: WholeMemory::TwiceOnDisk,
        options: &[OpenOption::Wavelengths, OpenOption::MaxMemory],
        written: false,
    },
    Format {
        name: "ENVI header (.hdr) or its data file",
        extensions: &ENVI_EXTENSIONS,
        reader: Reader::Envi,
        streams: false,
        watchable: true,
        memory: WholeMemory::TwiceOnDisk,
        options: &[OpenOption::Wavelengths, OpenOption::Quantity, OpenOption::UnitsScale, OpenOption::MaxMemory],
        written: true,
    },
    Format {
        name: "multi-band TIFF or GeoTIFF (.tif)",
        extensions: &TIFF_EXTENSIONS,
        reader: Reader::MultibandTiff,
        streams: true,
        watchable: true,
        memory: WholeMemory::TwiceOnDisk,
        options: &[OpenOption::Wavelengths, OpenOption::Quantity, OpenOption::MaxMemory],
        written: false,
    },
    Format {
        name: "EnMAP L1B/L1C/L2A product (its SPECTRAL_IMAGE .tif beside its METADATA.XML)",
        extensions: &[],
        reader: Reader::Enmap,
        streams: true,
        watchable: false,
        memory: WholeMemory::TwiceOnDisk,
        options: &[OpenOption::MaxMemory],
        written: false,
    },
    Format {
        name: "EMIT, AVIRIS-3/5 or PRISMA L1/L2D product (HDF5/NetCDF4: .nc, .h5, .he5)",
        extensions: &["nc", "h5", "he5"],
        reader: Reader::Hdf,
        streams: true,
        watchable: false,
        memory: WholeMemory::FromHeader,
        options: &[OpenOption::Ortho, OpenOption::MaxMemory],
        written: false,
    },
    Format {
        name: "folder of band images",
        extensions: &[],
        reader: Reader::BandFolder,
        streams: false,
        watchable: false,
        memory: WholeMemory::TwiceOnDisk,
        options: &[OpenOption::Wavelengths, OpenOption::Quantity, OpenOption::MaxMemory],
        written: false,
    },
];

/// The entry of `reader`.
pub fn format(reader: Reader) -> &'static Format {
    FORMATS
        .iter()
        .find(|f| f.reader == reader)
        .expect("every reader has an entry (the test `every_reader_has_one_entry_…` keeps it so)")
}

/// The first bytes that name a format whatever its file is called, for a file whose extension
/// names none (a render saved as `frame.0001`, a product renamed): OpenEXR's magic number
/// 20000630 little-endian ("The OpenEXR File Layout"), NumPy's `\x93NUMPY` (NEP 1), TIFF's byte
/// order mark and 42, or 43 for BigTIFF (TIFF 6.0 §2; BigTIFF), and the HDF5 format signature
/// at the file's start (HDF5 File Format Specification III.A, "Format Signature"; a NetCDF4
/// file is HDF5). A signature after a user block (512, 1024, … bytes in) is not looked for.
const SIGNATURES: [(&[u8], Reader); 7] = [
    (&[0x76, 0x2f, 0x31, 0x01], Reader::Exr),
    (b"\x93NUMPY", Reader::Npy),
    (b"II*\0", Reader::MultibandTiff),
    (b"MM\0*", Reader::MultibandTiff),
    (b"II+\0", Reader::MultibandTiff),
    (b"MM\0+", Reader::MultibandTiff),
    (b"\x89HDF\r\n\x1a\n", Reader::Hdf),
];

/// The format of the file or folder at `path`: a folder is a band folder; a file by its
/// extension (any case), or, with none that names a format, ENVI data when a header lies
/// beside it (`x` with `x.hdr`), else by its first bytes ([`SIGNATURES`]).
pub fn format_of(path: &Path) -> Option<&'static Format> {
    if path.is_dir() {
        return Some(format(Reader::BandFolder));
    }
    if enmap_product(path).is_some() {
        return Some(format(Reader::Enmap));
    }
    named(path)
        .or_else(|| companions(path, ENVI_HEADER).iter().any(|p| p.is_file()).then(|| format(Reader::Envi)))
        .or_else(|| signed(path))
}

/// The format whose signature `path` starts with; `None` when none does or it cannot be read.
fn signed(path: &Path) -> Option<&'static Format> {
    use std::io::Read;
    let longest = SIGNATURES.iter().map(|(s, _)| s.len()).max().unwrap_or(0);
    let mut start = Vec::with_capacity(longest);
    std::fs::File::open(path).ok()?.take(longest as u64).read_to_end(&mut start).ok()?;
    SIGNATURES.iter().find(|(signature, _)| start.starts_with(signature)).map(|&(_, reader)| format(reader))
}

/// The format `path`'s extension names, without looking at the disk (an output not yet written).
pub fn named(path: &Path) -> Option<&'static Format> {
    FORMATS.iter().find(|f| has_extension(path, f.extensions))
}

/// Whether `path`'s extension names `reader`'s format.
pub fn is_named(path: &Path, reader: Reader) -> bool {
    has_extension(path, format(reader).extensions)
}

/// An EnMAP image named by `path`, and its metadata file beside it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EnmapProduct {
    /// The `…-METADATA.XML` beside the image.
    pub metadata: PathBuf,
    /// Whether the image holds only the product's first detector (L1B's `_VNIR`), so the first of
    /// the metadata's bands.
    pub first_detector: bool,
}

/// The EnMAP product of `path`: a TIFF named `…-SPECTRAL_IMAGE.TIF` or `…-SPECTRAL_IMAGE_VNIR.TIF`
/// (any case) with `…-METADATA.XML` (or `.xml`) beside it.
pub fn enmap_product(path: &Path) -> Option<EnmapProduct> {
    if !is_named(path, Reader::MultibandTiff) {
        return None;
    }
    let stem = path.file_stem()?.to_str()?;
    let upper = stem.to_ascii_uppercase();
    let (index, end) = ENMAP_IMAGES.iter().enumerate().rev().find(|(_, e)| upper.ends_with(*e))?;
    let product = &stem[..stem.len() - end.len()];
    let metadata = ["XML", "xml"]
        .iter()
        .map(|ext| path.with_file_name(format!("{product}{ENMAP_METADATA}.{ext}")))
        .find(|p| p.is_file())?;
    Some(EnmapProduct { metadata, first_detector: index == 1 })
}

/// Whether `path` is named like an ENVI header (`.hdr`, any case).
pub fn is_envi_header(path: &Path) -> bool {
    has_extension(path, &[ENVI_HEADER])
}

/// Whether `path` is named like a band image of a band folder (PNG or TIFF).
pub fn is_band_image(path: &Path) -> bool {
    has_extension(path, &BAND_IMAGE_EXTENSIONS)
}

/// Whether a folder watch shows `path`: a watchable format's extension, and not a hidden file
/// (a writer's temporary `.name.exr`).
pub fn is_watchable(path: &Path) -> bool {
    let hidden = path.file_name().and_then(|n| n.to_str()).is_none_or(|n| n.starts_with('.'));
    !hidden && named(path).is_some_and(|f| f.watchable)
}

/// Every extension of every format, for an open dialog's filter.
pub fn all_extensions() -> Vec<&'static str> {
    FORMATS.iter().flat_map(|f| f.extensions.iter().copied()).collect()
}

/// The formats as a message lists them: "a, b, … or z".
pub fn list() -> String {
    let names: Vec<&str> = FORMATS.iter().map(|f| f.name).collect();
    match names.split_last() {
        Some((last, [])) => (*last).to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The files a companion of `path` with `extension` may be, in the order tried: appended
/// (`x.img.hdr`), then replacing `path`'s extension (`x.hdr`), each in lower and upper case.
pub fn companions(path: &Path, extension: &str) -> Vec<PathBuf> {
    let mut candidates = Vec::new();
    for ext in [extension.to_ascii_lowercase(), extension.to_ascii_uppercase()] {
        let mut appended: OsString = path.as_os_str().to_owned();
        appended.push(format!(".{ext}"));
        candidates.extend([PathBuf::from(appended), path.with_extension(&ext)]);
    }
    candidates
}

/// Whether `path`'s extension is one of `extensions` (lower case), in any case.
fn has_extension(path: &Path, extensions: &[&str]) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_reader_has_one_entry_and_every_extension_one_format() {
        for reader in [
            Reader::Exr,
            Reader::Npy,
            Reader::Envi,
            Reader::MultibandTiff,
            Reader::Enmap,
            Reader::Hdf,
            Reader::BandFolder,
        ] {
            assert_eq!(FORMATS.iter().filter(|f| f.reader == reader).count(), 1, "{reader:?}");
            assert_eq!(format(reader).reader, reader);
        }
        let all = all_extensions();
        for ext in &all {
            assert_eq!(all.iter().filter(|e| *e == ext).count(), 1, "{ext}");
            assert_eq!(ext.to_ascii_lowercase(), *ext);
        }
        assert_eq!(ENVI_DATA, ["img", "raw", "bin", "dat", "bsq", "bil", "bip"]);
    }

    #[test]
    fn names_decide_the_format_in_any_case() {
        let reader = |name: &str| named(Path::new(name)).map(|f| f.reader);
        assert_eq!(reader("a.EXR"), Some(Reader::Exr));
        assert_eq!(reader("dir/c.npy"), Some(Reader::Npy));
        assert_eq!(reader("scene.hdr"), Some(Reader::Envi));
        assert_eq!(reader("scene.BIL"), Some(Reader::Envi));
        assert_eq!(reader("t.Tiff"), Some(Reader::MultibandTiff));
        assert_eq!(reader("EMIT_L2A_RFL_001_20230101T000000_2300100_001.nc"), Some(Reader::Hdf));
        assert_eq!(reader("PRS_L2D_STD_20200101000000_20200101000004_0001.HE5"), Some(Reader::Hdf));
        assert_eq!(reader("photo.png"), None);
        assert_eq!(reader("noextension"), None);
        assert!(is_envi_header(Path::new("x.HDR")));
        assert!(is_band_image(Path::new("b_01.png")) && is_band_image(Path::new("b_02.TIF")));
    }

    #[test]
    fn the_disk_decides_folders_and_data_files_without_an_extension() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(format_of(dir.path()).map(|f| f.reader), Some(Reader::BandFolder));
        let data = dir.path().join("scene");
        std::fs::write(&data, [0u8; 4]).unwrap();
        assert_eq!(format_of(&data), None);
        std::fs::write(dir.path().join("scene.hdr"), "ENVI\n").unwrap();
        assert_eq!(format_of(&data).map(|f| f.reader), Some(Reader::Envi));
    }

    #[test]
    fn a_file_without_a_known_extension_is_known_by_its_first_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(&str, &[u8], Option<Reader>); 6] = [
            ("frame.0001", &[0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0], Some(Reader::Exr)),
            ("cube.data", b"\x93NUMPY\x01\x00", Some(Reader::Npy)),
            ("bands", b"MM\0*\0\0\0\x08", Some(Reader::MultibandTiff)),
            ("product.nc4", b"\x89HDF\r\n\x1a\n\0", Some(Reader::Hdf)),
            ("short", &[0x76, 0x2f], None),
            ("notes.txt", b"\x89HDF but text", None),
        ];
        for (name, bytes, reader) in cases {
            let path = dir.path().join(name);
            std::fs::write(&path, bytes).unwrap();
            assert_eq!(format_of(&path).map(|f| f.reader), reader, "{name}");
        }
        // The extension decides when it names a format, whatever the bytes.
        let named_npy = dir.path().join("really.npy");
        std::fs::write(&named_npy, [0x76, 0x2f, 0x31, 0x01]).unwrap();
        assert_eq!(format_of(&named_npy).map(|f| f.reader), Some(Reader::Npy));
        assert_eq!(format_of(&dir.path().join("absent")), None);
    }

    #[test]
    fn an_enmap_image_is_known_by_its_metadata_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let product = "ENMAP01-____L2A-DT0000001867_20220724T104526Z_008_V010302_20230628T165614Z";
        let image = dir.path().join(format!("{product}-SPECTRAL_IMAGE.TIF"));
        let vnir = dir.path().join(format!("{product}-SPECTRAL_IMAGE_VNIR.tif"));
        std::fs::write(&image, [0u8; 4]).unwrap();
        assert_eq!(format_of(&image).map(|f| f.reader), Some(Reader::MultibandTiff));
        std::fs::write(dir.path().join(format!("{product}-METADATA.XML")), "<level_X/>").unwrap();
        assert_eq!(format_of(&image).map(|f| f.reader), Some(Reader::Enmap));
        let found = enmap_product(&vnir).unwrap();
        assert!(found.first_detector && found.metadata.ends_with(format!("{product}-METADATA.XML")));
        assert!(!enmap_product(&image).unwrap().first_detector);
        assert_eq!(enmap_product(&dir.path().join(format!("{product}-QL_VNIR.TIF"))), None);
    }

    #[test]
    fn a_watch_follows_the_envi_data_files_and_skips_hidden_ones() {
        assert!(is_watchable(Path::new("out/frame_003.exr")));
        assert!(is_watchable(Path::new("out/scene.img")));
        assert!(is_watchable(Path::new("out/scene.hdr")));
        assert!(!is_watchable(Path::new("out/.frame_003.exr")));
        assert!(!is_watchable(Path::new("out/notes.txt")));
    }

    #[test]
    fn companions_are_tried_appended_then_replacing_in_both_cases() {
        let names: Vec<String> =
            companions(Path::new("d/x.img"), "hdr").iter().map(|p| p.display().to_string()).collect();
        assert_eq!(names, ["d/x.img.hdr", "d/x.hdr", "d/x.img.HDR", "d/x.HDR"]);
    }

    #[test]
    fn the_list_names_every_format() {
        assert_eq!(
            list(),
            "spectral or colour OpenEXR (.exr), NumPy H×W×B cube (.npy), ENVI header (.hdr) or its data file, \
             multi-band TIFF or GeoTIFF (.tif), EnMAP L1B/L1C/L2A product (its SPECTRAL_IMAGE .tif beside its \
             METADATA.XML), EMIT, AVIRIS-3/5 or PRISMA L1/L2D product (HDF5/NetCDF4: .nc, .h5, .he5) or folder of band \
             images"
        );
    }
}

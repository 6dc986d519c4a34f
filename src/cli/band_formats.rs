//! The command line's side of ENVI images, TIFFs, EnMAP products, HDF5 products and band folders: `info`'s
//! description of them (the header's fields, where the wavelengths, values and no-data came from,
//! what reading ignored or converted, the band order), `spectrum`'s unit of their values, and the
//! printed band order.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::human_size;
use crate::core::colour::exposure::Exposure;
use crate::core::formats::band_folder::{band_files, read_band_folder};
use crate::core::formats::enmap::{read_enmap, Level};
use crate::core::formats::envi::{read_envi, EnviHeader, EnviPair, EnviReport};
use crate::core::formats::hdf::{read_hdf, Product};
use crate::core::formats::multiband_tiff::{read_multiband_tiff, TiffReport};
use crate::core::formats::registry::{enmap_product, format_of, Reader};
use crate::core::source::{OpenOptions, Opened, Source};
use crate::core::spectral::bins::Bin;
use crate::core::spectral::units::CMF_RANGE_NM;

/// Whether `info` describes `path` here: a folder of band images, an ENVI file, a TIFF, an
/// EnMAP product or an HDF5 product.
pub fn describes(path: &Path) -> bool {
    format_of(path).is_some_and(|f| {
        matches!(f.reader, Reader::BandFolder | Reader::Envi | Reader::MultibandTiff | Reader::Enmap | Reader::Hdf)
    })
}

/// A band format's image and what reading it found: `info` prints it, `spectrum` states the
/// values' unit from it.
pub struct BandRead {
    /// The image, as the pipeline adopts it.
    pub opened: Opened,
    found: Found,
}

/// What reading each band format found, beside the image.
enum Found {
    Folder(Vec<PathBuf>),
    Enmap { level: Level, metadata_path: PathBuf, report: TiffReport },
    Hdf { product: Product, dataset: String, report: TiffReport, notes: Vec<String> },
    Tiff(TiffReport),
    Envi { pair: EnviPair, header: Box<EnviHeader>, report: EnviReport },
}

/// Reads `path`, a format [`describes`] answers for, once.
pub fn read(path: &Path, options: &OpenOptions) -> Result<BandRead> {
    let opened = |image| Opened { source: Source::Spectral(image), exposure: Exposure::NONE };
    // The registry decides once (a folder, EnMAP's metadata beside its image, an extension or
    // the first bytes); ENVI is what is left, as `describes` admits it.
    let (image, found) = match (format_of(path).map(|f| f.reader), enmap_product(path)) {
        (_, Some(product)) => {
            let e = read_enmap(path, &product, options.max_memory)?;
            (e.image, Found::Enmap { level: e.metadata.level, metadata_path: e.metadata_path, report: e.report })
        }
        (Some(Reader::BandFolder), _) => {
            let folder = read_band_folder(path, &options.band_stack())?;
            (folder.image, Found::Folder(folder.order))
        }
        (Some(Reader::Hdf), _) => {
            let h = read_hdf(path, &options.hdf())?;
            (h.image, Found::Hdf { product: h.product, dataset: h.dataset, report: h.report, notes: h.notes })
        }
        (Some(Reader::MultibandTiff), _) => {
            let tiff = read_multiband_tiff(path, &options.band_stack())?;
            (tiff.image, Found::Tiff(tiff.report))
        }
        _ => {
            let envi = read_envi(path, &options.envi())?;
            (envi.image, Found::Envi { pair: envi.pair, header: Box::new(envi.header), report: envi.report })
        }
    };
    Ok(BandRead { opened: opened(image), found })
}

impl BandRead {
    /// Prints what `info` knows beyond the bands.
    pub fn print(&self) {
        match &self.found {
            Found::Folder(order) => println!("{}", order_line(order)),
            Found::Enmap { level, metadata_path, report } => {
                println!("EnMAP {level:?} metadata: {}", metadata_path.display());
                print_tiff_report(report);
            }
            Found::Hdf { product, dataset, report, notes } => {
                println!("product: {} (dataset `{dataset}`)", product.name());
                print_tiff_report(report);
                for note in notes {
                    println!("{note}");
                }
            }
            Found::Tiff(report) => print_tiff_report(report),
            Found::Envi { pair, header, report } => {
                let size = std::fs::metadata(&pair.data).map(|m| human_size(m.len())).unwrap_or_default();
                println!("ENVI header: {}", pair.header.display());
                println!("data file: {} ({size})", pair.data.display());
                for (field, value) in header.summary() {
                    println!("  {field}: {value}");
                }
                print_report(report);
            }
        }
    }

    /// The unit of the band values, with how reading made them (a reflectance cube's unit is
    /// the caller's to state).
    pub fn unit(&self) -> String {
        const SI: &str = "W·m⁻²·sr⁻¹·nm⁻¹";
        match &self.found {
            Found::Folder(_) => "as stored (the files record no unit)".to_string(),
            Found::Tiff(report) => format!("as stored (the file records no unit): {}", report.scaling),
            Found::Enmap { report, .. } | Found::Hdf { report, .. } => format!("{SI} ({})", report.scaling),
            Found::Envi { report, .. } => format!("{SI} (read from the ENVI file: {})", report.scaling),
        }
    }
}

fn print_report(report: &EnviReport) {
    println!("values: {}", report.scaling);
    if report.ignored_pixels > 0 {
        println!("ignored pixels: {} (equal to `data ignore value`; not integrated)", report.ignored_pixels);
    }
    print_bands_left(&report.invisible_bands, report.overlapping_bands);
}

fn print_tiff_report(report: &TiffReport) {
    println!("wavelengths: {}", report.wavelengths);
    if let Some((sidecar, agrees)) = &report.sidecar_not_used {
        let how =
            if *agrees { "agrees; not needed" } else { "DISAGREES and was not used (give --wavelengths to choose)" };
        println!("wavelength sidecar: {} {how}", sidecar.display());
    }
    println!("values: {}", report.scaling);
    match &report.nodata {
        Some((value, source)) => println!(
            "no-data: {value} ({source}): {} pixels, counted as not finite (not integrated)",
            report.nodata_pixels
        ),
        None => println!("no-data: none"),
    }
    print_bands_left(&report.invisible_bands, report.overlapping_bands);
}

/// The bands left out as invisible, and the overlapping neighbours whose edge moved.
fn print_bands_left(invisible_bands: &[Bin], overlapping_bands: usize) {
    if let (Some(first), Some(last)) = (invisible_bands.first(), invisible_bands.last()) {
        println!(
            "bands outside {}–{} nm: {} ({:.1}–{:.1} nm), ignored for colour",
            CMF_RANGE_NM.0,
            CMF_RANGE_NM.1,
            invisible_bands.len(),
            first.lo(),
            last.hi()
        );
    }
    if overlapping_bands > 0 {
        println!(
            "overlapping bands: {overlapping_bands} neighbouring pairs overlapped at ± fwhm/2; their shared edge is the midpoint of their centres"
        );
    }
}

/// `band order: a_1.png, a_2.png, a_10.png` (file names only).
pub fn order_line(order: &[std::path::PathBuf]) -> String {
    let names: Vec<String> = order
        .iter()
        .map(|p| p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned()))
        .collect();
    format!("band order: {}", names.join(", "))
}

/// Prints the band order of a folder input to stderr (the data goes to stdout or a file).
pub fn note_folder_order(path: &Path) {
    if path.is_dir() {
        if let Ok(order) = band_files(path) {
            eprintln!("{}", order_line(&order));
        }
    }
}

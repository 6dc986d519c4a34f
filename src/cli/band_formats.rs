//! The command line's side of ENVI images, TIFFs, EnMAP products, HDF5 products and band folders: `info`'s
//! description of them (the header's fields, where the wavelengths, values and no-data came from,
//! what reading ignored or converted, the band order), and the printed band order.

use std::path::Path;

use anyhow::Result;

use super::human_size;
use crate::core::colour::exposure::Exposure;
use crate::core::formats::band_folder::{band_files, read_band_folder};
use crate::core::formats::enmap::read_enmap;
use crate::core::formats::envi::{read_envi, EnviReport};
use crate::core::formats::hdf::read_hdf;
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

/// Prints what `info` knows of `path` beyond its bands, and returns its image (read once).
pub fn describe(path: &Path, options: &OpenOptions) -> Result<Opened> {
    let opened = |image| Opened { source: Source::Spectral(image), exposure: Exposure::NONE };
    if path.is_dir() {
        let folder = read_band_folder(path, &options.band_stack())?;
        println!("{}", order_line(&folder.order));
        return Ok(opened(folder.image));
    }
    if let Some(product) = enmap_product(path) {
        let enmap = read_enmap(path, &product, options.max_memory)?;
        println!("EnMAP {:?} metadata: {}", enmap.metadata.level, enmap.metadata_path.display());
        print_tiff_report(&enmap.report);
        return Ok(opened(enmap.image));
    }
    if format_of(path).is_some_and(|f| f.reader == Reader::Hdf) {
        let hdf = read_hdf(path, &options.hdf())?;
        println!("product: {} (dataset `{}`)", hdf.product.name(), hdf.dataset);
        print_tiff_report(&hdf.report);
        for note in &hdf.notes {
            println!("{note}");
        }
        return Ok(opened(hdf.image));
    }
    if format_of(path).is_some_and(|f| f.reader == Reader::MultibandTiff) {
        let tiff = read_multiband_tiff(path, &options.band_stack())?;
        print_tiff_report(&tiff.report);
        return Ok(opened(tiff.image));
    }
    let envi = read_envi(path, &options.envi())?;
    let size = std::fs::metadata(&envi.pair.data).map(|m| human_size(m.len())).unwrap_or_default();
    println!("ENVI header: {}", envi.pair.header.display());
    println!("data file: {} ({size})", envi.pair.data.display());
    for (field, value) in envi.header.summary() {
        println!("  {field}: {value}");
    }
    print_report(&envi.report);
    Ok(opened(envi.image))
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

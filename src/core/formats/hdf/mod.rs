//! The HDF5 products of imaging spectrometers (NetCDF4 files are HDF5 files): NASA EMIT L1B
//! radiance and L2A reflectance ([`emit`]), AVIRIS-3/5 L2A reflectance ([`aviris`]) and PRISMA
//! L2D reflectance ([`prisma`]). A file is known by what it holds, not by its name
//! ([`detect`]); each product's module says where its cube, band centres, widths, units,
//! fill value and scaling are ([`Layout`]), and [`cube`] reads any layout the same way, whole or
//! streamed ([`stream`]).

pub mod aviris;
pub mod cube;
pub mod emit;
pub mod file;
pub mod prisma;
pub mod stream;
pub mod units;

use std::path::{Path, PathBuf};

use thiserror::Error;

use self::file::H5;
use super::envi::BandsError;
use super::multiband_tiff::TiffReport;
use crate::core::fix::{Fix, OpenOption};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::image::{ImageError, SpectralImage};

pub use self::cube::{Axes, Layout, Values};

/// Why an HDF5 product could not be read; every variant names the file, and the dataset or
/// attribute where there is one.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum HdfError {
    /// The HDF5 library could not open the file (not HDF5, truncated, unreadable).
    #[error("{path}: cannot open as HDF5 (NetCDF4): {reason}")]
    Open { path: PathBuf, reason: String },
    /// An HDF5 file that holds none of the products spectone reads.
    #[error("{path}: an HDF5 file of no known layout (expected {}); its root holds {found}", Product::EXPECTED)]
    Unknown { path: PathBuf, found: String },
    /// A dataset, group or attribute the product's layout needs is missing.
    #[error("{path}: {object} is missing")]
    Missing { path: PathBuf, object: String },
    /// The HDF5 library could not read an object.
    #[error("{path}: cannot read `{object}`: {reason}")]
    Read { path: PathBuf, object: String, reason: String },
    /// A dataset has the wrong number of dimensions.
    #[error("{path}: dataset `{dataset}` has shape {shape:?}; expected {expected}")]
    Rank { path: PathBuf, dataset: String, shape: Vec<usize>, expected: &'static str },
    /// The cube's band axis and a per-band list differ in length.
    #[error("{path}: {list} has {found} values, but the cube `{cube}` has {bands} bands")]
    BandCount { path: PathBuf, list: String, found: usize, cube: String, bands: usize },
    /// A value was refused.
    #[error("{path}: {object}: {text} {reason}")]
    Value { path: PathBuf, object: String, text: String, reason: &'static str },
    /// A unit spectone does not know.
    #[error("{path}: {object}: unit `{unit}` is not {expected}")]
    Unit { path: PathBuf, object: String, unit: String, expected: &'static str },
    /// The bands' centres and widths do not make bins with a visible one.
    #[error("{path}: {reason}")]
    Bands { path: PathBuf, reason: BandsError },
    /// The image would take more memory than allowed.
    #[error("{path}: {memory}")]
    TooLarge { path: PathBuf, memory: OverMemoryLimit },
    /// The cube read does not make an image.
    #[error("{path}: {reason}")]
    Image { path: PathBuf, reason: ImageError },
}

impl HdfError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            HdfError::TooLarge { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            _ => None,
        }
    }
}

/// A product spectone reads from HDF5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// EMIT L1B at-sensor radiance (`EMIT_L1B_RAD_…nc`).
    EmitL1bRadiance,
    /// EMIT L2A surface reflectance (`EMIT_L2A_RFL_…nc`).
    EmitL2aReflectance,
    /// AVIRIS-3 or AVIRIS-5 L2A orthorectified reflectance (`…_RFL_ORT.nc`).
    AvirisReflectance,
    /// PRISMA L1 top-of-atmosphere radiance, its VNIR cube (`PRS_L1_STD_OFFL_…he5`).
    PrismaL1,
    /// PRISMA L2D geocoded surface reflectance, its VNIR cube (`PRS_L2D_STD_…he5`).
    PrismaL2d,
}

impl Product {
    /// What [`detect`] looks for, as its error says it.
    const EXPECTED: &'static str = "EMIT's `radiance` or `reflectance` beside `sensor_band_parameters/wavelengths`, \
         AVIRIS-3/5's `reflectance/reflectance`, or PRISMA's `HDFEOS/SWATHS/PRS_L1_HCO/Data Fields/VNIR_Cube` \
         (L1) or `HDFEOS/SWATHS/PRS_L2D_HCO/Data Fields/VNIR_Cube` (L2D)";

    /// Its name in `info`.
    pub fn name(self) -> &'static str {
        match self {
            Product::EmitL1bRadiance => "NASA EMIT L1B radiance",
            Product::EmitL2aReflectance => "NASA EMIT L2A reflectance",
            Product::AvirisReflectance => "AVIRIS-3/5 L2A orthorectified reflectance",
            Product::PrismaL1 => "PRISMA L1 radiance (VNIR cube)",
            Product::PrismaL2d => "PRISMA L2D reflectance (VNIR cube)",
        }
    }
}

/// How to read an HDF5 product.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HdfOptions {
    /// Refuse a read that would hold more than this many bytes.
    pub max_memory: u64,
    /// Show EMIT's orthorectified grid (through its GLT) instead of the sensor's.
    pub ortho: bool,
}

/// A read HDF5 product.
#[derive(Debug, Clone)]
pub struct HdfImage {
    /// Which product it is.
    pub product: Product,
    /// The dataset the cube came from.
    pub dataset: String,
    /// The visible bands as radiance (W·m⁻²·sr⁻¹·nm⁻¹) or reflectance.
    pub image: SpectralImage,
    /// Where the wavelengths, values and fill value came from.
    pub report: TiffReport,
    /// What else reading chose or left out (the grid, bad bands), one line each.
    pub notes: Vec<String>,
}

/// Which product the HDF5 file `file` holds, by the objects each product's layout has.
pub fn detect(file: &H5) -> Result<Product, HdfError> {
    if file.has(prisma::VNIR_CUBE) {
        return Ok(Product::PrismaL2d);
    }
    if file.has(prisma::L1_VNIR_CUBE) {
        return Ok(Product::PrismaL1);
    }
    if file.has(aviris::CUBE) {
        return Ok(Product::AvirisReflectance);
    }
    if file.has(emit::WAVELENGTHS) {
        if file.has(emit::RADIANCE) {
            return Ok(Product::EmitL1bRadiance);
        }
        if file.has(emit::REFLECTANCE) {
            return Ok(Product::EmitL2aReflectance);
        }
        return Err(HdfError::Missing {
            path: file.path().to_path_buf(),
            object: format!("EMIT's cube (dataset `{}` or `{}`)", emit::RADIANCE, emit::REFLECTANCE),
        });
    }
    Err(HdfError::Unknown { path: file.path().to_path_buf(), found: file.root_members() })
}

/// Reads the HDF5 product at `path`.
pub fn read_hdf(path: &Path, options: &HdfOptions) -> Result<HdfImage, HdfError> {
    let file = H5::open(path)?;
    let (product, layout) = product_layout(&file, options)?;
    cube::read(&file, product, layout, options.max_memory)
}

/// The product `file` holds and its layout, as `options` ask for it (EMIT's grid).
pub fn product_layout(file: &H5, options: &HdfOptions) -> Result<(Product, Layout), HdfError> {
    let product = detect(file)?;
    let layout = match product {
        Product::EmitL1bRadiance | Product::EmitL2aReflectance => emit::layout(file, product, options.ortho)?,
        Product::AvirisReflectance => aviris::layout(file)?,
        Product::PrismaL1 => prisma::layout(file, prisma::Level::L1)?,
        Product::PrismaL2d => prisma::layout(file, prisma::Level::L2d)?,
    };
    Ok((product, layout))
}

//! The file formats spectone reads and writes: OpenEXR, ENVI, NumPy, multi-band TIFF (and
//! GeoTIFF with GDAL's metadata), EnMAP products, the HDF5/NetCDF4 products of EMIT, AVIRIS-3/5 and
//! PRISMA, band folders and stacks, and the spectra CSV;
//! [`registry`] is the one table of them.

pub mod band_folder;
pub mod band_stack;
pub mod enmap;
pub mod envi;
pub mod exr;
pub mod gdal_metadata;
pub mod hdf;
pub mod memory_limit;
pub mod multiband_tiff;
pub mod npy;
pub mod npy_stream;
pub mod registry;
pub mod spectrum_csv;
pub mod tiff_stream;
pub mod xml_leaves;

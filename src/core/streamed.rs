//! A spectral cube that stays in its file: XYZ is integrated while the file is decoded, and a
//! pixel's or a region's spectrum is read on demand, so a file larger than memory can be shown.
//! Opened instead of the whole cube when the open options ask for it (`spectone xyz` and
//! `render` always; the viewer when the cube would not fit its memory budget).

use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use thiserror::Error;

use super::fix::{Fix, OpenOption};
use super::formats::band_stack::BandStackError;
use super::formats::exr::write::WriteOptions;
use super::formats::exr::{ExrError, ExrStream, LayoutProblem, XyzFileError};
use super::formats::hdf::stream::HdfStream;
use super::formats::hdf::HdfError;
use super::formats::npy::NpyError;
use super::formats::npy_stream::NpyStream;
use super::formats::tiff_stream::TiffStream;
use super::readable::{Bytes, OverMemoryLimit};
use super::spectral::bins::Bins;
use super::spectral::image::{Quantity, SpectralImage, XyzImage};
use super::spectral::xyz::RowKernel;

/// Why a streamed cube could not be read, or cannot do what was asked.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum StreamError {
    /// Reading the OpenEXR file failed (the message names the block).
    #[error(transparent)]
    Exr(ExrError),
    /// Reading the `.npy` file failed (the message names the rows).
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// Reading the HDF5 product failed (the message names the dataset).
    #[error(transparent)]
    Hdf(#[from] HdfError),
    /// Reading the GeoTIFF failed (the message names the strip or tile).
    #[error(transparent)]
    Tiff(#[from] BandStackError),
    /// The progress callback asked to stop.
    #[error("{0}: reading was cancelled")]
    Cancelled(PathBuf),
    /// The cube was left in its file because it does not fit, and this needs all of it.
    #[error(
        "{path}: {what} needs the whole cube in memory ({}), more than the limit of {}",
        Bytes(*.needed),
        Bytes(*.limit)
    )]
    NeedsWholeCube { path: PathBuf, what: &'static str, needed: u64, limit: u64 },
}

impl StreamError {
    /// The option that cures this error, if one does.
    pub fn fix(&self) -> Option<Fix> {
        match self {
            StreamError::Exr(e) => e.fix(),
            StreamError::Npy(e) => e.fix(),
            StreamError::Hdf(e) => e.fix(),
            StreamError::Tiff(e) => e.fix(),
            StreamError::NeedsWholeCube { .. } => Some(Fix::Open(OpenOption::MaxMemory)),
            StreamError::Cancelled(_) => None,
        }
    }
}

impl From<ExrError> for StreamError {
    fn from(error: ExrError) -> Self {
        match error {
            ExrError::Cancelled { path } => StreamError::Cancelled(path),
            other => StreamError::Exr(other),
        }
    }
}

/// A cube left in its file. Cloning shares the opened header.
#[derive(Debug, Clone)]
pub struct StreamedCube {
    file: Arc<StreamedFile>,
    /// The memory budget it was opened under (for [`StreamError::NeedsWholeCube`]).
    limit: u64,
}

/// The formats that stream.
#[derive(Debug)]
enum StreamedFile {
    Exr(Box<ExrStream>),
    Npy(NpyStream),
    Hdf(Box<HdfStream>),
    Tiff(Box<TiffStream>),
}

impl StreamedCube {
    /// A spectral OpenEXR left in its file, opened under the memory budget `limit`.
    pub fn exr(stream: ExrStream, limit: u64) -> Self {
        Self { file: Arc::new(StreamedFile::Exr(Box::new(stream))), limit }
    }

    /// A `.npy` cube left in its file, opened under the memory budget `limit`.
    pub fn npy(stream: NpyStream, limit: u64) -> Self {
        Self { file: Arc::new(StreamedFile::Npy(stream)), limit }
    }

    /// An HDF5 product's cube left in its file, opened under the memory budget `limit`.
    pub fn hdf(stream: HdfStream, limit: u64) -> Self {
        Self { file: Arc::new(StreamedFile::Hdf(Box::new(stream))), limit }
    }

    /// A GeoTIFF's cube left in its file, opened under the memory budget `limit`.
    pub fn tiff(stream: TiffStream, limit: u64) -> Self {
        Self { file: Arc::new(StreamedFile::Tiff(Box::new(stream))), limit }
    }

    /// The file.
    pub fn path(&self) -> &Path {
        match &*self.file {
            StreamedFile::Exr(s) => s.path(),
            StreamedFile::Npy(s) => s.path(),
            StreamedFile::Hdf(s) => s.path(),
            StreamedFile::Tiff(s) => s.path(),
        }
    }

    /// Width and height.
    pub fn size(&self) -> (usize, usize) {
        match &*self.file {
            StreamedFile::Exr(s) => s.size(),
            StreamedFile::Npy(s) => s.size(),
            StreamedFile::Hdf(s) => s.size(),
            StreamedFile::Tiff(s) => s.size(),
        }
    }

    /// The bins of the bands (of the diagonal, for a bispectral image).
    pub fn bins(&self) -> &Bins {
        match &*self.file {
            StreamedFile::Exr(s) => s.bins(),
            StreamedFile::Npy(s) => s.bins(),
            StreamedFile::Hdf(s) => s.bins(),
            StreamedFile::Tiff(s) => s.bins(),
        }
    }

    /// Radiance or reflectance (a `.npy` cube is radiance).
    pub fn quantity(&self) -> Quantity {
        match &*self.file {
            StreamedFile::Exr(s) => s.quantity(),
            StreamedFile::Npy(_) => Quantity::Radiance,
            StreamedFile::Hdf(s) => s.quantity(),
            StreamedFile::Tiff(s) => s.quantity(),
        }
    }

    /// The (λi, λo) band indices of a bispectral image's off-diagonal terms; `None` otherwise.
    pub fn entries(&self) -> Option<&[(usize, usize)]> {
        match &*self.file {
            StreamedFile::Exr(s) => s.entries(),
            StreamedFile::Npy(_) | StreamedFile::Hdf(_) | StreamedFile::Tiff(_) => None,
        }
    }

    /// Bytes streaming holds: the XYZ image and the blocks in flight.
    pub fn streaming_bytes(&self) -> u64 {
        match &*self.file {
            StreamedFile::Exr(s) => s.streaming_bytes(),
            StreamedFile::Npy(s) => s.streaming_bytes(),
            StreamedFile::Hdf(s) => s.streaming_bytes(),
            StreamedFile::Tiff(s) => s.streaming_bytes(),
        }
    }

    /// Refuses, with the figure, a job that holds `beside` bytes next to what streaming holds when
    /// the two exceed the budget the cube was opened under: `--max-memory` compared with what the
    /// job holds (issue 11 §2; `spectone render` holds its code values beside the XYZ image).
    pub fn check_budget_with(&self, beside: u64) -> Result<(), StreamError> {
        OverMemoryLimit::check(self.streaming_bytes().saturating_add(beside), self.limit).map_err(|memory| {
            let path = self.path().to_path_buf();
            match &*self.file {
                StreamedFile::Exr(_) => ExrError::TooLarge { path, memory }.into(),
                StreamedFile::Npy(_) => NpyError::TooLarge { path, memory }.into(),
                StreamedFile::Hdf(_) => HdfError::TooLarge { path, memory }.into(),
                StreamedFile::Tiff(_) => BandStackError::TooLarge { path, memory }.into(),
            }
        })
    }

    /// Bytes reading the whole cube would hold.
    pub fn whole_read_bytes(&self) -> u64 {
        match &*self.file {
            StreamedFile::Exr(s) => s.whole_read_bytes(),
            StreamedFile::Npy(s) => s.whole_read_bytes(),
            StreamedFile::Hdf(s) => s.whole_read_bytes(),
            StreamedFile::Tiff(s) => s.whole_read_bytes(),
        }
    }

    /// The error for a use that needs the whole cube (`what`, e.g. "the band view").
    pub fn needs_whole_cube(&self, what: &'static str) -> StreamError {
        StreamError::NeedsWholeCube {
            path: self.path().to_path_buf(),
            what,
            needed: self.whole_read_bytes(),
            limit: self.limit,
        }
    }

    /// XYZ of every pixel by `kernel`, reading the file once; `on_progress` gets the fraction
    /// read and may cancel.
    pub fn integrate<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<(XyzImage, K::Totals), StreamError> {
        match &*self.file {
            StreamedFile::Exr(s) => Ok(s.integrate(kernel, on_progress)?),
            StreamedFile::Npy(s) => {
                s.integrate(kernel, on_progress)?.ok_or_else(|| StreamError::Cancelled(s.path().to_path_buf()))
            }
            StreamedFile::Hdf(s) => {
                s.integrate(kernel, on_progress)?.ok_or_else(|| StreamError::Cancelled(s.path().to_path_buf()))
            }
            StreamedFile::Tiff(s) => {
                s.integrate(kernel, on_progress)?.ok_or_else(|| StreamError::Cancelled(s.path().to_path_buf()))
            }
        }
    }

    /// XYZ of every pixel by `kernel`, written to `path` as an XYZ EXR while the file is read,
    /// without the XYZ image ([`ExrStream::write_xyz`]), with the file's size and the kernel's
    /// totals; `None`, with nothing read or written, for a file that is not an EXR or an output
    /// compression that is not written that way.
    pub fn write_xyz<K: RowKernel>(
        &self,
        kernel: &K,
        path: &Path,
        options: WriteOptions,
    ) -> Result<Option<(u64, K::Totals)>, XyzFileError> {
        match &*self.file {
            StreamedFile::Exr(s) => s.write_xyz(kernel, path, options),
            StreamedFile::Npy(_) | StreamedFile::Hdf(_) | StreamedFile::Tiff(_) => Ok(None),
        }
    }

    /// The bands (the diagonal, for a bispectral image) of the pixels in `cols` × `rows`, read
    /// from the file: the region as a small cube of the same bins.
    pub fn region(&self, cols: Range<usize>, rows: Range<usize>) -> Result<SpectralImage, StreamError> {
        let (w, h) = (cols.len(), rows.len());
        let (values, stride) = match &*self.file {
            StreamedFile::Exr(s) => (s.read_region(cols, rows)?, s.values_per_pixel()),
            StreamedFile::Npy(s) => (s.read_region(cols, rows)?, s.bins().len()),
            StreamedFile::Hdf(s) => (s.read_region(cols, rows)?, s.bins().len()),
            StreamedFile::Tiff(s) => (s.read_region(cols, rows)?, s.bins().len()),
        };
        let bands = self.bins().len();
        let data: Vec<f32> = values.chunks_exact(stride).flat_map(|p| p[..bands].iter().copied()).collect();
        SpectralImage::new(w, h, self.bins().clone(), self.quantity(), data).map_err(|e| {
            StreamError::Exr(ExrError::Layout { path: self.path().to_path_buf(), reason: LayoutProblem::Image(e) })
        })
    }

    /// The bands of pixel (`col`, `row`), read from the file.
    pub fn pixel(&self, col: usize, row: usize) -> Result<Vec<f32>, StreamError> {
        Ok(self.region(col..col + 1, row..row + 1)?.data().to_vec())
    }
}

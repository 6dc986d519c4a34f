//! An HDF5 product's cube integrated block of rows by block from its file, never held whole:
//! each block is one hyperslab (every band of about [`GROUP_BYTES`] of rows), turned
//! into values by the whole read's own [`cube::calibrate_block`] and its rows integrated in
//! parallel, so both paths give the same bits. With `--ortho` the sensor grid's XYZ is streamed
//! and then placed on the GLT's grid (3 floats a pixel, where placing the cube would hold it
//! whole); a sensor pixel the GLT shows n times is integrated n times, so the sample report
//! counts what the whole read's orthorectified cube holds. Spectra are read on demand, one
//! hyperslab a region.

use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::cube::{self, Glt, Layout, Planned};
use super::file::H5;
use super::{product_layout, HdfError, HdfOptions};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::image::{Quantity, XyzImage};
use crate::core::spectral::xyz::RowKernel;

/// The HDF5 library's default chunk cache of an open dataset (`H5Pset_chunk_cache`'s
/// `rdcc_nbytes`, 1 MiB; HDF5 User's Guide, "Chunking in HDF5"), which streaming holds too.
const CHUNK_CACHE_BYTES: u64 = 1 << 20;

/// About this many bytes of the file's samples are read and integrated between two progress
/// reports (fewer under a low `--max-memory`): the block is held twice, as stored and as values,
/// so streaming holds about twice this beside the XYZ image, whatever the file's size.
const GROUP_BYTES: u64 = 8 << 20;

/// Pixels of the NaN row that stands for the GLT's grid pixels with no sensor pixel.
const EMPTY_ROW: usize = 1024;

/// An HDF5 product opened for streaming.
#[derive(Debug, Clone)]
pub struct HdfStream {
    path: PathBuf,
    layout: Layout,
    planned: Planned,
    /// The budget blocks are sized under.
    limit: u64,
}

/// Opens `path` and checks what [`super::read_hdf`] checks before it reads a sample: the
/// product, its layout, its band plan and, with `--ortho`, that every GLT index lies in the image.
pub fn open_hdf_stream(path: &Path, options: &HdfOptions) -> Result<HdfStream, HdfError> {
    let file = H5::open(path)?;
    let (_, layout) = product_layout(&file, options)?;
    let planned = cube::prepare(&file, &layout)?;
    if let Some(glt) = &layout.glt {
        for i in 0..glt.x.len() {
            cube::glt_pixel(&file, glt, i, planned.size)?;
        }
    }
    Ok(HdfStream { path: path.to_path_buf(), layout, planned, limit: options.max_memory })
}

impl HdfStream {
    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Width and height of the image shown: the GLT's grid with `--ortho`, else the sensor's.
    pub fn size(&self) -> (usize, usize) {
        self.layout.glt.as_ref().map_or(self.planned.size, |g| g.size)
    }

    /// The bins of the visible bands.
    pub fn bins(&self) -> &Bins {
        &self.planned.plan.bins
    }

    /// Radiance or reflectance.
    pub fn quantity(&self) -> Quantity {
        self.layout.values.quantity
    }

    /// Bytes reading the whole cube would hold (what [`super::read_hdf`] checks).
    pub fn whole_read_bytes(&self) -> u64 {
        cube::whole_read_bytes(&self.planned, &self.layout, self.limit)
    }

    /// Bytes [`Self::integrate`] holds: the sensor XYZ image, one block of samples as stored and
    /// as values, the chunk cache and, with a GLT, its tables, the grid's XYZ image and the count
    /// of each sensor pixel's uses.
    pub fn streaming_bytes(&self) -> u64 {
        let pixels = |(w, h): (usize, usize)| (w as u64).saturating_mul(h as u64);
        let sensor = pixels(self.planned.size);
        let kept = self.bins().len() as u64;
        let rows = self.rows_per_block() as u64;
        let row = cube::row_bytes(&self.planned.shape, self.layout.axes)
            .saturating_add((self.planned.size.0 as u64).saturating_mul(kept * 4));
        let glt = self.layout.glt.as_ref().map_or(0, |g| {
            let empty = (EMPTY_ROW as u64).saturating_mul(kept * 4 + 12);
            pixels(g.size).saturating_mul(16 + 12).saturating_add(sensor.saturating_mul(4)).saturating_add(empty)
        });
        sensor
            .saturating_mul(12)
            .saturating_add(rows.saturating_mul(row))
            .saturating_add(CHUNK_CACHE_BYTES)
            .saturating_add(glt)
    }

    fn rows_per_block(&self) -> usize {
        cube::rows_per_block(&self.planned, self.layout.axes, GROUP_BYTES, self.limit)
    }

    /// XYZ of every pixel shown by `kernel`, a block of rows at a time (rows in parallel);
    /// `on_progress` gets the fraction of rows done and may cancel (then `None`).
    pub fn integrate<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Option<(XyzImage, K::Totals)>, HdfError> {
        assert_eq!(kernel.values_per_pixel(), self.bins().len(), "kernel built for these bands");
        let file = H5::open(&self.path)?;
        let (uses, outside) = match &self.layout.glt {
            Some(glt) => self.uses(&file, glt).map(|(uses, outside)| (Some(uses), outside))?,
            None => (None, 0),
        };
        let (w, h) = self.planned.size;
        let mut sensor = vec![[0.0f32; 3]; w * h];
        let mut totals = K::Totals::default();
        let group = self.rows_per_block();
        for (g, out) in sensor.chunks_mut(w * group).enumerate() {
            let rows = g * group..g * group + out.len() / w;
            let values = self.values(&file, rows.clone(), 0..w)?;
            let part = out
                .par_chunks_mut(w)
                .zip(values.par_chunks(w * self.bins().len()))
                .enumerate()
                .map(|(r, (out, row))| {
                    let shown = uses.as_ref().map(|u| &u[(rows.start + r) * w..][..w]);
                    integrate_shown(kernel, row, out, shown)
                })
                .reduce(K::Totals::default, K::merge);
            totals = K::merge(totals, part);
            if on_progress((rows.end as f64 / h as f64).min(1.0)).is_break() {
                return Ok(None);
            }
        }
        let (size, xyz, totals) = match &self.layout.glt {
            None => (self.planned.size, sensor, totals),
            Some(glt) => {
                let (empty, empty_totals) = empty_pixels(kernel, outside);
                (glt.size, self.place(&file, glt, &sensor, empty)?, K::merge(totals, empty_totals))
            }
        };
        let xyz =
            XyzImage::new(size.0, size.1, xyz).map_err(|reason| HdfError::Image { path: self.path.clone(), reason })?;
        Ok(Some((xyz, totals)))
    }

    /// How many grid pixels of `glt` show each sensor pixel (row-major over the sensor image),
    /// and how many show none.
    fn uses(&self, file: &H5, glt: &Glt) -> Result<(Vec<u32>, usize), HdfError> {
        let (w, h) = self.planned.size;
        let mut uses = vec![0u32; w * h];
        let mut outside = 0;
        for i in 0..glt.x.len() {
            match cube::glt_pixel(file, glt, i, self.planned.size)? {
                Some((c, r)) => uses[r * w + c] = uses[r * w + c].saturating_add(1),
                None => outside += 1,
            }
        }
        Ok((uses, outside))
    }

    /// The sensor XYZ placed on the GLT's grid, `empty` where it shows no sensor pixel.
    fn place(&self, file: &H5, glt: &Glt, sensor: &[[f32; 3]], empty: [f32; 3]) -> Result<Vec<[f32; 3]>, HdfError> {
        (0..glt.x.len())
            .map(|i| {
                let from = cube::glt_pixel(file, glt, i, self.planned.size)?;
                Ok(from.map_or(empty, |(c, r)| sensor[r * self.planned.size.0 + c]))
            })
            .collect()
    }

    /// The values of `cols` × `rows` of the image shown, band-interleaved, row-major; refused
    /// when reading them would hold more than the budget.
    pub fn read_region(&self, cols: Range<usize>, rows: Range<usize>) -> Result<Vec<f32>, HdfError> {
        let (w, h) = self.size();
        if cols.start >= cols.end || rows.start >= rows.end || cols.end > w || rows.end > h {
            return Err(HdfError::Value {
                path: self.path.clone(),
                object: format!("dataset `{}`", self.layout.dataset),
                text: format!("region of columns {cols:?} and rows {rows:?}"),
                reason: "does not lie in the image",
            });
        }
        OverMemoryLimit::check(self.region_bytes(cols.len() * rows.len()), self.limit)
            .map_err(|memory| HdfError::TooLarge { path: self.path.clone(), memory })?;
        let file = H5::open(&self.path)?;
        match &self.layout.glt {
            None => self.values(&file, rows, cols),
            Some(glt) => self.ortho_region(&file, glt, cols, rows),
        }
    }

    /// Bytes reading `pixels` sensor pixels holds: their samples as stored and as values.
    fn region_bytes(&self, pixels: usize) -> u64 {
        let stored = cube::row_bytes(&self.planned.shape, self.layout.axes) / self.planned.size.0.max(1) as u64;
        (pixels as u64).saturating_mul(stored + self.bins().len() as u64 * 4)
    }

    /// A region of the GLT's grid, NaN where it shows no sensor pixel: the sensor pixels it shows
    /// read as one hyperslab, their bounding box, where that fits the budget, else one by one.
    fn ortho_region(&self, file: &H5, glt: &Glt, cols: Range<usize>, rows: Range<usize>) -> Result<Vec<f32>, HdfError> {
        let bands = self.bins().len();
        let mut shown = Vec::with_capacity(cols.len() * rows.len());
        for r in rows {
            for c in cols.clone() {
                shown.push(cube::glt_pixel(file, glt, r * glt.size.0 + c, self.planned.size)?);
            }
        }
        let mut out = vec![f32::NAN; shown.len() * bands];
        let (Some(c0), Some(c1), Some(r0), Some(r1)) = (
            shown.iter().flatten().map(|p| p.0).min(),
            shown.iter().flatten().map(|p| p.0).max(),
            shown.iter().flatten().map(|p| p.1).min(),
            shown.iter().flatten().map(|p| p.1).max(),
        ) else {
            return Ok(out);
        };
        let boxed = (c1 - c0 + 1).saturating_mul(r1 - r0 + 1);
        let values = if self.region_bytes(boxed) <= self.limit {
            Some(self.values(file, r0..r1 + 1, c0..c1 + 1)?)
        } else {
            None
        };
        for (pixel, from) in out.chunks_exact_mut(bands).zip(&shown) {
            let Some((c, r)) = *from else { continue };
            match &values {
                Some(values) => {
                    let at = ((r - r0) * (c1 - c0 + 1) + (c - c0)) * bands;
                    pixel.copy_from_slice(&values[at..at + bands]);
                }
                None => pixel.copy_from_slice(&self.values(file, r..r + 1, c..c + 1)?),
            }
        }
        Ok(out)
    }

    /// The values of sensor `cols` × `rows`: their hyperslab through [`cube::calibrate_block`].
    fn values(&self, file: &H5, rows: Range<usize>, cols: Range<usize>) -> Result<Vec<f32>, HdfError> {
        let (layout, bands) = (&self.layout, &self.planned.plan.file_bands);
        let raw = file.block(&layout.dataset, [layout.axes.rows, layout.axes.cols], rows.clone(), cols.clone())?;
        let dims = cube::block_dims(&self.planned.shape, layout.axes, rows.len(), cols.len());
        let mut out = vec![0.0f32; rows.len() * cols.len() * bands.len()];
        cube::calibrate_block(&raw, dims, layout, bands, &mut out);
        Ok(out)
    }
}

/// One row's XYZ by `kernel`; with `shown`, each pixel's totals counted as many times as the
/// GLT shows it (none for a pixel it never shows, whose XYZ is then left unused).
fn integrate_shown<K: RowKernel>(kernel: &K, pixels: &[f32], out: &mut [[f32; 3]], shown: Option<&[u32]>) -> K::Totals {
    let Some(shown) = shown else { return kernel.integrate_row(pixels, out) };
    let bands = kernel.values_per_pixel();
    let mut totals = K::Totals::default();
    let mut start = 0;
    while start < shown.len() {
        let n = shown[start];
        let end = start + shown[start..].iter().take_while(|&&u| u == n).count();
        let (run, xyz) = (&pixels[start * bands..end * bands], &mut out[start..end]);
        if n > 0 {
            totals = K::merge(totals, kernel.integrate_row(run, xyz));
        }
        let mut again = vec![[0.0f32; 3]; if n > 1 { end - start } else { 0 }];
        for _ in 1..n {
            totals = K::merge(totals, kernel.integrate_row(run, &mut again));
        }
        start = end;
    }
    totals
}

/// The XYZ and the totals of `count` NaN spectra by `kernel`: what the whole read's
/// orthorectified cube holds at the grid pixels that show no sensor pixel.
fn empty_pixels<K: RowKernel>(kernel: &K, count: usize) -> ([f32; 3], K::Totals) {
    let bands = kernel.values_per_pixel();
    let row = vec![f32::NAN; count.min(EMPTY_ROW) * bands];
    let mut xyz = vec![[0.0f32; 3]; count.min(EMPTY_ROW)];
    let mut totals = K::Totals::default();
    let mut left = count;
    while left > 0 {
        let n = left.min(EMPTY_ROW);
        totals = K::merge(totals, kernel.integrate_row(&row[..n * bands], &mut xyz[..n]));
        left -= n;
    }
    (xyz.first().copied().unwrap_or([f32::NAN; 3]), totals)
}

//! Any product's cube read the same way: the bands its [`Layout`] marks as used, planned by the
//! shared band plan (`envi::band_plan`, centre ± FWHM/2), read by blocks of rows (HDF5
//! hyperslabs, so only a block of the file's samples is held beside the cube), each sample
//! `raw·gain + offset` with the fill value made NaN; and, for EMIT's `--ortho`, placed on the
//! orthorectified grid by its geometry lookup table.

use super::file::H5;
use super::{HdfError, HdfImage, Product};
use crate::core::formats::envi::band_plan::{plan_bands, BandPlan};
use crate::core::formats::envi::units::WavelengthUnit;
use crate::core::formats::multiband_tiff::{calibrated, Calibration, TiffReport};
use crate::core::readable::OverMemoryLimit;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// At most this many bytes of the file's samples are read at once by a whole read (fewer under
/// a low `--max-memory`), beside the cube it fills.
const BLOCK_BYTES: u64 = 64 << 20;

/// Which axis of a 3-D cube dataset is which.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axes {
    /// The axis of image rows (top to bottom).
    pub rows: usize,
    /// The axis of image columns (left to right).
    pub cols: usize,
    /// The axis of bands.
    pub bands: usize,
}

/// What a stored sample means: value = raw·gain + offset, in spectone's unit of `quantity`
/// (W·m⁻²·sr⁻¹·nm⁻¹, or reflectance 0…1); raw samples equal to `fill` are not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Values {
    /// Per-sample gain (a unit's factor folded in).
    pub gain: f64,
    /// Per-sample offset, after the gain.
    pub offset: f64,
    /// The fill value of raw samples, if the product has one.
    pub fill: Option<f64>,
    /// Radiance or reflectance.
    pub quantity: Quantity,
}

/// An orthorectified grid given by a geometry lookup table: for each of its pixels the
/// 1-based column (`x`) and row (`y`) of the sensor pixel shown there, 0 where none is.
#[derive(Debug, Clone, PartialEq)]
pub struct Glt {
    /// Sensor columns, row-major over the grid.
    pub x: Vec<i64>,
    /// Sensor rows, row-major over the grid.
    pub y: Vec<i64>,
    /// The grid's width and height.
    pub size: (usize, usize),
    /// The datasets it came from, for messages.
    pub source: &'static str,
}

/// Where a product keeps its cube and what its bands and samples are.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The cube's dataset.
    pub dataset: String,
    /// Its axes.
    pub axes: Axes,
    /// The band centres in `unit`, in file order, and the object they came from.
    pub centres: (Vec<f64>, String),
    /// The band widths (FWHM) in `unit`, in file order, and their object.
    pub fwhm: (Vec<f64>, String),
    /// The unit of centres and widths.
    pub unit: WavelengthUnit,
    /// The file bands that hold data (good, used), in any order.
    pub used: Vec<usize>,
    /// What the samples mean.
    pub values: Values,
    /// `info`'s lines: wavelengths, scaling and where the fill value came from.
    pub report: TiffReport,
    /// Further lines for `info`.
    pub notes: Vec<String>,
    /// The orthorectified grid to show instead of the sensor's, if asked for.
    pub glt: Option<Glt>,
}

/// A layout checked against its cube: the dataset's shape, the band plan, and the sensor
/// image's width and height.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The dataset's shape, in its axis order.
    pub shape: Vec<usize>,
    /// The visible bands of the used ones, sorted by wavelength.
    pub plan: BandPlan,
    /// The sensor image's width and height.
    pub size: (usize, usize),
    /// Rows of one chunk of the dataset, if it is chunked.
    pub chunk_rows: Option<usize>,
}

/// Checks `layout`'s cube in `file` (three dimensions, one centre and width per band) and plans
/// its bands; what both the whole read and the streamed one start from.
pub fn prepare(file: &H5, layout: &Layout) -> Result<Planned, HdfError> {
    let shape = file.shape(&layout.dataset, 3, "a 3-D cube (rows, columns and bands)")?;
    let bands = shape[layout.axes.bands];
    for (list, name) in [(&layout.centres.0, &layout.centres.1), (&layout.fwhm.0, &layout.fwhm.1)] {
        if list.len() != bands {
            return Err(HdfError::BandCount {
                path: file.path().to_path_buf(),
                list: name.clone(),
                found: list.len(),
                cube: layout.dataset.clone(),
                bands,
            });
        }
    }
    let size = (shape[layout.axes.cols], shape[layout.axes.rows]);
    if size.0 == 0 || size.1 == 0 {
        return Err(HdfError::Value {
            path: file.path().to_path_buf(),
            object: format!("dataset `{}`", layout.dataset),
            text: format!("shape {shape:?}"),
            reason: "holds no pixels",
        });
    }
    let plan = plan(file, layout)?;
    let chunk_rows = file.chunk(&layout.dataset)?.and_then(|c| c.get(layout.axes.rows).copied());
    Ok(Planned { shape, plan, size, chunk_rows })
}

/// Reads the cube `layout` describes from `file`.
pub fn read(file: &H5, product: Product, mut layout: Layout, max_memory: u64) -> Result<HdfImage, HdfError> {
    let planned = prepare(file, &layout)?;
    let needed = whole_read_bytes(&planned, &layout, max_memory);
    OverMemoryLimit::check(needed, max_memory)
        .map_err(|memory| HdfError::TooLarge { path: file.path().to_path_buf(), memory })?;
    let (mut image, mut nodata_pixels) = read_cube(file, &layout, &planned, max_memory)?;
    if let Some(glt) = &layout.glt {
        let (ortho, outside) = orthorectify(file, &image, glt)?;
        nodata_pixels = ortho_nodata(&ortho, outside);
        layout.notes.push(format!(
            "grid: orthorectified by the GLT ({}): {}×{} pixels, {outside} with no sensor pixel (GLT index 0, not finite)",
            glt.source, glt.size.0, glt.size.1
        ));
        image = ortho;
    }
    layout.report.nodata_pixels = nodata_pixels;
    layout.report.invisible_bands = planned.plan.invisible;
    layout.report.overlapping_bands = planned.plan.overlapping;
    Ok(HdfImage { product, dataset: layout.dataset, image, report: layout.report, notes: layout.notes })
}

/// The visible bands of the used ones, sorted by wavelength; `file_bands` index the file.
fn plan(file: &H5, layout: &Layout) -> Result<BandPlan, HdfError> {
    let (centres, fwhm) = (&layout.centres.0, &layout.fwhm.0);
    let mut order = layout.used.clone();
    order.sort_by(|&a, &b| centres[a].total_cmp(&centres[b]));
    if !layout.unit.increases_with_wavelength() {
        order.reverse();
    }
    let sorted: Vec<f64> = order.iter().map(|&b| centres[b]).collect();
    let widths: Vec<f64> = order.iter().map(|&b| fwhm[b]).collect();
    let mut plan = plan_bands(&sorted, Some(&widths), layout.unit)
        .map_err(|reason| HdfError::Bands { path: file.path().to_path_buf(), reason })?;
    plan.file_bands = plan.file_bands.iter().map(|&i| order[i]).collect();
    Ok(plan)
}

/// Bytes of one row of the file's samples as f32 (every band, used or not: a hyperslab reads them all).
pub fn row_bytes(shape: &[usize], axes: Axes) -> u64 {
    (shape.iter().product::<usize>() / shape[axes.rows].max(1)) as u64 * 4
}

/// Rows read per block: `block_bytes` of samples, or an eighth of `limit` if less, at least
/// one and at most the image's; a whole number of chunks where one fits, so that no chunk is
/// decompressed twice (the library's chunk cache, 1 MiB by default, holds far less than a
/// block's row of chunks).
pub fn rows_per_block(planned: &Planned, axes: Axes, block_bytes: u64, limit: u64) -> usize {
    let rows = block_bytes.min(limit / 8) / row_bytes(&planned.shape, axes).max(1);
    let rows = usize::try_from(rows).unwrap_or(usize::MAX).clamp(1, planned.size.1.max(1));
    match planned.chunk_rows {
        Some(c) if c > 0 && rows >= c => rows - rows % c,
        _ => rows,
    }
}

/// Bytes a whole read under `limit` holds: the cube, a block of samples, the XYZ image and, with
/// a GLT, the orthorectified cube.
pub fn whole_read_bytes(planned: &Planned, layout: &Layout, limit: u64) -> u64 {
    let pixels = |(w, h): (usize, usize)| (w as u64).saturating_mul(h as u64);
    let sensor = pixels(planned.size);
    let block = (rows_per_block(planned, layout.axes, BLOCK_BYTES, limit) as u64)
        .saturating_mul(row_bytes(&planned.shape, layout.axes));
    let cube = |p: u64| p.saturating_mul(planned.plan.file_bands.len() as u64).saturating_mul(4);
    let ortho = layout.glt.as_ref().map_or(0, |g| pixels(g.size));
    cube(sensor).saturating_add(block).saturating_add(cube(ortho)).saturating_add(sensor.max(ortho).saturating_mul(12))
}

/// The planned bands of every pixel, block of rows by block; and the pixels with a fill sample.
fn read_cube(file: &H5, layout: &Layout, planned: &Planned, limit: u64) -> Result<(SpectralImage, usize), HdfError> {
    let (width, height) = planned.size;
    let kept = planned.plan.file_bands.len();
    let mut data = vec![0.0f32; width * height * kept];
    let mut nodata_pixels = 0;
    let rows_per_block = rows_per_block(planned, layout.axes, BLOCK_BYTES, limit);
    for start in (0..height).step_by(rows_per_block) {
        let rows = start..(start + rows_per_block).min(height);
        let raw = file.block(&layout.dataset, [layout.axes.rows, layout.axes.cols], rows.clone(), 0..width)?;
        let dims = block_dims(&planned.shape, layout.axes, rows.len(), width);
        let out = &mut data[start * width * kept..rows.end * width * kept];
        nodata_pixels += calibrate_block(&raw, dims, layout, &planned.plan.file_bands, out);
    }
    let image = SpectralImage::new(width, height, planned.plan.bins.clone(), layout.values.quantity, data)
        .map_err(|reason| HdfError::Image { path: file.path().to_path_buf(), reason })?;
    Ok((image, nodata_pixels))
}

/// The shape of a block of `rows` × `cols` pixels of a dataset of `shape`, in its axis order.
pub fn block_dims(shape: &[usize], axes: Axes, rows: usize, cols: usize) -> [usize; 3] {
    let mut dims = [shape[0], shape[1], shape[2]];
    dims[axes.rows] = rows;
    dims[axes.cols] = cols;
    dims
}

/// One block's samples (`raw`, of shape `dims` in the dataset's axis order) into band-interleaved
/// values in `out`, row-major over the block's pixels: `raw·gain + offset`, a fill sample NaN
/// (`multiband_tiff::calibrated`, the calibrated TIFFs' rule too).
/// Returns how many of its pixels had a fill sample in a kept band. The one conversion of the
/// file's samples: the whole read and the streamed one both call it, so they give the same bits.
pub fn calibrate_block(raw: &[f32], dims: [usize; 3], layout: &Layout, file_bands: &[usize], out: &mut [f32]) -> usize {
    let stride = |axis: usize| dims[axis + 1..].iter().product::<usize>();
    let (row_stride, col_stride, band_stride) =
        (stride(layout.axes.rows), stride(layout.axes.cols), stride(layout.axes.bands));
    let Values { gain, offset, fill, .. } = layout.values;
    let fill = fill.map(|f| f as f32);
    let width = dims[layout.axes.cols];
    let kept = file_bands.len();
    let mut nodata_pixels = 0;
    for (p, pixel) in out.chunks_exact_mut(kept).enumerate() {
        let base = (p / width) * row_stride + (p % width) * col_stride;
        let mut filled = false;
        for (v, &b) in pixel.iter_mut().zip(file_bands) {
            let value = calibrated(raw[base + b * band_stride], fill, Calibration { gain, offset }, 1.0);
            filled |= value.is_none();
            *v = value.unwrap_or(f32::NAN);
        }
        nodata_pixels += usize::from(filled);
    }
    nodata_pixels
}

/// The sensor pixel (column, row) the GLT shows at its grid pixel `i` (ENVI's GLT convention,
/// which EMIT follows: 1-based sensor column and row, 0 = no pixel, a negative index a
/// neighbour's pixel repeated, so its magnitude is used); `None` for no pixel, an error for one
/// outside the `sensor` image's width and height.
pub fn glt_pixel(file: &H5, glt: &Glt, i: usize, sensor: (usize, usize)) -> Result<Option<(usize, usize)>, HdfError> {
    let (x, y) = (glt.x[i].unsigned_abs(), glt.y[i].unsigned_abs());
    if x == 0 || y == 0 {
        return Ok(None);
    }
    let from = usize::try_from(x - 1).ok().zip(usize::try_from(y - 1).ok());
    match from {
        Some((c, r)) if c < sensor.0 && r < sensor.1 => Ok(Some((c, r))),
        _ => Err(HdfError::Value {
            path: file.path().to_path_buf(),
            object: format!("GLT ({})", glt.source),
            text: format!("sensor pixel ({x}, {y}) at grid pixel ({}, {})", i % glt.size.0, i / glt.size.0),
            reason: "lies outside the sensor image",
        }),
    }
}

/// The sensor image placed on the GLT's grid ([`glt_pixel`]); and how many grid pixels show none.
fn orthorectify(file: &H5, sensor: &SpectralImage, glt: &Glt) -> Result<(SpectralImage, usize), HdfError> {
    let bands = sensor.bins().len();
    let (width, height) = glt.size;
    let mut data = vec![f32::NAN; width * height * bands];
    let mut outside = 0;
    for (i, pixel) in data.chunks_exact_mut(bands).enumerate() {
        // `glt_pixel` checked that (c, r) lies in the image, so `pixel` finds it.
        match glt_pixel(file, glt, i, (sensor.width(), sensor.height()))?.and_then(|(c, r)| sensor.pixel(c, r)) {
            None => outside += 1,
            Some(spectrum) => pixel.copy_from_slice(spectrum),
        }
    }
    let image = SpectralImage::new(width, height, sensor.bins().clone(), sensor.quantity(), data)
        .map_err(|reason| HdfError::Image { path: file.path().to_path_buf(), reason })?;
    Ok((image, outside))
}

/// The grid pixels showing a sensor pixel with a NaN sample (a fill value), beside those showing
/// none (`outside`), which are counted in their own line.
fn ortho_nodata(ortho: &SpectralImage, outside: usize) -> usize {
    let bands = ortho.bins().len();
    let empty = ortho.data().chunks_exact(bands).filter(|p| p.iter().any(|v| v.is_nan())).count();
    empty - outside
}

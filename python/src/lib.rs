//! The `spectone` Python module's native part (`spectone._spectone`): thin PyO3 wrappers around
//! the root crate's core, so every formula (bin weights, tone map, gamut, transfer) is the one
//! the command line uses. Long work runs with the GIL released; errors carry the command line's
//! messages, as `OSError` when a file could not be read and `ValueError` otherwise.

use std::cell::RefCell;
use std::error::Error as StdError;
use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

use spectone::core::colour::adaptation::{adapt_image, Adaptation, Cat};
use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::dichromacy::DichromacyModel;
use spectone::core::colour::exposure::Exposure;
use spectone::core::colour::tonemap::{AutoK, ToneK};
use spectone::core::colour::vision::Vision;
use spectone::core::colour::white_balance::{SourceWhite, WhiteBalance, WhiteFrom};
use spectone::core::formats::memory_limit::default_max_memory;
use spectone::core::input::{Input, SEED_WORD};
use spectone::core::pipeline::{compute_xyz, Pipeline, XyzOptions};
use spectone::core::render::display::{render, DisplaySettings, EXPORT_INVALID};
use spectone::core::source::{OpenOptions, Source};
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::image::{Quantity, SpectralImage, XyzImage};

/// The message of `error` and its causes, joined by ": " as the command line prints them, raised
/// as `OSError` if any cause is an I/O error and `ValueError` otherwise.
fn py_error(error: &(dyn StdError + 'static)) -> PyErr {
    let mut message = error.to_string();
    let mut io = error.downcast_ref::<std::io::Error>().is_some();
    let mut cause = error.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !message.ends_with(&text) {
            message = format!("{message}: {text}");
        }
        io |= c.downcast_ref::<std::io::Error>().is_some();
        cause = c.source();
    }
    if io {
        PyOSError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

thread_local! {
    /// The pool a calling thread's `threads = n` work runs on, kept for its next call (Dask's
    /// worker threads call once a block).
    static POOL: RefCell<Option<(usize, rayon::ThreadPool)>> = const { RefCell::new(None) };
}

/// Runs `work` with the GIL released: on rayon's pool of every core when `threads` is `None`,
/// else on a pool of that many threads of this calling thread's own, so that callers who run
/// many calls at once (Dask's threads or processes) use one core each instead of sharing one
/// pool of every core between them.
fn detached<T: Send>(py: Python<'_>, threads: Option<usize>, work: impl FnOnce() -> PyResult<T> + Send) -> PyResult<T> {
    let Some(n) = threads else { return py.detach(work) };
    if n == 0 {
        return Err(value_error("threads must be at least 1, got 0"));
    }
    py.detach(move || {
        POOL.with_borrow_mut(|kept| {
            let pool = match kept.take() {
                Some((size, pool)) if size == n => pool,
                _ => rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| py_error(&e))?,
            };
            let (_, pool) = kept.insert((n, pool));
            pool.install(work)
        })
    })
}

/// The options that decide XYZ, from the command line's strings; `vision` is `--vision`'s text
/// (`"deutan:0.6"`) and `vision_model` `--vision-model`'s.
fn xyz_options(
    observer: &str,
    illuminant: &str,
    method: &str,
    vision: Option<&str>,
    vision_model: &str,
) -> PyResult<XyzOptions> {
    let model: DichromacyModel = vision_model.parse().map_err(value_error)?;
    let vision = match vision {
        Some(text) => Some(Vision { model, ..text.parse::<Vision>().map_err(value_error)? }),
        None => None,
    };
    Ok(XyzOptions {
        observer: observer.parse().map_err(value_error)?,
        illuminant: illuminant.parse().map_err(value_error)?,
        method: method.parse().map_err(value_error)?,
        vision,
    })
}

/// The values of `xyz` in row-major order, with its height and width: made with the GIL
/// released (a whole image's copy, which would otherwise serialise Dask's threads).
fn xyz_values(xyz: &XyzImage) -> (Vec<f32>, [usize; 2]) {
    (xyz.data().iter().flatten().copied().collect(), [xyz.height(), xyz.width()])
}

/// An (H, W, 3) float32 array of the values [`xyz_values`] gave, taking them without a copy.
fn xyz_array<'py>(py: Python<'py>, (flat, [h, w]): (Vec<f32>, [usize; 2])) -> PyResult<Bound<'py, PyArray3<f32>>> {
    PyArray1::from_vec(py, flat).reshape([h, w, 3])
}

/// An opened image: a spectral cube, a colour image, or the seed scene.
#[pyclass(frozen, module = "spectone")]
struct Image {
    source: Arc<Source>,
}

#[pymethods]
impl Image {
    /// (height, width, bands); bands is 0 for a colour image or the seed scene.
    #[getter]
    fn shape(&self) -> (usize, usize, usize) {
        let (w, h) = self.source.size();
        let bands = match &*self.source {
            Source::Spectral(s) => s.bins().len(),
            Source::Bispectral(b) => b.diagonal().bins().len(),
            Source::Streamed(s) => s.bins().len(),
            _ => 0,
        };
        (h, w, bands)
    }

    /// The bands' bins as (lo, hi) nm, shortest first (empty when not spectral).
    #[getter]
    fn bins(&self) -> Vec<(f64, f64)> {
        let bins = match &*self.source {
            Source::Spectral(s) => s.bins().as_slice(),
            Source::Bispectral(b) => b.diagonal().bins().as_slice(),
            Source::Streamed(s) => s.bins().as_slice(),
            _ => &[],
        };
        bins.iter().map(|b| (b.lo(), b.hi())).collect()
    }

    /// "radiance", "reflectance", "bispectral", "colour" or "seed".
    #[getter]
    fn quantity(&self) -> &'static str {
        match &*self.source {
            Source::Spectral(s) => s.quantity().id(),
            Source::Bispectral(_) => "bispectral",
            Source::Colour(_) => "colour",
            Source::Seed(_) => SEED_WORD,
            Source::Streamed(s) if s.entries().is_some() => "bispectral",
            Source::Streamed(s) => s.quantity().id(),
        }
    }

    /// CIE XYZ as float32 (H, W, 3), by exact bin integration unless `method` says otherwise.
    /// `vision` sees it as a colour-deficient observer (`"deutan"`, `"protan:0.6"`, as
    /// `--vision`), `vision_model` picks the dichromat's model (`"brettel"` or `"vienot"`).
    #[pyo3(signature = (observer = "1931", illuminant = "d65", method = "exact", vision = None, vision_model = "brettel"))]
    fn xyz<'py>(
        &self,
        py: Python<'py>,
        observer: &str,
        illuminant: &str,
        method: &str,
        vision: Option<&str>,
        vision_model: &str,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let options = xyz_options(observer, illuminant, method, vision, vision_model)?;
        let source = Arc::clone(&self.source);
        let values = py.detach(move || compute_xyz(&source, &options).map(|stage| xyz_values(&stage.xyz)));
        xyz_array(py, values.map_err(|e| py_error(&e))?)
    }
}

/// Opens any input spectone reads (`"seed"` is the built-in scene); `ortho` shows an EMIT
/// product on its orthorectified grid (`--ortho`).
#[pyfunction]
#[pyo3(signature = (path, wavelengths = None, quantity = None, units_scale = None, layer = None, max_memory = None, ortho = false))]
#[expect(clippy::too_many_arguments, reason = "one Rust argument per Python keyword argument")]
fn open(
    py: Python<'_>,
    path: PathBuf,
    wavelengths: Option<Vec<f64>>,
    quantity: Option<&str>,
    units_scale: Option<f64>,
    layer: Option<String>,
    max_memory: Option<u64>,
    ortho: bool,
) -> PyResult<Image> {
    let input = if Input::names_seed(&path) {
        Input::default()
    } else {
        let mut options = OpenOptions { wavelengths, units_scale, ..OpenOptions::default() };
        options.quantity = quantity.map(str::parse::<Quantity>).transpose().map_err(value_error)?;
        options.layer = layer;
        options.max_memory = max_memory.unwrap_or_else(default_max_memory);
        options.ortho = ortho;
        Input::File { path, options }
    };
    let (source, _) = py.detach(move || Pipeline::new().source(&input)).map_err(|e| py_error(&e))?;
    Ok(Image { source })
}

/// XYZ of a NumPy cube: float32 (H, W, B) band densities and B (lo, hi) bins in nm.
#[pyfunction]
#[expect(clippy::too_many_arguments, reason = "one Rust argument per Python keyword argument")]
#[pyo3(signature = (cube, bins, quantity = "radiance", observer = "1931", illuminant = "d65", method = "exact", vision = None, vision_model = "brettel", threads = None))]
fn xyz_from_cube<'py>(
    py: Python<'py>,
    cube: PyReadonlyArray3<'py, f32>,
    bins: Vec<(f64, f64)>,
    quantity: &str,
    observer: &str,
    illuminant: &str,
    method: &str,
    vision: Option<&str>,
    vision_model: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let [h, w, _] = <[usize; 3]>::try_from(cube.shape()).map_err(|_| value_error("cube must be (H, W, B)"))?;
    let data = c_order(&cube, "cube")?;
    let bins = Bins::from_limits(bins).map_err(|e| py_error(&e))?;
    let quantity = quantity.parse::<Quantity>().map_err(value_error)?;
    let options = xyz_options(observer, illuminant, method, vision, vision_model)?;
    // The cube's copy and the result's are made with the GIL released, like the integration.
    let values = detached(py, threads, move || {
        let image = SpectralImage::new(w, h, bins, quantity, data.to_vec()).map_err(|e| py_error(&e))?;
        let stage = compute_xyz(&Source::Spectral(image), &options).map_err(|e| py_error(&e))?;
        Ok(xyz_values(&stage.xyz))
    })?;
    xyz_array(py, values)
}

/// The values of `array` in row-major order: rust-numpy's `as_slice` also takes a Fortran-order
/// array, whose slice is column-major, so C order is checked here.
fn c_order<'a>(array: &'a PyReadonlyArray3<'_, f32>, name: &str) -> PyResult<&'a [f32]> {
    let refused = || value_error(format!("{name} must be a C-contiguous, aligned float32 array"));
    if !array.is_c_contiguous() {
        return Err(refused());
    }
    array.as_slice().map_err(|_| refused())
}

/// A float32 (H, W, 3) array's values, checked and borrowed: [`XyzValues::image`] copies them,
/// with the GIL released.
struct XyzValues<'a> {
    width: usize,
    height: usize,
    flat: &'a [f32],
}

impl<'a> XyzValues<'a> {
    fn of(xyz: &'a PyReadonlyArray3<'_, f32>) -> PyResult<Self> {
        let [h, w, c] = <[usize; 3]>::try_from(xyz.shape()).map_err(|_| value_error("xyz must be (H, W, 3)"))?;
        if c != 3 {
            return Err(value_error(format!("xyz must be (H, W, 3), got {c} channels")));
        }
        Ok(Self { width: w, height: h, flat: c_order(xyz, "xyz")? })
    }

    fn image(&self) -> PyResult<XyzImage> {
        let pixels = self.flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        XyzImage::new(self.width, self.height, pixels).map_err(|e| py_error(&e))
    }
}

/// The k `--k auto` renders `image` with at `exposure` (the pipeline's rule, `Exposure::unscale_auto`),
/// printing the command line's notice when the image is black.
fn chosen_auto_k(image: &XyzImage, key: f64, exposure: Exposure) -> PyResult<ToneK> {
    let chosen = exposure.unscale_auto(AutoK::of(image, key).map_err(|e| py_error(&e))?);
    if let Some(notice) = chosen.notice() {
        eprintln!("spectone: {notice}");
    }
    Ok(chosen.k)
}

/// The k that `display(xyz, k=None, key=key, exposure=exposure)` chooses, as a number: computed
/// once on a whole image, it renders any part of it as the whole image renders there.
#[pyfunction]
#[pyo3(signature = (xyz, key = 0.18, exposure = 0.0))]
fn auto_k(py: Python<'_>, xyz: PyReadonlyArray3<'_, f32>, key: f64, exposure: f64) -> PyResult<f64> {
    let values = XyzValues::of(&xyz)?;
    let exposure = Exposure::new(exposure).map_err(|e| py_error(&e))?;
    py.detach(move || chosen_auto_k(&values.image()?, key, exposure)).map(ToneK::get)
}

/// The chromaticity (x, y) of the white `white_balance` names, for `observer`: an illuminant's
/// or an x,y as it is; a pixel or region (`"COL,ROW"`, `"COL,ROW,COL,ROW"`) takes `pixels`, the
/// XYZ of exactly those pixels. As `"x,y"`, it balances any part of an image as it balances the
/// whole (`spectone.dask.display`).
#[pyfunction]
#[pyo3(signature = (white_balance, observer = "1931", pixels = None))]
fn white_point(white_balance: &str, observer: &str, pixels: Option<PyReadonlyArray3<'_, f32>>) -> PyResult<(f64, f64)> {
    let observer: Observer = observer.parse().map_err(value_error)?;
    let balance: WhiteBalance = white_balance.parse().map_err(value_error)?;
    let white = match balance.for_observer(observer).map_err(|e| py_error(&e))? {
        WhiteFrom::Xy(xy) => SourceWhite::new(xy, observer).map_err(|e| py_error(&e))?,
        WhiteFrom::Pixels { from, to } => {
            let pixels = pixels.ok_or_else(|| {
                value_error(format!(
                    "white balance `{white_balance}` takes its white from pixels: give their XYZ, pixels=xyz[{}:{}, {}:{}]",
                    from.1,
                    to.1.saturating_add(1),
                    from.0,
                    to.0.saturating_add(1)
                ))
            })?;
            white_of_pixels(white_balance, from, to, &XyzValues::of(&pixels)?.image()?, observer)?
        }
    };
    Ok((white.xy[0], white.xy[1]))
}

/// The white of `pixels`, the XYZ of the pixels `from`–`to` (column, row) of an image.
fn white_of_pixels(
    given: &str,
    from: (usize, usize),
    to: (usize, usize),
    pixels: &XyzImage,
    observer: Observer,
) -> PyResult<SourceWhite> {
    let count = |first: usize, last: usize| last.checked_sub(first).and_then(|d| d.checked_add(1));
    let (Some(w), Some(h)) = (count(from.0, to.0), count(from.1, to.1)) else {
        return Err(value_error(format!("white balance `{given}`: no region of pixels lies between its corners (the second is left of or above the first, or too far)")));
    };
    if (pixels.width(), pixels.height()) != (w, h) {
        return Err(value_error(format!(
            "white balance `{given}` names {w} × {h} pixels; pixels has {} × {}",
            pixels.width(),
            pixels.height()
        )));
    }
    WhiteFrom::Pixels { from: (0, 0), to: (w - 1, h - 1) }.source_white(pixels, observer).map_err(|e| py_error(&e))
}

/// 8-bit display RGB (H, W, 3) of float32 XYZ (H, W, 3), as `spectone render` writes it. With
/// `white_balance` (an illuminant such as `"a"`, `"x,y"`, `"COL,ROW"` or `"COL,ROW,COL,ROW"`)
/// the XYZ is first adapted by `adapt` from that white to the primaries' white; an illuminant's
/// white is taken for `observer`.
#[pyfunction]
#[expect(clippy::too_many_arguments, reason = "one Rust argument per Python keyword argument")]
#[pyo3(signature = (xyz, k = None, gamut = "clamp", primaries = "seed", transfer = "linear", exposure = 0.0, key = 0.18, adapt = "bradford", white_balance = None, observer = "1931", threads = None))]
fn display<'py>(
    py: Python<'py>,
    xyz: PyReadonlyArray3<'py, f32>,
    k: Option<f64>,
    gamut: &str,
    primaries: &str,
    transfer: &str,
    exposure: f64,
    key: f64,
    adapt: &str,
    white_balance: Option<&str>,
    observer: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let values = XyzValues::of(&xyz)?;
    let (h, w) = (values.height, values.width);
    let exposure = Exposure::new(exposure).map_err(|e| py_error(&e))?;
    let (gamut, primaries, transfer): (_, Primaries, _) = (
        gamut.parse().map_err(value_error)?,
        primaries.parse().map_err(value_error)?,
        transfer.parse().map_err(value_error)?,
    );
    let cat: Cat = adapt.parse().map_err(value_error)?;
    let observer: Observer = observer.parse().map_err(value_error)?;
    let balance: Option<WhiteBalance> = white_balance.map(str::parse).transpose().map_err(value_error)?;
    let codes = detached(py, threads, move || -> PyResult<Vec<u8>> {
        let image = values.image()?;
        let k = match k {
            Some(k) => ToneK::new(k).map_err(|e| py_error(&e))?,
            None => chosen_auto_k(&image, key, exposure)?,
        };
        // Auto k of the XYZ as given, as the pipeline keys it; then the adaptation.
        let source_white = balance.map(|b| b.source_white(&image, observer)).transpose().map_err(|e| py_error(&e))?;
        let adaptation = Adaptation { cat, white_balance: None, source_white };
        let image = match adaptation.matrix_to(&primaries.space()) {
            Some(matrix) => adapt_image(&image, &matrix),
            None => image,
        };
        let settings = DisplaySettings { k, exposure, primaries, gamut, transfer, adaptation: Adaptation::NONE };
        let (shown, _) = render(&image, &settings);
        Ok(shown.to_rgb8(EXPORT_INVALID))
    })?;
    PyArray1::from_vec(py, codes).reshape([h, w, 3])
}

#[pymodule]
fn _spectone(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Image>()?;
    m.add_function(wrap_pyfunction!(open, m)?)?;
    m.add_function(wrap_pyfunction!(xyz_from_cube, m)?)?;
    m.add_function(wrap_pyfunction!(display, m)?)?;
    m.add_function(wrap_pyfunction!(auto_k, m)?)?;
    m.add_function(wrap_pyfunction!(white_point, m)?)?;
    Ok(())
}

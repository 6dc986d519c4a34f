//! `spectone info`: describe an input file (header, layout, bands, attributes, statistics), and
//! the file-reading options every subcommand shares (`--layer`, `--max-memory`, `--wavelengths`).

use anyhow::Result;
use clap::Args;

use super::{band_formats, human_size, InputArgs};
use crate::core::fix::OpenOption;
use crate::core::formats::exr::{read_exr, ExrContent, ExrImage};
use crate::core::formats::memory_limit::default_max_memory;
use crate::core::formats::npy::parse_wavelengths;
use crate::core::formats::registry::{format_of, Reader};
use crate::core::input::Input;
use crate::core::pipeline::Pipeline;
use crate::core::source::{CubeHolding, OpenOptions, Opened, Source};
use crate::core::spectral::image::{Quantity, SpectralImage};

/// How input files are read.
#[derive(Debug, Clone, Args)]
pub struct FileArgs {
    /// Spectral layer (channel prefix or part name) of an EXR with several.
    #[arg(long = OpenOption::Layer.name())]
    pub layer: Option<String>,
    /// Refuse inputs that would need more memory than this (bytes, or with K/M/G suffix);
    /// default: half of the physical memory.
    #[arg(long = OpenOption::MaxMemory.name(), value_parser = super::parse::memory)]
    pub max_memory: Option<u64>,
    /// Band centres in nm of a .npy cube, TIFF or band folder (overrides an ENVI header's):
    /// start:stop:step (e.g. 400:700:10) or a list 450,550,650.
    #[arg(long = OpenOption::Wavelengths.name(), value_parser = parse_wavelengths)]
    pub wavelengths: Option<BandCentres>,
    /// What ENVI, TIFF and band-folder values are: radiance or reflectance (default: the ENVI
    /// header's, else radiance).
    #[arg(long = OpenOption::Quantity.name())]
    pub quantity: Option<Quantity>,
    /// Factor from an ENVI image's values to W·m⁻²·sr⁻¹·nm⁻¹, for `data units` spectone does not
    /// know (or to override them).
    #[arg(long = OpenOption::UnitsScale.name(), value_name = "F", value_parser = parse_units_scale)]
    pub units_scale: Option<f64>,
    /// Show an EMIT product on its orthorectified grid (its geometry lookup table) instead of the
    /// sensor's.
    #[arg(long = OpenOption::Ortho.name())]
    pub ortho: bool,
}

/// Band centres in nm. A named alias, because clap's derive would read a literal `Vec<f64>` as
/// "one f64 per occurrence" instead of one parsed list.
pub type BandCentres = Vec<f64>;

impl FileArgs {
    /// The core's options.
    pub fn open_options(&self) -> OpenOptions {
        OpenOptions {
            max_memory: self.max_memory.unwrap_or_else(default_max_memory),
            layer: self.layer.clone(),
            wavelengths: self.wavelengths.clone(),
            quantity: self.quantity,
            units_scale: self.units_scale,
            holding: CubeHolding::Whole,
            ortho: self.ortho,
        }
    }
}

fn parse_units_scale(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && *v > 0.0)
        .ok_or_else(|| format!("`{s}` is not a positive factor"))
}

/// Arguments of `spectone info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    #[command(flatten)]
    input: InputArgs,
}

/// Runs `spectone info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    let input = args.input.input();
    let mut pipeline = Pipeline::new();
    let source = match &input {
        // The header is printed from the same read that gives the image, so it is read once.
        Input::File { path, options } if format_of(path).is_some_and(|f| f.reader == Reader::Exr) => {
            let image = read_exr(path, &options.exr())?;
            print_exr_header(&image);
            print_stokes(&image.content);
            pipeline.adopt(input.clone(), Opened::from_exr(path, image)?);
            pipeline.source(&input)?.0
        }
        Input::File { path, options } if band_formats::describes(path) => {
            let read = band_formats::read(path, options)?;
            read.print();
            pipeline.adopt(input.clone(), read.opened);
            pipeline.source(&input)?.0
        }
        _ => pipeline.source(&input)?.0,
    };
    println!("input: {input}");
    if let Input::File { path, .. } = &input {
        if let Some(format) = format_of(path) {
            let flags: Vec<String> = format.options.iter().map(|o| format!("--{}", o.name())).collect();
            println!("format: {} (reads {})", format.name, flags.join(", "));
        }
    }
    match &*source {
        Source::Spectral(image) => print_bands(image, "bands"),
        Source::Bispectral(image) => {
            print_bands(image.diagonal(), "diagonal (reflectance)");
            println!("fluorescence: {} off-diagonal (λi → λo) terms", image.entries().len());
        }
        Source::Colour(_) => println!("colour image: no spectral bands"),
        Source::Seed(_) => println!("built-in seed scene (closed form, no bands)"),
        Source::Streamed(cube) => println!("{} bands, left in the file (streamed)", cube.bins().len()),
    }
    let xyz = pipeline.xyz(&input, &args.input.xyz_options())?;
    for stage in &xyz.stages {
        println!("stage: {} — {:.2} ms", stage.stage, stage.duration.as_secs_f64() * 1e3);
    }
    for skipped in &xyz.skipped {
        println!("skipped: {skipped}");
    }
    let ys: Vec<f32> = xyz.xyz.data().iter().map(|p| p[1]).collect();
    println!("Y: {}", Stats::of(&ys));
    if xyz.report.nonfinite_pixels > 0 || xyz.report.negative_samples > 0 {
        println!(
            "warning: {} pixels with NaN/Inf samples (shown black), {} negative samples (kept)",
            xyz.report.nonfinite_pixels, xyz.report.negative_samples
        );
    }
    Ok(())
}

/// The polarisation components of an emissive file, which the colour stages do not use.
fn print_stokes(content: &ExrContent) {
    if let ExrContent::Emissive { stokes, .. } = content {
        for (component, cube) in stokes {
            println!("Stokes S{component}: {}", Stats::of(cube.data()));
        }
    }
}

fn print_exr_header(image: &ExrImage) {
    let i = &image.info;
    let size = std::fs::metadata(&i.path).map(|m| human_size(m.len())).unwrap_or_default();
    println!("file: {} ({size})", i.path.display());
    println!("display window: {}", i.display_window);
    println!("data window: {}", i.data_window);
    println!("parts: {}; {}; compression {}", i.parts, if i.tiled { "tiled" } else { "scanline" }, i.compression);
    println!("layout: {}", i.kind);
    if i.layers.len() > 1 || !i.layer.is_empty() {
        println!(
            "layer: `{}` (of {})",
            i.layer,
            i.layers.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ")
        );
    }
    if !i.units.is_empty() {
        println!("band units: {}", i.units.join(", "));
    }
    println!("pixel type: {}", i.pixel_types.join(", "));
    if let Some(units) = &i.emissive_units {
        println!("emissive units: {units}");
    }
    if let Some(ev) = i.ev {
        println!(
            "EV: {ev} (exposure: `render`, `table` and the viewer show XYZ × 2^EV; `xyz` writes the physical values)"
        );
    }
    println!("channels: {}", i.channels.len());
    println!("attributes:");
    for (name, value) in &i.attributes {
        println!("  {name} = {value}");
    }
}

fn print_bands(image: &SpectralImage, what: &str) {
    let bins = image.bins().as_slice();
    let (first, last) = (bins[0], bins[bins.len() - 1]);
    let spacing =
        if image.bins().is_uniform() { format!("uniform, {} nm", first.width()) } else { "not uniform".to_string() };
    println!(
        "{what}: {} from {} to {} nm (centres {}–{} nm), spacing {spacing}; {}",
        bins.len(),
        first.lo(),
        last.hi(),
        first.centre(),
        last.centre(),
        image.quantity().unit()
    );
    let b = bins.len();
    let mut all = Stats::default();
    for (i, bin) in bins.iter().enumerate() {
        let values: Vec<f32> = image.data().iter().skip(i).step_by(b).copied().collect();
        let s = Stats::of(&values);
        println!("  band {i:>3} [{:.2}, {:.2}] nm: {s}", bin.lo(), bin.hi());
        all.merge(&s);
    }
    println!("all samples: {all}");
}

/// Min, max, mean over the finite values, and counts of the others.
#[derive(Debug, Default, Clone)]
struct Stats {
    min: f64,
    max: f64,
    sum: f64,
    finite: usize,
    nan: usize,
    inf: usize,
    negative: usize,
}

impl Stats {
    fn of(values: &[f32]) -> Self {
        let mut s = Stats { min: f64::INFINITY, max: f64::NEG_INFINITY, ..Default::default() };
        for &v in values {
            if v.is_nan() {
                s.nan += 1;
            } else if v.is_infinite() {
                s.inf += 1;
            } else {
                let v = f64::from(v);
                s.min = s.min.min(v);
                s.max = s.max.max(v);
                s.sum += v;
                s.finite += 1;
            }
            s.negative += usize::from(v < 0.0);
        }
        s
    }

    fn merge(&mut self, o: &Stats) {
        if self.finite == 0 && self.nan == 0 && self.inf == 0 {
            *self = o.clone();
            return;
        }
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        self.sum += o.sum;
        self.finite += o.finite;
        self.nan += o.nan;
        self.inf += o.inf;
        self.negative += o.negative;
    }
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.finite == 0 {
            write!(f, "no finite values")?;
        } else {
            write!(f, "min {:.6} max {:.6} mean {:.6}", self.min, self.max, self.sum / self.finite as f64)?;
        }
        write!(f, "; NaN {}, Inf {}, negative {}", self.nan, self.inf, self.negative)
    }
}

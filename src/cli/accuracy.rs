//! `spectone accuracy`: what each way of getting XYZ costs in error and in time.
//!
//! For the seed scene (the default) the reference is its closed form, and the scene is binned at
//! several widths, so the table answers the seed page's question — how fine must the bins be, and
//! does matching them to the CMF table matter? For a spectral file the reference is the exact bin
//! integral of the same cube. Every [`IntegrationMethod`] runs on every binning; the final images
//! at k = 1 and k = 0.01 are compared by CIEDE2000 and by their 8-bit codes, XYZ by its luminance.
//! Output: a markdown table on stdout, `accuracy.csv`, `accuracy.png` (error against time) and
//! `bin_error.png` (midpoint against exact bin weights, per wavelength).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::Args;

use super::progress;
use super::render::ensure_dir;
use crate::core::colour::adaptation::Adaptation;
use crate::core::colour::colorspace::{mul, Primaries, RgbSpace};
use crate::core::colour::delta_e::{delta_e_2000, lab_from_xyz};
use crate::core::colour::exposure::Exposure;
use crate::core::colour::gamut::GamutStrategy;
use crate::core::colour::tonemap::ToneK;
use crate::core::colour::transfer::Transfer;
use crate::core::input::Input;
use crate::core::pipeline::{light_for, Pipeline, XyzOptions};
use crate::core::render::display::{render, DisplayImage, DisplaySettings, EXPORT_INVALID};
use crate::core::render::export::{export_rgb8_png, write_atomically, EncodeError};
use crate::core::render::texture::render_rgba8;
use crate::core::source::{OpenOptions, Source};
use crate::core::spectral::bins::Bins;
use crate::core::spectral::cmf::{Cmf, Observer};
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::image::{SpectralImage, XyzImage};
use crate::core::spectral::method::IntegrationMethod;
use crate::core::spectral::scene::SeedScene;
use crate::core::spectral::units::{SEED_LAMBDA_MIN, SEED_LAMBDA_SPAN};
use crate::core::spectral::xyz::integrate_with;

/// The two k values the errors are reported at: the page's bright and dim ends.
const KS: [f64; 2] = [1.0, 0.01];

/// Arguments of `spectone accuracy`.
#[derive(Debug, Args)]
pub struct AccuracyArgs {
    /// Spectral input file; omit or write `seed` for the seed scene's resolution study.
    input: Option<PathBuf>,
    /// Size of the seed scene, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "512x512", value_parser = super::parse::size)]
    size: SeedScene,
    /// Bin widths in nm for the seed scene (bins from 380 to 800 nm).
    #[arg(long, value_delimiter = ',', default_value = "1,2,5,10,20,40")]
    widths: Vec<f64>,
    /// Colour-matching functions: 1931, 1964 or 2015.
    #[arg(long, default_value_t = Observer::Cie1931)]
    observer: Observer,
    /// Light for reflectance images.
    #[arg(long, default_value_t = Illuminant::D65)]
    illuminant: Illuminant,
    /// Primaries of the compared images (the seed page's matrix by default).
    #[arg(long, default_value_t = Primaries::Seed)]
    primaries: Primaries,
    /// Timed runs per stage; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeats: u32,
    /// Output folder for accuracy.csv, accuracy.png and bin_error.png (created if missing).
    #[arg(short, long, default_value = "accuracy")]
    output: PathBuf,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// One method on one binning: its errors against the reference and its stage times.
#[derive(Debug, Clone)]
struct Row {
    /// "10 nm" for the seed study, "31 bands" for a file.
    binning: String,
    bands: usize,
    method: IntegrationMethod,
    /// Median time to compute the weights (once per image), ms.
    weights_ms: f64,
    /// Median integration time per megapixel, ms.
    integrate_ms_per_mp: f64,
    /// Median display time (tone + matrix + clamp + RGBA8) per megapixel, ms.
    display_ms_per_mp: f64,
    /// max |Y − Y_ref| / Y_ref over pixels with Y_ref above 0.1 % of the image's peak.
    y_max_rel: f64,
    /// Per k in [`KS`]: ΔE2000 statistics of the final image, and the share of changed 8-bit pixels.
    per_k: [KErrors; 2],
}

#[derive(Debug, Clone, Copy, Default)]
struct KErrors {
    mean: f64,
    p99: f64,
    max: f64,
    changed_8bit: f64,
}

/// What the methods are compared with.
struct Reference {
    xyz: XyzImage,
    images: Vec<(DisplayImage, Vec<u8>)>,
}

/// Runs `spectone accuracy`.
pub fn run(args: &AccuracyArgs) -> Result<()> {
    let cmf = args.observer.cmf();
    let settings = |k: f64| -> Result<DisplaySettings> {
        Ok(DisplaySettings {
            k: ToneK::new(k)?,
            exposure: Exposure::NONE,
            primaries: args.primaries,
            gamut: GamutStrategy::Clamp,
            transfer: Transfer::Linear,
            adaptation: Adaptation::NONE,
        })
    };
    let settings: Vec<DisplaySettings> = KS.iter().map(|&k| settings(k)).collect::<Result<_>>()?;
    let input = Input::named(args.input.as_deref(), args.size, OpenOptions::default());
    let mut pipeline = Pipeline::new();
    let (source, _) = pipeline.source(&input)?;
    ensure_dir(&args.output)?;
    let (name, rows) = match &*source {
        Source::Seed(scene) => {
            if let Some(w) = args.widths.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
                bail!("--widths: {w} is not a positive bin width in nm");
            }
            let reference = reference(scene.closed_form_xyz(cmf), &settings);
            let bar = progress((args.widths.len() * IntegrationMethod::ALL.len()) as u64, "methods");
            let mut rows = Vec::new();
            for &width in &args.widths {
                let bins = Bins::uniform(SEED_LAMBDA_MIN, SEED_LAMBDA_MIN + SEED_LAMBDA_SPAN, width)?;
                let image = scene.binned(&bins);
                let binning = format!("{width} nm");
                rows.extend(study(&image, &binning, cmf, args, &reference, &settings, &bar)?);
            }
            bar.finish_and_clear();
            (format!("seed scene {}x{} vs its closed form", scene.width(), scene.height()), rows)
        }
        Source::Spectral(image) => {
            let exact = XyzOptions {
                observer: args.observer,
                illuminant: args.illuminant.clone(),
                method: IntegrationMethod::Exact,
                vision: None,
            };
            let reference = reference(pipeline.xyz(&input, &exact)?.xyz.clone(), &settings);
            let bar = progress(IntegrationMethod::ALL.len() as u64, "methods");
            let binning = format!("{} bands", image.bins().len());
            let rows = study(image, &binning, cmf, args, &reference, &settings, &bar)?;
            bar.finish_and_clear();
            (format!("{input} vs its exact bin integral"), rows)
        }
        Source::Colour(_) => bail!("the input is already colour (XYZ/RGB): there is no spectrum to integrate"),
        Source::Bispectral(_) => {
            bail!("the accuracy study covers emissive and reflective spectra; this file is bispectral")
        }
        Source::Streamed(cube) => return Err(cube.needs_whole_cube("the accuracy study").into()),
    };

    print!("{}", markdown(&name, args, &rows));
    let csv = args.output.join("accuracy.csv");
    let text = csv_text(&rows);
    write_atomically(&csv, args.force, |f| f.write_all(text.as_bytes()).map_err(EncodeError::from))?;
    println!("wrote {}", csv.display());
    let png = args.output.join("accuracy.png");
    let (size, pixels) = plot::error_vs_time(&rows, &name).context("drawing accuracy.png")?;
    export_rgb8_png(&png, size, &pixels, &[("Software".into(), "spectone accuracy".into())], args.force)?;
    println!("wrote {}", png.display());
    let bin_png = args.output.join("bin_error.png");
    let (size, pixels) = plot::bin_error(cmf, args.observer).context("drawing bin_error.png")?;
    export_rgb8_png(&bin_png, size, &pixels, &[("Software".into(), "spectone accuracy".into())], args.force)?;
    println!("wrote {}", bin_png.display());
    Ok(())
}

/// The reference XYZ and its final images at each k.
fn reference(xyz: XyzImage, settings: &[DisplaySettings]) -> Reference {
    let images = settings
        .iter()
        .map(|s| {
            let (image, _) = render(&xyz, s);
            let rgba = image.to_rgba8(EXPORT_INVALID);
            (image, rgba)
        })
        .collect();
    Reference { xyz, images }
}

/// Every method on one spectral image.
fn study(
    image: &SpectralImage,
    binning: &str,
    cmf: &Cmf,
    args: &AccuracyArgs,
    reference: &Reference,
    settings: &[DisplaySettings],
    bar: &indicatif::ProgressBar,
) -> Result<Vec<Row>> {
    let light = light_for(image, &args.illuminant)?;
    let megapixels = (image.width() * image.height()) as f64 / 1e6;
    let mut rows = Vec::new();
    for method in IntegrationMethod::ALL {
        let make_weights = || method.weights(image, cmf, light.as_ref());
        let weights_ms = median_ms(args.repeats, || {
            std::hint::black_box(make_weights());
        });
        let weights = make_weights();
        let integrate_ms = median_ms(args.repeats, || {
            std::hint::black_box(integrate_with(image, &weights, method.accumulation()));
        });
        let (xyz, _) = integrate_with(image, &weights, method.accumulation());
        let display_ms = median_ms(args.repeats, || {
            std::hint::black_box(render_rgba8(&xyz, &settings[0], EXPORT_INVALID));
        });
        let mut per_k = [KErrors::default(); 2];
        for (i, s) in settings.iter().enumerate() {
            let (got, _) = render(&xyz, s);
            let (want, want8) = &reference.images[i];
            per_k[i] = compare_images(&got, want, want8, &s.primaries.space(), s.transfer);
        }
        rows.push(Row {
            binning: binning.to_string(),
            bands: image.bins().len(),
            method,
            weights_ms,
            integrate_ms_per_mp: integrate_ms / megapixels,
            display_ms_per_mp: display_ms / megapixels,
            y_max_rel: y_max_relative_error(&xyz, &reference.xyz),
            per_k,
        });
        bar.inc(1);
    }
    Ok(rows)
}

/// Median wall time of `runs` calls of `f`, in ms.
fn median_ms(runs: u32, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed()
        })
        .collect();
    times.sort();
    times[times.len() / 2].as_secs_f64() * 1e3
}

/// max |Y − Y_ref| / Y_ref over finite pixels whose Y_ref exceeds 0.1 % of the reference's peak
/// (the seed scene's bottom rows are black, where a relative error means nothing).
fn y_max_relative_error(got: &XyzImage, want: &XyzImage) -> f64 {
    let peak = want.data().iter().map(|p| p[1]).filter(|y| y.is_finite()).fold(0.0f32, f32::max);
    let floor = 1e-3 * f64::from(peak);
    got.data()
        .iter()
        .zip(want.data())
        .filter(|(_, w)| f64::from(w[1]) > floor)
        .map(|(g, w)| {
            let (g, w) = (f64::from(g[1]), f64::from(w[1]));
            if g.is_finite() {
                (g - w).abs() / w
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// ΔE2000 statistics between two final images and the share of pixels whose 8-bit code differs.
///
/// Each encoded RGB is decoded to linear, taken to XYZ by the space's `xyz_from_rgb`, and to
/// CIELAB relative to the space's white (RGB = 1, 1, 1) — so ΔE measures what the viewer sees.
fn compare_images(
    got: &DisplayImage,
    want: &DisplayImage,
    want8: &[u8],
    space: &RgbSpace,
    transfer: Transfer,
) -> KErrors {
    let white = mul(space.xyz_from_rgb(), [1.0; 3]);
    let lab = |p: &[f32; 3]| {
        let linear = p.map(|c| match transfer {
            Transfer::Linear => f64::from(c),
            Transfer::Srgb => crate::core::colour::transfer::srgb_decode(f64::from(c)),
        });
        lab_from_xyz(mul(space.xyz_from_rgb(), linear), white)
    };
    let mut de: Vec<f64> = got
        .rgb()
        .iter()
        .zip(want.rgb())
        .filter(|(g, w)| !g[0].is_nan() && !w[0].is_nan())
        .map(|(g, w)| delta_e_2000(lab(g), lab(w)))
        .collect();
    de.sort_by(f64::total_cmp);
    let got8 = got.to_rgba8(EXPORT_INVALID);
    let changed = got8.chunks_exact(4).zip(want8.chunks_exact(4)).filter(|(a, b)| a != b).count();
    let n = de.len().max(1);
    KErrors {
        mean: de.iter().sum::<f64>() / n as f64,
        p99: de.get(((n as f64 * 0.99).ceil() as usize).saturating_sub(1).min(n - 1)).copied().unwrap_or(0.0),
        max: de.last().copied().unwrap_or(0.0),
        changed_8bit: changed as f64 / (got8.len() / 4).max(1) as f64,
    }
}

/// The table printed on stdout.
fn markdown(name: &str, args: &AccuracyArgs, rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Accuracy and cost: {name}\n");
    let _ = writeln!(
        s,
        "Observer {}, primaries {}, clamp, linear transfer. ΔE = CIEDE2000 of the final image against the \
         reference's; 8-bit = share of pixels whose RGB8 output differs; times are medians of {} runs, per megapixel.\n",
        args.observer.label(),
        args.primaries,
        args.repeats
    );
    let header: Vec<&str> = COLUMNS.iter().map(|(md, _)| *md).collect();
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let rule: Vec<&str> =
        COLUMNS.iter().enumerate().map(|(i, _)| if i == 0 || i == 2 { "---" } else { "---:" }).collect();
    let _ = writeln!(s, "|{}|", rule.join("|"));
    for r in rows {
        let _ = writeln!(s, "| {} |", cells(r, Precision::Shown).join(" | "));
    }
    s
}

/// The report's columns: (markdown header, CSV header), in the order of [`cells`].
const COLUMNS: [(&str, &str); 15] = [
    ("bins", "binning"),
    ("B", "bands"),
    ("method", "method"),
    ("ΔE mean k=1", "de_mean_k1"),
    ("ΔE p99 k=1", "de_p99_k1"),
    ("ΔE max k=1", "de_max_k1"),
    ("8-bit k=1", "changed_8bit_k1"),
    ("ΔE mean k=0.01", "de_mean_k0.01"),
    ("ΔE p99 k=0.01", "de_p99_k0.01"),
    ("ΔE max k=0.01", "de_max_k0.01"),
    ("8-bit k=0.01", "changed_8bit_k0.01"),
    ("max rel. ΔY", "y_max_rel"),
    ("weights ms", "weights_ms"),
    ("integrate ms/MP", "integrate_ms_per_mp"),
    ("display ms/MP", "display_ms_per_mp"),
];

/// How a number is written: rounded for reading, or every digit for the CSV.
#[derive(Clone, Copy, PartialEq)]
enum Precision {
    Shown,
    Full,
}

/// One row's values, as [`COLUMNS`] lists them.
fn cells(r: &Row, precision: Precision) -> Vec<String> {
    let full = precision == Precision::Full;
    let fixed = |v: f64, digits: usize| if full { v.to_string() } else { format!("{v:.digits$}") };
    let share = |v: f64| if full { v.to_string() } else { format!("{:.1}%", 100.0 * v) };
    let mut out = vec![r.binning.clone(), r.bands.to_string(), r.method.to_string()];
    for k in &r.per_k {
        out.extend([fixed(k.mean, 3), fixed(k.p99, 3), fixed(k.max, 3), share(k.changed_8bit)]);
    }
    out.push(if full { r.y_max_rel.to_string() } else { format!("{:.2e}", r.y_max_rel) });
    out.extend([fixed(r.weights_ms, 3), fixed(r.integrate_ms_per_mp, 2), fixed(r.display_ms_per_mp, 2)]);
    out
}

/// The same figures, one row per (binning, method).
fn csv_text(rows: &[Row]) -> String {
    let header: Vec<&str> = COLUMNS.iter().map(|(_, csv)| *csv).collect();
    let mut s = format!("{}\n", header.join(","));
    for r in rows {
        let _ = writeln!(s, "{}", cells(r, Precision::Full).join(","));
    }
    s
}

/// The two plots, drawn with plotters into RGB8 buffers.
mod plot {
    use anyhow::{anyhow, Result};
    use plotters::prelude::*;

    use super::Row;
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::cmf::{Cmf, Observer};
    use crate::core::spectral::method::IntegrationMethod;

    const SIZE: (u32, u32) = (1100, 760);

    fn register_font() -> Result<()> {
        Ok(crate::core::font::register_plot_font()?)
    }

    fn method_colour(m: IntegrationMethod) -> RGBColor {
        match m {
            IntegrationMethod::Exact => RGBColor(0, 0, 0),
            IntegrationMethod::ExactF32 => RGBColor(120, 120, 120),
            IntegrationMethod::Midpoint => RGBColor(214, 39, 40),
            IntegrationMethod::Riemann5 => RGBColor(31, 119, 180),
            IntegrationMethod::Riemann10 => RGBColor(23, 190, 207),
            IntegrationMethod::WymanMulti => RGBColor(44, 160, 44),
            IntegrationMethod::WymanSingle => RGBColor(255, 127, 14),
        }
    }

    /// Smallest ΔE drawn: exact zeros (a method against itself) sit on this floor.
    const FLOOR: f64 = 1e-4;

    /// The series legend both plots use: boxed, on a translucent white background.
    fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
        chart: &mut ChartContext<'a, DB, CT>,
        position: SeriesLabelPosition,
    ) -> Result<()> {
        chart
            .configure_series_labels()
            .position(position)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|x| anyhow!("{x}"))
    }

    /// Mean ΔE2000 at k = 0.01 against integration time per megapixel, log–log; each method a
    /// coloured line through its binnings, each point labelled with its binning.
    pub fn error_vs_time(rows: &[Row], name: &str) -> Result<((usize, usize), Vec<u8>)> {
        register_font()?;
        let (w, h) = SIZE;
        let mut buffer = vec![255u8; (w * h * 3) as usize];
        let e = |e: &dyn std::fmt::Display| anyhow!("{e}");
        {
            let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
            let x = |r: &Row| r.integrate_ms_per_mp.max(1e-3);
            let y = |r: &Row| r.per_k[1].mean.max(FLOOR);
            let (x_lo, x_hi) = rows.iter().map(x).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
            let (y_lo, y_hi) = rows.iter().map(y).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
            let mut chart = ChartBuilder::on(&root)
                .caption(format!("Error against time: {name}"), ("sans-serif", 22))
                .margin(16)
                .x_label_area_size(50)
                .y_label_area_size(80)
                .build_cartesian_2d((x_lo / 1.5..x_hi * 1.5).log_scale(), (y_lo / 2.0..y_hi * 3.0).log_scale())
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .x_desc("integration time per megapixel, ms (median)")
                .y_desc("mean CIEDE2000 of the final image at k = 0.01")
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 18))
                .draw()
                .map_err(|x| e(&x))?;
            for method in IntegrationMethod::ALL {
                let colour = method_colour(method);
                let points: Vec<(f64, f64, &str)> =
                    rows.iter().filter(|r| r.method == method).map(|r| (x(r), y(r), r.binning.as_str())).collect();
                chart
                    .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), colour.stroke_width(2)))
                    .map_err(|x| e(&x))?
                    .label(format!("{method}: {}", method.label()))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
                chart
                    .draw_series(points.iter().map(|p| Circle::new((p.0, p.1), 5, colour.filled())))
                    .map_err(|x| e(&x))?;
                // Label the binnings once, on the reference's points.
                if method == IntegrationMethod::Exact || rows.iter().all(|r| r.binning == points[0].2) {
                    chart
                        .draw_series(points.iter().map(|p| {
                            let label = if method == IntegrationMethod::Exact {
                                p.2.to_string()
                            } else {
                                method.id().to_string()
                            };
                            let at = (p.0 * 1.04, p.1 * 1.08);
                            Text::new(label, at, ("sans-serif", 15).into_font().color(&colour))
                        }))
                        .map_err(|x| e(&x))?;
                }
            }
            draw_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
            root.present().map_err(|x| e(&x))?;
        }
        Ok(((w as usize, h as usize), buffer))
    }

    /// Midpoint minus exact bin weight, per channel, as a share of the channel's peak exact
    /// weight, against bin centre — for 5, 10 and 20 nm bins over 380–780 nm.
    pub fn bin_error(cmf: &Cmf, observer: Observer) -> Result<((usize, usize), Vec<u8>)> {
        register_font()?;
        let (w, h) = SIZE;
        let mut buffer = vec![255u8; (w * h * 3) as usize];
        let e = |e: &dyn std::fmt::Display| anyhow!("{e}");
        let mut series = Vec::new();
        let mut extent = 0.0f64;
        for (width, style) in [(5.0, 1u32), (10.0, 2), (20.0, 3)] {
            let bins = Bins::uniform(380.0, 780.0, width)?;
            let exact = IntegrationMethod::Exact.bin_weights(&bins, cmf, None, 1.0);
            let mid = IntegrationMethod::Midpoint.bin_weights(&bins, cmf, None, 1.0);
            for ch in 0..3 {
                let peak = exact.iter().map(|v| v[ch]).fold(0.0, f64::max);
                let points: Vec<(f64, f64)> = bins
                    .as_slice()
                    .iter()
                    .zip(exact.iter().zip(&mid))
                    .map(|(b, (e, m))| (b.centre(), 100.0 * (m[ch] - e[ch]) / peak))
                    .collect();
                extent = points.iter().fold(extent, |a, p| a.max(p.1.abs()));
                series.push((width, style, ch, points));
            }
        }
        {
            let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    format!(
                        "Midpoint rule minus exact bin integral ({}), % of the channel's peak bin",
                        observer.label()
                    ),
                    ("sans-serif", 20),
                )
                .margin(16)
                .x_label_area_size(50)
                .y_label_area_size(70)
                .build_cartesian_2d(380.0..780.0, -extent * 1.1..extent * 1.1)
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .x_desc("bin centre, nm")
                .y_desc("(midpoint − exact) / peak exact weight, %")
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 18))
                .draw()
                .map_err(|x| e(&x))?;
            let colours = [RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(31, 119, 180)];
            for (width, style, ch, points) in series {
                let colour = colours[ch];
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(style)))
                    .map_err(|x| e(&x))?
                    .label(format!("{} bar, {width} nm bins", ["x", "y", "z"][ch]))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(style + 1)));
                chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, style + 1, colour.filled())))
                    .map_err(|x| e(&x))?;
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
            root.present().map_err(|x| e(&x))?;
        }
        Ok(((w as usize, h as usize), buffer))
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Wrapper {
        #[command(flatten)]
        args: AccuracyArgs,
    }

    #[test]
    fn seed_study_writes_its_outputs_and_finer_bins_are_better() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("acc");
        let argv = ["x", "--size", "128x16", "--widths", "1,10,40", "--repeats", "1", "-o", out.to_str().unwrap()];
        let args = Wrapper::parse_from(argv).args;
        run(&args).unwrap();
        let csv = std::fs::read_to_string(out.join("accuracy.csv")).unwrap();
        let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 3 * IntegrationMethod::ALL.len());
        let find = |bins: &str, method: &str, col: usize| -> f64 {
            rows.iter().find(|r| r[0] == bins && r[2] == method).unwrap()[col].parse().unwrap()
        };
        // Column 7 = mean ΔE at k = 0.01, column 11 = max relative ΔY.
        assert!(find("1 nm", "exact", 7) < find("10 nm", "exact", 7));
        assert!(find("10 nm", "exact", 7) < find("40 nm", "exact", 7));
        // ȳ changes by ~11 %/nm near 405 nm, so a delta up to ½ nm from its 1 nm bin's centre is
        // off by up to ~6 % there; 40 nm bins are far worse.
        assert!(find("1 nm", "exact", 11) < 0.1);
        assert!(find("40 nm", "exact", 11) > 10.0 * find("1 nm", "exact", 11));
        // A 5 nm table misses four of five 1 nm bins (their deltas vanish) and counts the fifth
        // as 5 nm wide: Y five times too large, a relative error of about 4.
        assert!(find("1 nm", "riemann5", 11) > 3.0);
        for f in ["accuracy.png", "bin_error.png"] {
            assert!(std::fs::metadata(out.join(f)).unwrap().len() > 10_000, "{f}");
        }
        // A second run without --force refuses to overwrite.
        assert!(run(&args).unwrap_err().to_string().contains("already exists"));
    }
}

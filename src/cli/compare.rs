//! `spectone compare A B`: a per-pixel error between two images run through one pipeline with the
//! same settings, as one line (or JSON) of statistics and a heat map PNG. With
//! `--illuminant-a`/`--illuminant-b` it measures metamerism instead: A under one light against B
//! (usually the same file) under another, adapted to one white (`core::compare::metamerism`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use super::human_size;
use super::info::FileArgs;
use super::look::{KArgs, LookArgs, SpectralArgs};
use super::parse::{announced_k, positive, size};
use crate::core::colour::adaptation::Adaptation;
use crate::core::compare::error_stats::{error_stats, ErrorStats};
use crate::core::compare::heatmap::{draw_heat_map, HeatScale};
use crate::core::compare::metamerism::{lit_twice, metamerism_label};
use crate::core::compare::{compare_frames, reference_request, reflective, ErrorMap, Metric, FLIP_PIXELS_PER_DEGREE};
use crate::core::input::Input;
use crate::core::pipeline::{Frame, Pipeline, Request, XyzOptions};
use crate::core::render::display::{DisplayImage, DisplaySettings};
use crate::core::render::export::{export_rgb8_png, settings_metadata, BitDepth};
use crate::core::spectral::illuminant::Illuminant;
use crate::core::spectral::scene::SeedScene;

/// Arguments of `spectone compare`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:
  spectone compare ref.exr test.exr -o diff.png                   ΔE2000 of the displayed colours
  spectone compare ref.exr test.exr --metric spectral-rmse --json  figures for a script
  spectone compare ref.exr test.exr --k auto --fail-above 0.5      exit 1 when the mean ΔE2000 > 0.5
  spectone compare paints.exr paints.exr --illuminant-a d65 --illuminant-b a -o metamerism.png")]
pub struct CompareArgs {
    /// The reference image A (spectral .exr, .npy, colour .exr, or `seed`).
    a: PathBuf,
    /// The image B compared with A.
    b: PathBuf,
    /// Heat map to write (.png); without it only the figures are printed.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// de2000 (displayed colours before 8-bit rounding), de2000-8bit (the 8-bit codes a PNG
    /// stores), flip (NVIDIA FLIP on the displayed 8-bit images), xyz-rel (relative XYZ),
    /// spectral-rmse, sam (spectral angle, radians).
    #[arg(long, default_value_t = Metric::De2000)]
    metric: Metric,
    // The look of both images; `--k auto` and the default exposure come from A.
    #[command(flatten)]
    tone: KArgs,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    spectral: SpectralArgs,
    /// Metamerism: the light of A (default: --illuminant). With --illuminant-b, the map is the
    /// ΔE2000 between A under this light and B under B's, B adapted to this light's white
    /// (Bradford): the colours that move with the light. Reflectance images only.
    #[arg(long, value_name = "LIGHT", conflicts_with_all = ["metric"])]
    illuminant_a: Option<Illuminant>,
    /// Metamerism: the light of B (default: --illuminant).
    #[arg(long, value_name = "LIGHT", conflicts_with_all = ["metric"])]
    illuminant_b: Option<Illuminant>,
    /// Size of the seed scene when A or B is `seed`, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "512x512", value_parser = size)]
    size: SeedScene,
    #[command(flatten)]
    file: FileArgs,
    /// Count pixels above this value as noticeable; default: the metric's published JND
    /// (ΔE2000 1, relative XYZ 0.01; none for the others). 0 counts every pixel that differs.
    #[arg(long, value_parser = parse_non_negative)]
    jnd: Option<f64>,
    /// Value at the top of the heat map's colour scale; default: the largest error.
    #[arg(long, value_parser = positive)]
    scale_max: Option<f64>,
    /// Print the figures as one JSON object instead of a line.
    #[arg(long)]
    json: bool,
    /// Exit with status 1 when the mean error is above this value (after printing and writing).
    #[arg(long, value_name = "X", value_parser = parse_non_negative)]
    fail_above: Option<f64>,
    /// Overwrite an existing heat map.
    #[arg(long)]
    force: bool,
}

/// Runs `spectone compare`.
pub fn run(args: &CompareArgs) -> Result<()> {
    if let Some(path) = &args.output {
        if path.exists() && !args.force {
            bail!("{} already exists (use --force to overwrite)", path.display());
        }
    }
    let (a, b) = (args.input(&args.a), args.input(&args.b));
    let (frame_a, frame_b) = frames(args, &a, &b)?;
    let map = if args.is_metamerism() {
        metamerism(args, &frame_a, &frame_b).with_context(|| format!("metamerism of {a} and {b}"))?
    } else {
        compare_frames(args.metric, &frame_a, &frame_b).with_context(|| format!("comparing {a} with {b}"))?
    };
    let threshold = args.jnd.or(args.metric.published_jnd());
    let stats = error_stats(&map, threshold);
    let written = match &args.output {
        Some(path) => Some(write_heat_map(args, &map, &stats, &frame_a.settings, path)?),
        None => None,
    };
    if args.json {
        println!("{}", json(args, &frame_a.settings, &stats));
    } else {
        println!("{}", summary_line(&args.metric_label(), args.metric, &stats));
        if let (Some(path), Some(size)) = (&args.output, written) {
            println!("wrote {} ({})", path.display(), human_size(size));
        }
    }
    if let Some(limit) = args.fail_above {
        if stats.mean > limit {
            bail!("mean {} {} is above --fail-above {limit}", args.metric, stats.mean);
        }
    }
    Ok(())
}

impl CompareArgs {
    fn input(&self, path: &Path) -> Input {
        Input::named(Some(path), self.size, self.file.open_options())
    }

    fn xyz_options(&self) -> XyzOptions {
        self.spectral.options()
    }

    /// Whether this compares one scene under two lights.
    fn is_metamerism(&self) -> bool {
        self.illuminant_a.is_some() || self.illuminant_b.is_some()
    }

    /// The light of A (`which` 0) or B (1).
    fn light(&self, which: usize) -> &Illuminant {
        let chosen = if which == 0 { &self.illuminant_a } else { &self.illuminant_b };
        chosen.as_ref().unwrap_or(&self.spectral.illuminant)
    }

    /// The heat map's title and the figures' name for the metric.
    fn metric_label(&self) -> String {
        if self.is_metamerism() {
            metamerism_label(self.light(0), self.light(1))
        } else {
            self.metric.label().to_string()
        }
    }
}

/// The metamerism map: both frames' XYZ, each under its own light, B adapted to A's white.
fn metamerism(args: &CompareArgs, a: &Frame<DisplayImage>, b: &Frame<DisplayImage>) -> Result<ErrorMap> {
    for (frame, which) in [(a, "A"), (b, "B")] {
        reflective(&frame.source).with_context(|| format!("{which} cannot be lit by another light"))?;
    }
    let cmf = args.spectral.observer.cmf();
    Ok(lit_twice(&a.source, cmf, (&a.xyz.xyz, args.light(0)), (&b.xyz.xyz, args.light(1)))?)
}

/// Both images through one set of settings: the exposure and an automatic k come from A.
fn frames(args: &CompareArgs, a: &Input, b: &Input) -> Result<(Frame<DisplayImage>, Frame<DisplayImage>)> {
    let (mut pipeline_a, mut pipeline_b) = (Pipeline::new(), Pipeline::new());
    let (source_a, exposure_a) = pipeline_a.source(a)?;
    let (source_b, _) = pipeline_b.source(b)?;
    crate::core::compare::check_sizes(source_a.size(), source_b.size())
        .with_context(|| format!("comparing {a} with {b}"))?;
    let exposure = args.look.exposure(exposure_a);
    let options = args.xyz_options();
    let chosen = args
        .tone
        .k
        .resolve(&mut pipeline_a, a, &options, args.look.key, exposure)
        .with_context(|| format!("auto k of {a}"))?;
    let k = announced_k(chosen, a);
    let mut settings = args.look.settings(k, exposure, options.observer)?;
    if args.is_metamerism() {
        // The map adapts B to A's white itself (`metamerism_map`): the frames keep their XYZ.
        settings.adaptation = Adaptation::NONE;
    }
    let request_a = Request {
        input: a.clone(),
        xyz: XyzOptions { illuminant: args.light(0).clone(), ..options },
        settings,
        exposure_from_file: false,
    };
    let frame_a = pipeline_a.display_image(&request_a)?;
    let mut request_b = reference_request(&request_a, frame_a.settings, b.clone());
    request_b.xyz.illuminant = args.light(1).clone();
    let frame_b = pipeline_b.display_image(&request_b)?;
    Ok((frame_a, frame_b))
}

/// The heat map with its legend, and every figure and setting in its text chunks; returns its size.
fn write_heat_map(
    args: &CompareArgs,
    map: &ErrorMap,
    stats: &ErrorStats,
    settings: &DisplaySettings,
    path: &Path,
) -> Result<u64> {
    let top = args.scale_max.unwrap_or(if stats.max > 0.0 { stats.max } else { 1.0 });
    let scale = HeatScale::new(top)?;
    let picture = draw_heat_map(map, scale, &args.metric_label())?;
    let xyz = args.xyz_options();
    let source = format!("{} vs {}", args.a.display(), args.b.display());
    let vision = xyz.vision.as_ref();
    let mut metadata = settings_metadata(settings, xyz.observer, &xyz.illuminant, vision, &source, BitDepth::Eight);
    metadata.extend(figures(args, stats));
    metadata.push(("scale".into(), format!("0 to {top} (viridis), values above it at the top colour")));
    metadata.push(("heat map".into(), format!("{}x{} at the top left; legend below", map.width(), map.height())));
    Ok(export_rgb8_png(path, (picture.width, picture.height), &picture.rgb8, &metadata, args.force)?)
}

/// (name, value) of the settings that decide XYZ, the metric and the statistics.
fn figures(args: &CompareArgs, stats: &ErrorStats) -> Vec<(String, String)> {
    let mut out = vec![
        ("reference".to_string(), args.a.display().to_string()),
        ("compared".to_string(), args.b.display().to_string()),
        ("observer".to_string(), args.spectral.observer.to_string()),
        ("illuminant".to_string(), args.spectral.illuminant.to_string()),
        ("method".to_string(), args.spectral.method.to_string()),
        ("metric".to_string(), args.metric.to_string()),
    ];
    if args.is_metamerism() {
        let (a, b) = (args.light(0), args.light(1));
        out.push((
            "metamerism".to_string(),
            format!("A under {a}, B under {b} adapted to the white of {a} (Bradford)"),
        ));
    }
    if args.metric == Metric::Flip {
        out.push(("FLIP pixels per degree".to_string(), FLIP_PIXELS_PER_DEGREE.to_string()));
    }
    let number = |v: f64| format!("{v:?}");
    out.extend([
        ("pixels".to_string(), stats.pixels.to_string()),
        ("not compared".to_string(), stats.invalid.to_string()),
        ("mean".to_string(), number(stats.mean)),
        ("median".to_string(), number(stats.median)),
        ("p95".to_string(), number(stats.p95)),
        ("p99".to_string(), number(stats.p99)),
        ("max".to_string(), number(stats.max)),
    ]);
    if let Some((threshold, share)) = stats.above {
        out.push(("threshold".to_string(), number(threshold)));
        out.push(("share above threshold".to_string(), number(share)));
    }
    out
}

/// A finite number ≥ 0 (errors are never negative).
fn parse_non_negative(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a finite number ≥ 0")),
    }
}

/// One line: the metric, the five figures, the share above the threshold, pixels not compared.
pub fn summary_line(label: &str, metric: Metric, s: &ErrorStats) -> String {
    let mut line = format!("{label}: {}", s.figures_line());
    match s.share_line() {
        Some(share) => {
            let _ = write!(line, "; {share}");
        }
        None => {
            let _ = write!(
                line,
                "; {} pixels (no published JND for {metric}: give --jnd for a share above it)",
                s.compared()
            );
        }
    }
    if s.invalid > 0 {
        let _ = write!(line, "; {} not compared (NaN or infinite)", s.invalid);
    }
    line
}

/// The figures as one JSON object (numbers in full precision; `null` where there is none).
fn json(args: &CompareArgs, settings: &DisplaySettings, s: &ErrorStats) -> String {
    let number = |v: f64| format!("{v:?}");
    let (threshold, share) = match s.above {
        Some((t, share)) => (number(t), number(share)),
        None => ("null".to_string(), "null".to_string()),
    };
    let output = args.output.as_ref().map_or("null".to_string(), |p| json_string(&p.display().to_string()));
    format!(
        "{{\"metric\":{},\"label\":{},\"a\":{},\"b\":{},\"pixels\":{},\"compared\":{},\"not_compared\":{},\
         \"mean\":{},\"median\":{},\"p95\":{},\"p99\":{},\"max\":{},\"threshold\":{threshold},\
         \"share_above\":{share},\"k\":{},\"exposure_ev\":{},\"gamut\":{},\"primaries\":{},\
         \"transfer\":{},\"observer\":{},\"illuminant\":{},\"method\":{},\"output\":{output}}}",
        json_string(args.metric.id()),
        json_string(args.metric.label()),
        json_string(&args.a.display().to_string()),
        json_string(&args.b.display().to_string()),
        s.pixels,
        s.compared(),
        s.invalid,
        number(s.mean),
        number(s.median),
        number(s.p95),
        number(s.p99),
        number(s.max),
        number(settings.k.get()),
        number(settings.exposure.stops()),
        json_string(&settings.gamut.to_string()),
        json_string(&settings.primaries.to_string()),
        json_string(&settings.transfer.to_string()),
        json_string(&args.spectral.observer.to_string()),
        json_string(&args.spectral.illuminant.to_string()),
        json_string(&args.spectral.method.to_string()),
    )
}

/// A JSON string literal (RFC 8259 §7: quote, backslash and control characters escaped).
fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if u32::from(c) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_are_finite_and_not_negative() {
        assert_eq!(parse_non_negative("0"), Ok(0.0));
        assert_eq!(parse_non_negative(" 2.5"), Ok(2.5));
        for bad in ["-1", "nan", "inf", "x"] {
            assert_eq!(parse_non_negative(bad), Err(format!("`{bad}` is not a finite number ≥ 0")));
        }
    }

    #[test]
    fn json_strings_are_escaped() {
        assert_eq!(json_string("a\"b\\c\nd\u{1}é"), "\"a\\\"b\\\\c\\nd\\u0001é\"");
    }

    #[test]
    fn figures_read_well() {
        let stats = ErrorStats {
            pixels: 4,
            invalid: 1,
            mean: 1.5,
            median: 1.0,
            p95: 2.9,
            p99: 2.98,
            max: 3.0,
            above: Some((1.0, 1.0 / 3.0)),
        };
        assert_eq!(
            summary_line(Metric::De2000.label(), Metric::De2000, &stats),
            "ΔE2000 of the displayed colours before 8-bit rounding: mean 1.5, median 1, p95 2.9, p99 2.98, max 3; \
             33.33% of 3 pixels above 1; 1 not compared (NaN or infinite)"
        );
    }
}

//! `spectone render`: one image to PNG or JPEG (many: [`super::batch`]).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use indicatif::ProgressBar;

use super::batch::{say, BatchArgs};
use super::look::{KArgs, LookArgs};
use super::parse::announced_k;
use super::{human_size, ImageWriteArgs, InputArgs};
use crate::core::colour::exposure::Exposure;
use crate::core::look::KChoice;
use crate::core::pipeline::{Pipeline, Request, XyzOptions};
use crate::core::render::display::{DisplaySettings, DisplayStats};
use crate::core::render::export::{
    encoding_bytes_per_pixel, export_encoded, file_depth, settings_metadata, ExportOptions,
};
use crate::core::source::Source;

/// Arguments of `spectone render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub(super) input: InputArgs,
    #[command(flatten)]
    pub(super) tone: KArgs,
    #[command(flatten)]
    pub(super) look: LookArgs,
    #[command(flatten)]
    pub(super) write: ImageWriteArgs,
    /// Print which stages ran and how long each took.
    #[arg(long)]
    explain: bool,
    /// Output file; .png or .jpg/.jpeg. With several inputs a template: {stem}, {k}, {index}.
    #[arg(short, long)]
    pub(super) output: PathBuf,
    #[command(flatten)]
    pub(super) batch: BatchArgs,
}

/// Renders the input of `input` to `output` with `args`' settings. `bar` is the file's bar in a
/// batch, which shows the running stage; alone, a large image gets its own spinner.
pub fn render_file(args: &RenderArgs, input_args: &InputArgs, output: &Path, bar: Option<&ProgressBar>) -> Result<()> {
    let started = Instant::now();
    let input = input_args.input().streamed();
    let mut pipeline = Pipeline::new();
    let (source, file_exposure) = pipeline.source(&input)?;
    let exposure = args.look.exposure(file_exposure);
    let (width, height) = source.size();
    let depth = file_depth(output, args.write.bit_depth)?;
    if let Source::Streamed(cube) = &*source {
        // The code values are held beside the XYZ image: --max-memory counts them too.
        cube.check_budget_with((width * height) as u64 * encoding_bytes_per_pixel(depth))?;
    }
    // Long work on a terminal shows what is running (indicatif draws nothing off a terminal).
    let own = (bar.is_none() && width * height >= LARGE_IMAGE_PIXELS).then(stage_spinner);
    let spinner = bar.or(own.as_ref());
    spinner.iter().for_each(|s| s.set_message("computing XYZ"));
    pipeline.xyz(&input, &input_args.xyz_options())?;
    if exposure != Exposure::NONE {
        say(exposure_line(exposure, file_exposure, args.look.exposure.is_some()));
    }
    let chosen = args.tone.k.resolve(&mut pipeline, &input, &input_args.xyz_options(), args.look.key, exposure)?;
    let k = announced_k(chosen, &input);
    if args.tone.k == KChoice::Auto {
        say(format!("k auto: {k} (key {} / log-average Y of the exposed image)", args.look.key));
    }
    let settings = args.look.settings(k, exposure, input_args.xyz.observer)?;
    spinner.iter().for_each(|s| s.set_message("tone map, matrix, gamut"));
    let name = input.name();
    let request = Request { input, xyz: input_args.xyz_options(), settings, exposure_from_file: false };
    // Straight to the file's code values: the f32 display image is never held (issue 11 §2).
    let frame = pipeline.encoded_image(&request, depth)?;
    let options = export_options(&args.write, &frame.settings, &request.xyz, &name);
    spinner.iter().for_each(|s| s.set_message(format!("writing {}", output.display())));
    let size = export_encoded(&frame.image, output, &options)?;
    if let Some(s) = own {
        s.finish_and_clear();
    }
    if args.explain {
        // The stages that made this image, whether this call or an earlier one ran them.
        let adaptation = frame.stages.iter().filter(|s| s.stage.starts_with("chromatic adaptation"));
        for stage in frame.xyz.stages.iter().chain(adaptation).chain(std::iter::once(&frame.display)) {
            say(format!("stage: {} — {:.2} ms", stage.stage, stage.duration.as_secs_f64() * 1e3));
        }
        for skipped in frame.skipped.iter().filter(|s| s.starts_with("chromatic adaptation")) {
            say(format!("skipped: {skipped}"));
        }
        for skipped in &frame.xyz.skipped {
            say(format!("skipped: {skipped}"));
        }
        if exposure == Exposure::NONE {
            let why = if args.look.exposure.is_some() { "from --exposure" } else { "— no EV attribute" };
            say(format!("skipped: exposure (0 EV {why})"));
        }
    }
    report_written(output, size, started, &frame.stats);
    Ok(())
}

/// Says which exposure is applied and where it came from.
pub fn exposure_line(shown: Exposure, file: Exposure, typed: bool) -> String {
    let from = if typed { "--exposure".to_string() } else { "the file's EV attribute".to_string() };
    let mut line = format!("exposure {shown} EV from {from}: XYZ × {:.4} before the tone map", shown.factor());
    if typed && file != Exposure::NONE {
        line.push_str(&format!(" (the file asks for {file} EV)"));
    }
    line
}

/// From this many pixels on, `render` shows a spinner with the running stage.
const LARGE_IMAGE_PIXELS: usize = 4 << 20;

/// A spinner naming the running stage, on a terminal only.
fn stage_spinner() -> ProgressBar {
    let spinner = ProgressBar::new_spinner();
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    spinner
}

/// Export options with the settings recorded as PNG text chunks.
pub fn export_options(
    write: &ImageWriteArgs,
    settings: &DisplaySettings,
    xyz: &XyzOptions,
    source: &str,
) -> ExportOptions {
    ExportOptions {
        bit_depth: write.bit_depth,
        jpeg_quality: write.quality,
        force: write.force,
        metadata: settings_metadata(
            settings,
            xyz.observer,
            &xyz.illuminant,
            xyz.vision.as_ref(),
            source,
            write.bit_depth,
        ),
    }
}

/// One summary line per written file.
pub fn report_written(path: &Path, size: u64, started: Instant, stats: &DisplayStats) {
    let mut line = format!(
        "wrote {} ({}, {:.0} ms, {:.1}% of pixels out of gamut, ΔE2000 mean {:.2} max {:.2}",
        path.display(),
        human_size(size),
        started.elapsed().as_secs_f64() * 1e3,
        100.0 * stats.out_of_gamut_share(),
        stats.delta_e.mean(),
        stats.delta_e.max
    );
    if stats.nonfinite > 0 {
        line.push_str(&format!(", {} non-finite pixels written black", stats.nonfinite));
    }
    line.push(')');
    say(line);
}

/// Makes sure `dir` exists, naming it in the error.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create output folder {}", dir.display()))
}

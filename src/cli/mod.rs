//! The `spectone` command line: clap arguments (what was typed) turned into core options.
//!
//! `main.rs` parses ([`Cli::parse_args`]) and either runs a subcommand here ([`run`]) or starts the
//! viewer; this module never starts it. Every subcommand lives in its own file and returns
//! `anyhow::Result`; the error is printed once, with its whole cause chain and the flag that fixes
//! it ([`hints`]).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::core::formats::exr::compression::OutputCompression;
use crate::core::formats::exr::write::WriteOptions;
use crate::core::input::Input;
use crate::core::look::Look;
use crate::core::pipeline::XyzOptions;
use crate::core::render::export::BitDepth;
use crate::core::source::{CubeHolding, OpenOptions};
use crate::core::spectral::scene::SeedScene;
use crate::core::watch::WatchTarget;
use look::{KArgs, LookArgs, SpectralArgs};

mod accuracy;
mod band_formats;
mod batch;
mod batch_commands;
mod compare;
mod convert;
mod hints;
mod info;
pub mod look;
mod parse;
pub(crate) mod render;
mod spectrum;
mod table;
mod xyz;

const EXAMPLES: &str = "\
Examples:
  spectone                                   open the viewer on the built-in seed scene
  spectone cube.npy --wavelengths 400:700:10 open a NumPy cube in the viewer
  spectone scene.exr --k 0.05 --gamut oklch  open the viewer at these settings, for this run only
  spectone render --k 1 -o seed_k1.png       the seed scene at k = 1, clamped, like the original page
  spectone render --k 0.01 --primaries srgb --transfer srgb -o seed.png
  spectone table -o out/                     the original page's k-table (PNG + JPEG, index.html)";

/// Spectral images to displayable colour: CIE XYZ, tone mapping, gamut handling, PNG/JPEG.
#[derive(Debug, Parser)]
#[command(name = "spectone", version, about, after_help = EXAMPLES, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Image to open in the viewer (default: the built-in seed scene).
    file: Option<PathBuf>,
    /// Show FILE and reload it whenever it changes on disk; for a folder, show its newest
    /// spectral file (as a renderer writes frame after frame).
    #[arg(long, value_name = "FILE|DIR", conflicts_with = "file")]
    watch: Option<PathBuf>,
    /// Compare the image in the viewer with this reference image (of the same size).
    #[arg(long, value_name = "REF")]
    compare: Option<PathBuf>,
    /// How the viewer opens files (`spectone cube.npy --wavelengths 400:700:10`).
    #[command(flatten)]
    open: info::FileArgs,
    #[command(flatten)]
    k: KArgs,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    xyz: SpectralArgs,
    /// The look options that were typed (the viewer's controls for this run).
    #[arg(skip)]
    typed: Look,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Convert one image (default: the seed scene), or many (-o TEMPLATE), to PNG or JPEG.
    Render(render::RenderArgs),
    /// The original page's k-table: one PNG and one JPEG per k, index.html and a contact sheet.
    Table(table::TableArgs),
    /// Describe an image file: size, windows, layout, bands, attributes, statistics.
    Info(info::InfoArgs),
    /// Write an image's CIE XYZ (before tone mapping) as a float OpenEXR.
    Xyz(xyz::XyzArgs),
    /// Write an image (or the seed scene, binned) as a spectral OpenEXR.
    Convert(convert::ConvertArgs),
    /// Error and time of every XYZ integration method, and the seed scene's bin-width study.
    Accuracy(accuracy::AccuracyArgs),
    /// Per-pixel error between two images (ΔE2000, FLIP, XYZ, spectral): figures and a heat map.
    Compare(compare::CompareArgs),
    /// The stored spectrum of a pixel, or the mean and σ of a region, as CSV.
    Spectrum(spectrum::SpectrumArgs),
}

/// The input image: a file, or the seed scene when absent or `seed`.
#[derive(Debug, Clone, Args)]
pub struct InputArgs {
    /// Input file (any format spectone reads: see `--help`); omit or write `seed` for the
    /// built-in scene.
    #[arg(long_help = input_help("Input file", "; omit or write `seed` for the built-in scene"))]
    pub input: Option<PathBuf>,
    /// Size of the seed scene, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "512x512", value_parser = parse::size)]
    pub size: SeedScene,
    #[command(flatten)]
    pub xyz: SpectralArgs,
    #[command(flatten)]
    pub file: info::FileArgs,
}

impl InputArgs {
    /// The image to open (a folder's band order is printed on stderr).
    pub fn input(&self) -> Input {
        if let Some(path) = &self.input {
            band_formats::note_folder_order(path);
        }
        Input::named(self.input.as_deref(), self.size, self.file.open_options())
    }

    /// The options that decide XYZ.
    pub fn xyz_options(&self) -> XyzOptions {
        self.xyz.options()
    }
}

/// How `xyz` and `convert` write an OpenEXR file.
#[derive(Debug, Clone, Args)]
pub struct ExrWriteArgs {
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Compression of a written .exr: none, rle, zips, zip, piz, pxr24 (24-bit FLOAT, lossy) or
    /// b44 (stores FLOAT as is).
    #[arg(long, default_value_t = OutputCompression::Zip)]
    pub compression: OutputCompression,
}

impl ExrWriteArgs {
    /// The writer's options.
    pub fn options(&self) -> WriteOptions {
        WriteOptions { force: self.force, compression: self.compression }
    }
}

/// How `render` and `table` write PNG and JPEG files.
#[derive(Debug, Clone, Args)]
pub struct ImageWriteArgs {
    /// PNG bits per channel: 8 or 16.
    #[arg(long, default_value = "8", value_parser = parse::bit_depth)]
    pub bit_depth: BitDepth,
    /// JPEG quality, 1–100.
    #[arg(long, default_value_t = 95, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub quality: u8,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// A progress bar on a terminal, hidden otherwise.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Human-readable byte count.
pub fn human_size(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{:.1} MiB", bytes as f64 / (1u64 << 20) as f64)
    } else if bytes >= 1 << 10 {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    } else {
        format!("{bytes} B")
    }
}

impl Cli {
    /// Parses the process's arguments (clap exits with 2 on a usage error). Restores the default
    /// SIGPIPE action first, so `spectone info FILE | head` ends quietly.
    pub fn parse_args() -> Self {
        restore_default_sigpipe();
        Self::parse_from_args(std::env::args_os()).unwrap_or_else(|e| e.exit())
    }

    /// Parses `args` (the program's name first), noting which look options were typed.
    pub fn parse_from_args<I, T>(args: I) -> Result<Self, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString> + Clone,
    {
        let matches = Self::definition().try_get_matches_from(args)?;
        let mut cli = Self::from_arg_matches(&matches)?;
        cli.typed = look::typed(&matches, &cli.xyz, &cli.k, &cli.look);
        Ok(cli)
    }

    /// The command line's definition: clap's, with the look options under their own heading.
    pub fn definition() -> clap::Command {
        look::with_headings(Self::command())
    }

    /// What to run: a subcommand, or the viewer when none was given.
    pub fn into_action(self) -> Action {
        match self.command {
            Some(command) => Action::Subcommand(command),
            None => Action::Viewer(Viewer {
                file: self.file,
                open: OpenOptions { holding: CubeHolding::WholeIfItFits, ..self.open.open_options() },
                watch: self.watch.map(watch_target),
                compare: self.compare,
                look: self.typed,
            }),
        }
    }
}

/// What the command line asks for.
#[derive(Debug)]
pub enum Action {
    /// Run this subcommand ([`run`]).
    Subcommand(Command),
    /// Open the viewer.
    Viewer(Viewer),
}

/// What the viewer was asked to open, when no subcommand was given.
#[derive(Debug, Clone)]
pub struct Viewer {
    /// The file to open (the seed scene without one).
    pub file: Option<PathBuf>,
    /// How to open files: `--layer`, `--max-memory`, `--wavelengths`.
    pub open: OpenOptions,
    /// `--watch`: reload this file, or a folder's newest spectral file, when it changes.
    pub watch: Option<WatchTarget>,
    /// `--compare`: the reference image to compare with.
    pub compare: Option<PathBuf>,
    /// The look options typed: they set the viewer's controls for this run.
    pub look: Look,
}

/// Runs a subcommand and prints any error once, with its whole cause chain and the flag that fixes
/// it. Exit code 1 for runtime errors.
pub fn run(command: Command) -> ExitCode {
    exit_code(match command {
        Command::Render(args) => batch::run(&args),
        Command::Table(args) => table::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Xyz(args) => batch::run(&args),
        Command::Convert(args) => batch::run(&args),
        Command::Accuracy(args) => accuracy::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
    })
}

/// Success, or the error printed once (`spectone: error: …`) and exit code 1. A broken pipe is
/// success: the reader of the output went away, as with `| head`.
pub fn exit_code(result: Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                if io.kind() == std::io::ErrorKind::BrokenPipe {
                    return ExitCode::SUCCESS;
                }
            }
            eprintln!("spectone: error: {}", hints::describe(&e));
            ExitCode::from(1)
        }
    }
}

/// `spectone info FILE | head` closes the pipe early. Rust ignores SIGPIPE, so the next
/// `println!` would panic on the broken pipe; with the default action the process ends quietly,
/// as every Unix filter does. (Errors that *return* a broken pipe are also treated as success,
/// in [`exit_code`].)
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// `--watch PATH`: a folder is watched for its newest spectral file, anything else as a file.
fn watch_target(path: PathBuf) -> WatchTarget {
    if path.is_dir() {
        WatchTarget::Folder(path)
    } else {
        WatchTarget::File(path)
    }
}

/// The long help of an input argument: `what`, the formats spectone reads (the registry's
/// list, so that a new format is named here too), then `tail`.
pub(super) fn input_help(what: &str, tail: &str) -> String {
    format!("{what}: a {}{tail}", crate::core::formats::registry::list())
}

//! `spectone xyz`: an image's CIE XYZ before tone mapping, as float X, Y, Z OpenEXR channels, so
//! other tools can check spectone's integration.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::batch::{say, BatchArgs};
use super::{human_size, ExrWriteArgs, InputArgs};
use crate::core::colour::exposure::Exposure;
use crate::core::pipeline::Pipeline;

/// Arguments of `spectone xyz`.
#[derive(Debug, Clone, Args)]
pub struct XyzArgs {
    #[command(flatten)]
    pub(super) input: InputArgs,
    /// Output .exr file. With several inputs a template: {stem}, {index}.
    #[arg(short, long)]
    pub(super) output: PathBuf,
    #[command(flatten)]
    pub(super) write: ExrWriteArgs,
    #[command(flatten)]
    pub(super) batch: BatchArgs,
}

/// Runs `spectone xyz` on one input (a batch runs this per input: [`super::batch`]).
pub fn run(args: &XyzArgs) -> Result<()> {
    let input = args.input.input().streamed();
    let mut pipeline = Pipeline::new();
    let (_, file_exposure) = pipeline.source(&input)?;
    let written = pipeline.write_xyz_exr(&input, &args.input.xyz_options(), &args.output, args.write.options())?;
    let (width, height) = written.size;
    say(format!(
        "wrote {} ({}, {width}×{height} float X,Y,Z, before tone mapping)",
        args.output.display(),
        human_size(written.bytes),
    ));
    if file_exposure != Exposure::NONE {
        say(format!("the file's EV attribute ({file_exposure} EV) is not applied: these are the physical values"));
    }
    Ok(())
}

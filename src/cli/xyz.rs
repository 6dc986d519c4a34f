//! `spectone xyz`: an image's CIE XYZ before tone mapping, as float X, Y, Z OpenEXR channels, so
//! other tools can check spectone's integration.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::{human_size, InputArgs};
use crate::core::exposure::Exposure;
use crate::core::exr::write::write_xyz_exr;
use crate::core::pipeline::compute_xyz;

/// Arguments of `spectone xyz`.
#[derive(Debug, Args)]
pub struct XyzArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Output .exr file.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// Runs `spectone xyz`.
pub fn run(args: &XyzArgs) -> Result<()> {
    let opened = args.input.open()?;
    let xyz = compute_xyz(&opened.source, &args.input.xyz_options()).map_err(anyhow::Error::msg)?;
    let size = write_xyz_exr(&xyz.xyz, &args.output, args.force)?;
    println!(
        "wrote {} ({}, {}×{} float X,Y,Z, before tone mapping)",
        args.output.display(),
        human_size(size),
        xyz.xyz.width(),
        xyz.xyz.height()
    );
    if opened.exposure != Exposure::NONE {
        println!("the file's EV attribute ({} EV) is not applied: these are the physical values", opened.exposure);
    }
    Ok(())
}

//! `spectone convert`: write an input (any spectral input, or the seed scene binned at
//! `--bands`) as a spectral OpenEXR in the Fichet et al. (JCGT 2021) layout, or as ENVI.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use super::batch::{say, BatchArgs};
use super::{human_size, ExrWriteArgs, InputArgs};
use crate::core::formats::envi::write_envi;
use crate::core::formats::exr::write::{write_bispectral_exr, write_spectral_exr};
use crate::core::formats::registry::{named, Reader};
use crate::core::pipeline::Pipeline;
use crate::core::source::Source;
use crate::core::spectral::bins::Bins;

/// Arguments of `spectone convert`.
#[derive(Debug, Clone, Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    pub(super) input: InputArgs,
    /// Output file (after the input): a spectral .exr, or ENVI (`OUT.hdr` or `OUT.img`, written as
    /// the pair OUT.hdr + OUT.img). With -o, this is one more input.
    pub(super) output: Option<PathBuf>,
    /// Output for every input, a template: {stem}, {index} (e.g. -o 'out/{stem}.exr'); then every
    /// path given is an input.
    #[arg(short = 'o', long = "output", value_name = "TEMPLATE")]
    pub(super) output_template: Option<PathBuf>,
    /// Bins for the seed scene: start:stop:step in nm (e.g. 380:800:1).
    #[arg(long, value_parser = super::parse::bands, default_value = "380:800:5")]
    bands: Bins,
    #[command(flatten)]
    pub(super) write: ExrWriteArgs,
    #[command(flatten)]
    pub(super) batch: BatchArgs,
}

/// Whether `output` names ENVI (`.hdr` or a data extension) rather than EXR; an output named
/// like a format `convert` does not write (`.npy`, `.tif`) is refused.
pub fn is_envi_output(output: &std::path::Path) -> Result<bool> {
    match named(output) {
        Some(format) if !format.written => {
            bail!(
                "{}: convert writes spectral OpenEXR (.exr) or ENVI (.hdr + .img), not {}",
                output.display(),
                format.name
            )
        }
        format => Ok(format.is_some_and(|f| f.reader == Reader::Envi)),
    }
}

/// Runs `spectone convert` on one input (a batch runs this per input: [`super::batch`]).
pub fn run(args: &ConvertArgs) -> Result<()> {
    let Some(output) = &args.output else {
        bail!("missing output file: spectone convert IN OUT.exr (IN may be `seed`)");
    };
    let input = args.input.input();
    let (source, _) = Pipeline::new().source(&input)?;
    let envi = is_envi_output(output)?;
    let exr = args.write.options();
    let size = match &*source {
        Source::Seed(scene) if envi => write_envi(&scene.binned(&args.bands), output, args.write.force)?,
        Source::Spectral(image) if envi => write_envi(image, output, args.write.force)?,
        Source::Bispectral(_) if envi => bail!("{input}: bispectral images convert to spectral EXR only"),
        Source::Seed(scene) => write_spectral_exr(&scene.binned(&args.bands), output, exr)?,
        Source::Spectral(image) => write_spectral_exr(image, output, exr)?,
        Source::Bispectral(image) => write_bispectral_exr(image, output, exr)?,
        Source::Colour(_) => bail!("{input} is a colour image; only spectral inputs convert to spectral EXR"),
        Source::Streamed(cube) => return Err(cube.needs_whole_cube("convert").into()),
    };
    say(format!("wrote {} ({})", output.display(), human_size(size)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn the_output_name_picks_envi_or_exr_and_refuses_formats_convert_does_not_write() {
        let envi = |name: &str| is_envi_output(Path::new(name)).map_err(|e| e.to_string());
        assert_eq!(envi("out.hdr"), Ok(true));
        assert_eq!(envi("out.IMG"), Ok(true));
        assert_eq!(envi("out.bil"), Ok(true));
        assert_eq!(envi("out.exr"), Ok(false));
        assert_eq!(envi("out"), Ok(false), "no extension: EXR, as before");
        let refused = envi("out.npy").unwrap_err();
        assert_eq!(
            refused,
            "out.npy: convert writes spectral OpenEXR (.exr) or ENVI (.hdr + .img), not NumPy H×W×B cube (.npy)"
        );
        assert!(envi("out.tif").is_err());
    }
}

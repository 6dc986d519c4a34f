//! `render`, `xyz` and `convert` as batch commands: each item runs the subcommand's own
//! single-file code with the item's input and output. (A module of its own, beside `batch`: the
//! subcommands use `batch`'s flags and printing, so `batch` itself must not name them.)

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use indicatif::ProgressBar;

use super::batch::{BatchArgs, BatchCommand, CommonArgs, JobHolding};
use crate::cli::convert::{self, ConvertArgs};
use crate::cli::render::{self, RenderArgs};
use crate::cli::xyz::{self, XyzArgs};
use crate::cli::InputArgs;
use crate::core::formats::envi::EnviPair;
use crate::core::look::KChoice;
use crate::core::render::export::encoding_bytes_per_pixel;

/// The typed inputs of a command whose first input is in [`InputArgs`].
fn typed_inputs(input: &InputArgs, batch: &BatchArgs) -> Vec<PathBuf> {
    input.input.iter().chain(&batch.more).cloned().collect()
}

/// `input` with the item's path.
fn with_path(input: &InputArgs, path: &Path) -> InputArgs {
    InputArgs { input: Some(path.to_path_buf()), ..input.clone() }
}

impl BatchCommand for RenderArgs {
    fn common(&self) -> CommonArgs<'_> {
        CommonArgs { name: "render", batch: &self.batch, input: &self.input, force: self.write.force }
    }
    fn typed(&self) -> Result<(Vec<PathBuf>, PathBuf)> {
        Ok((typed_inputs(&self.input, &self.batch), self.output.clone()))
    }
    fn k_label(&self) -> Option<String> {
        Some(match self.tone.k {
            KChoice::Fixed(k) => k.to_string(),
            KChoice::Auto => "auto".to_string(),
        })
    }
    fn job_holding(&self) -> JobHolding {
        JobHolding::Streamed { output_per_pixel: encoding_bytes_per_pixel(self.write.bit_depth) }
    }
    fn run_one(&self, input: &Path, output: &Path, bar: Option<&ProgressBar>) -> Result<()> {
        render::render_file(self, &with_path(&self.input, input), output, bar)
    }
}

impl BatchCommand for XyzArgs {
    fn common(&self) -> CommonArgs<'_> {
        CommonArgs { name: "xyz", batch: &self.batch, input: &self.input, force: self.write.force }
    }
    fn typed(&self) -> Result<(Vec<PathBuf>, PathBuf)> {
        Ok((typed_inputs(&self.input, &self.batch), self.output.clone()))
    }
    fn job_holding(&self) -> JobHolding {
        JobHolding::Streamed { output_per_pixel: 0 }
    }
    fn run_one(&self, input: &Path, output: &Path, _bar: Option<&ProgressBar>) -> Result<()> {
        let mut item = self.clone();
        item.input = with_path(&self.input, input);
        item.output = output.to_path_buf();
        xyz::run(&item)
    }
}

impl BatchCommand for ConvertArgs {
    fn common(&self) -> CommonArgs<'_> {
        CommonArgs { name: "convert", batch: &self.batch, input: &self.input, force: self.write.force }
    }
    /// With `-o`, every path typed is an input; without, `IN OUT` as before.
    fn typed(&self) -> Result<(Vec<PathBuf>, PathBuf)> {
        if let Some(template) = &self.output_template {
            let inputs = self.input.input.iter().chain(&self.output).chain(&self.batch.more).cloned().collect();
            return Ok((inputs, template.clone()));
        }
        if !self.batch.more.is_empty() || self.batch.from_list.is_some() {
            bail!("several inputs need their outputs named with -o TEMPLATE, e.g. -o 'out/{{stem}}.exr'");
        }
        let Some(output) = &self.output else {
            bail!("missing output file: spectone convert IN OUT.exr (IN may be `seed`), or -o TEMPLATE for several inputs");
        };
        Ok((self.input.input.iter().cloned().collect(), output.clone()))
    }
    fn written_files(&self, output: &Path) -> Vec<PathBuf> {
        // A refused output name writes nothing; its item fails with the reason when it runs.
        if convert::is_envi_output(output).unwrap_or(false) {
            let pair = EnviPair::for_output(output);
            vec![pair.header, pair.data]
        } else {
            vec![output.to_path_buf()]
        }
    }
    fn run_one(&self, input: &Path, output: &Path, _bar: Option<&ProgressBar>) -> Result<()> {
        let mut item = self.clone();
        item.input = with_path(&self.input, input);
        item.output = Some(output.to_path_buf());
        convert::run(&item)
    }
}

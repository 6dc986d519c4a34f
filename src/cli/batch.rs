//! `render`, `xyz` and `convert` over many inputs: `A.exr B.exr …` or `--from-list FILE`, with
//! `-o` as a template ([`output_template`]), `--jobs N`, `--shard I/N`. One input keeps the
//! single-file behaviour exactly (an existing output is an error); in a batch an existing output
//! is skipped and reported unless `--force`, output folders are made, a failing input does not stop the others, and the
//! run ends with exit 1 and the list of failures. Writes are atomic, so nothing partial is left.
//! See docs/batch.md.

use std::collections::HashMap;
use std::fmt::Display;
use std::num::NonZeroUsize;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{MultiProgress, ProgressBar};

use self::inputs::{read_list, Listed, Origin, Shard};
pub use self::jobs::JobHolding;
use self::jobs::{available_cores, job_count, job_memory};
use self::output_template::{stem_of, Fields, OutputTemplate};
use self::runner::{run_jobs, Bars, ItemFailure, Outcome};
use super::{human_size, InputArgs};
use crate::core::input::SEED_WORD;

mod inputs;
mod jobs;
mod output_template;
mod runner;

/// The batch flags of `render`, `xyz` and `convert`.
#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// More inputs: with several, -o is a template with {stem}, {k} (render), {index}
    /// (e.g. -o 'out/{stem}_k{k}.png'); see docs/batch.md.
    #[arg(value_name = "MORE")]
    pub more: Vec<PathBuf>,
    /// Read inputs from FILE (`-` for standard input): one path a line; blank lines and lines
    /// starting with # are skipped.
    #[arg(long, value_name = "FILE")]
    pub from_list: Option<PathBuf>,
    /// Files worked on at once (default: as many as the cores and the memory budget allow).
    #[arg(long, value_name = "N", value_parser = jobs::parse_jobs)]
    pub jobs: Option<NonZeroUsize>,
    /// Take only the I-th of N shards of the inputs (1 ≤ I ≤ N): the inputs at positions
    /// I, I+N, I+2N, … of the list, for job arrays on several machines.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
}

/// What the arguments of every batch command have alike, and all that [`run`] reads of them
/// besides the typed paths.
pub struct CommonArgs<'a> {
    /// The subcommand's name, for messages.
    pub name: &'static str,
    /// Its batch flags.
    pub batch: &'a BatchArgs,
    /// Its input options (seed size, `--max-memory`).
    pub input: &'a InputArgs,
    /// Whether `--force` was given.
    pub force: bool,
}

/// A subcommand that makes one output from one input, and so can run over many.
pub trait BatchCommand: Sync {
    /// Its name, batch flags, input options and `--force`.
    fn common(&self) -> CommonArgs<'_>;
    /// The subcommand's name, for messages.
    fn name(&self) -> &'static str {
        self.common().name
    }
    /// Its batch flags.
    fn batch(&self) -> &BatchArgs {
        self.common().batch
    }
    /// Its input options (seed size, `--max-memory`).
    fn input_args(&self) -> &InputArgs {
        self.common().input
    }
    /// Whether `--force` was given.
    fn force(&self) -> bool {
        self.common().force
    }
    /// The input paths typed on the command line (none for the seed scene) and the output (`-o`).
    fn typed(&self) -> Result<(Vec<PathBuf>, PathBuf)>;
    /// `{k}` in file names, for commands that have a k.
    fn k_label(&self) -> Option<String> {
        None
    }
    /// The files writing `output` makes (an ENVI output is a pair).
    fn written_files(&self, output: &Path) -> Vec<PathBuf> {
        vec![output.to_path_buf()]
    }
    /// What one job holds, for the `--jobs` default: the whole cube unless the command streams.
    fn job_holding(&self) -> JobHolding {
        JobHolding::WholeCube
    }
    /// Runs on one input; `bar` is the file's progress bar in a batch.
    fn run_one(&self, input: &Path, output: &Path, bar: Option<&ProgressBar>) -> Result<()>;
}

/// One input of a batch and its output.
#[derive(Debug)]
struct Planned {
    input: Listed,
    output: PathBuf,
}

/// Runs `command` on one input as before, or as a batch.
pub fn run(command: &impl BatchCommand) -> Result<()> {
    let batch = command.batch();
    let (typed, output) = command.typed()?;
    let template = OutputTemplate::parse(&output)?;
    if command.k_label().is_none() {
        template.require_no_k(command.name())?;
    }
    if batch.from_list.is_none() && batch.shard.is_none() && typed.len() <= 1 {
        let input = typed.into_iter().next().unwrap_or_else(|| PathBuf::from(SEED_WORD));
        let k = command.k_label();
        let output = template.expand(Fields { stem: &stem_of(&input), k: k.as_deref(), index: 1 });
        return command.run_one(&input, &output, None);
    }
    let mut inputs: Vec<Listed> = typed.into_iter().map(|path| Listed { path, origin: Origin::Argument }).collect();
    if let Some(list) = &batch.from_list {
        inputs.extend(read_list(list)?);
    }
    let plan = plan(command, &template, inputs)?;
    run_batch(command, plan)
}

/// Every input's output, checked before anything runs: no two inputs may write the same file and
/// no output may be an input. Then `--shard` keeps its part.
fn plan(command: &impl BatchCommand, template: &OutputTemplate, inputs: Vec<Listed>) -> Result<Vec<Planned>> {
    let k = command.k_label();
    let total = inputs.len();
    let planned: Vec<(usize, Planned)> = inputs
        .into_iter()
        .enumerate()
        .map(|(i, input)| {
            let output = template.expand(Fields { stem: &stem_of(&input.path), k: k.as_deref(), index: i + 1 });
            (i + 1, Planned { input, output })
        })
        .collect();
    let mut writers: HashMap<PathBuf, &Listed> = HashMap::new();
    let inputs: HashMap<PathBuf, &Listed> = planned.iter().map(|(_, p)| (normal(&p.input.path), &p.input)).collect();
    for (_, p) in &planned {
        for file in command.written_files(&p.output) {
            let key = normal(&file);
            if let Some(first) = writers.insert(key.clone(), &p.input) {
                bail!(
                    "-o `{}` gives {} for two inputs: {first} and {} (add {{stem}} or {{index}}, or a folder)",
                    template.text(),
                    file.display(),
                    p.input
                );
            }
            if let Some(input) = inputs.get(&key) {
                bail!("-o `{}` would overwrite the input {input} with the output of {}", template.text(), p.input);
            }
        }
    }
    let shard = command.batch().shard;
    let kept: Vec<Planned> =
        planned.into_iter().filter(|(pos, _)| shard.is_none_or(|s| s.takes(*pos))).map(|(_, p)| p).collect();
    if let Some(shard) = shard {
        say(format!("shard {shard}: {} of {total} inputs", kept.len()));
    }
    Ok(kept)
}

/// `path` made absolute and without `.` and `..` (lexically), so two spellings of one file
/// compare equal.
fn normal(path: &Path) -> PathBuf {
    let absolute = std::env::current_dir().map(|d| d.join(path)).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in absolute.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// Skips existing outputs (unless `--force`), runs the rest, and reports.
fn run_batch(command: &impl BatchCommand, plan: Vec<Planned>) -> Result<()> {
    let started = Instant::now();
    let (todo, skipped): (Vec<Planned>, Vec<Planned>) =
        plan.into_iter().partition(|p| command.force() || !command.written_files(&p.output).iter().any(|f| f.exists()));
    for p in &skipped {
        say(format!("skipped {}: {} exists (use --force to overwrite)", p.input, p.output.display()));
    }
    let options = command.input_args().file.open_options();
    let (budget, seed, holding) = (options.max_memory, command.input_args().size, command.job_holding());
    let largest = todo.iter().map(|p| job_memory(&p.input.path, seed, holding, &options)).max().unwrap_or(0);
    let count = job_count(command.batch().jobs, todo.len(), available_cores(), budget, largest);
    if !todo.is_empty() {
        let why = match command.batch().jobs {
            Some(_) => "--jobs".to_string(),
            None => format!(
                "{} cores; the largest job needs up to {} of the {} budget",
                available_cores(),
                human_size(largest),
                human_size(budget)
            ),
        };
        say(format!(
            "{}: {} inputs, {} at a time, {} thread{} each ({why})",
            command.name(),
            todo.len(),
            count.jobs,
            count.threads_per_job,
            if count.threads_per_job == 1 { "" } else { "s" }
        ));
    }
    let bars = Bars::new(todo.len());
    let outcomes = {
        let _active = ActiveBars::set(bars.multi());
        run_jobs(
            &todo,
            count,
            &bars,
            |p| p.input.path.display().to_string(),
            |all| tally(all, skipped.len()),
            |p, bar| run_item(command, p, bar),
        )
    };
    bars.finish();
    let failures: Vec<(&Planned, &ItemFailure)> =
        todo.iter().zip(&outcomes).filter_map(|(p, o)| o.as_ref().err().map(|e| (p, e))).collect();
    say(format!(
        "{}: {} written, {} skipped, {} failed, {:.1} s",
        command.name(),
        todo.len() - failures.len(),
        skipped.len(),
        failures.len(),
        started.elapsed().as_secs_f64()
    ));
    if failures.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = failures.iter().map(|(p, e)| format!("  {}: {}", p.input, why(p, e))).collect();
    let total = todo.len() + skipped.len();
    bail!("{} of {total} inputs failed:\n{}", failures.len(), list.join("\n"))
}

/// One file of the batch; its failure is printed at once and kept for the summary.
fn run_item(command: &impl BatchCommand, p: &Planned, bar: &ProgressBar) -> Outcome {
    let folder = p.output.parent().filter(|f| !f.as_os_str().is_empty());
    let made = folder.map_or(Ok(()), |f| {
        std::fs::create_dir_all(f).with_context(|| format!("cannot create output folder {}", f.display()))
    });
    made.and_then(|()| command.run_one(&p.input.path, &p.output, Some(bar))).map_err(|e| {
        let failure = ItemFailure::Failed(e);
        warn(format!("failed: {}: {}", p.input, why(p, &failure)));
        failure
    })
}

/// Why `p` failed, as printed: the whole cause chain and the flag that fixes it. Most errors name
/// their file already; the item's name (with its list line) stands before it instead.
fn why(p: &Planned, failure: &ItemFailure) -> String {
    let text = match failure {
        ItemFailure::Failed(e) => super::hints::describe(e),
        other => other.to_string(),
    };
    text.strip_prefix(&format!("{}: ", p.input.path.display())).map_or(text.clone(), str::to_string)
}

/// The overall bar's text: how many failed and were skipped so far.
fn tally(all: &[Option<Outcome>], skipped: usize) -> String {
    let failed = all.iter().flatten().filter(|o| o.is_err()).count();
    format!("{failed} failed, {skipped} skipped")
}

/// The bars being drawn, if any: lines printed meanwhile go around them ([`say`]).
static ACTIVE: Mutex<Option<MultiProgress>> = Mutex::new(None);

/// Registers the bars for [`say`] until dropped.
struct ActiveBars;

impl ActiveBars {
    fn set(multi: &MultiProgress) -> Self {
        *ACTIVE.lock().unwrap_or_else(|e| e.into_inner()) = Some(multi.clone());
        ActiveBars
    }
}

impl Drop for ActiveBars {
    fn drop(&mut self) {
        *ACTIVE.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}

/// Prints a line on stdout; while a batch draws its bars, they are cleared first and redrawn
/// after, so neither garbles the other.
pub fn say(line: impl Display) {
    let active = ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).clone();
    match active {
        Some(multi) => multi.suspend(|| println!("{line}")),
        None => println!("{line}"),
    }
}

/// [`say`] on stderr.
fn warn(line: impl Display) {
    let active = ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).clone();
    match active {
        Some(multi) => multi.suspend(|| eprintln!("{line}")),
        None => eprintln!("{line}"),
    }
}

//! Running the jobs of a batch, with their progress bars. With one job the files run one after
//! the other on this thread and each uses every core (rayon's global pool). With N jobs, N
//! threads take the next file as they finish one, each inside its own rayon pool of cores / N
//! threads, so that nested parallel work does not multiply the threads by N. A panic is that
//! file's failure, not the batch's end.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use thiserror::Error;

use super::jobs::JobCount;

/// The overall bar and the per-file bars, drawn on stderr when it is a terminal.
pub struct Bars {
    multi: MultiProgress,
    overall: ProgressBar,
}

impl Bars {
    /// Bars for `files` files; hidden when stderr is not a terminal.
    pub fn new(files: usize) -> Self {
        use std::io::IsTerminal;
        let target =
            if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let multi = MultiProgress::with_draw_target(target);
        let overall = multi.add(ProgressBar::new(files as u64));
        if let Ok(style) = ProgressStyle::with_template("batch [{bar:30}] {pos}/{len} {msg} {elapsed}") {
            overall.set_style(style.progress_chars("=> "));
        }
        Self { multi, overall }
    }

    /// What prints lines while bars are drawn (it clears them, prints, and redraws).
    pub fn multi(&self) -> &MultiProgress {
        &self.multi
    }

    /// A spinner for one file, named by `name`, above the overall bar.
    fn file_bar(&self, name: String) -> ProgressBar {
        let bar = self.multi.insert_before(&self.overall, ProgressBar::new_spinner());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {prefix} {msg} {elapsed}") {
            bar.set_style(style);
        }
        bar.set_prefix(name);
        bar.enable_steady_tick(Duration::from_millis(120));
        bar
    }

    /// One more file done; `summary` says how the batch stands.
    fn done(&self, summary: String) {
        self.overall.inc(1);
        self.overall.set_message(summary);
    }

    /// Removes every bar.
    pub fn finish(&self) {
        self.overall.finish_and_clear();
        let _ = self.multi.clear();
    }
}

/// The result of one file: `Err` says why it failed.
pub type Outcome = Result<(), ItemFailure>;

/// Why one item of a batch has no output.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ItemFailure {
    /// Its work returned this error (printed with its causes and hint by the caller).
    #[error("{0}")]
    Failed(anyhow::Error),
    /// Its work panicked, with the panic's text (a bug, reported as that file's failure).
    #[error("internal error (panic): {0}")]
    Panicked(String),
    /// No job took it (a job thread ended early).
    #[error("not run")]
    NotRun,
}

/// Runs `work` on every item with `count` jobs and returns the outcomes in item order.
/// `name` names an item on its bar; `tally` turns the outcomes so far into the overall bar's text.
pub fn run_jobs<T: Sync>(
    items: &[T],
    count: JobCount,
    bars: &Bars,
    name: impl Fn(&T) -> String + Sync,
    tally: impl Fn(&[Option<Outcome>]) -> String + Sync,
    work: impl Fn(&T, &ProgressBar) -> Outcome + Sync,
) -> Vec<Outcome> {
    let outcomes: Mutex<Vec<Option<Outcome>>> = Mutex::new(items.iter().map(|_| None).collect());
    let one = |i: usize| {
        let bar = bars.file_bar(name(&items[i]));
        let outcome = catch_unwind(AssertUnwindSafe(|| work(&items[i], &bar))).unwrap_or_else(|panic| {
            let what =
                panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned());
            Err(ItemFailure::Panicked(what.unwrap_or_default()))
        });
        bar.finish_and_clear();
        bars.multi.remove(&bar);
        let mut all = outcomes.lock().unwrap_or_else(|e| e.into_inner());
        all[i] = Some(outcome);
        bars.done(tally(&all));
    };
    if count.jobs <= 1 {
        (0..items.len()).for_each(&one);
    } else {
        let next = AtomicUsize::new(0);
        std::thread::scope(|scope| {
            for _ in 0..count.jobs.min(items.len()) {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(count.threads_per_job).build().ok();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= items.len() {
                            break;
                        }
                        match &pool {
                            Some(pool) => pool.install(|| one(i)),
                            None => one(i),
                        }
                    }
                });
            }
        });
    }
    let all = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
    all.into_iter().map(|o| o.unwrap_or(Err(ItemFailure::NotRun))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_runs_once_in_order_and_a_panic_is_its_failure() {
        let items: Vec<usize> = (0..20).collect();
        for jobs in [1, 3] {
            let count = JobCount { jobs, threads_per_job: 1 };
            let runs = AtomicUsize::new(0);
            let outcomes = run_jobs(
                &items,
                count,
                &Bars::new(items.len()),
                |i| i.to_string(),
                |_| String::new(),
                |&i, _| {
                    runs.fetch_add(1, Ordering::Relaxed);
                    match i {
                        7 => panic!("item seven"),
                        9 => Err(ItemFailure::Failed(anyhow::anyhow!("nine is bad"))),
                        _ => Ok(()),
                    }
                },
            );
            assert_eq!(runs.load(Ordering::Relaxed), 20);
            assert!(matches!(&outcomes[9], Err(ItemFailure::Failed(e)) if e.to_string() == "nine is bad"));
            assert!(matches!(&outcomes[7], Err(ItemFailure::Panicked(what)) if what == "item seven"));
            assert_eq!(outcomes[7].as_ref().unwrap_err().to_string(), "internal error (panic): item seven");
            assert_eq!(outcomes.iter().filter(|o| o.is_ok()).count(), 18, "jobs {jobs}");
        }
    }

    #[test]
    fn each_job_runs_inside_its_own_pool() {
        let items: Vec<usize> = (0..6).collect();
        let count = JobCount { jobs: 2, threads_per_job: 3 };
        let threads = Mutex::new(Vec::new());
        run_jobs(
            &items,
            count,
            &Bars::new(6),
            |_| String::new(),
            |_| String::new(),
            |_, _| {
                threads.lock().unwrap().push(rayon::current_num_threads());
                Ok(())
            },
        );
        assert_eq!(*threads.lock().unwrap(), vec![3; 6]);
    }
}

//! Live reload (`--watch FILE|DIR`, File ▸ Watch this file): a [`FileWatcher`] reports changes on
//! its own thread; the app takes them each frame and asks the worker to read the file again.
//!
//! A file caught half-written (or deleted, or replaced by something unreadable) fails to open.
//! That is not an error: the last good image stays, the status bar says "waiting for a complete
//! file" and why the last try failed, and the next report or a retry after [`RETRY_AFTER`] tries
//! again.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant, SystemTime};

use crate::core::readable::CauseChain;
use crate::core::watch::{FileWatcher, WatchError, WatchEvent, WatchTarget, DEFAULT_DEBOUNCE};

/// How long after a failed open the file is tried again without a new report.
pub const RETRY_AFTER: Duration = Duration::from_millis(500);

/// The status bar's words while the watched file does not open.
pub const WAITING_TEXT: &str = "waiting for a complete file";

/// A running watch and what it saw.
#[derive(Debug)]
pub struct Watching {
    target: WatchTarget,
    _watcher: FileWatcher,
    events: Receiver<WatchEvent>,
    /// The file to read again now (set by a report or a due retry).
    due: Option<PathBuf>,
    /// When the last failed open is retried.
    retry_at: Option<Instant>,
    /// Why the last open of the watched file failed, while waiting.
    waiting_why: Option<String>,
    /// When a reloaded image last reached the screen (wall clock, for the status bar).
    last_reloaded: Option<SystemTime>,
    /// The watch's own trouble (the folder could not be listed, the OS watch failed).
    failed: Option<String>,
}

impl Watching {
    /// Starts watching `target`; every report wakes the window through `ctx`.
    pub fn start(target: WatchTarget, ctx: &egui::Context) -> Result<Self, WatchError> {
        let (tx, events) = mpsc::channel();
        let ctx = ctx.clone();
        let watcher = FileWatcher::start(target.clone(), DEFAULT_DEBOUNCE, move |event| {
            if tx.send(event).is_ok() {
                ctx.request_repaint();
            }
        })?;
        Ok(Self {
            target,
            _watcher: watcher,
            events,
            due: None,
            retry_at: None,
            waiting_why: None,
            last_reloaded: None,
            failed: None,
        })
    }

    /// What is watched.
    pub fn target(&self) -> &WatchTarget {
        &self.target
    }

    /// The file to read again now, if a report came or a retry is due.
    pub fn take_due(&mut self, ctx: &egui::Context) -> Option<PathBuf> {
        for event in self.events.try_iter() {
            match event {
                WatchEvent::Reload(path) => {
                    self.due = Some(path);
                    self.failed = None;
                }
                WatchEvent::Failed(e) => self.failed = Some(CauseChain(&e).to_string()),
            }
        }
        if let Some(at) = self.retry_at {
            let now = Instant::now();
            if now < at {
                ctx.request_repaint_after(at - now);
            } else if self.due.is_none() {
                self.due = self.retry_file();
            }
        }
        let due = self.due.take();
        if due.is_some() {
            self.retry_at = None;
        }
        due
    }

    /// The file a retry reads: the watched one, or the folder's newest.
    fn retry_file(&self) -> Option<PathBuf> {
        match &self.target {
            WatchTarget::File(file) => Some(file.clone()),
            WatchTarget::Folder(folder) => crate::core::watch::newest_spectral_file(folder).ok().flatten(),
        }
    }

    /// Whether `path` is (or may be) the watched image, so a failed open of it means "wait".
    pub fn covers(&self, path: &Path) -> bool {
        match &self.target {
            WatchTarget::File(file) => file == path,
            WatchTarget::Folder(folder) => path.parent() == Some(folder.as_path()),
        }
    }

    /// The watched file did not open (`why`): try again after [`RETRY_AFTER`].
    pub fn open_failed(&mut self, why: String) {
        self.retry_at = Some(Instant::now() + RETRY_AFTER);
        self.waiting_why = Some(why);
    }

    /// A reloaded image reached the screen.
    pub fn reloaded(&mut self) {
        self.retry_at = None;
        self.waiting_why = None;
        self.last_reloaded = Some(SystemTime::now());
    }

    /// Whether the last open of the watched file failed and a retry is pending.
    pub fn waiting(&self) -> bool {
        self.retry_at.is_some()
    }

    /// The status bar's text: what is watched, when it was last reloaded, or that it waits.
    pub fn status(&self) -> String {
        let what = match &self.target {
            WatchTarget::File(file) => file.display().to_string(),
            WatchTarget::Folder(folder) => format!("newest in {}", folder.display()),
        };
        let when = match (self.waiting(), self.last_reloaded) {
            (true, _) => match &self.waiting_why {
                Some(why) => format!("{WAITING_TEXT} (last try: {why})"),
                None => WAITING_TEXT.to_string(),
            },
            (false, Some(at)) => format!("reloaded at {}", utc_clock(at)),
            (false, None) => "not reloaded yet".to_string(),
        };
        let trouble = self.failed.as_ref().map(|e| format!(" · {e}")).unwrap_or_default();
        format!("watching {what} · {when}{trouble}")
    }
}

/// "HH:MM:SS UTC" of `time` (a clock time, not a duration, so the bar needs no repaint to stay
/// true).
fn utc_clock(time: SystemTime) -> String {
    let seconds = time.duration_since(SystemTime::UNIX_EPOCH).map_or(0, |d| d.as_secs()) % 86_400;
    format!("{:02}:{:02}:{:02} UTC", seconds / 3600, seconds / 60 % 60, seconds % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_is_the_time_of_day_in_utc() {
        // 1 000 000 000 s after the epoch: 2001-09-09 01:46:40 UTC.
        let time = SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000_000);
        assert_eq!(utc_clock(time), "01:46:40 UTC");
    }
}

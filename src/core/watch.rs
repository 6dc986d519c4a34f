//! Watching an image on disk while a renderer rewrites it: a file, or a folder whose newest
//! spectral file is the one to show. Change events come from the `notify` crate (inotify, FSEvents,
//! ReadDirectoryChangesW), debounced so a file written in many chunks gives one report.
//!
//! The parent folder is watched, not the file itself: writers that replace a file atomically
//! (write a temporary file, rename it over the old one) give it a new inode, and a watch on the
//! old inode would go quiet. A report only says which file to (re)load; a file caught
//! half-written simply fails to open, and the caller keeps its last good image and waits for the
//! next report.

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use notify_debouncer_mini::notify::{self, RecommendedWatcher, RecursiveMode};
use notify_debouncer_mini::{new_debouncer, DebounceEventResult, Debouncer};
use thiserror::Error;

use super::formats::registry::is_watchable;

/// How long events must pause before a change is reported: long enough for a renderer's
/// chunked write, short enough to feel live.
pub const DEFAULT_DEBOUNCE: Duration = Duration::from_millis(250);

/// Why watching failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WatchError {
    /// The file's folder, or the folder, does not exist.
    #[error("{0}: no such folder to watch")]
    NoFolder(PathBuf),
    /// The operating system's watch could not be set up or reported an error.
    #[error("watching {path}: {source}")]
    Notify { path: PathBuf, source: notify::Error },
    /// The folder could not be listed.
    #[error("listing {path}: {source}")]
    List { path: PathBuf, source: std::io::Error },
}

/// What to watch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WatchTarget {
    /// One file (it may not exist yet).
    File(PathBuf),
    /// A folder: its newest spectral file is the image.
    Folder(PathBuf),
}

/// A report from the watcher.
#[derive(Debug)]
pub enum WatchEvent {
    /// This file changed (or, for a folder, is now its newest spectral file): load it.
    Reload(PathBuf),
    /// Watching went wrong; the watch stays set up and later changes are still reported.
    Failed(WatchError),
}

/// A running watch; dropping it stops watching.
pub struct FileWatcher {
    _debouncer: Debouncer<RecommendedWatcher>,
}

impl std::fmt::Debug for FileWatcher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FileWatcher").finish_non_exhaustive()
    }
}

impl FileWatcher {
    /// Watches `target`, calling `on_event` (on the watcher's thread) once per burst of changes
    /// that ends with `debounce` of quiet.
    pub fn start(
        target: WatchTarget,
        debounce: Duration,
        mut on_event: impl FnMut(WatchEvent) + Send + 'static,
    ) -> Result<Self, WatchError> {
        let folder = match &target {
            WatchTarget::File(file) => match file.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            },
            WatchTarget::Folder(folder) => folder.clone(),
        };
        if !folder.is_dir() {
            return Err(WatchError::NoFolder(folder));
        }
        let watched = folder.clone();
        let mut debouncer = new_debouncer(debounce, move |result: DebounceEventResult| match result {
            Ok(events) => {
                let paths: Vec<PathBuf> = events.into_iter().map(|e| e.path).collect();
                if let Some(event) = report(&target, &paths) {
                    on_event(event);
                }
            }
            Err(source) => on_event(WatchEvent::Failed(WatchError::Notify { path: watched.clone(), source })),
        })
        .map_err(|source| WatchError::Notify { path: folder.clone(), source })?;
        debouncer
            .watcher()
            .watch(&folder, RecursiveMode::NonRecursive)
            .map_err(|source| WatchError::Notify { path: folder.clone(), source })?;
        Ok(Self { _debouncer: debouncer })
    }
}

/// What a burst of changed `paths` means for `target`: nothing, or the file to reload.
fn report(target: &WatchTarget, paths: &[PathBuf]) -> Option<WatchEvent> {
    match target {
        WatchTarget::File(file) => {
            paths.iter().any(|p| p.file_name() == file.file_name()).then(|| WatchEvent::Reload(file.clone()))
        }
        WatchTarget::Folder(folder) => {
            if !paths.iter().any(|p| is_watchable(p)) {
                return None;
            }
            match newest_spectral_file(folder) {
                Ok(Some(newest)) => Some(WatchEvent::Reload(newest)),
                Ok(None) => None,
                Err(e) => Some(WatchEvent::Failed(e)),
            }
        }
    }
}

/// The most recently modified spectral file in `folder` (ties: the greater name), or `None`.
pub fn newest_spectral_file(folder: &Path) -> Result<Option<PathBuf>, WatchError> {
    let list = |source| WatchError::List { path: folder.to_path_buf(), source };
    let mut newest: Option<(SystemTime, PathBuf)> = None;
    for entry in std::fs::read_dir(folder).map_err(list)? {
        let path = entry.map_err(list)?.path();
        if !is_watchable(&path) {
            continue;
        }
        // A file removed between listing and asking is skipped, not an error.
        let modified = match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => m.modified().ok(),
            _ => None,
        };
        let Some(modified) = modified else { continue };
        if newest.as_ref().is_none_or(|(t, p)| (modified, &path) > (*t, p)) {
            newest = Some((modified, path));
        }
    }
    Ok(newest.map(|(_, p)| p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;

    fn touch(path: &Path, seconds_after_epoch: u64) {
        std::fs::write(path, b"x").unwrap();
        let time = SystemTime::UNIX_EPOCH + Duration::from_secs(seconds_after_epoch);
        std::fs::File::options().write(true).open(path).unwrap().set_modified(time).unwrap();
    }

    #[test]
    fn the_newest_visible_spectral_file_is_picked() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(newest_spectral_file(dir.path()).unwrap(), None);
        touch(&dir.path().join("frame_001.exr"), 1_000);
        touch(&dir.path().join("frame_002.EXR"), 2_000);
        touch(&dir.path().join("cube.npy"), 1_500);
        touch(&dir.path().join(".spectone-abc.tmp.exr"), 9_000);
        touch(&dir.path().join("notes.txt"), 9_000);
        std::fs::create_dir(dir.path().join("folder.exr")).unwrap();
        assert_eq!(newest_spectral_file(dir.path()).unwrap(), Some(dir.path().join("frame_002.EXR")));
        // An ENVI data file written after its header is the newest image (the pair opens from it).
        touch(&dir.path().join("scan.hdr"), 3_000);
        touch(&dir.path().join("scan.img"), 3_001);
        assert_eq!(newest_spectral_file(dir.path()).unwrap(), Some(dir.path().join("scan.img")));
        assert!(matches!(newest_spectral_file(&dir.path().join("missing")), Err(WatchError::List { .. })));
    }

    #[test]
    fn bursts_are_reported_for_the_watched_name_only() {
        let file = WatchTarget::File(PathBuf::from("/r/out.exr"));
        assert!(report(&file, &[PathBuf::from("/r/other.exr")]).is_none());
        let Some(WatchEvent::Reload(p)) = report(&file, &[PathBuf::from("/r/x.tmp"), PathBuf::from("/r/out.exr")])
        else {
            panic!("a change of out.exr is reported")
        };
        assert_eq!(p, PathBuf::from("/r/out.exr"));
    }

    fn next(rx: &mpsc::Receiver<WatchEvent>) -> WatchEvent {
        rx.recv_timeout(Duration::from_secs(10)).expect("a report within 10 s")
    }

    /// Waits until no report came for 600 ms; returns how many came before that.
    fn drain(rx: &mpsc::Receiver<WatchEvent>) -> usize {
        std::iter::from_fn(|| rx.recv_timeout(Duration::from_millis(600)).ok()).count()
    }

    #[test]
    fn a_rewritten_file_is_reported_and_other_files_are_not() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("render.exr");
        let (tx, rx) = mpsc::channel();
        let _watch = FileWatcher::start(WatchTarget::File(file.clone()), Duration::from_millis(100), move |e| {
            let _ = tx.send(e);
        })
        .unwrap();
        std::fs::write(dir.path().join("unrelated.exr"), b"a").unwrap();
        assert_eq!(drain(&rx), 0, "another file's change is not reported");
        // A write in five chunks: reported, and debounced into at most a couple of reports (the
        // debouncer reports per timeframe, and a burst may straddle two).
        for chunk in 0..5 {
            std::fs::write(&file, vec![chunk; 1000]).unwrap();
        }
        assert!(matches!(next(&rx), WatchEvent::Reload(p) if p == file));
        assert!(drain(&rx) <= 2, "the burst is debounced");
        // Replaced by a rename, as atomic writers do: still seen.
        let temp = dir.path().join(".render.exr.tmp");
        std::fs::write(&temp, b"new").unwrap();
        std::fs::rename(&temp, &file).unwrap();
        assert!(matches!(next(&rx), WatchEvent::Reload(p) if p == file));
    }

    #[test]
    fn a_folder_reports_its_newest_spectral_file() {
        let dir = tempfile::tempdir().unwrap();
        let (tx, rx) = mpsc::channel();
        let target = WatchTarget::Folder(dir.path().to_path_buf());
        let _watch = FileWatcher::start(target, Duration::from_millis(100), move |e| {
            let _ = tx.send(e);
        })
        .unwrap();
        std::fs::write(dir.path().join("log.txt"), b"ignored").unwrap();
        std::fs::write(dir.path().join("frame_0001.exr"), b"a").unwrap();
        assert!(matches!(next(&rx), WatchEvent::Reload(p) if p == dir.path().join("frame_0001.exr")));
        assert!(matches!(
            FileWatcher::start(WatchTarget::Folder(dir.path().join("missing")), DEFAULT_DEBOUNCE, |_| {}),
            Err(WatchError::NoFolder(_))
        ));
    }
}

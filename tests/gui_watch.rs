//! `--watch` under egui_kittest: a watched folder shows its newest spectral file as frames arrive,
//! and a watched file that is deleted, truncated or replaced by garbage never crashes the viewer:
//! the last good image stays, no error is raised, and the status bar says it waits and why.
//!
//! The watch reports arrive on their own thread, so each test runs frames until what it waits for
//! is on screen (at most 20 s).
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{pixel, shown_error, step_until, texture, watch_status};

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use egui_kittest::Harness;
use spectone::app::state::ViewState;
use spectone::app::watching::WAITING_TEXT;
use spectone::app::SpectoneApp;
use spectone::core::source::OpenOptions;
use spectone::core::watch::WatchTarget;

/// A 2×1 cube, bands 500, 550, 600 nm: the left pixel lit (0.01 per nm in each band).
const LIT_LEFT: [f32; 6] = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0];
/// The same spectrum in the right pixel.
const LIT_RIGHT: [f32; 6] = [0.0, 0.0, 0.0, 0.01, 0.01, 0.01];

fn npy_options() -> OpenOptions {
    OpenOptions { wavelengths: Some(vec![500.0, 550.0, 600.0]), ..OpenOptions::default() }
}

/// The viewer watching `target` at a fixed k (files open at auto k by default).
fn watching(target: WatchTarget, file: Option<PathBuf>, options: OpenOptions) -> Harness<'static, SpectoneApp> {
    let state = ViewState { auto_k_for_files: false, ..ViewState::default() };
    let mut harness = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_accessibility_check(false)
        .with_max_steps(64)
        .wgpu()
        .build_eframe(move |cc| {
            SpectoneApp::with_state(&cc.egui_ctx, state, file)
                .expect("worker starts")
                .with_open_options(options)
                .with_watch(target)
        });
    harness.run_steps(2);
    harness.state_mut().wait_for_worker();
    harness.run();
    harness
}

/// Writes `values` as `dir/name` with a modification time `seconds` after a fixed start, so
/// "newest" does not hang on the clock's resolution.
fn write_frame(dir: &Path, name: &str, values: &[f32], seconds: u64) -> PathBuf {
    let path = common::write_npy(dir, name, (1, 2, 3), values);
    let time = SystemTime::UNIX_EPOCH + Duration::from_secs(1_700_000_000 + seconds);
    std::fs::File::options().write(true).open(&path).unwrap().set_modified(time).unwrap();
    path
}

#[test]
fn a_watched_folder_shows_its_newest_spectral_file_frame_after_frame() {
    let dir = tempfile::tempdir().unwrap();
    write_frame(dir.path(), "frame_0001.npy", &LIT_LEFT, 0);
    let target = WatchTarget::Folder(dir.path().to_path_buf());
    let mut harness = watching(target, None, npy_options());
    let first = texture(&harness);
    let lit = pixel(&first, 0, 0);
    assert!(lit.iter().any(|&c| c > 0) && pixel(&first, 1, 0) == [0, 0, 0], "frame 1: {:?}", first.pixels);
    assert!(watch_status(&harness).contains("newest in"), "{}", watch_status(&harness));

    // The renderer writes frame 2 beside frame 1 (and a file that is no image): frame 2 shows.
    std::fs::write(dir.path().join("render.log"), "frame 2 done").unwrap();
    write_frame(dir.path(), "frame_0002.npy", &LIT_RIGHT, 10);
    step_until(&mut harness, "frame 2", |h| pixel(&texture(h), 1, 0) == lit);
    assert_eq!(pixel(&texture(&harness), 0, 0), [0, 0, 0]);
    assert!(watch_status(&harness).contains("reloaded at "), "{}", watch_status(&harness));

    // Frame 3 is caught half-written: frame 2 stays, and the bar says why it waits.
    let frame3 = write_frame(dir.path(), "frame_0003.npy", &LIT_LEFT, 20);
    let whole = std::fs::read(&frame3).unwrap();
    std::fs::write(&frame3, &whole[..100]).unwrap();
    step_until(&mut harness, "the waiting status", |h| watch_status(h).contains(WAITING_TEXT));
    assert!(watch_status(&harness).contains("frame_0003.npy"), "names the file: {}", watch_status(&harness));
    assert_eq!(pixel(&texture(&harness), 1, 0), lit, "frame 2 stays");
    assert_eq!(shown_error(&harness), None);
    std::fs::write(&frame3, &whole).unwrap();
    step_until(&mut harness, "frame 3", |h| pixel(&texture(h), 0, 0) == lit);
}

/// What is done to a watched file, how, and what the status must name.
type Breakage<'a> = (&'a str, &'a dyn Fn(&Path), &'a str);

/// Watches `file` (shown first), breaks it with each of `breakages` in turn and checks that the
/// last good image stays and the status says it waits and why; then restores `good` and checks
/// it is shown again.
fn survives(
    file: &Path,
    options: OpenOptions,
    good: &[u8],
    breakages: &[Breakage<'_>],
) -> Harness<'static, SpectoneApp> {
    let mut harness = watching(WatchTarget::File(file.to_path_buf()), Some(file.to_path_buf()), options);
    let shown = texture(&harness);
    assert!(shown.pixels.iter().any(|c| c.r() > 0 || c.g() > 0 || c.b() > 0), "the good image is lit");
    for (what, damage, why) in breakages {
        damage(file);
        step_until(&mut harness, what, |h| watch_status(h).contains(WAITING_TEXT));
        let status = watch_status(&harness);
        assert!(status.contains(why), "{what}: the status says why: {status}");
        assert_eq!(texture(&harness).pixels, shown.pixels, "{what}: the last good image stays");
        assert_eq!(shown_error(&harness), None, "{what}: no error");
        assert!(harness.state().texture_pixels().is_some());
        std::fs::write(file, good).unwrap();
        step_until(&mut harness, "the restored file", |h| !watch_status(h).contains(WAITING_TEXT));
        assert_eq!(texture(&harness).pixels, shown.pixels, "{what}: the restored file is shown");
    }
    harness
}

#[test]
fn a_watched_npy_deleted_truncated_or_garbled_keeps_the_last_good_image() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::write_npy(dir.path(), "render.npy", (1, 2, 3), &LIT_LEFT);
    let good = std::fs::read(&file).unwrap();
    let delete = |p: &Path| std::fs::remove_file(p).unwrap();
    let truncate = |p: &Path| std::fs::write(p, &std::fs::read(p).unwrap()[..90]).unwrap();
    let garbage = |p: &Path| std::fs::write(p, b"this is not a NumPy file at all, just text\n".repeat(10)).unwrap();
    let harness = survives(
        &file,
        npy_options(),
        &good,
        &[
            ("deleted", &delete, "render.npy"),
            ("truncated", &truncate, "render.npy"),
            ("garbage", &garbage, "render.npy"),
        ],
    );
    assert!(harness.state().watched().is_some(), "still watching");
}

#[test]
fn a_watched_exr_truncated_in_its_header_or_pixels_or_garbled_keeps_the_last_good_image() {
    // A real spectral EXR (the ColorChecker, 6×4, reflective): its header is 37 285 bytes of its
    // 38 121 (samples/README.md), so 20 000 bytes cut the header and 38 000 the pixels.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("Ohta1997.exr");
    std::fs::copy(common::sample("Ohta1997.exr"), &file).unwrap();
    let good = std::fs::read(&file).unwrap();
    let cut = |n: usize| move |p: &Path| std::fs::write(p, &std::fs::read(p).unwrap()[..n]).unwrap();
    let (header, pixels) = (cut(20_000), cut(38_000));
    let garbage = |p: &Path| std::fs::write(p, vec![0xA5u8; 4096]).unwrap();
    survives(
        &file,
        OpenOptions::default(),
        &good,
        &[
            ("header cut", &header, "Ohta1997.exr"),
            ("pixels cut", &pixels, "Ohta1997.exr"),
            ("garbage", &garbage, "Ohta1997.exr"),
        ],
    );
}

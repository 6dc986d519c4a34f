//! Every error path of the command line: the exit code, a message naming the problem, and no
//! partial or overwritten file.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{spectone, stderr};

#[test]
fn bad_k_is_a_usage_error() {
    for (k, why) in
        [("0", "positive"), ("-1", "positive"), ("nan", "positive"), ("inf", "positive"), ("abc", "not a number")]
    {
        let o = spectone(&["render", "--k", k, "-o", "/tmp/never-written.png"]);
        assert_eq!(o.status.code(), Some(2), "k = {k}");
        assert!(stderr(&o).contains(why), "k = {k}: {}", stderr(&o));
    }
    let o = spectone(&["table", "--k", "1,0,2", "-o", "/tmp/never-written-dir"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("k must be a positive finite number, got 0"), "{}", stderr(&o));
    assert!(!std::path::Path::new("/tmp/never-written.png").exists());
}

#[test]
fn bad_size_is_a_usage_error() {
    for size in ["0x10", "10", "axb", "10x-1", "70000x1"] {
        let o = spectone(&["render", "--size", size, "-o", "x.png"]);
        assert_eq!(o.status.code(), Some(2), "size {size}");
        assert!(stderr(&o).contains("is not a size like 512x512"), "{}", stderr(&o));
    }
}

#[test]
fn existing_file_is_not_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a.png");
    std::fs::write(&out, b"precious").unwrap();
    let path = out.to_str().unwrap();
    let o = spectone(&["render", "-o", path]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(&format!("{path} already exists (use --force to overwrite)")), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let o = spectone(&["render", "--force", "-o", path]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(&out).unwrap(), b"precious");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
}

#[test]
fn unwritable_folder_names_the_path() {
    let o = spectone(&["render", "-o", "/nonexistent-dir/sub/a.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot write /nonexistent-dir/sub/a.png"), "{}", stderr(&o));
    let o = spectone(&["table", "-o", "/proc/spectone-table"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot create output folder /proc/spectone-table"), "{}", stderr(&o));
}

#[test]
fn unknown_format_and_options_are_refused() {
    let o = spectone(&["render", "-o", "out.tiff"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("out.tiff: unknown image format"), "{}", stderr(&o));
    let o = spectone(&["render", "--observer", "1932", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected one of 1931, 1964, 2015"), "{}", stderr(&o));
    let o = spectone(&["render", "--bit-depth", "12", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    let o = spectone(&["render", "-o", "x.png", "/nonexistent/file.exr"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent/file.exr"), "{}", stderr(&o));
}

#[test]
fn help_and_version() {
    let o = spectone(&["--help"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("Examples:"));
    let o = spectone(&["--version"]);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("spectone "));
}

#[test]
fn npy_cube_with_wavelengths_renders() {
    // A 2×3 cube of 4 bands of constant density 1: the --wavelengths list is parsed as one value.
    let dir = tempfile::tempdir().unwrap();
    let npy = common::write_npy(dir.path(), "cube.npy", (2, 3, 4), &[1.0; 24]);
    let out = dir.path().join("cube.png");
    let o = spectone(&["render", "--wavelengths", "500:530:10", "-o", out.to_str().unwrap(), npy.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = spectone(&["render", "--wavelengths", "500,x", "-o", "y.png", npy.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`x` is not a wavelength in nm"), "{}", stderr(&o));
}

#[test]
fn a_reader_that_stops_early_is_no_panic() {
    // `spectone info FILE | head -1`: the pipe closes after one line; the rest of the listing
    // must end the process quietly, not panic in `println!`.
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/samples/cornell_box_31.exr");
    let mut child =
        common::spectone_command().args(["info", file]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    assert!(first.starts_with("file: "), "{first}");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

//! Peak memory of `spectone xyz` and `render` on a cube far larger than its XYZ image: the job
//! holds the XYZ image plus blocks in flight (≤ XYZ + 64 MiB, issue 11 §2), never the cube, and
//! `--max-memory` is compared with that, for OpenEXR and HDF5 (NetCDF4) inputs. Peak RSS is the
//! child's `ru_maxrss` from `wait4`.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;

const MIB: u64 = 1 << 20;

/// A `width`×`height` FLOAT spectral EXR of the seed scene in 64 bins of 6.25 nm, written by
/// `spectone convert` in a child: were this process to hold the cube, every child it starts
/// would report it, as Linux keeps the peak from before `exec` in `ru_maxrss`.
fn generated(dir: &Path, name: &str, size: (usize, usize), compression: &str) -> PathBuf {
    generated_in_bands(dir, name, size, compression, "380:780:6.25")
}

/// [`generated`] in the bins `bands` (`FROM:TO:STEP` nm).
fn generated_in_bands(
    dir: &Path,
    name: &str,
    (width, height): (usize, usize),
    compression: &str,
    bands: &str,
) -> PathBuf {
    let path = dir.join(name);
    let size = format!("{width}x{height}");
    let args = ["convert", "seed", "--size", &size, "--bands", bands, "--compression", compression];
    let (ok, err, _) = run_measured(&args.iter().map(|a| os(a)).chain([path.as_os_str()]).collect::<Vec<_>>());
    assert!(ok, "{err}");
    path
}

/// Runs spectone with `args`; its exit status, stderr and peak resident memory in bytes.
// The child is reaped by `wait4` (which also returns its rusage), not by `Child::wait`.
#[allow(clippy::zombie_processes)]
fn run_measured(args: &[&std::ffi::OsStr]) -> (bool, String, u64) {
    let child = common::spectone_command().args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr.unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut text).unwrap();
    let mut status = 0;
    // SAFETY: `rusage` is plain data the call fills; `pid` is our child, reaped exactly once here.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(reaped, pid);
    // ru_maxrss is in KiB on Linux.
    (libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0, text, usage.ru_maxrss as u64 * 1024)
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

#[test]
fn xyz_and_render_hold_the_xyz_image_not_the_cube() {
    let dir = tempfile::tempdir().unwrap();
    // 1024×512×64 FLOAT: a 128 MiB cube whose XYZ image is 6 MiB.
    let (w, h, b) = (1024, 512, 64);
    let cube = (w * h * b * 4) as u64;
    let xyz = (w * h * 12) as u64;
    for compression in ["none", "zip"] {
        let input = generated(dir.path(), &format!("cube-{compression}.exr"), (w, h), compression);
        let out = dir.path().join(format!("xyz-{compression}.exr"));
        let (ok, err, peak) = run_measured(&[os("xyz"), input.as_os_str(), os("-o"), out.as_os_str()]);
        assert!(ok, "{err}");
        assert!(peak <= xyz + 64 * MIB, "xyz on {compression}: peak RSS {} MiB", peak / MIB);
        assert!(peak < cube, "the cube is {} MiB", cube / MIB);
        let png = dir.path().join(format!("render-{compression}.png"));
        let (ok, err, peak) =
            run_measured(&[os("render"), input.as_os_str(), os("--k"), os("auto"), os("-o"), png.as_os_str()]);
        assert!(ok, "{err}");
        assert!(peak <= xyz + 64 * MIB, "render on {compression}: peak RSS {} MiB", peak / MIB);
    }
}

#[test]
fn max_memory_is_compared_with_what_the_job_holds() {
    let dir = tempfile::tempdir().unwrap();
    let input = generated(dir.path(), "cube.exr", (512, 256), "none");
    // A 32 MiB cube: streaming holds its 1.5 MiB XYZ image and some lines, so 8 MiB is enough…
    let out = dir.path().join("xyz.exr");
    let (ok, err, _) =
        run_measured(&[os("xyz"), input.as_os_str(), os("-o"), out.as_os_str(), os("--max-memory"), os("8M")]);
    assert!(ok, "{err}");
    assert!(out.exists());
    // …while convert needs the whole cube and is refused up front with the figure.
    let converted = dir.path().join("copy.exr");
    let args = [os("convert"), input.as_os_str(), converted.as_os_str(), os("--max-memory"), os("8M")];
    let (ok, err, _) = run_measured(&args);
    assert!(!ok && !converted.exists());
    assert!(err.contains("the image would need 64 MiB of memory, more than the limit of 8 MiB"), "{err}");
    // A streaming job whose XYZ image alone exceeds the budget is refused with its own figure.
    let (ok, err, _) = run_measured(&[
        os("xyz"),
        input.as_os_str(),
        os("-o"),
        out.as_os_str(),
        os("--force"),
        os("--max-memory"),
        os("1M"),
    ]);
    assert!(!ok);
    // (1.5 MiB of XYZ, plus lines in flight.)
    assert!(err.contains("the image would need 2.") && err.contains("more than the limit of 1 MiB"), "{err}");
}

#[test]
fn render_holds_no_display_image_beside_the_xyz_image() {
    let dir = tempfile::tempdir().unwrap();
    // 2048×1024 in 5 bins: an XYZ image of 24 MiB, and the f32 display image `render` built
    // before writing (12 bytes a pixel) would be 24 MiB more. Its code values are 6 MiB.
    let (w, h) = (2048, 1024);
    let (xyz, display) = ((w * h * 12) as u64, (w * h * 12) as u64);
    let render = |input: &Path, name: &str| {
        let png = dir.path().join(name);
        let (ok, err, peak) =
            run_measured(&[os("render"), input.as_os_str(), os("--k"), os("auto"), os("-o"), png.as_os_str()]);
        assert!(ok, "{err}");
        peak
    };
    // What the process holds whatever the image (code, threads, allocator), on the same path.
    let tiny = generated_in_bands(dir.path(), "tiny.exr", (16, 16), "none", "380:780:80");
    let baseline = render(&tiny, "tiny.png");
    let input = generated_in_bands(dir.path(), "wide.exr", (w, h), "none", "380:780:80");
    let peak = render(&input, "wide.png");
    assert!(
        peak < baseline + xyz + display,
        "render peaks at {} MiB: {} MiB over a tiny image's, not less than the XYZ image and a display image ({} MiB)",
        peak / MIB,
        (peak - baseline.min(peak)) / MIB,
        (xyz + display) / MIB
    );
}

/// The figure of a "would need N MiB of memory" refusal, in MiB.
fn needed_mib(err: &str) -> f64 {
    let tail = err.split("would need ").nth(1).unwrap_or_else(|| panic!("no figure in {err}"));
    let (number, unit) = tail.split_once(' ').unwrap();
    let scale = if unit.starts_with("MiB") {
        1.0
    } else {
        assert!(unit.starts_with("KiB"), "{err}");
        1.0 / 1024.0
    };
    number.parse::<f64>().unwrap() * scale
}

#[test]
fn render_counts_its_code_values_against_max_memory() {
    let dir = tempfile::tempdir().unwrap();
    let input = generated(dir.path(), "cube.exr", (512, 256), "none");
    // Runs `command` on the cube under `limit`; the figure of its refusal in MiB, if refused.
    let run = |command: &str, flags: &[&str], output: &str, limit: &str| {
        let out = dir.path().join(output);
        let _ = std::fs::remove_file(&out); // an earlier run's
        let mut args = vec![os(command), input.as_os_str()];
        args.extend(flags.iter().map(|a| os(a)));
        args.extend([os("-o"), out.as_os_str(), os("--force"), os("--max-memory"), os(limit)]);
        let (ok, err, _) = run_measured(&args);
        assert_eq!(ok, out.exists(), "{err}");
        (!ok).then(|| {
            assert!(err.contains("(raise it with --max-memory)"), "{err}");
            needed_mib(&err)
        })
    };
    // What streaming holds (the XYZ image and the blocks in flight), from xyz's refusal…
    let streaming = run("xyz", &[], "xyz.exr", "1M").expect("refused");
    let kib = |mib: f64| format!("{}K", (mib * 1024.0).round());
    // …then render's PNG holds its code values and as much again of its compressed stream:
    // 512·256·6 B = 0.75 MiB at 8 bits, 1.5 MiB at 16 (figures are printed to 0.1 MiB).
    for (flags, more) in [(&["--k", "1"][..], 0.75), (&["--k", "1", "--bit-depth", "16"], 1.5)] {
        let needed = run("render", flags, "out.png", &kib(streaming + more - 0.3)).expect("refused");
        assert!((needed - streaming - more).abs() <= 0.1 + 1e-9, "render {flags:?}: {needed} MiB, xyz {streaming} MiB");
        assert_eq!(run("render", flags, "out.png", &kib(streaming + more + 0.3)), None, "fits");
    }
}

/// Writes argv[1]: an EMIT L1B-like NetCDF4 radiance cube of 512 × 1024 pixels × 64 bands
/// (128 MiB as f32), deflated in chunks of 16 rows, written 64 rows at a time.
const WRITE_HDF: &str = r#"
import sys, numpy as np, netCDF4
H, W, B = 512, 1024, 64
ds = netCDF4.Dataset(sys.argv[1], 'w', format='NETCDF4')
ds.createDimension('downtrack', H); ds.createDimension('crosstrack', W); ds.createDimension('bands', B)
v = ds.createVariable('radiance', 'f4', ('downtrack', 'crosstrack', 'bands'), zlib=True, complevel=1,
                      chunksizes=(16, W, B))
rng = np.random.default_rng(1)
for r in range(0, H, 64):
    v[r:r + 64] = rng.uniform(0, 10, (64, W, B)).astype(np.float32)
g = ds.createGroup('sensor_band_parameters')
g.createVariable('wavelengths', 'f4', ('bands',))[:] = np.linspace(400, 700, B); g['wavelengths'].units = 'nm'
g.createVariable('fwhm', 'f4', ('bands',))[:] = np.full(B, 5.0); g['fwhm'].units = 'nm'
ds.close()
"#;

#[test]
fn xyz_and_render_of_an_hdf5_product_hold_the_xyz_image_not_the_cube() {
    let Some(python) = common::python("an HDF5 cube written by netCDF4") else { return };
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("EMIT_L1B_RAD_big.nc");
    common::python_output(python, WRITE_HDF, &[input.as_os_str()]);
    let (w, h, b) = (1024u64, 512u64, 64u64);
    let (cube, xyz) = (w * h * b * 4, w * h * 12);
    let out = dir.path().join("xyz.exr");
    let (ok, err, peak) = run_measured(&[os("xyz"), input.as_os_str(), os("-o"), out.as_os_str()]);
    assert!(ok, "{err}");
    assert!(peak <= xyz + 64 * MIB, "xyz on HDF5: peak RSS {} MiB", peak / MIB);
    assert!(peak < cube, "the cube is {} MiB", cube / MIB);
    let png = dir.path().join("render.png");
    let (ok, err, peak) = run_measured(&[os("render"), input.as_os_str(), os("-o"), png.as_os_str()]);
    assert!(ok, "{err}");
    assert!(peak <= xyz + 64 * MIB, "render on HDF5: peak RSS {} MiB", peak / MIB);
}

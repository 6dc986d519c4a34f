//! Test fixtures shared by several test files.
//!
//! Each test crate compiles this module and uses only some of it.
#![allow(dead_code)]
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub mod metamers;
#[cfg(feature = "gui")]
pub mod viewer;

/// A file of `assets/samples` (the spectral EXRs listed in its README), inside the repository.
pub fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples").join(name)
}

/// The `spectone` binary that cargo built for this test, as a command to add arguments to.
pub fn spectone_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spectone"))
}

/// Runs the `spectone` binary that cargo built for this test.
pub fn spectone<S: AsRef<OsStr>>(args: &[S]) -> Output {
    spectone_command().args(args).output().unwrap()
}

/// Runs `spectone`, asserts that it succeeded, and returns what it printed on stdout.
pub fn run_ok<S: AsRef<OsStr>>(args: &[S]) -> String {
    let o = spectone(args);
    let shown: Vec<_> = args.iter().map(|a| a.as_ref().to_string_lossy().into_owned()).collect();
    assert!(o.status.success(), "{shown:?}: {}", stderr(&o));
    stdout(&o)
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts `got` is within `rel` of `want`, relative to `want` (absolute near 0).
pub fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs().max(1e-12), "{what}: got {got}, want {want}");
}

/// Says that a test skipped a check and why: on stderr, and appended to the file named by
/// `SPECTONE_SKIP_LOG` (which `.ci/run` sets and requires to stay empty), because a passing
/// test's stderr is not shown.
pub fn skip(what: &str, why: &str) {
    let line = format!("skipped: {what}: {why}\n");
    eprint!("{line}");
    if let Some(log) = std::env::var_os("SPECTONE_SKIP_LOG") {
        use std::io::Write;
        let mut file = std::fs::OpenOptions::new().create(true).append(true).open(log).unwrap();
        file.write_all(line.as_bytes()).unwrap();
    }
}

/// The Python interpreter of the project's test environment, which `./scripts/test` builds (with
/// numpy, OpenEXR, colour-science …, `scripts/python-env`) and names in `SPECTONE_PYTHON`.
/// Without it, as under a bare `cargo test`, the cross-check is skipped (see [`skip`]);
/// `./scripts/test` always sets it, so there a missing package fails the test instead.
pub fn python(what: &str) -> Option<Command> {
    match std::env::var_os("SPECTONE_PYTHON") {
        Some(python) => Some(Command::new(python)),
        None => {
            skip(what, "SPECTONE_PYTHON is not set (./scripts/test sets it: SPECTONE_PYTHON=$(scripts/python-env))");
            None
        }
    }
}

/// Runs `script` with the test environment's Python and `args`, and returns its stdout; panics with
/// its stderr when it fails (a missing package says what `./scripts/test` installs).
pub fn python_output(mut python: Command, script: &str, args: &[&OsStr]) -> String {
    let output = python.arg("-c").arg(script).args(args).output().expect("SPECTONE_PYTHON runs");
    assert!(
        output.status.success(),
        "the Python cross-check failed (./scripts/test installs numpy, OpenEXR and colour-science in its \
         environment):\n{}",
        stderr(&output)
    );
    stdout(&output)
}

/// A decoded PNG: its header, its samples as stored (8 or 16 bits, big-endian), its text chunks.
pub struct Png {
    /// Width and height, pixels.
    pub size: (u32, u32),
    /// Bits per sample.
    pub bit_depth: png::BitDepth,
    /// Grey, RGB, RGBA …
    pub color_type: png::ColorType,
    /// The samples, row-major.
    pub bytes: Vec<u8>,
    /// (keyword, text) of each uncompressed text chunk.
    pub text: Vec<(String, String)>,
}

/// Decodes the PNG at `path` with the `png` crate (no conversion of its samples).
pub fn decode_png(path: &Path) -> Png {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
    let text = reader.info().uncompressed_latin1_text.iter().map(|t| (t.keyword.clone(), t.text.clone())).collect();
    let mut bytes = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut bytes).unwrap();
    bytes.truncate(info.buffer_size());
    Png { size: (info.width, info.height), bit_depth: info.bit_depth, color_type: info.color_type, bytes, text }
}

/// (width, height, RGB8) of a PNG or JPEG, through the `image` crate (JPEG is lossy: compare loosely).
pub fn decode_rgb8(path: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

/// xorshift64* (Vigna 2016), deterministic across platforms: the mutations of the corpus tests.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Writes an H×W×B little-endian f32 NumPy cube (format version 1.0) to `dir/name`.
pub fn write_npy(dir: &Path, name: &str, shape: (usize, usize, usize), values: &[f32]) -> PathBuf {
    let mut bytes = npy_header("<f4", shape);
    for v in values {
        bytes.extend(v.to_le_bytes());
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The NumPy format 1.0 header of an H×W×B array of dtype `descr` (`<f4`, `>f8`, …), padded so
/// the data starts on a 64-byte boundary; the values follow it.
pub fn npy_header(descr: &str, (h, w, b): (usize, usize, usize)) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({h}, {w}, {b}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes
}

/// (λ, x̄, ȳ, z̄) rows of the CIE 1931 2° 1 nm table in `data/`.
pub fn cie_1931_table() -> Vec<[f64; 4]> {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cie_1931_2deg_1nm.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// 683·∫_lo^hi (x̄, ȳ, z̄) by the trapezoid rule on the 1 nm rows (`lo`, `hi` on the grid).
pub fn trapezoid_xyz(table: &[[f64; 4]], lo: f64, hi: f64) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for w in table.windows(2).filter(|w| w[0][0] >= lo && w[1][0] <= hi) {
        for (c, s) in sum.iter_mut().enumerate() {
            *s += 0.5 * (w[0][c + 1] + w[1][c + 1]) * (w[1][0] - w[0][0]);
        }
    }
    sum.map(|s| 683.0 * s)
}

//! The layouts of OpenEXR's own test images (issue 25), written here by OpenEXR's Python
//! bindings: luminance/chroma (`Y`, `RY`, `BY`, chroma 2×2 as the RGBA interface's YC option
//! writes it), luminance only, multi-view views, a subset of R, G, B, the XYZ chromaticities
//! convention; a header that claims more than its file holds; a black image under `--k auto`.
//! Reference values come from OpenEXR's reading of the same file and from the documented
//! formulas computed in Python (numpy, colour-science), never from spectone itself.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::{Path, PathBuf};

use common::{python, python_output, run_ok, spectone, stderr};
use spectone::core::formats::exr::{read_exr, ExrError, ReadOptions};
use spectone::core::spectral::image::ColourImage;

/// The XYZ image and missing channels of `path` read as colour.
fn colour(path: &Path, layer: Option<&str>) -> ColourImage {
    let options = ReadOptions { layer: layer.map(str::to_string), ..ReadOptions::default() };
    match read_exr(path, &options).unwrap().content {
        spectone::core::formats::exr::ExrContent::Colour(c) => c,
        other => panic!("not colour: {other:?}"),
    }
}

/// Runs `script` (which writes its files into argv[1]) and parses the numbers it prints.
fn numbers(what: &str, script: &str, dir: &Path) -> Option<Vec<f64>> {
    let out = python_output(python(what)?, script, &[dir.as_os_str()]);
    Some(out.split_whitespace().map(|v| v.parse().unwrap()).collect())
}

fn assert_close(got: &[f32], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((f64::from(*g) - w).abs() <= tol * w.abs().max(1.0), "{what}[{i}]: got {g}, want {w}");
    }
}

fn flat(c: &ColourImage) -> Vec<f32> {
    c.xyz.data().iter().flatten().copied().collect()
}

/// The reconstruction of OpenEXR's `RgbaInputFile` (`ImfRgbaFile.cpp` `FromYca`,
/// `ImfRgbaYca.cpp`) written out in numpy from its C source: chroma padded and filtered along
/// rows, then down columns on odd rows, then R = (RY + 1)·Y, B = (BY + 1)·Y,
/// G = (Y − R·yw.x − B·yw.z)/yw.y with yw from colour-science's Rec.709 matrix; the chroma is
/// kept small so that no pixel reaches the saturation `fixSaturation` corrects (checked).
const YC_SCRIPT: &str = r#"
import sys, numpy as np, OpenEXR, colour
out = sys.argv[1]
h, w = 64, 96
rng = np.random.default_rng(25)
yy, xx = np.mgrid[0:h, 0:w]
# Values in one or two binades each, so PIZ's bitmap of used codes is short and it compresses.
Y = (0.5 + 0.004 * xx + 0.002 * yy + 0.002 * rng.integers(0, 4, (h, w))).astype(np.float16)
cy, cx = np.mgrid[0 : h // 2, 0 : w // 2]
RY = (0.09 + 0.03 * np.sin(cx / 3.0) + 0.002 * rng.integers(0, 2, cx.shape)).astype(np.float16)
BY = (0.09 + 0.03 * np.cos(cy / 2.0) - 0.002 * rng.integers(0, 2, cx.shape)).astype(np.float16)
def subsampled(s):
    # The bindings take a subsampled channel's samples from the start of the array's buffer
    # (3.4; 3.5.5 refuses both this and the subsampled array, hence the pin in
    # scripts/python-requirements.txt).
    full = np.zeros((h, w), np.float16); full.flat[: s.size] = s.ravel(); return full
def write_yc(path, comp, Y=Y, p_linear=False):
    chroma = lambda c: OpenEXR.Channel(subsampled(c), 2, 2, p_linear)
    chans = {"Y": OpenEXR.Channel(Y), "RY": chroma(RY), "BY": chroma(BY)}
    with OpenEXR.File({"compression": comp, "type": OpenEXR.scanlineimage}, chans) as f:
        f.write(path)
for name, comp in (("yc_zip.exr", OpenEXR.ZIP_COMPRESSION), ("yc_piz.exr", OpenEXR.PIZ_COMPRESSION)):
    write_yc(out + "/" + name, comp)
    import os
    assert os.path.getsize(out + "/" + name) < h * w * 3, "stored compressed"
    with OpenEXR.File(out + "/" + name) as f:
        back = f.channels()
        assert np.array_equal(back["RY"].pixels, RY) and np.array_equal(back["BY"].pixels, BY)
        assert np.array_equal(back["Y"].pixels, Y)
taps = [0.002128, -0.007540, 0.019597, -0.043159, 0.087929, -0.186077, 0.627123]
def horiz(samples):
    t = np.zeros(w + 26, np.float64)
    t[13 + 2 * np.arange(w // 2)] = samples
    t[:13] = t[13]; t[w + 13:] = t[w + 13 - 2]
    o = np.empty(w)
    for j in range(w):
        i = j + 13
        o[j] = t[i] if j % 2 == 0 else sum(c * (t[i - k] + t[i + k]) for c, k in zip(taps, range(13, 0, -2)))
    return o
clamp = lambda v: 0 if v < 0 else (h - 2 if v > h - 1 else v)
def chroma(rows, v):
    if v % 2 == 0: return rows[clamp(v) // 2]
    return sum(c * (rows[clamp(v - k) // 2] + rows[clamp(v + k) // 2]) for c, k in zip(taps, range(13, 0, -2)))
M = colour.models.RGB_COLOURSPACE_BT709.matrix_RGB_to_XYZ
yw = M[1] / M[1].sum()
def reference(Y, RY, BY):
    hr = [horiz(RY[r].astype(np.float64)) for r in range(h // 2)]
    hb = [horiz(BY[r].astype(np.float64)) for r in range(h // 2)]
    xyz = []
    for v in range(h):
        y = Y[v].astype(np.float64); r = (chroma(hr, v) + 1) * y; b = (chroma(hb, v) + 1) * y
        g = (y - r * yw[0] - b * yw[2]) / yw[1]
        rgb = np.stack([r, g, b], -1)
        assert (1 - rgb.min(-1) / rgb.max(-1)).max() < 0.7
        xyz.append(rgb @ M.T)
    return np.array(xyz).ravel()
# B44 (lossy, 4x4 blocks of each channel at its own sampling, the chroma flagged pLinear as the
# RGBA interface writes it: how CrissyField and Flowers are stored): the reference is the
# reconstruction of the samples OpenEXR decodes from the file.
# Y with noise across binades, which B44's 6-bit differences cannot all keep.
Y_noisy = (Y * (1 + 0.5 * rng.random((h, w)))).astype(np.float16)
write_yc(out + "/yc_b44.exr", OpenEXR.B44_COMPRESSION, Y_noisy, p_linear=True)
with OpenEXR.File(out + "/yc_b44.exr") as f:
    b44 = {n: c.pixels for n, c in f.channels().items()}
assert not np.array_equal(b44["Y"], Y_noisy), "B44 is lossy: the file's samples are its own"
print(" ".join(repr(float(v)) for v in np.concatenate([reference(Y, RY, BY), reference(b44["Y"], b44["RY"], b44["BY"])])))
"#;

#[test]
fn luminance_chroma_images_are_reconstructed_as_openexr_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let Some(want) = numbers("luminance/chroma reference", YC_SCRIPT, dir.path()) else { return };
    let (lossless, b44) = want.split_at(want.len() / 2);
    for (name, want) in [("yc_zip.exr", lossless), ("yc_piz.exr", lossless), ("yc_b44.exr", b44)] {
        let path = dir.path().join(name);
        let image = colour(&path, None);
        assert_eq!((image.xyz.width(), image.xyz.height()), (96, 64));
        assert_close(&flat(&image), want, 1e-4, name);
        let info = run_ok(&["info", path.to_str().unwrap()]);
        assert!(info.contains("layout: luminance/chroma (Y, RY, BY; chroma sampled 2×2)"), "{info}");
        let png = dir.path().join(format!("{name}.png"));
        run_ok(&["render", path.to_str().unwrap(), "-o", png.to_str().unwrap()]);
    }
}

/// Luminance only (GrayRamps, Garden) and a two-view file (MultiView/Fog: `Y`, `right.Y`):
/// Y is shown as neutral, the white of the file's chromaticities with that luminance; the
/// views are layers. The XYZ convention's white (⅓, ⅓) makes X = Y = Z.
const LUMINANCE_SCRIPT: &str = r#"
import sys, numpy as np, OpenEXR, colour
out = sys.argv[1]
Y = np.array([[0.25, 0.5, 1.0], [2.0, 4.0, 0.0]], np.float32)
with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage, "multiView": ["left", "right"]},
                  {"Y": OpenEXR.Channel(Y), "right.Y": OpenEXR.Channel(3 * Y)}) as f:
    f.write(out + "/fog.exr")
with OpenEXR.File(out + "/fog.exr") as f:
    assert np.array_equal(f.channels()["right.Y"].pixels, 3 * Y)
# D65 as xyY (0.3127, 0.3290, 1) in XYZ, by colour-science.
white = colour.xyY_to_XYZ([0.3127, 0.3290, 1.0])
print(" ".join(repr(float(v)) for y in Y.ravel() for v in white * y))
"#;

#[test]
fn luminance_images_are_neutral_and_views_are_layers() {
    let dir = tempfile::tempdir().unwrap();
    let Some(want) = numbers("luminance reference", LUMINANCE_SCRIPT, dir.path()) else { return };
    let path = dir.path().join("fog.exr");
    let left = colour(&path, None);
    assert_close(&flat(&left), &want, 1e-6, "default view");
    let right = colour(&path, Some("right"));
    let tripled: Vec<f64> = want.iter().map(|v| 3.0 * v).collect();
    assert_close(&flat(&right), &tripled, 1e-6, "--layer right");
    let info = run_ok(&["info", path.to_str().unwrap(), "--layer", "right"]);
    assert!(info.contains("layout: luminance (Y, shown neutral)"), "{info}");
    let out = spectone(&["info", path.to_str().unwrap(), "--layer", "centre"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("no spectral layer `centre`; layers found: `` (no prefix), `right`"),
        "{}",
        stderr(&out)
    );
}

/// TestImages/WideFloatRange has `G` only; Chromaticities/XYZ holds X, Y, Z in R, G, B under
/// red (1, 0), green (0, 1), blue (0, 0), white (⅓, ⅓).
const SUBSET_SCRIPT: &str = r#"
import sys, numpy as np, OpenEXR, colour
out = sys.argv[1]
G = np.array([[0.5, 1.0], [2.0, 8.0]], np.float32)
with OpenEXR.File({"compression": OpenEXR.NO_COMPRESSION, "type": OpenEXR.scanlineimage}, {"G": OpenEXR.Channel(G)}) as f:
    f.write(out + "/green.exr")
R, B = 0.5 * G, 0.25 * G
xyz_chroma = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1 / 3, 1 / 3)
with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage, "chromaticities": xyz_chroma},
                  {"R": OpenEXR.Channel(R), "G": OpenEXR.Channel(G), "B": OpenEXR.Channel(B)}) as f:
    f.write(out + "/xyz.exr")
M = colour.models.RGB_COLOURSPACE_BT709.matrix_RGB_to_XYZ
green = np.stack([0 * G, G, 0 * G], -1) @ M.T
print(" ".join(repr(float(v)) for v in list(green.ravel()) + list(np.stack([R, G, B], -1).ravel())))
"#;

#[test]
fn a_subset_of_rgb_is_zero_filled_and_the_xyz_convention_is_the_identity() {
    let dir = tempfile::tempdir().unwrap();
    let Some(want) = numbers("subset reference", SUBSET_SCRIPT, dir.path()) else { return };
    let green = colour(&dir.path().join("green.exr"), None);
    assert_eq!(green.missing, ["R", "B"]);
    assert_close(&flat(&green), &want[..12], 1e-6, "G only");
    let info = run_ok(&["info", dir.path().join("green.exr").to_str().unwrap()]);
    assert!(info.contains("layout: RGB colour, no R, B channel (read as 0)"), "{info}");
    let xyz = colour(&dir.path().join("xyz.exr"), None);
    assert!(xyz.missing.is_empty());
    assert_close(&flat(&xyz), &want[12..], 1e-6, "XYZ convention");
}

/// A header that claims a large data window with nothing after it (Damaged/memory_DOS_1 is
/// 355 bytes): refused before allocating, whatever the memory limit.
fn header_only(dir: &Path) -> Option<PathBuf> {
    let script = r#"
import sys, numpy as np, OpenEXR
out = sys.argv[1]
with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                  {"R": OpenEXR.Channel(np.zeros((4, 4), np.float32)), "G": OpenEXR.Channel(np.zeros((4, 4), np.float32)),
                   "B": OpenEXR.Channel(np.zeros((4, 4), np.float32))}) as f:
    f.write(out + "/small.exr")
data = open(out + "/small.exr", "rb").read()
key = b"dataWindow\x00box2i\x00"
at = data.index(key) + len(key) + 4
# The headers end where the offset table starts: its one entry points 8 bytes past itself.
end = next(p for p in range(len(data) - 8) if int.from_bytes(data[p : p + 8], "little") == p + 8)
# dataWindow max corner 59999 × 59999 (3.6e9 pixels), the file cut after the header.
data = data[: at + 8] + (59999).to_bytes(4, "little") * 2 + data[at + 16 :]
open(out + "/dos.exr", "wb").write(data[:end])
print(end)
"#;
    let out = python_output(python("crafted header")?, script, &[dir.as_os_str()]);
    assert!(out.trim().parse::<usize>().unwrap() < 1000, "{out}");
    Some(dir.join("dos.exr"))
}

#[test]
fn a_header_claiming_more_than_its_file_is_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let Some(path) = header_only(dir.path()) else { return };
    let options = ReadOptions { layer: None, max_memory: u64::MAX };
    let e = read_exr(&path, &options).unwrap_err();
    assert!(matches!(e, ExrError::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("offset tables need"), "{e}");
    // The command line's peak memory stays small (getrusage of the child, in Python).
    let script = r#"
import sys, resource, subprocess
r = subprocess.run([sys.argv[1], "info", sys.argv[2], "--max-memory", "1000G"], capture_output=True)
print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"#;
    let Some(py) = python("peak RSS") else { return };
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_spectone"));
    let out = python_output(py, script, &[exe.as_os_str(), path.as_os_str()]);
    let v: Vec<u64> = out.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(v[0], 1, "{out}");
    assert!(v[1] < 64 * 1024, "peak RSS {} KiB", v[1]);
}

#[test]
fn a_black_image_renders_black_under_auto_k_with_a_notice() {
    let dir = tempfile::tempdir().unwrap();
    let script = r#"
import sys, numpy as np, OpenEXR
z = np.zeros((3, 4), np.float32)
with OpenEXR.File({"compression": OpenEXR.NO_COMPRESSION, "type": OpenEXR.scanlineimage},
                  {"R": OpenEXR.Channel(z), "G": OpenEXR.Channel(z), "B": OpenEXR.Channel(z)}) as f:
    f.write(sys.argv[1] + "/black.exr")
"#;
    let Some(py) = python("black image") else { return };
    python_output(py, script, &[dir.path().as_os_str()]);
    let path = dir.path().join("black.exr");
    let png = dir.path().join("black.png");
    let out = spectone(&["render", path.to_str().unwrap(), "--k", "auto", "-o", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.lines().filter(|l| l.contains("falls back to k = 1")).count(), 1, "{err}");
    let image = image::open(&png).unwrap().to_rgb8();
    assert!(image.pixels().all(|p| p.0 == [0, 0, 0]));
}

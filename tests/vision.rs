//! Colour-vision deficiencies from the command line and through the library: the matrix path
//! against colour-science's `matrix_cvd_Machado2009`, `--vision` on a render and in its PNG
//! metadata, and a neutral that stays neutral.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::OsStr;
use std::path::Path;

use spectone::core::colour::colorspace::{mul, Primaries};
use spectone::core::colour::dichromacy::Deficiency;
use spectone::core::colour::machado::machado_rgb_matrix;
use spectone::core::colour::vision::{Severity, Vision, VisionStep};

/// colour-science 0.4.7: Machado's matrix for a deficiency and severity, and the same moved to
/// XYZ by colour-science's own sRGB matrices, `M_XYZ = inv(A)·M·A`, A = sRGB's
/// `matrix_XYZ_to_RGB`. At the tabulated severities (0, 0.1, …, 1) this is
/// `matrix_cvd_Machado2009`; between them that function extrapolates from the segment above
/// (its `searchsorted` picks the next sample as the lower end: at 0.55 it extrapolates 0.6–0.7
/// back), so the script interpolates the two neighbouring entries of its table
/// `CVD_MATRICES_MACHADO2010` instead, as Machado et al. (2009, §4) describe.
const MACHADO: &str = r#"
import sys, numpy as np, colour
from colour.blindness import CVD_MATRICES_MACHADO2010
a = colour.RGB_COLOURSPACES["sRGB"].matrix_XYZ_to_RGB
names = {"protan": "Protanomaly", "deutan": "Deuteranomaly", "tritan": "Tritanomaly"}
for case in sys.argv[1].split(";"):
    name, s = case.split(":")
    s = float(s)
    if round(s * 10) == s * 10:
        m = colour.blindness.matrix_cvd_Machado2009(names[name], s)
    else:
        table = CVD_MATRICES_MACHADO2010[names[name]]
        lo = np.floor(s * 10) / 10
        hi = round(lo + 0.1, 1)
        m = table[round(lo, 1)] + (s - lo) / 0.1 * (table[hi] - table[round(lo, 1)])
    print(" ".join(repr(v) for v in np.concatenate([m.ravel(), (np.linalg.inv(a) @ m @ a).ravel()])))
"#;

#[test]
fn the_matrix_path_matches_colour_sciences_machado_2009() {
    let cases = ["protan:0.1", "protan:0.55", "deutan:0.3", "deutan:0.87", "tritan:0.4", "tritan:0.9", "deutan:0.25"];
    let Some(python) = common::python("Machado 2009 against colour-science") else { return };
    let out = common::python_output(python, MACHADO, &[OsStr::new(&cases.join(";"))]);
    for (case, line) in cases.iter().zip(out.lines()) {
        let theirs: Vec<f64> = line.split_whitespace().map(|v| v.parse().unwrap()).collect();
        let vision = case.parse::<Vision>().unwrap();
        // The linear-sRGB matrix itself: the same to rounding.
        let rgb = machado_rgb_matrix(vision.deficiency, vision.severity.value());
        for (i, (a, b)) in rgb.iter().flatten().zip(&theirs[..9]).enumerate() {
            assert!((a - b).abs() < 1e-9, "{case} [{i}]: ours {a}, colour-science {b}");
        }
        // Moved to XYZ through each side's sRGB matrices, which differ in their fourth decimal
        // (how each derives them from IEC 61966-2-1's primaries and white): within 5e-4.
        let VisionStep::Matrix(ours) = vision.for_colour() else { panic!("{case}: a matrix") };
        for (i, (a, b)) in ours.iter().flatten().zip(&theirs[9..]).enumerate() {
            assert!((a - b).abs() < 5e-4, "{case} [{i}]: ours {a}, colour-science {b}");
        }
    }
}

#[test]
fn severity_zero_is_the_identity_on_the_matrix_path() {
    for d in Deficiency::ALL {
        let v = Vision { severity: Severity::new(0.0).unwrap(), ..Vision::dichromat(d) };
        let step = v.for_colour();
        let xyz = [0.3, 0.5, 0.2];
        for (a, b) in step.apply(xyz).iter().zip(xyz) {
            assert!((a - b).abs() < 1e-12, "{d}");
        }
    }
    // sRGB white is white to every Machado matrix (their rows sum to 1).
    let white = mul(Primaries::Srgb.space().xyz_from_rgb(), [1.0; 3]);
    let step = "deutan:0.6".parse::<Vision>().unwrap().for_colour();
    for (a, b) in step.apply(white).iter().zip(white) {
        assert!((a - b).abs() < 1e-5);
    }
}

fn png_text(path: &Path) -> Vec<(String, String)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let reader = decoder.read_info().unwrap();
    reader.info().uncompressed_latin1_text.iter().map(|t| (t.keyword.clone(), t.text.clone())).collect()
}

fn png_pixels(path: &Path) -> Vec<u8> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    buf
}

#[test]
fn render_with_vision_records_it_and_changes_the_colours() {
    let dir = tempfile::tempdir().unwrap();
    let cornell = common::sample("cornell_box_31.exr");
    let (normal, deutan) = (dir.path().join("normal.png"), dir.path().join("deutan.png"));
    let render = |out: &Path, extra: &[&str]| {
        let mut args: Vec<&OsStr> = vec!["render".as_ref(), cornell.as_os_str(), "--k".as_ref(), "3".as_ref()];
        args.extend(extra.iter().map(OsStr::new));
        args.extend(["-o".as_ref(), out.as_os_str()]);
        common::run_ok(&args)
    };
    render(&normal, &[]);
    let said = render(&deutan, &["--vision", "deutan", "--vision-model", "vienot"]);
    assert!(png_text(&normal).contains(&("vision".to_string(), "normal".to_string())));
    let vision = png_text(&deutan).into_iter().find(|(k, _)| k == "vision").map(|(_, v)| v);
    assert_eq!(vision.as_deref(), Some("deutan (vienot)"), "{said}");
    assert_ne!(png_pixels(&normal), png_pixels(&deutan));
    // A bad severity is refused with what was wrong.
    let o = common::spectone(&["render", "seed", "--vision", "deutan:2", "-o", "x.png"]);
    assert!(!o.status.success());
    assert!(common::stderr(&o).contains("severity `2` is not a number from 0 (normal) to 1"), "{}", common::stderr(&o));
}

//! Chromatic adaptation against colour-science 0.4.7: Bradford, CAT16 and von Kries (the
//! Hunt–Pointer–Estévez cones) by `colour.adaptation.chromatic_adaptation_VonKries` (full
//! adaptation), for colours and whites of every kind; and the CIE 2015 cone space, whose matrix
//! is fitted here from colour's own tables of the CIE 2006 LMS fundamentals and the CIE 2015 XYZ
//! functions.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::OsStr;

use spectone::core::colour::adaptation::{Cat, XYZ2015_FROM_LMS2006};
use spectone::core::colour::colorspace::mul;
use spectone::core::spectral::cmf::Observer;

/// Colours (XYZ) adapted between whites.
const CASES: [([f64; 3], [f64; 3], [f64; 3]); 5] = [
    // A white to D65, a saturated red, a dark blue, a white to D50, an F11 white to E.
    ([0.2, 0.12, 0.05], [1.09850, 1.0, 0.35585], [0.95047, 1.0, 1.08883]),
    ([0.41, 0.21, 0.02], [0.95047, 1.0, 1.08883], [0.96422, 1.0, 0.82521]),
    ([0.05, 0.04, 0.3], [1.0, 1.0, 1.0], [1.09850, 1.0, 0.35585]),
    ([0.95047, 1.0, 1.08883], [0.95047, 1.0, 1.08883], [0.96422, 1.0, 0.82521]),
    ([0.5, 0.5, 0.5], [1.00962, 1.0, 0.64350], [1.0, 1.0, 1.0]),
];

/// Prints one line per case and transform: colour's adapted X Y Z.
const COLOUR_ADAPTED: &str = r#"
import sys, json, warnings
warnings.filterwarnings("ignore")
import numpy as np
import colour
cases = json.loads(sys.argv[1])
for transform in ["Bradford", "CAT16", "Von Kries"]:
    for xyz, w, wr in cases:
        out = colour.adaptation.chromatic_adaptation_VonKries(np.array(xyz), np.array(w), np.array(wr), transform=transform)
        print(transform, *(repr(float(v)) for v in out))
"#;

#[test]
fn bradford_cat16_and_von_kries_match_colour_science() {
    let Some(python) = common::python("chromatic adaptation against colour-science") else { return };
    let json = format!(
        "[{}]",
        CASES.iter().map(|(x, w, wr)| format!("[{x:?}, {w:?}, {wr:?}]")).collect::<Vec<_>>().join(", ")
    );
    let out = common::python_output(python, COLOUR_ADAPTED, &[OsStr::new(&json)]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3 * CASES.len(), "{out}");
    let transforms = [("Bradford", Cat::Bradford), ("CAT16", Cat::Cat16), ("Von", Cat::VonKries)];
    for (t, (name, cat)) in transforms.iter().enumerate() {
        for (i, (xyz, from, to)) in CASES.iter().enumerate() {
            let line = lines[t * CASES.len() + i];
            let cells: Vec<&str> = line.split(' ').collect();
            assert_eq!(cells[0], *name, "{line}");
            let want: Vec<f64> = cells[cells.len() - 3..].iter().map(|c| c.parse().unwrap()).collect();
            let got = mul(&cat.matrix(Observer::Cie1931, *from, *to).unwrap(), *xyz);
            for c in 0..3 {
                assert!((got[c] - want[c]).abs() <= 1e-6, "{name} case {i}: spectone {got:?}, colour {want:?}");
            }
        }
    }
}

/// Prints the least-squares matrix M with XYZ₂₀₁₅ = M · LMS₂₀₀₆ over colour's 1 nm tables.
const FIT_LMS: &str = r#"
import warnings
warnings.filterwarnings("ignore")
import numpy as np
import colour
lms = colour.MSDS_CMFS["Stockman & Sharpe 2 Degree Cone Fundamentals"]
xyz = colour.MSDS_CMFS["CIE 2015 2 Degree Standard Observer"]
shape = colour.SpectralShape(max(lms.shape.start, xyz.shape.start), min(lms.shape.end, xyz.shape.end), 1)
L = lms.copy().align(shape).values
X = xyz.copy().align(shape).values
M, *_ = np.linalg.lstsq(L, X, rcond=None)
for row in M.T:
    print(*(repr(float(v)) for v in row))
"#;

#[test]
fn the_2015_cone_matrix_is_the_one_relating_colour_s_tables() {
    let Some(python) = common::python("the CIE 2015 cone matrix against colour-science's tables") else { return };
    let out = common::python_output(python, FIT_LMS, &[]);
    let rows: Vec<Vec<f64>> = out.lines().map(|l| l.split(' ').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 3, "{out}");
    for (r, row) in rows.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            // The tables carry 6–7 significant digits: the fit recovers CIE 170-2's matrix to 1e-4.
            assert!(
                (v - XYZ2015_FROM_LMS2006[r][c]).abs() < 1e-4,
                "row {r} col {c}: fit {v}, CIE 170-2 {}",
                XYZ2015_FROM_LMS2006[r][c]
            );
        }
    }
}

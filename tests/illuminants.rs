//! The illuminants' spectra against colour-science 0.4.7: the white point (xy) of the CIE
//! D series from its own formula (`sd_CIE_illuminant_D_series`), of a Planckian radiator
//! (`sd_blackbody`, c₂ = 1.4388e-2 m·K as CIE 015 specifies) and of tabulated lamps
//! (`SDS_ILLUMINANTS`), each integrated by colour's `sd_to_XYZ(method="Integration")` against
//! its own CIE 1931 2° table; spectone integrates its spectrum exactly (linear between samples).
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::ffi::OsStr;

use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;

/// Prints `name x y` for each name in argv: colour-science's white point of that light.
const COLOUR_WHITES: &str = r#"
import sys, warnings
warnings.filterwarnings("ignore")
import colour
cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
def sd(name):
    if name.startswith("d:"):
        return colour.sd_CIE_illuminant_D_series(colour.temperature.CCT_to_xy_CIE_D(float(name[2:])))
    if name.startswith("planck:"):
        return colour.sd_blackbody(float(name[7:]), colour.SpectralShape(300, 830, 1), c2=1.4388e-2)
    return colour.SDS_ILLUMINANTS[{"f2": "FL2", "f11": "FL11"}.get(name, name.upper())]
for name in sys.argv[1:]:
    x, y = colour.XYZ_to_xy(colour.sd_to_XYZ(sd(name), cmfs, method="Integration"))
    print(name, repr(float(x)), repr(float(y)))
"#;

#[test]
fn white_points_match_colour_science() {
    let names = ["d:5000", "d:6504", "d:9300", "planck:2856", "f2", "f11", "led-b3", "d50", "d75", "a"];
    let Some(python) = common::python("illuminant white points against colour-science") else { return };
    let args: Vec<&OsStr> = names.iter().map(OsStr::new).collect();
    let out = common::python_output(python, COLOUR_WHITES, &args);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), names.len(), "{out}");
    for (name, line) in names.iter().zip(lines) {
        let cells: Vec<&str> = line.split(' ').collect();
        assert_eq!(cells[0], *name);
        let want = [cells[1].parse::<f64>().unwrap(), cells[2].parse::<f64>().unwrap()];
        let illuminant: Illuminant = name.parse().unwrap();
        let [x, y, z] = illuminant.white(Observer::Cie1931).unwrap();
        let got = [x / (x + y + z), y / (x + y + z)];
        for c in 0..2 {
            assert!((got[c] - want[c]).abs() <= 1e-4, "{name}: spectone xy {got:?}, colour-science {want:?}");
        }
    }
}

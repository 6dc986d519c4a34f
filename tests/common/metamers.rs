//! A metameric pair under D65, built for the metamerism tests: a flat grey of 0.5 and the grey
//! plus a metameric black, the part of a 100 nm sine (amplitude 0.2) that D65's three weight
//! vectors W (CIE 1931, exact bin weights) do not see, `v − Wᵀ(WWᵀ)⁻¹W·v` (Wyszecki & Stiles
//! 1982, §3.8.5), over 30 bins of 10 nm from 400 to 700 nm.

use std::ffi::OsStr;

use spectone::core::colour::colorspace::{invert, mul};
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::method::IntegrationMethod;

/// Band centres 405…695 nm (the bins 400–410, …, 690–700 nm).
pub fn centres() -> Vec<f64> {
    (0..30).map(|i| 405.0 + 10.0 * f64::from(i)).collect()
}

/// The bins' edges, 400…700 nm.
pub fn edges() -> Vec<f64> {
    (0..=30).map(|i| 400.0 + 10.0 * f64::from(i)).collect()
}

/// The grey and its metamer.
pub fn pair() -> [Vec<f64>; 2] {
    let bins = Bins::from_centres(&centres(), None).unwrap();
    let light = Illuminant::D65.spectrum().unwrap();
    let w = IntegrationMethod::Exact.weights_for_bins(&bins, Observer::Cie1931.cmf(), Some(&light)).weights;
    let v: Vec<f64> =
        centres().iter().map(|c| 0.2 * (2.0 * std::f64::consts::PI * (c - 400.0) / 100.0).sin()).collect();
    let wwt: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| w.iter().map(|c| c[i] * c[j]).sum()));
    let wv: [f64; 3] = std::array::from_fn(|i| w.iter().zip(&v).map(|(c, x)| c[i] * x).sum());
    let k = mul(&invert(&wwt).unwrap(), wv);
    let second = v.iter().zip(&w).map(|(x, c)| 0.5 + x - (0..3).map(|i| c[i] * k[i]).sum::<f64>()).collect();
    [vec![0.5; 30], second]
}

/// The pair as a 1×2 ENVI reflectance cube `dir/pair.hdr` (f32, BIP; reflectance scale factor
/// 1; band centres in the header, 10 nm wide).
pub fn write_cube(dir: &std::path::Path) -> std::path::PathBuf {
    let [a, b] = pair();
    let data: Vec<u8> = a.iter().chain(&b).flat_map(|v| (*v as f32).to_le_bytes()).collect();
    std::fs::write(dir.join("pair.img"), data).unwrap();
    let list = |f: &dyn Fn(f64) -> String| centres().into_iter().map(f).collect::<Vec<_>>().join(" , ");
    let header = format!(
        "ENVI\nsamples = 2\nlines = 1\nbands = 30\nheader offset = 0\nfile type = ENVI Standard\n\
         data type = 4\ninterleave = bip\nbyte order = 0\nreflectance scale factor = 1\n\
         wavelength units = Nanometers\nwavelength = {{ {} }}\nfwhm = {{ {} }}\n",
        list(&|c| c.to_string()),
        list(&|_| "10".to_string())
    );
    let path = dir.join("pair.hdr");
    std::fs::write(&path, header).unwrap();
    path
}

/// colour-science 0.4.7 on the same step reflectances: per light, the pair's ΔE2000 in CIELAB of
/// the light's white, and the ΔE2000 of each spectrum between D65 and this light adapted to D65
/// (Bradford), by a 0.01 nm trapezoid of reflectance × light × CMF.
const COLOUR_SCIENCE: &str = r#"
import sys, json, numpy as np, colour
edges, pair = json.loads(sys.argv[1]), json.loads(sys.argv[2])
cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
lam = np.arange(360.0, 830.0 + 1e-9, 0.01)
cmf = np.stack([np.interp(lam, cmfs.wavelengths, cmfs.values[:, i], left=0, right=0) for i in range(3)], 1)
def light(name):
    if name == "e":
        return np.ones_like(lam)
    sd = colour.SDS_ILLUMINANTS[{"f11": "FL11"}.get(name, name.upper())]
    return np.interp(lam, sd.wavelengths, sd.values, left=0, right=0)
def step(r):
    out = np.zeros_like(lam)
    for lo, hi, v in zip(edges[:-1], edges[1:], r):
        out[(lam >= lo) & (lam < hi)] = v
    return out
def trapezoid(f):
    return np.array([np.trapezoid(f * cmf[:, i], lam) for i in range(3)])
def xyz(r, s):
    return trapezoid(step(r) * s) / trapezoid(s)[1]
d65 = light("d65")
w_d65 = trapezoid(d65) / trapezoid(d65)[1]
for name in sys.argv[3].split(","):
    s = light(name)
    w = trapezoid(s) / trapezoid(s)[1]
    lab = [colour.XYZ_to_Lab(xyz(r, s), colour.XYZ_to_xy(w)) for r in pair]
    shifts = []
    for r in pair:
        moved = colour.adaptation.chromatic_adaptation_VonKries(xyz(r, s), w, w_d65, transform="Bradford")
        shifts.append(colour.delta_E(colour.XYZ_to_Lab(xyz(r, d65), colour.XYZ_to_xy(w_d65)),
                                     colour.XYZ_to_Lab(moved, colour.XYZ_to_xy(w_d65)), method="CIE 2000"))
    print(name, colour.delta_E(lab[0], lab[1], method="CIE 2000"), *shifts)
"#;

/// (light, pair ΔE2000, each spectrum's ΔE2000 between D65 and the light) by colour-science.
pub fn reference(lights: &str) -> Option<Vec<(String, f64, [f64; 2])>> {
    let python = super::python("metamerism against colour-science")?;
    let json = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(","));
    let [a, b] = pair();
    let pair = format!("[{},{}]", json(&a), json(&b));
    let edges = json(&edges());
    let out =
        super::python_output(python, COLOUR_SCIENCE, &[OsStr::new(&edges), OsStr::new(&pair), OsStr::new(lights)]);
    Some(
        out.lines()
            .map(|l| {
                let v: Vec<&str> = l.split_whitespace().collect();
                (v[0].to_string(), v[1].parse().unwrap(), [v[2].parse().unwrap(), v[3].parse().unwrap()])
            })
            .collect(),
    )
}

//! A metameric pair under D65, built for the metamerism tests: a flat grey of 0.5 and the grey
//! plus a metameric black, the part of a 100 nm sine (amplitude 0.2) that D65's three weight
//! vectors W (CIE 1931, exact bin weights) do not see, `v − Wᵀ(WWᵀ)⁻¹W·v` (Wyszecki & Stiles
//! 1982, §3.8.5), over 30 bins of 10 nm from 400 to 700 nm.

use spectone::core::colour::colorspace::{invert, mul};
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::method::IntegrationMethod;

/// Band centres 405…695 nm (the bins 400–410, …, 690–700 nm).
pub fn centres() -> Vec<f64> {
    (0..30).map(|i| 405.0 + 10.0 * f64::from(i)).collect()
}

/// The centres as `--wavelengths` takes them.
pub fn wavelengths_flag() -> String {
    centres().iter().map(|c| c.to_string()).collect::<Vec<_>>().join(",")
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

/// The pair as a 1×2 reflectance cube `dir/pair.npy` (open it with `--wavelengths` and
/// `--quantity reflectance`).
pub fn write_cube(dir: &std::path::Path) -> std::path::PathBuf {
    let [a, b] = pair();
    let values: Vec<f32> = a.iter().chain(&b).map(|v| *v as f32).collect();
    super::write_npy(dir, "pair.npy", (1, 2, 30), &values)
}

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

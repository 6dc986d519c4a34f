use super::*;
use crate::core::colour::colorspace::invert;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// 30 bins of 10 nm, 400–700 nm.
fn bins() -> Bins {
    Bins::from_edges(&(0..=30).map(|i| 400.0 + 10.0 * f64::from(i)).collect::<Vec<_>>()).unwrap()
}

/// A metameric pair under D65 (CIE 1931, exact bin weights), built here: a flat grey of 0.5, and
/// the grey plus a metameric black, the part of a 100 nm sine (amplitude 0.2) that D65's three
/// weight vectors W do not see: `black = v − Wᵀ(WWᵀ)⁻¹W·v` (Wyszecki & Stiles 1982, §3.8.5).
fn metameric_pair() -> [Vec<f64>; 2] {
    let bins = bins();
    let light = Illuminant::D65.spectrum().unwrap();
    let w = IntegrationMethod::Exact.weights_for_bins(&bins, Observer::Cie1931.cmf(), Some(&light)).weights;
    let v: Vec<f64> = bins
        .as_slice()
        .iter()
        .map(|b| 0.2 * (2.0 * std::f64::consts::PI * (b.centre() - 400.0) / 100.0).sin())
        .collect();
    let wwt: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| w.iter().map(|c| c[i] * c[j]).sum()));
    let wv: [f64; 3] = std::array::from_fn(|i| w.iter().zip(&v).map(|(c, x)| c[i] * x).sum());
    let coefficients = mul(&invert(&wwt).unwrap(), wv);
    let second = v.iter().zip(&w).map(|(x, c)| 0.5 + x - (0..3).map(|i| c[i] * coefficients[i]).sum::<f64>()).collect();
    [vec![0.5; 30], second]
}

#[test]
fn a_constructed_metameric_pair_matches_under_d65_and_parts_under_a() {
    let [first, second] = metameric_pair();
    assert!(second.iter().all(|r| (0.0..=1.0).contains(r)), "{second:?}");
    assert!(first.iter().zip(&second).any(|(a, b)| (a - b).abs() > 0.1), "the two spectra differ");
    let lights = [Illuminant::D65, Illuminant::A, Illuminant::E];
    let rows = pair_metamerism(&bins(), [&first, &second], Observer::Cie1931.cmf(), IntegrationMethod::Exact, &lights)
        .unwrap();
    assert!(rows[0].delta_e < 1e-9 && rows[0].index < 1e-9, "{:?}", rows[0]);
    // The values under A and E, checked by hand with colour-science 0.4.7 (its CIE 1931 table and
    // SDS_ILLUMINANTS, a 0.01 nm trapezoid of the step reflectances, the metameric black built
    // again there, XYZ_to_Lab with the light's white, delta_E "CIE 2000"): 4.7516 under A and
    // 2.4474 under E (ours 4.7523 and 2.4476; tests/metamerism.rs repeats the check on every run).
    assert!((rows[1].delta_e - 4.752).abs() < 2e-3, "A: {}", rows[1].delta_e);
    assert!((rows[2].delta_e - 2.448).abs() < 2e-3, "E: {}", rows[2].delta_e);
    // An exact match under the reference needs no correction: the index is the ΔE2000.
    for row in &rows {
        assert!((row.index - row.delta_e).abs() < 1e-6, "{row:?}");
    }
}

#[test]
fn the_special_index_corrects_a_pair_that_is_not_quite_a_match() {
    // Scaling the second spectrum by 1.02 breaks the match under every light by the same ratio;
    // the multiplicative correction takes exactly that out, so the index is the one of the
    // exact pair.
    let [first, second] = metameric_pair();
    let brighter: Vec<f64> = second.iter().map(|r| r * 1.02).collect();
    let lights = default_lights();
    let cmf = Observer::Cie1931.cmf();
    let exact = pair_metamerism(&bins(), [&first, &second], cmf, IntegrationMethod::Exact, &lights).unwrap();
    let off = pair_metamerism(&bins(), [&first, &brighter], cmf, IntegrationMethod::Exact, &lights).unwrap();
    assert!(off[0].delta_e > 0.3, "no longer a match under D65: {}", off[0].delta_e);
    for (a, b) in exact.iter().zip(&off) {
        assert!((a.index - b.index).abs() < 1e-9, "{a:?} vs {b:?}");
    }
}

#[test]
fn the_map_is_zero_for_the_same_light_and_adapts_a_grey_to_zero() {
    let cmf = Observer::Cie1931.cmf();
    let (d65, a) = (Illuminant::D65.spectrum().unwrap(), Illuminant::A.spectrum().unwrap());
    let (white_d65, white_a) = (reflector_white(cmf, &d65), reflector_white(cmf, &a));
    // A grey of 0.2 under each light is 0.2 × its white: Bradford takes one white to the other.
    let grey = |w: [f64; 3]| XyzImage::new(1, 1, vec![w.map(|v| (0.2 * v) as f32)]).unwrap();
    let map = metamerism_map(&grey(white_d65), white_d65, &grey(white_a), white_a).unwrap();
    assert!(map.values()[0].abs() < 1e-4, "{}", map.values()[0]);
    let colours = XyzImage::new(2, 1, vec![[0.3, 0.2, 0.1], [f32::NAN, 0.0, 0.0]]).unwrap();
    let same = metamerism_map(&colours, white_d65, &colours, white_d65).unwrap();
    assert!(same.values()[0].abs() < 1e-9, "{}", same.values()[0]);
    assert!(same.values()[1].is_nan());
    let small = XyzImage::new(1, 1, vec![[0.0; 3]]).unwrap();
    assert!(matches!(metamerism_map(&colours, white_d65, &small, white_a), Err(CompareError::SizeMismatch { .. })));
}

#[test]
fn lit_twice_takes_each_light_s_white_and_refuses_what_no_light_changes() {
    let cmf = Observer::Cie1931.cmf();
    let white = |light: &Illuminant| reflector_white(cmf, &light.spectrum().unwrap());
    let grey = |w: [f64; 3]| XyzImage::new(1, 1, vec![w.map(|v| (0.2 * v) as f32)]).unwrap();
    let (a_xyz, f11) = (grey(white(&Illuminant::D65)), Illuminant::Cie(CieTable::F(Fluorescent::F11)));
    let b_xyz = grey(white(&f11));
    let reflectance = SpectralImage::new(1, 1, bins(), Quantity::Reflectance, vec![0.2; 30]).unwrap();
    let map = lit_twice(&Source::Spectral(reflectance), cmf, (&a_xyz, &Illuminant::D65), (&b_xyz, &f11)).unwrap();
    assert!(map.values()[0].abs() < 1e-4, "a grey adapts to a grey: {}", map.values()[0]);
    let radiance = SpectralImage::new(1, 1, bins(), Quantity::Radiance, vec![0.2; 30]).unwrap();
    let refused = lit_twice(&Source::Spectral(radiance), cmf, (&a_xyz, &Illuminant::D65), (&b_xyz, &f11)).unwrap_err();
    assert_eq!(
        refused.to_string(),
        "metamerism needs a reflectance image, but this is a radiance image (it emits its own light)"
    );
    assert_eq!(metamerism_label(&Illuminant::D65, &f11), "ΔE2000, d65 vs f11 (adapted, Bradford)");
}

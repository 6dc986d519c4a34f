//! Published numbers the core must reproduce: CMF integrals, white points, and the binned seed
//! scene converging to its closed form.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use spectone::core::colour::tonemap::chromaticity;
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::Source;
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::image::{Quantity, SpectralImage};
use spectone::core::spectral::method::IntegrationMethod;
use spectone::core::spectral::scene::SeedScene;
use spectone::core::spectral::xyz::integrate;

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

#[test]
fn cmf_integrals_match_the_table_sums() {
    // data/SOURCES.md: Σȳ over 360–830 nm at 1 nm = 106.85691710117203. The exact integral of the
    // linear interpolant is that sum minus half of the two end samples (trapezoid rule).
    let c = Observer::Cie1931.cmf();
    let want = 106.85691710117203 - 0.5 * (3.917e-06 + 4.5181e-07);
    assert!(rel(c.integral(360.0, 830.0)[1], want) < 1e-13);
    // Issue #2 reference, independently computed: ∫_380^780 ȳ = 106.85639928288.
    assert!(rel(c.integral(380.0, 780.0)[1], 106.85639928288) < 1e-12);
    // CIE 2015 2°: the three 1 nm sums are equal by construction (equal-energy white at
    // x = y = 1/3); sum = integral + half of the two end samples.
    let c15 = Observer::Cie2015.cmf();
    let [x, y, z] = c15.integral(390.0, 830.0);
    let ends = |i: usize| 0.5 * (c15.at(390.0)[i] + c15.at(830.0)[i]);
    let sums = [x + ends(0), y + ends(1), z + ends(2)];
    for (got, want) in sums.iter().zip([113.04231843009397, 113.04231457233747, 113.04231489169997]) {
        assert!(rel(*got, want) < 1e-12, "{got} vs {want}");
    }
    // CIE 1964 10°: Σȳ₁₀ over 360–830 = 116.661877102312 (minus half the end samples).
    let y10 = Observer::Cie1964.cmf().integral(360.0, 830.0)[1];
    assert!(rel(y10, 116.661877102312) < 1e-6, "{y10}");
}

/// The XYZ of a perfect white reflector (reflectance 1 in 1 nm bins over the table's range)
/// under `illuminant`, through the reflective path of the pipeline (Y = 1 by its normalisation).
fn white_reflector(observer: Observer, illuminant: Illuminant) -> [f64; 3] {
    let (lo, hi) = observer.cmf().domain();
    let bins = Bins::uniform(lo, hi, 1.0).unwrap();
    let cube = SpectralImage::new(1, 1, bins.clone(), Quantity::Reflectance, vec![1.0; bins.len()]).unwrap();
    let options = XyzOptions { observer, illuminant, method: IntegrationMethod::Exact, vision: None };
    let stage = compute_xyz(&Source::Spectral(cube), &options).unwrap();
    stage.xyz.data()[0].map(f64::from)
}

#[test]
fn white_points_match_the_published_chromaticities() {
    // CIE 15:2004 Table T.3 (and CIE 015:2018 Table 7.1), x, y of the white of each illuminant
    // for the 2° and 10° observers, computed there from the 5 nm tables; ours integrates the
    // 1 nm tables (and D65 linearly between its 5 nm values), which moves the fifth decimal.
    let published = [
        (Observer::Cie1931, Illuminant::D65, [0.31272, 0.32903]),
        (Observer::Cie1964, Illuminant::D65, [0.31382, 0.33100]),
        (Observer::Cie1931, Illuminant::A, [0.44757, 0.40745]),
        (Observer::Cie1964, Illuminant::A, [0.45117, 0.40594]),
        // Equal energy: x = y = 1/3 (to the 1931 table's rounding: its three sums differ by 1e-5).
        (Observer::Cie1931, Illuminant::E, [1.0 / 3.0, 1.0 / 3.0]),
    ];
    for (observer, illuminant, want) in published {
        let what = format!("{illuminant} white, {observer} observer");
        let xyz = white_reflector(observer, illuminant);
        assert!((xyz[1] - 1.0).abs() < 1e-6, "{what}: Y = {}", xyz[1]);
        let xy = chromaticity(xyz).unwrap();
        assert!(
            (xy[0] - want[0]).abs() < 5e-5 && (xy[1] - want[1]).abs() < 5e-5,
            "{what}: xy {xy:?}, published {want:?}"
        );
    }
    // CIE 2015 2°: equal-energy white is x = y = 1/3 by construction (CIE 170-2:2015 §6), for
    // the 1 nm sums; the exact integral of the interpolant lacks half of each end sample
    // (z̄(390) = 0.0185 of a 113 sum), which moves xy by 1e-5.
    let xy = chromaticity(white_reflector(Observer::Cie2015, Illuminant::E)).unwrap();
    assert!((xy[0] - 1.0 / 3.0).abs() < 2e-5 && (xy[1] - 1.0 / 3.0).abs() < 2e-5, "E white, 2015: {xy:?}");
}

/// Largest |ΔXYZ| of the binned seed scene against the closed form, relative to the largest Y.
fn binned_seed_error(step: f64) -> f64 {
    let scene = SeedScene::new(512, 4).unwrap();
    let cmf = Observer::Cie1931.cmf();
    let exact = scene.closed_form_xyz(cmf);
    let bins = Bins::uniform(380.0, 800.0, step).unwrap();
    let spectral = scene.binned(&bins);
    let (binned, _) = integrate(&spectral, &IntegrationMethod::Exact.weights(&spectral, cmf, None));
    let y_max = exact.data().iter().map(|p| f64::from(p[1])).fold(0.0, f64::max);
    exact
        .data()
        .iter()
        .zip(binned.data())
        .flat_map(|(a, b)| (0..3).map(move |c| (f64::from(a[c]) - f64::from(b[c])).abs()))
        .fold(0.0, f64::max)
        / y_max
}

#[test]
fn binned_seed_scene_converges_to_the_closed_form() {
    // A delta inside a bin is replaced by the bin's CMF average, so the error is the difference
    // between a point value and a local average: first order in the bin width h (the delta sits
    // anywhere in its bin). Observed: the error halves when h halves.
    let steps = [20.0, 10.0, 5.0, 2.0, 1.0, 0.5];
    let errors: Vec<f64> = steps.iter().map(|&h| binned_seed_error(h)).collect();
    for (pair, hs) in errors.windows(2).zip(steps.windows(2)) {
        let order = (pair[0] / pair[1]).ln() / (hs[0] / hs[1]).ln();
        assert!(order > 0.7, "order {order:.2} between h = {} and {} ({:?})", hs[0], hs[1], errors);
    }
    // At 1 nm the worst pixel (z̄'s steep flank near 430 nm, slope ≈ 0.06 /nm, half a bin off)
    // is off by ≈ 0.5 nm × 0.06 relative to the peak Y.
    assert!(errors[4] < 0.05, "1 nm bins: relative error {}", errors[4]);
}

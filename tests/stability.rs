//! Numerical stability of every stage on hard cases, and the gamut/tone-map properties.
//!
//! Each hard case from issue 3 is its own test, through the public library API. Reference
//! numbers for bin integrals were computed independently with numpy (exact trapezoid of the
//! linearly interpolated 1 nm CIE 1931 table, ×683). The property tests at the end use proptest
//! with modest case counts so the file runs in a few seconds.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use proptest::prelude::*;

use spectone::core::colour::colorspace::{mul, Primaries};
use spectone::core::colour::gamut::{
    compress_aces, oklch_css, out_of_gamut, GamutStrategy, ACES_THRESHOLDS, OKLCH_JND,
};
use spectone::core::colour::oklab::OklabSpace;
use spectone::core::colour::tonemap::{auto_k, chromaticity, tone_map, ToneK};
use spectone::core::render::display::{render, trace_pixel, DisplaySettings, DisplayStats};
use spectone::core::spectral::bins::{bin_weights, checked, BinError, Bins};
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::image::{Quantity, SpectralImage, XyzImage};
use spectone::core::spectral::method::IntegrationMethod;
use spectone::core::spectral::scene::SeedScene;
use spectone::core::spectral::units::K_M;
use spectone::core::spectral::xyz::integrate;

fn k(v: f64) -> ToneK {
    ToneK::new(v).expect("test k is positive and finite")
}

fn settings(kv: f64, gamut: GamutStrategy) -> DisplaySettings {
    DisplaySettings { gamut, ..DisplaySettings::seed_page(k(kv)) }
}

fn in_unit_cube(rgb: [f64; 3]) -> bool {
    rgb.iter().all(|c| c.is_finite() && (0.0..=1.0).contains(c))
}

/// Every strategy and both primaries: the traced pixel is finite and in [0, 1]³.
fn assert_maps_cleanly(xyz: [f64; 3], kv: f64) {
    for primaries in Primaries::ALL {
        for gamut in GamutStrategy::ALL {
            let s = DisplaySettings { primaries, ..settings(kv, gamut) };
            let t = trace_pixel(xyz, &s, &primaries.space());
            assert!(in_unit_cube(t.rgb_mapped), "{gamut}/{primaries}, k {kv}, XYZ {xyz:?}: {t:?}");
            assert!(in_unit_cube(t.encoded), "{gamut}/{primaries}, k {kv}, XYZ {xyz:?}: {t:?}");
        }
    }
}

// ---- k ----

#[test]
fn k_extremes_render_the_seed_scene_finitely() {
    let xyz = SeedScene::new(64, 16).unwrap().closed_form_xyz(Observer::Cie1931.cmf());
    for kv in [1e-6, 0.001, 100.0, 1e6, 3.7e-9, 4.2e11] {
        for gamut in GamutStrategy::ALL {
            let (img, stats) = render(&xyz, &settings(kv, gamut));
            assert!(img.rgb().iter().flatten().all(|v| v.is_finite() && (0.0..=1.0).contains(v)), "{gamut} k {kv}");
            assert_eq!(stats.nonfinite, 0);
            assert!(stats.delta_e.mean().is_finite() && stats.delta_e.max.is_finite(), "{gamut} k {kv}");
        }
    }
}

#[test]
fn k_at_most_zero_nan_or_infinite_is_refused_with_the_value() {
    for (bad, shown) in
        [(0.0, "0"), (-1.0, "-1"), (f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")]
    {
        let err = ToneK::new(bad).expect_err("bad k must be refused");
        assert_eq!(err.to_string(), format!("k must be a positive finite number, got {shown}"));
    }
    // The smallest and largest positive finite k are accepted.
    assert!(ToneK::new(f64::MIN_POSITIVE).is_ok() && ToneK::new(f64::MAX).is_ok());
}

// ---- tiny and zero luminance ----

#[test]
fn y_zero_with_x_and_z_positive_keeps_its_chromaticity() {
    // The λ = 380 nm column at full brightness with ȳ set to 0: 683·(0.001368, 0, 0.006450001).
    let xyz = [683.0 * 0.001368, 0.0, 683.0 * 0.006450001];
    let before = chromaticity(xyz).expect("X + Z > 0 has a chromaticity");
    for kv in [1e-6, 1.0, 1e6] {
        let toned = tone_map(xyz, k(kv));
        assert_eq!(toned[1], 0.0);
        let after = chromaticity(toned).expect("still defined");
        assert!((after[0] - before[0]).abs() < 1e-15 && after[1] == 0.0, "k {kv}: {after:?}");
        assert_maps_cleanly(xyz, kv);
        // Constant-luminance desaturation has no luminance to keep: black, no invented light.
        let t = trace_pixel(xyz, &settings(kv, GamutStrategy::Desaturate), &Primaries::Seed.space());
        assert!(Primaries::Seed.space().luminance(t.rgb_mapped) < 1e-12, "k {kv}: {t:?}");
        // Clamp (the seed) shows it as violet: red and blue, no green.
        let t = trace_pixel(xyz, &settings(kv, GamutStrategy::Clamp), &Primaries::Seed.space());
        assert!(t.rgb_mapped[0] > 0.0 && t.rgb_mapped[2] > 0.0 && t.rgb_mapped[1] == 0.0, "{t:?}");
    }
}

#[test]
fn near_zero_xyz_at_the_780_nm_end_stays_black() {
    // X+Y+Z ≈ 1e-12 (x̄ ≈ 4e-5 at 780 nm on a dim pixel): chromaticity finite, no colour invented.
    let xyz = [0.7e-12, 0.25e-12, 0.05e-12];
    let [x, y] = chromaticity(xyz).expect("a positive sum has a chromaticity");
    assert!((x - 0.7).abs() < 1e-12 && (y - 0.25).abs() < 1e-12);
    for kv in [1e-6, 1.0, 1e6] {
        assert_maps_cleanly(xyz, kv);
        for gamut in GamutStrategy::ALL {
            let t = trace_pixel(xyz, &settings(kv, gamut), &Primaries::Seed.space());
            // k·|XYZ| ≤ 1e-6: every code value rounds to 0.
            assert!(t.rgb_mapped.iter().all(|c| *c < 1e-5), "{gamut} k {kv}: {t:?}");
        }
    }
    assert_eq!(chromaticity([0.0; 3]), None, "black has no chromaticity, not a NaN one");
}

// ---- huge luminance ----

#[test]
fn huge_y_saturates_to_one_without_nan() {
    for y in [1e30, f64::from(f32::MAX)] {
        for kv in [1e-6, 1.0, 1e6, f64::MAX] {
            let out = tone_map([0.5 * y, y, 0.25 * y], k(kv));
            assert!(out.iter().all(|v| v.is_finite()), "Y {y}, k {kv}: {out:?}");
            assert!(out[1] <= 1.0 && out[1] > 1.0 - 1e-12, "Y {y}, k {kv}: {out:?}");
            // X₀/Y₀ stays X/Y, also when k·Y overflows (k = f64::MAX).
            assert!((out[0] / out[1] - 0.5).abs() < 1e-12, "{out:?}");
            assert_maps_cleanly([0.5 * y, y, 0.25 * y], kv);
        }
    }
    // Through the whole renderer from f32 storage.
    let img = XyzImage::new(2, 1, vec![[1e30, 1e30, 1e30], [f32::MAX, f32::MAX, f32::MAX]]).expect("2×1");
    for gamut in GamutStrategy::ALL {
        let (d, stats) = render(&img, &settings(1e6, gamut));
        assert_eq!(stats.nonfinite, 0);
        assert!(d.rgb().iter().flatten().all(|v| (0.0..=1.0).contains(v)), "{gamut}: {:?}", d.rgb());
    }
}

#[test]
fn k_times_y_overflowing_f64_uses_the_limit() {
    // k·Y = 1.8e308·3.4e38 = ∞: Y₀ = 1 and X₀ = X/Y exactly.
    let out = tone_map([2.0e38, 3.4e38, 1.0e38], k(f64::MAX));
    assert_eq!(out[1], 1.0);
    assert!((out[0] - 2.0 / 3.4).abs() < 1e-15 && (out[2] - 1.0 / 3.4).abs() < 1e-15, "{out:?}");
}

// ---- negative luminance ----

#[test]
fn negative_y_with_one_plus_ky_at_most_zero_stays_dark() {
    // k = 1, Y = −1 would divide by zero, Y = −2 by −1 (a sign flip into +2) in the seed formula.
    for y in [-1.0, -2.0, -1e30] {
        let out = tone_map([0.3, y, 0.2], k(1.0));
        assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
        assert!(out[1] < 0.0 && out[1] >= -1.0, "Y {y}: Y₀ = {} must stay negative and bounded", out[1]);
        assert_maps_cleanly([0.3, y, 0.2], 1.0);
        let t = trace_pixel([0.3, y, 0.2], &settings(1.0, GamutStrategy::Desaturate), &Primaries::Seed.space());
        assert_eq!(t.rgb_mapped, [0.0; 3], "negative luminance is black");
    }
    // A negative multiple of the white is black in every strategy.
    for gamut in GamutStrategy::ALL {
        let t = trace_pixel([-2.0; 3], &settings(1.0, gamut), &Primaries::Seed.space());
        assert_eq!(t.rgb_mapped, [0.0; 3], "{gamut}");
    }
}

// ---- bad input samples ----

fn one_band_image(values: Vec<f32>) -> SpectralImage {
    let bins = Bins::from_limits([(550.0, 560.0)]).expect("one bin");
    let n = values.len();
    SpectralImage::new(n, 1, bins, Quantity::Radiance, values).expect("n×1×1")
}

#[test]
fn negative_subnormal_nan_and_infinite_samples_follow_the_rules() {
    let img = one_band_image(vec![0.01, -0.01, 1e-45, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0]);
    let (xyz, report) = integrate(&img, &IntegrationMethod::Exact.weights(&img, Observer::Cie1931.cmf(), None));
    assert_eq!(report.nonfinite_pixels, 3);
    assert_eq!(report.negative_samples, 2, "−0.01 and −∞");
    let p = |c| xyz.pixel(c, 0).expect("in range");
    assert!(p(1)[1] < 0.0, "negative radiance is kept, not clipped, in XYZ");
    assert!(p(2).iter().all(|v| v.is_finite() && *v >= 0.0), "subnormal stays finite");
    assert!(p(3)[0].is_nan() && p(4)[0].is_nan() && p(5)[0].is_nan());
    for gamut in GamutStrategy::ALL {
        let (d, stats) = render(&xyz, &settings(1.0, gamut));
        assert_eq!(stats.nonfinite, 3);
        let codes = d.to_rgb8([255, 0, 255]);
        assert_eq!(&codes[9..18], &[255, 0, 255, 255, 0, 255, 255, 0, 255], "marker in the viewer");
        assert_eq!(&d.to_rgb8([0, 0, 0])[9..12], &[0, 0, 0], "black in exports");
        assert_eq!(&codes[6..9], &[0, 0, 0], "a subnormal sample is black");
        assert_eq!(&codes[3..6], &[0, 0, 0], "a negative sample is dark in {gamut}");
    }
}

#[test]
fn one_bad_pixel_does_not_poison_image_statistics() {
    let good = one_band_image(vec![0.5, 0.02, 3.0, 0.0]);
    let mut data = good.data().to_vec();
    data.push(f32::NAN);
    let bad = one_band_image(data);
    let cmf = Observer::Cie1931.cmf();
    let (xyz_good, _) = integrate(&good, &IntegrationMethod::Exact.weights(&good, cmf, None));
    let (xyz_bad, _) = integrate(&bad, &IntegrationMethod::Exact.weights(&bad, cmf, None));
    assert_eq!(auto_k(&xyz_good, 0.18), auto_k(&xyz_bad, 0.18));
    for gamut in GamutStrategy::ALL {
        let (_, g): (_, DisplayStats) = render(&xyz_good, &settings(0.01, gamut));
        let (_, b) = render(&xyz_bad, &settings(0.01, gamut));
        assert_eq!(b.nonfinite, 1);
        assert_eq!(g.out_of_gamut_share(), b.out_of_gamut_share(), "{gamut}");
        assert_eq!(g.delta_e, b.delta_e, "{gamut}");
    }
}

#[test]
fn delta_e_statistics_of_a_known_image() {
    // Pixel 1: XYZ (1, 1, 1), in gamut (ΔE 0). Pixel 2: XYZ (0, 5, 0) → tone (0, 5/6, 0) → seed
    // RGB (−0.97175, 1.648167, −0.2135) → clamp (0, 1, 0). colour-science 0.4.7: CIELAB (white
    // E) of both and delta_E(method="CIE 2000") = 25.727988705033393.
    let img = XyzImage::new(2, 1, vec![[1.0, 1.0, 1.0], [0.0, 5.0, 0.0]]).expect("2×1");
    let (_, stats) = render(&img, &settings(1.0, GamutStrategy::Clamp));
    assert_eq!((stats.out_of_gamut, stats.delta_e.count), (1, 2));
    assert!((stats.delta_e.max - 25.727988705033393).abs() < 1e-6, "{:?}", stats.delta_e);
    assert!((stats.delta_e.mean() - 25.727988705033393 / 2.0).abs() < 1e-6, "{:?}", stats.delta_e);
}

// ---- bins ----

/// XYZ of a one-pixel image of unit density in every band.
fn unit_density_xyz(bins: Bins) -> [f64; 3] {
    let n = bins.len();
    let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, vec![1.0; n]).expect("1×1×n");
    let (xyz, _) = integrate(&img, &IntegrationMethod::Exact.weights(&img, Observer::Cie1931.cmf(), None));
    xyz.pixel(0, 0).expect("one pixel").map(f64::from)
}

fn assert_rel(got: [f64; 3], want: [f64; 3], rel: f64) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= rel * w.abs() + 1e-30, "got {got:?}, want {want:?}");
    }
}

#[test]
fn bins_narrower_than_one_nanometre() {
    // numpy: 683·∫ c̄ over each bin, exact for the linear interpolant.
    let cases = [
        (550.0, 550.25, [74.33909880624999, 169.925309515625, 1.4788058380937499]),
        (555.1, 555.15, [17.555860173734033, 34.149388288093945, 0.19445690011857317]),
        (500.0, 500.001, [0.0033463165545003786, 0.22061425981193303, 0.18577149803525725]),
    ];
    for (lo, hi, want) in cases {
        assert_rel(unit_density_xyz(Bins::from_limits([(lo, hi)]).expect("valid bin")), want, 1e-6);
    }
}

#[test]
fn a_single_band() {
    let bins = Bins::from_centres(&[595.0], Some(10.0)).expect("single band with a width");
    assert_rel(unit_density_xyz(bins), [7187.129362200001, 4743.9722478, 6.6612990000000005], 1e-6);
    assert_eq!(Bins::from_centres(&[595.0], None), Err(BinError::SingleWithoutWidth { lambda: 595.0 }));
}

#[test]
fn bins_outside_360_to_830_nm() {
    assert_eq!(unit_density_xyz(Bins::from_limits([(200.0, 300.0)]).expect("valid")), [0.0; 3]);
    assert_eq!(unit_density_xyz(Bins::from_limits([(900.0, 1000.0)]).expect("valid")), [0.0; 3]);
    // Partly inside: only the part inside the table counts.
    let partial = [
        (300.0, 365.0, [0.601957269, 0.018102618578, 2.81305844]),
        (820.0, 900.0, [0.012388620088000001, 0.004473757231, 0.0]),
    ];
    for (lo, hi, want) in partial {
        assert_rel(unit_density_xyz(Bins::from_limits([(lo, hi)]).expect("valid")), want, 1e-6);
    }
}

#[test]
fn non_uniform_and_non_contiguous_bins() {
    // 10 nm, gap 460–590, 10 nm, 40 nm: the gap contributes nothing.
    let bins = Bins::from_edges(&[450.0, 460.0]).expect("one bin").as_slice().to_vec();
    let bins = Bins::new([bins, checked([(590.0, 600.0), (600.0, 640.0)]).expect("valid")].concat())
        .expect("sorted, non-overlapping");
    assert!(!bins.is_uniform());
    let want = [
        2164.0299720999997 + 7187.129362200001 + 22329.428211700004,
        330.21638922 + 4743.9722478 + 10572.8764722,
        11855.209860099998 + 6.6612990000000005 + 6.64035365073,
    ];
    assert_rel(unit_density_xyz(bins), want, 1e-6);
}

#[test]
fn unsorted_bins_are_sorted_with_their_data() {
    let unsorted = checked([(600.0, 640.0), (450.0, 460.0), (590.0, 600.0)]).expect("valid bins");
    let values = [0.5f32, 2.0, 1.0];
    let (bins, order) = Bins::sorted(unsorted.clone()).expect("sortable");
    assert_eq!(order, [1, 2, 0]);
    let reordered: Vec<f32> = order.iter().map(|&i| values[i]).collect();
    let img = SpectralImage::new(1, 1, bins, Quantity::Radiance, reordered).expect("1×1×3");
    let (xyz, _) = integrate(&img, &IntegrationMethod::Exact.weights(&img, Observer::Cie1931.cmf(), None));
    let want = [
        0.5 * 22329.428211700004 + 2.0 * 2164.0299720999997 + 7187.129362200001,
        0.5 * 10572.8764722 + 2.0 * 330.21638922 + 4743.9722478,
        0.5 * 6.64035365073 + 2.0 * 11855.209860099998 + 6.6612990000000005,
    ];
    assert_rel(xyz.pixel(0, 0).expect("one pixel").map(f64::from), want, 1e-6);
    // Given unsorted to the validating constructor, the overlap check names the bins.
    assert!(matches!(Bins::new(unsorted), Err(BinError::Overlap { .. })));
}

/// Worst-case relative error of the binned integration of a non-negative spectrum, f32 storage
/// and f64 accumulation: u₃₂ (storing each sample) + (n − 1)·u₆₄ (the f64 sum of n non-negative
/// terms) + u₃₂ (storing XYZ as f32), u₃₂ = 2⁻²⁴, u₆₄ = 2⁻⁵³. For n = 4701 bands of 0.1 nm that
/// is 1.192e-7 + 5.2e-13 ≈ 1.2e-7. (A pure f32 sum would add up to (n − 1)·u₃₂ ≈ 2.8e-4.)
#[test]
fn binned_integration_error_is_within_the_stated_worst_case() {
    let n = 4701;
    let bins = Bins::uniform(360.0, 830.1, 0.1).expect("uniform bins");
    assert_eq!(bins.len(), n);
    let weights = bin_weights(&bins, Observer::Cie1931.cmf(), None, K_M);
    let u32_ = f64::from(f32::EPSILON) / 2.0;
    let bound = 2.0 * u32_ + (n as f64 - 1.0) * f64::EPSILON / 2.0;
    assert!((bound - 1.1921e-7).abs() < 1e-10, "{bound}");
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        // Deterministic pseudo-random densities over eight orders of magnitude.
        let spectrum: Vec<f64> = (0..n)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                10f64.powf(8.0 * u - 4.0)
            })
            .collect();
        let exact: Vec<f64> =
            (0..3).map(|c| spectrum.iter().zip(&weights).map(|(l, w)| l * w[c]).sum::<f64>()).collect();
        let stored: Vec<f32> = spectrum.iter().map(|&v| v as f32).collect();
        let img = SpectralImage::new(1, 1, bins.clone(), Quantity::Radiance, stored).expect("1×1×n");
        let (xyz, _) = integrate(&img, &IntegrationMethod::Exact.weights(&img, Observer::Cie1931.cmf(), None));
        let got = xyz.pixel(0, 0).expect("one pixel");
        for c in 0..3 {
            worst = worst.max((f64::from(got[c]) - exact[c]).abs() / exact[c]);
        }
    }
    assert!(worst <= bound, "worst relative error {worst} exceeds the bound {bound}");
}

/// The binned seed scene converges to the closed form at first order: halving the bin width
/// halves the RMS error. Observed on 512 columns, CIE 1931, bins from 8 nm down to 0.25 nm:
/// orders 0.995, 1.003, 0.997, 0.999, 1.002, RMS error 17.6 → 0.55 (the delta sits anywhere in its bin, so the bin mean differs from c̄(λ) by
/// c̄′·(centre − λ) = O(w); it is second order only for deltas at bin centres).
#[test]
fn binned_seed_scene_converges_to_the_closed_form_at_first_order() {
    let scene = SeedScene::new(512, 2).unwrap();
    let cmf = Observer::Cie1931.cmf();
    let exact = scene.closed_form_xyz(cmf);
    let widths = [8.0, 4.0, 2.0, 1.0, 0.5, 0.25];
    let errors: Vec<f64> = widths
        .iter()
        .map(|&w| {
            let img = scene.binned(&Bins::uniform(380.0, 800.0, w).expect("uniform bins"));
            let (xyz, _) = integrate(&img, &IntegrationMethod::Exact.weights(&img, cmf, None));
            let row = (0..scene.width()).map(|c| {
                let (a, b) = (xyz.pixel(c, 0).expect("in range"), exact.pixel(c, 0).expect("in range"));
                (0..3).map(|i| (f64::from(a[i]) - f64::from(b[i])).powi(2)).sum::<f64>()
            });
            (row.sum::<f64>() / scene.width() as f64).sqrt()
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    for (i, p) in orders.iter().enumerate() {
        assert!(
            (0.85..=1.3).contains(p),
            "order {p} between {} and {} nm; errors {errors:?}",
            widths[i],
            widths[i + 1]
        );
    }
    assert!(errors[5] < errors[0] / 20.0, "{errors:?}");
}

// ---- properties ----

/// Magnitudes across many orders: ±10^u, u ∈ [−12, 30], or exactly 0.
fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        8 => (-12.0f64..30.0, any::<bool>()).prop_map(|(u, neg)| if neg { -(10f64.powf(u)) } else { 10f64.powf(u) }),
    ]
}

/// XYZ of real light (non-negative, any chromaticity) scaled across orders of magnitude.
fn light_xyz() -> impl Strategy<Value = [f64; 3]> {
    (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, -6.0f64..6.0).prop_map(|(a, b, c, u)| [a, b, c].map(|v| v * 10f64.powf(u)))
}

/// k across 12 orders of magnitude.
fn tone_k() -> impl Strategy<Value = f64> {
    (-6.0f64..6.0).prop_map(|u| 10f64.powf(u))
}

/// Linear RGB after a tone map: anything from deep out of gamut to inside.
fn display_rgb() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        3 => (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0).prop_map(|(r, g, b)| [r, g, b]),
        1 => (magnitude(), magnitude(), magnitude()).prop_map(|(r, g, b)| [r, g, b]),
    ]
}

fn in_gamut_rgb() -> impl Strategy<Value = [f64; 3]> {
    (0.0f64..=1.0, 0.0f64..=1.0, 0.0f64..=1.0).prop_map(|(r, g, b)| [r, g, b])
}

/// Strategies that are the identity on the gamut (all but compress, see `gamut` docs).
const PROJECTIONS: [GamutStrategy; 3] = [GamutStrategy::Clamp, GamutStrategy::Desaturate, GamutStrategy::Oklch];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn every_strategy_gives_finite_output_in_the_unit_cube(rgb in display_rgb()) {
        for primaries in Primaries::ALL {
            for g in GamutStrategy::ALL {
                let out = g.map(rgb, &primaries.space());
                prop_assert!(in_unit_cube(out), "{} {}: {:?} → {:?}", g, primaries, rgb, out);
            }
        }
    }

    #[test]
    fn the_whole_display_path_is_finite_for_random_light_and_k(xyz in light_xyz(), kv in tone_k()) {
        for g in GamutStrategy::ALL {
            let t = trace_pixel(xyz, &settings(kv, g), &Primaries::Seed.space());
            prop_assert!(in_unit_cube(t.rgb_mapped), "{} k {}: {:?}", g, kv, t);
        }
    }

    #[test]
    fn in_gamut_colours_come_out_unchanged(rgb in in_gamut_rgb()) {
        for primaries in Primaries::ALL {
            for g in PROJECTIONS {
                let out = g.map(rgb, &primaries.space());
                for (o, i) in out.iter().zip(rgb) {
                    prop_assert!((o - i).abs() <= 1e-6, "{} {}: {:?} → {:?}", g, primaries, rgb, out);
                }
            }
        }
    }

    #[test]
    fn compress_leaves_its_protected_core_unchanged(rgb in in_gamut_rgb()) {
        let a = rgb[0].max(rgb[1]).max(rgb[2]);
        prop_assume!(a > 0.0);
        prop_assume!((0..3).all(|c| (a - rgb[c]) / a < ACES_THRESHOLDS[c]));
        prop_assert_eq!(compress_aces(rgb), rgb);
    }

    #[test]
    fn mapping_is_idempotent(rgb in display_rgb()) {
        for primaries in Primaries::ALL {
            let space = primaries.space();
            for g in PROJECTIONS {
                let once = g.map(rgb, &space);
                let twice = g.map(once, &space);
                for (a, b) in once.iter().zip(twice) {
                    prop_assert!((a - b).abs() <= 1e-6, "{} {}: {:?} → {:?} → {:?}", g, primaries, rgb, once, twice);
                }
            }
        }
    }

    #[test]
    fn oklch_stays_within_a_jnd_of_its_search_point(rgb in display_rgb()) {
        for primaries in Primaries::ALL {
            let ok = OklabSpace::new(&primaries.space());
            let origin = ok.oklab_from_rgb(rgb);
            let m = oklch_css(rgb, &ok);
            let result = ok.oklab_from_rgb(m.rgb);
            prop_assert!(result.delta_eok(m.search_point.to_lab()) < OKLCH_JND, "{:?} → {:?}", rgb, m);
            prop_assert!(m.search_point.l == origin.l || !(0.0..1.0).contains(&origin.l));
            if origin.l > 0.02 && origin.l < 0.98 {
                prop_assert!((result.l - origin.l).abs() <= 0.02, "L {} → {}", origin.l, result.l);
            }
        }
    }

    #[test]
    fn tone_map_is_increasing_in_y_and_k_below_one_and_keeps_chromaticity(
        xyz in light_xyz(), kv in tone_k(), ratio in 1.001f64..1000.0,
    ) {
        let y = xyz[1];
        prop_assume!(y > 0.0 && kv * y * ratio < 1e9);
        let y0 = tone_map(xyz, k(kv))[1];
        prop_assert!((0.0..1.0).contains(&y0));
        prop_assert!(tone_map([xyz[0], y * ratio, xyz[2]], k(kv))[1] > y0, "in Y");
        prop_assert!(tone_map(xyz, k(kv * ratio))[1] > y0, "in k");
        let (before, after) = (chromaticity(xyz), chromaticity(tone_map(xyz, k(kv))));
        let (b, a) = (before.expect("Y > 0"), after.expect("Y₀ > 0"));
        prop_assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12, "{:?} vs {:?}", b, a);
    }

    #[test]
    fn tone_map_never_decreases_even_where_f64_saturates(y in magnitude(), kv in tone_k(), ratio in 1.0f64..1e6) {
        prop_assume!(y >= 0.0);
        let a = tone_map([y, y, y], k(kv))[1];
        let b = tone_map([y, y * ratio, y], k(kv))[1];
        prop_assert!(b >= a && (0.0..=1.0).contains(&b));
    }
}

/// Compress is a roll-off, not a projection: a colour in the roll-off zone (in gamut, red's
/// distance 0.9 beyond the cyan threshold 0.815) moves, and moves again when mapped twice.
#[test]
fn compress_is_a_roll_off_and_not_idempotent() {
    let rgb = [0.1, 1.0, 1.0];
    let once = compress_aces(rgb);
    assert!(!out_of_gamut(rgb) && once[0] > rgb[0], "{once:?}");
    let twice = compress_aces(once);
    assert!(twice[0] > once[0], "{once:?} → {twice:?}");
    // Python (ACES formula): distance 0.9 → 0.8881041213, so red = 1 − 0.8881041213.
    assert!((once[0] - (1.0 - 0.8881041213395453)).abs() < 1e-12);
}

/// The seed matrix rows sum to 1, so every strategy keeps equal-energy greys grey.
#[test]
fn greys_stay_grey_in_every_strategy() {
    let space = Primaries::Seed.space();
    for g in GamutStrategy::ALL {
        for v in [0.0, 0.25, 0.5, 1.0] {
            let rgb = mul(space.rgb_from_xyz(), [v; 3]);
            let out = g.map(rgb, &space);
            assert!(out.iter().all(|c| (c - v).abs() < 1e-9), "{g}: {out:?}");
        }
    }
}

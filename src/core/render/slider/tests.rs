//! The slider path against the staged f64 render: the seed scene at the seed page's seven k, the
//! Cornell box render (its reference XYZ file) at auto k and ×1000, ×0.001 from there, and random
//! XYZ cubes.

use proptest::prelude::*;

use super::*;
use crate::core::colour::tonemap::{auto_k, ToneK, DEFAULT_KEY};
use crate::core::render::display::{render, trace_pixel};
use crate::core::render::export::SEED_KS;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::scene::SeedScene;

/// CSS Color 4 oklch through the table may differ from the bisection by this much (issue 12).
const OKLCH_TOLERANCE: f64 = 0.002;
const MARKER: [u8; 3] = [255, 0, 255];

fn settings(k: f64, primaries: Primaries, gamut: GamutStrategy, transfer: Transfer) -> DisplaySettings {
    DisplaySettings { primaries, gamut, transfer, ..DisplaySettings::seed_page(ToneK::new(k).unwrap()) }
}

/// What one comparison found, for the failure message and the performance notes.
#[derive(Debug, Default)]
struct Agreement {
    /// Largest code difference over all pixels and channels.
    codes: u8,
    /// Largest code difference where the staged input was in gamut.
    codes_in_gamut: u8,
    /// Largest ΔEOK between the mapped linear colours (oklch only).
    delta_eok: f64,
}

/// Renders `xyz` both ways with `settings` and measures how far apart they are.
fn compare(xyz: &XyzImage, slider: &SliderImage, s: &DisplaySettings) -> Agreement {
    assert!(slider.f32_safe(s.k.get()), "the fast path is taken at k = {}", s.k);
    let mut fast = vec![0u8; xyz.data().len() * 4];
    let stats = slider.render_rgba8_into(xyz, s, MARKER, &mut fast);
    let (staged, staged_stats) = render(xyz, s);
    let staged = staged.to_rgba8(MARKER);
    assert_eq!(stats.pixels, staged_stats.pixels);
    assert_eq!(stats.nonfinite, staged_stats.nonfinite);
    // Out-of-gamut counts differ only for pixels on the cube's faces, where f32 and f64 round
    // to different sides.
    let slack = staged_stats.pixels / 1000 + 1;
    assert!(stats.out_of_gamut.abs_diff(staged_stats.out_of_gamut) <= slack, "{stats:?} vs {staged_stats:?}");
    let space = s.primaries.space();
    let oklab = OklabSpace::new(&space);
    let mut found = Agreement::default();
    for (i, p) in xyz.data().iter().enumerate() {
        let diff = (0..3).map(|c| fast[4 * i + c].abs_diff(staged[4 * i + c])).max().unwrap_or(0);
        found.codes = found.codes.max(diff);
        let trace = trace_pixel(p.map(f64::from), s, &space);
        if trace.rgb_mapped[0].is_nan() {
            continue;
        }
        if trace.rgb_linear == trace.rgb_mapped {
            found.codes_in_gamut = found.codes_in_gamut.max(diff);
        }
        if s.gamut == GamutStrategy::Oklch {
            let mapped = fast_oklch(slider, i, s.k.get()).map(f64::from);
            let d = oklab.oklab_from_rgb(mapped).delta_eok(oklab.oklab_from_rgb(trace.rgb_mapped));
            found.delta_eok = found.delta_eok.max(d);
        }
    }
    found
}

/// The fast path's mapped linear colour of pixel `i` (before encoding), from its block as the
/// render computes it, with the oklch planes built by a render.
fn fast_oklch(slider: &SliderImage, i: usize, k64: f64) -> [f32; 3] {
    let k = k64 as f32;
    let planes = slider.oklch.get().expect("a render built the oklch planes");
    let mapper = Oklch::new(planes, &slider.y, k64, slider.primaries);
    let first = i - i % LANES;
    let y = lanes(&slider.y, first);
    let s: [f32; LANES] = std::array::from_fn(|l| k / (1.0 + k * y[l].abs()));
    let rgb = [0, 1, 2].map(|c| {
        let plane = lanes(&slider.rgb[c], first);
        std::array::from_fn(|l| s[l] * plane[l])
    });
    let (mapped, _) = mapper.map_block(first, rgb, s).expect("oklch maps whole blocks");
    [0, 1, 2].map(|c| mapped[c][i - first].clamp(0.0, 1.0))
}

fn assert_agrees(xyz: &XyzImage, k: f64, what: &str) {
    for primaries in Primaries::ALL {
        let slider = SliderImage::new(xyz, primaries);
        for gamut in GamutStrategy::ALL {
            for transfer in Transfer::ALL {
                let s = settings(k, primaries, gamut, transfer);
                let found = compare(xyz, &slider, &s);
                let what = format!("{what}, k = {k}, {primaries} {gamut} {transfer}: {found:?}");
                if gamut == GamutStrategy::Oklch {
                    assert!(found.delta_eok <= OKLCH_TOLERANCE, "{what}");
                    assert!(found.codes_in_gamut <= 1, "{what}");
                } else {
                    assert!(found.codes <= 1, "{what}");
                }
            }
        }
    }
}

#[test]
fn seed_scene_at_the_seven_k() {
    // Every one of the 512 wavelengths of the seed page, at 64 of its brightness rows.
    let xyz = SeedScene::new(512, 64).unwrap().closed_form_xyz(Observer::Cie1931.cmf());
    for k in SEED_KS {
        assert_agrees(&xyz, k, "seed scene");
    }
}

/// The Cornell box render's reference XYZ (Mitsuba, 256×256; see assets/samples/README.md).
fn cornell_box() -> XyzImage {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/cornell_box_31.xyz.npy");
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let values: Vec<f64> = npyz::NpyFile::new(file).unwrap().into_vec().unwrap();
    let pixels = values.chunks_exact(3).map(|p| [p[0] as f32, p[1] as f32, p[2] as f32]).collect();
    XyzImage::new(256, 256, pixels).unwrap()
}

#[test]
fn cornell_box_at_auto_k_and_far_from_it() {
    let xyz = cornell_box();
    let auto = auto_k(&xyz, DEFAULT_KEY).unwrap().get();
    for k in [auto, auto * 1000.0, auto * 0.001] {
        assert_agrees(&xyz, k, "Cornell box");
    }
}

#[test]
fn non_finite_and_negative_pixels_follow_the_staged_rules() {
    let xyz = XyzImage::new(
        5,
        1,
        vec![[f32::NAN, 1.0, 1.0], [f32::INFINITY, 1.0, 0.0], [-1.0, -2.0, 0.5], [0.0; 3], [0.3, 0.0, -0.2]],
    )
    .unwrap();
    assert_agrees(&xyz, 1.0, "special pixels");
    let slider = SliderImage::new(&xyz, Primaries::Seed);
    let mut out = vec![0u8; 20];
    let stats = slider.render_rgba8_into(
        &xyz,
        &settings(1.0, Primaries::Seed, GamutStrategy::Clamp, Transfer::Linear),
        MARKER,
        &mut out,
    );
    assert_eq!(&out[..8], &[255, 0, 255, 255, 255, 0, 255, 255], "non-finite pixels get the marker");
    assert_eq!(&out[8..12], &[0, 0, 0, 255], "negative luminance is black");
    assert_eq!((stats.nonfinite, stats.pixels), (2, 5));
}

#[test]
fn extreme_k_takes_the_exact_path() {
    let xyz = XyzImage::new(2, 1, vec![[1e20, 1e20, 1e20], [0.5, 0.4, 0.3]]).unwrap();
    let slider = SliderImage::new(&xyz, Primaries::Seed);
    for k in [1e-35, 1e12, 1e300] {
        assert!(!slider.f32_safe(k));
        let s = settings(k, Primaries::Seed, GamutStrategy::Desaturate, Transfer::Srgb);
        let mut out = vec![0u8; 8];
        slider.render_rgba8_into(&xyz, &s, MARKER, &mut out);
        assert_eq!(out, render(&xyz, &s).0.to_rgba8(MARKER), "k = {k}");
    }
}

#[test]
fn cube_root_is_within_four_ulp_of_f64() {
    let mut x = 1e-37f32;
    while x < 1e37 {
        let want = f64::from(x).cbrt();
        let nearest = want as f32;
        let ulp = f64::from(f32::from_bits(nearest.to_bits() + 1)) - f64::from(nearest);
        let got = f64::from(cbrt(x));
        assert!((got - want).abs() <= 4.0 * ulp, "∛{x}: {got} vs {want}");
        x *= 1.000_37;
    }
}

#[test]
fn srgb_table_is_within_one_code_of_the_curve() {
    let table = SrgbCode(srgb_codes());
    for i in 0..=1_000_000u32 {
        let v = i as f32 / 1_000_000.0;
        let exact = to_u8(Transfer::Srgb.encode(f64::from(v)) as f32);
        assert!(exact.abs_diff(table.code(v)) <= 1, "{v}: {} vs {exact}", table.code(v));
    }
    assert_eq!((table.code(1.0), table.code(2.0), table.code(-1.0), table.code(1e-30)), (255, 255, 0, 0));
}

/// XYZ of real light and beyond: luminances over eight decades, chromaticities inside and
/// outside the spectral locus, a few negative channels.
fn any_xyz() -> impl Strategy<Value = [f32; 3]> {
    (-4.0f64..4.0, -0.3f64..1.2, -0.3f64..1.2).prop_map(|(log_y, x, z)| {
        let y = 10f64.powf(log_y);
        [(x * y * 1.5) as f32, y as f32, (z * y * 1.5) as f32]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_cubes_agree(pixels in prop::collection::vec(any_xyz(), 1..256), log_k in -3.0f64..3.0) {
        let xyz = XyzImage::new(pixels.len(), 1, pixels).unwrap();
        assert_agrees(&xyz, 10f64.powf(log_k), "random cube");
    }
}

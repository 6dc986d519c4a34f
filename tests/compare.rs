//! `spectone compare` end to end: the printed figures and the written heat map (decoded) against
//! values computed here independently — Sharma's published ΔE2000 pairs, a hand-computed spectral
//! RMSE and angle, A against A — and every refusal.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::{run_ok, spectone, stderr, stdout};
use std::path::{Path, PathBuf};

use exr::prelude::*;

/// The number after `"key":` in a one-line JSON object (`null` → None).
fn json_number(json: &str, key: &str) -> Option<f64> {
    let start = json.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("no {key} in {json}")) + key.len() + 3;
    let text: String = json[start..].chars().take_while(|c| *c != ',' && *c != '}').collect();
    (text != "null").then(|| text.parse().unwrap_or_else(|_| panic!("{key}: `{text}`")))
}

/// A constant X, Y, Z float EXR of `size` (opens as a colour image: no spectral stage).
fn xyz_exr(dir: &Path, name: &str, size: (usize, usize), xyz: [f64; 3]) -> PathBuf {
    let n = size.0 * size.1;
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = ["X", "Y", "Z"]
        .iter()
        .zip(xyz)
        .map(|(c, v)| AnyChannel::new(Text::from(*c), FlatSamples::F32(vec![v as f32; n])))
        .collect();
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    let path = dir.join(name);
    Image::from_layer(layer).write().to_file(&path).unwrap();
    path
}

/// A decoded heat map PNG.
struct HeatMapPng {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
    text: Vec<(String, String)>,
}

impl HeatMapPng {
    fn decode(path: &Path) -> Self {
        let png = common::decode_png(path);
        assert_eq!((png.color_type, png.bit_depth), (png::ColorType::Rgb, png::BitDepth::Eight));
        Self { width: png.size.0 as usize, height: png.size.1 as usize, rgb: png.bytes, text: png.text }
    }

    /// The text chunk `key`.
    fn chunk(&self, key: &str) -> &str {
        &self.text.iter().find(|(k, _)| k == key).unwrap_or_else(|| panic!("no text chunk {key}")).1
    }

    /// The RGB8 of the top-left `w` × `h` pixels (where the map is), row-major.
    fn map_pixels(&self, (w, h): (usize, usize)) -> Vec<[u8; 3]> {
        (0..h)
            .flat_map(|r| (0..w).map(move |c| (r * self.width + c) * 3))
            .map(|i| [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
            .collect()
    }
}

/// matplotlib's viridis ends (matplotlib/_cm_listed.py, `_viridis_data`).
const VIRIDIS_FIRST: [u8; 3] = [0x44, 0x01, 0x54];
const VIRIDIS_LAST: [u8; 3] = [0xfd, 0xe7, 0x25];

/// Sharma, Wu, Dalal 2005, Table 1 (Color Res. Appl. 30(1)): (L*, a*, b*) pairs and ΔE00.
const SHARMA_2005: [([f64; 3], [f64; 3], f64); 34] = [
    ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
    ([50.0, 3.1571, -77.2803], [50.0, 0.0, -82.7485], 2.8615),
    ([50.0, 2.8361, -74.0200], [50.0, 0.0, -82.7485], 3.4412),
    ([50.0, -1.3802, -84.2814], [50.0, 0.0, -82.7485], 1.0000),
    ([50.0, -1.1848, -84.8006], [50.0, 0.0, -82.7485], 1.0000),
    ([50.0, -0.9009, -85.5211], [50.0, 0.0, -82.7485], 1.0000),
    ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
    ([50.0, -1.0, 2.0], [50.0, 0.0, 0.0], 2.3669),
    ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0009], 7.1792),
    ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0010], 7.1792),
    ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0011], 7.2195),
    ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0012], 7.2195),
    ([50.0, -0.0010, 2.4900], [50.0, 0.0009, -2.4900], 4.8045),
    ([50.0, -0.0010, 2.4900], [50.0, 0.0010, -2.4900], 4.8045),
    ([50.0, -0.0010, 2.4900], [50.0, 0.0011, -2.4900], 4.7461),
    ([50.0, 2.5, 0.0], [50.0, 0.0, -2.5], 4.3065),
    ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
    ([50.0, 2.5, 0.0], [61.0, -5.0, 29.0], 22.8977),
    ([50.0, 2.5, 0.0], [56.0, -27.0, -3.0], 31.9030),
    ([50.0, 2.5, 0.0], [58.0, 24.0, 15.0], 19.4535),
    ([50.0, 2.5, 0.0], [50.0, 3.1736, 0.5854], 1.0000),
    ([50.0, 2.5, 0.0], [50.0, 3.2972, 0.0], 1.0000),
    ([50.0, 2.5, 0.0], [50.0, 1.8634, 0.5757], 1.0000),
    ([50.0, 2.5, 0.0], [50.0, 3.2592, 0.3350], 1.0000),
    ([60.2574, -34.0099, 36.2677], [60.4626, -34.1751, 39.4387], 1.2644),
    ([63.0109, -31.0961, -5.8663], [62.8187, -29.7946, -4.0864], 1.2630),
    ([61.2901, 3.7196, -5.3901], [61.4292, 2.2480, -4.9620], 1.8731),
    ([35.0831, -44.1164, 3.7933], [35.0232, -40.0716, 1.5901], 1.8645),
    ([22.7233, 20.0904, -46.6940], [23.0331, 14.9730, -42.5619], 2.0373),
    ([36.4612, 47.8580, 18.3852], [36.2715, 50.5065, 21.2231], 1.4146),
    ([90.8027, -2.0831, 1.4410], [91.1528, -1.6435, 0.0447], 1.4441),
    ([90.9257, -0.5406, -0.9208], [88.6381, -0.8985, -0.7239], 1.5381),
    ([6.7747, -0.2908, -2.4247], [5.8714, -0.0985, -2.2286], 0.6377),
    ([2.0776, 0.0795, -1.1350], [0.9033, -0.0636, -0.5514], 0.9082),
];

/// D65 white with Y = 1 from its sRGB chromaticity (0.3127, 0.3290) (IEC 61966-2-1:1999).
const D65: [f64; 3] = [0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290];

/// CIELAB → XYZ (CIE 015:2018 §8.2.1, the inverse of eqs. 8.1–8.3).
fn xyz_from_lab([l, a, b]: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    const DELTA: f64 = 6.0 / 29.0;
    let fy = (l + 16.0) / 116.0;
    let finv = |f: f64| if f > DELTA { f * f * f } else { 3.0 * DELTA * DELTA * (f - 4.0 / 29.0) };
    [finv(fy + a / 500.0) * white[0], finv(fy) * white[1], finv(fy - b / 200.0) * white[2]]
}

/// The published sRGB XYZ→RGB matrix (IEC 61966-2-1:1999 eq. F.8 inverse), for a gamut check
/// with margin only.
fn srgb_linear(xyz: [f64; 3]) -> [f64; 3] {
    let m = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
    m.map(|r| r[0] * xyz[0] + r[1] * xyz[1] + r[2] * xyz[2])
}

/// The scene XYZ whose tone-mapped value at k = 1 is `shown`: X₀ = X/(1+Y) etc. inverted,
/// Y = Y₀/(1 − Y₀), X = X₀(1 + Y), Z = Z₀(1 + Y).
fn untone(shown: [f64; 3]) -> [f64; 3] {
    let y = shown[1] / (1.0 - shown[1]);
    [shown[0] * (1.0 + y), y, shown[2] * (1.0 + y)]
}

#[test]
fn sharma_pairs_as_constant_images_give_the_published_delta_e() {
    let dir = tempfile::tempdir().unwrap();
    let in_gamut = |lab: [f64; 3]| srgb_linear(xyz_from_lab(lab, D65)).iter().all(|c| (0.002..0.998).contains(c));
    let mut tested = 0;
    for (i, (lab1, lab2, want)) in SHARMA_2005.iter().enumerate() {
        // Pairs 9–15 probe the mean-hue discontinuity with a* or b* differences of 0.0001, below
        // what f32 pixels keep through XYZ and RGB (pair 10 comes out as pair 11's 7.2195); they
        // are checked on `delta_e_2000` itself in its unit test.
        if (8..=14).contains(&i) || !in_gamut(*lab1) || !in_gamut(*lab2) {
            continue;
        }
        let a = xyz_exr(dir.path(), &format!("a{i}.exr"), (3, 2), untone(xyz_from_lab(*lab1, D65)));
        let b = xyz_exr(dir.path(), &format!("b{i}.exr"), (3, 2), untone(xyz_from_lab(*lab2, D65)));
        for transfer in ["linear", "srgb"] {
            let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
            let json = run_ok(&["compare", a, b, "--primaries", "srgb", "--transfer", transfer, "--k", "1", "--json"]);
            for key in ["mean", "median", "p95", "p99", "max"] {
                let got = json_number(&json, key).unwrap();
                assert!((got - want).abs() < 5e-4, "pair {} ({transfer}) {key}: {got} vs {want}", i + 1);
            }
            assert_eq!(json_number(&json, "pixels"), Some(6.0));
            // Pairs published as exactly 1.0000 sit on the JND; the others are clearly on a side.
            if (want - 1.0).abs() > 1e-3 {
                let share = if *want > 1.0 { 1.0 } else { 0.0 };
                assert_eq!(json_number(&json, "share_above"), Some(share), "pair {}", i + 1);
            }
        }
        tested += 1;
    }
    // Inside sRGB: pairs 7, 8, 16–27 and 29–33 (1–6 are too blue, 28 and 34 too dark or green).
    assert_eq!(tested, 19, "Sharma pairs inside sRGB");
}

#[test]
fn the_heat_map_of_a_constant_pair_is_one_colour_with_the_figures_in_its_text() {
    let dir = tempfile::tempdir().unwrap();
    // Sharma pair 17: (50, 2.5, 0) vs (73, 25, −18), ΔE00 = 27.1492.
    let (lab1, lab2, want) = SHARMA_2005[16];
    let a = xyz_exr(dir.path(), "a.exr", (4, 3), untone(xyz_from_lab(lab1, D65)));
    let b = xyz_exr(dir.path(), "b.exr", (4, 3), untone(xyz_from_lab(lab2, D65)));
    let out = dir.path().join("diff.png");
    let line = run_ok(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--primaries",
        "srgb",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(line.starts_with("ΔE2000 of the displayed colours before 8-bit rounding: mean 27.149"), "{line}");
    assert!(line.contains("100.00% of 12 pixels above 1"), "{line}");
    assert!(line.contains(&format!("\nwrote {} (", out.display())), "{line}");
    let png = HeatMapPng::decode(&out);
    assert!(png.width >= 4 && png.height > 3, "legend below the map: {}×{}", png.width, png.height);
    // Scale 0 … max = the constant error: every pixel is viridis' top.
    assert!(png.map_pixels((4, 3)).iter().all(|p| *p == VIRIDIS_LAST));
    assert!((png.chunk("mean").parse::<f64>().unwrap() - want).abs() < 5e-4);
    assert_eq!(png.chunk("metric"), "de2000");
    assert_eq!(png.chunk("primaries"), "srgb");
    assert_eq!(png.chunk("k"), "1");
    assert_eq!(png.chunk("pixels"), "12");
    assert_eq!(png.chunk("not compared"), "0");
    assert_eq!(png.chunk("threshold"), "1.0");
    // With a fixed scale of twice the error, the pixels sit at viridis' middle (entry 127/128).
    let out2 = dir.path().join("half.png");
    let top = format!("{}", 2.0 * want);
    run_ok(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--primaries",
        "srgb",
        "--scale-max",
        &top,
        "-o",
        out2.to_str().unwrap(),
    ]);
    let mid = HeatMapPng::decode(&out2).map_pixels((1, 1))[0];
    for (got, want) in mid.iter().zip([0x21u8, 0x91, 0x8c]) {
        assert!(got.abs_diff(want) <= 2, "{mid:?}");
    }
}

#[test]
fn the_heat_map_records_the_vision_both_images_were_seen_with() {
    let dir = tempfile::tempdir().unwrap();
    let (lab1, lab2, _) = SHARMA_2005[16];
    let a = xyz_exr(dir.path(), "a.exr", (2, 2), untone(xyz_from_lab(lab1, D65)));
    let b = xyz_exr(dir.path(), "b.exr", (2, 2), untone(xyz_from_lab(lab2, D65)));
    let out = dir.path().join("deutan.png");
    run_ok(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--vision", "deutan", "-o", out.to_str().unwrap()]);
    let png = HeatMapPng::decode(&out);
    assert!(png.chunk("vision").starts_with("deutan"), "{}", png.chunk("vision"));
}

/// Band centres 400, 420, …, 480 nm; 3×2 pixels.
const CENTRES: &str = "400:480:20";

fn cube_values() -> Vec<f32> {
    // Pixel p, band b: 0.1·(p + 1)·(b + 1), and pixel 4's band 2 is 0 (so its scaled copy equals it).
    let mut v: Vec<f32> = (0..6).flat_map(|p| (0..5).map(move |b| 0.1 * (p + 1) as f32 * (b + 1) as f32)).collect();
    v[4 * 5 + 2] = 0.0;
    v
}

#[test]
fn spectral_rmse_and_angle_of_a_cube_against_one_band_scaled() {
    let dir = tempfile::tempdir().unwrap();
    let a_values = cube_values();
    let mut b_values = a_values.clone();
    for p in 0..6 {
        b_values[p * 5 + 2] *= 1.5;
    }
    let a = common::write_npy(dir.path(), "a.npy", (2, 3, 5), &a_values);
    let b = common::write_npy(dir.path(), "b.npy", (2, 3, 5), &b_values);
    // By hand: only band 2 differs, by 0.5·v₂, so RMSE = 0.5·v₂/√5 with v₂ = 0.3·(p + 1).
    let mut rmse: Vec<f64> = (0..6).map(|p| 0.5 * f64::from(a_values[p * 5 + 2]) / 5f64.sqrt()).collect();
    let out = dir.path().join("rmse.png");
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let json = run_ok(&[
        "compare",
        a,
        b,
        "--wavelengths",
        CENTRES,
        "--metric",
        "spectral-rmse",
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    let mean = rmse.iter().sum::<f64>() / 6.0;
    rmse.sort_by(f64::total_cmp);
    // Six sorted values: the median is the mean of the 3rd and 4th; p95 interpolates at 4.75.
    let median = 0.5 * (rmse[2] + rmse[3]);
    let p95 = rmse[4] + 0.75 * (rmse[5] - rmse[4]);
    for (key, want) in [("mean", mean), ("median", median), ("p95", p95), ("max", rmse[5])] {
        let got = json_number(&json, key).unwrap();
        assert!((got - want).abs() < 1e-6, "{key}: {got} vs {want}");
    }
    assert_eq!(json_number(&json, "threshold"), None, "no published JND for spectral RMSE");
    // Pixel 5 has the largest error (top colour), pixel 4 none (bottom colour).
    let png = HeatMapPng::decode(&out);
    let pixels = png.map_pixels((3, 2));
    assert_eq!((pixels[5], pixels[4]), (VIRIDIS_LAST, VIRIDIS_FIRST));
    assert_eq!(png.chunk("metric"), "spectral-rmse");

    // Spectral angle by hand: acos(a·b / (|a||b|)) per pixel, in f64.
    let json = run_ok(&["compare", a, b, "--wavelengths", CENTRES, "--metric", "sam", "--json"]);
    let angle = |p: usize| {
        let (sa, sb) = (&a_values[p * 5..p * 5 + 5], &b_values[p * 5..p * 5 + 5]);
        let dot: f64 = sa.iter().zip(sb).map(|(x, y)| f64::from(*x) * f64::from(*y)).sum();
        let norm = |s: &[f32]| s.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
        (dot / (norm(sa) * norm(sb))).clamp(-1.0, 1.0).acos()
    };
    // a is p + 1 times one shape (bands 1…5), b the same with band 2 × 1.5: the angle is the same
    // for every pixel but pixel 4, whose band 2 is 0 in both.
    let angles: Vec<f64> = (0..6).map(angle).collect();
    let mean_angle = angles.iter().sum::<f64>() / 6.0;
    assert!((json_number(&json, "mean").unwrap() - mean_angle).abs() < 1e-5, "{json} vs {mean_angle}");
    assert!((json_number(&json, "max").unwrap() - angles[0]).abs() < 1e-5);
}

#[test]
fn an_image_against_itself_is_zero_everywhere_for_every_metric() {
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/cornell_box_31.exr");
    let sample = sample.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    for metric in ["de2000", "flip", "xyz-rel", "spectral-rmse", "sam"] {
        let out = dir.path().join(format!("{metric}.png"));
        let json = run_ok(&[
            "compare",
            sample,
            sample,
            "--k",
            "auto",
            "--metric",
            metric,
            "--json",
            "-o",
            out.to_str().unwrap(),
        ]);
        for key in ["mean", "median", "p95", "p99", "max"] {
            assert_eq!(json_number(&json, key), Some(0.0), "{metric} {key}: {json}");
        }
        assert_eq!(json_number(&json, "not_compared"), Some(0.0));
        assert_eq!(json_number(&json, "pixels"), Some(256.0 * 256.0));
        let png = HeatMapPng::decode(&out);
        assert!(png.map_pixels((256, 256)).iter().all(|p| *p == VIRIDIS_FIRST), "{metric}");
        assert_eq!(png.chunk("max"), "0.0");
    }
}

#[test]
fn nan_pixels_are_counted_apart_and_never_in_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let a_values = cube_values();
    let mut b_values = a_values.clone();
    b_values[0] = f32::NAN; // pixel 0 of B
    b_values[5 * 5 + 1] += 1.0; // pixel 5, band 1: RMSE 1/√5
    let a = common::write_npy(dir.path(), "a.npy", (2, 3, 5), &a_values);
    let b = common::write_npy(dir.path(), "b.npy", (2, 3, 5), &b_values);
    let out = dir.path().join("nan.png");
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let args = ["compare", a, b, "--wavelengths", CENTRES, "--metric", "spectral-rmse", "-o", out.to_str().unwrap()];
    let line = run_ok(&args);
    assert!(line.contains("5 pixels") && line.contains("1 not compared (NaN or infinite)"), "{line}");
    let json = run_ok(&["compare", a, b, "--wavelengths", CENTRES, "--metric", "spectral-rmse", "--json"]);
    assert_eq!((json_number(&json, "compared"), json_number(&json, "not_compared")), (Some(5.0), Some(1.0)));
    assert!((json_number(&json, "mean").unwrap() - 1.0 / 5f64.sqrt() / 5.0).abs() < 1e-6);
    assert_eq!(HeatMapPng::decode(&out).map_pixels((1, 1))[0], [255, 255, 255], "not compared: white");
    // ΔE2000 too: B's NaN pixel is not compared.
    let json = run_ok(&["compare", a, b, "--wavelengths", CENTRES, "--json"]);
    assert_eq!(json_number(&json, "not_compared"), Some(1.0));
}

#[test]
fn fail_above_exits_1_only_when_the_mean_is_above() {
    let dir = tempfile::tempdir().unwrap();
    let (lab1, lab2, want) = SHARMA_2005[6]; // ΔE00 = 2.3669
    let a = xyz_exr(dir.path(), "a.exr", (2, 2), untone(xyz_from_lab(lab1, D65)));
    let b = xyz_exr(dir.path(), "b.exr", (2, 2), untone(xyz_from_lab(lab2, D65)));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let o = spectone(&["compare", a, b, "--primaries", "srgb", "--fail-above", "2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("mean 2.36"), "the figures are printed first: {}", stdout(&o));
    assert!(stderr(&o).contains("is above --fail-above 2"), "{}", stderr(&o));
    let o = spectone(&["compare", a, b, "--primaries", "srgb", "--fail-above", &format!("{}", want + 0.01)]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn mismatched_inputs_are_refused_naming_both_sides() {
    let dir = tempfile::tempdir().unwrap();
    let three = common::write_npy(dir.path(), "three.npy", (2, 3, 5), &cube_values());
    let two = common::write_npy(dir.path(), "two.npy", (2, 2, 5), &cube_values()[..20]);
    let out = dir.path().join("never.png");
    let (three, two, o_path) = (three.to_str().unwrap(), two.to_str().unwrap(), out.to_str().unwrap());
    let o = spectone(&["compare", three, two, "--wavelengths", CENTRES, "-o", o_path]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("the images differ in size: A is 3×2, B is 2×2"), "{}", stderr(&o));

    // Other bins: a spectral EXR with bands at 410, 430, …, 490 nm.
    let other_dir = tempfile::tempdir().unwrap();
    let b_exr = spectral_exr(other_dir.path(), (3, 2), &[410.0, 430.0, 450.0, 470.0, 490.0]);
    let o = spectone(&[
        "compare",
        three,
        b_exr.to_str().unwrap(),
        "--wavelengths",
        CENTRES,
        "--metric",
        "sam",
        "-o",
        o_path,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "the spectral bands differ: A has 5 bands [390, 410], [410, 430], [430, 450], [450, 470], [470, 490] nm, \
             B has 5 bands [400, 420], [420, 440], [440, 460], [460, 480], [480, 500] nm"
        ),
        "{}",
        stderr(&o)
    );
    let o = spectone(&["compare", "seed", "seed", "--metric", "spectral-rmse"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("spectral-rmse needs two spectral cubes, but A is the seed scene"), "{}", stderr(&o));
    assert!(!out.exists(), "no heat map from a refused comparison");
}

/// A constant emissive spectral EXR with bands at `centres` (S0.<λ>nm channels).
fn spectral_exr(dir: &Path, size: (usize, usize), centres: &[f64]) -> PathBuf {
    let n = size.0 * size.1;
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = centres
        .iter()
        .map(|c| AnyChannel::new(Text::from(format!("S0.{c}nm").as_str()), FlatSamples::F32(vec![0.5; n])))
        .collect();
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    let path = dir.join("spectral.exr");
    Image::from_layer(layer).write().to_file(&path).unwrap();
    path
}

#[test]
fn missing_files_and_existing_outputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.exr");
    let o = spectone(&["compare", "seed", missing.to_str().unwrap(), "--size", "4x4"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(missing.to_str().unwrap()), "{}", stderr(&o));

    let out = dir.path().join("diff.png");
    std::fs::write(&out, b"precious").unwrap();
    let path = out.to_str().unwrap();
    let o = spectone(&["compare", "seed", "seed", "--size", "4x4", "-o", path]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(&format!("{path} already exists (use --force to overwrite)")), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    run_ok(&["compare", "seed", "seed", "--size", "4x4", "-o", path, "--force"]);
    assert_ne!(std::fs::read(&out).unwrap(), b"precious");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
}

/// colour-science's mean ΔE2000 between two PNGs `spectone render` wrote (sRGB primaries and
/// transfer): pypng decodes them, `cctf_decoding` linearises, the sRGB matrix derived from its
/// primaries and white (as ours; colour's own sRGB matrix is IEC's 4-decimal one) gives XYZ, and
/// `XYZ_to_Lab` takes it to CIELAB relative to D65 (the display white), as docs/compare.md says.
const COLOUR_DE2000: &str = r#"
import sys, numpy as np, png, colour
def lab(path):
    w, h, rows, info = png.Reader(filename=path).asDirect()
    v = np.array([np.asarray(r, np.float64) for r in rows]).reshape(h, w, 3) / (2 ** info['bitdepth'] - 1)
    srgb = colour.RGB_COLOURSPACES['sRGB']
    m = colour.normalised_primary_matrix(srgb.primaries, srgb.whitepoint)
    xyz = colour.cctf_decoding(v, 'sRGB') @ m.T
    return colour.XYZ_to_Lab(xyz, srgb.whitepoint)
print(float(np.mean(colour.delta_E(lab(sys.argv[1]), lab(sys.argv[2]), method='CIE 2000'))))
"#;

#[test]
fn both_readings_of_de2000_match_colour_science_on_a_subtle_pair() {
    // A reflectance cube and a copy with the 550 nm band ×1.02: a change near one 8-bit code.
    let dir = tempfile::tempdir().unwrap();
    let (w, h, centres) = (24, 16, (0..31).map(|i| 400.0 + 10.0 * f64::from(i)).collect::<Vec<_>>());
    let mut rng = common::Rng(0x1234_5678_9abc_def1);
    let values: Vec<f32> = (0..w * h * centres.len()).map(|_| 0.05 + 0.9 * (rng.below(10_000) as f32 / 1e4)).collect();
    let scaled: Vec<f32> = values.iter().enumerate().map(|(i, v)| if i % 31 == 15 { v * 1.02 } else { *v }).collect();
    let a = common::write_npy(dir.path(), "a.npy", (h, w, 31), &values);
    let b = common::write_npy(dir.path(), "b.npy", (h, w, 31), &scaled);
    let wavelengths = centres.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let look = ["--wavelengths", &wavelengths, "--quantity", "reflectance", "--k", "1", "--primaries", "srgb"];
    let look = [&look[..], &["--transfer", "srgb", "--gamut", "clamp"]].concat();
    let mean = |metric: &str| {
        let args = [&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--metric", metric, "--json"], &look[..]];
        let json = run_ok(&args.concat());
        assert!(json.contains(&format!("\"metric\":\"{metric}\"")), "{json}");
        json_number(&json, "mean").unwrap()
    };
    let (encoded, codes) = (mean("de2000"), mean("de2000-8bit"));
    let render = |input: &Path, depth: &str| {
        let out = dir.path().join(format!("{}_{depth}.png", input.file_stem().unwrap().to_str().unwrap()));
        run_ok(
            &[&["render", input.to_str().unwrap(), "--bit-depth", depth, "-o", out.to_str().unwrap()], &look[..]]
                .concat(),
        );
        out
    };
    let what = "colour-science's ΔE2000 of the rendered pair";
    if common::python(what).is_none() {
        return;
    }
    let reference = |depth: &str| {
        let (pa, pb) = (render(&a, depth), render(&b, depth));
        let python = common::python(what).expect("SPECTONE_PYTHON is set (checked above)");
        let text = common::python_output(python, COLOUR_DE2000, &[pa.as_os_str(), pb.as_os_str()]);
        text.trim().parse::<f64>().unwrap()
    };
    // The 8-bit reading is exactly what the PNGs hold; 16-bit PNGs are the encoded values to
    // 1/65535, which moves a mean ΔE of ~0.07 by far less than 1 %.
    let (want_codes, want_encoded) = (reference("8"), reference("16"));
    common::close(codes, want_codes, 1e-4, "de2000-8bit against colour-science on the 8-bit PNGs");
    common::close(encoded, want_encoded, 1e-2, "de2000 against colour-science on the 16-bit PNGs");
    // The two readings differ measurably on such a pair: the rounding adds up to half a code.
    assert!((codes - encoded).abs() > 0.02 * encoded, "before rounding {encoded}, after {codes}");
}

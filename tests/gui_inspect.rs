//! The viewer's inspection tools under egui_kittest: the spectra CSV export, the chromaticity
//! plot after gamut handling, and the polarisation views. Each step waits for the worker and the
//! frame-view threads (`SpectoneApp::wait_for_worker`), so the tests are deterministic.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{click_at, harness_of, screen_point, settle, shown_error};

use std::path::{Path, PathBuf};

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::controls::K_SLIDER;
use spectone::app::inspector::READING_SPECTRUM;
use spectone::app::spectrum_export::{COPY_SPECTRA, SAVE_SPECTRA};
use spectone::app::state::ViewState;
use spectone::app::{Command, SpectoneApp};
use spectone::core::colour::colorspace::{invert, SEED_RGB_FROM_XYZ};
use spectone::core::colour::tonemap::ToneK;
use spectone::core::render::chromaticity::{ChromaHistogram, CELLS, X_MAX, Y_MAX};
use spectone::core::source::{CubeHolding, OpenOptions};

/// The viewer on `file`, opened with `options`, typed-path dialogs only.
fn harness_on(file: PathBuf, options: OpenOptions, state: ViewState) -> Harness<'static, SpectoneApp> {
    harness_of(move |ctx| {
        SpectoneApp::with_state(ctx, state, Some(file))
            .expect("worker starts")
            .with_open_options(options)
            .without_native_dialogs("tests type paths".into())
    })
}

/// A parsed spectra CSV: the header's column names and the rows as numbers.
struct Csv {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn parse(text: &str) -> Self {
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let names = lines.next().expect("a header").split(',').map(str::to_string).collect();
        let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap_or_else(|e| panic!("`{v}`: {e}"))).collect());
        Self { names, rows: rows.collect() }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let i =
            self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}: {:?}", self.names));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// 4×3 cube, bands at 500, 550, 600 nm: band b of pixel (c, r) holds 0.1·(1 + c + 4r) + 0.01·b
/// (every value distinct, none exactly representable in binary).
fn cube_values() -> Vec<f32> {
    (0..12).flat_map(|p| (0..3).map(move |b| 0.1 * (1 + p) as f32 + 0.01 * b as f32)).collect()
}

fn the_files_spectrum(values: &[f32], (col, row): (usize, usize)) -> Vec<f64> {
    let p = row * 4 + col;
    values[p * 3..p * 3 + 3].iter().map(|v| f64::from(*v)).collect()
}

/// `spectone spectrum FILE --at X,Y`'s CSV.
fn cli_spectrum(file: &Path, at: (usize, usize)) -> Csv {
    let out = common::spectone_command()
        .args(["spectrum"])
        .arg(file)
        .args(["--wavelengths", "500,550,600", "--at", &format!("{},{}", at.0, at.1)])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    Csv::parse(&String::from_utf8(out.stdout).unwrap())
}

#[test]
fn pinned_spectra_export_as_csv_to_a_file_and_the_clipboard() {
    let dir = tempfile::tempdir().unwrap();
    let values = cube_values();
    let file = common::write_npy(dir.path(), "cube.npy", (3, 4, 3), &values);
    let options = OpenOptions { wavelengths: Some(vec![500.0, 550.0, 600.0]), ..OpenOptions::default() };
    let mut harness = harness_on(file.clone(), options, ViewState::default());
    for at in [(1, 2), (3, 0)] {
        let pos = screen_point(&harness, at);
        click_at(&mut harness, pos);
    }

    // Save: the typed-path window opens; the path it would take is given as a command.
    harness.get_by_label(SAVE_SPECTRA).click_accesskit();
    harness.run();
    assert!(harness.query_by_label_contains("tests type paths").is_some(), "the save window opens");
    harness.state_mut().run_command(Command::CloseDialogs);
    let out = dir.path().join("spectra.csv");
    harness.state_mut().run_command(Command::ExportSpectra(out.clone()));
    harness.state_mut().wait_for_export();
    harness.run();
    assert_eq!(shown_error(&harness), None);
    let text = std::fs::read_to_string(&out).unwrap();
    let csv = Csv::parse(&text);
    assert_eq!(csv.names[..4], ["band", "lo_nm", "centre_nm", "hi_nm"]);
    assert_eq!(csv.column("centre_nm"), [500.0, 550.0, 600.0]);
    // The values as stored, exactly (f32 widened to f64 and written round-trip).
    assert_eq!(csv.column("pin x 1 y 2"), the_files_spectrum(&values, (1, 2)));
    assert_eq!(csv.column("pin x 3 y 0"), the_files_spectrum(&values, (3, 0)));
    assert_eq!(csv.column("hovered x 3 y 0"), the_files_spectrum(&values, (3, 0)), "the last hovered pixel");
    // Band edges and values as `spectone spectrum` writes them.
    let cli = cli_spectrum(&file, (1, 2));
    for name in ["band", "lo_nm", "centre_nm", "hi_nm"] {
        assert_eq!(csv.column(name), cli.column(name), "{name}");
    }
    assert_eq!(csv.column("pin x 1 y 2"), cli.column("value"));

    // Saving again asks first; cancel leaves the file.
    harness.get_by_label("clear pins").click_accesskit();
    harness.run();
    harness.state_mut().run_command(Command::ExportSpectra(out.clone()));
    harness.run();
    assert!(harness.query_by_label("Replace existing files?").is_some(), "overwrite needs confirmation");
    harness.get_by_label("Cancel").click();
    harness.run();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text, "cancel keeps the file");

    // Copy: the command runs and says so. (The text goes out through `ctx.copy_text`; this
    // harness does not hand the clipboard command back, so its content is checked through the
    // same `spectra_of` in the file above and in `spectrum_export`'s unit test.)
    harness.run();
    harness.get_by_label(COPY_SPECTRA).click_accesskit();
    harness.run();
    let notice = harness.query_by_label_contains("copied the spectra CSV").and_then(|n| n.value());
    assert!(notice.is_some(), "the copy ran");
}

/// The seed scene's triangle: the xy of the columns of the inverse of the seed matrix
/// (`SEED_RGB_FROM_XYZ`, the seed page's published matrix).
fn seed_triangle() -> [[f64; 2]; 3] {
    let inverse = invert(&SEED_RGB_FROM_XYZ).expect("invertible");
    [0, 1, 2].map(|c| {
        let col = [inverse[0][c], inverse[1][c], inverse[2][c]];
        let sum: f64 = col.iter().sum();
        [col[0] / sum, col[1] / sum]
    })
}

/// Distance from `p` to the triangle `t` (0 inside).
fn distance_to_triangle(p: [f64; 2], t: &[[f64; 2]; 3]) -> f64 {
    let side = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    let s = [side(t[0], t[1]), side(t[1], t[2]), side(t[2], t[0])];
    if s.iter().all(|v| *v >= 0.0) || s.iter().all(|v| *v <= 0.0) {
        return 0.0;
    }
    let to_segment = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let u = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
    };
    to_segment(t[0], t[1]).min(to_segment(t[1], t[2])).min(to_segment(t[2], t[0]))
}

/// The xy centres of the histogram's occupied cells.
fn occupied(h: &ChromaHistogram) -> Vec<[f64; 2]> {
    let n = CELLS as f64;
    (0..CELLS * CELLS)
        .filter(|i| h.counts[*i] > 0)
        .map(|i| [((i % CELLS) as f64 + 0.5) * X_MAX / n, (1.0 - ((i / CELLS) as f64 + 0.5) / n) * Y_MAX])
        .collect()
}

/// xy of the seed pixel at 590 nm (CIE 1931: 1.0263, 0.757, 0.0011), energy 511/512, after
/// the tone map at `k`, the seed matrix, the clamp, and back through the inverse matrix.
fn seed_590nm_after_clamp(k: f64) -> [f64; 2] {
    let s = 683.0 * 511.0 / 512.0;
    let xyz = [1.0263 * s, 0.757 * s, 0.0011 * s];
    let t = xyz.map(|v| k * v / (1.0 + k * xyz[1]));
    let rgb = SEED_RGB_FROM_XYZ.map(|r| (r[0] * t[0] + r[1] * t[1] + r[2] * t[2]).clamp(0.0, 1.0));
    let inverse = invert(&SEED_RGB_FROM_XYZ).unwrap();
    let back = inverse.map(|r| r[0] * rgb[0] + r[1] * rgb[1] + r[2] * rgb[2]);
    let sum: f64 = back.iter().sum();
    [back[0] / sum, back[1] / sum]
}

#[test]
fn after_clamp_the_seed_colours_lie_inside_the_triangle_and_the_hovered_pixel_moves_there() {
    let state = ViewState { k: ToneK::new(1.0).unwrap(), ..ViewState::default() };
    let mut harness = harness_of(move |ctx| SpectoneApp::with_state(ctx, state, None).expect("worker starts"));
    let triangle = seed_triangle();
    let (before, after) = harness.state().chroma_histograms().expect("a frame");
    // Every seed pixel is monochromatic, on the locus: all outside. After the clamp, every
    // occupied cell's centre is inside, or within one cell's diagonal of the edge.
    assert_eq!(before.outside_triangle, before.with_chromaticity);
    let cell = (X_MAX / CELLS as f64).hypot(Y_MAX / CELLS as f64);
    let after_cells = occupied(&after);
    assert!(after_cells.len() > 100, "{} occupied cells", after_cells.len());
    assert_ne!(before.counts, after.counts);
    for xy in &after_cells {
        assert!(distance_to_triangle(*xy, &triangle) <= cell, "{xy:?} is outside the seed triangle");
    }
    assert!(occupied(&before).iter().any(|xy| distance_to_triangle(*xy, &triangle) > 0.05), "before: on the locus");

    // Hovering the 590 nm pixel: the label gives its xy before and after, computed here by hand.
    let pos = screen_point(&harness, (256, 0));
    harness.input_mut().events.push(egui::Event::PointerMoved(pos));
    harness.run();
    let [x, y] = seed_590nm_after_clamp(1.0);
    let expected = format!("hovered pixel xy 0.5752 0.4242 → {x:.4} {y:.4} after gamut");
    assert!(harness.query_by_label(&expected).is_some(), "no label {expected:?}");

    // A new k: the after-gamut density is new, the before one is the same object (not redone).
    harness.query_all_by_label(K_SLIDER).next().expect("the k slider").set_value_accesskit(0.01);
    settle(&mut harness);
    let (before_again, after_again) = harness.state().chroma_histograms().unwrap();
    assert!(std::sync::Arc::ptr_eq(&before, &before_again), "the density before gamut is not recomputed for k");
    assert!(!std::sync::Arc::ptr_eq(&after, &after_again), "the density after gamut is, for the new k");
}

#[test]
fn with_every_colour_in_gamut_the_two_densities_coincide() {
    // 3×2 cube of flat and gently sloped spectra, 400–700 nm: near-white colours, dim enough at
    // k = 1 that no channel leaves [0, 1], so gamut handling changes nothing.
    let dir = tempfile::tempdir().unwrap();
    let slopes = [0.0f32, 0.2, -0.2, 0.4, -0.4, 0.1];
    let values: Vec<f32> =
        slopes.iter().flat_map(|s| (0..4).map(move |b| 1e-5 * (1.0 + s * (b as f32 - 1.5)))).collect();
    let file = common::write_npy(dir.path(), "grey.npy", (2, 3, 4), &values);
    let options = OpenOptions { wavelengths: Some(vec![400.0, 500.0, 600.0, 700.0]), ..OpenOptions::default() };
    let state = ViewState { k: ToneK::new(1.0).unwrap(), auto_k_for_files: false, ..ViewState::default() };
    let harness = harness_on(file, options, state);
    let (before, after) = harness.state().chroma_histograms().expect("a frame");
    assert_eq!(before.with_chromaticity, 6);
    assert_eq!(before.outside_triangle, 0, "all in gamut");
    assert_eq!(before.counts, after.counts, "gamut handling moved nothing");
}

#[test]
fn polarised_exr_shows_degree_and_angle_of_polarisation_per_band_and_over_luminance() {
    use spectone::app::band_view::BAND_SLIDER;
    use spectone::app::polarisation_view::{OVER_LUMINANCE, POLARISATION_VIEW};
    let file = common::sample("Polarised.exr");
    let mut harness = harness_on(file, OpenOptions::default(), ViewState::default());
    harness.get_by_label(POLARISATION_VIEW).click_accesskit();
    settle(&mut harness);
    let value = |h: &Harness<'_, SpectoneApp>, (col, row): (usize, usize)| -> f64 {
        let picture = h.state().polarisation_pixels().expect("the view is on").expect("a map");
        assert_eq!([picture.map.width, picture.map.height], [32, 32]);
        f64::from(picture.map.values[row * 32 + col])
    };
    // Reference values from the file's S0–S3 channels read with the OpenEXR python bindings:
    // pixel (16, 16) at 400 nm has (0.385816, −0.0432575, 0.0710958, 0): DoP 0.2157029,
    // AoP 60.65901°.
    assert!((value(&harness, (16, 16)) - 0.215_702_885).abs() < 1e-6, "{}", value(&harness, (16, 16)));
    let legend = "degree of polarisation (DoP): band 1 of 8: 400.0 nm";
    assert!(harness.query_by_label(legend).is_some(), "the legend names the quantity and the band");
    harness.get_by_label("angle of polarisation (AoP)").click_accesskit();
    settle(&mut harness);
    assert!((value(&harness, (16, 16)) - 60.659_007_94).abs() < 1e-4);
    assert!(harness.query_by_label("−90° … 90° (cyclic); grey: no light").is_some());

    // Pixel (23, 1) at 680 nm is partly circular, (13.85035, −1.766041, 1.247214, 2.834668):
    // DoP 0.2573999 counts S3, DoLP 0.1561005 does not.
    harness.query_all_by_label(BAND_SLIDER).next().expect("the band slider").set_value_accesskit(7.0);
    harness.run();
    harness.get_by_label("degree of polarisation (DoP)").click_accesskit();
    settle(&mut harness);
    assert!((value(&harness, (23, 1)) - 0.257_399_936).abs() < 1e-6, "{}", value(&harness, (23, 1)));
    harness.get_by_label("degree of linear polarisation (DoLP)").click_accesskit();
    settle(&mut harness);
    assert!((value(&harness, (23, 1)) - 0.156_100_492).abs() < 1e-6);

    // Over luminance: Σ ȳ_b·S_b with ȳ_b = ∫ȳ over each 40 nm bin (380–700 nm, trapezoid on the
    // 1 nm CIE 1931 table, numpy): pixel (20, 5) gives DoP 0.1714397, AoP 34.18352°.
    harness.get_by_label(OVER_LUMINANCE).click_accesskit();
    harness.run();
    harness.get_by_label("degree of polarisation (DoP)").click_accesskit();
    settle(&mut harness);
    assert!((value(&harness, (20, 5)) - 0.171_439_723).abs() < 1e-5, "{}", value(&harness, (20, 5)));
    harness.get_by_label("angle of polarisation (AoP)").click_accesskit();
    settle(&mut harness);
    assert!((value(&harness, (20, 5)) - 34.183_522_38).abs() < 1e-3, "{}", value(&harness, (20, 5)));
    let legend = "angle of polarisation (AoP): over the spectrum, luminance-weighted (CIE 1931 ȳ)";
    assert!(harness.query_by_label(legend).is_some(), "the legend says over which light");
}

/// The 4×3 cube of [`cube_values`] as an uncompressed FLOAT EXR (bands `S0.500,0nm` …), written
/// by the exr crate itself.
fn write_cube_exr(path: &Path, values: &[f32]) {
    use exr::prelude::*;
    let band = |b: usize| {
        let samples = (0..12).map(|p| values[p * 3 + b]).collect();
        AnyChannel::new(Text::from(format!("S0.{},0nm", 500 + 50 * b).as_str()), FlatSamples::F32(samples))
    };
    let channels = AnyChannels::sort(SmallVec::from_vec((0..3).map(band).collect()));
    let layer = Layer::new((4, 3), LayerAttributes::default(), Encoding::UNCOMPRESSED, channels);
    Image::from_layer(layer).write().to_file(path).unwrap();
}

#[test]
fn a_streamed_images_spectrum_is_read_off_the_ui_thread_and_is_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let values = cube_values();
    let file = dir.path().join("cube.exr");
    write_cube_exr(&file, &values);
    let options = OpenOptions { holding: CubeHolding::Streamed, ..OpenOptions::default() };
    let mut harness = harness_on(file, options, ViewState::default());
    settle(&mut harness);
    assert!(harness.query_by_label_contains("streamed from the file").is_some(), "the cube stays in its file");
    assert_eq!(harness.state().spectrum_reads(), 0);

    // The frame that first shows the hovered pixel asks for its spectrum and does not wait: until
    // the reader's thread has it, the inspector says it is being read. (Whether a frame shows
    // that depends on how fast the thread reads; `spectrum_reader`'s unit test checks that
    // asking never reads.)
    let pos = screen_point(&harness, (2, 1));
    harness.input_mut().events.push(egui::Event::PointerMoved(pos));
    let shown = |h: &Harness<'_, SpectoneApp>| h.query_by_label_contains("spectrum (3 bands").is_some();
    for _ in 0..500 {
        harness.step();
        if shown(&harness) {
            break;
        }
        if harness.query_by_label_contains("x 2  y 1").is_some() {
            assert!(harness.query_by_label(READING_SPECTRUM).is_some(), "the inspector says the spectrum is read");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(shown(&harness), "the spectrum arrives");
    assert!(harness.query_by_label(READING_SPECTRUM).is_none());
    assert_eq!(harness.state().spectrum_reads(), 1, "read once, by the reader");
    harness.run_steps(5);
    assert_eq!(harness.state().spectrum_reads(), 1, "a spectrum read is not read again while hovered");

    // The values shown are the file's: the export takes the same spectrum.
    let out = dir.path().join("spectra.csv");
    harness.state_mut().run_command(Command::ExportSpectra(out.clone()));
    harness.state_mut().wait_for_export();
    harness.run();
    assert_eq!(shown_error(&harness), None);
    let csv = Csv::parse(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(csv.column("centre_nm"), [500.0, 550.0, 600.0]);
    assert_eq!(csv.column("hovered x 2 y 1"), the_files_spectrum(&values, (2, 1)));
    assert_eq!(harness.state().spectrum_reads(), 1, "the export did not read the file");
}

//! The viewer under egui_kittest: interaction tests that look at the uploaded texture pixels and
//! the rendered window (wgpu; lavapipe on machines without a GPU), and snapshots of the main
//! window on the seed scene.
//!
//! Every step waits for the conversion worker (`SpectoneApp::wait_for_worker`), so the tests are
//! deterministic although the app itself never waits. The tests act and look through the window
//! (accesskit queries: labels, values, toggles), the texture the worker delivered and the files
//! written; the app's state is private, and only the persisted choices and the drawn rectangles
//! are read through accessors.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{
    click_at, drag_holding, drop_file, harness_of, pixel, screen_point, settle, shown_error, step_until, texture,
    MemoryStorage, SIZE,
};

use std::path::{Path, PathBuf};

use egui::accesskit::Toggled;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use spectone::app::controls::{AUTO_K_FOR_FILES, EXPOSURE_FIELD, K_AUTO_TEXT, K_FIELD, K_SLIDER};
use spectone::app::state::{mapping_strategies, GamutMode, ViewState};
use spectone::app::{Command, SpectoneApp, STATE_KEY};
use spectone::core::colour::colorspace::{Primaries, SEED_RGB_FROM_XYZ};
use spectone::core::colour::gamut::out_of_gamut;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::render::display::trace_pixel;
use spectone::core::source::OpenOptions;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::scene::SeedScene;

fn harness_with(state: ViewState) -> Harness<'static, SpectoneApp> {
    harness_of(move |ctx| SpectoneApp::with_state(ctx, state, None).expect("worker thread starts"))
}

/// The viewer started as `spectone PATH --wavelengths …`, settled on the file.
fn open_with_wavelengths(path: PathBuf, wavelengths: &[f64]) -> Harness<'static, SpectoneApp> {
    let options = OpenOptions { wavelengths: Some(wavelengths.to_vec()), ..OpenOptions::default() };
    harness_of(move |ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), Some(path))
            .expect("worker starts")
            .with_open_options(options)
    })
}

/// The k the typed field shows.
fn shown_k(harness: &Harness<'_, SpectoneApp>) -> f64 {
    let text = harness.get_by_label(K_FIELD).value().expect("the k field has a value");
    text.parse().unwrap_or_else(|e| panic!("k field `{text}`: {e}"))
}

fn k(v: f64) -> ToneK {
    ToneK::new(v).unwrap()
}

/// Seed pixel (col 256, row 0) of 512×512: λ = 590 nm, brightness 511/512; CIE 1931 at 590 nm is
/// (1.0263, 0.757, 0.0011). Tone map, seed matrix, clamp, round(v·255), computed here by hand.
fn seed_590nm_code(k: f64) -> [u8; 3] {
    let s = 683.0 * 511.0 / 512.0;
    let xyz = [1.0263 * s, 0.757 * s, 0.0011 * s];
    let d = 1.0 + k * xyz[1];
    let t = xyz.map(|v| k * v / d);
    SEED_RGB_FROM_XYZ.map(|row| {
        let v: f64 = row[0] * t[0] + row[1] * t[1] + row[2] * t[2];
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    })
}

/// Waits for the worker, then checks that the k field and the seed's 590 nm pixel both show `k`.
fn assert_seed_at_k(harness: &mut Harness<'_, SpectoneApp>, k: f64) {
    settle(harness);
    assert_eq!(shown_k(harness), k);
    assert_near_code(pixel(&texture(harness), 256, 0), seed_590nm_code(k), "texture at 590 nm");
}

/// The texture takes the slider's f32 path (`core::slider`), within 1 code value of the exact
/// f64 computation: an equality with a hand-computed code holds within 1.
fn assert_near_code(got: [u8; 3], want: [u8; 3], what: &str) {
    assert!(got.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1), "{what}: {got:?}, want {want:?} within 1 code");
}

/// Mean absolute difference of the rendered window inside the image view.
fn rendered_view_difference(a: &image::RgbaImage, b: &image::RgbaImage, view: egui::Rect, ppp: f32) -> f64 {
    let (x0, y0) = ((view.min.x * ppp) as u32, (view.min.y * ppp) as u32);
    let (x1, y1) = ((view.max.x * ppp) as u32, (view.max.y * ppp) as u32);
    let mut sum = 0.0;
    let mut n = 0.0;
    for y in y0..y1.min(a.height()) {
        for x in x0..x1.min(a.width()) {
            let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
            sum += (0..3).map(|c| (f64::from(p[c]) - f64::from(q[c])).abs()).sum::<f64>();
            n += 3.0;
        }
    }
    sum / n
}

#[test]
fn moving_the_k_slider_changes_the_displayed_image() {
    let mut harness = harness_with(ViewState::default());
    let before = texture(&harness);
    assert_near_code(pixel(&before, 256, 0), seed_590nm_code(1.0), "k = 1 texture at 590 nm");
    let rendered_before = harness.render().expect("wgpu renders");

    let sliders: Vec<_> = harness.query_all_by_label(K_SLIDER).collect();
    assert!(!sliders.is_empty(), "the k slider is labelled {K_SLIDER:?}");
    sliders[0].set_value_accesskit(0.01);
    settle(&mut harness);

    assert!((shown_k(&harness) - 0.01).abs() < 1e-9, "slider set k = {}", shown_k(&harness));
    let after = texture(&harness);
    assert_near_code(pixel(&after, 256, 0), seed_590nm_code(0.01), "k = 0.01 texture at 590 nm");
    assert_ne!(before.pixels, after.pixels);
    let rendered_after = harness.render().expect("wgpu renders");
    let view = harness.state().image_rect().expect("image drawn");
    let diff = rendered_view_difference(&rendered_before, &rendered_after, view, 1.0);
    assert!(diff > 5.0, "the window on screen changed (mean |Δ| = {diff:.2})");
}

#[test]
fn the_seed_k_buttons_and_typed_k_set_k() {
    let mut harness = harness_with(ViewState::default());
    harness.get_by_label("0.005").click();
    assert_seed_at_k(&mut harness, 0.005);
    let field = harness.get_by_label(K_FIELD);
    field.focus();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run();
    harness.get_by_label(K_FIELD).type_text("0.2");
    harness.key_press(egui::Key::Tab);
    assert_seed_at_k(&mut harness, 0.2);
}

#[test]
fn the_exposure_control_scales_the_image_like_k() {
    let mut harness = harness_with(ViewState { k: k(0.01), ..ViewState::default() });
    assert!(harness.query_by_label(EXPOSURE_FIELD).is_some(), "the exposure field is labelled");
    let from_file = |h: &Harness<'_, SpectoneApp>| h.get_by_label("from file").accesskit_node().toggled();
    assert_eq!(from_file(&harness), Some(Toggled::True), "the file's EV by default (0 for the seed)");
    harness.get_by_label("from file").click();
    settle(&mut harness);
    assert_eq!(from_file(&harness), Some(Toggled::False));
    harness.get_by_label(EXPOSURE_FIELD).set_value_accesskit(1.0);
    settle(&mut harness);
    assert_eq!(harness.get_by_label(EXPOSURE_FIELD).value().as_deref(), Some("1.00 EV"));
    // XYZ × 2 at k = 0.01 is the seed pixel at k = 0.02, computed by hand.
    assert_near_code(pixel(&texture(&harness), 256, 0), seed_590nm_code(0.02), "+1 EV");
    assert_ne!(seed_590nm_code(0.02), seed_590nm_code(0.01));
}

#[test]
fn a_numpy_cube_opens_with_the_wavelengths_given_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    // 1×2 cube, 3 bands: pixel 0 emits 0.01 per nm in each, pixel 1 nothing.
    let path = common::write_npy(dir.path(), "cube.npy", (1, 2, 3), &[0.01, 0.01, 0.01, 0.0, 0.0, 0.0]);
    let mut harness = harness_with(ViewState::default());
    harness.state_mut().run_command(Command::Open(path.clone()));
    settle(&mut harness);
    let error = shown_error(&harness).expect("no wavelengths: an error");
    assert!(
        error.contains("cube.npy: a .npy cube needs its band wavelengths (start spectone with --wavelengths"),
        "{error}"
    );
    assert_eq!(texture(&harness).size, [512, 512], "the seed scene stays");

    // As `spectone cube.npy --wavelengths 500,550,600` opens it.
    let harness = open_with_wavelengths(path, &[500.0, 550.0, 600.0]);
    assert_eq!(shown_error(&harness), None);
    let shown = texture(&harness);
    assert_eq!(shown.size, [2, 1]);
    assert!(pixel(&shown, 0, 0).iter().any(|&c| c > 0) && pixel(&shown, 1, 0) == [0, 0, 0], "{:?}", shown.pixels);
}

const CORNELL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/samples/cornell_box_31.exr");

/// Mean of the R, G and B code values of a texture.
fn mean_code(img: &egui::ColorImage) -> f64 {
    let sum: f64 = img.pixels.iter().map(|c| f64::from(c.r()) + f64::from(c.g()) + f64::from(c.b())).sum();
    sum / (3.0 * img.pixels.len() as f64)
}

fn open_cornell(state: ViewState) -> Harness<'static, SpectoneApp> {
    harness_of(|ctx| SpectoneApp::with_state(ctx, state, Some(CORNELL.into())).expect("worker starts"))
}

#[test]
fn a_sample_exr_opens_at_auto_k_and_the_slider_fixes_k() {
    let mut harness = open_cornell(ViewState::default());
    assert_eq!(shown_error(&harness), None);
    assert!(harness.query_by_label(CORNELL).is_some(), "the menu bar names the file on screen");
    assert_eq!(texture(&harness).size, [256, 256], "assets/samples/README.md: 256×256, 31 bands");
    assert!(harness.query_by_label_contains("31 bands").is_some(), "status bar shows the bands");

    // Opened at auto k: the field says so, the k picked is shown, and the image is neither
    // washed out (k = 1 on Y ≈ 1e4 puts nearly every code at 255) nor black.
    assert_eq!(harness.get_by_label(K_FIELD).value().as_deref(), Some(K_AUTO_TEXT));
    let picked = harness.query_by_label_contains("auto picked k = ").expect("the auto k is shown");
    let auto: f64 = picked.value().unwrap().trim_start_matches("auto picked k = ").parse().unwrap();
    assert!(auto < 0.001, "radiance ×683 needs a small k, got {auto}");
    let mean = mean_code(&texture(&harness));
    assert!((40.0..215.0).contains(&mean), "mean code value {mean:.1} at auto k");
    assert_eq!(spectone::app::controls::k_range(Some(auto)).0, auto / 2.0);
    assert_eq!(harness.state().view_state().recent.first().map(PathBuf::as_path), Some(Path::new(CORNELL)));

    // The slider fixes k.
    harness.get_by_label(K_SLIDER).set_value_accesskit(0.01);
    settle(&mut harness);
    assert_eq!(shown_k(&harness), 0.01);
    assert!(harness.query_by_label_contains("auto picked k = ").is_none(), "fixed k: no auto k shown");
    assert!(mean_code(&texture(&harness)) > mean, "a larger k is brighter");

    // The auto button goes back to it; the seed scene opens at the page's k = 1.
    harness.get_by_label("auto").click();
    settle(&mut harness);
    assert_eq!(harness.get_by_label(K_FIELD).value().as_deref(), Some(K_AUTO_TEXT));
    assert_eq!(mean_code(&texture(&harness)), mean, "the same auto k again");
    harness.get_by_label("Seed scene").click();
    assert_seed_at_k(&mut harness, 1.0);
}

#[test]
fn the_preference_for_auto_k_is_saved_and_fixed_k_opens_files_at_the_current_k() {
    let mut harness = harness_with(ViewState { k: k(0.1), ..ViewState::default() });
    assert_eq!(shown_k(&harness), 0.1, "the seed scene starts at the saved k, not at auto");
    harness.get_by_label(AUTO_K_FOR_FILES).click();
    harness.run();
    let mut storage = MemoryStorage::default();
    eframe::App::save(harness.state_mut(), &mut storage);
    let saved: ViewState = eframe::get_value(&storage, STATE_KEY).expect("the state is saved");
    assert!(!saved.auto_k_for_files, "the preference is persisted");

    let harness = open_cornell(saved);
    assert_eq!(shown_k(&harness), 0.1, "fixed: the file opens at the current k");
    assert!(harness.query_by_label_contains("auto picked k = ").is_none());
}

#[test]
fn the_gamut_toggle_changes_the_out_of_gamut_pixels() {
    let strategies: Vec<_> = mapping_strategies().collect();
    assert!(!strategies.is_empty(), "the core offers a gamut mapping strategy besides clamp");
    let state = ViewState { k: k(0.01), primaries: Primaries::Srgb, ..ViewState::default() };
    let settings = state.display_settings();
    let mut harness = harness_with(state);
    let clamped = texture(&harness);
    let xyz = SeedScene::default().closed_form_xyz(Observer::Cie1931.cmf());
    let space = settings.primaries.space();
    let outside: Vec<usize> = (0..xyz.data().len())
        .filter(|&i| out_of_gamut(trace_pixel(xyz.data()[i].map(f64::from), &settings, &space).rgb_linear))
        .collect();
    assert!(outside.len() > 1000, "the seed scene at k = 0.01 has out-of-gamut pixels in sRGB");

    for strategy in strategies {
        harness.get_by_label("mapping").click();
        settle(&mut harness);
        harness.get_by_label("strategy").click();
        harness.run();
        harness.get_by_label(&strategy.to_string()).click();
        settle(&mut harness);
        assert_eq!(harness.state().view_state().gamut(), strategy);
        let mapped = texture(&harness);
        let changed = outside.iter().filter(|&&i| clamped.pixels[i] != mapped.pixels[i]).count();
        assert!(changed * 2 > outside.len(), "{strategy}: {changed} of {} out-of-gamut pixels changed", outside.len());
        harness.get_by_label("clamp").click();
        settle(&mut harness);
        assert_eq!(texture(&harness).pixels, clamped.pixels, "back to clamp gives the clamped image");
    }
}

#[test]
fn opening_a_bad_file_shows_the_error_and_keeps_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.exr");
    std::fs::write(&bad, b"this is not an OpenEXR file").unwrap();
    // Through the typed-path window (what the user gets without an XDG portal).
    let mut harness = harness_of(|ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), None)
            .expect("worker starts")
            .without_native_dialogs("no native dialog in this test".into())
    });
    let before = texture(&harness);

    harness.get_by_label("Open…").click();
    harness.run();
    assert!(harness.query_by_label_contains("no native dialog in this test").is_some(), "the window says why");
    let field = harness.get_by_label("path");
    field.focus();
    harness.run();
    harness.get_by_label("path").type_text(&bad.display().to_string());
    harness.run();
    harness.get_by_label("Open").click();
    settle(&mut harness);

    let error = shown_error(&harness).expect("an error is shown");
    assert!(error.contains("broken.exr"), "error names the file: {error}");
    assert_eq!(texture(&harness).pixels, before.pixels, "the previous image stays");
    assert!(harness.query_by_label("seed scene 512x512").is_some(), "the menu bar still names the seed scene");

    // The viewer still works after the error.
    harness.get_by_label("0.1").click();
    settle(&mut harness);
    assert_near_code(pixel(&texture(&harness), 256, 0), seed_590nm_code(0.1), "texture at 590 nm");
}

#[test]
fn a_dropped_file_is_opened() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("dropped.exr");
    std::fs::write(&bad, b"not exr").unwrap();
    let mut harness = harness_with(ViewState::default());
    drop_file(&mut harness, &bad, egui::Modifiers::NONE);
    let error = shown_error(&harness).expect("the dropped file was opened and failed");
    assert!(error.contains("dropped.exr"), "{error}");
}

#[test]
fn export_writes_the_same_png_as_spectone_render_and_asks_before_overwriting() {
    let dir = tempfile::tempdir().unwrap();
    let state = ViewState { k: k(0.01), primaries: Primaries::Srgb, transfer: Transfer::Srgb, ..ViewState::default() };
    let mut harness = harness_with(state);
    let exported = dir.path().join("viewer.png");
    harness.state_mut().run_command(Command::Export(exported.clone()));
    harness.state_mut().wait_for_export();
    harness.run();
    assert_eq!(shown_error(&harness), None);

    let reference = dir.path().join("cli.png");
    let reference_arg = reference.to_str().unwrap();
    common::run_ok(&["render", "--k", "0.01", "--primaries", "srgb", "--transfer", "srgb", "-o", reference_arg]);
    let (png_a, png_b) = (common::decode_png(&exported), common::decode_png(&reference));
    assert_eq!(png_a.size, (512, 512));
    assert_eq!((png_a.size, png_a.bit_depth), (png_b.size, png_b.bit_depth));
    let (a, text_a, b, text_b) = (png_a.bytes, png_a.text, png_b.bytes, png_b.text);
    assert!(
        a == b,
        "viewer export and `spectone render` differ in {} bytes",
        a.iter().zip(&b).filter(|(x, y)| x != y).count()
    );
    assert_eq!(text_a, text_b, "same settings recorded");
    assert!(text_a.contains(&("k".to_string(), "0.01".to_string())));

    // Exporting again to the same file asks first and leaves the file alone until confirmed.
    let original = std::fs::read(&exported).unwrap();
    harness.get_by_label("1").click();
    settle(&mut harness);
    harness.state_mut().run_command(Command::Export(exported.clone()));
    harness.run();
    assert!(harness.query_by_label("Replace existing files?").is_some(), "overwrite needs confirmation");
    assert!(harness.query_by_label(&exported.display().to_string()).is_some(), "the dialog lists the file");
    harness.get_by_label("Cancel").click();
    harness.run();
    assert_eq!(std::fs::read(&exported).unwrap(), original, "cancel keeps the file");

    harness.state_mut().run_command(Command::Export(exported.clone()));
    harness.run();
    harness.get_by_label("Replace").click();
    harness.run_steps(2); // not `run`: the export's spinner repaints until it is done
    harness.state_mut().wait_for_export();
    let common::Png { bytes: replaced, text, .. } = common::decode_png(&exported);
    assert_ne!(replaced, a, "replaced with the k = 1 image");
    assert!(text.contains(&("k".to_string(), "1".to_string())));
}

#[test]
fn the_k_table_export_writes_one_png_per_seed_k() {
    let dir = tempfile::tempdir().unwrap();
    let mut harness = harness_with(ViewState::default());
    harness.state_mut().run_command(Command::ExportTable(dir.path().to_path_buf()));
    harness.state_mut().wait_for_export();
    let mut names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["k_0.001.png", "k_0.005.png", "k_0.01.png", "k_0.1.png", "k_1.png", "k_10.png", "k_100.png"]);
    let k1 = common::decode_png(&dir.path().join("k_1.png")).bytes;
    let code = seed_590nm_code(1.0);
    assert_eq!(&k1[256 * 3..256 * 3 + 3], &code, "k_1.png at 590 nm");
}

fn snapshot(name: &str, state: ViewState) {
    let mut harness = harness_with(state);
    harness.remove_cursor();
    harness.run();
    if let Some(rect) = harness.state().status_rect() {
        // Timings differ from run to run, and so does the width of their text: mask the whole bar.
        harness.mask(egui::Rect::from_min_max(egui::pos2(0.0, rect.min.y - 2.0), egui::pos2(SIZE[0], SIZE[1])));
    }
    harness.snapshot(name);
}

#[test]
fn snapshot_seed_k1_clamp() {
    snapshot("seed_k1_clamp", ViewState::default());
}

#[test]
fn snapshot_seed_k0_01_clamp() {
    snapshot("seed_k0.01_clamp", ViewState { k: k(0.01), ..ViewState::default() });
}

fn mapped(k_value: f64) -> ViewState {
    assert!(mapping_strategies().next().is_some(), "the core offers a gamut mapping strategy besides clamp");
    ViewState { k: k(k_value), gamut_mode: GamutMode::Map, ..ViewState::default() }
}

#[test]
fn snapshot_seed_k1_mapping() {
    snapshot("seed_k1_mapping", mapped(1.0));
}

#[test]
fn snapshot_seed_k0_01_mapping() {
    snapshot("seed_k0.01_mapping", mapped(0.01));
}

#[test]
fn keyboard_shortcuts_toggle_mapping_zoom_and_help() {
    let mut harness = harness_with(ViewState::default());
    harness.key_press(egui::Key::M);
    settle(&mut harness);
    assert_eq!(harness.state().view_state().gamut_mode, GamutMode::Map);
    harness.key_press(egui::Key::Num1);
    harness.run();
    let rect = harness.state().image_rect().unwrap();
    assert_eq!(rect.size(), egui::vec2(512.0, 512.0), "1: one image pixel per screen pixel (1 px/pt)");
    harness.key_press(egui::Key::Num0);
    harness.run();
    assert_ne!(harness.state().image_rect().unwrap().size(), rect.size(), "0: back to fit");
    harness.key_press(egui::Key::F1);
    harness.run();
    assert!(harness.query_by_label("Keyboard shortcuts").is_some(), "F1 opens the help overlay");
}

#[test]
fn clicked_pixels_are_pinned_with_their_spectra_and_a_second_click_unpins() {
    let mut harness = harness_with(ViewState::default());
    assert!(harness.query_by_label(spectone::app::pins::PINS_HEADING).is_some());
    // Seed pixel (col, row) of 512²: λ = 380 + 420·col/512 nm, energy (511 − row)/512.
    for at in [(256, 0), (128, 300)] {
        let pos = screen_point(&harness, at);
        click_at(&mut harness, pos);
    }
    let listed: Vec<String> = harness.query_all_by_label_contains("● x").filter_map(|n| n.value()).collect();
    assert!(listed.contains(&"● x 256 y 0: a line at 590.0 nm, energy 0.9980".to_string()), "{listed:?}");
    assert!(listed.contains(&"● x 128 y 300: a line at 485.0 nm, energy 0.4121".to_string()), "{listed:?}");
    let pos = screen_point(&harness, (256, 0));
    click_at(&mut harness, pos);
    assert!(harness.query_by_label_contains("● x 256 y 0").is_none(), "a second click unpins");
    assert!(harness.query_by_label_contains("● x 128 y 300").is_some());
    harness.get_by_label("clear pins").click_accesskit();
    harness.run();
    assert!(harness.query_by_label_contains("● x 128 y 300").is_none(), "clear pins");
}

#[test]
fn the_zebra_marks_exactly_the_pixels_the_gamut_step_changes() {
    let state = ViewState { k: k(0.01), primaries: Primaries::Srgb, ..ViewState::default() };
    let settings = state.display_settings();
    let mut harness = harness_with(state);
    assert!(harness.state().overlay_pixels().is_none(), "off by default");
    let before = harness.render().expect("wgpu renders");
    harness.get_by_label(spectone::app::gamut_overlay::GAMUT_OVERLAY).click();
    settle(&mut harness);
    let zebra = harness.state().overlay_pixels().expect("the zebra is drawn").clone();

    // Out of gamut, computed here: tone map and sRGB matrix of the seed's closed-form XYZ.
    let xyz = SeedScene::default().closed_form_xyz(Observer::Cie1931.cmf());
    let space = settings.primaries.space();
    let outside: Vec<bool> =
        xyz.data().iter().map(|p| out_of_gamut(trace_pixel(p.map(f64::from), &settings, &space).rgb_linear)).collect();
    let striped: Vec<bool> = zebra.pixels.iter().map(|c| c.a() > 0).collect();
    assert_eq!(zebra.size, [512, 512]);
    assert!(striped.iter().zip(&outside).all(|(s, o)| !s || *o), "stripes only on out-of-gamut pixels");
    let (n_striped, n_outside) = (striped.iter().filter(|s| **s).count(), outside.iter().filter(|o| **o).count());
    assert!(
        n_outside > 1000 && n_striped * 5 > n_outside * 2,
        "stripes over half the pixels: {n_striped} of {n_outside}"
    );
    let after = harness.render().expect("wgpu renders");
    let view = harness.state().image_rect().expect("image drawn");
    assert!(rendered_view_difference(&before, &after, view, 1.0) > 1.0, "the stripes are on screen");
}

#[test]
fn a_shift_dragged_region_shows_its_mean_spectrum_and_spread() {
    let dir = tempfile::tempdir().unwrap();
    // 4×4 cube, bands at 500 and 600 nm: pixel (c, r) holds (c + 4r, 1).
    let values: Vec<f32> = (0..16).flat_map(|i| [i as f32, 1.0]).collect();
    let path = common::write_npy(dir.path(), "ramp.npy", (4, 4, 2), &values);
    let mut harness = open_with_wavelengths(path, &[500.0, 600.0]);
    assert!(harness.query_by_label(spectone::app::region::REGION_HEADING).is_some());
    let (from, to) = (screen_point(&harness, (1, 1)), screen_point(&harness, (2, 2)));
    drag_holding(&mut harness, from, to, egui::Modifiers::SHIFT);

    // Pixels (1..=2, 1..=2) hold 5, 6, 9, 10 in the first band: mean 7.5, population
    // σ = √((2.5² + 1.5² + 1.5² + 2.5²) / 4) = √4.25 = 2.0616; the second band is 1 ± 0.
    assert!(harness.query_by_label("x 1–2, y 1–2: 4 pixels").is_some(), "the region's extent and count");
    assert!(harness.query_by_label("500.0 nm: 7.5000 ± 2.0616").is_some());
    assert!(harness.query_by_label("600.0 nm: 1.0000 ± 0.0000").is_some());
    assert!(harness.query_by_label_contains("mean xy ").is_some());
    assert_eq!(texture(&harness).size, [4, 4], "a shift-drag selects, it does not pan");
    harness.get_by_label("clear region").click_accesskit();
    harness.run();
    assert!(harness.query_by_label_contains("4 pixels").is_none(), "clear region");
}

#[test]
fn envi_tiff_and_band_folders_open_in_the_viewer() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("bands");
    std::fs::create_dir(&folder).unwrap();
    for (b, name) in ["x_1.png", "x_2.png", "x_3.png"].iter().enumerate() {
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(3, 2, vec![20_000 * b as u16; 6]).unwrap();
        img.save(folder.join(name)).unwrap();
    }
    std::fs::write(folder.join("wavelengths.txt"), "450 550 650").unwrap();
    let tif = dir.path().join("bands.tif");
    let mut encoder = tiff::encoder::TiffEncoder::new(std::fs::File::create(&tif).unwrap()).unwrap();
    encoder.write_image::<tiff::encoder::colortype::Gray16>(4, 1, &[30_000; 4]).unwrap();
    encoder.write_image::<tiff::encoder::colortype::Gray16>(4, 1, &[30_000; 4]).unwrap();
    drop(encoder);
    std::fs::write(dir.path().join("bands.wavelengths.txt"), "500, 600").unwrap();
    let envi = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/envi/emit_like.hdr");
    let mut harness = harness_with(ViewState::default());
    for (path, size) in [(envi, [3, 2]), (tif, [4, 1]), (folder, [3, 2])] {
        harness.state_mut().run_command(Command::Open(path.clone()));
        settle(&mut harness);
        assert_eq!(shown_error(&harness), None, "{}", path.display());
        assert_eq!(texture(&harness).size, size, "{}", path.display());
    }
}

#[test]
fn the_band_view_shows_one_band_in_grey_or_viridis_with_its_range() {
    let dir = tempfile::tempdir().unwrap();
    // 4×4 cube, bands at 500 and 600 nm: pixel (c, r) holds (c + 4r, 15 − c − 4r).
    let values: Vec<f32> = (0..16).flat_map(|i| [i as f32, 15.0 - i as f32]).collect();
    let path = common::write_npy(dir.path(), "ramp.npy", (4, 4, 2), &values);
    let mut harness = open_with_wavelengths(path, &[500.0, 600.0]);
    use spectone::app::band_view::{BAND_SLIDER, BAND_VIEW, FALSE_COLOUR};
    harness.get_by_label(BAND_VIEW).click();
    settle(&mut harness);
    // Band 1 runs 0…15: grey round(255·v/15), so pixel (1, 0) = 17 and (3, 3) = 255.
    let band = harness.state().band_pixels().expect("the band is shown").clone();
    assert_eq!(band.pixels[1], egui::Color32::from_gray(17));
    assert_eq!(band.pixels[15], egui::Color32::from_gray(255));
    assert!(harness.query_by_label("band 1 of 2: 500.0 nm").is_some(), "the legend names the band");
    assert!(harness.query_by_label("0 … 15 radiance per nm").is_some(), "the legend gives the range");

    // Band 2 is the reverse ramp; in viridis its lowest value (pixel (3, 3)) is #440154 and its
    // highest (pixel (0, 0)) #fde725, matplotlib's ends.
    harness.get_by_label(BAND_SLIDER).set_value_accesskit(1.0);
    harness.run();
    // The View section sits below the light controls: scroll the side panel to it, as a user would.
    harness.get_by_label(FALSE_COLOUR).scroll_to_me();
    harness.run();
    harness.get_by_label(FALSE_COLOUR).click();
    settle(&mut harness);
    let band = harness.state().band_pixels().expect("the band is shown").clone();
    assert_eq!(band.pixels[15], egui::Color32::from_rgb(0x44, 0x01, 0x54));
    assert_eq!(band.pixels[0], egui::Color32::from_rgb(0xfd, 0xe7, 0x25));
    assert!(harness.query_by_label("band 2 of 2: 600.0 nm").is_some());

    harness.get_by_label(BAND_VIEW).click();
    settle(&mut harness);
    assert!(harness.state().band_pixels().is_none(), "back to colour");
}

#[test]
fn a_control_change_is_sent_to_the_worker_in_the_same_frame() {
    let mut harness = harness_with(ViewState::default());
    assert!(!harness.state().converting());
    harness.get_by_label(K_SLIDER).set_value_accesskit(0.01);
    harness.step(); // one frame: its layout sees the change; nothing has been painted after it
    assert!((harness.state().view_state().k.get() - 0.01).abs() < 1e-9);
    assert!(harness.state().converting(), "the job left during the frame that changed k");
    settle(&mut harness);
    assert_near_code(pixel(&texture(&harness), 256, 0), seed_590nm_code(0.01), "texture at 590 nm");
}

#[test]
fn a_watched_file_is_reloaded_and_a_half_written_one_keeps_the_last_good_image() {
    use spectone::app::watching::WAITING_TEXT;
    use spectone::core::watch::WatchTarget;
    let dir = tempfile::tempdir().unwrap();
    // 2×1 cube, bands 500, 550, 600 nm: the lit pixel emits 0.01 per nm in each, the other nothing.
    let lit_left = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0];
    let lit_right = [0.0, 0.0, 0.0, 0.01, 0.01, 0.01];
    let path = common::write_npy(dir.path(), "render.npy", (1, 2, 3), &lit_left);
    let options = OpenOptions { wavelengths: Some(vec![500.0, 550.0, 600.0]), ..OpenOptions::default() };
    let watched = path.clone();
    let mut harness = harness_of(move |ctx| {
        SpectoneApp::with_state(
            ctx,
            ViewState { auto_k_for_files: false, ..ViewState::default() },
            Some(watched.clone()),
        )
        .expect("worker starts")
        .with_open_options(options)
        .with_watch(WatchTarget::File(watched))
    });
    let first = texture(&harness);
    let lit = pixel(&first, 0, 0);
    assert!(lit.iter().any(|&c| c > 0) && pixel(&first, 1, 0) == [0, 0, 0], "{:?}", first.pixels);
    let (k_before, rect_before) = (shown_k(&harness), harness.state().image_rect());

    // The renderer writes the next frame: the same spectrum in the other pixel. At the kept k the
    // two code values trade places.
    common::write_npy(dir.path(), "render.npy", (1, 2, 3), &lit_right);
    step_until(&mut harness, "the rewritten file", |h| pixel(&texture(h), 1, 0) == lit);
    assert_eq!(pixel(&texture(&harness), 0, 0), [0, 0, 0]);
    assert_eq!(shown_k(&harness), k_before, "k is kept");
    assert_eq!(harness.state().image_rect(), rect_before, "the view is kept");
    assert!(harness.query_by_label_contains("reloaded at ").is_some(), "the status bar says when");

    // Caught half-written: the first 100 bytes of a file. The last good image stays, no error.
    let whole = std::fs::read(&path).unwrap();
    std::fs::write(&path, &whole[..100]).unwrap();
    step_until(&mut harness, "the waiting status", |h| h.query_by_label_contains(WAITING_TEXT).is_some());
    assert_eq!(shown_error(&harness), None, "a half-written file is no error");
    assert_eq!(pixel(&texture(&harness), 1, 0), lit, "the last good image stays");
    assert_eq!(pixel(&texture(&harness), 0, 0), [0, 0, 0]);

    // The writer finishes: the retry shows it.
    common::write_npy(dir.path(), "render.npy", (1, 2, 3), &lit_left);
    step_until(&mut harness, "the completed file", |h| pixel(&texture(h), 0, 0) == lit);
    assert!(harness.query_by_label_contains(WAITING_TEXT).is_none());
}

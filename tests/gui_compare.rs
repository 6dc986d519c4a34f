//! The viewer's comparison mode under egui_kittest: a reference B set from the window or by
//! Ctrl+drop, the A/B toggle, the wipe, the difference heat map with its figures, the inspector
//! with both pixels, and the bad references that must leave the image alone.
//!
//! The images are spectral EXRs written by the OpenEXR Python bindings
//! (scripts/make_compare_fixtures.py): A is 8×4 pixels with three bands (450, 550 and 650 nm),
//! pixel (x, y) holding (2, x + 1, 3)·10⁻³; B is A with the 550 nm band doubled. Their spectral
//! RMSE and angle follow from those numbers by hand, below.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::{Path, PathBuf};

use common::viewer::{
    click_at, drag, drop_file, harness_of, hover, pixel, rendered_at, screen_point, settle, shown_error, texture, SIZE,
};
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use spectone::app::compare::view::WIPE_HANDLE;
use spectone::app::compare::{AB_TOGGLE, COMPARE_WITH, METRIC_LABEL, STOP_COMPARING};
use spectone::app::controls::{EXPOSURE_FIELD, K_SLIDER};
use spectone::app::state::ViewState;
use spectone::app::{Command, SpectoneApp};
use spectone::core::compare::Metric;

/// The fixtures (scripts/make_compare_fixtures.py), relative to the package root (the tests' working
/// folder), so the window shows the same names on every machine.
const A: &str = "tests/fixtures/compare/a.exr";
const B: &str = "tests/fixtures/compare/b.exr";
const OTHER_BINS: &str = "tests/fixtures/compare/other_bins.exr";
const SMALL: &str = "tests/fixtures/compare/small.exr";
const WIDTH: usize = 8;
const HEIGHT: usize = 4;

/// A and B.
fn pair() -> (PathBuf, PathBuf) {
    (PathBuf::from(A), PathBuf::from(B))
}

/// The viewer on `a` (at its auto k), without native dialogs.
fn viewer_on(a: &Path) -> Harness<'static, SpectoneApp> {
    let a = a.to_path_buf();
    harness_of(move |ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), Some(a))
            .expect("worker starts")
            .without_native_dialogs("no native dialog in this test".into())
    })
}

/// The viewer on `a` compared with `b` (what `spectone a --compare b` opens).
fn comparing(a: &Path, b: &Path) -> Harness<'static, SpectoneApp> {
    let (a, b) = (a.to_path_buf(), b.to_path_buf());
    harness_of(move |ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), Some(a)).expect("worker starts").with_reference(b)
    })
}

fn reference_pixels(harness: &Harness<'_, SpectoneApp>) -> egui::ColorImage {
    (*harness.state().reference_frame().expect("a reference is shown").texture).clone()
}

fn press(harness: &mut Harness<'_, SpectoneApp>, key: egui::Key) {
    harness.key_press(key);
    settle(harness);
}

/// The status bar's comparison line.
fn status_line(harness: &Harness<'_, SpectoneApp>) -> String {
    harness.get_by_label_contains("A vs B, ").value().expect("the line has text")
}

#[test]
fn a_reference_from_the_window_is_shown_with_a_s_settings_and_the_ab_toggle_switches() {
    let (a, b) = pair();
    let mut harness = viewer_on(&a);
    let a_pixels = texture(&harness);
    harness.get_by_role_and_label(Role::Button, "File").click();
    harness.run();
    harness.get_by_label(COMPARE_WITH).click();
    harness.run();
    assert!(harness.query_by_label("Compare with a reference image").is_some(), "the typed-path window");
    harness.get_by_label("path").focus();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run();
    harness.get_by_label("path").type_text(&b.display().to_string());
    harness.run();
    harness.get_by_role_and_label(Role::Button, "Compare").click();
    settle(&mut harness);
    assert_eq!(shown_error(&harness), None);

    // B through A's settings is what the viewer shows for B opened on its own at A's k.
    let k = harness.state().view_state().k;
    let b_pixels = reference_pixels(&harness);
    let alone = harness_of({
        let b = b.clone();
        move |ctx| {
            let state = ViewState { k, auto_k_for_files: false, ..ViewState::default() };
            SpectoneApp::with_state(ctx, state, Some(b)).expect("worker starts")
        }
    });
    assert_eq!(b_pixels.pixels, texture(&alone).pixels, "B at A's k");
    assert_ne!(b_pixels.pixels, a_pixels.pixels);
    assert_eq!(texture(&harness).pixels, a_pixels.pixels, "A's texture is untouched");

    // The button and the key B switch what the view shows.
    let centre = screen_point(&harness, (5, 2));
    click_button(&mut harness, AB_TOGGLE);
    let shown = rendered_at(&harness.render().unwrap(), centre);
    assert_eq!(shown, pixel(&b_pixels, 5, 2), "the button shows B");
    press(&mut harness, egui::Key::B);
    assert_eq!(rendered_at(&harness.render().unwrap(), centre), pixel(&a_pixels, 5, 2), "B again shows A");
    press(&mut harness, egui::Key::B);
    assert_eq!(rendered_at(&harness.render().unwrap(), centre), pixel(&b_pixels, 5, 2), "and B");

    click_button(&mut harness, STOP_COMPARING);
    assert!(harness.state().reference_frame().is_none());
    assert_eq!(rendered_at(&harness.render().unwrap(), centre), pixel(&a_pixels, 5, 2), "A alone");
}

#[test]
fn the_wipe_shows_a_left_and_b_right_of_the_line_the_user_drags() {
    let (a, b) = pair();
    let mut harness = comparing(&a, &b);
    let (a_pixels, b_pixels) = (texture(&harness), reference_pixels(&harness));
    assert!(harness.query_by_label(WIPE_HANDLE).is_some(), "a new reference starts with the wipe");
    let rendered = harness.render().unwrap();
    for col in 0..WIDTH {
        let want = if col < WIDTH / 2 { pixel(&a_pixels, col, 1) } else { pixel(&b_pixels, col, 1) };
        assert_eq!(rendered_at(&rendered, screen_point(&harness, (col, 1))), want, "column {col}");
        assert_ne!(pixel(&a_pixels, col, 1), pixel(&b_pixels, col, 1), "A and B differ in column {col}");
    }

    // Drag the line from the middle to 7/8 of the width: columns 4–6 now show A.
    let image = harness.state().image_rect().unwrap();
    let at = |share: f32| egui::pos2(image.left() + share * image.width(), image.center().y);
    drag(&mut harness, at(0.5), at(0.875));
    let split = harness.get_by_label(WIPE_HANDLE).accesskit_node().numeric_value().unwrap();
    assert!((split - 0.875).abs() < 1e-3, "the line followed the drag: {split}");
    let rendered = harness.render().unwrap();
    for col in 0..WIDTH {
        let want = if col < 7 { pixel(&a_pixels, col, 1) } else { pixel(&b_pixels, col, 1) };
        assert_eq!(rendered_at(&rendered, screen_point(&harness, (col, 1))), want, "column {col}");
    }
    assert_eq!(texture(&harness).pixels, a_pixels.pixels, "dragging the line did not pan or convert");
}

#[test]
fn the_difference_of_a_with_itself_is_zero_everywhere() {
    let (a, _) = pair();
    let mut harness = comparing(&a, &a);
    press(&mut harness, egui::Key::D);
    let difference = harness.state().reference_frame().unwrap().difference.as_ref().unwrap().clone();
    let s = difference.stats;
    assert_eq!((s.pixels, s.invalid), (WIDTH * HEIGHT, 0));
    assert_eq!([s.mean, s.median, s.p95, s.p99, s.max], [0.0; 5]);
    assert_eq!(s.above, Some((1.0, 0.0)), "none above ΔE2000 = 1");
    // Every pixel is viridis' first colour, #440154, on screen too.
    assert!(difference.texture.pixels.iter().all(|c| [c.r(), c.g(), c.b()] == [0x44, 0x01, 0x54]));
    let rendered = harness.render().unwrap();
    assert_eq!(rendered_at(&rendered, screen_point(&harness, (3, 2))), [0x44, 0x01, 0x54]);
    assert_eq!(
        status_line(&harness),
        "A vs B, ΔE2000 of the displayed colours before 8-bit rounding: mean 0, median 0, p95 0, p99 0, max 0; \
         0.00% of 32 pixels above 1 (JND)"
    );
    assert!(
        harness.query_by_label("ΔE2000 of the displayed colours before 8-bit rounding, 0 to 1").is_some(),
        "the legend"
    );
}

/// Scrolls the node `role` labelled `label` into view; returns its centre.
fn reach(harness: &mut Harness<'_, SpectoneApp>, role: Role, label: &str) -> egui::Pos2 {
    harness.get_by_role_and_label(role, label).scroll_to_me();
    harness.run();
    harness.get_by_role_and_label(role, label).rect().center()
}

/// Clicks the button labelled `label`, scrolled into view.
fn click_button(harness: &mut Harness<'_, SpectoneApp>, label: &str) {
    let at = reach(harness, Role::Button, label);
    click_at(harness, at);
    settle(harness);
}

/// Opens the metric selector.
fn open_metrics(harness: &mut Harness<'_, SpectoneApp>) {
    let combo = reach(harness, Role::ComboBox, METRIC_LABEL);
    click_at(harness, combo);
}

/// Picks `metric` in the metric selector.
fn choose_metric(harness: &mut Harness<'_, SpectoneApp>, metric: Metric) {
    open_metrics(harness);
    let item = harness.get_by_label(metric.label()).rect().center();
    click_at(harness, item);
    settle(harness);
}

#[test]
fn one_band_doubled_gives_the_hand_computed_rmse_and_angle() {
    let (a, b) = pair();
    let mut harness = comparing(&a, &b);
    press(&mut harness, egui::Key::D);
    let de = harness.state().reference_frame().unwrap().difference.as_ref().unwrap().stats;
    assert!(de.mean > 0.5 && de.invalid == 0, "B is visibly greener: mean ΔE2000 {}", de.mean);

    // Only band 1 differs, by 10⁻³·(x + 1): RMSE = 10⁻³·(x + 1)/√3, each column 4 times. Sorted,
    // the 32 values are d·(1,1,1,1,2,…,8,8,8,8) with d = 10⁻³/√3: mean 4.5d, median (ranks
    // 15, 16) 4.5d, p95 (rank 29.45) and p99 (30.69) and max 8d.
    choose_metric(&mut harness, Metric::SpectralRmse);
    let d = 1e-3 / 3f64.sqrt();
    let frame = harness.state().reference_frame().unwrap();
    let rmse = frame.difference.as_ref().unwrap();
    assert_eq!(rmse.metric, Metric::SpectralRmse);
    let s = rmse.stats;
    let close = |got: f64, want: f64| (got - want).abs() < 1e-5 * want;
    for (got, want) in [(s.mean, 4.5 * d), (s.median, 4.5 * d), (s.p95, 8.0 * d), (s.p99, 8.0 * d), (s.max, 8.0 * d)] {
        assert!(close(got, want), "{got} vs {want}");
    }
    assert_eq!(s.above, None, "no published JND for spectral RMSE");
    assert!(status_line(&harness).ends_with("32 pixels (no published JND)"), "{}", status_line(&harness));
    // The heat map's ends: column 0 is at an eighth of the scale, column 7 at its top (#fde725).
    let heat = &rmse.texture;
    assert_eq!(pixel(heat, 7, 0), [0xfd, 0xe7, 0x25]);

    // The angle between (2, x+1, 3) and (2, 2(x+1), 3), from the dot product.
    choose_metric(&mut harness, Metric::Sam);
    let frame = harness.state().reference_frame().unwrap();
    let sam = frame.difference.as_ref().unwrap();
    let angle = |x: usize| {
        let (a, b) = ([2.0, (x + 1) as f64, 3.0], [2.0, 2.0 * (x + 1) as f64, 3.0]);
        let dot: f64 = a.iter().zip(&b).map(|(p, q)| p * q).sum();
        let norm = |v: &[f64; 3]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
        (dot / (norm(&a) * norm(&b))).acos()
    };
    for x in 0..WIDTH {
        let got = f64::from(sam.map.values()[WIDTH + x]);
        assert!((got - angle(x)).abs() < 1e-5, "column {x}: {got} vs {}", angle(x));
    }
    let mean = (0..WIDTH).map(angle).sum::<f64>() / WIDTH as f64;
    assert!((sam.stats.mean - mean).abs() < 1e-5, "{} vs {mean}", sam.stats.mean);
}

#[test]
fn the_spectral_metrics_are_offered_only_for_two_cubes_with_the_same_bins() {
    let (a, _) = pair();
    let mut harness = comparing(&a, Path::new(OTHER_BINS));
    open_metrics(&mut harness);
    let rmse = harness.get_by_label(Metric::SpectralRmse.label());
    assert!(rmse.accesskit_node().is_disabled(), "other bins: no spectral RMSE");
    let flip = harness.get_by_label(Metric::Flip.label());
    assert!(!flip.accesskit_node().is_disabled());
    let flip = flip.rect().center();
    click_at(&mut harness, flip);
    settle(&mut harness);
    let flip = harness.state().reference_frame().unwrap().difference.as_ref().unwrap().stats;
    assert!(flip.max > 0.0 && flip.max <= 1.0, "FLIP is between 0 and 1: {}", flip.max);
}

#[test]
fn a_slider_move_renders_both_images_again_without_integrating_either() {
    let (a, _) = pair();
    let mut harness = comparing(&a, &a);
    let before = harness.state().reference_frame().unwrap().pipeline_stats;
    assert_eq!((before.opens, before.integrations), (1, 1));
    let sliders: Vec<_> = harness.query_all_by_label(K_SLIDER).collect();
    sliders[0].set_value_accesskit(0.5);
    settle(&mut harness);
    harness.get_by_label("from file").click();
    settle(&mut harness);
    harness.get_by_label(EXPOSURE_FIELD).set_value_accesskit(-1.0);
    settle(&mut harness);
    press(&mut harness, egui::Key::M);

    let frame = harness.state().reference_frame().unwrap();
    let after = frame.pipeline_stats;
    assert_eq!((after.opens, after.integrations), (1, 1), "B was neither opened nor integrated again");
    assert!(after.renders > before.renders);
    assert_eq!(frame.integrate, None);
    assert_eq!(frame.settings.k.get(), 0.5);
    assert_eq!(frame.settings.exposure.stops(), -1.0);
    // B is A's file, so with every control followed its pixels are A's.
    assert_eq!(frame.texture.pixels, texture(&harness).pixels);
    assert!(harness.query_by_label_contains("integrate cached").is_some(), "nor was A");
}

#[test]
fn the_inspector_shows_both_pixels_and_both_spectra() {
    let (a, b) = pair();
    let mut harness = comparing(&a, &b);
    let pos = screen_point(&harness, (2, 1));
    hover(&mut harness, pos);
    assert!(harness.query_by_label("spectra of A and B at x 2 y 1").is_some());
    let frame = harness.state().reference_frame().unwrap();
    let b_xyz = frame.xyz.xyz.pixel(2, 1).unwrap().map(f64::from);
    let d = frame.difference.as_ref().unwrap().map.values()[WIDTH + 2];
    let b_text = spectone::app::inspector::triple(b_xyz);
    assert!(harness.query_by_label(&b_text).is_some(), "B's XYZ {b_text}");
    let error = format!("{} (de2000)", spectone::core::compare::error_stats::short_figure(f64::from(d)));
    assert!(harness.query_by_label(&error).is_some(), "the error there: {error}");
}

#[test]
fn a_bad_reference_keeps_the_image_and_the_previous_reference_and_says_why() {
    let (a, b) = pair();
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.exr");
    std::fs::write(&broken, b"this is not an OpenEXR file").unwrap();
    let mut harness = viewer_on(&a);
    let a_pixels = texture(&harness);
    drop_file(&mut harness, &broken, egui::Modifiers::COMMAND);
    let error = shown_error(&harness).expect("an error is shown");
    assert!(error.contains("broken.exr"), "{error}");
    assert_eq!(texture(&harness).pixels, a_pixels.pixels, "A stays");
    assert!(harness.state().reference_frame().is_none());
    assert!(harness.query_by_label(STOP_COMPARING).is_none(), "not comparing");

    drop_file(&mut harness, &b, egui::Modifiers::COMMAND);
    assert_eq!(shown_error(&harness), None);
    assert!(harness.state().reference_frame().is_some(), "Ctrl+drop sets the reference");
    drop_file(&mut harness, &broken, egui::Modifiers::COMMAND);
    assert!(shown_error(&harness).is_some_and(|e| e.contains("broken.exr")));
    let kept = harness.state().reference_frame().expect("the previous reference stays");
    assert_eq!(kept.input, spectone::core::input::Input::file(b));
    assert_eq!(texture(&harness).pixels, a_pixels.pixels);
}

#[test]
fn a_reference_of_another_size_is_refused_naming_both_sizes() {
    let (a, _) = pair();
    let mut harness = viewer_on(&a);
    let a_pixels = texture(&harness);
    harness.state_mut().run_command(Command::CompareWith(PathBuf::from(SMALL)));
    settle(&mut harness);
    let error = shown_error(&harness).expect("refused");
    assert!(error.contains("the images differ in size: A is 8×4, B is 3×3"), "{error}");
    assert!(error.contains("small.exr") && error.contains("a.exr"), "{error}");
    assert!(harness.state().reference_frame().is_none());
    assert_eq!(texture(&harness).pixels, a_pixels.pixels);
}

/// A snapshot of the window with the changing timings masked: the status bar's and the
/// integration cost under the method.
fn snapshot(harness: &mut Harness<'_, SpectoneApp>, name: &str) {
    harness.remove_cursor();
    harness.run();
    if let Some(cost) = harness.query_by_label_contains("to integrate this image").map(|n| n.rect()) {
        harness.mask(egui::Rect::from_x_y_ranges(0.0..=270.0, cost.y_range())); // its width varies too
    }
    if let Some(rect) = harness.state().status_rect() {
        harness.mask(egui::Rect::from_min_max(egui::pos2(0.0, rect.min.y - 2.0), egui::pos2(SIZE[0], SIZE[1])));
    }
    harness.snapshot(name);
}

#[test]
fn snapshot_compare_wipe() {
    let (a, b) = pair();
    let mut harness = comparing(&a, &b);
    snapshot(&mut harness, "compare_wipe");
}

#[test]
fn snapshot_compare_difference() {
    let (a, b) = pair();
    let mut harness = comparing(&a, &b);
    press(&mut harness, egui::Key::D);
    snapshot(&mut harness, "compare_difference");
}

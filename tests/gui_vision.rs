//! The viewer's View ▸ See as (a colour-deficient observer, with the image, the chromaticity
//! plot and the inspector following) and its metamerism table for two pinned pixels, under
//! egui_kittest.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::metamers;
use common::viewer::{click_at, harness_of, hover, screen_point, settle, texture};

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::metamerism_panel::METAMERISM_HEADING;
use spectone::app::see_as::{entry, NORMAL, SEE_AS};
use spectone::app::state::ViewState;
use spectone::app::SpectoneApp;
use spectone::core::colour::dichromacy::{Deficiency, DichromacyModel};
use spectone::core::colour::vision::Vision;
use spectone::core::pipeline::{compute_xyz, XyzOptions};
use spectone::core::source::Source;
use spectone::core::spectral::scene::SeedScene;

fn open_see_as(harness: &mut Harness<'_, SpectoneApp>) {
    harness.get_by_label("View").click();
    harness.run();
    harness.get_by_label(SEE_AS).click();
    harness.run();
}

#[test]
fn see_as_a_deuteranope_changes_the_image_plot_and_inspector_and_back() {
    let mut harness = harness_of(|ctx| SpectoneApp::with_state(ctx, ViewState::default(), None).expect("worker"));
    let normal = texture(&harness);
    let (normal_before, _) = harness.state().chroma_histograms().expect("histograms");
    open_see_as(&mut harness);
    harness.get_by_label(entry(Deficiency::Deutan)).click();
    settle(&mut harness);
    assert_eq!(harness.state().view_state().vision, Some(Vision::dichromat(Deficiency::Deutan)));
    let deutan = texture(&harness);
    assert_ne!(normal.pixels, deutan.pixels, "the image changed");
    // The texture is the XYZ the core computes for a deuteranope, through the same display.
    let options = XyzOptions { vision: Some(Vision::dichromat(Deficiency::Deutan)), ..XyzOptions::default() };
    let seed = Source::Seed(SeedScene::new(512, 512).unwrap());
    let expected = compute_xyz(&seed, &options).unwrap();
    let frame_xyz = harness.state().frame_xyz().expect("a frame").clone();
    assert_eq!(frame_xyz.data(), expected.xyz.data());
    // The plot's histogram follows, and the panel says what it shows.
    let (deutan_before, _) = harness.state().chroma_histograms().expect("histograms");
    assert_ne!(normal_before.counts, deutan_before.counts);
    assert!(harness.query_all_by_label_contains("seen as deutan (dichromat, Brettel").count() >= 2);
    // The inspector reads the simulated XYZ: hovering shows it.
    let at = (256, 0);
    let point = screen_point(&harness, at);
    hover(&mut harness, point);
    harness.run();
    let p = frame_xyz.pixel(at.0, at.1).unwrap().map(f64::from);
    let shown = format!("{:.5}  {:.5}  {:.5}", p[0], p[1], p[2]);
    assert!(harness.query_by_label(&shown).is_some(), "the inspector shows the simulated XYZ {shown}");
    // Severity and model: a mild deuteranomaly and Viénot's plane.
    open_see_as(&mut harness);
    harness.get_by_label(DichromacyModel::Vienot1999.label()).click();
    settle(&mut harness);
    assert_eq!(harness.state().view_state().vision.map(|v| v.model), Some(DichromacyModel::Vienot1999));
    assert_ne!(texture(&harness).pixels, deutan.pixels);
    // Back to normal vision: the first image again.
    open_see_as(&mut harness);
    harness.get_by_label(NORMAL).click();
    settle(&mut harness);
    assert_eq!(harness.state().view_state().vision, None);
    assert_eq!(texture(&harness).pixels, normal.pixels);
}

#[test]
fn two_pinned_metamers_show_their_delta_e_under_each_light() {
    let dir = tempfile::tempdir().unwrap();
    let cube = metamers::write_cube(dir.path());
    let mut harness =
        harness_of(move |ctx| SpectoneApp::with_state(ctx, ViewState::default(), Some(cube)).expect("worker"));
    assert!(harness.query_by_label(METAMERISM_HEADING).is_some());
    assert!(harness.query_by_label_contains("pin two pixels").is_some());
    for at in [(0, 0), (1, 0)] {
        let point = screen_point(&harness, at);
        click_at(&mut harness, point);
        harness.run();
    }
    harness.run();
    assert!(harness.query_by_label_contains("x 0 y 0 against x 1 y 0").is_some());
    // The rows: the image's light (D65) first, a match there; A parts them (tests/metamerism.rs
    // checks the value against colour-science).
    assert!(harness.query_all_by_label("0.000").count() >= 2, "ΔE2000 and index 0 under D65");
    assert!(harness.query_all_by_label("4.752").count() >= 2, "ΔE2000 and index under A");
}

//! The viewer's metamerism view under egui_kittest: switched on for a reflectance cube (the
//! metameric pair of `common::metamers`), it shows the per-pixel ΔE2000 between the image under
//! D65 and under light B as the comparison's heat map, with the figures `spectone compare
//! --illuminant-a/-b` prints and the per-pixel values colour-science computes; for an emissive
//! image the switch is greyed out with the reason.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::metamers;
use common::viewer::{click_at, harness_of, hover, pixel, rendered_at, screen_point, settle};

use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use spectone::app::metamerism_view::{LIGHT_B_LIST, METAMERISM_VIEW};
use spectone::app::state::ViewState;
use spectone::app::SpectoneApp;
use spectone::core::compare::error_stats::short_figure;
use spectone::core::compare::heatmap::HeatScale;

/// The viewer on `file`.
fn viewer_on(file: std::path::PathBuf) -> Harness<'static, SpectoneApp> {
    harness_of(move |ctx| SpectoneApp::with_state(ctx, ViewState::default(), Some(file)).expect("worker starts"))
}

/// Clicks the widget `role` labelled `label`, scrolled into view.
fn click(harness: &mut Harness<'_, SpectoneApp>, role: Role, label: &str) {
    harness.get_by_role_and_label(role, label).scroll_to_me();
    harness.run();
    let at = harness.get_by_role_and_label(role, label).rect().center();
    click_at(harness, at);
    settle(harness);
}

/// A field of the one JSON object `spectone compare --json` prints.
fn json_field(out: &str, name: &str) -> f64 {
    let start = out.find(&format!("\"{name}\":")).unwrap_or_else(|| panic!("{name} in {out}")) + name.len() + 3;
    out[start..].split([',', '}']).next().unwrap().parse().unwrap()
}

#[test]
fn the_view_maps_each_pixel_s_delta_e_between_the_two_lights() {
    let dir = tempfile::tempdir().unwrap();
    let cube = metamers::write_cube(dir.path());
    let mut harness = viewer_on(cube.clone());
    assert!(harness.state().metamerism_map().is_none(), "off until switched on");
    click(&mut harness, Role::CheckBox, METAMERISM_VIEW);
    // Light B from the same list as the illuminant: A.
    click(&mut harness, Role::ComboBox, LIGHT_B_LIST);
    harness.get_by_label("a").click();
    settle(&mut harness);
    let map = harness.state().metamerism_map().expect("a map").clone();
    let values: Vec<f64> = map.map.values().iter().map(|v| f64::from(*v)).collect();
    assert_eq!(values.len(), 2);

    // What the command line prints for the same file and lights.
    let out = common::run_ok(&[
        "compare".as_ref(),
        cube.as_os_str(),
        cube.as_os_str(),
        "--illuminant-a".as_ref(),
        "d65".as_ref(),
        "--illuminant-b".as_ref(),
        "a".as_ref(),
        "--json".as_ref(),
    ]);
    for (name, ours) in [("mean", map.stats.mean), ("max", map.stats.max)] {
        assert!((ours - json_field(&out, name)).abs() < 1e-9, "{name}: viewer {ours}, CLI {out}");
    }

    // The window shows it: the legend, the status bar's figures, the heat colour of each pixel,
    // and the hovered pixel's value in the inspector.
    let title = "ΔE2000, d65 vs a (adapted, Bradford)";
    let legend = format!("{title}, 0 to {}", short_figure(map.stats.max));
    assert!(harness.query_by_label(&legend).is_some(), "the legend {legend}");
    let status = harness.get_by_label_contains("metamerism, ").value().unwrap();
    assert!(status.starts_with(&format!("metamerism, {title}: mean ")), "{status}");
    let scale = HeatScale::new(map.stats.max).unwrap();
    let rendered = harness.render().unwrap();
    for (col, value) in values.iter().enumerate() {
        let on_screen = rendered_at(&rendered, screen_point(&harness, (col, 0)));
        assert_eq!(on_screen, scale.colour(*value), "pixel {col}");
        assert_eq!(pixel(&map.texture, col, 0), on_screen);
    }
    let point = screen_point(&harness, (1, 0));
    hover(&mut harness, point);
    let line = format!("metamerism here: {} ({title})", short_figure(values[1]));
    assert!(harness.query_by_label(&line).is_some(), "the inspector shows {line}");

    // Each pixel against colour-science: its ΔE2000 between D65 and A adapted to D65 (Bradford).
    let Some(reference) = metamers::reference("a") else { return };
    let [grey, metamer] = reference[0].2;
    assert!(values[1] > 10.0 * values[0], "the metamer moves far more than the grey: {values:?}");
    for (ours, theirs) in values.iter().zip([grey, metamer]) {
        assert!((ours - theirs).abs() < 5e-3, "ours {ours}, colour-science {theirs}");
    }

    // Switched off, the image is back.
    click(&mut harness, Role::CheckBox, METAMERISM_VIEW);
    assert!(harness.state().metamerism_map().is_none());
    assert!(harness.query_by_label(&legend).is_none());
}

#[test]
fn an_emissive_image_greys_the_view_out_and_says_why() {
    let harness = viewer_on(common::sample("D65.exr"));
    let switch = harness.get_by_role_and_label(Role::CheckBox, METAMERISM_VIEW);
    assert!(switch.accesskit_node().is_disabled(), "no metamerism view of a radiance image");
    let why =
        "metamerism view: metamerism needs a reflectance image, but this is a radiance image (it emits its own light)";
    assert!(harness.query_by_label(why).is_some(), "the reason is shown");
    assert!(harness.state().metamerism_map().is_none());
}

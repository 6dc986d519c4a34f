//! The viewer's light and white controls under egui_kittest: picking an illuminant and an
//! adaptation for a reflective chart changes the texture to what the pipeline renders for those
//! settings (and a white patch stays neutral only with adaptation), the daylight entry has a CCT
//! field, and the eyedropper makes the clicked pixel of an emissive image white.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{click_at, harness_of, pixel, screen_point, settle, texture};

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::light_controls::{ADAPT_LIST, CCT_FIELD, EYEDROPPER, ILLUMINANT_LIST};
use spectone::app::state::ViewState;
use spectone::app::SpectoneApp;
use spectone::core::colour::adaptation::Cat;
use spectone::core::colour::white_balance::WhiteBalance;
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, Request};
use spectone::core::source::OpenOptions;
use spectone::core::spectral::illuminant::Illuminant;

/// The white patch of the ColorChecker (Ohta 1997, 6×4): column 0 of the bottom row.
const WHITE_PATCH: (usize, usize) = (0, 3);

fn harness_on_chart() -> Harness<'static, SpectoneApp> {
    let file = common::sample("Ohta1997.exr");
    harness_of(move |ctx| SpectoneApp::with_state(ctx, ViewState::default(), Some(file)).expect("worker starts"))
}

/// The centre of the widget `role` labelled `label`, scrolled into view.
fn reach(harness: &mut Harness<'_, SpectoneApp>, role: Role, label: &str) -> egui::Pos2 {
    harness.get_by_role_and_label(role, label).scroll_to_me();
    harness.run();
    harness.get_by_role_and_label(role, label).rect().center()
}

/// Opens the list `list` and picks its entry `entry`.
fn choose(harness: &mut Harness<'_, SpectoneApp>, list: &str, entry: &str) {
    let combo = reach(harness, Role::ComboBox, list);
    click_at(harness, combo);
    harness.get_by_label(entry).scroll_to_me();
    harness.run();
    harness.get_by_label(entry).click();
    settle(harness);
}

/// The texture the pipeline renders for the app's current settings, pixel `at`.
fn pipeline_pixel(harness: &Harness<'_, SpectoneApp>, at: (usize, usize)) -> [u8; 3] {
    let state = harness.state().view_state();
    let input = Input::File { path: common::sample("Ohta1997.exr"), options: OpenOptions::default() };
    let request =
        Request { input, xyz: state.xyz_options(), settings: state.display_settings(), exposure_from_file: true };
    let frame = Pipeline::new().texture(&request, [255, 0, 255]).unwrap();
    let (w, i) = (frame.image.width(), at.1 * frame.image.width() + at.0);
    assert!(i < w * frame.image.height());
    let b = &frame.image.bytes()[4 * i..4 * i + 3];
    [b[0], b[1], b[2]]
}

/// The spread max − min of a pixel's three codes.
fn spread(p: [u8; 3]) -> u8 {
    p.iter().max().unwrap() - p.iter().min().unwrap()
}

#[test]
fn an_illuminant_and_an_adaptation_picked_in_the_panel_reach_the_texture() {
    let mut harness = harness_on_chart();
    choose(&mut harness, ILLUMINANT_LIST, "f11");
    assert_eq!(harness.state().view_state().illuminant, "f11".parse::<Illuminant>().unwrap());
    assert_eq!(harness.state().view_state().adapt, Cat::Bradford, "Bradford is the default");
    let adapted = pixel(&texture(&harness), WHITE_PATCH.0, WHITE_PATCH.1);
    // The slider path is within one code of the pipeline's render of the same settings.
    let want = pipeline_pixel(&harness, WHITE_PATCH);
    assert!(adapted.iter().zip(want).all(|(a, w)| a.abs_diff(w) <= 1), "texture {adapted:?}, pipeline {want:?}");

    choose(&mut harness, ADAPT_LIST, "none");
    assert_eq!(harness.state().view_state().adapt, Cat::None);
    let plain = pixel(&texture(&harness), WHITE_PATCH.0, WHITE_PATCH.1);
    // F11 (about 4000 K) through the seed primaries (white E) tints the white patch warm unless
    // the eye adapts: the adapted patch is the more neutral by far.
    assert!(plain[0] > plain[2] && spread(plain) > 3 * spread(adapted).max(1), "none {plain:?}, bradford {adapted:?}");

    choose(&mut harness, ADAPT_LIST, "cat16");
    let cat16 = pixel(&texture(&harness), WHITE_PATCH.0, WHITE_PATCH.1);
    let want = pipeline_pixel(&harness, WHITE_PATCH);
    assert!(cat16.iter().zip(want).all(|(a, w)| a.abs_diff(w) <= 1), "texture {cat16:?}, pipeline {want:?}");
}

#[test]
fn daylight_at_a_cct_has_a_temperature_field() {
    let mut harness = harness_on_chart();
    assert!(harness.query_by_label(CCT_FIELD).is_none(), "no CCT field for a tabulated light");
    choose(&mut harness, ILLUMINANT_LIST, "daylight at CCT (d:K)");
    assert_eq!(harness.state().view_state().illuminant, Illuminant::daylight(6504.0).unwrap());
    harness.get_by_label(CCT_FIELD).set_value_accesskit(5000.0);
    settle(&mut harness);
    assert_eq!(harness.state().view_state().illuminant, Illuminant::daylight(5000.0).unwrap());
    let want = pipeline_pixel(&harness, (3, 1));
    let got = pixel(&texture(&harness), 3, 1);
    assert!(got.iter().zip(want).all(|(a, w)| a.abs_diff(w) <= 1), "texture {got:?}, pipeline {want:?}");
}

#[test]
fn the_eyedropper_makes_the_clicked_pixel_white() {
    let mut harness =
        harness_of(|ctx| SpectoneApp::with_state(ctx, ViewState::default(), None).expect("worker starts"));
    let at = (300, 400); // the seed scene: a dim orange-red
    let before = pixel(&texture(&harness), at.0, at.1);
    assert!(spread(before) > 20, "{before:?} is coloured");
    let button = reach(&mut harness, Role::Button, EYEDROPPER);
    click_at(&mut harness, button);
    let point = screen_point(&harness, at);
    click_at(&mut harness, point);
    settle(&mut harness);
    assert_eq!(harness.state().view_state().white_balance, Some(WhiteBalance::Pixels { from: at, to: at }));
    let after = pixel(&texture(&harness), at.0, at.1);
    assert!(spread(after) <= 2, "the picked pixel is neutral: {after:?} (was {before:?})");
    // The click picked the white instead of pinning the pixel, and the eyedropper is disarmed.
    let again = screen_point(&harness, (10, 10));
    click_at(&mut harness, again);
    settle(&mut harness);
    assert_eq!(harness.state().view_state().white_balance, Some(WhiteBalance::Pixels { from: at, to: at }));
    // Picked pixels belong to their image: opening another one forgets them.
    harness.get_by_label("Seed scene").click();
    settle(&mut harness);
    assert_eq!(harness.state().view_state().white_balance, None);
}

//! The viewer's light and white controls under egui_kittest: picking an illuminant and an
//! adaptation for a reflective chart changes the texture to what the pipeline renders for those
//! settings (and a white patch stays neutral only with adaptation), the daylight entry has a CCT
//! field, a CSV file lights the chart as the equal-energy light it tabulates (a bad one is refused
//! in the panel), and the eyedropper makes a pixel of an emissive image white, as typing its
//! chromaticity does.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{click_at, harness_of, pixel, screen_point, settle, texture};

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::light_controls::{
    ADAPT_LIST, CCT_FIELD, EYEDROPPER, FROM_FILE, ILLUMINANT_LIST, WHITE_BALANCE_LIST, XY_ENTRY, XY_FIELD,
};
use spectone::app::state::ViewState;
use spectone::app::{Command, SpectoneApp};
use spectone::core::colour::adaptation::Cat;
use spectone::core::colour::white_balance::{WhiteBalance, WhiteFrom};
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, Request, XyzOptions};
use spectone::core::source::OpenOptions;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;

/// The white patch of the ColorChecker (Ohta 1997, 6×4): column 0 of the bottom row.
const WHITE_PATCH: (usize, usize) = (0, 3);

fn harness_on_chart() -> Harness<'static, SpectoneApp> {
    let file = common::sample("Ohta1997.exr");
    harness_of(move |ctx| {
        SpectoneApp::with_state(ctx, ViewState::default(), Some(file))
            .expect("worker starts")
            .without_native_dialogs("tests type paths".into())
    })
}

/// Replaces the text of the field labelled `label` by `text` and moves the focus on (Tab).
fn type_into(harness: &mut Harness<'_, SpectoneApp>, label: &str, text: &str) {
    harness.get_by_label(label).focus();
    harness.run();
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run();
    harness.get_by_label(label).type_text(text);
    harness.run();
    harness.key_press(egui::Key::Tab);
    settle(harness);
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
    pipeline_pixel_under(harness, at, harness.state().view_state().illuminant.clone())
}

/// The same under another `illuminant`.
fn pipeline_pixel_under(harness: &Harness<'_, SpectoneApp>, at: (usize, usize), illuminant: Illuminant) -> [u8; 3] {
    let state = harness.state().view_state();
    let input = Input::File { path: common::sample("Ohta1997.exr"), options: OpenOptions::default() };
    let xyz = XyzOptions { illuminant, ..state.xyz_options() };
    let request = Request { input, xyz, settings: state.display_settings(), exposure_from_file: true };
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

#[test]
fn an_illuminant_from_a_csv_file_lights_the_chart_and_a_bad_file_is_refused_in_the_panel() {
    let dir = tempfile::tempdir().unwrap();
    let flat = dir.path().join("flat.csv");
    // 1 from 360 to 830 nm, linear between: the equal-energy light E over the observer's range.
    std::fs::write(&flat, "wavelength,value\n360,1\n830,1\n").unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "wavelength,value\n400,bright\n500,1\n").unwrap();
    let mut harness = harness_on_chart();
    let choose_file = |harness: &mut Harness<'_, SpectoneApp>, path: &std::path::Path| {
        choose(harness, ILLUMINANT_LIST, FROM_FILE);
        assert!(harness.query_by_label("Open an illuminant (wavelength,value CSV)").is_some(), "the typed-path window");
        harness.get_by_label("path").focus();
        harness.run();
        harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
        harness.run();
        harness.get_by_label("path").type_text(&path.display().to_string());
        harness.run();
        harness.get_by_role_and_label(Role::Button, "Open").click();
        settle(harness);
    };
    choose_file(&mut harness, &flat);
    assert_eq!(harness.state().view_state().illuminant, Illuminant::File(flat.clone()));
    for at in [WHITE_PATCH, (3, 1), (5, 0)] {
        let got = pixel(&texture(&harness), at.0, at.1);
        let want = pipeline_pixel_under(&harness, at, Illuminant::E);
        assert!(got.iter().zip(want).all(|(a, w)| a.abs_diff(w) <= 1), "{at:?}: file {got:?}, E {want:?}");
    }
    let lit = texture(&harness);

    choose_file(&mut harness, &bad);
    let error = harness.query_by_label_contains("bad.csv").and_then(|n| n.value()).unwrap_or_default();
    assert!(error.contains("bad.csv") && error.contains("line 2"), "the panel names the file and line: {error}");
    assert_eq!(harness.state().view_state().illuminant, Illuminant::File(flat), "the light stays");
    assert_eq!(texture(&harness).pixels, lit.pixels);
}

#[test]
fn a_typed_chromaticity_balances_as_the_pixel_of_that_colour_picked() {
    let mut harness =
        harness_of(|ctx| SpectoneApp::with_state(ctx, ViewState::default(), None).expect("worker starts"));
    // The chromaticity of a coloured pixel of the seed scene (one with a positive XYZ, which
    // has a chromaticity), as integrated: no white balance yet.
    let xyz_at = |harness: &Harness<'_, SpectoneApp>, at: (usize, usize)| {
        harness.state().frame_xyz().unwrap().pixel(at.0, at.1).unwrap().map(f64::from)
    };
    let at = [(300, 400), (200, 300), (100, 200), (400, 100)]
        .into_iter()
        .find(|at| xyz_at(&harness, *at).iter().all(|v| *v > 0.0) && spread(pixel(&texture(&harness), at.0, at.1)) > 20)
        .expect("a coloured pixel with a positive XYZ");
    let [x, y, z] = xyz_at(&harness, at);
    let before = texture(&harness);
    choose(&mut harness, WHITE_BALANCE_LIST, XY_ENTRY);
    // The entry starts at D65's white for the observer, to four decimals: (0.3127, 0.3290) (CIE
    // 015:2018 Table T.3).
    let Ok(WhiteFrom::Xy(d65)) = WhiteBalance::Illuminant(Illuminant::D65).for_observer(Observer::Cie1931) else {
        panic!("D65 has a white")
    };
    assert!((d65[0] - 0.3127).abs() < 5e-5 && (d65[1] - 0.3290).abs() < 5e-5, "{d65:?}");
    assert_eq!(harness.state().view_state().white_balance, Some(WhiteBalance::Xy([0.3127, 0.329])));
    assert_eq!(harness.get_by_label(XY_FIELD).value().as_deref(), Some("0.3127,0.329"));
    // In full (the adaptation divides by the white's cone responses, so a saturated white
    // rounded to a few decimals would move the colours of the most saturated pixels visibly).
    let typed = format!("{:?},{:?}", x / (x + y + z), y / (x + y + z));
    type_into(&mut harness, XY_FIELD, &typed);
    assert_eq!(harness.state().view_state().white_balance, Some(typed.parse::<WhiteBalance>().unwrap()));
    // The same image as that pixel picked with the eyedropper (the white from its XYZ).
    let got = texture(&harness);
    harness.state_mut().run_command(Command::PickWhite(at));
    settle(&mut harness);
    assert_eq!(harness.state().view_state().white_balance, Some(WhiteBalance::Pixels { from: at, to: at }));
    let differ =
        |a: &egui::ColorImage, b: &egui::ColorImage| a.pixels.iter().zip(&b.pixels).filter(|(p, q)| p != q).count();
    assert_eq!(differ(&got, &texture(&harness)), 0, "typed x,y and the picked pixel give one image");
    assert!(differ(&got, &before) > 0, "the white balance changed the image");

    // No chromaticity: refused with the reason, the white stays.
    choose(&mut harness, WHITE_BALANCE_LIST, XY_ENTRY);
    type_into(&mut harness, XY_FIELD, &typed);
    type_into(&mut harness, XY_FIELD, "0.7,0.4");
    assert!(harness.query_by_label_contains("the white (0.7, 0.4) is not a chromaticity").is_some());
    assert_eq!(harness.state().view_state().white_balance, Some(typed.parse::<WhiteBalance>().unwrap()));
}

//! The viewer opened with look options on its command line (issue 26): `spectone FILE --k …
//! --gamut …` sets each control for this run, shows what `spectone render` writes with the same
//! options (within 1 code: the texture takes the slider's f32 path), and does not save the look
//! unless a control is changed.
//!
//! The command line is parsed by `Cli::parse_from_args`, as `main.rs` does, and handed to the app
//! the way `main.rs` and `app::run` do; the controls are read through the window (accesskit).
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;
use common::viewer::{harness_of, settle, texture, MemoryStorage};

use std::path::{Path, PathBuf};

use egui::accesskit::{Role, Toggled};
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use spectone::app::controls::{AUTO_K_FOR_FILES, EXPOSURE_FIELD, K_AUTO_TEXT, K_FIELD, K_SLIDER};
use spectone::app::state::{GamutMode, ViewState};
use spectone::app::{SpectoneApp, STATE_KEY};
use spectone::cli::{Action, Cli, Viewer};
use spectone::core::colour::adaptation::Cat;
use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::look::KChoice;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::method::IntegrationMethod;

/// Every look option of `render`, each away from its default, for the 6×4 ColorChecker (a
/// binned reflectance image, so the illuminant and the method both matter).
const LOOK: [&str; 18] = [
    "--k",
    "0.5",
    "--exposure",
    "1",
    "--gamut",
    "oklch",
    "--primaries",
    "srgb",
    "--transfer",
    "srgb",
    "--observer",
    "1964",
    "--illuminant",
    "a",
    "--method",
    "midpoint",
    "--adapt",
    "cat16",
];

/// What `spectone ARGS…` asks the viewer to do (panics on a subcommand or a refusal).
fn viewer_of(args: &[&str]) -> Viewer {
    let cli = Cli::parse_from_args(std::iter::once("spectone").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("spectone {args:?} is refused: {e}"));
    match cli.into_action() {
        Action::Viewer(viewer) => viewer,
        Action::Subcommand(command) => panic!("spectone {args:?} runs {command:?}, not the viewer"),
    }
}

/// The viewer as `spectone ARGS…` opens it, over the saved state `saved`, settled.
fn open(saved: ViewState, args: &[&str]) -> Harness<'static, SpectoneApp> {
    let viewer = viewer_of(args);
    harness_of(move |ctx| {
        let app = SpectoneApp::with_state(ctx, saved, viewer.file).expect("worker starts");
        app.with_open_options(viewer.open).with_look(&viewer.look)
    })
}

/// A saved state with every look choice away from both the defaults and [`LOOK`].
fn saved_elsewhere() -> ViewState {
    ViewState {
        k: ToneK::new(0.3).unwrap(),
        auto_k_for_files: true,
        primaries: Primaries::Seed,
        transfer: Transfer::Linear,
        observer: Observer::Cie2015,
        illuminant: Illuminant::E,
        method: IntegrationMethod::Riemann5,
        ..ViewState::default()
    }
}

/// The text a combo box labelled `label` shows.
fn combo(harness: &Harness<'_, SpectoneApp>, label: &str) -> String {
    let node = harness.get_by_role_and_label(Role::ComboBox, label);
    node.value().unwrap_or_else(|| panic!("the {label} selector shows no value"))
}

fn toggled(harness: &Harness<'_, SpectoneApp>, label: &str) -> Option<Toggled> {
    harness.get_by_label(label).accesskit_node().toggled()
}

fn selected(harness: &Harness<'_, SpectoneApp>, label: &str) -> Option<bool> {
    harness.get_by_label(label).accesskit_node().toggled().map(|t| t == Toggled::True)
}

/// `spectone render ARGS… --force -o DIR/cli.png`, decoded to RGB8.
fn rendered(dir: &Path, args: &[&str]) -> image::RgbImage {
    let out = dir.join("cli.png");
    let mut all: Vec<&std::ffi::OsStr> = vec![std::ffi::OsStr::new("render")];
    all.extend(args.iter().map(std::ffi::OsStr::new));
    all.extend([std::ffi::OsStr::new("--force"), std::ffi::OsStr::new("-o"), out.as_os_str()]);
    common::run_ok(&all);
    image::open(&out).expect("render wrote a PNG").to_rgb8()
}

/// The largest difference in code values between the viewer's texture and `want`.
fn largest_difference(shown: &egui::ColorImage, want: &image::RgbImage) -> u8 {
    assert_eq!([want.width() as usize, want.height() as usize], shown.size, "same size");
    let pairs = shown.pixels.iter().zip(want.pixels());
    pairs.flat_map(|(s, w)| [s.r().abs_diff(w[0]), s.g().abs_diff(w[1]), s.b().abs_diff(w[2])]).max().unwrap_or(0)
}

#[test]
fn every_look_option_sets_its_control_and_the_image_is_what_render_writes() {
    let file = common::sample("Ohta1997.exr");
    let file_arg = file.to_str().expect("the repository path is UTF-8");
    let args: Vec<&str> = std::iter::once(file_arg).chain(LOOK).collect();
    let mut harness = open(saved_elsewhere(), &args);
    assert_eq!(common::viewer::shown_error(&harness), None);

    let field = harness.get_by_label(K_FIELD).value().expect("the k field has a value");
    assert_eq!(field.parse::<f64>().ok(), Some(0.5), "k field `{field}`");
    assert_eq!(toggled(&harness, AUTO_K_FOR_FILES), Some(Toggled::False), "a fixed k: files open at it");
    assert_eq!(toggled(&harness, "from file"), Some(Toggled::False), "--exposure replaces the file's");
    assert_eq!(harness.get_by_label(EXPOSURE_FIELD).value().as_deref(), Some("1.00 EV"));
    assert_eq!(selected(&harness, "mapping"), Some(true), "--gamut oklch: the toggle on mapping");
    assert_eq!(selected(&harness, "clamp"), Some(false));
    assert_eq!(combo(&harness, "strategy"), GamutStrategy::Oklch.to_string());
    assert_eq!(combo(&harness, "primaries"), Primaries::Srgb.to_string());
    assert_eq!(combo(&harness, "transfer"), Transfer::Srgb.to_string());
    assert_eq!(combo(&harness, "observer"), Observer::Cie1964.label());
    assert_eq!(combo(&harness, "illuminant"), Illuminant::A.to_string());
    assert_eq!(combo(&harness, "method"), IntegrationMethod::Midpoint.id());
    assert_eq!(combo(&harness, "adaptation"), Cat::Cat16.id());

    let dir = tempfile::tempdir().unwrap();
    let want = rendered(dir.path(), &args);
    let shown = texture(&harness);
    let mean = want.pixels().flat_map(|p| p.0).map(f64::from).sum::<f64>() / (3.0 * 24.0);
    assert!((30.0..225.0).contains(&mean), "a test image neither black nor washed out: mean code {mean:.1}");
    assert!(largest_difference(&shown, &want) <= 1, "viewer and `spectone render` differ by more than 1 code");

    // Each option counts: the saved look renders another image.
    let saved_look = rendered(dir.path(), &[file_arg, "--k", "0.3", "--observer", "2015", "--illuminant", "e"]);
    assert!(largest_difference(&shown, &saved_look) > 10, "the look on the command line was shown, not the saved one");

    // A control still works after the command line set it.
    harness.get_by_label("clamp").click();
    settle(&mut harness);
    assert_eq!(harness.state().view_state().gamut(), GamutStrategy::Clamp);
    let clamp_args: Vec<&str> = args.iter().map(|a| if *a == "oklch" { "clamp" } else { a }).collect();
    assert!(largest_difference(&texture(&harness), &rendered(dir.path(), &clamp_args)) <= 1);
}

#[test]
fn auto_k_and_its_key_open_the_seed_scene_as_render_shows_it() {
    let args = ["--k", "auto", "--key", "0.09", "--primaries", "srgb", "--transfer", "srgb"];
    // Saved: the defaults of what is not typed (which `render` takes), but a fixed k.
    let harness =
        open(ViewState { k: ToneK::new(0.3).unwrap(), auto_k_for_files: false, ..ViewState::default() }, &args);
    assert_eq!(harness.get_by_label(K_FIELD).value().as_deref(), Some(K_AUTO_TEXT), "even the seed at auto k");
    assert_eq!(toggled(&harness, AUTO_K_FOR_FILES), Some(Toggled::True));
    let dir = tempfile::tempdir().unwrap();
    let want = rendered(dir.path(), &args);
    let picked = harness.query_by_label_contains("auto picked k = ").and_then(|n| n.value());
    let d = largest_difference(&texture(&harness), &want);
    assert!(d <= 1, "viewer ({picked:?}) and `spectone render` differ by {d}");
    let half_key =
        rendered(dir.path(), &["--k", "auto", "--key", "0.045", "--primaries", "srgb", "--transfer", "srgb"]);
    assert!(largest_difference(&texture(&harness), &half_key) > 10, "--key is the viewer's key too");
}

/// What `eframe::App::save` stores now.
fn stored(harness: &mut Harness<'_, SpectoneApp>) -> ViewState {
    let mut storage = MemoryStorage::default();
    eframe::App::save(harness.state_mut(), &mut storage);
    eframe::get_value(&storage, STATE_KEY).expect("the state is saved")
}

#[test]
fn the_look_is_not_saved_but_a_control_the_user_changes_is() {
    let file = common::sample("Ohta1997.exr");
    let args: Vec<&str> = std::iter::once(file.to_str().unwrap()).chain(LOOK).collect();
    let saved = saved_elsewhere();
    let mut harness = open(saved.clone(), &args);
    let kept = stored(&mut harness);
    let recent = vec![PathBuf::from(&file)];
    assert_eq!(kept, ViewState { recent, last_folder: file.parent().map(Path::to_path_buf), ..saved.clone() });

    // The user moves k and picks another strategy: those two are saved, the rest is not.
    harness.get_by_label(K_SLIDER).set_value_accesskit(0.01);
    settle(&mut harness);
    harness.get_by_label("strategy").click();
    harness.run();
    harness.get_by_label(&GamutStrategy::Compress.to_string()).click();
    settle(&mut harness);
    let kept = stored(&mut harness);
    assert_eq!(kept.k, ToneK::new(0.01).unwrap());
    // Choice by choice: the strategy was picked, the toggle (on mapping by --gamut) was not.
    assert_eq!((kept.gamut_mode, kept.mapping), (GamutMode::Clamp, Some(GamutStrategy::Compress)));
    assert_eq!(kept.primaries, saved.primaries, "--primaries was for this run only");
    assert_eq!(kept.observer, saved.observer, "--observer was for this run only");
    assert_eq!(kept.illuminant, saved.illuminant);
    assert_eq!(kept.method, saved.method);
    assert_eq!((kept.exposure_from_file, kept.exposure), (saved.exposure_from_file, saved.exposure));
    assert_eq!(kept.auto_k_for_files, saved.auto_k_for_files);
}

#[test]
fn only_typed_options_are_taken_and_watch_and_compare_combine_with_them() {
    let none = viewer_of(&["x.exr"]).look;
    assert_eq!(none, Default::default(), "no option typed: the saved settings stand");
    // Typed at its default still counts: it overrides a saved choice.
    let clamp = viewer_of(&["x.exr", "--gamut", "clamp", "--k", "1"]).look;
    assert_eq!((clamp.gamut, clamp.k), (Some(GamutStrategy::Clamp), Some(KChoice::Fixed(ToneK::new(1.0).unwrap()))));
    assert_eq!(clamp.primaries, None);

    let watched = viewer_of(&["--watch", "frames", "--k", "0.5", "--observer", "1964"]);
    assert!(watched.watch.is_some());
    assert_eq!(
        (watched.look.k, watched.look.observer),
        (Some(KChoice::Fixed(ToneK::new(0.5).unwrap())), Some(Observer::Cie1964))
    );
    let compared = viewer_of(&["a.exr", "--compare", "b.exr", "--exposure", "-2"]);
    assert_eq!(compared.compare.as_deref(), Some(Path::new("b.exr")));
    assert_eq!(compared.look.exposure.map(|e| e.stops()), Some(-2.0));

    let refused = Cli::parse_from_args(["spectone", "x.exr", "--k", "0"]).map(|_| ()).unwrap_err().to_string();
    assert!(refused.contains("--k"), "{refused}");
}

#[test]
fn help_lists_the_look_options_under_the_viewers_usage() {
    let help = common::run_ok(&["--help"]);
    let heading = help.find("Look (sets the viewer's controls for this run").expect("the viewer's look heading");
    let section = &help[heading..];
    for flag in
        ["--k", "--exposure", "--gamut", "--primaries", "--transfer", "--observer", "--illuminant", "--method", "--key"]
    {
        assert!(section.contains(&format!("{flag} <")), "`spectone --help` lists {flag} under the look:\n{help}");
    }
    assert!(!section.contains("[default: "), "the viewer's look has no defaults (the saved settings):\n{section}");
    let render = common::run_ok(&["render", "--help"]);
    assert!(render.contains("\nLook:\n") && render.contains("[default: clamp]"), "{render}");
}

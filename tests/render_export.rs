//! `spectone render` writes its PNG or JPEG from XYZ straight to code values
//! (`Pipeline::encoded_image`, `export::export_encoded`), never holding the f32 display image
//! (issue 11 §2). These tests check that the files and the statistics are byte for byte what the
//! display-image path (`Pipeline::display_image`, `export::export_image`; the viewer's exports)
//! writes, on odd sizes, single rows, every gamut strategy and the samples.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use common::sample;
use std::path::{Path, PathBuf};

use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::colour::transfer::Transfer;
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, Request, XyzOptions};
use spectone::core::render::display::DisplaySettings;
use spectone::core::render::export::{
    export_encoded, export_image, file_depth, settings_metadata, BitDepth, ExportOptions,
};
use spectone::core::spectral::scene::SeedScene;

fn seed(width: usize, height: usize) -> Input {
    Input::Seed { size: SeedScene::new(width, height).unwrap() }
}

fn page(k: f64) -> DisplaySettings {
    DisplaySettings::seed_page(ToneK::new(k).unwrap())
}

/// The options `spectone render` writes with, at `bit_depth`.
fn options(settings: &DisplaySettings, input: &Input, bit_depth: BitDepth) -> ExportOptions {
    let xyz = XyzOptions::default();
    let metadata = settings_metadata(settings, xyz.observer, &xyz.illuminant, None, &input.name(), bit_depth);
    ExportOptions { bit_depth, jpeg_quality: 95, metadata, force: false }
}

/// The files of `input` written through the display image, as 8- and 16-bit PNG and JPEG.
fn by_display_image(input: &Input, settings: DisplaySettings, dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut pipeline = Pipeline::new();
    let request = Request { input: input.clone(), xyz: XyzOptions::default(), settings, exposure_from_file: false };
    let frame = pipeline.display_image(&request).unwrap();
    [("8.png", BitDepth::Eight), ("16.png", BitDepth::Sixteen), ("q.jpg", BitDepth::Eight)]
        .into_iter()
        .map(|(name, depth)| {
            let path = dir.join(format!("display-{name}"));
            export_image(&frame.image, &path, &options(&settings, input, depth)).unwrap();
            (path.clone(), std::fs::read(&path).unwrap())
        })
        .collect()
}

/// Writes `input` both ways and checks the files and the statistics are identical.
fn both_paths_write_the_same_files(input: Input, settings: DisplaySettings) {
    let dir = tempfile::tempdir().unwrap();
    let mut pipeline = Pipeline::new();
    let request = Request { input: input.clone(), xyz: XyzOptions::default(), settings, exposure_from_file: false };
    let old = pipeline.display_image(&request).unwrap();
    let expected = by_display_image(&input, settings, dir.path());
    for ((name, depth), (_, old_bytes)) in
        [("8.png", BitDepth::Eight), ("16.png", BitDepth::Sixteen), ("q.jpg", BitDepth::Eight)]
            .into_iter()
            .zip(expected)
    {
        let path = dir.path().join(format!("codes-{name}"));
        let options = options(&settings, &input, depth);
        let new = pipeline.encoded_image(&request, file_depth(&path, depth).unwrap()).unwrap();
        export_encoded(&new.image, &path, &options).unwrap();
        let what = format!("{input} {name}");
        assert!(std::fs::read(&path).unwrap() == old_bytes, "{what}: the files differ");
        assert_eq!(new.stats, old.stats, "{what}: the statistics differ");
    }
}

#[test]
fn code_values_from_xyz_write_the_seed_scene_as_the_display_image_does() {
    // 37×13 is no multiple of any split of the rows; 1×1 and 53×1 are single rows.
    for input in [seed(37, 13), seed(1, 1), seed(53, 1)] {
        both_paths_write_the_same_files(input, page(0.1));
    }
}

#[test]
fn code_values_from_xyz_write_the_samples_as_the_display_image_does() {
    // Out-of-gamut colours (a nonzero ΔE), every strategy, sRGB primaries and encoding.
    for gamut in GamutStrategy::ALL {
        let settings = DisplaySettings { gamut, primaries: Primaries::Srgb, transfer: Transfer::Srgb, ..page(4.0) };
        both_paths_write_the_same_files(Input::file(sample("cornell_box_31.exr")), settings);
        both_paths_write_the_same_files(
            Input::file(sample("Ohta1997.exr")),
            DisplaySettings { k: ToneK::new(0.5).unwrap(), ..settings },
        );
    }
    both_paths_write_the_same_files(Input::file(sample("Polarised.exr")), page(0.2));
}

#[test]
fn spectone_render_writes_what_the_display_image_path_writes() {
    let dir = tempfile::tempdir().unwrap();
    let cornell = sample("cornell_box_31.exr");
    let settings = DisplaySettings { gamut: GamutStrategy::Oklch, primaries: Primaries::Srgb, ..page(3.0) };
    // The command line opens a file to stream it; its name, in the metadata, is the same.
    let expected = by_display_image(&Input::file(&cornell), settings, dir.path());
    for ((path, bytes), depth) in expected.iter().zip(["8", "16", "8"]) {
        let out = dir.path().join(format!("render-{}", path.file_name().unwrap().to_str().unwrap()));
        let status = common::spectone_command()
            .args(["render".as_ref(), cornell.as_os_str(), "--k".as_ref(), "3".as_ref()])
            .args(["--gamut", "oklch", "--primaries", "srgb", "--bit-depth", depth, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        assert!(std::fs::read(&out).unwrap() == *bytes, "{}: not the display-image path's bytes", out.display());
    }
}

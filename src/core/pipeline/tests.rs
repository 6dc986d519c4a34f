//! The cache's behaviour, counted by [`PipelineStats`]: what reruns for which change.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use super::*;
use crate::core::colour::adaptation::Cat;
use crate::core::colour::gamut::GamutStrategy;
use crate::core::colour::tonemap::ToneK;
use crate::core::colour::transfer::Transfer;
use crate::core::render::display::EXPORT_INVALID;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::scene::SeedScene;

const MAGENTA: [u8; 3] = [255, 0, 255];

fn seed(width: usize, height: usize) -> Input {
    Input::Seed { size: SeedScene::new(width, height).unwrap() }
}

fn request(input: Input, k: f64) -> Request {
    Request {
        input,
        xyz: XyzOptions::default(),
        settings: DisplaySettings::seed_page(ToneK::new(k).unwrap()),
        exposure_from_file: true,
    }
}

/// A 1×1 emissive EXR with S0 = 1e-3 W·m⁻²·sr⁻¹·nm⁻¹ at 540 and 560 nm and `EV` = 3.
fn write_exr(path: &Path) {
    use exr::prelude::*;
    let band = |name: &str| AnyChannel::new(Text::from(name), FlatSamples::F32(vec![1e-3]));
    let mut attributes = LayerAttributes::default();
    attributes.other.insert(Text::from("EV"), AttributeValue::F32(3.0));
    let channels = AnyChannels::sort(SmallVec::from_vec(vec![band("S0.540,0nm"), band("S0.560,0nm")]));
    let layer = Layer::new((1, 1), attributes, Encoding::UNCOMPRESSED, channels);
    Image::from_layer(layer).write().to_file(path).unwrap();
}

#[test]
fn a_new_k_does_not_reintegrate() {
    let mut pipeline = Pipeline::new();
    let first = pipeline.texture(&request(seed(64, 32), 1.0), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().integrations, 1);
    assert!(first.before_display().is_some(), "the first frame opens and integrates");
    let dim = pipeline.texture(&request(seed(64, 32), 0.01), MAGENTA).unwrap();
    let expected =
        PipelineStats { opens: 1, integrations: 1, renders: 2, slider_caches: 1, ..PipelineStats::default() };
    assert_eq!(pipeline.stats(), expected);
    assert!(dim.stages.is_empty() && dim.before_display().is_none(), "{:?}", dim.stages);
    assert!(Arc::ptr_eq(&first.xyz, &dim.xyz));
    assert!(dim.skipped.iter().any(|s| s.starts_with("XYZ (cached")), "{:?}", dim.skipped);
    assert_ne!(first.image.bytes(), dim.image.bytes(), "k = 0.01 is darker");
    // The cached path gives what a fresh pipeline gives.
    let fresh = Pipeline::new().texture(&request(seed(64, 32), 0.01), MAGENTA).unwrap();
    assert_eq!(fresh.image, dim.image);
}

#[test]
fn a_new_observer_reintegrates() {
    let mut pipeline = Pipeline::new();
    let cie1931 = pipeline.texture(&request(seed(64, 32), 1.0), MAGENTA).unwrap();
    let mut later = request(seed(64, 32), 1.0);
    later.xyz.observer = Observer::Cie1964;
    let cie1964 = pipeline.texture(&later, MAGENTA).unwrap();
    assert_eq!(pipeline.stats().opens, 1, "the source is reused");
    assert_eq!(pipeline.stats().integrations, 2);
    assert!(!Arc::ptr_eq(&cie1931.xyz, &cie1964.xyz));
    assert_ne!(cie1931.xyz.xyz.data(), cie1964.xyz.xyz.data());
    assert!(cie1964.stages.iter().any(|s| s.stage.contains("CIE 1964")), "{:?}", cie1964.stages);
    // Back to 1931: integrated again (one XYZ is cached, not one per observer).
    pipeline.texture(&request(seed(64, 32), 1.0), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().integrations, 3);
}

#[test]
fn a_new_file_drops_everything() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ev.exr");
    write_exr(&path);
    let options = XyzOptions::default();
    let mut pipeline = Pipeline::new();
    pipeline.texture(&request(seed(16, 16), 1.0), MAGENTA).unwrap();
    pipeline.chromaticity(&seed(16, 16), &options, Primaries::Srgb).unwrap();
    pipeline.auto_k(&seed(16, 16), &options, 0.18, Exposure::NONE).unwrap();
    let before = pipeline.stats();
    assert_eq!((before.opens, before.integrations, before.histograms, before.auto_ks), (1, 1, 1, 1));

    let file = Input::file(&path);
    let frame = pipeline.texture(&request(file.clone(), 1.0), MAGENTA).unwrap();
    assert_eq!(pipeline.input(), Some(&file));
    assert_eq!((frame.image.width(), frame.image.height()), (1, 1));
    assert_eq!(frame.file_exposure.stops(), 3.0);
    assert_eq!(frame.settings.exposure.stops(), 3.0, "the request asked for the file's EV");
    pipeline.chromaticity(&file, &options, Primaries::Srgb).unwrap();
    pipeline.auto_k(&file, &options, 0.18, Exposure::NONE).unwrap();
    let after = pipeline.stats();
    assert_eq!((after.opens, after.integrations, after.histograms, after.auto_ks), (2, 2, 2, 2));
    // The seed is no longer cached either.
    pipeline.texture(&request(seed(16, 16), 1.0), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().opens, 3);
}

#[test]
fn new_open_options_reopen_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ev.exr");
    write_exr(&path);
    let mut pipeline = Pipeline::new();
    pipeline.xyz(&Input::file(&path), &XyzOptions::default()).unwrap();
    let options = crate::core::source::OpenOptions { max_memory: 1 << 30, ..Default::default() };
    pipeline.xyz(&Input::File { path, options }, &XyzOptions::default()).unwrap();
    assert_eq!((pipeline.stats().opens, pipeline.stats().integrations), (2, 2));
}

#[test]
fn a_failed_open_keeps_the_previous_image() {
    let mut pipeline = Pipeline::new();
    let shown = pipeline.texture(&request(seed(16, 8), 1.0), MAGENTA).unwrap();
    let missing = Input::file("/nonexistent/x.exr");
    let e = pipeline.texture(&request(missing, 1.0), MAGENTA).unwrap_err();
    assert!(matches!(e, PipelineError::Source(_)), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/x.exr"), "{e}");
    assert_eq!(pipeline.input(), Some(&seed(16, 8)));
    let again = pipeline.texture(&request(seed(16, 8), 0.1), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().opens, 2, "one good and one failed open, no third");
    assert_eq!(pipeline.stats().integrations, 1);
    assert!(Arc::ptr_eq(&shown.xyz, &again.xyz));
}

#[test]
fn histogram_and_auto_k_are_cached_per_key() {
    let input = seed(32, 16);
    let options = XyzOptions::default();
    let mut pipeline = Pipeline::new();
    let srgb = pipeline.chromaticity(&input, &options, Primaries::Srgb).unwrap();
    assert!(Arc::ptr_eq(&srgb, &pipeline.chromaticity(&input, &options, Primaries::Srgb).unwrap()));
    pipeline.chromaticity(&input, &options, Primaries::Seed).unwrap();
    assert_eq!(pipeline.stats().histograms, 2);

    let k = pipeline.auto_k(&input, &options, 0.18, Exposure::NONE).unwrap().k;
    // +1 EV doubles the light, so the k that keys the exposed image is half (no recomputation).
    let k_exposed = pipeline.auto_k(&input, &options, 0.18, Exposure::new(1.0).unwrap()).unwrap().k;
    assert!((k_exposed.get() - k.get() / 2.0).abs() < 1e-12 * k.get(), "{k} vs {k_exposed}");
    assert_eq!(pipeline.stats().auto_ks, 1);
    // Twice the key, twice the k.
    let k_bright = pipeline.auto_k(&input, &options, 0.36, Exposure::NONE).unwrap().k;
    assert!((k_bright.get() - 2.0 * k.get()).abs() < 1e-12 * k.get());
    assert_eq!(pipeline.stats().auto_ks, 2);
    assert_eq!(pipeline.stats().integrations, 1);
}

/// The largest difference between two RGBA8 buffers' codes.
fn largest_code_difference(a: &[u8], b: &[u8]) -> u8 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

#[test]
fn a_new_k_recomputes_only_the_histogram_after_gamut() {
    let input = seed(32, 16);
    let options = XyzOptions::default();
    let mut pipeline = Pipeline::new();
    let settings = |k: f64| DisplaySettings::seed_page(ToneK::new(k).unwrap());
    let before = pipeline.chromaticity(&input, &options, Primaries::Seed).unwrap();
    let after = pipeline.chromaticity_after_gamut(&input, &options, &settings(1.0)).unwrap();
    let again = pipeline.chromaticity_after_gamut(&input, &options, &settings(1.0)).unwrap();
    assert!(Arc::ptr_eq(&after, &again), "same settings: cached");
    // A new transfer changes no linear colour: still cached.
    let srgb_transfer = DisplaySettings { transfer: crate::core::colour::transfer::Transfer::Srgb, ..settings(1.0) };
    pipeline.chromaticity_after_gamut(&input, &options, &srgb_transfer).unwrap();
    assert_eq!(pipeline.stats().histograms_after_gamut, 1);
    // A new k: the after-gamut histogram again, the before one and XYZ not.
    let dim = pipeline.chromaticity_after_gamut(&input, &options, &settings(0.001)).unwrap();
    let still = pipeline.chromaticity(&input, &options, Primaries::Seed).unwrap();
    assert!(Arc::ptr_eq(&before, &still));
    let stats = pipeline.stats();
    assert_eq!((stats.histograms, stats.histograms_after_gamut, stats.integrations), (1, 2, 1));
    // Clamping brings every seed pixel (all on the locus, outside the triangle) inside it.
    assert_eq!(before.outside_share(), 1.0);
    assert_eq!((after.outside_share(), dim.outside_share()), (0.0, 0.0));
}

#[test]
fn the_last_histogram_after_gamut_stands_in_until_the_xyz_changes() {
    let input = seed(32, 16);
    let options = XyzOptions::default();
    let mut pipeline = Pipeline::new();
    assert!(pipeline.last_chromaticity_after_gamut().is_none(), "nothing computed yet");
    let settings = DisplaySettings::seed_page(ToneK::new(1.0).unwrap());
    let after = pipeline.chromaticity_after_gamut(&input, &options, &settings).unwrap();
    let stand_in = pipeline.last_chromaticity_after_gamut().unwrap();
    assert!(Arc::ptr_eq(&after, &stand_in));
    assert_eq!(pipeline.stats().histograms_after_gamut, 1, "reading the stand-in computes nothing");
    // A new observer integrates again: the old image's histogram must not stand in for it.
    let ten_degree = XyzOptions { observer: Observer::Cie1964, ..XyzOptions::default() };
    pipeline.xyz(&input, &ten_degree).unwrap();
    assert!(pipeline.last_chromaticity_after_gamut().is_none());
}

#[test]
fn the_texture_is_within_one_code_of_the_export() {
    // The texture takes the slider's f32 path, the export the staged f64 render (the reference):
    // every strategy but oklch agrees within 1 code (oklch's ΔEOK bound is tested in core::slider).
    let mut pipeline = Pipeline::new();
    for gamut in [GamutStrategy::Clamp, GamutStrategy::Desaturate, GamutStrategy::Compress] {
        for transfer in Transfer::ALL {
            let mut r = request(seed(40, 20), 0.01);
            r.settings.gamut = gamut;
            r.settings.transfer = transfer;
            let texture = pipeline.texture(&r, EXPORT_INVALID).unwrap();
            assert!(texture.display.stage.ends_with("(f32 slider path)"), "{}", texture.display.stage);
            let export = pipeline.display_image(&r).unwrap();
            let diff = largest_code_difference(&export.image.to_rgba8(EXPORT_INVALID), texture.image.bytes());
            assert!(diff <= 1, "{gamut} {transfer}: {diff} codes apart");
            assert!(export.stats.delta_e.count > 0, "the export path measures ΔE");
            assert_eq!(texture.stats.out_of_gamut.abs_diff(export.stats.out_of_gamut), 0, "{gamut} {transfer}");
        }
    }
    assert_eq!((pipeline.stats().integrations, pipeline.stats().slider_caches), (1, 1));
}

#[test]
fn a_k_beyond_f32_takes_the_exact_path() {
    // k·Y beyond 1e29 is not safe in f32: the texture is then the fused f64 path's, byte for byte.
    let mut pipeline = Pipeline::new();
    let r = request(seed(40, 20), 1e35);
    let texture = pipeline.texture(&r, EXPORT_INVALID).unwrap();
    assert!(!texture.display.stage.contains("f32"), "{}", texture.display.stage);
    let export = pipeline.display_image(&r).unwrap();
    assert_eq!(export.image.to_rgba8(EXPORT_INVALID), texture.image.bytes());
}

#[test]
fn the_slider_cache_is_kept_for_k_and_rebuilt_for_new_primaries_or_xyz() {
    let mut pipeline = Pipeline::new();
    let first = pipeline.texture(&request(seed(32, 16), 1.0), MAGENTA).unwrap();
    assert!(first.stages.iter().any(|s| s.stage.starts_with("slider cache")), "{:?}", first.stages);
    assert_eq!(pipeline.stats().slider_caches, 1);
    // A k move and a new gamut strategy or transfer reuse it; an export does not need it.
    let mut r = request(seed(32, 16), 0.01);
    let moved = pipeline.texture(&r, MAGENTA).unwrap();
    assert!(moved.stages.is_empty(), "{:?}", moved.stages);
    r.settings.gamut = GamutStrategy::Oklch;
    r.settings.transfer = Transfer::Srgb;
    pipeline.texture(&r, MAGENTA).unwrap();
    pipeline.display_image(&r).unwrap();
    assert_eq!(pipeline.stats().slider_caches, 1);
    // New primaries rebuild it; going back rebuilds it again (one cache is kept, not one per set).
    r.settings.primaries = Primaries::Srgb;
    let srgb = pipeline.texture(&r, MAGENTA).unwrap();
    assert!(srgb.stages.iter().any(|s| s.stage.contains(&format!("for {}", Primaries::Srgb))), "{:?}", srgb.stages);
    r.settings.primaries = Primaries::Seed;
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!(pipeline.stats().slider_caches, 3);
    // A new XYZ drops it with the XYZ.
    r.xyz.observer = Observer::Cie1964;
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().slider_caches), (2, 4));
    assert_eq!(pipeline.stats().renders, 7);
}

#[test]
fn cancelling_keeps_the_cache() {
    static CANCEL: AtomicBool = AtomicBool::new(false);
    let mut pipeline = Pipeline::with_progress(Box::new(|_| {
        if CANCEL.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }));
    pipeline.texture(&request(seed(8, 8), 1.0), MAGENTA).unwrap();
    CANCEL.store(true, Ordering::SeqCst);
    let e = pipeline.texture(&request(seed(9, 9), 1.0), MAGENTA).unwrap_err();
    assert!(matches!(e, PipelineError::Cancelled), "{e:?}");
    CANCEL.store(false, Ordering::SeqCst);
    assert_eq!(pipeline.input(), Some(&seed(8, 8)));
    pipeline.texture(&request(seed(8, 8), 0.5), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().integrations, 1);
}

#[test]
fn progress_names_each_stage_in_order() {
    let seen = Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = Arc::clone(&seen);
    let mut pipeline = Pipeline::with_progress(Box::new(move |p| {
        log.lock().unwrap().push(match p {
            Progress::Opening(input) => format!("open {input}"),
            Progress::Reading(_, f) => format!("read {f}"),
            Progress::Integrating(o) => format!("xyz {}", o.observer.label()),
            Progress::Displaying => "display".into(),
        });
        ControlFlow::Continue(())
    }));
    pipeline.texture(&request(seed(4, 2), 1.0), MAGENTA).unwrap();
    pipeline.texture(&request(seed(4, 2), 2.0), MAGENTA).unwrap();
    let seen = seen.lock().unwrap().clone();
    assert_eq!(seen, ["open seed scene 4x2", "xyz CIE 1931 2°", "display", "display"]);
}

#[test]
fn a_pipeline_with_another_ones_stages_renders_without_opening_or_integrating() {
    let mut pipeline = Pipeline::new();
    let shown = request(seed(64, 32), 0.5);
    let frame = pipeline.display_image(&shown).unwrap();
    let (source, exposure) = pipeline.source(&shown.input).unwrap();
    let mut again = Pipeline::with_stages(shown.input.clone(), source, exposure, shown.xyz.clone(), frame.xyz);
    let other_k = request(seed(64, 32), 0.01);
    let rendered = again.display_image(&other_k).unwrap();
    assert_eq!(again.stats(), PipelineStats { renders: 1, ..PipelineStats::default() });
    assert!(rendered.stages.is_empty(), "{:?}", rendered.stages);
    let fresh = Pipeline::new().display_image(&other_k).unwrap();
    assert_eq!(rendered.image.to_rgba8(MAGENTA), fresh.image.to_rgba8(MAGENTA));
    // Another input is opened as usual.
    again.display_image(&request(seed(8, 8), 0.01)).unwrap();
    assert_eq!(again.stats().opens, 1);
}

#[test]
fn a_slider_cache_over_its_limit_is_skipped_and_the_texture_is_the_staged_render() {
    // 64×32 = 2048 pixels: M·XYZ and Y are 4 f32 planes, 16 B a pixel, 32 KiB; one byte less
    // is too much for every strategy.
    let mut pipeline = Pipeline::new();
    pipeline.set_slider_cache_limit(2048 * 16 - 1);
    for gamut in GamutStrategy::ALL {
        for transfer in [Transfer::Linear, Transfer::Srgb] {
            for k in [0.001, 1.0, 100.0] {
                let mut r = request(seed(64, 32), k);
                (r.settings.gamut, r.settings.transfer) = (gamut, transfer);
                let texture = pipeline.texture(&r, MAGENTA).unwrap();
                let export = pipeline.display_image(&r).unwrap();
                assert_eq!(texture.image.bytes(), export.image.to_rgba8(MAGENTA), "{gamut} {transfer} k = {k}");
                let skipped = texture.slider_skipped.expect("skipped");
                // Per pixel: 16 B of planes, + 12 B held and 12 B of scratch for compress,
                // + 28 B held and 24 B of scratch for oklch.
                let per_pixel = match gamut {
                    GamutStrategy::Clamp | GamutStrategy::Desaturate => 16,
                    GamutStrategy::Compress => 40,
                    GamutStrategy::Oklch => 68,
                };
                assert_eq!((skipped.needed, skipped.limit, skipped.strategy), (2048 * per_pixel, 32767, gamut));
                assert!(texture.display.stage.contains("slider cache skipped"), "{}", texture.display.stage);
                assert!(texture.skipped.iter().any(|s| s.starts_with("slider cache skipped")), "{:?}", texture.skipped);
            }
        }
    }
    assert_eq!(pipeline.stats().slider_caches, 0, "no cache was built");
    assert_eq!(pipeline.stats().integrations, 1);
}

#[test]
fn a_strategy_whose_planes_do_not_fit_the_limit_drops_the_cache() {
    // Room for the base planes and compress's (40 B a pixel), not for oklch's (68 B).
    let mut pipeline = Pipeline::new();
    pipeline.set_slider_cache_limit(2048 * 40);
    let mut r = request(seed(64, 32), 1.0);
    let clamp = pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((clamp.slider_skipped, pipeline.stats().slider_caches), (None, 1));
    r.settings.gamut = GamutStrategy::Compress;
    assert_eq!(pipeline.texture(&r, MAGENTA).unwrap().slider_skipped, None);
    assert_eq!(pipeline.stats().slider_caches, 1, "compress's planes are added to the cache");
    r.settings.gamut = GamutStrategy::Oklch;
    let oklch = pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!(oklch.slider_skipped.map(|s| s.needed), Some(2048 * 68));
    assert_eq!(oklch.image.bytes(), pipeline.display_image(&r).unwrap().image.to_rgba8(MAGENTA));
    // The cache went with the skip: clamp builds it again.
    r.settings.gamut = GamutStrategy::Clamp;
    assert_eq!(pipeline.texture(&r, MAGENTA).unwrap().slider_skipped, None);
    assert_eq!(pipeline.stats().slider_caches, 2);
    // Lowering the limit below what is held drops it; the next frame is skipped.
    pipeline.set_slider_cache_limit(2048 * 16 - 1);
    assert!(pipeline.texture(&r, MAGENTA).unwrap().slider_skipped.is_some());
    assert_eq!(pipeline.stats().slider_caches, 2);
}

#[test]
fn a_new_dichromat_reruns_only_the_vision_step() {
    use crate::core::colour::vision::Vision;
    let mut pipeline = Pipeline::new();
    let with = |text: &str| {
        let mut r = request(seed(32, 16), 1.0);
        r.xyz.vision = Some(text.parse::<Vision>().unwrap());
        r
    };
    let deutan = pipeline.texture(&with("deutan"), MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().visions), (1, 1));
    assert!(deutan.stages.iter().any(|s| s.stage.contains("cone fundamentals")), "{:?}", deutan.stages);
    assert!(deutan.stages.iter().any(|s| s.stage.starts_with("seen as deutan")), "{:?}", deutan.stages);
    // Protan and tritan dichromats, and a tritan's severity, integrate with the same cones.
    for text in ["protan", "tritan", "tritan:0.4"] {
        let frame = pipeline.texture(&with(text), MAGENTA).unwrap();
        assert_ne!(frame.xyz.xyz.data(), deutan.xyz.xyz.data(), "{text}");
        assert!(!frame.stages.iter().any(|s| s.stage.contains("closed-form")), "{text}: {:?}", frame.stages);
    }
    assert_eq!((pipeline.stats().integrations, pipeline.stats().visions), (1, 4));
    // An anomalous L cone is another observer: integrated again.
    pipeline.texture(&with("protan:0.5"), MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().visions), (2, 5));
    // The same vision again, with another k: nothing reruns before display.
    let again = pipeline
        .texture(
            &Request { settings: DisplaySettings::seed_page(ToneK::new(0.5).unwrap()), ..with("protan:0.5") },
            MAGENTA,
        )
        .unwrap();
    assert!(again.stages.iter().all(|s| s.stage.starts_with("slider")), "{:?}", again.stages);
    assert_eq!((pipeline.stats().integrations, pipeline.stats().visions), (2, 5));
    // What the cache gives is what the uncached stages give.
    let fresh = compute_xyz(&SeedScene::new(32, 16).map(Source::Seed).unwrap(), &with("tritan").xyz).unwrap();
    let cached = pipeline.texture(&with("tritan"), MAGENTA).unwrap();
    assert_eq!(cached.xyz.xyz.data(), fresh.xyz.data());
    // Vision off: the normal observer, integrated again.
    pipeline.texture(&request(seed(32, 16), 1.0), MAGENTA).unwrap();
    assert_eq!(pipeline.stats().integrations, 4);
}

/// The name of [`reflectors_opened`], which each test's pipeline adopts.
fn reflectors() -> Input {
    Input::File { path: "reflectors.npy".into(), options: Default::default() }
}

fn reflective_request(illuminant: &str, cat: Cat, primaries: Primaries) -> Request {
    let mut r = request(reflectors(), 1.0);
    r.xyz.illuminant = illuminant.parse().unwrap();
    r.settings.primaries = primaries;
    r.settings.adaptation.cat = cat;
    r
}

#[test]
fn a_perfect_white_reflector_adapted_lands_at_the_primaries_white() {
    use crate::core::colour::colorspace::xyz_from_xy;
    for illuminant in ["a", "f11", "d:5000", "planck:2856", "led-b3", "d65"] {
        for cat in [Cat::VonKries, Cat::Bradford, Cat::Cat16] {
            for primaries in Primaries::ALL {
                let r = reflective_request(illuminant, cat, primaries);
                let mut pipeline = Pipeline::new();
                pipeline.adopt(r.input.clone(), reflectors_opened());
                let frame = pipeline.display_image(&r).unwrap();
                // The reflector's own Y (1 where the bands cover the observer's range) is kept.
                let y = frame.xyz.light_white.unwrap()[1];
                let white = xyz_from_xy(primaries.space().white_xy()).map(|v| v * y);
                let got = frame.xyz.xyz.data()[0].map(f64::from);
                for c in 0..3 {
                    assert!((got[c] - white[c]).abs() < 2e-6, "{illuminant} {cat} {primaries}: {got:?} vs {white:?}");
                }
                // Grey stays grey at half the luminance (adaptation is linear and keeps neutrals).
                let grey = frame.xyz.xyz.data()[1].map(f64::from);
                assert!((0..3).all(|c| (grey[c] - 0.5 * white[c]).abs() < 2e-6), "{illuminant} {cat}: {grey:?}");
                // And it shows as R = G = B.
                let rgb = frame.image.rgb()[0];
                assert!(
                    (rgb[0] - rgb[1]).abs() < 1e-6 && (rgb[1] - rgb[2]).abs() < 1e-6,
                    "{illuminant} {cat}: {rgb:?}"
                );
                assert!(frame.settings.adaptation.source_white.is_some());
            }
        }
    }
}

/// A 2×1 reflective cube, 5 nm bins over 380–780 nm: a perfect white reflector, and a 50 % grey.
fn reflectors_opened() -> Opened {
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::image::{Quantity, SpectralImage};
    let bins = Bins::uniform(380.0, 780.0, 5.0).unwrap();
    let n = bins.len();
    let data = [vec![1.0; n], vec![0.5; n]].concat();
    Opened {
        source: Source::Spectral(SpectralImage::new(2, 1, bins, Quantity::Reflectance, data).unwrap()),
        exposure: Exposure::NONE,
    }
}

#[test]
fn without_adaptation_a_white_under_a_is_orange() {
    let r = reflective_request("a", Cat::None, Primaries::Srgb);
    let mut pipeline = Pipeline::new();
    pipeline.adopt(r.input.clone(), reflectors_opened());
    let frame = pipeline.display_image(&r).unwrap();
    let rgb = frame.image.rgb()[0];
    assert!(rgb[0] > rgb[1] && rgb[1] > rgb[2], "{rgb:?}");
    assert!(frame.skipped.iter().any(|s| s == "chromatic adaptation (--adapt none)"), "{:?}", frame.skipped);
}

#[test]
fn a_new_adaptation_is_a_display_stage_and_a_new_illuminant_integrates_again() {
    let mut r = reflective_request("a", Cat::Bradford, Primaries::Seed);
    let mut pipeline = Pipeline::new();
    pipeline.adopt(r.input.clone(), reflectors_opened());
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().adaptations), (1, 1));
    // A new k reuses the adapted XYZ and its slider cache.
    r.settings.k = ToneK::new(0.5).unwrap();
    let moved = pipeline.texture(&r, MAGENTA).unwrap();
    assert!(moved.skipped.iter().any(|s| s == "chromatic adaptation (cached)"), "{:?}", moved.skipped);
    assert_eq!(
        (pipeline.stats().integrations, pipeline.stats().adaptations, pipeline.stats().slider_caches),
        (1, 1, 1)
    );
    // A new transform adapts again without integrating.
    r.settings.adaptation.cat = Cat::Cat16;
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().adaptations), (1, 2));
    // New primaries have another white: adapted again.
    r.settings.primaries = Primaries::Srgb;
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().adaptations), (1, 3));
    // A new illuminant integrates again (and adapts from its own white).
    r.xyz.illuminant = "f11".parse().unwrap();
    pipeline.texture(&r, MAGENTA).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().adaptations), (2, 4));
}

#[test]
fn an_emissive_image_adapts_only_with_a_white_balance() {
    use crate::core::colour::white_balance::WhiteFrom;
    let mut r = request(seed(8, 4), 1.0);
    let mut pipeline = Pipeline::new();
    let plain = pipeline.display_image(&r).unwrap();
    assert_eq!(pipeline.stats().adaptations, 0);
    assert!(plain.skipped.iter().any(|s| s.contains("no source white")), "{:?}", plain.skipped);
    // This pixel is white: afterwards it is the primaries' white (any scale).
    r.settings.adaptation.white_balance = Some(WhiteFrom::Pixels { from: (3, 2), to: (3, 2) });
    let balanced = pipeline.display_image(&r).unwrap();
    assert_eq!((pipeline.stats().integrations, pipeline.stats().adaptations), (1, 1));
    let p = balanced.xyz.xyz.pixel(3, 2).unwrap().map(f64::from);
    let white = crate::core::colour::colorspace::xyz_from_xy(Primaries::Seed.space().white_xy());
    for c in 0..3 {
        assert!((p[c] / p[1] - white[c]).abs() < 1e-5, "{p:?} vs {white:?}");
    }
    // A pixel outside the image is a typed error that names it.
    r.settings.adaptation.white_balance = Some(WhiteFrom::Pixels { from: (8, 0), to: (8, 0) });
    let e = pipeline.display_image(&r).unwrap_err();
    assert!(matches!(e, PipelineError::WhiteBalance(_)), "{e}");
    assert!(e.to_string().contains("outside the 8×4 image"), "{e}");
}

#[test]
fn an_xyz_frame_runs_no_display_pass_and_bins_the_pixels_it_is_given() {
    let mut pipeline = Pipeline::new();
    let mut r = request(seed(64, 32), 1.0);
    r.settings.exposure = Exposure::new(2.0).unwrap();
    let frame = pipeline.xyz_frame(&r).unwrap();
    assert_eq!(pipeline.stats().renders, 0, "no CPU display pass");
    assert!(frame.display.stage.contains("in the viewer's shader"), "{}", frame.display.stage);
    assert_eq!(frame.settings.exposure, Exposure::NONE, "resolved from the seed's (absent) EV");
    // A k change reuses the XYZ; the density of a quarter of the pixels is its own cache entry.
    r.settings.k = ToneK::new(4.0).unwrap();
    let again = pipeline.xyz_frame(&r).unwrap();
    assert!(Arc::ptr_eq(&frame.xyz, &again.xyz));
    let whole = pipeline.chromaticity_after_gamut(&r.input, &r.xyz, &again.settings).unwrap();
    let part = pipeline.chromaticity_after_gamut_of(&again.xyz.xyz.data()[..512], &again.settings);
    let first_rows = ChromaHistogram::after_gamut(&again.xyz.xyz.data()[..512], &again.settings);
    assert_eq!(part.counts, first_rows.counts, "the pixels given, not the image's");
    assert!(whole.with_chromaticity > part.with_chromaticity);
    assert_eq!(pipeline.stats().histograms_after_gamut, 2);
    pipeline.chromaticity_after_gamut_of(&again.xyz.xyz.data()[..512], &again.settings);
    assert_eq!((pipeline.stats().histograms_after_gamut, pipeline.stats().renders), (2, 0));
}

#![allow(clippy::unwrap_used)]
//! The display shader (`app::gpu`) against the f64 reference (`core::render::display`), rendered
//! offscreen through wgpu (lavapipe on machines without a GPU, as the snapshot tests) and read
//! back: within 1 code for every strategy × transfer × primaries (oklch too: the shader runs
//! the reference's CSS bisection), oklch also within ΔEOK 0.002 of it, on the seed scene, `cornell_box_31.exr` and 10⁵ random XYZ with Y = 0,
//! near-black, huge k·Y, negative lobes and non-finite values.

mod common;

use std::sync::Arc;

use eframe::wgpu;
use egui_kittest::Harness;
use spectone::app::gpu::display_pipeline::DisplayPipeline;
use spectone::app::gpu::image_view::{GpuImages, XyzView};
use spectone::app::gpu::offscreen;
use spectone::app::gpu::uniforms::{on_gpu, Look, Uniforms, GPU_K};
use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::gamut::{oklch_css, GamutStrategy};
use spectone::core::colour::oklab::OklabSpace;
use spectone::core::colour::tonemap::{auto_k, ToneK, DEFAULT_KEY};
use spectone::core::colour::transfer::Transfer;
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, XyzOptions};
use spectone::core::render::display::{render, trace_pixel, DisplaySettings};
use spectone::core::render::export::SEED_KS;
use spectone::core::render::tiling::placement::{Placement, ScreenRect};
use spectone::core::render::tiling::plan;
use spectone::core::render::tiling::xyz_pyramid::XyzPyramid;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::image::XyzImage;
use spectone::core::spectral::scene::SeedScene;

/// The shader's f32 oklch may differ from the f64 bisection by this much (issue 20; it measured 0.00075).
const OKLCH_TOLERANCE: f64 = 0.002;
const MARKER: [u8; 3] = [255, 0, 255];

/// The device and the two pipelines: codes into `Rgba8Unorm`, the linear colour into
/// `Rgba32Float`.
struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    codes: DisplayPipeline,
    linear: DisplayPipeline,
}

impl Gpu {
    fn new() -> Self {
        let state = egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            eframe::egui_wgpu::RendererOptions::PREDICTABLE,
        );
        let (device, queue) = (state.device.clone(), state.queue.clone());
        let codes = DisplayPipeline::new(&device, wgpu::TextureFormat::Rgba8Unorm);
        let linear = DisplayPipeline::new(&device, wgpu::TextureFormat::Rgba32Float);
        Self { device, queue, codes, linear }
    }

    /// The shader's RGBA8 codes of `xyz`.
    fn codes(&self, xyz: &XyzImage, s: &DisplaySettings) -> Vec<u8> {
        let look = Look { invalid: MARKER, zebra: None, linear_output: false };
        let uniforms = Uniforms::new(s, &look).unwrap();
        offscreen::render(&self.device, &self.queue, &self.codes, wgpu::TextureFormat::Rgba8Unorm, &uniforms, xyz)
            .unwrap()
    }

    /// The shader's mapped linear colour of every pixel (before the transfer).
    fn linear(&self, xyz: &XyzImage, s: &DisplaySettings) -> Vec<[f32; 4]> {
        let look = Look { invalid: MARKER, zebra: None, linear_output: true };
        let uniforms = Uniforms::new(s, &look).unwrap();
        let bytes = offscreen::render(
            &self.device,
            &self.queue,
            &self.linear,
            wgpu::TextureFormat::Rgba32Float,
            &uniforms,
            xyz,
        )
        .unwrap();
        let floats: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
        floats.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect()
    }
}

/// What one comparison found.
#[derive(Debug, Default)]
struct Agreement {
    /// Largest code difference over all pixels and channels (and where), but oklch's pixels
    /// whose search came within [`F32_TURN`] of turning.
    codes: (u8, usize),
    /// Largest code difference of those oklch pixels, and how many differ by more than 1.
    codes_at_turn: (u8, usize),
    /// Largest ΔEOK between the mapped linear colours (oklch only), and where.
    delta_eok: (f64, usize),
}

/// A ΔEOK this close to the threshold it is compared with may compare the other way in f32:
/// the shader's search then stops a bisection step away from the reference's, which near a
/// channel at 0 under the sRGB curve is a few codes (issue 20: 2 codes at a margin of 5e-8).
const F32_TURN: f64 = 1e-6;

/// What oklch is judged by beside its codes, which no transfer changes, so it is computed once
/// per primaries and k: the ΔEOK between the shader's and the bisection's mapped linear colour
/// of every finite pixel, and how near the bisection came to turning (`OklchMapping::margin`).
struct OklchJudged {
    /// Per pixel: `None` for a non-finite one, else the ΔEOK and the margin.
    pixels: Vec<Option<(f64, f64)>>,
}

impl OklchJudged {
    fn new(gpu: &Gpu, xyz: &XyzImage, s: &DisplaySettings) -> Self {
        let space = s.primaries.space();
        let oklab = OklabSpace::new(&space);
        let linear = gpu.linear(xyz, s);
        let pixels = xyz
            .data()
            .iter()
            .zip(&linear)
            .map(|(p, shader)| {
                let trace = trace_pixel(p.map(f64::from), s, &space);
                if trace.rgb_mapped[0].is_nan() {
                    return None;
                }
                let mapped = [0, 1, 2].map(|c| f64::from(shader[c]));
                let d = oklab.oklab_from_rgb(mapped).delta_eok(oklab.oklab_from_rgb(trace.rgb_mapped));
                Some((d, oklch_css(trace.rgb_linear, &oklab).margin))
            })
            .collect();
        Self { pixels }
    }
}

fn compare(gpu: &Gpu, xyz: &XyzImage, s: &DisplaySettings, oklch: Option<&OklchJudged>) -> Agreement {
    let shader = gpu.codes(xyz, s);
    let staged = render(xyz, s).0.to_rgba8(MARKER);
    let mut found = Agreement::default();
    for i in 0..xyz.data().len() {
        let diff = (0..4).map(|c| shader[4 * i + c].abs_diff(staged[4 * i + c])).max().unwrap();
        // Only oklch is judged on more than its codes.
        let judged = oklch.and_then(|o| o.pixels[i]);
        if judged.is_some_and(|(_, margin)| margin < F32_TURN) {
            found.codes_at_turn = (found.codes_at_turn.0.max(diff), found.codes_at_turn.1 + usize::from(diff > 1));
        } else if diff > found.codes.0 {
            found.codes = (diff, i);
        }
        let Some((d, _)) = judged else { continue };
        if d > found.delta_eok.0 {
            found.delta_eok = (d, i);
        }
    }
    found
}

/// Every primaries × strategy × transfer at `k` (oklch's ΔEOK once per primaries: the transfer
/// comes after it).
fn assert_agrees(gpu: &Gpu, xyz: &XyzImage, k: f64, what: &str) {
    for primaries in Primaries::ALL {
        for gamut in GamutStrategy::ALL {
            let base = DisplaySettings { primaries, gamut, ..DisplaySettings::seed_page(ToneK::new(k).unwrap()) };
            let oklch = (gamut == GamutStrategy::Oklch).then(|| OklchJudged::new(gpu, xyz, &base));
            for transfer in Transfer::ALL {
                let s = DisplaySettings { transfer, ..base };
                let found = compare(gpu, xyz, &s, oklch.as_ref());
                let at = |i: usize| xyz.data()[i];
                let what = format!(
                    "{what}, k = {k}, {primaries} {gamut} {transfer}: {found:?}, worst codes at {:?}, worst ΔEOK at {:?}",
                    at(found.codes.1),
                    at(found.delta_eok.1)
                );
                assert!(found.codes.0 <= 1, "{what}");
                assert!(found.delta_eok.0 <= OKLCH_TOLERANCE, "{what}");
            }
        }
    }
}

#[test]
fn seed_scene_at_the_seven_k() {
    let gpu = Gpu::new();
    let xyz = SeedScene::new(512, 64).unwrap().closed_form_xyz(Observer::Cie1931.cmf());
    for k in SEED_KS {
        assert_agrees(&gpu, &xyz, k, "seed scene");
    }
}

#[test]
fn cornell_box_at_auto_k_and_far_from_it() {
    let gpu = Gpu::new();
    let input = Input::file(common::sample("cornell_box_31.exr"));
    let stage = Pipeline::new().xyz(&input, &XyzOptions::default()).unwrap();
    let auto = auto_k(&stage.xyz, DEFAULT_KEY).unwrap().get();
    for k in [auto, auto * 1000.0, auto * 0.001] {
        assert_agrees(&gpu, &stage.xyz, k, "cornell_box_31.exr");
    }
}

/// A small deterministic generator (xorshift64*), so a failure names a reproducible pixel.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// 10⁵ XYZ: real light over eight decades, inside and outside the spectral locus, and in equal
/// shares Y = 0, near-black, huge Y, negative lobes and non-finite channels.
fn random_xyz(n: usize) -> Vec<[f32; 3]> {
    let mut r = Random(0x5eed_2026);
    (0..n)
        .map(|i| {
            let (x, z) = (r.between(-0.3, 1.2), r.between(-0.3, 1.2));
            let y = match i % 6 {
                0 | 1 => 10f64.powf(r.between(-4.0, 4.0)),
                2 => 0.0,
                3 => 10f64.powf(r.between(-38.0, -8.0)),
                4 => 10f64.powf(r.between(8.0, 37.0)),
                _ => -10f64.powf(r.between(-4.0, 4.0)) * r.next(),
            };
            let scale = if y == 0.0 { r.between(0.0, 2.0) } else { y.abs() * 1.5 };
            let mut p = [(x * scale) as f32, y as f32, (z * scale) as f32];
            if i % 97 == 0 {
                p[i % 3] = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][i / 97 % 3];
            }
            p
        })
        .collect()
}

#[test]
fn random_xyz_agree_at_every_k_the_shader_takes() {
    let gpu = Gpu::new();
    let xyz = XyzImage::new(500, 200, random_xyz(100_000)).unwrap();
    for k in [1.0, 1e-3, 1e4, 1e30] {
        assert_agrees(&gpu, &xyz, k, "random XYZ");
    }
}

#[test]
fn a_k_beyond_f32_is_left_to_the_cpu() {
    for k in [1e-38, 1e38, 1e300] {
        let s = DisplaySettings::seed_page(ToneK::new(k).unwrap());
        assert!(!on_gpu(&s) && !GPU_K.contains(&k), "k = {k}");
        assert!(Uniforms::new(&s, &Look { invalid: MARKER, zebra: None, linear_output: false }).is_none());
    }
    assert!(on_gpu(&DisplaySettings::seed_page(ToneK::new(*GPU_K.end()).unwrap())));
}

/// Whether oklch's search for `xyz` came within [`F32_TURN`] of turning (see `compare`).
fn at_turn(xyz: [f32; 3], s: &DisplaySettings) -> bool {
    let space = s.primaries.space();
    let trace = trace_pixel(xyz.map(f64::from), s, &space);
    s.gamut == GamutStrategy::Oklch && oklch_css(trace.rgb_linear, &OklabSpace::new(&space)).margin < F32_TURN
}

/// What the paint callback's window shows: the settings and the image's scale on screen.
#[derive(Clone, Copy)]
struct Shown {
    k: f64,
    gamut: GamutStrategy,
    scale: f64,
}

/// The paint callback of the image view (`XyzView`) drawing `pyramid` at `shown`'s scale from
/// the window's top-left corner, as `image_texture` draws it.
fn image_view(ui: &mut egui::Ui, pyramid: &Arc<XyzPyramid>, shown: Shown, settings: &DisplaySettings) {
    let view = ScreenRect { min: [0.0, 0.0], max: [200.0, 120.0] };
    let placement = Placement { min: [0.0, 0.0], scale: shown.scale, size: [200, 120] };
    let grid = pyramid.grid();
    let level = plan::level_for(grid, placement.scale);
    let seen = placement.visible(view).map(|v| plan::visible_tiles(grid, level, v)).unwrap_or_default();
    let draws = seen.into_iter().filter_map(|id| plan::draw(grid, &placement, id, view)).collect();
    let look = Look { invalid: MARKER, zebra: None, linear_output: false };
    let uniforms = Uniforms::new(settings, &look).unwrap();
    let callback = XyzView { pyramid: Arc::clone(pyramid), uniforms, draws };
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(200.0, 120.0));
    ui.painter().add(eframe::egui_wgpu::Callback::new_paint_callback(rect, callback));
}

/// The image view's paint callback in a kittest window at 1:1 (tiles of 64, so the view draws
/// several), as the viewer draws it: for every strategy and two k, the window's pixels are
/// `display::render`'s codes within 1 (but where oklch's search came within f32 rounding of
/// turning, [`at_turn`]); a settings change after the first frame uploads no tile.
/// Zoomed out to half (level 1) with no budget for tiles off screen, the level-0 tiles are freed.
#[test]
fn the_paint_callback_at_1_to_1_is_the_reference_and_a_k_change_uploads_nothing() {
    let state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    GpuImages::install(&state);
    let xyz = Arc::new(SeedScene::new(200, 120).unwrap().closed_form_xyz(Observer::Cie1931.cmf()));
    let pyramid = Arc::new(XyzPyramid::build(xyz.clone(), 64).unwrap());
    let settings = |shown: Shown| DisplaySettings {
        primaries: Primaries::Srgb,
        gamut: shown.gamut,
        transfer: Transfer::Srgb,
        ..DisplaySettings::seed_page(ToneK::new(shown.k).unwrap())
    };
    let first = Shown { k: 0.1, gamut: GamutStrategy::Clamp, scale: 1.0 };
    let mut harness = Harness::builder()
        .with_size(egui::vec2(200.0, 120.0))
        .with_pixels_per_point(1.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(state.clone()))
        .build_ui_state(|ui, shown: &mut Shown| image_view(ui, &pyramid, *shown, &settings(*shown)), first);
    let images =
        || state.renderer.read().callback_resources.get::<GpuImages>().map(|i| (i.uploads(), i.resident_bytes()));
    for gamut in GamutStrategy::ALL {
        for k in [0.1, 10.0] {
            let shown = Shown { k, gamut, scale: 1.0 };
            *harness.state_mut() = shown;
            harness.run();
            let shot = harness.render().unwrap();
            let want = render(&xyz, &settings(shown)).0.to_rgba8(MARKER);
            let worst = (shot.as_raw().chunks(4).zip(want.chunks(4)).enumerate())
                .filter(|&(i, _)| !at_turn(xyz.data()[i], &settings(shown)))
                .flat_map(|(_, (a, b))| a.iter().zip(b).map(|(a, b)| a.abs_diff(*b)))
                .max()
                .unwrap();
            assert!(worst <= 1, "{gamut}, k = {k}: the window differs from display::render by {worst} codes");
            let level_0 = 200 * 120 * 16;
            assert_eq!(images(), Some((8, level_0)), "{gamut}, k = {k}: the 4×2 tiles of 64 uploaded once");
        }
    }
    state.renderer.write().callback_resources.get_mut::<GpuImages>().unwrap().set_budget(0);
    *harness.state_mut() = Shown { scale: 0.5, ..first };
    harness.run();
    harness.render().unwrap();
    assert_eq!(images(), Some((10, 100 * 60 * 16)), "level 1's 2 tiles uploaded, level 0's freed");
}

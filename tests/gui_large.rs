//! The viewer on images larger than a GPU texture (wgpu refuses a side over its
//! `max_texture_dimension_2d`; egui under kittest allows 2048): 17000×600, 600×17000 and
//! 1×100000 XYZ OpenEXR files open through the whole app, fit, zoom, pan, and the pixel
//! inspector reads the pixel under the cursor, also on both sides of a tile border; the
//! rendered window shows there the texture's pixel of that column. A 20000×20000 image (1.6 GB
//! of RGBA8, 4.8 GB of XYZ) is shown by the viewer and the tiled texture from a source that
//! makes each tile's pixels on demand, so the test stays small; it checks the texture memory
//! the view holds at fit, at 1:1 and after panning across the image.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use std::path::{Path, PathBuf};
use std::sync::Arc;

use egui::{Color32, ColorImage, Pos2, Rect, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use spectone::app::image_texture::{ImageTexture, TEXTURE_BUDGET_BYTES};
use spectone::app::state::ViewState;
use spectone::app::tile_source::TileSource;
use spectone::app::viewer::{Marks, Viewer};
use spectone::app::{Command, SpectoneApp};
use spectone::core::colour::tonemap::ToneK;
use spectone::core::render::tiling::grid::{TileGrid, TileId, MAX_TILE_SIDE};

const SIZE: [f32; 2] = [1280.0, 800.0];

/// The three hues of 2048-column blocks (one tile wide at full resolution), XYZ.
const HUES: [[f32; 3]; 3] = [[0.6, 0.4, 0.1], [0.3, 0.6, 0.2], [0.3, 0.3, 0.9]];

/// The XYZ of pixel (`col`, `row`) of the test pattern: the hue of its 2048-column block
/// (2048-row block for a tall image), bright where col + row is odd, dark where even.
fn pattern(col: usize, row: usize, tall: bool) -> [f32; 3] {
    let block = if tall { row } else { col } / MAX_TILE_SIDE % 3;
    let bright = if (col + row) % 2 == 1 { 1.0 } else { 0.1 };
    HUES[block].map(|v| v * bright)
}

/// Writes the pattern as an XYZ OpenEXR (FLOAT, ZIP: a few distinct values compress well).
fn write_xyz(dir: &Path, width: usize, height: usize) -> PathBuf {
    use exr::prelude::*;
    let tall = height > width;
    let path = dir.join(format!("pattern_{width}x{height}.exr"));
    let plane = |c: usize| -> Vec<f32> {
        (0..height).flat_map(|row| (0..width).map(move |col| pattern(col, row, tall)[c])).collect()
    };
    let channel = |name: &str, c: usize| AnyChannel::new(Text::from(name), FlatSamples::F32(plane(c)));
    let channels = AnyChannels::sort(SmallVec::from_vec(vec![channel("X", 0), channel("Y", 1), channel("Z", 2)]));
    let encoding = Encoding { compression: Compression::ZIP16, ..Encoding::FAST_LOSSLESS };
    let layer = Layer::new((width, height), LayerAttributes::default(), encoding, channels);
    Image::from_layer(layer).write().to_file(&path).expect("write the test EXR");
    path
}

/// The app on `file`, at a fixed k (no second pass for auto k), settled on its first image.
fn open(file: PathBuf) -> Harness<'static, SpectoneApp> {
    let state = ViewState { k: ToneK::new(2.0).unwrap(), auto_k_for_files: false, ..ViewState::default() };
    let mut harness = Harness::builder()
        .with_size(SIZE)
        .with_accessibility_check(false)
        .with_max_steps(64)
        .wgpu()
        .build_eframe(move |cc| SpectoneApp::with_state(&cc.egui_ctx, state, Some(file)).expect("worker starts"));
    settle(&mut harness);
    harness
}

fn settle(harness: &mut Harness<'_, SpectoneApp>) {
    harness.run_steps(2);
    harness.state_mut().wait_for_worker();
    harness.run();
}

/// Where the window samples pixel (`col`, `row`), from where the image was drawn: the centre
/// of the screen pixel that holds the image pixel's centre (inside the image pixel when a pixel
/// spans more than one point; one point per pixel here).
fn sample_point(rect: Rect, size: [usize; 2], col: usize, row: usize) -> Pos2 {
    let scale = scale_of(rect, size);
    let at = |min: f32, i: usize| ((f64::from(min) + (i as f64 + 0.5) * scale).floor() + 0.5) as f32;
    Pos2::new(at(rect.min.x, col), at(rect.min.y, row))
}

/// Points per pixel of an image drawn at `rect`, from its long side (a 1-pixel-wide strip's
/// width is a difference of two close f32s).
fn scale_of(rect: Rect, size: [usize; 2]) -> f64 {
    if size[0] >= size[1] {
        f64::from(rect.width()) / size[0] as f64
    } else {
        f64::from(rect.height()) / size[1] as f64
    }
}

/// The screen point at the centre of pixel (`col`, `row`), from where the image was drawn.
fn centre(rect: Rect, size: [usize; 2], col: usize, row: usize) -> Pos2 {
    let scale = scale_of(rect, size);
    let at = |min: f32, i: usize| (f64::from(min) + (i as f64 + 0.5) * scale) as f32;
    Pos2::new(at(rect.min.x, col), at(rect.min.y, row))
}

/// The inspector's line for pixel (`col`, `row`).
fn named(col: usize, row: usize) -> String {
    format!("x {col}  y {row}")
}

/// Hovers `pos`; whether the inspector then shows `line`.
fn inspector_shows(harness: &mut Harness<'_, SpectoneApp>, pos: Pos2, line: &str) -> bool {
    harness.hover_at(pos);
    harness.run();
    harness.query_by_label(line).is_some()
}

/// Checks that the inspector under pixel (`col`, `row`) names it and shows its XYZ, and that
/// the window shows there the texture's colour of that pixel (zoomed in: 2 points a pixel or
/// more, so the sample point is inside the pixel whatever the fraction of the image's corner).
fn check_pixel(harness: &mut Harness<'_, SpectoneApp>, size: [usize; 2], col: usize, row: usize) {
    let rect = harness.state().image_rect().expect("the image is drawn");
    assert!(rect.width() / size[0] as f32 >= 2.0, "zoomed in enough: {rect:?}");
    let pos = sample_point(rect, size, col, row);
    assert!(inspector_shows(harness, pos, &named(col, row)), "inspector at {pos:?} names ({col}, {row})");
    let xyz = pattern(col, row, size[1] > size[0]).map(|v| format!("{v:.5}")).join("  ");
    assert!(harness.query_by_label(&xyz).is_some(), "inspector shows XYZ {xyz} of ({col}, {row})");
    harness.remove_cursor();
    harness.run();
    let shot = harness.render().expect("wgpu renders");
    let texel = harness.state().texture_pixels().expect("a frame").pixels[row * size[0] + col];
    let drawn = shot.get_pixel(pos.x as u32, pos.y as u32);
    let same = (0..3).all(|c| (i32::from(drawn[c]) - i32::from(texel.to_array()[c])).abs() <= 2);
    assert!(same, "pixel ({col}, {row}) drawn as {drawn:?} at {pos:?}, its texel is {texel:?}");
}

/// Texture memory allowed for a view of `view` points at one pixel per point: each texel of the
/// drawn level covers at least half a screen pixel, so at most (2·side + 2 tiles)² texels.
fn view_bound(view: Rect) -> usize {
    let side = |s: f32| 2 * s as usize + 2 * MAX_TILE_SIDE;
    side(view.width()) * side(view.height()) * 4
}

fn zoom_at(harness: &mut Harness<'_, SpectoneApp>, pos: Pos2, wheel_points: f32) {
    harness.hover_at(pos);
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: Vec2::new(0.0, wheel_points),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    harness.run();
}

fn drag(harness: &mut Harness<'_, SpectoneApp>, from: Pos2, by: Vec2) {
    harness.drag_at(from);
    harness.run_steps(1);
    for i in 1..=4 {
        harness.hover_at(from + by * (i as f32 / 4.0));
        harness.run_steps(1);
    }
    harness.drop_at(from + by);
    harness.run();
}

/// Opens a `width × height` pattern (one side over 8192, the other 600) and checks fit, 1:1,
/// zoom and pan, with the inspector and the window on both sides of the tile border at 8192.
fn wide_or_tall(width: usize, height: usize) {
    let dir = tempfile::tempdir().unwrap();
    let mut harness = open(write_xyz(dir.path(), width, height));
    let size = [width, height];
    let wide = width > height;
    let view = harness.state().view_rect().expect("the view is laid out");
    let rect = harness.state().image_rect().expect("the image is drawn");
    // Fitted: the long side fills the view, centred; a pixel in the last tile reads right.
    let (long, view_long) = if wide { (rect.width(), view.width()) } else { (rect.height(), view.height()) };
    assert!((long - view_long).abs() < 0.5, "fit: {rect:?} in {view:?}");
    assert!((rect.center() - view.center()).length() < 0.5, "centred: {rect:?} in {view:?}");
    let bytes = harness.state().texture_bytes();
    assert!(bytes <= view_bound(view), "fitted: {bytes} bytes");
    let last = (width - 3, height - 3);
    let pos = centre(rect, size, last.0, last.1);
    assert!(inspector_shows(&mut harness, pos, &named(last.0, last.1)), "fitted, at {pos:?}");

    // 1:1, centred: the tile border at 4·2048 = 8192 is 308 points from the centre.
    harness.state_mut().run_command(Command::ActualSize);
    harness.run();
    let bytes = harness.state().texture_bytes();
    assert!(bytes <= view_bound(view), "1:1: {bytes} bytes");
    let border = 4 * MAX_TILE_SIDE;
    let (before, after) = if wide { ((border - 1, 300), (border, 300)) } else { ((300, border - 1), (300, border)) };
    let rect = harness.state().image_rect().unwrap();
    assert!((rect.width() - width as f32).abs() < 0.5, "1:1: {rect:?}");

    // Zoom in around the border (e^(400·0.0025) = 2.7×): the pixel under the cursor stays.
    let anchor = centre(rect, size, after.0, after.1);
    assert!(inspector_shows(&mut harness, anchor, &named(after.0, after.1)), "1:1 at {anchor:?}");
    zoom_at(&mut harness, anchor, 400.0);
    let zoomed = harness.state().image_rect().unwrap();
    assert!(zoomed.width() > rect.width() * 2.0, "zoomed in: {rect:?} → {zoomed:?}");
    assert!(inspector_shows(&mut harness, anchor, &named(after.0, after.1)), "zoomed at {anchor:?}");
    check_pixel(&mut harness, size, before.0, before.1);
    check_pixel(&mut harness, size, after.0, after.1);

    // Pan: the image moves with the pointer, and the border pixels are still read and drawn right.
    let from = view.center() + Vec2::new(30.0, 30.0);
    drag(&mut harness, from, Vec2::new(100.0, 60.0));
    let panned = harness.state().image_rect().unwrap();
    assert!((panned.min - zoomed.min - Vec2::new(100.0, 60.0)).length() < 1.0, "{zoomed:?} → {panned:?}");
    check_pixel(&mut harness, size, before.0, before.1);
    check_pixel(&mut harness, size, after.0, after.1);
    let bytes = harness.state().texture_bytes();
    assert!(bytes <= view_bound(view), "panned: {bytes} bytes");
}

#[test]
fn a_17000_by_600_image_fits_zooms_pans_and_reads_the_right_pixel() {
    wide_or_tall(17000, 600);
}

#[test]
fn a_600_by_17000_image_fits_zooms_pans_and_reads_the_right_pixel() {
    wide_or_tall(600, 17000);
}

#[test]
fn a_1_by_100000_strip_opens_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let mut harness = open(write_xyz(dir.path(), 1, 100_000));
    harness.render().expect("wgpu renders every tile it was given");
    let (view, rect) = (harness.state().view_rect().unwrap(), harness.state().image_rect().unwrap());
    assert!((rect.height() - view.height()).abs() < 0.5, "fit: {rect:?} in {view:?}");
    for row in [0, 49_999, 99_999] {
        let pos = centre(rect, [1, 100_000], 0, row);
        assert!(inspector_shows(&mut harness, pos, &named(0, row)), "row {row} at {pos:?}");
    }
}

#[test]
fn a_512_image_is_one_texture_as_before_tiling() {
    let mut harness = Harness::builder()
        .with_size(SIZE)
        .with_accessibility_check(false)
        .wgpu()
        .build_eframe(|cc| SpectoneApp::with_state(&cc.egui_ctx, ViewState::default(), None).unwrap());
    settle(&mut harness);
    assert_eq!(harness.state().texture_bytes(), 512 * 512 * 4, "the seed scene is one 512² tile");
}

#[test]
fn snapshot_wide_17000_by_600() {
    let dir = tempfile::tempdir().unwrap();
    let mut harness = open(write_xyz(dir.path(), 17000, 600));
    harness.remove_cursor();
    harness.run();
    if let Some(rect) = harness.state().status_rect() {
        // Timings differ from run to run: mask the status bar; and the title, a temporary path.
        harness.mask(Rect::from_min_max(egui::pos2(0.0, rect.min.y - 2.0), egui::pos2(SIZE[0], SIZE[1])));
    }
    harness.mask(Rect::from_min_max(egui::pos2(120.0, 0.0), egui::pos2(SIZE[0], 24.0)));
    harness.snapshot("wide_17000x600");
}

/// A 20000×20000 image made tile by tile: pixel (x, y) of level L is the colour of full-
/// resolution pixel (x·2^L, y·2^L) of a pattern whose every pixel differs from its neighbours.
struct Synthetic {
    grid: TileGrid,
}

impl Synthetic {
    fn colour(x: usize, y: usize) -> Color32 {
        Color32::from_rgb((x % 251) as u8, (y % 241) as u8, ((x / 2048 + y / 2048) * 40 % 256) as u8)
    }
}

impl TileSource for Synthetic {
    fn grid(&self) -> &TileGrid {
        &self.grid
    }

    fn tile(&self, id: TileId) -> Arc<ColorImage> {
        let b = self.grid.tile_box(id);
        let step = 1 << id.level;
        let pixels = (0..b.size[1])
            .flat_map(|y| (0..b.size[0]).map(move |x| ((b.origin[0] + x) * step, (b.origin[1] + y) * step)))
            .map(|(x, y)| Self::colour(x, y))
            .collect();
        Arc::new(ColorImage::new(b.size, pixels))
    }
}

/// A bare viewer on a tiled texture, as the app's central panel draws it.
struct Huge {
    viewer: Viewer,
    texture: Option<Arc<ImageTexture>>,
    hovered: Option<(usize, usize)>,
}

const HUGE: [usize; 2] = [20000, 20000];

fn huge_harness() -> Harness<'static, Huge> {
    let mut harness = Harness::builder().with_size(SIZE).with_accessibility_check(false).wgpu().build_ui_state(
        |ui, s: &mut Huge| s.hovered = s.viewer.show(ui, s.texture.as_deref(), &Marks::default()).hovered,
        Huge { viewer: Viewer::default(), texture: None, hovered: None },
    );
    let texture = ImageTexture::new(&harness.ctx, "huge", 2048);
    texture.set(Arc::new(Synthetic { grid: TileGrid::new(HUGE, texture.tile_side()).unwrap() }));
    harness.state_mut().texture = Some(texture);
    harness.run();
    harness
}

fn huge_bytes(harness: &Harness<'_, Huge>) -> usize {
    harness.state().texture.as_ref().unwrap().texture_bytes()
}

/// Hovers the screen pixel holding (`col`, `row`) at 1:1 and checks the viewer reports it and
/// the window shows its colour.
fn check_huge_pixel(harness: &mut Harness<'_, Huge>, col: usize, row: usize) {
    let rect = harness.state().viewer.image_rect.unwrap();
    let pos = sample_point(rect, HUGE, col, row);
    harness.hover_at(pos);
    harness.run();
    assert_eq!(harness.state().hovered, Some((col, row)), "hovered at {pos:?}");
    harness.remove_cursor(); // the harness draws the pointer
    harness.run();
    let shot = harness.render().expect("wgpu renders");
    let drawn = shot.get_pixel(pos.x as u32, pos.y as u32);
    let want = Synthetic::colour(col, row).to_array();
    assert!((0..3).all(|c| drawn[c].abs_diff(want[c]) <= 1), "({col}, {row}) drawn {drawn:?}, is {want:?}");
}

#[test]
fn a_20000_square_holds_texture_for_the_view_not_the_image() {
    let mut harness = huge_harness();
    let view = harness.state().viewer.view_rect.unwrap();
    // Fitted in 800 points: 0.04 points a pixel → level ⌊log2 25⌋ = 4 = 1250², one tile.
    assert_eq!(huge_bytes(&harness), 1250 * 1250 * 4, "fitted: the 1250² overview only");

    // 1:1 at the centre: pixels 10000 ± 640 across, ± 400 down, tiles 4 and 5 of each: 2×2
    // full tiles of 2048², plus the overview not yet evicted (under budget).
    harness.state_mut().viewer.actual_size(view, HUGE, 1.0);
    harness.run();
    assert_eq!(huge_bytes(&harness), 4 * 2048 * 2048 * 4 + 1250 * 1250 * 4);
    // The tile border at 5·2048 = 10240, both sides; then zoomed in twice, so a pixel spans
    // 2 points and the sample point is inside it whatever the corner's fraction.
    let rect = harness.state().viewer.image_rect.unwrap();
    let anchor = sample_point(rect, HUGE, 10240, 10100);
    harness.state_mut().viewer.zoom_around(view, HUGE, anchor, 2.0);
    harness.run();
    for (col, row) in [(10239, 10100), (10240, 10100), (10239, 10239), (10240, 10240)] {
        check_huge_pixel(&mut harness, col, row);
    }

    // Pan across the whole image, a view at a time: what stays resident is bounded by the
    // budget plus what one view draws, far below the image's 1.6 GB.
    for _ in 0..30 {
        harness.state_mut().viewer.pan(view, HUGE, Vec2::new(-600.0, -590.0));
        harness.run();
        assert!(huge_bytes(&harness) <= TEXTURE_BUDGET_BYTES + 4 * 2048 * 2048 * 4, "{} bytes", huge_bytes(&harness));
    }
    let rect = harness.state().viewer.image_rect.unwrap();
    let centre = harness.state().viewer.pixel_at(view, HUGE, view.center()).expect("still over the image");
    assert!(centre.0 > 18000 && centre.1 > 18000, "panned to the far corner: {centre:?} ({rect:?})");
    check_huge_pixel(&mut harness, centre.0, centre.1);
}

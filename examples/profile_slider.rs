//! Runs one slider strategy's kernel in a loop, for a profiler: the criterion bench builds every
//! strategy's cache and the 4K scenes first, which swamps a whole-process profile.
//!
//!     cargo build --release --example profile_slider
//!     perf record -g target/release/examples/profile_slider oklch 2000
//!     perf report --no-children
//!
//! Arguments: the strategy (clamp, desaturate, compress, oklch; default clamp) and the number of
//! frames (default 1000), on the bench's scene (the seed scene at 512×512, k = 0.01, seed primaries).

use std::time::Instant;

use spectone::core::colour::colorspace::Primaries;
use spectone::core::colour::gamut::GamutStrategy;
use spectone::core::colour::tonemap::ToneK;
use spectone::core::render::display::{DisplaySettings, EXPORT_INVALID};
use spectone::core::render::slider::SliderImage;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::scene::SeedScene;

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "clamp".to_string());
    let gamut = GamutStrategy::ALL
        .into_iter()
        .find(|g| g.id() == name)
        .ok_or_else(|| format!("unknown strategy `{name}` (clamp, desaturate, compress or oklch)"))?;
    let frames: u32 = args.next().map_or(Ok(1000), |n| n.parse()).map_err(|e| format!("frame count: {e}"))?;
    let scene = SeedScene::new(512, 512).map_err(|e| e.to_string())?;
    let xyz = scene.closed_form_xyz(Observer::Cie1931.cmf());
    let k = ToneK::new(0.01).map_err(|e| e.to_string())?;
    let settings = DisplaySettings { gamut, ..DisplaySettings::seed_page(k) };
    let cache = SliderImage::new(&xyz, Primaries::Seed);
    let mut texture = vec![0u8; xyz.data().len() * 4];
    // The first frame builds the strategy's planes; the loop is the slider moves that follow.
    cache.render_rgba8_into(&xyz, &settings, EXPORT_INVALID, &mut texture);
    let started = Instant::now();
    for _ in 0..frames {
        cache.render_rgba8_into(&xyz, &settings, EXPORT_INVALID, &mut texture);
    }
    let each = started.elapsed().as_secs_f64() * 1e3 / f64::from(frames.max(1));
    println!("slider/{name}/512x512: {frames} frames, {each:.3} ms a frame");
    Ok(())
}

//! The worker's half of the metamerism view: the image on screen lit again by a second light B
//! in a pipeline of its own (which holds the same opened source, so nothing is read twice, and
//! keeps B's XYZ while a slider moves), and the per-pixel ΔE2000 between the two, B adapted to
//! the white of A's light (`core::compare::metamerism::lit_twice`, the path of `spectone compare
//! --illuminant-a/-b`), as the heat map a comparison draws ([`compare_job::difference`]).
//!
//! An image no light changes (radiance, colour, the seed scene) is refused with the reason; A's
//! frame still arrives.

use std::sync::Arc;
use std::time::Instant;

use thiserror::Error;

use super::compare_job::{self, Difference};
use crate::core::compare::metamerism::{lit_twice, metamerism_label, MetamerismError};
use crate::core::compare::{reflective, Metric};
use crate::core::pipeline::{Pipeline, PipelineError, Request, XyzOptions};
use crate::core::spectral::illuminant::Illuminant;

/// What the metamerism view asks of a job: the second light (the first is the image's own).
#[derive(Debug, Clone, PartialEq)]
pub struct MetamerismRequest {
    /// Light B.
    pub light_b: Illuminant,
}

/// Why the view has no map (the image itself is shown).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MetamerismRefused {
    /// The image is no reflectance, or a light has no spectrum.
    #[error("no metamerism view")]
    Map(#[from] MetamerismError),
    /// The image could not be integrated under light B.
    #[error("lighting the image by {light}")]
    Pipeline {
        /// Light B.
        light: Illuminant,
        /// What failed.
        source: PipelineError,
    },
}

/// The map of `request`'s image under its illuminant (from `a`, the window's pipeline, cached)
/// against light B (from `lit_b`, seeded with `a`'s source when it holds another), in tiles of
/// `tile_side`.
pub fn process(
    asked: &MetamerismRequest,
    request: &Request,
    (a, lit_b): (&mut Pipeline, &mut Pipeline),
    tile_side: usize,
) -> Result<Difference, Arc<MetamerismRefused>> {
    let started = Instant::now();
    let input = &request.input;
    let lighting = |source| Arc::new(MetamerismRefused::Pipeline { light: asked.light_b.clone(), source });
    let (source, exposure) = a.source(input).map_err(lighting)?;
    reflective(&source).map_err(|e| Arc::new(MetamerismRefused::Map(e.into())))?;
    let xyz_a = a.xyz(input, &request.xyz).map_err(lighting)?;
    let holds_it = lit_b.input() == Some(input) && lit_b.source(input).is_ok_and(|(s, _)| Arc::ptr_eq(&s, &source));
    if !holds_it {
        let (options, xyz) = (request.xyz.clone(), Arc::clone(&xyz_a));
        *lit_b = Pipeline::with_stages(input.clone(), Arc::clone(&source), exposure, options, xyz);
    }
    let options_b = XyzOptions { illuminant: asked.light_b.clone(), ..request.xyz.clone() };
    let xyz_b = lit_b.xyz(input, &options_b).map_err(lighting)?;
    let light_a = &request.xyz.illuminant;
    let cmf = request.xyz.observer.cmf();
    let map = lit_twice(&source, cmf, (&xyz_a.xyz, light_a), (&xyz_b.xyz, &asked.light_b))
        .map_err(|e| Arc::new(MetamerismRefused::Map(e)))?;
    let title = metamerism_label(light_a, &asked.light_b);
    Ok(compare_job::difference(Metric::De2000, title, map, started, tile_side))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::core::colour::tonemap::ToneK;
    use crate::core::input::Input;
    use crate::core::readable::CauseChain;
    use crate::core::render::display::DisplaySettings;
    use crate::core::spectral::scene::SeedScene;

    /// A 2×1 reflectance EXR (bands `T.<nm>`) at `dir/paint.exr`.
    fn reflective_exr(dir: &std::path::Path) -> Input {
        use exr::prelude::*;
        let path = dir.join("paint.exr");
        let band = |nm: u32, v: [f32; 2]| {
            AnyChannel::new(Text::from(format!("T.{nm},0nm").as_str()), FlatSamples::F32(v.to_vec()))
        };
        let bands = (0..7).map(|i| band(400 + 50 * i, [0.5, 0.1 + 0.1 * i as f32])).collect();
        let layer = Layer::new((2, 1), LayerAttributes::default(), Encoding::UNCOMPRESSED, AnyChannels::sort(bands));
        Image::from_layer(layer).write().to_file(&path).unwrap();
        Input::file(path)
    }

    #[test]
    fn light_b_integrates_once_and_a_new_k_integrates_neither_light() {
        let dir = tempfile::tempdir().unwrap();
        let settings = |k| DisplaySettings::seed_page(ToneK::new(k).unwrap());
        let input = reflective_exr(dir.path());
        let request = Request { input, xyz: XyzOptions::default(), settings: settings(1.0), exposure_from_file: true };
        let (mut a, mut b) = (Pipeline::new(), Pipeline::new());
        let f11 = MetamerismRequest { light_b: "f11".parse().unwrap() };
        let first = process(&f11, &request, (&mut a, &mut b), 64).unwrap();
        assert_eq!(first.title, "ΔE2000, d65 vs f11 (adapted, Bradford)");
        assert!(first.map.values()[1] > first.map.values()[0], "the sloped paint moves more than the grey");
        let again = Request { settings: settings(0.1), ..request.clone() };
        let second = process(&f11, &again, (&mut a, &mut b), 64).unwrap();
        assert_eq!(first.map.values(), second.map.values());
        assert_eq!((a.stats().opens, a.stats().integrations, b.stats().opens, b.stats().integrations), (1, 1, 0, 1));
        let lamp = MetamerismRequest { light_b: Illuminant::A };
        process(&lamp, &again, (&mut a, &mut b), 64).unwrap();
        assert_eq!((a.stats().integrations, b.stats().integrations), (1, 2), "a new light B integrates B only");
    }

    #[test]
    fn an_emissive_image_is_refused_naming_what_it_is() {
        let input = Input::Seed { size: SeedScene::new(4, 4).unwrap() };
        let settings = DisplaySettings::seed_page(ToneK::new(1.0).unwrap());
        let request = Request { input, xyz: XyzOptions::default(), settings, exposure_from_file: true };
        let asked = MetamerismRequest { light_b: Illuminant::A };
        let (mut a, mut b) = (Pipeline::new(), Pipeline::new());
        let refused = process(&asked, &request, (&mut a, &mut b), 64).unwrap_err();
        assert_eq!(
            CauseChain(&*refused).to_string(),
            "no metamerism view: metamerism needs a reflectance image, but this is the seed scene (emissive)"
        );
        assert_eq!((a.stats().integrations, b.stats().integrations), (0, 0), "refused before integrating");
    }
}

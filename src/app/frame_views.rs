//! What the window derives from the frame on screen besides its texture: the out-of-gamut
//! zebra, the region's figures, the band picture and the polarisation map. Each is a [`Derived`] slot (whole-image
//! work, computed off the UI thread, each key once) and, for pictures, a tiled texture (any
//! size) set when a new one arrives; the picture's halvings are made on the same thread.

use std::sync::Arc;
use std::time::Duration;

use egui::ColorImage;

use super::band_view::{self, BandImage, BandView};
use super::derived::Derived;
use super::gamut_overlay;
use super::image_texture::ImageTexture;
use super::polarisation_view::{self, PolarisationImage, PolarisationView, PolarisationViewError};
use super::region::RegionReport;
use super::tile_source::{ImagePyramid, TileSource};
use super::viewer::PixelRect;
use super::worker::Frame;
use crate::core::render::display::DisplaySettings;

/// What the user asked to see derived from the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wanted {
    /// The out-of-gamut zebra.
    pub zebra: bool,
    /// The region's figures.
    pub region: Option<PixelRect>,
    /// The band view.
    pub band: BandView,
    /// The polarisation view (its band is the band view's).
    pub polarisation: PolarisationView,
}

/// A band view's legend facts and its picture (moved out of the facts' `image`).
type BandPicture = (BandImage, Arc<ImagePyramid>);

/// A polarisation map's facts and its picture, or why there is none.
type PolarisationPicture = Result<(PolarisationImage, Arc<ImagePyramid>), PolarisationViewError>;

/// The derived slots and their textures.
pub struct FrameViews {
    /// Per (XYZ, display settings); `None` for an empty image.
    zebra: Derived<(usize, DisplaySettings), Option<Arc<ImagePyramid>>>,
    zebra_texture: Arc<ImageTexture>,
    /// Per (XYZ, rectangle).
    region: Derived<(usize, PixelRect), Option<RegionReport>>,
    /// Per (source, band view).
    band: Derived<(usize, BandView), Option<BandPicture>>,
    band_texture: Arc<ImageTexture>,
    /// Per (source, view, band).
    polarisation: Derived<(usize, PolarisationView, usize), PolarisationPicture>,
    polarisation_texture: Arc<ImageTexture>,
    wanted: Option<Wanted>,
}

impl FrameViews {
    /// Nothing asked yet; pictures in tiles of at most `max_texture_side`.
    pub fn new(ctx: &egui::Context, max_texture_side: usize) -> Self {
        Self {
            zebra: Derived::new(ctx.clone()),
            zebra_texture: ImageTexture::new(ctx, "zebra", max_texture_side),
            region: Derived::new(ctx.clone()),
            band: Derived::new(ctx.clone()),
            band_texture: ImageTexture::new(ctx, "band", max_texture_side),
            polarisation: Derived::new(ctx.clone()),
            polarisation_texture: ImageTexture::new(ctx, "polarisation", max_texture_side),
            wanted: None,
        }
    }

    /// Asks for what `wanted` switches on for `frame` (a key already asked for is not redone).
    pub fn want(&mut self, frame: Option<&Frame>, wanted: Wanted) {
        self.wanted = Some(wanted);
        match frame.filter(|_| wanted.zebra) {
            Some(f) => {
                let (xyz, settings) = (Arc::clone(&f.xyz), f.settings);
                let key = (Arc::as_ptr(&xyz) as usize, settings);
                let side = self.zebra_texture.tile_side();
                self.zebra.want(key, move || pyramid(gamut_overlay::zebra(&xyz.xyz, &settings), side));
            }
            None => {
                self.zebra.clear();
                self.zebra_texture.clear(); // switched off: its textures go too
            }
        }
        match (frame, wanted.region) {
            (Some(f), Some(rect)) => {
                let (source, xyz) = (Arc::clone(&f.source), Arc::clone(&f.xyz));
                let key = (Arc::as_ptr(&xyz) as usize, rect);
                self.region.want(key, move || RegionReport::compute(&source, &xyz.xyz, rect));
            }
            _ => self.region.clear(),
        }
        let view = wanted.band;
        match frame.filter(|f| view.on && f.source.cube().is_some()) {
            Some(f) => {
                let source = Arc::clone(&f.source);
                let key = (Arc::as_ptr(&source) as usize, view);
                let side = self.band_texture.tile_side();
                self.band.want(key, move || {
                    let mut band = source.cube().and_then(|c| band_view::render(c, view))?;
                    let picture = pyramid(std::mem::take(&mut band.image), side)?;
                    Some((band, picture))
                });
            }
            None => {
                self.band.clear();
                self.band_texture.clear();
            }
        }
        self.want_polarisation(frame, wanted.polarisation, view.band);
    }

    /// Asks for the polarisation map `polarisation` of `frame` at the band view's `band`.
    fn want_polarisation(&mut self, frame: Option<&Frame>, polarisation: PolarisationView, band: usize) {
        match frame.filter(|f| polarisation.on && f.source.cube().is_some()) {
            Some(f) => {
                let source = Arc::clone(&f.source);
                let key = (Arc::as_ptr(&source) as usize, polarisation, band);
                let side = self.polarisation_texture.tile_side();
                self.polarisation.want(key, move || {
                    let s0 = source.cube().ok_or(PolarisationViewError::NoBands)?;
                    let mut map = polarisation_view::render(s0, polarisation, band)?;
                    let picture = pyramid(std::mem::take(&mut map.image), side).ok_or(PolarisationViewError::Empty)?;
                    Ok((map, picture))
                });
            }
            None => {
                self.polarisation.clear();
                self.polarisation_texture.clear();
            }
        }
    }

    /// Takes what arrived and uploads new pictures.
    pub fn poll(&mut self) {
        let zebra = self.zebra.poll();
        self.region.poll();
        let band = self.band.poll();
        let polarisation = self.polarisation.poll();
        self.upload(zebra, band, polarisation);
    }

    /// Waits for everything asked for (tests).
    pub fn wait(&mut self, timeout: Duration) {
        let zebra = self.zebra.wait(timeout);
        self.region.wait(timeout);
        let band = self.band.wait(timeout);
        let polarisation = self.polarisation.wait(timeout);
        self.upload(zebra, band, polarisation);
    }

    fn upload(&mut self, zebra: bool, band: bool, polarisation: bool) {
        if let (true, Some(picture)) = (zebra, self.zebra.value()) {
            match picture {
                Some(p) => self.zebra_texture.set(Arc::clone(p) as Arc<dyn TileSource>),
                None => self.zebra_texture.clear(),
            }
        }
        if let (true, Some(Some((_, picture)))) = (band, self.band.value()) {
            self.band_texture.set(Arc::clone(picture) as Arc<dyn TileSource>);
        }
        if let (true, Some(Ok((_, picture)))) = (polarisation, self.polarisation.value()) {
            self.polarisation_texture.set(Arc::clone(picture) as Arc<dyn TileSource>);
        }
    }

    /// Texture memory of the zebra and the band picture, in bytes.
    pub fn texture_bytes(&self) -> usize {
        self.zebra_texture.texture_bytes()
            + self.band_texture.texture_bytes()
            + self.polarisation_texture.texture_bytes()
    }

    /// The zebra over `frame` and its pixels, when switched on and its mask fits the frame.
    pub fn zebra(&self, frame: Option<&Frame>) -> Option<(&ImageTexture, &ColorImage)> {
        let mask: &ColorImage = self.zebra.value()?.as_ref()?.level(0);
        frame.filter(|f| mask.size == f.size())?;
        self.wanted.filter(|w| w.zebra)?;
        Some((&self.zebra_texture, mask))
    }

    /// The band picture and its facts, when the band view is on and its band has arrived.
    pub fn band(&self) -> Option<(&ImageTexture, &BandImage, &ColorImage)> {
        let view = self.wanted?.band;
        let (facts, picture) = self.band.value()?.as_ref().filter(|(b, _)| view.on && b.band.0 == view.band)?;
        let pixels: &ColorImage = picture.level(0);
        Some((&self.band_texture, facts, pixels))
    }

    /// The polarisation map, its facts and pixels, when the view is on and the map of its
    /// settings has arrived; the error says why there is none.
    pub fn polarisation(
        &self,
    ) -> Option<Result<(&ImageTexture, &PolarisationImage, &ColorImage), &PolarisationViewError>> {
        let wanted = self.wanted?;
        let view = wanted.polarisation;
        if !view.on {
            return None;
        }
        match self.polarisation.value()? {
            Ok((map, picture))
                if map.map.quantity == view.quantity && map.map.spectral == view.spectral(wanted.band.band) =>
            {
                Some(Ok((&self.polarisation_texture, map, picture.level(0))))
            }
            Ok(_) => None,
            Err(e) => Some(Err(e)),
        }
    }

    /// The region's figures, when a region is selected and they have arrived.
    pub fn region(&self) -> Option<&RegionReport> {
        self.wanted?.region?;
        self.region.value()?.as_ref()
    }
}

/// `image` and its halvings in tiles of `side`; `None` for an empty image.
fn pyramid(image: ColorImage, side: usize) -> Option<Arc<ImagePyramid>> {
    ImagePyramid::build(Arc::new(image), side).map(Arc::new)
}

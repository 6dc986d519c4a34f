//! What the window derives from the frame on screen besides its texture: the out-of-gamut
//! zebra, the region's figures and the band picture. Each is a [`Derived`] slot (whole-image
//! work, computed off the UI thread, each key once) and, for pictures, a texture set when a new
//! one arrives.

use std::sync::Arc;
use std::time::Duration;

use egui::{ColorImage, TextureHandle};

use super::band_view::{self, BandImage, BandView};
use super::derived::Derived;
use super::gamut_overlay;
use super::region::RegionReport;
use super::viewer::{PixelRect, IMAGE_SAMPLING};
use super::worker::Frame;
use crate::core::display::DisplaySettings;

/// What the user asked to see derived from the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wanted {
    /// The out-of-gamut zebra.
    pub zebra: bool,
    /// The region's figures.
    pub region: Option<PixelRect>,
    /// The band view.
    pub band: BandView,
}

/// The derived slots and their textures.
pub struct FrameViews {
    /// Per (XYZ, display settings).
    zebra: Derived<(usize, DisplaySettings), ColorImage>,
    zebra_texture: Option<TextureHandle>,
    /// Per (XYZ, rectangle).
    region: Derived<(usize, PixelRect), Option<RegionReport>>,
    /// Per (source, band view).
    band: Derived<(usize, BandView), Option<BandImage>>,
    band_texture: Option<TextureHandle>,
    wanted: Option<Wanted>,
    ctx: egui::Context,
}

impl FrameViews {
    /// Nothing asked yet.
    pub fn new(ctx: &egui::Context) -> Self {
        Self {
            zebra: Derived::new(ctx.clone()),
            zebra_texture: None,
            region: Derived::new(ctx.clone()),
            band: Derived::new(ctx.clone()),
            band_texture: None,
            wanted: None,
            ctx: ctx.clone(),
        }
    }

    /// Asks for what `wanted` switches on for `frame` (a key already asked for is not redone).
    pub fn want(&mut self, frame: Option<&Frame>, wanted: Wanted) {
        self.wanted = Some(wanted);
        match frame.filter(|_| wanted.zebra) {
            Some(f) => {
                let (xyz, settings) = (Arc::clone(&f.xyz), f.settings);
                let key = (Arc::as_ptr(&xyz) as usize, settings);
                self.zebra.want(key, move || gamut_overlay::zebra(&xyz.xyz, &settings));
            }
            None => self.zebra.clear(),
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
                self.band.want(key, move || source.cube().and_then(|c| band_view::render(c, view)));
            }
            None => self.band.clear(),
        }
    }

    /// Takes what arrived and uploads new pictures.
    pub fn poll(&mut self) {
        let zebra = self.zebra.poll();
        self.region.poll();
        let band = self.band.poll();
        self.upload(zebra, band);
    }

    /// Waits for everything asked for (tests).
    pub fn wait(&mut self, timeout: Duration) {
        let zebra = self.zebra.wait(timeout);
        self.region.wait(timeout);
        let band = self.band.wait(timeout);
        self.upload(zebra, band);
    }

    fn upload(&mut self, zebra: bool, band: bool) {
        let set =
            |ctx: &egui::Context, texture: &mut Option<TextureHandle>, name: &str, image: &ColorImage| match texture {
                Some(t) => t.set(image.clone(), IMAGE_SAMPLING),
                None => *texture = Some(ctx.load_texture(name, image.clone(), IMAGE_SAMPLING)),
            };
        if let (true, Some(image)) = (zebra, self.zebra.value()) {
            set(&self.ctx, &mut self.zebra_texture, "zebra", image);
        }
        if let (true, Some(Some(picture))) = (band, self.band.value()) {
            set(&self.ctx, &mut self.band_texture, "band", &picture.image);
        }
    }

    /// The zebra over `frame`, when switched on and its mask fits the frame.
    pub fn zebra(&self, frame: Option<&Frame>) -> Option<(&TextureHandle, &ColorImage)> {
        let mask = self.zebra.value().filter(|z| frame.is_some_and(|f| z.size == f.texture.size))?;
        self.wanted.filter(|w| w.zebra)?;
        Some((self.zebra_texture.as_ref()?, mask))
    }

    /// The band picture, when the band view is on and the picture of its band has arrived.
    pub fn band(&self) -> Option<(&TextureHandle, &BandImage)> {
        let view = self.wanted?.band;
        let picture = self.band.value()?.as_ref().filter(|p| view.on && p.band.0 == view.band)?;
        Some((self.band_texture.as_ref()?, picture))
    }

    /// The region's figures, when a region is selected and they have arrived.
    pub fn region(&self) -> Option<&RegionReport> {
        self.wanted?.region?;
        self.region.value()?.as_ref()
    }
}

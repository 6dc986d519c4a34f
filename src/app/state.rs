//! The viewer's persisted state: every choice a user makes, saved between runs by eframe.
//!
//! Panels edit a [`ViewState`]; the app compares it with the last request and sends the worker a
//! new job when it changed. Reset is `ViewState::default()`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::core::spectral::method::IntegrationMethod;

use crate::core::colour::adaptation::{Adaptation, Cat};
use crate::core::colour::colorspace::Primaries;
use crate::core::colour::exposure::Exposure;
use crate::core::colour::gamut::GamutStrategy;
use crate::core::colour::tonemap::ToneK;
use crate::core::colour::transfer::Transfer;
use crate::core::colour::vision::Vision;
use crate::core::colour::white_balance::{WhiteBalance, WhiteBalanceError};
use crate::core::look::{KChoice, Look};
use crate::core::pipeline::XyzOptions;
use crate::core::render::display::DisplaySettings;
use crate::core::render::export::BitDepth;
use crate::core::spectral::cmf::Observer;
use crate::core::spectral::illuminant::Illuminant;

/// How many recent files the File menu lists.
pub const RECENT_FILES: usize = 8;

/// Clamp or map: the two positions of the gamut toggle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum GamutMode {
    /// Per-channel clip, as the seed page did.
    #[default]
    Clamp,
    /// The chosen mapping strategy.
    Map,
}

/// Everything the user chose; persisted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewState {
    /// Tone-map parameter (the last one used: a fixed k, or the auto k it followed).
    pub k: ToneK,
    /// Newly opened files start at their auto k (else at the current k).
    pub auto_k_for_files: bool,
    /// Show each file at the exposure its `EV` attribute asks for.
    pub exposure_from_file: bool,
    /// The exposure used when `exposure_from_file` is off.
    pub exposure: Exposure,
    /// The gamut toggle.
    pub gamut_mode: GamutMode,
    /// The strategy used when the toggle is on "map" (any of `GamutStrategy::ALL` but clamp).
    pub mapping: Option<GamutStrategy>,
    /// RGB primaries and white.
    pub primaries: Primaries,
    /// Encoding of the displayed and exported values.
    pub transfer: Transfer,
    /// Colour-matching functions.
    pub observer: Observer,
    /// How spectral bins become XYZ (the accuracy level).
    pub method: IntegrationMethod,
    /// Light for reflectance images.
    pub illuminant: Illuminant,
    /// Chromatic adaptation to the primaries' white.
    pub adapt: Cat,
    /// What is white in an emissive image (the eyedropper's pick, a light or a chromaticity);
    /// `None`: the illuminant's white for reflective images, nothing for emissive ones.
    pub white_balance: Option<WhiteBalance>,
    /// View ▸ See as: a colour-deficient observer, or `None` for the observer above.
    pub vision: Option<Vision>,
    /// Zebra stripes over the pixels the gamut step changed.
    pub gamut_overlay: bool,
    /// PNG bit depth for export.
    pub bit_depth: BitDepth,
    /// Most recent first, at most [`RECENT_FILES`].
    pub recent: Vec<PathBuf>,
    /// Folder of the last opened or exported file.
    pub last_folder: Option<PathBuf>,
}

impl Default for ViewState {
    fn default() -> Self {
        Self {
            k: seed_scene_k(),
            auto_k_for_files: true,
            exposure_from_file: true,
            exposure: Exposure::NONE,
            gamut_mode: GamutMode::Clamp,
            mapping: mapping_strategies().next(),
            primaries: Primaries::Seed,
            transfer: Transfer::Linear,
            observer: Observer::Cie1931,
            method: IntegrationMethod::Exact,
            illuminant: Illuminant::D65,
            adapt: Cat::default(),
            white_balance: None,
            vision: None,
            gamut_overlay: false,
            bit_depth: BitDepth::Eight,
            recent: Vec::new(),
            last_folder: None,
        }
    }
}

/// k = 1, the seed page's k, at which the seed scene opens.
pub fn seed_scene_k() -> ToneK {
    ToneK::new(1.0).expect("1 is a positive finite k")
}

/// The strategies the "map" side of the toggle offers: every strategy of the core but clamp.
pub fn mapping_strategies() -> impl Iterator<Item = GamutStrategy> {
    GamutStrategy::ALL.into_iter().filter(|g| *g != GamutStrategy::Clamp)
}

impl ViewState {
    /// The strategy the toggle selects (clamp when no mapping strategy exists).
    pub fn gamut(&self) -> GamutStrategy {
        match (self.gamut_mode, self.mapping) {
            (GamutMode::Map, Some(m)) => m,
            _ => GamutStrategy::Clamp,
        }
    }

    /// The display stages' settings; with `exposure_from_file` the worker replaces the exposure
    /// by the file's.
    ///
    /// A white balance whose white cannot be had (an illuminant file gone since it was picked)
    /// is left out here; the controls say why ([`Self::white_balance_error`]).
    pub fn display_settings(&self) -> DisplaySettings {
        let white_balance = self.white_balance.as_ref().and_then(|w| w.for_observer(self.observer).ok());
        DisplaySettings {
            k: self.k,
            exposure: self.exposure,
            primaries: self.primaries,
            gamut: self.gamut(),
            transfer: self.transfer,
            adaptation: Adaptation { cat: self.adapt, white_balance, source_white: None },
        }
    }

    /// Drops a white balance picked from pixels: they belong to the image they were picked in
    /// (another image may not even have them). A light or a chromaticity stays.
    pub fn forget_picked_white(&mut self) {
        if matches!(self.white_balance, Some(WhiteBalance::Pixels { .. })) {
            self.white_balance = None;
        }
    }

    /// Why the chosen white balance has no white for the observer, if it has none.
    pub fn white_balance_error(&self) -> Option<WhiteBalanceError> {
        self.white_balance.as_ref().and_then(|w| w.for_observer(self.observer).err())
    }

    /// The options that decide XYZ.
    pub fn xyz_options(&self) -> XyzOptions {
        XyzOptions {
            observer: self.observer,
            illuminant: self.illuminant.clone(),
            method: self.method,
            vision: self.vision,
        }
    }

    /// Puts `path` first in the recent list and remembers its folder.
    pub fn remember_file(&mut self, path: &Path) {
        self.recent.retain(|p| p != path);
        self.recent.insert(0, path.to_path_buf());
        self.recent.truncate(RECENT_FILES);
        self.remember_folder(path);
    }

    /// Remembers the folder holding `path`.
    pub fn remember_folder(&mut self, path: &Path) {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            self.last_folder = Some(dir.to_path_buf());
        }
    }

    /// Sets the controls a [`Look`] gives (the command line's, for this run): one line per option.
    /// A fixed k also opens further files at that k, `auto` opens them at their auto k.
    pub fn apply_look(&mut self, look: &Look) {
        match look.k {
            Some(KChoice::Fixed(k)) => (self.k, self.auto_k_for_files) = (k, false),
            Some(KChoice::Auto) => self.auto_k_for_files = true,
            None => {}
        }
        if let Some(exposure) = look.exposure {
            (self.exposure_from_file, self.exposure) = (false, exposure);
        }
        if let Some(gamut) = look.gamut {
            self.set_gamut(gamut);
        }
        set(&mut self.primaries, look.primaries);
        set(&mut self.transfer, look.transfer);
        set(&mut self.observer, look.observer);
        set(&mut self.illuminant, look.illuminant.clone());
        set(&mut self.method, look.method);
        set(&mut self.adapt, look.adapt);
        if look.white_balance.is_some() {
            self.white_balance = look.white_balance.clone();
        }
    }

    /// Selects `gamut`: clamp, or the toggle on "map" with that strategy.
    pub fn set_gamut(&mut self, gamut: GamutStrategy) {
        if gamut == GamutStrategy::Clamp {
            self.gamut_mode = GamutMode::Clamp;
        } else {
            (self.gamut_mode, self.mapping) = (GamutMode::Map, Some(gamut));
        }
    }

    /// What to save after a run that started at `started`, which a look made of `saved`: every
    /// choice the user left as the look set it goes back to its saved value, so a look given for
    /// one run is not kept. Field by field, through serde, so a new field needs nothing here.
    pub fn to_save(&self, saved: &ViewState, started: &ViewState) -> ViewState {
        let values = [self, saved, started].map(serde_json::to_value);
        let [Ok(Value::Object(mut now)), Ok(Value::Object(saved)), Ok(Value::Object(started))] = values else {
            return self.clone(); // a path that is not UTF-8, which eframe cannot save either
        };
        for (field, value) in &mut now {
            if started.get(field) == Some(value) {
                if let Some(old) = saved.get(field) {
                    value.clone_from(old);
                }
            }
        }
        serde_json::from_value(Value::Object(now)).unwrap_or_else(|_| self.clone())
    }

    /// Repairs values a stored state from another version may hold.
    pub fn sanitised(mut self) -> Self {
        if self.mapping.is_none_or(|m| !mapping_strategies().any(|s| s == m)) {
            self.mapping = mapping_strategies().next();
        }
        self
    }
}

/// `*field = value` when a value was given.
fn set<T>(field: &mut T, value: Option<T>) {
    if let Some(value) = value {
        *field = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recent_files_are_unique_most_recent_first_and_bounded() {
        let mut s = ViewState::default();
        for i in 0..10 {
            s.remember_file(Path::new(&format!("/d/{i}.exr")));
        }
        s.remember_file(Path::new("/d/3.exr"));
        assert_eq!(s.recent.len(), RECENT_FILES);
        assert_eq!(s.recent[0], Path::new("/d/3.exr"));
        assert_eq!(s.recent.iter().filter(|p| p.ends_with("3.exr")).count(), 1);
        assert_eq!(s.last_folder.as_deref(), Some(Path::new("/d")));
    }

    #[test]
    fn clamp_mode_always_clamps() {
        let s = ViewState { gamut_mode: GamutMode::Clamp, ..ViewState::default() };
        assert_eq!(s.gamut(), GamutStrategy::Clamp);
        let mapped = ViewState { gamut_mode: GamutMode::Map, ..ViewState::default() };
        assert_eq!(mapped.gamut(), mapping_strategies().next().unwrap_or(GamutStrategy::Clamp));
    }
}

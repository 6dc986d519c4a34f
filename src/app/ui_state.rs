//! What the window holds only while it runs: messages, open dialogs, zoom, the hovered pixel and
//! the measured times. Kept apart from the persisted [`ViewState`](super::state::ViewState), so a
//! new run starts with a fitted view and no stale messages, and reset never touches either.

use super::band_view::BandView;
use super::compare::Comparison;
use super::controls::Controls;
use super::export::{ReplaceDialog, RunningExport};
use super::files::FileDialogs;
use super::metamerism_view::MetamerismView;
use super::pins::Pins;
use super::polarisation_view::PolarisationView;
use super::status::Measured;
use super::viewer::{PixelRect, Viewer};
use super::watching::Watching;

/// Transient state of the window (never saved).
#[derive(Default)]
pub struct UiState {
    /// Last error, shown until dismissed.
    pub error: Option<String>,
    /// Last notice (an export's summary, a cancelled load).
    pub notice: Option<String>,
    /// Zoom and pan.
    pub viewer: Viewer,
    /// The side panel's text fields.
    pub controls: Controls,
    /// Open and save dialogs.
    pub files: FileDialogs,
    /// An export waiting for the user to confirm replacing files.
    pub replace: Option<ReplaceDialog>,
    /// The export in progress.
    pub export: Option<RunningExport>,
    /// Whether the shortcut overlay is open.
    pub help: bool,
    /// The image pixel under the cursor.
    pub hovered: Option<(usize, usize)>,
    /// The image pixel last under the cursor (the spectra export's "hovered" pixel).
    pub last_hovered: Option<(usize, usize)>,
    /// Pixels clicked to compare their spectra.
    pub pins: Pins,
    /// The next click on the image picks the white balance instead of a pin.
    pub eyedropper: bool,
    /// The chromaticity plot shows only the colours before gamut handling.
    pub hide_after_gamut: bool,
    /// The rectangle shift-dragged over the image.
    pub region: Option<PixelRect>,
    /// One band instead of the colour image.
    pub band_view: BandView,
    /// A polarisation map instead of the colour image.
    pub polarisation_view: PolarisationView,
    /// The metamerism map under a second light instead of the colour image.
    pub metamerism: MetamerismView,
    /// Times shown in the status bar.
    pub measured: Measured,
    /// Where the status bar was drawn.
    pub status_rect: Option<egui::Rect>,
    /// k follows the image's auto k (a file just opened at auto, or the auto button); moving the
    /// slider, a seed k or a typed number fix it.
    pub k_auto: bool,
    /// The file being opened starts at auto k (set on open, used when its first frame arrives,
    /// dropped when the open fails).
    pub open_at_auto: bool,
    /// The file or folder reloaded when it changes on disk.
    pub watching: Option<Watching>,
    /// The reference image and how it is shown.
    pub compare: Comparison,
}

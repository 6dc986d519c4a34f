//! The one font spectone embeds: Hack (`assets/fonts`, MIT/Bitstream Vera licence), the viewer's
//! fallback for the arrows, degree and multiplication signs egui's fonts lack, and the text of
//! every figure plotters draws (heat maps, k tables, accuracy plots).

use thiserror::Error;

/// Hack Regular, as TrueType bytes.
pub static EMBEDDED_FONT: &[u8] = include_bytes!("../../assets/fonts/Hack-Regular.ttf");

/// plotters could not read [`EMBEDDED_FONT`].
#[derive(Debug, Error, Clone, Copy, PartialEq, Eq)]
#[error("the embedded font could not be loaded")]
pub struct FontError;

/// Makes [`EMBEDDED_FONT`] plotters' `sans-serif`, the family every figure asks for.
pub fn register_plot_font() -> Result<(), FontError> {
    plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, EMBEDDED_FONT)
        .map_err(|_| FontError)
}

//! Planning a colour image: which `R,G,B` or `X,Y,Z` channels to read, and their conversion to
//! XYZ.

use std::path::Path;

use exr::meta::header::Header;

use super::error::{ExrError, LayoutProblem};
use super::info::{ChannelInfo, LayoutKind};
use super::placer::Placer;
use super::{ChannelRef, ExrContent};
use crate::core::colour::colorspace::{mul, Mat3, RgbSpace, D65_WHITE_XY, SRGB_PRIMARIES_XY};
use crate::core::spectral::image::XyzImage;

/// What to build from R,G,B or X,Y,Z channels.
pub(super) struct ColourPlan {
    pub(super) kind: LayoutKind,
    pub(super) part: usize,
    bands: [ChannelRef; 3],
    /// RGB → XYZ for R,G,B channels; `None` for X,Y,Z.
    xyz_from_rgb: Option<Mat3>,
}

pub(super) fn plan_colour(path: &Path, headers: &[Header], channels: &[ChannelInfo]) -> Result<ColourPlan, ExrError> {
    for (kind, names) in [(LayoutKind::Rgb, ["R", "G", "B"]), (LayoutKind::Xyz, ["X", "Y", "Z"])] {
        for (part, header) in headers.iter().enumerate() {
            let find = |n: &str| {
                header
                    .channels
                    .list
                    .iter()
                    .position(|c| c.name.to_string() == n && c.sampling.x() == 1 && c.sampling.y() == 1)
            };
            if let [Some(a), Some(b), Some(c)] = names.map(find) {
                let at = |channel| ChannelRef { part, channel };
                let xyz_from_rgb = match kind {
                    LayoutKind::Rgb => Some(file_xyz_from_rgb(path, header)?),
                    _ => None,
                };
                return Ok(ColourPlan { kind, part, bands: [at(a), at(b), at(c)], xyz_from_rgb });
            }
        }
    }
    let found = if channels.is_empty() {
        "none".to_string()
    } else {
        channels.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", ")
    };
    Err(ExrError::NoSpectralChannels { path: path.to_path_buf(), found })
}

/// RGB → XYZ by the part's `chromaticities` (default Rec.709 primaries, D65 white, OpenEXR
/// `ImfChromaticities.h`) and the SMPTE RP 177 matrix, so RGB (1,1,1) has Y = 1. Each f32 of the
/// attribute is taken at its shortest decimal form (0.64, not 0.6399999856948853), as written.
fn file_xyz_from_rgb(path: &Path, header: &Header) -> Result<Mat3, ExrError> {
    let (primaries, white) = match header.shared_attributes.chromaticities {
        Some(c) => {
            let widen = |v: f32| v.to_string().parse::<f64>().unwrap_or(f64::from(v));
            let xy = |v: exr::math::Vec2<f32>| [widen(v.x()), widen(v.y())];
            ([xy(c.red), xy(c.green), xy(c.blue)], xy(c.white))
        }
        None => (SRGB_PRIMARIES_XY, D65_WHITE_XY),
    };
    RgbSpace::from_chromaticities(primaries, white)
        .map(|space| *space.xyz_from_rgb())
        .map_err(|reason| ExrError::Chromaticities { path: path.to_path_buf(), reason })
}

impl ColourPlan {
    /// The XYZ image of the three channels.
    pub(super) fn build(&self, placer: &Placer<'_>, path: &Path) -> Result<ExrContent, ExrError> {
        let (w, h) = placer.display.size;
        let mut data = vec![0.0f32; w * h * 3];
        for (i, band) in self.bands.iter().enumerate() {
            placer.place(path, band, &mut data, 3, i)?;
        }
        let matrix = self.xyz_from_rgb;
        let xyz: Vec<[f32; 3]> = data
            .chunks_exact(3)
            .map(|p| {
                let v = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
                match &matrix {
                    Some(m) => mul(m, v).map(|c| c as f32),
                    None => [p[0], p[1], p[2]],
                }
            })
            .collect();
        let image = XyzImage::new(w, h, xyz)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Image(e) })?;
        Ok(ExrContent::Colour(image))
    }
}

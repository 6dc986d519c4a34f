//! Planning a colour image: which layer's `R,G,B`, `X,Y,Z`, luminance `Y`, or luminance/chroma
//! `Y, RY, BY` channels to read, and their conversion to XYZ through the part's chromaticities.
//!
//! A colour layer is a part (by its name) and a channel prefix, as for spectral layers: the
//! views of a multi-view file (`Y`, `right.Y`) are layers, the unprefixed one shown by default.
//! What a layer holds, first match wins: X,Y,Z; any of R,G,B (a missing one is 0); Y with RY and
//! BY; Y alone (luminance, shown neutral: R = G = B = Y, as OpenEXR's `RgbaInputFile` reads it).

use std::collections::BTreeMap;
use std::path::Path;

use exr::meta::header::Header;

use super::error::{ExrError, LayoutProblem};
use super::info::{ChannelInfo, LayoutKind, Window};
use super::placer::{copy_into_display, Plane};
use super::yca::{reconstruct_rgb, ChromaSampling};
use super::{ChannelRef, ExrContent};
use crate::core::colour::colorspace::{mul, Mat3, RgbSpace, D65_WHITE_XY, SRGB_PRIMARIES_XY};
use crate::core::spectral::image::{ColourImage, XyzImage};

/// The names of the colour channels, in the order the plan keeps them.
const RGB: [&str; 3] = ["R", "G", "B"];

/// Which channels build the image.
#[derive(Debug, Clone)]
pub(super) enum ColourChannels {
    /// X, Y, Z as stored.
    Xyz([ChannelRef; 3]),
    /// R, G, B; a missing one is 0.
    Rgb([Option<ChannelRef>; 3]),
    /// Y alone: R = G = B = Y.
    Luminance(ChannelRef),
    /// Y with chroma RY, BY at `sampling`.
    LuminanceChroma { y: ChannelRef, ry: ChannelRef, by: ChannelRef, sampling: ChromaSampling },
}

impl ColourChannels {
    /// The channels to decode.
    pub(super) fn refs(&self) -> Vec<ChannelRef> {
        match self {
            ColourChannels::Xyz(c) => c.to_vec(),
            ColourChannels::Rgb(c) => c.iter().flatten().copied().collect(),
            ColourChannels::Luminance(y) => vec![*y],
            ColourChannels::LuminanceChroma { y, ry, by, .. } => vec![*y, *ry, *by],
        }
    }
}

/// What to build from colour channels.
pub(super) struct ColourPlan {
    pub(super) kind: LayoutKind,
    pub(super) part: usize,
    pub(super) layer: String,
    pub(super) channels: ColourChannels,
    /// RGB → XYZ by the part's chromaticities; `None` for X,Y,Z.
    xyz_from_rgb: Option<Mat3>,
}

/// The colour channels of one layer: base name (`R`, `RY`, …) → where.
#[derive(Default)]
struct ColourLayer {
    part: usize,
    bases: BTreeMap<String, ChannelRef>,
}

/// Base names a colour layer is made of.
const COLOUR_BASES: [&str; 8] = ["R", "G", "B", "X", "Y", "Z", "RY", "BY"];

/// Plans the colour image of the layer `wanted` (full id or last component), else of the
/// unprefixed layer, else of the first one. `spectral_ids` are listed when `wanted` is nowhere.
pub(super) fn plan_colour(
    path: &Path,
    headers: &[Header],
    channels: &[ChannelInfo],
    wanted: Option<&str>,
    spectral_ids: &[String],
) -> Result<ColourPlan, ExrError> {
    let layers = colour_layers(headers);
    let chosen = match wanted {
        Some(w) => layers.iter().find(|(id, _)| id == w || id.rsplit('.').next() == Some(w)).ok_or_else(|| {
            let mut found: Vec<String> = spectral_ids.to_vec();
            found.extend(layers.iter().map(|(id, _)| id.clone()));
            ExrError::Layout {
                path: path.to_path_buf(),
                reason: LayoutProblem::NoSuchLayer { wanted: w.to_string(), found },
            }
        })?,
        None => match layers.iter().find(|(id, _)| id.is_empty()) {
            Some(l) => l,
            None => layers.first().ok_or_else(|| no_channels(path, channels))?,
        },
    };
    let (id, layer) = chosen;
    let (kind, planned) = classify(path, headers, layer).ok_or_else(|| no_channels(path, channels))??;
    let xyz_from_rgb = match kind {
        LayoutKind::Xyz => None,
        _ => Some(file_xyz_from_rgb(path, &headers[layer.part])?),
    };
    Ok(ColourPlan { kind, part: layer.part, layer: id.clone(), channels: planned, xyz_from_rgb })
}

fn no_channels(path: &Path, channels: &[ChannelInfo]) -> ExrError {
    let found = if channels.is_empty() {
        "none".to_string()
    } else {
        channels.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", ")
    };
    ExrError::NoSpectralChannels { path: path.to_path_buf(), found }
}

/// Colour layers in file order: id (part name and channel prefix joined by `.`) → channels.
/// A layer lives in one part; the first part that has an id keeps it.
fn colour_layers(headers: &[Header]) -> Vec<(String, ColourLayer)> {
    let mut layers: Vec<(String, ColourLayer)> = Vec::new();
    for (part, header) in headers.iter().enumerate() {
        let part_name = header.own_attributes.layer_name.as_ref().map(|t| t.to_string()).unwrap_or_default();
        for (index, ch) in header.channels.list.iter().enumerate() {
            let name = ch.name.to_string();
            let (prefix, base) = name.rsplit_once('.').unwrap_or(("", name.as_str()));
            if !COLOUR_BASES.contains(&base) {
                continue;
            }
            let id =
                [part_name.as_str(), prefix].iter().filter(|s| !s.is_empty()).copied().collect::<Vec<_>>().join(".");
            let at = match layers.iter().position(|(i, _)| *i == id) {
                Some(at) => at,
                None => {
                    layers.push((id, ColourLayer { part, bases: BTreeMap::new() }));
                    layers.len() - 1
                }
            };
            let layer = &mut layers[at].1;
            if layer.part == part {
                layer.bases.insert(base.to_string(), ChannelRef { part, channel: index });
            }
        }
    }
    layers
}

/// What a layer holds (`None`: no colour at all), and whether its sampling can be read.
fn classify(
    path: &Path,
    headers: &[Header],
    layer: &ColourLayer,
) -> Option<Result<(LayoutKind, ColourChannels), ExrError>> {
    let get = |base: &str| layer.bases.get(base).copied();
    let sampling = |c: ChannelRef| {
        headers[c.part].channels.list.get(c.channel).map_or((1, 1), |d| (d.sampling.x(), d.sampling.y()))
    };
    let full = |c: ChannelRef| -> Result<ChannelRef, ExrError> {
        match sampling(c) {
            (1, 1) => Ok(c),
            (x, y) => Err(ExrError::Layout {
                path: path.to_path_buf(),
                reason: LayoutProblem::Subsampled { channel: c.name(headers), x, y },
            }),
        }
    };
    if let (Some(x), Some(y), Some(z)) = (get("X"), get("Y"), get("Z")) {
        let xyz =
            (|| -> Result<ColourChannels, ExrError> { Ok(ColourChannels::Xyz([full(x)?, full(y)?, full(z)?])) })();
        return Some(xyz.map(|c| (LayoutKind::Xyz, c)));
    }
    let rgb = RGB.map(get);
    if rgb.iter().any(Option::is_some) {
        let missing = rgb.map(|c| c.is_none());
        let checked = (|| -> Result<ColourChannels, ExrError> {
            let mut checked = [None; 3];
            for (slot, c) in checked.iter_mut().zip(rgb) {
                *slot = c.map(full).transpose()?;
            }
            Ok(ColourChannels::Rgb(checked))
        })();
        return Some(checked.map(|c| (LayoutKind::Rgb { missing }, c)));
    }
    let y = get("Y")?;
    if let (Some(ry), Some(by)) = (get("RY"), get("BY")) {
        let planned = (|| -> Result<(LayoutKind, ColourChannels), ExrError> {
            let y = full(y)?;
            let sampling = ChromaSampling::of(path, sampling(ry), sampling(by), &ry.name(headers))?;
            let kind = LayoutKind::LuminanceChroma { sampling: sampling.factors() };
            Ok((kind, ColourChannels::LuminanceChroma { y, ry, by, sampling }))
        })();
        return Some(planned);
    }
    Some(full(y).map(|y| (LayoutKind::Luminance, ColourChannels::Luminance(y))))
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
    /// The XYZ image in the display window from the decoded planes of [`ColourChannels::refs`]
    /// (in that order), each covering the part's data window at its channel's sampling.
    pub(super) fn build(&self, path: &Path, planes: &[Plane], display: Window) -> Result<ExrContent, ExrError> {
        // Every plan has a full-resolution first channel; its grid is the data window.
        let (origin, lw, lh) = planes.first().map_or(((0, 0), 0, 0), |p| (p.origin, p.cols, p.rows));
        let n = lw * lh;
        let zeros = || vec![0.0f32; n];
        let plane = |i: usize| planes.get(i).map(|p| p.data.as_slice());
        let take = |i: usize| plane(i).map_or_else(zeros, <[f32]>::to_vec);
        let rgb: [Vec<f32>; 3] = match &self.channels {
            ColourChannels::Xyz(_) => [take(0), take(1), take(2)],
            ColourChannels::Rgb(slots) => {
                let mut next = 0;
                slots.map(|slot| match slot {
                    Some(_) => {
                        next += 1;
                        take(next - 1)
                    }
                    None => zeros(),
                })
            }
            ColourChannels::Luminance(_) => {
                let y = take(0);
                [y.clone(), y.clone(), y]
            }
            ColourChannels::LuminanceChroma { sampling, .. } => {
                let yw = self.xyz_from_rgb.map_or([1.0 / 3.0; 3], |m| luminance_weights(&m));
                match planes {
                    [y, ry, by] => reconstruct_rgb(y, ry, by, *sampling, yw),
                    _ => [zeros(), zeros(), zeros()],
                }
            }
        };
        let matrix = self.xyz_from_rgb;
        let xyz: Vec<f32> = (0..n)
            .flat_map(|i| {
                let v = [rgb[0][i], rgb[1][i], rgb[2][i]];
                match &matrix {
                    Some(m) => mul(m, v.map(f64::from)).map(|c| c as f32),
                    None => v,
                }
            })
            .collect();
        let (dw, dh) = display.size;
        let mut out = vec![0.0f32; dw * dh * 3];
        for c in 0..3 {
            copy_into_display(display, origin, (lw, lh), |i| xyz[i * 3 + c], &mut out, 3, c);
        }
        let pixels: Vec<[f32; 3]> = out.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        let xyz = XyzImage::new(dw, dh, pixels)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Image(e) })?;
        let missing = match self.kind {
            LayoutKind::Rgb { missing } => RGB.iter().zip(missing).filter(|(_, m)| *m).map(|(n, _)| *n).collect(),
            _ => Vec::new(),
        };
        Ok(ExrContent::Colour(ColourImage { xyz, missing }))
    }
}

/// OpenEXR's `RgbaYca::computeYw`: the Y row of RGB→XYZ, divided by its sum, so that
/// Y = yw · (R, G, B). Example: Rec.709 with D65 gives (0.2126, 0.7152, 0.0722).
pub(super) fn luminance_weights(xyz_from_rgb: &Mat3) -> [f64; 3] {
    let row = xyz_from_rgb[1];
    let sum: f64 = row.iter().sum();
    row.map(|v| v / sum)
}

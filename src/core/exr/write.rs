//! Writing OpenEXR files, atomically: spectral cubes in the Fichet et al. (JCGT 10(3), 2021)
//! layout, with their exact bin limits in the `spectoneBins` attribute, and float XYZ images
//! with the XYZ `chromaticities` of OpenEXR's `ImfChromaticities.h` convention (red (1, 0),
//! green (0, 1), blue (0, 0), white (1/3, 1/3)).

use std::path::Path;

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::math::Vec2;
use exr::meta::attribute::{AttributeValue, Chromaticities, Text};
use exr::meta::header::LayerAttributes;
use exr::prelude::SmallVec;
use exr::prelude::{FlatSamples, WritableImage};

use super::bins_attribute::{bins_text, BINS_ATTRIBUTE};
use crate::core::bins::Bins;
use crate::core::bispectral::BispectralImage;
use crate::core::export::{write_atomically, EncodeError, ExportError};
use crate::core::image::{Quantity, SpectralImage, XyzImage};

/// A band name's wavelength: six decimals with a decimal comma, as ART writes (`550,000000nm`).
///
/// Example: 380.5 → `380,500000nm`.
pub fn wavelength_text(lambda_nm: f64) -> String {
    format!("{lambda_nm:.6}nm").replace('.', ",")
}

/// Writes `image` as a spectral EXR: `S0.<λ>` (radiance) or `T.<λ>` (reflectance) at the bin
/// centres, FLOAT, ZIP, and the bin limits as `spectoneBins`, so that spectone reads back exactly
/// these bins even when they have gaps or uneven widths (other readers see only the centres).
pub fn write_spectral_exr(image: &SpectralImage, path: &Path, force: bool) -> Result<u64, ExportError> {
    let prefix = match image.quantity() {
        Quantity::Radiance => "S0",
        Quantity::Reflectance => "T",
    };
    let b = image.bins().len();
    let mut channels = Vec::with_capacity(b);
    for (i, bin) in image.bins().as_slice().iter().enumerate() {
        let values: Vec<f32> = image.data().iter().skip(i).step_by(b).copied().collect();
        channels.push((format!("{prefix}.{}", wavelength_text(bin.centre())), values));
    }
    let emissive = image.quantity() == Quantity::Radiance;
    let layout = FileLayout::Spectral { emissive, bins: image.bins() };
    write_float_exr(path, force, (image.width(), image.height()), channels, layout)
}

/// Writes a bispectral image: `T.<λ>` diagonal channels plus `T.<λi>.<λo>` reradiation channels,
/// and the diagonal's bin limits as `spectoneBins`.
pub fn write_bispectral_exr(image: &BispectralImage, path: &Path, force: bool) -> Result<u64, ExportError> {
    let diag = image.diagonal();
    let bins = diag.bins().as_slice();
    let b = bins.len();
    let mut channels: Vec<(String, Vec<f32>)> = bins
        .iter()
        .enumerate()
        .map(|(i, bin)| {
            (format!("T.{}", wavelength_text(bin.centre())), diag.data().iter().skip(i).step_by(b).copied().collect())
        })
        .collect();
    let e = image.entries().len();
    for (k, &(i, o)) in image.entries().iter().enumerate() {
        let name = format!("T.{}.{}", wavelength_text(bins[i].centre()), wavelength_text(bins[o].centre()));
        channels.push((name, image.values().iter().skip(k).step_by(e).copied().collect()));
    }
    let layout = FileLayout::Spectral { emissive: false, bins: diag.bins() };
    write_float_exr(path, force, (diag.width(), diag.height()), channels, layout)
}

/// Writes float `X`, `Y`, `Z` channels with the XYZ chromaticities.
pub fn write_xyz_exr(xyz: &XyzImage, path: &Path, force: bool) -> Result<u64, ExportError> {
    let channel = |c: usize| xyz.data().iter().map(|p| p[c]).collect::<Vec<f32>>();
    let chromaticities = Chromaticities {
        red: Vec2(1.0, 0.0),
        green: Vec2(0.0, 1.0),
        blue: Vec2(0.0, 0.0),
        white: Vec2(1.0 / 3.0, 1.0 / 3.0),
    };
    let channels = vec![("X".to_string(), channel(0)), ("Y".to_string(), channel(1)), ("Z".to_string(), channel(2))];
    write_float_exr(path, force, (xyz.width(), xyz.height()), channels, FileLayout::Xyz(chromaticities))
}

/// What the header declares besides the channels.
enum FileLayout<'a> {
    /// Spectral layout: radiance (`emissiveUnits`) or reflectance, and the bins of the bands.
    Spectral { emissive: bool, bins: &'a Bins },
    /// Colour: X, Y, Z with these chromaticities.
    Xyz(Chromaticities),
}

fn write_float_exr(
    path: &Path,
    force: bool,
    (width, height): (usize, usize),
    channels: Vec<(String, Vec<f32>)>,
    layout: FileLayout<'_>,
) -> Result<u64, ExportError> {
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .into_iter()
        .map(|(name, values)| AnyChannel::new(Text::from(name.as_str()), FlatSamples::F32(values)))
        .collect();
    let mut attributes = LayerAttributes::default();
    let mut text = |name: &str, value: &str| {
        attributes.other.insert(Text::from(name), AttributeValue::Text(Text::from(value)));
    };
    let chromaticities = match layout {
        FileLayout::Spectral { emissive, bins } => {
            text("spectralLayoutVersion", "1.0");
            if emissive {
                text("emissiveUnits", "W.m^-2.sr^-1");
            }
            text(BINS_ATTRIBUTE, &bins_text(bins));
            None
        }
        FileLayout::Xyz(chromaticities) => Some(chromaticities),
    };
    let layer = Layer::new((width, height), attributes, Encoding::SMALL_LOSSLESS, AnyChannels::sort(list));
    let mut image = Image::from_layer(layer);
    image.attributes.chromaticities = chromaticities;
    write_atomically(path, force, |writer| image.write().to_buffered(writer).map_err(EncodeError::from))
}

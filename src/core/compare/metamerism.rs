//! Metamerism of reflective images: colours that match under one light and part under another.
//!
//! Two views of it. Per pixel ([`metamerism_map`]): the ΔE2000 between an image under light A
//! and the same image under light B, B's XYZ adapted to A's white (Bradford), so that the map
//! shows how far each colour moves with the light beyond what the eye's adaptation undoes. For
//! two spectra ([`pair_metamerism`]): their ΔE2000 under each of a list of lights, each in
//! CIELAB relative to that light's white, and the CIE special metamerism index for a change in
//! illuminant from the first light (CIE 015:2018 §9.2.2; ISO 18314-4:2015), with the
//! multiplicative correction when the pair does not match exactly under the reference.

use rayon::prelude::*;
use thiserror::Error;

use super::{check_sizes, reflective, CompareError, ErrorMap};
use crate::core::colour::colorspace::mul;
use crate::core::colour::delta_e::{delta_e_2000, lab_from_xyz};
use crate::core::colour::oklab::bradford_adaptation;
use crate::core::source::Source;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::cmf::Cmf;
use crate::core::spectral::illuminant::{CieTable, Fluorescent, Illuminant, IlluminantError};
use crate::core::spectral::image::XyzImage;
use crate::core::spectral::method::IntegrationMethod;
use crate::core::spectral::spectrum::{integrate_product, PiecewiseLinear};

/// The lights a pair is compared under when none are named: the reference D65 first, then
/// incandescent A and the narrow-band fluorescent F11 (a shop light, where metamers part most).
pub fn default_lights() -> Vec<Illuminant> {
    vec![Illuminant::D65, Illuminant::A, Illuminant::Cie(CieTable::F(Fluorescent::F11))]
}

/// XYZ of the perfect reflecting diffuser under `light`, on the pipeline's reflectance scale
/// (Y = 1): `∫c̄·S dλ / ∫ȳ·S dλ` over the observer's table (CIE 015:2018 eq. 7.3, k = 1/∫ȳS).
///
/// ```
/// # use spectone::core::compare::metamerism::reflector_white;
/// # use spectone::core::spectral::{cmf::Observer, illuminant::Illuminant};
/// // D65 and the CIE 1931 observer: (0.95047, 1, 1.08883) (CIE 015:2018 Table 3, /100).
/// let w = reflector_white(Observer::Cie1931.cmf(), &Illuminant::D65.spectrum().unwrap());
/// assert!((w[0] - 0.95047).abs() < 2e-4 && w[1] == 1.0 && (w[2] - 1.08883).abs() < 2e-4);
/// ```
pub fn reflector_white(cmf: &Cmf, light: &PiecewiseLinear) -> [f64; 3] {
    let (lo, hi) = cmf.domain();
    let xyz = cmf.functions().each_ref().map(|c| integrate_product(c, Some(light), lo, hi));
    if xyz[1] > 0.0 {
        xyz.map(|v| v / xyz[1])
    } else {
        [f64::NAN; 3]
    }
}

/// The per-pixel ΔE2000 between `a`, an image's XYZ under a light of white `white_a`, and `b`,
/// the same pixels under a light of white `white_b`: `b` is adapted to `white_a` by Bradford
/// (CIE 160:2004) and both go to CIELAB relative to `white_a`. A pixel that is not finite in
/// either image is NaN.
pub fn metamerism_map(
    a: &XyzImage,
    white_a: [f64; 3],
    b: &XyzImage,
    white_b: [f64; 3],
) -> Result<ErrorMap, CompareError> {
    check_sizes((a.width(), a.height()), (b.width(), b.height()))?;
    let adapt = bradford_adaptation(white_b, white_a);
    let values = a
        .data()
        .par_iter()
        .zip(b.data().par_iter())
        .map(|(pa, pb)| {
            let (pa, pb) = (pa.map(f64::from), pb.map(f64::from));
            if pa.iter().chain(&pb).any(|v| !v.is_finite()) {
                return f32::NAN;
            }
            delta_e_2000(lab_from_xyz(pa, white_a), lab_from_xyz(mul(&adapt, pb), white_a)) as f32
        })
        .collect();
    Ok(ErrorMap::new(a.width(), a.height(), values).expect("one value per pixel"))
}

/// Why an image has no metamerism map.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MetamerismError {
    /// The image is not lit by a light, or the two images differ in size.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// A light has no spectrum (a CSV that cannot be read).
    #[error(transparent)]
    Light(#[from] IlluminantError),
}

/// What the map of [`lit_twice`] shows, as its legend and figures name it, e.g. "ΔE2000, d65 vs
/// f11 (adapted, Bradford)".
pub fn metamerism_label(light_a: &Illuminant, light_b: &Illuminant) -> String {
    format!("ΔE2000, {light_a} vs {light_b} (adapted, Bradford)")
}

/// The metamerism map of a reflective `source` whose XYZ is `a` under `light_a` and `b` under
/// `light_b` (both integrated with `cmf`): [`metamerism_map`] with each light's
/// [`reflector_white`]. The one path of `spectone compare --illuminant-a/-b` and the viewer's
/// metamerism view. An emissive or colour image is refused, naming what it is.
pub fn lit_twice(
    source: &Source,
    cmf: &Cmf,
    (a, light_a): (&XyzImage, &Illuminant),
    (b, light_b): (&XyzImage, &Illuminant),
) -> Result<ErrorMap, MetamerismError> {
    reflective(source)?;
    let white_a = reflector_white(cmf, &light_a.spectrum()?);
    let white_b = reflector_white(cmf, &light_b.spectrum()?);
    Ok(metamerism_map(a, white_a, b, white_b)?)
}

/// Two spectra under one light.
#[derive(Debug, Clone, PartialEq)]
pub struct PairUnderLight {
    /// The light.
    pub illuminant: Illuminant,
    /// XYZ of each spectrum (white reflector Y = 1).
    pub xyz: [[f64; 3]; 2],
    /// ΔE2000 between them, in CIELAB relative to this light's white.
    pub delta_e: f64,
    /// The special metamerism index for the change from the first light to this one: ΔE2000
    /// here after the multiplicative correction `X₂' = X₂·X₁,ref/X₂,ref` (each of X, Y, Z), so
    /// a pair that is not quite a match under the reference is judged by how it changes (0 for
    /// the reference itself).
    pub index: f64,
}

/// Two binned reflectances (`first`, `second`, one value per bin of `bins`) under each of
/// `lights`, the first being the reference, integrated as the pipeline integrates an image
/// (`method`'s bin weights against `cmf` and the light).
///
/// Example, by hand: a grey of 0.5 in every bin is a match of itself: ΔE2000 and index are 0
/// under every light.
pub fn pair_metamerism(
    bins: &Bins,
    [first, second]: [&[f64]; 2],
    cmf: &Cmf,
    method: IntegrationMethod,
    lights: &[Illuminant],
) -> Result<Vec<PairUnderLight>, IlluminantError> {
    let mut rows: Vec<PairUnderLight> = Vec::with_capacity(lights.len());
    for illuminant in lights {
        let light = illuminant.spectrum()?;
        let weights = method.weights_for_bins(bins, cmf, Some(&light));
        let xyz_of = |r: &[f64]| {
            weights.weights.iter().zip(r).fold([0.0; 3], |acc, (w, v)| std::array::from_fn(|i| acc[i] + w[i] * v))
        };
        let xyz = [xyz_of(first), xyz_of(second)];
        let white = reflector_white(cmf, &light);
        let lab = |p: [f64; 3]| lab_from_xyz(p, white);
        let delta_e = delta_e_2000(lab(xyz[0]), lab(xyz[1]));
        let reference = rows.first().map_or(xyz, |r| r.xyz);
        // A zero reference component (a black sample) leaves that component uncorrected.
        let ratio: [f64; 3] =
            std::array::from_fn(|i| if reference[1][i] > 0.0 { reference[0][i] / reference[1][i] } else { 1.0 });
        let corrected = std::array::from_fn(|i| xyz[1][i] * ratio[i]);
        let index = delta_e_2000(lab(xyz[0]), lab(corrected));
        rows.push(PairUnderLight { illuminant: illuminant.clone(), xyz, delta_e, index });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests;

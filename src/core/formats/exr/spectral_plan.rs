//! Planning a spectral image: which channels of the chosen layer become which bands of an
//! emissive, reflective or bispectral cube, and the bins those bands integrate over: the
//! `spectoneBins` attribute's when the file has one (checked against the bands before any pixel
//! is decoded), else midpoint edges between the band centres.

use std::collections::BTreeMap;
use std::path::Path;

use exr::meta::attribute::AttributeValue;
use exr::meta::header::Header;

use super::bins_attribute::{parse_bins_text, BINS_ATTRIBUTE};
use super::channels::SpectralKind;
use super::error::{ExrError, LayoutProblem};
use super::info::{header_attribute, LayoutKind};
use super::placer::Placer;
use super::{ChannelRef, ExrContent};
use crate::core::spectral::bins::Bins;
use crate::core::spectral::bispectral::BispectralImage;
use crate::core::spectral::image::{Quantity, SpectralImage};

/// The channels of one candidate layer: where each is and what it holds.
#[derive(Debug, Default)]
pub(super) struct LayerChannels {
    pub(super) bands: Vec<(ChannelRef, SpectralKind)>,
    pub(super) units: Vec<String>,
}

/// Sorted bands of one kind: (wavelength, channel).
type SortedBands = Vec<(f64, ChannelRef)>;

/// What to build from the chosen spectral layer.
pub(super) struct SpectralPlan {
    pub(super) layer: String,
    pub(super) kind: LayoutKind,
    pub(super) part: usize,
    pub(super) units: Vec<String>,
    /// Stokes component → bands sorted by λ (emissive).
    stokes: Vec<(u8, SortedBands)>,
    /// The reflectance bands, or the bispectral diagonal.
    reflective: SortedBands,
    /// Off-diagonal bispectral terms: (λi, λo, channel).
    reradiation: Vec<(f64, f64, ChannelRef)>,
    /// Floats per pixel the decoded cube needs.
    pub(super) values_per_pixel: usize,
    /// The bins of the `spectoneBins` attribute, which fit every cube's bands.
    declared_bins: Option<Bins>,
}

/// Two wavelengths closer than this are the same band (covers `550nm` vs `0,55um` rounding).
const SAME_WAVELENGTH_NM: f64 = 1e-6;

fn sort_bands(path: &Path, headers: &[Header], mut bands: SortedBands) -> Result<SortedBands, ExrError> {
    bands.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in bands.windows(2) {
        if (w[1].0 - w[0].0).abs() < SAME_WAVELENGTH_NM {
            let (first, second) = (w[0].1.name(headers), w[1].1.name(headers));
            let reason = LayoutProblem::SameWavelength { first, second, nm: w[0].0 };
            return Err(ExrError::Layout { path: path.to_path_buf(), reason });
        }
    }
    Ok(bands)
}

/// A layer's bands split by what they hold, each group sorted by wavelength.
struct BandsByKind {
    stokes: Vec<(u8, SortedBands)>,
    reflective: SortedBands,
    reradiation: Vec<(f64, f64, ChannelRef)>,
}

fn split_by_kind(
    path: &Path,
    headers: &[Header],
    bands: &[(ChannelRef, SpectralKind)],
) -> Result<BandsByKind, ExrError> {
    let mut stokes: BTreeMap<u8, SortedBands> = BTreeMap::new();
    let mut reflective = Vec::new();
    let mut reradiation = Vec::new();
    for &(at, kind) in bands {
        match kind {
            SpectralKind::Stokes { component, lambda } => stokes.entry(component).or_default().push((lambda, at)),
            SpectralKind::Reflective { lambda } => reflective.push((lambda, at)),
            SpectralKind::Bispectral { lambda_in, lambda_out }
                if (lambda_in - lambda_out).abs() < SAME_WAVELENGTH_NM =>
            {
                reflective.push((lambda_in, at));
            }
            SpectralKind::Bispectral { lambda_in, lambda_out } => reradiation.push((lambda_in, lambda_out, at)),
        }
    }
    let stokes = stokes
        .into_iter()
        .map(|(component, bands)| Ok((component, sort_bands(path, headers, bands)?)))
        .collect::<Result<Vec<_>, ExrError>>()?;
    Ok(BandsByKind { stokes, reflective: sort_bands(path, headers, reflective)?, reradiation })
}

pub(super) fn plan_spectral(
    path: &Path,
    headers: &[Header],
    layer: String,
    chans: LayerChannels,
) -> Result<SpectralPlan, ExrError> {
    let part = chans.bands.first().map_or(0, |(at, _)| at.part);
    let BandsByKind { stokes, reflective, reradiation } = split_by_kind(path, headers, &chans.bands)?;
    let kind = if !stokes.is_empty() {
        if !stokes.iter().any(|(c, _)| *c == 0) {
            return Err(ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::StokesWithoutS0 });
        }
        LayoutKind::Emissive { polarised: stokes.len() > 1 }
    } else if !reradiation.is_empty() {
        LayoutKind::Bispectral
    } else {
        LayoutKind::Reflective
    };
    let values_per_pixel = match kind {
        LayoutKind::Emissive { .. } => stokes.iter().map(|(_, b)| b.len()).sum(),
        _ => reflective.len() + reradiation.len(),
    };
    let mut plan = SpectralPlan {
        layer,
        kind,
        part,
        units: chans.units,
        stokes,
        reflective,
        reradiation,
        values_per_pixel,
        declared_bins: None,
    };
    plan.declared_bins = plan.declared_bins(path, headers)?;
    Ok(plan)
}

/// The bins of a `spectoneBins` attribute (see `bins_attribute`).
fn parse_declared_bins(path: &Path, value: &AttributeValue) -> Result<Bins, ExrError> {
    let layout = |reason| ExrError::Layout { path: path.to_path_buf(), reason };
    let AttributeValue::Text(text) = value else {
        return Err(layout(LayoutProblem::BinsNotText));
    };
    parse_bins_text(&text.to_string()).map_err(|e| layout(LayoutProblem::BinsText(e)))
}

impl SpectralPlan {
    /// The part's `spectoneBins` attribute, checked against every cube's bands before any pixel
    /// is decoded.
    fn declared_bins(&self, path: &Path, headers: &[Header]) -> Result<Option<Bins>, ExrError> {
        let Some(value) = header_attribute(&headers[self.part], BINS_ATTRIBUTE) else {
            return Ok(None);
        };
        let bins = parse_declared_bins(path, value)?;
        match self.kind {
            LayoutKind::Emissive { .. } => {
                for (_, bands) in &self.stokes {
                    check_declared_bins(path, headers, &bins, bands)?;
                }
            }
            LayoutKind::Reflective => check_declared_bins(path, headers, &bins, &self.reflective)?,
            _ => {
                check_declared_bins(path, headers, &bins, &bispectral_wavelengths(&self.reflective, &self.reradiation))?
            }
        }
        Ok(Some(bins))
    }
}

/// Declared bins stand for `bands` when there is one bin per band and each bin is centred on
/// its band's wavelength, within the tolerance that tells bands apart.
fn check_declared_bins(path: &Path, headers: &[Header], bins: &Bins, bands: &SortedBands) -> Result<(), ExrError> {
    let layout = |reason| ExrError::Layout { path: path.to_path_buf(), reason };
    if bins.len() != bands.len() {
        return Err(layout(LayoutProblem::BinCount { bins: bins.len(), bands: bands.len() }));
    }
    for (bin, (lambda, band)) in bins.as_slice().iter().zip(bands) {
        if (bin.centre() - lambda).abs() >= SAME_WAVELENGTH_NM {
            return Err(layout(LayoutProblem::BinOffCentre {
                bin: *bin,
                channel: band.name(headers),
                lambda: *lambda,
            }));
        }
    }
    Ok(())
}

/// Every wavelength a bispectral layer names (diagonal, λi or λo), sorted, each with the first
/// channel naming it: the bands of the diagonal cube.
fn bispectral_wavelengths(reflective: &SortedBands, reradiation: &[(f64, f64, ChannelRef)]) -> SortedBands {
    let mut lambdas = reflective.clone();
    for (li, lo, band) in reradiation {
        lambdas.extend([(*li, *band), (*lo, *band)]);
    }
    lambdas.sort_by(|a, b| a.0.total_cmp(&b.0));
    lambdas.dedup_by(|a, b| (a.0 - b.0).abs() < SAME_WAVELENGTH_NM);
    lambdas
}

impl SpectralPlan {
    /// The declared bins (already checked against these centres), else bins with midpoint edges.
    fn bins(&self, path: &Path, centres: &[f64]) -> Result<Bins, ExrError> {
        if let Some(bins) = &self.declared_bins {
            return Ok(bins.clone());
        }
        if let [only] = centres {
            return Err(ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::SingleBand { nm: *only } });
        }
        Bins::from_centres(centres, None)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Bins(e) })
    }

    /// A band-interleaved cube of `bands` in the display window.
    fn cube(
        &self,
        placer: &Placer<'_>,
        path: &Path,
        bands: &SortedBands,
        quantity: Quantity,
    ) -> Result<SpectralImage, ExrError> {
        let centres: Vec<f64> = bands.iter().map(|(l, _)| *l).collect();
        let bins = self.bins(path, &centres)?;
        let (w, h) = placer.display.size;
        let b = bands.len();
        let mut data = vec![0.0f32; w * h * b];
        for (i, (_, band)) in bands.iter().enumerate() {
            placer.place(path, band, &mut data, b, i)?;
        }
        SpectralImage::new(w, h, bins, quantity, data)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Image(e) })
    }

    pub(super) fn build(&self, placer: &Placer<'_>, path: &Path) -> Result<ExrContent, ExrError> {
        match self.kind {
            LayoutKind::Emissive { .. } => {
                let mut s0 = None;
                let mut stokes = Vec::new();
                for (component, bands) in &self.stokes {
                    let cube = self.cube(placer, path, bands, Quantity::Radiance)?;
                    if *component == 0 {
                        s0 = Some(cube);
                    } else {
                        stokes.push((*component, cube));
                    }
                }
                // plan_spectral refuses Stokes channels without S0, so this is the same refusal.
                let s0 = s0.ok_or_else(|| ExrError::Layout {
                    path: path.to_path_buf(),
                    reason: LayoutProblem::StokesWithoutS0,
                })?;
                Ok(ExrContent::Emissive { s0, stokes })
            }
            LayoutKind::Reflective => {
                Ok(ExrContent::Reflective(self.cube(placer, path, &self.reflective, Quantity::Reflectance)?))
            }
            _ => self.build_bispectral(placer, path),
        }
    }

    /// Diagonal + off-diagonal terms; every wavelength named anywhere becomes a band, and a
    /// diagonal entry the file omits is 0.
    fn build_bispectral(&self, placer: &Placer<'_>, path: &Path) -> Result<ExrContent, ExrError> {
        let BispectralBands { lambdas, bins, entries } = self.bispectral_bands(path)?;
        let index = |l: f64| band_index(&lambdas, l);
        let (w, h) = placer.display.size;
        let b = lambdas.len();
        let mut diagonal = vec![0.0f32; w * h * b];
        for (lambda, band) in &self.reflective {
            placer.place(path, band, &mut diagonal, b, index(*lambda))?;
        }
        let e = entries.len();
        let mut values = vec![0.0f32; w * h * e];
        for (k, (_, _, band)) in self.reradiation.iter().enumerate() {
            placer.place(path, band, &mut values, e, k)?;
        }
        let diagonal = SpectralImage::new(w, h, bins, Quantity::Reflectance, diagonal)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Image(e) })?;
        let image = BispectralImage::new(diagonal, entries, values)
            .map_err(|e| ExrError::Layout { path: path.to_path_buf(), reason: LayoutProblem::Bispectral(e) })?;
        Ok(ExrContent::Bispectral(image))
    }

    /// The bands of the diagonal cube (every wavelength named anywhere), their bins, and the
    /// (λi, λo) band indices of each reradiation channel; two channels naming the same
    /// reradiation are refused.
    fn bispectral_bands(&self, path: &Path) -> Result<BispectralBands, ExrError> {
        let lambdas: Vec<f64> =
            bispectral_wavelengths(&self.reflective, &self.reradiation).iter().map(|(l, _)| *l).collect();
        let bins = self.bins(path, &lambdas)?;
        let entries: Vec<(usize, usize)> =
            self.reradiation.iter().map(|(li, lo, _)| (band_index(&lambdas, *li), band_index(&lambdas, *lo))).collect();
        let mut seen = entries.clone();
        seen.sort_unstable();
        if let Some(d) = seen.windows(2).find(|p| p[0] == p[1]) {
            let reason = LayoutProblem::SameReradiation { lambda_in: lambdas[d[0].0], lambda_out: lambdas[d[0].1] };
            return Err(ExrError::Layout { path: path.to_path_buf(), reason });
        }
        Ok(BispectralBands { lambdas, bins, entries })
    }

    /// Where each channel of the chosen part goes in one pixel's values, for reading the file
    /// block by block: the same image [`Self::build`] makes (S0 only: S1–S3 are not colour).
    /// `None` when the layer's channels lie in several parts, so no block holds a whole pixel.
    pub(super) fn pixel_layout(&self, path: &Path, headers: &[Header]) -> Result<Option<PixelLayout>, ExrError> {
        let channels = headers.get(self.part).map_or(0, |h| h.channels.list.len());
        let mut slots = vec![None; channels];
        let mut place = |band: &ChannelRef, slot: usize| match slots.get_mut(band.channel) {
            Some(s) if band.part == self.part => {
                *s = Some(slot);
                true
            }
            _ => false,
        };
        let (bins, quantity, entries, values_per_pixel, all_in_part) = match self.kind {
            LayoutKind::Emissive { .. } => {
                let s0 = self.stokes.iter().find(|(c, _)| *c == 0).map(|(_, b)| b.clone()).unwrap_or_default();
                let centres: Vec<f64> = s0.iter().map(|(l, _)| *l).collect();
                let placed = s0.iter().enumerate().all(|(i, (_, band))| place(band, i));
                (self.bins(path, &centres)?, Quantity::Radiance, None, s0.len(), placed)
            }
            LayoutKind::Reflective => {
                let centres: Vec<f64> = self.reflective.iter().map(|(l, _)| *l).collect();
                let placed = self.reflective.iter().enumerate().all(|(i, (_, band))| place(band, i));
                (self.bins(path, &centres)?, Quantity::Reflectance, None, centres.len(), placed)
            }
            _ => {
                let BispectralBands { lambdas, bins, entries } = self.bispectral_bands(path)?;
                let b = lambdas.len();
                let diagonal = self.reflective.iter().all(|(l, band)| place(band, band_index(&lambdas, *l)));
                let terms = self.reradiation.iter().enumerate().all(|(k, (_, _, band))| place(band, b + k));
                let e = entries.len();
                (bins, Quantity::Reflectance, Some(entries), b + e, diagonal && terms)
            }
        };
        Ok(all_in_part.then_some(PixelLayout { part: self.part, slots, values_per_pixel, bins, quantity, entries }))
    }
}

/// The index of wavelength `l` among `lambdas` (every λ of the layer was collected there).
fn band_index(lambdas: &[f64], l: f64) -> usize {
    lambdas.iter().position(|x| (x - l).abs() < SAME_WAVELENGTH_NM).expect("every λ was collected")
}

/// The diagonal bands of a bispectral layer and where its reradiation terms go.
struct BispectralBands {
    lambdas: Vec<f64>,
    bins: Bins,
    entries: Vec<(usize, usize)>,
}

/// Where each channel of one part goes in a pixel's values: the bands in order, then (for a
/// bispectral layer) the off-diagonal terms; values no channel fills are 0, as in the cube.
#[derive(Debug, Clone)]
pub(super) struct PixelLayout {
    /// The part that holds every channel.
    pub(super) part: usize,
    /// Per channel of the part, in header order: its slot, when the image uses it.
    pub(super) slots: Vec<Option<usize>>,
    /// Values per pixel.
    pub(super) values_per_pixel: usize,
    /// The bins of the bands (of the diagonal, for a bispectral layer).
    pub(super) bins: Bins,
    /// Radiance or reflectance.
    pub(super) quantity: Quantity,
    /// (λi, λo) band indices of the off-diagonal terms, for a bispectral layer.
    pub(super) entries: Option<Vec<(usize, usize)>>,
}

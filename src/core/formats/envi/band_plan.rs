//! Band centres and widths to the bins of the visible bands, as ENVI's `wavelength` and `fwhm`
//! mean them: each bin is centre ± fwhm/2 (without widths, the midpoints between centres, as for
//! EXR band centres); neighbours that overlap share an edge at the midpoint of their centres;
//! bands wholly outside [`CMF_RANGE_NM`] are left out. ENVI, GeoTIFF's GDAL metadata and EnMAP's
//! band characterisation all give their bands this way, so all three readers plan them here.

use super::units::WavelengthUnit;
use super::BandsError;
use crate::core::spectral::bins::{checked, Bin, BinError, Bins};
use crate::core::spectral::units::CMF_RANGE_NM;

/// Whether a stored sample `raw` is the no-data (fill, ignore) value `no_data`: equal to it, or
/// NaN where the no-data value is NaN. The one rule of ENVI's `data ignore value`, GDAL's and
/// EnMAP's no-data and the HDF5 products' fill values (f32 samples widen to f64 exactly).
///
/// ```
/// use spectone::core::formats::envi::band_plan::is_no_data;
/// assert!(is_no_data(-9999.0, -9999.0) && is_no_data(f64::NAN, f64::NAN));
/// assert!(!is_no_data(f64::NAN, -9999.0) && !is_no_data(0.0, f64::NAN));
/// ```
pub fn is_no_data(raw: f64, no_data: f64) -> bool {
    raw == no_data || (no_data.is_nan() && raw.is_nan())
}

/// The bands to read, sorted by wavelength: their bins and their index in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct BandPlan {
    /// The visible bands' bins in nm.
    pub bins: Bins,
    /// The file's index (from 0) of each bin's band.
    pub file_bands: Vec<usize>,
    /// The bins of the bands wholly outside [`CMF_RANGE_NM`], which carry no colour.
    pub invisible: Vec<Bin>,
    /// Pairs of neighbouring bands whose ± fwhm/2 overlapped.
    pub overlapping: usize,
}

/// Plans the bands of `centres`, strictly increasing values in `unit` (so wavenumbers run from
/// long wavelengths to short), with optional `fwhm` widths in the same unit, one per band.
///
/// Example: centres 400, 500, 900 nm with widths 10, 10, 10 give the bins [395, 405] and
/// [495, 505] and leave 900 nm out as invisible.
///
/// ```
/// use spectone::core::formats::envi::band_plan::plan_bands;
/// use spectone::core::formats::envi::units::WavelengthUnit;
/// let plan = plan_bands(&[400.0, 500.0, 900.0], Some(&[10.0, 10.0, 10.0]), WavelengthUnit::Nanometres).unwrap();
/// assert_eq!(plan.bins.as_slice()[1].lo(), 495.0);
/// assert_eq!((plan.file_bands, plan.invisible.len()), (vec![0, 1], 1));
/// ```
pub fn plan_bands(centres: &[f64], fwhm: Option<&[f64]>, unit: WavelengthUnit) -> Result<BandPlan, BandsError> {
    if let Some((i, w)) = centres.windows(2).enumerate().find(|(_, w)| w[1] <= w[0]) {
        return Err(BandsError::NotIncreasing { band: i + 2, value: w[1], previous: w[0] });
    }
    if let Some(widths) = fwhm {
        if widths.len() != centres.len() {
            return Err(BandsError::WidthCount { widths: widths.len(), bands: centres.len() });
        }
    }
    let mut bins = band_bins(centres, fwhm, unit)?;
    if !unit.increases_with_wavelength() {
        bins.reverse();
    }
    let overlapping = share_overlapping_edges(&mut bins)?;
    let (visible, invisible): (Vec<_>, Vec<_>) =
        bins.into_iter().partition(|(b, _)| b.hi() > CMF_RANGE_NM.0 && b.lo() < CMF_RANGE_NM.1);
    if let ([], Some(first), Some(last)) = (visible.as_slice(), invisible.first(), invisible.last()) {
        return Err(BandsError::NoneVisible { lo: first.0.lo(), hi: last.0.hi() });
    }
    let (bins, file_bands): (Vec<Bin>, Vec<usize>) = visible.into_iter().unzip();
    Ok(BandPlan {
        bins: Bins::new(bins)?,
        file_bands,
        invisible: invisible.into_iter().map(|(b, _)| b).collect(),
        overlapping,
    })
}

/// Moves the shared edge of each overlapping pair of sorted bins to the midpoint of their
/// centres; returns how many pairs overlapped by more than rounding.
fn share_overlapping_edges(bins: &mut [(Bin, usize)]) -> Result<usize, BinError> {
    let centres: Vec<f64> = bins.iter().map(|(b, _)| b.centre()).collect();
    let mut overlapping = 0;
    for i in 1..bins.len() {
        let (prev, next) = (bins[i - 1].0, bins[i].0);
        if next.lo() < prev.hi() {
            let edge = 0.5 * (centres[i - 1] + centres[i]);
            let meet = |index, lo, hi| Bin::new(lo, hi).map_err(|edges| BinError::Band { index, edges });
            bins[i - 1].0 = meet(i - 1, prev.lo(), edge)?;
            bins[i].0 = meet(i, edge, next.hi())?;
            // Edges that meet up to rounding (0.5 + 0.025 vs 0.55 − 0.025 µm) are not an overlap.
            overlapping += usize::from(prev.hi() - next.lo() > 1e-6);
        }
    }
    Ok(overlapping)
}

/// Each band's bin in nm with its file index, in file order: centre ± fwhm/2 when the widths are
/// known, else between the midpoints of neighbouring centres (as for EXR band centres).
fn band_bins(centres: &[f64], fwhm: Option<&[f64]>, unit: WavelengthUnit) -> Result<Vec<(Bin, usize)>, BinError> {
    let limits = |a: f64, b: f64| {
        let (a, b) = (unit.to_nm(a), unit.to_nm(b));
        (a.min(b), a.max(b))
    };
    let bins: Vec<Bin> = match fwhm {
        Some(widths) => checked(centres.iter().zip(widths).map(|(&c, &w)| limits(c - 0.5 * w, c + 0.5 * w)))?,
        None => {
            let mut nm: Vec<f64> = centres.iter().map(|&c| unit.to_nm(c)).collect();
            let reversed = !unit.increases_with_wavelength();
            if reversed {
                nm.reverse();
            }
            let mut bins = Bins::from_centres(&nm, None)?.as_slice().to_vec();
            if reversed {
                bins.reverse();
            }
            bins
        }
    };
    Ok(bins.into_iter().zip(0..).collect())
}

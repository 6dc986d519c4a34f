//! The CIE 2006 2° cone fundamentals l̄, m̄, s̄ (Stockman & Sharpe 2000, embedded from `data/`),
//! the CIE 2015 XYZ functions they define, and observers with one cone moved along the spectrum:
//! the anomalous trichromats of Machado, Oliveira & Fernandes (2009), applied to spectra.

use std::sync::OnceLock;

use super::cmf::{parse_1nm_triple, Cmf};
use super::spectrum::{integrate_product, PiecewiseLinear};

/// One of the three cone classes, in LMS order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cone {
    /// Long-wavelength cones (peak 570 nm in the table).
    L,
    /// Medium-wavelength cones (peak 543 nm).
    M,
    /// Short-wavelength cones (peak 442 nm).
    S,
}

impl Cone {
    /// The cone's position in an LMS triple.
    pub fn index(self) -> usize {
        match self {
            Cone::L => 0,
            Cone::M => 1,
            Cone::S => 2,
        }
    }
}

/// XYZ from LMS for the fundamentals of [`fundamentals`]: the CIE 2015 2° observer
/// (CIE 170-2:2015, eq. 8.1; the matrix of CVRL's "CIE 2012 2-deg XYZ" functions).
///
/// ```
/// # use spectone::core::spectral::cone::{fundamentals, XYZ_FROM_LMS};
/// // ȳ(555 nm) of the CIE 2015 2° table is 0.9994608 (data/SOURCES.md).
/// let lms = fundamentals().each_ref().map(|f| f.eval(555.0));
/// let y: f64 = (0..3).map(|i| XYZ_FROM_LMS[1][i] * lms[i]).sum();
/// assert!((y - 0.9994608).abs() < 2e-6);
/// ```
pub const XYZ_FROM_LMS: [[f64; 3]; 3] =
    [[1.94735469, -1.41445123, 0.36476327], [0.68990272, 0.34832189, 0.0], [0.0, 0.0, 1.93485343]];

/// l̄, m̄, s̄ (energy, linear, each with peak 1), 390–830 nm at 1 nm; parsed on first use.
pub fn fundamentals() -> &'static [PiecewiseLinear; 3] {
    static TABLE: OnceLock<[PiecewiseLinear; 3]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let name = "stockman_sharpe_2deg_lms_1nm.csv";
        let text = include_str!("../../../data/stockman_sharpe_2deg_lms_1nm.csv");
        // Compiled in and checked by `embedded_table_has_its_published_values`: a failure here is
        // a build defect, not user input.
        parse_1nm_triple(name, text).expect("embedded cone fundamentals are valid (checked by unit tests)")
    })
}

/// LMS of unit energy at `lambda` nm (linear between table rows, 0 outside).
pub fn lms_at(lambda: f64) -> [f64; 3] {
    fundamentals().each_ref().map(|f| f.eval(lambda))
}

/// LMS of a white: `∫ c̄·W dλ` for each cone over the table (W = 1, equal-energy E, when `None`).
pub fn lms_of(white: Option<&PiecewiseLinear>) -> [f64; 3] {
    fundamentals().each_ref().map(|f| {
        let (lo, hi) = f.domain();
        integrate_product(f, white, lo, hi)
    })
}

/// One cone's sensitivity moved along the spectrum by `nm` (positive: toward longer wavelengths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeShift {
    /// The anomalous cone.
    pub cone: Cone,
    /// How far its function moves, nm: `c̄'(λ) = c̄(λ − nm)`.
    pub nm: f64,
}

/// The XYZ functions `XYZ_FROM_LMS · (l̄, m̄, s̄)` of the cone observer, with `shift` applied.
///
/// The shifted cone `c̄'(λ) = a·c̄(λ − Δλ)` keeps the table's 1 nm grid (0 beyond its ends) and is
/// scaled by `a` so that its response to `white` is the normal one: the eye stays adapted to the
/// scene's white, as Machado et al. (2009, §3.3) normalise their model so that achromatic
/// stimuli stay achromatic. Without a shift these are the CIE 2015 2° functions (within 2e-6 of
/// [`super::cmf::Observer::Cie2015`]'s table, its rounding).
pub fn cone_observer(shift: Option<ConeShift>, white: Option<&PiecewiseLinear>) -> Cmf {
    let base = fundamentals();
    let lambda = base[0].lambdas().to_vec();
    let mut lms: [Vec<f64>; 3] = base.each_ref().map(|f| f.values().to_vec());
    if let Some(ConeShift { cone, nm }) = shift {
        let f = &base[cone.index()];
        let moved: Vec<f64> = lambda.iter().map(|&l| f.eval(l - nm)).collect();
        let (lo, hi) = f.domain();
        let wanted = integrate_product(f, white, lo, hi);
        let got = PiecewiseLinear::new(lambda.clone(), moved.clone())
            .map_or(0.0, |moved| integrate_product(&moved, white, lo, hi));
        // A white that the shifted cone does not see at all leaves the cone unscaled.
        let scale = if got > 0.0 && (wanted / got).is_finite() { wanted / got } else { 1.0 };
        lms[cone.index()] = moved.into_iter().map(|v| v * scale).collect();
    }
    let xyz = XYZ_FROM_LMS.map(|row| (0..lambda.len()).map(|i| (0..3).map(|c| row[c] * lms[c][i]).sum()).collect());
    // The table's own grid and finite values times finite constants: always a valid observer.
    Cmf::from_samples("CIE 2006 cone fundamentals", lambda, xyz).expect("the cone table's grid and finite values")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::cmf::Observer;

    #[test]
    fn embedded_table_has_its_published_values() {
        // data/SOURCES.md check values.
        assert_eq!(lms_at(475.0), [0.118802, 0.205398, 0.516411]);
        assert_eq!(lms_at(575.0), [0.99231, 0.740291, 0.000175039]);
        assert_eq!(lms_at(660.0), [0.0930085, 0.00730255, 0.0]);
        assert_eq!(fundamentals()[0].domain(), (390.0, 830.0));
    }

    #[test]
    fn the_unshifted_observer_is_the_cie_2015_table() {
        let (ours, table) = (cone_observer(None, None), Observer::Cie2015.cmf());
        for nm in (390..=830).map(f64::from) {
            for (a, b) in ours.at(nm).iter().zip(table.at(nm)) {
                assert!((a - b).abs() < 2.5e-6, "{nm} nm: {a} vs {b}");
            }
        }
    }

    #[test]
    fn a_shifted_cone_moves_and_keeps_its_white() {
        let shift = ConeShift { cone: Cone::L, nm: -20.0 };
        let shifted = cone_observer(Some(shift), None);
        let normal = cone_observer(None, None);
        // ∫x̄, ∫ȳ, ∫z̄ are XYZ_FROM_LMS · LMS(E): the same when the L response to E is kept.
        for (a, b) in shifted.integral(390.0, 830.0).iter().zip(normal.integral(390.0, 830.0)) {
            assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
        }
        // ȳ = 0.68990272 l̄ + 0.34832189 m̄: the L part of ȳ at 540 nm is now l̄(560 nm)·a.
        let y = shifted.at(540.0)[1] - 0.34832189 * lms_at(540.0)[1];
        // The scale a: l̄ moved 20 nm down loses its part below 410 nm (the table starts at 390).
        let a = lms_of(None)[0] / fundamentals()[0].integral(410.0, 830.0);
        assert!(a > 1.0);
        assert!((y - 0.68990272 * lms_at(560.0)[0] * a).abs() < 1e-6, "{y}");
    }
}

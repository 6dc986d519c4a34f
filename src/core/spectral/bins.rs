//! Spectral bins and the exact CMF weights over them.
//!
//! A renderer records radiance per wavelength *bin*. Inside a bin the radiance is taken as
//! constant, so X = K_m·Σᵢ Lᵢ·∫_bin x̄ dλ (the seed page's "break the integral at the bin
//! limits"). [`bin_weights`] precomputes those integrals once per (bins, observer, illuminant).

use thiserror::Error;

use super::cmf::Cmf;
use super::spectrum::{integrate_product, PiecewiseLinear};
use crate::core::readable::Readable;

/// Why a bin list was refused.
#[derive(Debug, Error, PartialEq)]
pub enum BinError {
    /// No bins at all.
    #[error("no spectral bands given")]
    Empty,
    /// One bin's edges were refused (`index` counts from 0, in the order given).
    #[error("band {index}: {edges}")]
    Band { index: usize, edges: EdgeError },
    /// Two bins overlap (after sorting).
    #[error(
        "bands [{}, {}] nm and [{}, {}] nm overlap",
        Readable(.a.lo), Readable(.a.hi), Readable(.b.lo), Readable(.b.hi)
    )]
    Overlap { a: Bin, b: Bin },
    /// Two centres are the same wavelength.
    #[error("duplicate band wavelength {} nm", Readable(*.lambda))]
    Duplicate { lambda: f64 },
    /// A single centre was given with no width to make a bin from.
    #[error("a single band at {} nm needs an explicit width", Readable(*.lambda))]
    SingleWithoutWidth { lambda: f64 },
}

/// Why the edges of one bin were refused.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum EdgeError {
    /// An edge or centre is NaN or infinite.
    #[error("wavelength {value} is not a finite number")]
    NotFinite { value: f64 },
    /// `hi ≤ lo`.
    #[error("[{}, {}] nm is empty or reversed", Readable(*.lo), Readable(*.hi))]
    Reversed { lo: f64, hi: f64 },
}

/// One bin `[lo, hi]` in nm: finite, `lo < hi` (checked by [`Bin::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    lo: f64,
    hi: f64,
}

impl Bin {
    /// The bin from `lo` to `hi` nm; both finite and `lo < hi`.
    pub fn new(lo: f64, hi: f64) -> Result<Self, EdgeError> {
        if let Some(value) = [lo, hi].into_iter().find(|v| !v.is_finite()) {
            return Err(EdgeError::NotFinite { value });
        }
        if hi <= lo {
            return Err(EdgeError::Reversed { lo, hi });
        }
        Ok(Self { lo, hi })
    }

    /// Lower edge, nm.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper edge, nm.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// `hi − lo`, nm.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// `(lo + hi) / 2`, nm.
    pub fn centre(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Whether `lambda` lies in the half-open bin `[lo, hi)`.
    pub fn contains(&self, lambda: f64) -> bool {
        (self.lo..self.hi).contains(&lambda)
    }
}

/// A sorted list of non-overlapping bins (contiguous or with gaps, any widths).
#[derive(Debug, Clone, PartialEq)]
pub struct Bins {
    bins: Vec<Bin>,
}

impl Bins {
    /// Validates `bins` in the order given: they must be sorted and non-overlapping. Use
    /// [`Bins::sorted`] for input in arbitrary order.
    pub fn new(bins: Vec<Bin>) -> Result<Self, BinError> {
        if bins.is_empty() {
            return Err(BinError::Empty);
        }
        if let Some(w) = bins.windows(2).find(|w| w[1].lo < w[0].hi) {
            return Err(BinError::Overlap { a: w[0], b: w[1] });
        }
        Ok(Self { bins })
    }

    /// Bins from `(lo, hi)` limits in nm, in the order given; a refusal names the band's index.
    pub fn from_limits(limits: impl IntoIterator<Item = (f64, f64)>) -> Result<Self, BinError> {
        Self::new(checked(limits)?)
    }

    /// Sorts by lower edge, then validates. Returns the bins and, for each sorted bin, the index
    /// it had in the input, so that band data can be reordered to match.
    pub fn sorted(bins: Vec<Bin>) -> Result<(Self, Vec<usize>), BinError> {
        let mut order: Vec<usize> = (0..bins.len()).collect();
        order.sort_by(|&a, &b| bins[a].lo.total_cmp(&bins[b].lo));
        let sorted = order.iter().map(|&i| bins[i]).collect();
        Ok((Self::new(sorted)?, order))
    }

    /// Contiguous bins between consecutive `edges` (n + 1 edges give n bins).
    pub fn from_edges(edges: &[f64]) -> Result<Self, BinError> {
        if edges.len() < 2 {
            return Err(BinError::Empty);
        }
        Self::from_limits(edges.windows(2).map(|w| (w[0], w[1])))
    }

    /// Bins around sorted band centres: edges are midpoints between neighbours, and the outer bins
    /// extend by half the neighbouring gap. A single centre needs `single_width`.
    ///
    /// Example: centres 400, 410, 430 → [395, 405], [405, 420], [420, 440].
    pub fn from_centres(centres: &[f64], single_width: Option<f64>) -> Result<Self, BinError> {
        if let Some((index, &value)) = centres.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(BinError::Band { index, edges: EdgeError::NotFinite { value } });
        }
        match centres {
            [] => Err(BinError::Empty),
            [c] => {
                let w = single_width.ok_or(BinError::SingleWithoutWidth { lambda: *c })?;
                Self::from_limits([(c - 0.5 * w, c + 0.5 * w)])
            }
            _ => {
                if let Some(w) = centres.windows(2).find(|w| w[1] == w[0]) {
                    return Err(BinError::Duplicate { lambda: w[0] });
                }
                let n = centres.len();
                let mut edges = Vec::with_capacity(n + 1);
                edges.push(centres[0] - 0.5 * (centres[1] - centres[0]));
                edges.extend(centres.windows(2).map(|w| 0.5 * (w[0] + w[1])));
                edges.push(centres[n - 1] + 0.5 * (centres[n - 1] - centres[n - 2]));
                Self::from_edges(&edges)
            }
        }
    }

    /// Uniform contiguous bins of width `step` from `lo` to `hi` (the last bin may be narrower).
    pub fn uniform(lo: f64, hi: f64, step: f64) -> Result<Self, BinError> {
        if !(step > 0.0 && step.is_finite()) {
            return Err(BinError::Band { index: 0, edges: EdgeError::Reversed { lo, hi: lo + step } });
        }
        let count = ((hi - lo) / step - 1e-9).ceil().max(0.0) as usize;
        let edges: Vec<f64> = (0..=count).map(|i| (lo + i as f64 * step).min(hi)).collect();
        Self::from_edges(&edges)
    }

    /// The bins, sorted.
    pub fn as_slice(&self) -> &[Bin] {
        &self.bins
    }

    /// Number of bins (bands).
    pub fn len(&self) -> usize {
        self.bins.len()
    }

    /// Always false: a `Bins` holds at least one bin.
    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// Index of the bin holding `lambda`, if any.
    pub fn find(&self, lambda: f64) -> Option<usize> {
        let i = self.bins.partition_point(|b| b.hi <= lambda);
        (i < self.bins.len() && self.bins[i].contains(lambda)).then_some(i)
    }

    /// Whether every bin has the same width (within 1e-9 nm) and no gaps.
    pub fn is_uniform(&self) -> bool {
        let w = self.bins[0].width();
        self.bins.iter().all(|b| (b.width() - w).abs() < 1e-9)
            && self.bins.windows(2).all(|p| (p[1].lo - p[0].hi).abs() < 1e-9)
    }
}

/// Checked bins from `(lo, hi)` limits, in the order given; a refusal names the band's index.
pub fn checked(limits: impl IntoIterator<Item = (f64, f64)>) -> Result<Vec<Bin>, BinError> {
    limits
        .into_iter()
        .enumerate()
        .map(|(index, (lo, hi))| Bin::new(lo, hi).map_err(|edges| BinError::Band { index, edges }))
        .collect()
}

/// The 3×B weight matrix: `w[b][c] = scale · ∫_{bin b} c̄(λ)·I(λ) dλ` (I = 1 when `None`).
///
/// Integrated exactly over the piecewise-linear CMF (and illuminant), partial 1 nm intervals
/// included; bins outside the table get weight 0. Example (CIE 1931, scale 1, issue #2's
/// independently computed reference): `∫_400^410 (x̄, ȳ, z̄) = (0.2528201, 0.0070009334,
/// 1.202242305)`.
///
/// ```
/// use spectone::core::spectral::bins::{bin_weights, Bins};
/// use spectone::core::spectral::cmf::Observer;
/// let bins = Bins::from_limits([(400.0, 410.0)]).unwrap();
/// let w = bin_weights(&bins, Observer::Cie1931.cmf(), None, 1.0)[0];
/// for (got, want) in w.iter().zip([0.2528201, 0.0070009334, 1.202242305]) {
///     assert!((got - want).abs() < 1e-7 * want, "{got} vs {want}");
/// }
/// ```
pub fn bin_weights(bins: &Bins, cmf: &Cmf, illuminant: Option<&PiecewiseLinear>, scale: f64) -> Vec<[f64; 3]> {
    bins.as_slice()
        .iter()
        .map(|b| cmf.functions().each_ref().map(|f| scale * integrate_product(f, illuminant, b.lo, b.hi)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::cmf::Observer;

    fn close(got: f64, want: f64, rel: f64) {
        assert!((got - want).abs() <= rel * want.abs().max(1e-300), "got {got}, want {want}");
    }

    #[test]
    fn published_bin_integrals() {
        // Reference values from issue #2 (CIE 1931, no 683 factor), computed independently.
        let c = Observer::Cie1931.cmf();
        let cases: [(f64, f64, [f64; 3]); 3] = [
            (400.0, 410.0, [0.2528201, 0.0070009334, 1.202242305]),
            (550.0, 551.0, [0.4411226, 0.99583045, 0.0083925995]),
            (700.0, 780.0, [0.16479765733, 0.05951144937, 0.0]),
        ];
        for (lo, hi, want) in cases {
            let got = bin_weights(&Bins::from_limits([(lo, hi)]).unwrap(), c, None, 1.0)[0];
            for ch in 0..3 {
                close(got[ch], want[ch], 1e-8);
            }
        }
        close(c.integral(380.0, 780.0)[1], 106.85639928288, 1e-12);
    }

    #[test]
    fn partial_and_narrow_bins_add_up() {
        // Splitting a bin anywhere (off-grid, < 1 nm) must not change the total.
        let c = Observer::Cie1931.cmf();
        let whole = c.integral(500.0, 503.0);
        let parts = Bins::from_edges(&[500.0, 500.3, 500.35, 501.9, 503.0]).unwrap();
        let w = bin_weights(&parts, c, None, 1.0);
        for ch in 0..3 {
            let sum: f64 = w.iter().map(|b| b[ch]).sum();
            close(sum, whole[ch], 1e-13);
        }
    }

    #[test]
    fn bins_outside_the_table_have_zero_weight() {
        let c = Observer::Cie1931.cmf();
        let bins = Bins::from_edges(&[200.0, 300.0, 359.0, 361.0, 900.0]).unwrap();
        let w = bin_weights(&bins, c, None, 1.0);
        assert_eq!(w[0], [0.0; 3]);
        assert_eq!(w[1], [0.0; 3]);
        // Half of [359, 361] lies in the table: the exact trapezoid of the first 1 nm step.
        close(w[2][1], 0.5 * (3.917e-06 + 4.393581e-06), 1e-12);
        close(w[3][1], c.integral(361.0, 830.0)[1], 1e-13);
    }

    #[test]
    fn centres_make_midpoint_edges() {
        let b = Bins::from_centres(&[400.0, 410.0, 430.0], None).unwrap();
        let edges: Vec<(f64, f64)> = b.as_slice().iter().map(|b| (b.lo(), b.hi())).collect();
        assert_eq!(edges, [(395.0, 405.0), (405.0, 420.0), (420.0, 440.0)]);
        assert_eq!(Bins::from_centres(&[550.0], None), Err(BinError::SingleWithoutWidth { lambda: 550.0 }));
        assert_eq!(Bins::from_centres(&[550.0], Some(2.0)).unwrap().as_slice()[0], Bin::new(549.0, 551.0).unwrap());
        assert_eq!(Bins::from_centres(&[500.0, 500.0], None), Err(BinError::Duplicate { lambda: 500.0 }));
    }

    #[test]
    fn invalid_bins_are_refused_with_their_index() {
        assert_eq!(Bins::new(vec![]), Err(BinError::Empty));
        assert_eq!(
            Bins::from_limits([(400.0, 410.0), (420.0, 415.0)]).unwrap_err().to_string(),
            "band 1: [420, 415] nm is empty or reversed"
        );
        assert_eq!(
            Bins::from_limits([(400.0, 410.0), (500.0, f64::INFINITY)]).unwrap_err().to_string(),
            "band 1: wavelength inf is not a finite number"
        );
        assert_eq!(
            Bins::from_limits([(400.0, 410.0), (405.0, 415.0)]).unwrap_err().to_string(),
            "bands [400, 410] nm and [405, 415] nm overlap"
        );
        assert_eq!(
            Bins::from_centres(&[1e-30, 1e-30], None).unwrap_err().to_string(),
            "duplicate band wavelength 1e-30 nm"
        );
    }

    #[test]
    fn a_bin_is_finite_and_not_empty() {
        assert!(matches!(Bin::new(f64::NAN, 1.0), Err(EdgeError::NotFinite { .. })));
        assert_eq!(Bin::new(1.0, f64::NEG_INFINITY), Err(EdgeError::NotFinite { value: f64::NEG_INFINITY }));
        assert_eq!(Bin::new(500.0, 500.0), Err(EdgeError::Reversed { lo: 500.0, hi: 500.0 }));
        assert_eq!(Bin::new(510.0, 500.0), Err(EdgeError::Reversed { lo: 510.0, hi: 500.0 }));
        let b = Bin::new(500.0, 510.0).unwrap();
        assert_eq!((b.lo(), b.hi(), b.width(), b.centre()), (500.0, 510.0, 10.0, 505.0));
    }

    #[test]
    fn sorted_reports_the_permutation() {
        let (b, order) = Bins::sorted(checked([(500.0, 510.0), (400.0, 410.0)]).unwrap()).unwrap();
        assert_eq!(order, [1, 0]);
        assert_eq!(b.as_slice()[0].lo(), 400.0);
        assert_eq!(b.find(505.0), Some(1));
        assert_eq!(b.find(450.0), None);
    }

    #[test]
    fn uniform_bins_cover_the_range() {
        let b = Bins::uniform(380.0, 800.0, 40.0).unwrap();
        assert_eq!(b.len(), 11);
        assert_eq!(b.as_slice()[10], Bin::new(780.0, 800.0).unwrap());
        assert!(Bins::uniform(380.0, 800.0, 1.0).unwrap().is_uniform());
    }
}

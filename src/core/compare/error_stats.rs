//! The figures of an [`ErrorMap`]: mean, median, 95th and 99th percentile, maximum, and the share
//! of pixels above a threshold, over the comparable pixels only; the others are counted apart.

use crate::core::compare::ErrorMap;

/// Statistics of the finite values of an error map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// Every pixel of the map.
    pub pixels: usize,
    /// Pixels that could not be compared (NaN): in no statistic below.
    pub invalid: usize,
    /// Arithmetic mean (0 when no pixel was compared, as for every figure below).
    pub mean: f64,
    /// 50th percentile.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest value.
    pub max: f64,
    /// The threshold and the share (0–1) of compared pixels strictly above it, when one is given.
    pub above: Option<(f64, f64)>,
}

impl ErrorStats {
    /// Pixels that entered the statistics.
    pub fn compared(&self) -> usize {
        self.pixels - self.invalid
    }
}

impl ErrorStats {
    /// "mean 1.5, median 1, p95 2.9, p99 2.98, max 3", each figure to four significant digits.
    pub fn figures_line(&self) -> String {
        format!(
            "mean {}, median {}, p95 {}, p99 {}, max {}",
            short_figure(self.mean),
            short_figure(self.median),
            short_figure(self.p95),
            short_figure(self.p99),
            short_figure(self.max)
        )
    }

    /// "33.33% of 3 pixels above 1", when a threshold was given.
    pub fn share_line(&self) -> Option<String> {
        let (threshold, share) = self.above?;
        Some(format!("{:.2}% of {} pixels above {}", 100.0 * share, self.compared(), short_figure(threshold)))
    }
}

/// Four significant digits, scientific notation for very small or large values.
pub fn short_figure(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        let text = format!("{v:.4}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// Computes the statistics of `map`; percentiles interpolate linearly between the two nearest
/// ranks (Hyndman & Fan 1996 definition 7, NumPy's default): with the n finite values sorted,
/// p-th percentile = v[⌊h⌋] + (h − ⌊h⌋)·(v[⌊h⌋+1] − v[⌊h⌋]), h = (n − 1)·p/100.
///
/// Example: values 1, 2, 3, 4 → median 2.5, p95 3.85.
pub fn error_stats(map: &ErrorMap, threshold: Option<f64>) -> ErrorStats {
    let mut finite: Vec<f64> = map.values().iter().filter(|v| v.is_finite()).map(|v| f64::from(*v)).collect();
    finite.sort_by(f64::total_cmp);
    let pixels = map.values().len();
    let invalid = pixels - finite.len();
    let mean = if finite.is_empty() { 0.0 } else { finite.iter().sum::<f64>() / finite.len() as f64 };
    let above = threshold.map(|t| {
        let share = if finite.is_empty() {
            0.0
        } else {
            finite.iter().filter(|v| **v > t).count() as f64 / finite.len() as f64
        };
        (t, share)
    });
    ErrorStats {
        pixels,
        invalid,
        mean,
        median: percentile(&finite, 50.0),
        p95: percentile(&finite, 95.0),
        p99: percentile(&finite, 99.0),
        max: finite.last().copied().unwrap_or(0.0),
        above,
    }
}

/// The `p`-th percentile of sorted values (definition 7); 0 for none.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else { return 0.0 };
    let h = last as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(last);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(values: &[f32]) -> ErrorMap {
        ErrorMap::new(values.len(), 1, values.to_vec()).unwrap()
    }

    #[test]
    fn percentiles_match_numpy() {
        // numpy.percentile([1, 2, 3, 4], [50, 95, 99]) = 2.5, 3.85, 3.97.
        let s = error_stats(&map(&[4.0, 1.0, 3.0, 2.0]), Some(2.0));
        assert_eq!((s.mean, s.median, s.max), (2.5, 2.5, 4.0));
        assert!((s.p95 - 3.85).abs() < 1e-12 && (s.p99 - 3.97).abs() < 1e-12);
        assert_eq!(s.above, Some((2.0, 0.5)));
        // numpy.percentile(range(101), 95) = 95: ranks line up exactly.
        let hundred: Vec<f32> = (0..=100).map(|v| v as f32).collect();
        assert_eq!(error_stats(&map(&hundred), None).p95, 95.0);
    }

    #[test]
    fn nan_pixels_are_counted_apart() {
        let s = error_stats(&map(&[f32::NAN, 1.0, f32::INFINITY, 3.0]), Some(10.0));
        assert_eq!((s.pixels, s.invalid, s.compared()), (4, 2, 2));
        assert_eq!((s.mean, s.median, s.max), (2.0, 2.0, 3.0));
        assert_eq!(s.above, Some((10.0, 0.0)));
    }

    #[test]
    fn no_comparable_pixel_gives_zeros() {
        let s = error_stats(&map(&[f32::NAN; 3]), Some(1.0));
        assert_eq!((s.invalid, s.mean, s.p99, s.max), (3, 0.0, 0.0, 0.0));
        assert_eq!(s.above, Some((1.0, 0.0)));
    }

    #[test]
    fn figures_read_well() {
        assert_eq!(short_figure(0.0), "0");
        assert_eq!(short_figure(2.04250), "2.0425");
        assert_eq!(short_figure(12.5), "12.5");
        assert_eq!(short_figure(3.0e-5), "3.000e-5");
        let s = error_stats(&map(&[f32::NAN, 1.0, 2.0, 3.0]), Some(1.0));
        assert_eq!(s.figures_line(), "mean 2, median 2, p95 2.9, p99 2.98, max 3");
        assert_eq!(s.share_line().as_deref(), Some("66.67% of 3 pixels above 1"));
        assert_eq!(error_stats(&map(&[1.0]), None).share_line(), None);
    }

    #[test]
    fn one_value_is_every_percentile() {
        let s = error_stats(&map(&[0.25]), None);
        assert_eq!((s.median, s.p95, s.p99, s.max, s.above), (0.25, 0.25, 0.25, 0.25, None));
    }
}

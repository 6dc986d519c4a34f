//! Spectral functions with exact semantics, one type per meaning (after pbrt-v4's `spectrum.h`).
//!
//! * [`PiecewiseLinear`]: a tabulated function (CMFs, illuminants), linear between knots, 0 outside.
//! * [`crate::core::spectral::bins::Binned`]: a spectrum constant inside each bin (what a spectral renderer writes).
//! * [`Delta`]: a Dirac impulse at one wavelength (the seed scene).
//!
//! Integrals of products are computed exactly: on every interval between the union of both
//! functions' knots the product of two linear functions is a quadratic, which Simpson's rule
//! integrates without error.

use thiserror::Error;

/// Why a tabulated function was refused.
#[derive(Debug, Error, PartialEq)]
pub enum SpectrumError {
    /// Wavelength and value lists differ in length, or have fewer than two entries.
    #[error("a tabulated spectrum needs at least two (wavelength, value) pairs of equal count, got {lambdas} wavelengths and {values} values")]
    Length { lambdas: usize, values: usize },
    /// A wavelength or value is NaN or infinite.
    #[error("non-finite entry at index {index}: wavelength {lambda}, value {value}")]
    NotFinite { index: usize, lambda: f64, value: f64 },
    /// Wavelengths must strictly increase.
    #[error("wavelengths must strictly increase: {lambda} nm at index {index} follows {previous} nm")]
    NotIncreasing { index: usize, lambda: f64, previous: f64 },
}

/// A function of wavelength given at knots, linear in between and zero outside the knots.
///
/// Invariants (checked by [`PiecewiseLinear::new`]): ≥ 2 knots, strictly increasing, all finite.
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseLinear {
    lambda: Vec<f64>,
    value: Vec<f64>,
}

impl PiecewiseLinear {
    /// Builds the function, validating the knots.
    pub fn new(lambda: Vec<f64>, value: Vec<f64>) -> Result<Self, SpectrumError> {
        if lambda.len() != value.len() || lambda.len() < 2 {
            return Err(SpectrumError::Length { lambdas: lambda.len(), values: value.len() });
        }
        for (index, (&l, &v)) in lambda.iter().zip(&value).enumerate() {
            if !l.is_finite() || !v.is_finite() {
                return Err(SpectrumError::NotFinite { index, lambda: l, value: v });
            }
            if index > 0 && l <= lambda[index - 1] {
                return Err(SpectrumError::NotIncreasing { index, lambda: l, previous: lambda[index - 1] });
            }
        }
        Ok(Self { lambda, value })
    }

    /// The constant function `value` on `[lo, hi]` (0 outside); the illuminant "E" is one of these.
    pub fn constant(lo: f64, hi: f64, value: f64) -> Result<Self, SpectrumError> {
        Self::new(vec![lo, hi], vec![value, value])
    }

    /// Knot wavelengths in nm.
    pub fn lambdas(&self) -> &[f64] {
        &self.lambda
    }

    /// Values at the knots.
    pub fn values(&self) -> &[f64] {
        &self.value
    }

    /// First and last knot: outside this range the function is 0.
    pub fn domain(&self) -> (f64, f64) {
        (self.lambda[0], self.lambda[self.lambda.len() - 1])
    }

    /// The linear interpolant at `lambda`, 0 outside the knots.
    ///
    /// Example (CIE 1931 x̄): `x̄(420.5) = (x̄(420) + x̄(421)) / 2 = 0.1418691`.
    pub fn eval(&self, lambda: f64) -> f64 {
        let (lo, hi) = self.domain();
        if !(lo..=hi).contains(&lambda) {
            return 0.0;
        }
        let i = self.segment(lambda);
        let (l0, l1) = (self.lambda[i], self.lambda[i + 1]);
        let t = (lambda - l0) / (l1 - l0);
        self.value[i] + t * (self.value[i + 1] - self.value[i])
    }

    /// Index `i` of the segment `[λᵢ, λᵢ₊₁]` that holds `lambda` (which must be in the domain).
    fn segment(&self, lambda: f64) -> usize {
        let upper = self.lambda.partition_point(|&l| l <= lambda);
        upper.clamp(1, self.lambda.len() - 1) - 1
    }

    /// ∫_lo^hi f(λ) dλ, exact for the piecewise-linear function.
    pub fn integral(&self, lo: f64, hi: f64) -> f64 {
        integrate_product(self, None, lo, hi)
    }
}

/// ∫_lo^hi a(λ)·b(λ) dλ exactly (b = 1 when `None`). `lo > hi` gives the negative integral.
///
/// Both functions are linear between the union of their knots, so the product is quadratic
/// on each piece and Simpson's rule (h/6)(f₀ + 4f½ + f₁) is exact there.
pub fn integrate_product(a: &PiecewiseLinear, b: Option<&PiecewiseLinear>, lo: f64, hi: f64) -> f64 {
    if lo > hi {
        return -integrate_product(a, b, hi, lo);
    }
    let (mut start, mut end) = a.domain();
    if let Some(b) = b {
        let (b0, b1) = b.domain();
        start = start.max(b0);
        end = end.min(b1);
    }
    let (lo, hi) = (lo.max(start), hi.min(end));
    if lo >= hi {
        return 0.0;
    }
    let mut cuts: Vec<f64> = a.lambda.iter().copied().filter(|&l| l > lo && l < hi).collect();
    if let Some(b) = b {
        cuts.extend(b.lambda.iter().copied().filter(|&l| l > lo && l < hi));
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
    }
    let product = |l: f64| a.eval(l) * b.map_or(1.0, |b| b.eval(l));
    let mut total = 0.0;
    let mut left = lo;
    for right in cuts.into_iter().chain(std::iter::once(hi)) {
        // Evaluate just inside the piece so that a knot's own side is used at discontinuities.
        let h = right - left;
        let f0 = piece_value(a, b, left, right, 0.0);
        let f1 = piece_value(a, b, left, right, 1.0);
        let fm = product(0.5 * (left + right));
        total += h / 6.0 * (f0 + 4.0 * fm + f1);
        left = right;
    }
    total
}

/// The product a·b at fraction `t` of the piece `[left, right]`, taken from inside the piece.
///
/// At the domain edge the function jumps to 0; evaluating the piece's own linear segment keeps
/// the edge value instead of the value outside.
fn piece_value(a: &PiecewiseLinear, b: Option<&PiecewiseLinear>, left: f64, right: f64, t: f64) -> f64 {
    let inside = |f: &PiecewiseLinear| {
        let mid = 0.5 * (left + right);
        let i = f.segment(mid);
        let (l0, l1) = (f.lambda[i], f.lambda[i + 1]);
        let lambda = left + t * (right - left);
        let s = (lambda - l0) / (l1 - l0);
        f.value[i] + s * (f.value[i + 1] - f.value[i])
    };
    inside(a) * b.map_or(1.0, inside)
}

/// A Dirac impulse of `energy` (W·m⁻²·sr⁻¹, integrated over λ) at `lambda` nm.
///
/// ∫ f(λ)·energy·δ(λ − λ₀) dλ = energy·f(λ₀) (Glassner, *Principles of Digital Image
/// Synthesis* vol. 1, pp. 148–152, as cited by the seed page).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delta {
    /// Position of the impulse, nm.
    pub lambda: f64,
    /// Integrated radiance carried by the impulse.
    pub energy: f64,
}

impl Delta {
    /// ∫ f·δ = energy · f(λ₀).
    pub fn integrate(&self, f: &PiecewiseLinear) -> f64 {
        self.energy * f.eval(self.lambda)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> PiecewiseLinear {
        PiecewiseLinear::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 0.0]).unwrap()
    }

    #[test]
    fn eval_interpolates_and_is_zero_outside() {
        let f = ramp();
        assert_eq!(f.eval(0.5), 1.0);
        assert_eq!(f.eval(2.0), 1.0);
        assert_eq!(f.eval(3.0), 0.0);
        assert_eq!(f.eval(-0.1), 0.0);
        assert_eq!(f.eval(3.1), 0.0);
    }

    #[test]
    fn integral_of_triangle_is_exact() {
        // Triangle of base 3 and height 2: area 3. Half of the first leg: 0.25.
        let f = ramp();
        assert!((f.integral(-5.0, 5.0) - 3.0).abs() < 1e-15);
        assert!((f.integral(0.0, 0.5) - 0.25).abs() < 1e-15);
        assert!((f.integral(0.5, 0.0) + 0.25).abs() < 1e-15);
    }

    #[test]
    fn product_integral_is_exact_for_quadratics() {
        // ∫0^1 x·x dx = 1/3 with a = b = x on [0,1].
        let x = PiecewiseLinear::new(vec![0.0, 1.0], vec![0.0, 1.0]).unwrap();
        assert!((integrate_product(&x, Some(&x), 0.0, 1.0) - 1.0 / 3.0).abs() < 1e-15);
        // Constant 2 on [0.5, 4] times the triangle: 2·(3 − ∫0^0.5 2x dx) = 2·(3 − 0.25).
        let c = PiecewiseLinear::constant(0.5, 4.0, 2.0).unwrap();
        assert!((integrate_product(&ramp(), Some(&c), -1.0, 9.0) - 5.5).abs() < 1e-14);
    }

    #[test]
    fn constructor_validates() {
        assert!(matches!(PiecewiseLinear::new(vec![0.0], vec![1.0]), Err(SpectrumError::Length { .. })));
        assert!(matches!(
            PiecewiseLinear::new(vec![0.0, 0.0], vec![1.0, 1.0]),
            Err(SpectrumError::NotIncreasing { .. })
        ));
        assert!(matches!(
            PiecewiseLinear::new(vec![0.0, 1.0], vec![f64::NAN, 1.0]),
            Err(SpectrumError::NotFinite { .. })
        ));
    }

    #[test]
    fn delta_samples_the_function() {
        let d = Delta { lambda: 0.5, energy: 3.0 };
        assert_eq!(d.integrate(&ramp()), 3.0);
    }
}

//! Ways of turning a binned spectrum into CIE XYZ: the exact reference and the shortcuts tools use.
//!
//! Every method here produces a 3×B weight matrix (`w[b] = ∫_bin c̄·I dλ`, approximated one way or
//! another); [`crate::core::spectral::xyz::integrate_with`] then multiplies it with each pixel's bands. The
//! methods differ only in how the weights are found (microseconds, once per image) and in the
//! accumulator precision, so their cost per pixel is the same except for `exact-f32`.
//!
//! | method | weight of bin `[lo, hi)` |
//! |---|---|
//! | `exact` | `∫_lo^hi c̄ dλ` of the piecewise-linear 1 nm table (the reference) |
//! | `exact-f32` | as `exact`, accumulated in f32 instead of f64 |
//! | `midpoint` | `c̄((lo + hi)/2)·(hi − lo)` |
//! | `riemann5`, `riemann10` | `Δλ·Σ c̄(λⱼ)` over the table rows λⱼ ∈ `[lo, hi)` on a 5 / 10 nm grid |
//! | `wyman-multi`, `wyman-single` | `∫_lo^hi` of the Wyman–Sloan–Shirley 2013 analytic fit, via erf |

use super::bins::{bin_weights, Bins};
use super::cmf::Cmf;
use super::spectrum::{integrate_product, PiecewiseLinear};
use super::units::K_M;
use crate::core::choice::named_choice;
use crate::core::spectral::image::SpectralImage;

/// How the XYZ weights of a binned spectrum are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum IntegrationMethod {
    /// Exact integral of the piecewise-linear CMF (× illuminant) over each bin ([`bin_weights`]);
    /// the reference every other method is compared with. The default.
    #[default]
    Exact,
    /// The exact weights, but each pixel's sum accumulated in f32 (what a GPU or a naive loop does).
    ExactF32,
    /// The CMF at the bin centre times the bin width (the midpoint rule, one sample per bin).
    Midpoint,
    /// The CMF table subsampled at 5 nm, Riemann sum: what `colour-science`'s
    /// `sd_to_XYZ_integration` and many renderers do after resampling the spectrum to the table.
    Riemann5,
    /// As [`IntegrationMethod::Riemann5`] with a 10 nm table.
    Riemann10,
    /// Wyman, Sloan & Shirley 2013, multi-lobe piecewise-Gaussian fit (eq. 2), integrated exactly.
    WymanMulti,
    /// Wyman, Sloan & Shirley 2013, single-lobe fit (eq. 3), integrated exactly.
    WymanSingle,
}

impl IntegrationMethod {
    /// Every method, reference first.
    pub const ALL: [IntegrationMethod; 7] = [
        IntegrationMethod::Exact,
        IntegrationMethod::ExactF32,
        IntegrationMethod::Midpoint,
        IntegrationMethod::Riemann5,
        IntegrationMethod::Riemann10,
        IntegrationMethod::WymanMulti,
        IntegrationMethod::WymanSingle,
    ];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            IntegrationMethod::Exact => "exact",
            IntegrationMethod::ExactF32 => "exact-f32",
            IntegrationMethod::Midpoint => "midpoint",
            IntegrationMethod::Riemann5 => "riemann5",
            IntegrationMethod::Riemann10 => "riemann10",
            IntegrationMethod::WymanMulti => "wyman-multi",
            IntegrationMethod::WymanSingle => "wyman-single",
        }
    }

    /// One-line description for menus and reports.
    pub fn label(self) -> &'static str {
        match self {
            IntegrationMethod::Exact => "exact bin integral (reference)",
            IntegrationMethod::ExactF32 => "exact weights, f32 accumulation",
            IntegrationMethod::Midpoint => "CMF at bin centre × width",
            IntegrationMethod::Riemann5 => "5 nm CMF table, Riemann sum",
            IntegrationMethod::Riemann10 => "10 nm CMF table, Riemann sum",
            IntegrationMethod::WymanMulti => "Wyman 2013 multi-lobe fit (CIE 1931 only)",
            IntegrationMethod::WymanSingle => "Wyman 2013 single-lobe fit (CIE 1931 only)",
        }
    }

    /// The accumulator precision this method uses.
    pub fn accumulation(self) -> Accumulation {
        match self {
            IntegrationMethod::ExactF32 => Accumulation::F32,
            _ => Accumulation::F64,
        }
    }

    /// The 3×B weights `scale·≈∫_bin c̄·I dλ` for `bins` (I = 1 when `illuminant` is `None`).
    ///
    /// The Wyman fits approximate the CIE 1931 observer whatever `cmf` is; they are integrated
    /// over the whole bin (the fits have no table range). With an illuminant, their product with
    /// the piecewise-linear illuminant is integrated by 4-point Gauss–Legendre quadrature on every
    /// piece between illuminant knots, at most 1 nm long (relative error < 1e-12).
    pub fn bin_weights(
        self,
        bins: &Bins,
        cmf: &Cmf,
        illuminant: Option<&PiecewiseLinear>,
        scale: f64,
    ) -> Vec<[f64; 3]> {
        let light = |lambda: f64| illuminant.map_or(1.0, |i| i.eval(lambda));
        match self {
            IntegrationMethod::Exact | IntegrationMethod::ExactF32 => bin_weights(bins, cmf, illuminant, scale),
            IntegrationMethod::Midpoint => bins
                .as_slice()
                .iter()
                .map(|b| {
                    let c = b.centre();
                    cmf.at(c).map(|v| scale * v * light(c) * b.width())
                })
                .collect(),
            IntegrationMethod::Riemann5 => riemann_weights(bins, cmf, illuminant, 5.0, scale),
            IntegrationMethod::Riemann10 => riemann_weights(bins, cmf, illuminant, 10.0, scale),
            IntegrationMethod::WymanMulti | IntegrationMethod::WymanSingle => {
                let fit = if self == IntegrationMethod::WymanMulti { WymanFit::Multi } else { WymanFit::Single };
                bins.as_slice()
                    .iter()
                    .map(|b| {
                        let w = match illuminant {
                            None => fit.integral(b.lo(), b.hi()),
                            Some(i) => fit.integral_with(i, b.lo(), b.hi()),
                        };
                        w.map(|v| scale * v)
                    })
                    .collect()
            }
        }
    }

    /// The weights of `image` by this method: `≈∫_bin c̄·I dλ` scaled by `K_M` for radiance
    /// (`light` is `None`), or by `1/∫ȳ·I` of the exact table for reflectance under `light`, so
    /// that a perfect white reflector has Y = 1 (CIE 015:2018 eq. 7.3 with k = 1/∫ȳI) and every
    /// method is compared on the same scale.
    pub fn weights(self, image: &SpectralImage, cmf: &Cmf, light: Option<&PiecewiseLinear>) -> XyzWeights {
        self.weights_for_bins(image.bins(), cmf, light)
    }

    /// [`Self::weights`] for bins alone, for a cube that is streamed from its file and never held.
    pub fn weights_for_bins(self, bins: &Bins, cmf: &Cmf, light: Option<&PiecewiseLinear>) -> XyzWeights {
        let scale = match light {
            None => K_M,
            Some(light) => {
                let (lo, hi) = cmf.domain();
                let white_y = integrate_product(&cmf.functions()[1], Some(light), lo, hi);
                if white_y > 0.0 {
                    1.0 / white_y
                } else {
                    0.0
                }
            }
        };
        XyzWeights { weights: self.bin_weights(bins, cmf, light, scale) }
    }
}

/// The 3×B matrix that turns one pixel's band densities into XYZ.
#[derive(Debug, Clone, PartialEq)]
pub struct XyzWeights {
    /// `weights[b] = [w_X, w_Y, w_Z]` for band `b`.
    pub weights: Vec<[f64; 3]>,
}

impl XyzWeights {
    /// What a value of 1 in every band integrates to, Σ of the weights: under an illuminant, the
    /// XYZ of a perfect white reflector in this image's bands.
    pub fn of_ones(&self) -> [f64; 3] {
        self.weights.iter().fold([0.0; 3], |s, w| [s[0] + w[0], s[1] + w[1], s[2] + w[2]])
    }
}

/// Precision of each pixel's running sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Accumulation {
    /// f64 sums (the default): no precision lost even over hundreds of 1 nm bands.
    #[default]
    F64,
    /// f32 sums, as a GPU shader or a naive loop would; a finite pixel whose sum overflows f32
    /// becomes non-finite and is counted as such.
    F32,
}

/// Riemann sum on a coarse copy of the table: the rows λⱼ = first multiple of `step` in the table,
/// then every `step` nm; each row stands for `step` nm, and goes to the bin that holds it (half-open
/// `[lo, hi)`). `w_b = scale·step·Σ_{λⱼ ∈ b} c̄(λⱼ)·I(λⱼ)`.
///
/// This is what a tool does when it resamples the spectrum onto a 5 or 10 nm CMF table by point
/// sampling (ASTM E308 §7.2 "weighting by the CMF at the measurement interval", without its
/// bandpass correction). A bin narrower than `step` may hold no row and get weight 0.
fn riemann_weights(
    bins: &Bins,
    cmf: &Cmf,
    illuminant: Option<&PiecewiseLinear>,
    step: f64,
    scale: f64,
) -> Vec<[f64; 3]> {
    let (lo, hi) = cmf.domain();
    let first = (lo / step).ceil() * step;
    let mut weights = vec![[0.0; 3]; bins.len()];
    let rows = ((hi - first) / step).floor() as usize;
    for j in 0..=rows {
        let lambda = first + j as f64 * step;
        if let Some(b) = bins.find(lambda) {
            let light = illuminant.map_or(1.0, |i| i.eval(lambda));
            let c = cmf.at(lambda);
            for (w, v) in weights[b].iter_mut().zip(c) {
                *w += scale * step * v * light;
            }
        }
    }
    weights
}

/// One lobe of a Wyman–Sloan–Shirley fit.
#[derive(Debug, Clone, Copy)]
enum Lobe {
    /// `a·exp(−½((λ − μ)·s)²)` with `s = inv_left` for λ < μ, `inv_right` otherwise (eq. 2).
    Piecewise { a: f64, mu: f64, inv_left: f64, inv_right: f64 },
    /// `a·exp(−½((λ − μ)/σ)²)` (eq. 3, x̄).
    Gaussian { a: f64, mu: f64, sigma: f64 },
    /// `a·exp(−½((ln λ − ln μ)/s)²)` (eq. 3, ȳ and z̄).
    LogNormal { a: f64, mu: f64, s: f64 },
}

/// √(π/2).
const SQRT_HALF_PI: f64 = 1.253_314_137_315_500_3;

impl Lobe {
    fn eval(self, lambda: f64) -> f64 {
        match self {
            Lobe::Piecewise { a, mu, inv_left, inv_right } => {
                let t = (lambda - mu) * if lambda < mu { inv_left } else { inv_right };
                a * (-0.5 * t * t).exp()
            }
            Lobe::Gaussian { a, mu, sigma } => {
                let t = (lambda - mu) / sigma;
                a * (-0.5 * t * t).exp()
            }
            Lobe::LogNormal { a, mu, s } => {
                if lambda <= 0.0 {
                    return 0.0;
                }
                let t = (lambda.ln() - mu.ln()) / s;
                a * (-0.5 * t * t).exp()
            }
        }
    }

    /// ∫_lo^hi of the lobe, in closed form with erf.
    ///
    /// Gaussian: `σ·√(π/2)·[erf((λ − μ)/(σ√2))]`. Log-normal: with u = ln λ, dλ = eᵘ du and
    /// completing the square, `μ·e^{s²/2}·s·√(π/2)·[erf((ln λ − ln μ − s²)/(s√2))]`.
    fn integral(self, lo: f64, hi: f64) -> f64 {
        let gauss = |a: f64, mu: f64, sigma: f64, lo: f64, hi: f64| {
            let r = sigma * std::f64::consts::SQRT_2;
            a * sigma * SQRT_HALF_PI * (libm::erf((hi - mu) / r) - libm::erf((lo - mu) / r))
        };
        match self {
            Lobe::Piecewise { a, mu, inv_left, inv_right } => {
                let left = if lo < mu { gauss(a, mu, 1.0 / inv_left, lo, hi.min(mu)) } else { 0.0 };
                let right = if hi > mu { gauss(a, mu, 1.0 / inv_right, lo.max(mu), hi) } else { 0.0 };
                left + right
            }
            Lobe::Gaussian { a, mu, sigma } => gauss(a, mu, sigma, lo, hi),
            Lobe::LogNormal { a, mu, s } => {
                let (lo, hi) = (lo.max(f64::MIN_POSITIVE), hi.max(f64::MIN_POSITIVE));
                let m = mu.ln() + s * s;
                let r = s * std::f64::consts::SQRT_2;
                a * mu
                    * (0.5 * s * s).exp()
                    * s
                    * SQRT_HALF_PI
                    * (libm::erf((hi.ln() - m) / r) - libm::erf((lo.ln() - m) / r))
            }
        }
    }
}

/// The two analytic fits of Wyman, Sloan & Shirley, "Simple Analytic Approximations to the CIE
/// XYZ Color Matching Functions", JCGT 2(2), 2013, to the CIE 1931 2° observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WymanFit {
    /// Eq. 2: three piecewise Gaussians for x̄, two each for ȳ and z̄; the inverse widths are the
    /// paper's Listing 1 (e.g. 0.0624 = 1/16.0).
    Multi,
    /// Eq. 3: two Gaussians for x̄, one log-normal lobe each for ȳ and z̄.
    Single,
}

impl WymanFit {
    fn lobes(self) -> [&'static [Lobe]; 3] {
        use Lobe::{Gaussian, LogNormal, Piecewise};
        const MULTI_X: [Lobe; 3] = [
            Piecewise { a: 1.056, mu: 599.8, inv_left: 0.0264, inv_right: 0.0323 },
            Piecewise { a: 0.362, mu: 442.0, inv_left: 0.0624, inv_right: 0.0374 },
            Piecewise { a: -0.065, mu: 501.1, inv_left: 0.0490, inv_right: 0.0382 },
        ];
        const MULTI_Y: [Lobe; 2] = [
            Piecewise { a: 0.821, mu: 568.8, inv_left: 0.0213, inv_right: 0.0247 },
            Piecewise { a: 0.286, mu: 530.9, inv_left: 0.0613, inv_right: 0.0322 },
        ];
        const MULTI_Z: [Lobe; 2] = [
            Piecewise { a: 1.217, mu: 437.0, inv_left: 0.0845, inv_right: 0.0278 },
            Piecewise { a: 0.681, mu: 459.0, inv_left: 0.0385, inv_right: 0.0725 },
        ];
        const SINGLE_X: [Lobe; 2] =
            [Gaussian { a: 1.065, mu: 595.8, sigma: 33.33 }, Gaussian { a: 0.366, mu: 446.8, sigma: 19.44 }];
        const SINGLE_Y: [Lobe; 1] = [LogNormal { a: 1.014, mu: 556.3, s: 0.075 }];
        const SINGLE_Z: [Lobe; 1] = [LogNormal { a: 1.839, mu: 449.8, s: 0.051 }];
        match self {
            WymanFit::Multi => [&MULTI_X, &MULTI_Y, &MULTI_Z],
            WymanFit::Single => [&SINGLE_X, &SINGLE_Y, &SINGLE_Z],
        }
    }

    /// (x̄, ȳ, z̄) of the fit at `lambda` nm.
    ///
    /// Example: multi-lobe at 600 nm → (1.0559263, 0.6341359, 4.23135e-5); the table has
    /// (1.0622, 0.631, 0.0008).
    pub fn at(self, lambda: f64) -> [f64; 3] {
        self.lobes().map(|lobes| lobes.iter().map(|l| l.eval(lambda)).sum::<f64>())
    }

    /// (∫x̄, ∫ȳ, ∫z̄) of the fit over `[lo, hi]` nm, exactly (erf).
    ///
    /// Example: multi-lobe over [400, 410] → (0.269571, 0.0190628, 1.175092); the exact table
    /// integral is (0.252820, 0.0070009, 1.202242).
    pub fn integral(self, lo: f64, hi: f64) -> [f64; 3] {
        self.lobes().map(|lobes| lobes.iter().map(|l| l.integral(lo, hi)).sum::<f64>())
    }

    /// ∫_lo^hi c̄_fit·I dλ by 4-point Gauss–Legendre on pieces split at the illuminant's knots and
    /// at most 1 nm long (I is linear on each piece, the fit smooth but for a kink at each μ).
    pub fn integral_with(self, illuminant: &PiecewiseLinear, lo: f64, hi: f64) -> [f64; 3] {
        // Abramowitz & Stegun 25.4.30: nodes ±0.3399810436, ±0.8611363116 on [−1, 1].
        const NODES: [f64; 4] =
            [-0.861_136_311_594_052_6, -0.339_981_043_584_856_3, 0.339_981_043_584_856_3, 0.861_136_311_594_052_6];
        const WEIGHTS: [f64; 4] =
            [0.347_854_845_137_453_9, 0.652_145_154_862_546_1, 0.652_145_154_862_546_1, 0.347_854_845_137_453_9];
        let (i_lo, i_hi) = illuminant.domain();
        let (lo, hi) = (lo.max(i_lo), hi.min(i_hi));
        let mut total = [0.0; 3];
        if lo >= hi {
            return total;
        }
        let mut cuts: Vec<f64> = illuminant.lambdas().iter().copied().filter(|&l| l > lo && l < hi).collect();
        for lobes in self.lobes() {
            cuts.extend(lobes.iter().filter_map(|l| match *l {
                Lobe::Piecewise { mu, .. } if mu > lo && mu < hi => Some(mu),
                _ => None,
            }));
        }
        cuts.push(hi);
        cuts.sort_by(f64::total_cmp);
        let mut left = lo;
        for right in cuts {
            let pieces = ((right - left).ceil() as usize).max(1);
            let h = (right - left) / pieces as f64;
            for p in 0..pieces {
                let (a, b) = (left + p as f64 * h, left + (p + 1) as f64 * h);
                // Evaluate the illuminant inside the piece, away from a discontinuous knot.
                for (x, w) in NODES.iter().zip(WEIGHTS) {
                    let lambda = 0.5 * (a + b) + 0.5 * (b - a) * x;
                    let v = self.at(lambda);
                    let light = illuminant.eval(lambda);
                    for (t, c) in total.iter_mut().zip(v) {
                        *t += 0.5 * (b - a) * w * c * light;
                    }
                }
            }
            left = right;
        }
        total
    }
}

named_choice!(IntegrationMethod, "integration method");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::cmf::Observer;

    fn close(got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol * want.abs().max(1e-300), "got {got}, want {want}");
    }

    fn one_bin(lo: f64, hi: f64) -> Bins {
        Bins::from_limits([(lo, hi)]).unwrap()
    }

    fn weights(m: IntegrationMethod, lo: f64, hi: f64) -> [f64; 3] {
        m.bin_weights(&one_bin(lo, hi), Observer::Cie1931.cmf(), None, 1.0)[0]
    }

    #[test]
    fn midpoint_is_the_centre_value_times_width() {
        // CIE 1931 at 405 nm (data/cie_1931_2deg_1nm.csv): (0.02319, 0.00064, 0.1102).
        let w = weights(IntegrationMethod::Midpoint, 400.0, 410.0);
        for (g, want) in w.iter().zip([0.2319, 0.0064, 1.102]) {
            close(*g, want, 1e-12);
        }
    }

    #[test]
    fn riemann_sums_the_coarse_rows_inside_the_bin() {
        // [400, 410) holds the 5 nm rows 400 and 405, and the 10 nm row 400 only.
        let w5 = weights(IntegrationMethod::Riemann5, 400.0, 410.0);
        for (g, want) in
            w5.iter().zip([5.0 * (0.01431 + 0.02319), 5.0 * (0.000396 + 0.00064), 5.0 * (0.06785001 + 0.1102)])
        {
            close(*g, want, 1e-12);
        }
        let w10 = weights(IntegrationMethod::Riemann10, 400.0, 410.0);
        close(w10[1], 10.0 * 0.000396, 1e-12);
        // A 1 nm bin between rows gets nothing: the aliasing of point sampling.
        assert_eq!(weights(IntegrationMethod::Riemann5, 551.0, 552.0), [0.0; 3]);
        // With an illuminant: D65 at 555 nm is 102.023.
        let d65 = crate::core::spectral::illuminant::Illuminant::D65.spectrum().unwrap();
        let w =
            IntegrationMethod::Riemann5.bin_weights(&one_bin(553.0, 557.0), Observer::Cie1931.cmf(), Some(&d65), 1.0);
        close(w[0][1], 5.0 * 1.0 * 102.023, 1e-12);
    }

    #[test]
    fn wyman_point_values_match_python() {
        // numpy evaluation of the paper's formulas: scripts/reference_wyman.py.
        let m = WymanFit::Multi.at(600.0);
        for (g, w) in m.iter().zip([1.0559262692943967, 0.6341359279753237, 4.231350879691207e-05]) {
            close(*g, w, 1e-13);
        }
        let s = WymanFit::Single.at(441.5);
        for (g, w) in s.iter().zip([0.3526710523649226, 0.008785744492542652, 1.720367134385283]) {
            close(*g, w, 1e-13);
        }
    }

    #[test]
    fn wyman_bin_integrals_match_dense_quadrature() {
        // scripts/reference_wyman.py: composite Simpson, 2·10⁶ intervals, independent of erf.
        let cases: [(WymanFit, f64, f64, [f64; 3]); 6] = [
            (WymanFit::Multi, 400.0, 410.0, [0.26957100165669184, 0.019062818348969317, 1.1750920325656997]),
            (WymanFit::Multi, 437.0, 459.0, [7.491413309346636, 0.6934640615914948, 38.56249576640226]),
            (WymanFit::Multi, 360.0, 830.0, [106.71446217381352, 106.94617150055824, 106.85545427039675]),
            (WymanFit::Single, 400.0, 410.0, [0.37712661369442374, 0.0014070736009681678, 2.2836163428884295]),
            (WymanFit::Single, 550.0, 551.0, [0.42290062101227077, 1.00412304021536, 0.000720363465493391]),
            (WymanFit::Single, 360.0, 830.0, [106.81109426450665, 106.3456263630887, 105.88243586810368]),
        ];
        for (fit, lo, hi, want) in cases {
            let got = fit.integral(lo, hi);
            for ch in 0..3 {
                close(got[ch], want[ch], 1e-9);
            }
        }
        // The whole fit integrates close to the CIE table's ∫ȳ = 106.856 (the paper's design aim).
        close(WymanFit::Multi.integral(360.0, 830.0)[1], 106.856, 1e-3);
    }

    #[test]
    fn wyman_with_flat_light_equals_the_closed_form() {
        let e = PiecewiseLinear::constant(300.0, 900.0, 2.0).unwrap();
        for fit in [WymanFit::Multi, WymanFit::Single] {
            let q = fit.integral_with(&e, 437.3, 611.9);
            let exact = fit.integral(437.3, 611.9);
            for ch in 0..3 {
                close(q[ch], 2.0 * exact[ch], 1e-11);
            }
        }
    }

    #[test]
    fn exact_methods_are_the_reference_weights() {
        let w = weights(IntegrationMethod::ExactF32, 400.0, 410.0);
        for (g, want) in w.iter().zip([0.2528201, 0.0070009334, 1.202242305]) {
            close(*g, want, 1e-8);
        }
        assert_eq!(IntegrationMethod::ExactF32.accumulation(), Accumulation::F32);
        assert_eq!(IntegrationMethod::Midpoint.accumulation(), Accumulation::F64);
    }

    #[test]
    fn names_roundtrip() {
        for m in IntegrationMethod::ALL {
            assert_eq!(m.id().parse::<IntegrationMethod>(), Ok(m));
        }
        assert!("simpson".parse::<IntegrationMethod>().unwrap_err().to_string().contains("wyman-single"));
    }
}

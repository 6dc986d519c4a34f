//! Colour differences: CIELAB, CIEDE2000, and the image-level error a gamut mapping makes.
//!
//! The error of a mapping is ΔE2000 between the unmapped colour (linear RGB with channels
//! outside [0, 1], i.e. the tone-mapped XYZ) and the mapped one, both in CIELAB relative to the
//! display white (RGB = 1, 1, 1; illuminant E for the seed primaries, D65 for sRGB).
//! Non-finite differences are never accumulated, so one bad pixel cannot poison the mean.

use super::colorspace::{mul, RgbSpace};

/// A colour in CIELAB (L* 0–100 for reflective colours; unbounded for the unmapped ones).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lab {
    /// Lightness L*.
    pub l: f64,
    /// a*.
    pub a: f64,
    /// b*.
    pub b: f64,
}

/// CIE 1976 L*a*b* of `xyz` relative to `white` (CIE 015:2018 eqs. 8.1–8.3, with the linear
/// segment f(t) = t/(3δ²) + 4/29 for t ≤ δ³, δ = 6/29, which also serves negative t).
///
/// Example (colour-science `XYZ_to_Lab`): XYZ (0.5, 0.4, 0.3), white E → (69.4695, 28.4471, 13.4747).
pub fn lab_from_xyz(xyz: [f64; 3], white: [f64; 3]) -> Lab {
    const DELTA: f64 = 6.0 / 29.0;
    let f = |t: f64| if t > DELTA * DELTA * DELTA { t.cbrt() } else { t / (3.0 * DELTA * DELTA) + 4.0 / 29.0 };
    let [fx, fy, fz] = [f(xyz[0] / white[0]), f(xyz[1] / white[1]), f(xyz[2] / white[2])];
    Lab { l: 116.0 * fy - 16.0, a: 500.0 * (fx - fy), b: 200.0 * (fy - fz) }
}

/// CIEDE2000 colour difference with k_L = k_C = k_H = 1.
///
/// Source: CIE 142-2001; implementation notes and test data from G. Sharma, W. Wu, E. N. Dalal,
/// "The CIEDE2000 color-difference formula: implementation notes, supplementary test data, and
/// mathematical observations", Color Res. Appl. 30(1), 2005, eqs. (1)–(22). Hue angles follow
/// their notes: h′ = 0 when a′ = b′ = 0, and the mean hue uses the |Δh′| > 180° rule.
///
/// Example (Sharma et al. 2005, Table 1, pair 1): (50, 2.6772, −79.7751) vs (50, 0, −82.7485)
/// → 2.0425.
///
/// ```
/// use spectone::core::colour::delta_e::{delta_e_2000, Lab};
/// let d = delta_e_2000(Lab { l: 50.0, a: 2.6772, b: -79.7751 }, Lab { l: 50.0, a: 0.0, b: -82.7485 });
/// assert!((d - 2.0425).abs() < 5e-5, "{d}");
/// ```
pub fn delta_e_2000(lab1: Lab, lab2: Lab) -> f64 {
    use std::f64::consts::PI;
    let deg = PI / 180.0;
    let c1 = lab1.a.hypot(lab1.b);
    let c2 = lab2.a.hypot(lab2.b);
    let c_mean = 0.5 * (c1 + c2);
    let c7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let a1 = (1.0 + g) * lab1.a;
    let a2 = (1.0 + g) * lab2.a;
    let c1p = a1.hypot(lab1.b);
    let c2p = a2.hypot(lab2.b);
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            b.atan2(a).rem_euclid(2.0 * PI)
        }
    };
    let h1p = hue(lab1.b, a1);
    let h2p = hue(lab2.b, a2);

    let dl = lab2.l - lab1.l;
    let dc = c2p - c1p;
    let dh = if c1p * c2p == 0.0 {
        0.0
    } else {
        let d = h2p - h1p;
        if d > PI {
            d - 2.0 * PI
        } else if d < -PI {
            d + 2.0 * PI
        } else {
            d
        }
    };
    let dh_big = 2.0 * (c1p * c2p).sqrt() * (0.5 * dh).sin();

    let l_mean = 0.5 * (lab1.l + lab2.l);
    let cp_mean = 0.5 * (c1p + c2p);
    let hp_mean = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= PI {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 2.0 * PI {
        0.5 * (h1p + h2p + 2.0 * PI)
    } else {
        0.5 * (h1p + h2p - 2.0 * PI)
    };
    let t = 1.0 - 0.17 * (hp_mean - 30.0 * deg).cos()
        + 0.24 * (2.0 * hp_mean).cos()
        + 0.32 * (3.0 * hp_mean + 6.0 * deg).cos()
        - 0.20 * (4.0 * hp_mean - 63.0 * deg).cos();
    let d_theta = 30.0 * deg * (-((hp_mean / deg - 275.0) / 25.0).powi(2)).exp();
    let cp7 = cp_mean.powi(7);
    let r_c = 2.0 * (cp7 / (cp7 + 25f64.powi(7))).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta).sin() * r_c;
    let (tl, tc, th) = (dl / s_l, dc / s_c, dh_big / s_h);
    (tl * tl + tc * tc + th * th + r_t * tc * th).sqrt()
}

/// ΔE2000 between an unmapped and a mapped linear-RGB colour of `space`, both converted to
/// CIELAB relative to the space's white. Exactly 0 when the mapping left the colour alone.
pub fn mapping_delta_e(unmapped: [f64; 3], mapped: [f64; 3], space: &RgbSpace) -> f64 {
    if unmapped == mapped {
        return 0.0;
    }
    let white = mul(space.xyz_from_rgb(), [1.0; 3]);
    let lab = |rgb: [f64; 3]| lab_from_xyz(mul(space.xyz_from_rgb(), rgb), white);
    delta_e_2000(lab(unmapped), lab(mapped))
}

/// Running mean and maximum of ΔE2000 over the finite pixels of an image.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DeltaEStats {
    /// Pixels added.
    pub count: usize,
    /// Sum of their ΔE2000.
    pub sum: f64,
    /// Largest ΔE2000 seen (0 when none).
    pub max: f64,
}

impl DeltaEStats {
    /// Adds one pixel's difference; a non-finite value is ignored (it is not a colour error but a
    /// bad pixel, which the caller counts separately).
    pub fn add(&mut self, delta_e: f64) {
        if delta_e.is_finite() {
            self.count += 1;
            self.sum += delta_e;
            self.max = self.max.max(delta_e);
        }
    }

    /// Combines two partial results (e.g. two rows).
    pub fn merge(&mut self, other: &DeltaEStats) {
        self.count += other.count;
        self.sum += other.sum;
        self.max = self.max.max(other.max);
    }

    /// Mean ΔE2000 over every added pixel, in-gamut ones (ΔE = 0) included; 0 when empty.
    /// Divide by the out-of-gamut share for the mean over the mapped pixels only.
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.sum / self.count as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::{xyz_from_xy, Primaries, D65_WHITE_XY};

    /// (L*, a*, b*) as printed in the paper.
    type LabRow = (f64, f64, f64);

    fn lab(v: LabRow) -> Lab {
        Lab { l: v.0, a: v.1, b: v.2 }
    }

    /// Sharma, Wu, Dalal 2005, Table 1: all 34 pairs with their published ΔE00 (4 decimals).
    /// Also checked against colour-science 0.4.7 `delta_E(..., method="CIE 2000")`.
    const SHARMA_2005: [(LabRow, LabRow, f64); 34] = [
        ((50.0000, 2.6772, -79.7751), (50.0000, 0.0000, -82.7485), 2.0425),
        ((50.0000, 3.1571, -77.2803), (50.0000, 0.0000, -82.7485), 2.8615),
        ((50.0000, 2.8361, -74.0200), (50.0000, 0.0000, -82.7485), 3.4412),
        ((50.0000, -1.3802, -84.2814), (50.0000, 0.0000, -82.7485), 1.0000),
        ((50.0000, -1.1848, -84.8006), (50.0000, 0.0000, -82.7485), 1.0000),
        ((50.0000, -0.9009, -85.5211), (50.0000, 0.0000, -82.7485), 1.0000),
        ((50.0000, 0.0000, 0.0000), (50.0000, -1.0000, 2.0000), 2.3669),
        ((50.0000, -1.0000, 2.0000), (50.0000, 0.0000, 0.0000), 2.3669),
        ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0009), 7.1792),
        ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0010), 7.1792),
        ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0011), 7.2195),
        ((50.0000, 2.4900, -0.0010), (50.0000, -2.4900, 0.0012), 7.2195),
        ((50.0000, -0.0010, 2.4900), (50.0000, 0.0009, -2.4900), 4.8045),
        ((50.0000, -0.0010, 2.4900), (50.0000, 0.0010, -2.4900), 4.8045),
        ((50.0000, -0.0010, 2.4900), (50.0000, 0.0011, -2.4900), 4.7461),
        ((50.0000, 2.5000, 0.0000), (50.0000, 0.0000, -2.5000), 4.3065),
        ((50.0000, 2.5000, 0.0000), (73.0000, 25.0000, -18.0000), 27.1492),
        ((50.0000, 2.5000, 0.0000), (61.0000, -5.0000, 29.0000), 22.8977),
        ((50.0000, 2.5000, 0.0000), (56.0000, -27.0000, -3.0000), 31.9030),
        ((50.0000, 2.5000, 0.0000), (58.0000, 24.0000, 15.0000), 19.4535),
        ((50.0000, 2.5000, 0.0000), (50.0000, 3.1736, 0.5854), 1.0000),
        ((50.0000, 2.5000, 0.0000), (50.0000, 3.2972, 0.0000), 1.0000),
        ((50.0000, 2.5000, 0.0000), (50.0000, 1.8634, 0.5757), 1.0000),
        ((50.0000, 2.5000, 0.0000), (50.0000, 3.2592, 0.3350), 1.0000),
        ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
        ((63.0109, -31.0961, -5.8663), (62.8187, -29.7946, -4.0864), 1.2630),
        ((61.2901, 3.7196, -5.3901), (61.4292, 2.2480, -4.9620), 1.8731),
        ((35.0831, -44.1164, 3.7933), (35.0232, -40.0716, 1.5901), 1.8645),
        ((22.7233, 20.0904, -46.6940), (23.0331, 14.9730, -42.5619), 2.0373),
        ((36.4612, 47.8580, 18.3852), (36.2715, 50.5065, 21.2231), 1.4146),
        ((90.8027, -2.0831, 1.4410), (91.1528, -1.6435, 0.0447), 1.4441),
        ((90.9257, -0.5406, -0.9208), (88.6381, -0.8985, -0.7239), 1.5381),
        ((6.7747, -0.2908, -2.4247), (5.8714, -0.0985, -2.2286), 0.6377),
        ((2.0776, 0.0795, -1.1350), (0.9033, -0.0636, -0.5514), 0.9082),
    ];

    #[test]
    fn sharma_2005_test_pairs() {
        for (i, (a, b, want)) in SHARMA_2005.iter().enumerate() {
            let got = delta_e_2000(lab(*a), lab(*b));
            assert!((got - want).abs() < 5e-5, "pair {}: got {got}, want {want}", i + 1);
            // The formula is symmetric (Sharma et al. note 4 on the mean hue).
            assert!((delta_e_2000(lab(*b), lab(*a)) - got).abs() < 1e-12, "pair {} not symmetric", i + 1);
        }
    }

    #[test]
    fn cielab_matches_colour_science() {
        // colour-science 0.4.7 XYZ_to_Lab(XYZ, XYZ_to_xy(white)).
        let e = [1.0; 3];
        let d65 = xyz_from_xy(D65_WHITE_XY);
        let cases = [
            ([0.5, 0.4, 0.3], e, [69.469530768457, 28.447113128011, 13.474669929182]),
            ([0.2, 0.1, 0.9], d65, [37.842430469908, 65.317164712864, -94.852199416033]),
            // Below δ³ in every channel: the linear segment.
            ([0.001, 0.0001, 0.002], e, [0.09032962963, 3.504166666667, -2.959074074074]),
        ];
        for (xyz, white, want) in cases {
            let got = lab_from_xyz(xyz, white);
            for (g, w) in [got.l, got.a, got.b].iter().zip(want) {
                assert!((g - w).abs() < 1e-9, "{xyz:?}: got {got:?}, want {want:?}");
            }
        }
    }

    #[test]
    fn mapping_error_is_zero_when_unchanged_and_positive_otherwise() {
        let space = Primaries::Seed.space();
        assert_eq!(mapping_delta_e([0.2, 0.3, 0.4], [0.2, 0.3, 0.4], &space), 0.0);
        // White vs mid grey: L* 100 vs 116·0.5^(1/3) − 16 = 76.0693, a* = b* = 0; on the neutral
        // axis ΔE00 = ΔL*/S_L with S_L = 1 + 0.015·(L̄−50)²/√(20+(L̄−50)²).
        let l2 = 116.0 * 0.5f64.cbrt() - 16.0;
        let lm: f64 = 0.5 * (100.0 + l2) - 50.0;
        let want = (100.0 - l2) / (1.0 + 0.015 * lm * lm / (20.0 + lm * lm).sqrt());
        let got = mapping_delta_e([1.0; 3], [0.5; 3], &space);
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }

    #[test]
    fn stats_ignore_non_finite_values() {
        let mut s = DeltaEStats::default();
        assert_eq!(s.mean(), 0.0);
        for v in [1.0, f64::NAN, 3.0, f64::INFINITY] {
            s.add(v);
        }
        let mut other = DeltaEStats::default();
        other.add(5.0);
        s.merge(&other);
        assert_eq!((s.count, s.mean(), s.max), (3, 3.0, 5.0));
    }
}

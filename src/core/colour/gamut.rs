//! Gamut handling: bringing linear RGB with channels outside [0, 1] into the display cube.
//!
//! Four strategies, one function each: [`clamp`] (the seed), [`desaturate`] (constant
//! luminance), [`oklch_css`] (CSS Color 4 chroma reduction in OKLCh) and [`compress_aces`]
//! (ACES 1.3 reference gamut compression). [`GamutStrategy::map`] is the one entry point: for
//! finite input its output is finite and in [0, 1]³.
//!
//! Clamp, desaturate and oklch leave a colour inside the gamut exactly as it is, so they are
//! idempotent. Compress is a smooth roll-off by design: it also moves in-gamut colours whose
//! distance from the achromatic axis exceeds its thresholds (see [`compress_aces`]), so it is
//! neither the identity on the whole gamut nor idempotent.

use super::colorspace::RgbSpace;
use super::oklab::{OklabSpace, Oklch};
use crate::core::choice::named_choice;

/// How out-of-gamut colours are brought into [0, 1]³.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
pub enum GamutStrategy {
    /// Per-channel clip to [0, 1], as the seed page did "so that I didn't have to mess with the
    /// gamut mapping". The default, so the seed table is reproducible.
    #[default]
    Clamp,
    /// Constant-luminance desaturation toward the achromatic axis ([`desaturate`]).
    Desaturate,
    /// CSS Color Module Level 4 §13.2 gamut mapping: OKLCh chroma reduction at constant
    /// lightness and hue, ΔEOK JND 0.02, ε 1e-4 ([`oklch_css`]).
    Oklch,
    /// ACES 1.3 Reference Gamut Compression (Academy S-2020-001) distance compression
    /// ([`compress_aces`]).
    Compress,
}

impl GamutStrategy {
    /// Every strategy, in menu order.
    pub const ALL: [GamutStrategy; 4] =
        [GamutStrategy::Clamp, GamutStrategy::Desaturate, GamutStrategy::Oklch, GamutStrategy::Compress];

    /// Command-line name.
    pub fn id(self) -> &'static str {
        match self {
            GamutStrategy::Clamp => "clamp",
            GamutStrategy::Desaturate => "desaturate",
            GamutStrategy::Oklch => "oklch",
            GamutStrategy::Compress => "compress",
        }
    }

    /// Maps linear RGB into [0, 1]³.
    ///
    /// Rules shared by every strategy:
    /// * a non-finite input channel gives black (the export rule for bad pixels; the display
    ///   stages mark such pixels before they get here);
    /// * negative luminance (negative radiance, noise) gives black: there is no light to show,
    ///   and a per-channel clip would otherwise show the complement of the negative light, a sign
    ///   flip into colour. Y = 0 with X, Z > 0 is not negative and keeps its strategy's result.
    ///   Images of real light (the seed scene) never have Y < 0, so the seed table is unchanged;
    /// * if a strategy's arithmetic overflows (channels beyond ~1e307) the result falls back to
    ///   [`clamp`]. Every result passes a final clip, which only removes rounding residue.
    pub fn map(self, rgb: [f64; 3], space: &RgbSpace) -> [f64; 3] {
        self.mapper(space).map(rgb)
    }

    /// The strategy prepared for `space`, for per-pixel loops: the OKLab matrices `oklch` needs
    /// (a Bradford adaptation and two 3×3 inversions) are built once, not for every pixel.
    pub fn mapper(self, space: &RgbSpace) -> GamutMapper<'_> {
        let prepared = match self {
            GamutStrategy::Clamp => Prepared::Clamp,
            GamutStrategy::Desaturate => Prepared::Desaturate,
            GamutStrategy::Oklch => Prepared::Oklch(Box::new(OklabSpace::new(space))),
            GamutStrategy::Compress => Prepared::Compress,
        };
        GamutMapper { space, prepared }
    }
}

/// A [`GamutStrategy`] prepared for one RGB space ([`GamutStrategy::mapper`]).
#[derive(Debug, Clone)]
pub struct GamutMapper<'a> {
    space: &'a RgbSpace,
    prepared: Prepared,
}

/// A strategy with whatever it precomputes.
#[derive(Debug, Clone)]
enum Prepared {
    Clamp,
    Desaturate,
    Oklch(Box<OklabSpace>),
    Compress,
}

impl GamutMapper<'_> {
    /// The RGB space it maps into.
    pub fn space(&self) -> &RgbSpace {
        self.space
    }

    /// Maps linear RGB into [0, 1]³, by the rules of [`GamutStrategy::map`].
    pub fn map(&self, rgb: [f64; 3]) -> [f64; 3] {
        if rgb.iter().any(|c| !c.is_finite()) || negative_luminance(rgb, self.space) {
            return [0.0; 3];
        }
        let out = match &self.prepared {
            Prepared::Clamp => clamp(rgb),
            Prepared::Desaturate => desaturate(rgb, self.space),
            Prepared::Oklch(oklab) => oklch_css(rgb, oklab).rgb,
            Prepared::Compress => compress_aces(rgb),
        };
        if out.iter().all(|c| c.is_finite()) {
            clamp(out)
        } else {
            clamp(rgb)
        }
    }
}

/// The rounding of a luminance computed back from RGB, relative to the largest channel: a
/// luminance within it of 0 is taken as 0 (Y = 0 computed back as ±1e-17, or as ±1e14 beside
/// channels at the tone map's cap of 1e30).
pub const LUMINANCE_ROUNDING: f64 = 1e-12;

/// The largest channel magnitude of `rgb`.
fn largest(rgb: [f64; 3]) -> f64 {
    rgb.iter().fold(0.0f64, |m, c| m.max(c.abs()))
}

/// Whether the luminance of `rgb` is negative beyond rounding ([`LUMINANCE_ROUNDING`]).
fn negative_luminance(rgb: [f64; 3], space: &RgbSpace) -> bool {
    space.luminance(rgb) < -LUMINANCE_ROUNDING * largest(rgb)
}

/// Whether any channel lies outside [0, 1].
pub fn out_of_gamut(rgb: [f64; 3]) -> bool {
    rgb.iter().any(|c| !(0.0..=1.0).contains(c))
}

/// Per-channel clip to [0, 1], the seed page's "clamp" of each channel. Example: (1.3, −0.2, 0.5)
/// → (1, 0, 0.5).
///
/// ```
/// use spectone::core::colour::gamut::clamp;
/// assert_eq!(clamp([1.3, -0.2, 0.5]), [1.0, 0.0, 0.5]);
/// ```
pub fn clamp(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(|c| c.clamp(0.0, 1.0))
}

/// Constant-luminance desaturation: c′ = Y + s·(c − Y), Y the luminance of `rgb` in `space`
/// (the Y row of `xyz_from_rgb`; the white RGB = 1 has Y = 1, so (Y, Y, Y) has luminance Y).
///
/// s ∈ [0, 1] is the largest value that puts every channel in [0, 1]: s ≤ Y/(Y − c) for each
/// c < 0, and s ≤ (1 − Y)/(c − Y) for each c > 1. When a channel exceeds 1 we desaturate
/// further rather than scale the colour down, because scaling changes the luminance while a
/// move toward (Y, Y, Y) keeps it exactly whenever 0 < Y < 1; hue (the direction from the
/// axis) is kept too. Only two cases cannot keep Y: Y ≥ 1 (brighter than the display white)
/// gives white, and Y ≤ 0 (no light, or negative noise; Y within [`LUMINANCE_ROUNDING`] of 0
/// counts as 0) gives black, so nothing is invented.
/// The mapping of a constant-luminance line is continuous, which is why gradients stay smooth
/// where clamp shows bands. Source: issue 3's definition of constant-luminance desaturation
/// toward the achromatic axis (a classic gamut-clipping direction; Morovič, *Color Gamut
/// Mapping*, Wiley 2008).
///
/// Example (luminance row 0.25, 0.5, 0.25; no published table exists for this strategy, so the
/// value is worked by hand): (0.8, −0.2, 0.4) has Y = 0.2, s = 0.2/0.4 → (0.5, 0, 0.3).
///
/// ```
/// use spectone::core::colour::colorspace::RgbSpace;
/// use spectone::core::colour::gamut::desaturate;
/// let rows = [[0.5, 0.25, 0.25], [0.25, 0.5, 0.25], [0.25, 0.25, 0.5]];
/// let space = RgbSpace::from_xyz_from_rgb(rows).unwrap();
/// let out = desaturate([0.8, -0.2, 0.4], &space);
/// for (got, want) in out.iter().zip([0.5, 0.0, 0.3]) {
///     assert!((got - want).abs() < 1e-15, "{out:?}");
/// }
/// ```
pub fn desaturate(rgb: [f64; 3], space: &RgbSpace) -> [f64; 3] {
    if !out_of_gamut(rgb) {
        return rgb;
    }
    let y = space.luminance(rgb);
    if y.is_nan() || y <= LUMINANCE_ROUNDING * largest(rgb) {
        return [0.0; 3];
    }
    if y >= 1.0 {
        return [1.0; 3];
    }
    let mut s: f64 = 1.0;
    for c in rgb {
        if c < 0.0 {
            s = s.min(y / (y - c));
        } else if c > 1.0 {
            s = s.min((1.0 - y) / (c - y));
        }
    }
    rgb.map(|c| y + s * (c - y))
}

/// Just-noticeable ΔEOK of CSS Color Module Level 4 §13.2.
pub const OKLCH_JND: f64 = 0.02;
/// Chroma resolution of the binary search, CSS Color Module Level 4 §13.2.
pub const OKLCH_EPSILON: f64 = 1e-4;

/// The result of [`oklch_css`]: the mapped colour and the OKLCh point the search stopped at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OklchMapping {
    /// Mapped linear RGB, in [0, 1]³.
    pub rgb: [f64; 3],
    /// The constant-lightness, constant-hue point whose clip is `rgb` (ΔEOK < JND from it).
    pub search_point: Oklch,
    /// How close the search came to turning the other way: the smallest distance of a ΔEOK it
    /// compared from the threshold it compared it with (∞ when it compared none). The result
    /// jumps by a bisection step where a comparison turns, so a search in f32 (the viewer's
    /// shader) may stop elsewhere where this is within f32 rounding.
    pub margin: f64,
}

/// CSS Color Module Level 4 §13.2 ("binary search gamut mapping with local MINDE"): reduce
/// OKLCh chroma at constant L and h, by bisection down to ε = 1e-4, until the clipped colour is
/// within ΔEOK < 0.02 (the JND) of the unclipped one, and return the clipped colour.
///
/// Three small, deliberate deviations from the spec's pseudo-code, all keeping its intent:
/// 1. The in-gamut test runs first, so an in-gamut colour is returned bit for bit even when
///    its computed L is ≥ 1 by rounding (the spec's L ≥ 1 → white step comes after it).
/// 2. The spec's final `return clipped` may return the clip of the last *rejected* chroma
///    (ΔEOK ≥ JND). We return the clip of the last *accepted* one instead (in gamut, or within
///    the JND), so the result is always within 0.02 of its search point.
/// 3. `in gamut` means every linear channel in [0, 1] exactly; clip is the per-channel clip.
///
/// OKLab is taken from XYZ adapted to D65 with Bradford (see [`OklabSpace`]).
///
/// Example (sRGB): linear (1.2, 0.5, −0.1) maps to (1, 0.52594, 0), as colorjs.io 0.7.1's
/// `toGamut({ space: "srgb", method: "css" })` (the spec's reference implementation) gives
/// (1, 0.5259412, 0); the bisection's ε = 1e-4 in chroma bounds the difference.
///
/// ```
/// use spectone::core::colour::colorspace::Primaries;
/// use spectone::core::colour::gamut::oklch_css;
/// use spectone::core::colour::oklab::OklabSpace;
/// let mapping = oklch_css([1.2, 0.5, -0.1], &OklabSpace::new(&Primaries::Srgb.space()));
/// assert!(mapping.margin > 0.0 && mapping.margin < 0.02); // it compared, none at the threshold
/// let mapped = mapping.rgb;
/// for (got, want) in mapped.iter().zip([1.0, 0.5259412049220714, 0.0]) {
///     assert!((got - want).abs() < 1e-3, "{mapped:?}");
/// }
/// ```
pub fn oklch_css(rgb: [f64; 3], oklab: &OklabSpace) -> OklchMapping {
    let origin = oklab.oklab_from_rgb(rgb).to_lch();
    let done = |rgb, search_point| OklchMapping { rgb, search_point, margin: f64::INFINITY };
    if !out_of_gamut(rgb) {
        return done(rgb, origin);
    }
    if origin.l >= 1.0 {
        return done([1.0; 3], Oklch { l: 1.0, c: 0.0, h: origin.h });
    }
    if origin.l <= 0.0 {
        return done([0.0; 3], Oklch { l: 0.0, c: 0.0, h: origin.h });
    }
    let delta = |clipped: [f64; 3], point: Oklch| oklab.oklab_from_rgb(clipped).delta_eok(point.to_lab());
    let clipped = clamp(rgb);
    let e = delta(clipped, origin);
    if e < OKLCH_JND {
        return OklchMapping { margin: (e - OKLCH_JND).abs(), ..done(clipped, origin) };
    }
    let at = |c: f64| Oklch { c, ..origin };
    // Chroma 0 is the grey of lightness L: in gamut up to matrix rounding, so its clip is the
    // first accepted answer.
    let mut best = done(clamp(oklab.rgb_from_oklab(at(0.0).to_lab())), at(0.0));
    let mut margin = (e - OKLCH_JND).abs();
    let (mut min, mut max) = (0.0, origin.c);
    let mut min_in_gamut = true;
    while max - min > OKLCH_EPSILON {
        let chroma = 0.5 * (min + max);
        let current = at(chroma);
        let current_rgb = oklab.rgb_from_oklab(current.to_lab());
        if min_in_gamut && !out_of_gamut(current_rgb) {
            min = chroma;
            best = done(current_rgb, current);
            continue;
        }
        let clipped = clamp(current_rgb);
        let e = delta(clipped, current);
        margin = margin.min((e - OKLCH_JND).abs());
        if e < OKLCH_JND {
            best = done(clipped, current);
            margin = margin.min((OKLCH_JND - e - OKLCH_EPSILON).abs());
            if OKLCH_JND - e < OKLCH_EPSILON {
                return OklchMapping { margin, ..best };
            }
            min_in_gamut = false;
            min = chroma;
        } else {
            max = chroma;
        }
    }
    OklchMapping { margin, ..best }
}

/// ACES 1.3 distance limits (cyan, magenta, yellow): the distance that is compressed onto the
/// gamut boundary. Academy S-2020-001, `LMT.Academy.ReferenceGamutCompress.ctl` (aces-dev 1.3).
pub const ACES_LIMITS: [f64; 3] = [1.147, 1.264, 1.312];
/// ACES 1.3 thresholds (cyan, magenta, yellow): distances below are left untouched.
pub const ACES_THRESHOLDS: [f64; 3] = [0.815, 0.803, 0.880];
/// ACES 1.3 compression power.
pub const ACES_POWER: f64 = 1.2;

/// The ACES 1.3 parameterised power compression of one distance `d` (the `compress` function
/// of `LMT.Academy.ReferenceGamutCompress.ctl`): identity below `thr`; above it
/// thr + s·n/(1 + nᵖ)^(1/p), n = (d − thr)/s, with s chosen so that `lim` maps to 1.
///
/// Examples (computed independently in Python): cyan (1.147, 0.815), d = 2 → 1.0935504509;
/// d = 0.9 → 0.8881041213; d = 1.147 → 1 (the limit lands on the gamut boundary, by the CTL's
/// definition of the scale).
///
/// ```
/// use spectone::core::colour::gamut::aces_compress_distance;
/// let cyan = |d| aces_compress_distance(d, 1.147, 0.815, 1.2);
/// assert!((cyan(2.0) - 1.0935504509).abs() < 1e-9 && (cyan(0.9) - 0.8881041213).abs() < 1e-9);
/// assert!((cyan(1.147) - 1.0).abs() < 1e-12);
/// assert_eq!(cyan(0.5), 0.5, "below the threshold: untouched");
/// ```
pub fn aces_compress_distance(d: f64, lim: f64, thr: f64, power: f64) -> f64 {
    if d < thr {
        return d;
    }
    let scale = aces_scale(lim, thr, power);
    let n = (d - thr) / scale;
    thr + scale * n / (1.0 + n.powf(power)).powf(1.0 / power)
}

/// The scale s of [`aces_compress_distance`] that maps the limit `lim` to 1 (the CTL's `scl`):
/// (lim − thr) / (((1 − thr)/(lim − thr))^−p − 1)^(1/p). Example: cyan (1.147, 0.815, 1.2) gives
/// s with thr + s·n/(1 + nᵖ)^(1/p) = 1 at n = (lim − thr)/s.
pub fn aces_scale(lim: f64, thr: f64, power: f64) -> f64 {
    (lim - thr) / (((1.0 - thr) / (lim - thr)).powf(-power) - 1.0).powf(1.0 / power)
}

/// ACES 1.3 Reference Gamut Compression (Academy S-2020-001; aces-dev
/// `LMT.Academy.ReferenceGamutCompress.ctl`), applied in the display's linear RGB.
///
/// With the achromatic value a = max(r, g, b), each channel's distance from the axis
/// d = (a − c)/a is compressed by [`aces_compress_distance`] with the cyan/magenta/yellow
/// limits 1.147/1.264/1.312, thresholds 0.815/0.803/0.880 and power 1.2, and c′ = a − d′·a.
/// The roll-off is smooth and leaves colours with every d below its threshold untouched (the
/// "protected" core of the gamut); in-gamut colours beyond a threshold are moved a little too.
///
/// ACES is scene-referred and stops there; a display needs [0, 1], so two steps follow, both
/// continuous: a > 1 divides the colour by a (keeps the compressed hue and saturation), and
/// distances beyond a limit, which ACES compresses only to below 1.143/1.089/1.027, leave a
/// small negative residue that is clipped. a ≤ 0 (no positive channel) gives black.
///
/// Example: (1, 0.5, −0.5): distances (0, 0.5, 1.5) → blue 1.5 → 1.00905…, so b′ = −0.009 → 0.
pub fn compress_aces(rgb: [f64; 3]) -> [f64; 3] {
    let a = rgb[0].max(rgb[1]).max(rgb[2]);
    if a.is_nan() || a <= 0.0 {
        return [0.0; 3];
    }
    let mut out = rgb;
    for ch in 0..3 {
        let d = (a - rgb[ch]) / a;
        if d >= ACES_THRESHOLDS[ch] {
            out[ch] = a - a * aces_compress_distance(d, ACES_LIMITS[ch], ACES_THRESHOLDS[ch], ACES_POWER);
        }
    }
    if a > 1.0 {
        out = out.map(|c| c / a);
    }
    clamp(out)
}

named_choice!(GamutStrategy, "gamut strategy");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;

    #[test]
    fn clamp_clips_each_channel() {
        assert_eq!(clamp([1.3, -0.2, 0.5]), [1.0, 0.0, 0.5]);
        assert!(out_of_gamut([1.0001, 0.5, 0.5]));
        assert!(!out_of_gamut([1.0, 0.0, 0.5]));
    }

    #[test]
    fn names_round_trip() {
        for g in GamutStrategy::ALL {
            assert_eq!(g.id().parse::<GamutStrategy>(), Ok(g));
        }
        assert_eq!(
            "clip".parse::<GamutStrategy>().unwrap_err().to_string(),
            "unknown gamut strategy `clip`; expected one of clamp, desaturate, oklch, compress"
        );
    }

    #[test]
    fn desaturate_keeps_luminance_worked_example() {
        // A space whose luminance row is (0.25, 0.5, 0.25): (1.2, 0.5, 0.5) has Y = 0.675.
        // Red > 1: s = (1 − 0.675)/(1.2 − 0.675) = 0.325/0.525; red′ = 1 exactly.
        let xyz_from_rgb = [[0.5, 0.3, 0.2], [0.25, 0.5, 0.25], [0.02, 0.1, 0.9]];
        let space = RgbSpace::from_xyz_from_rgb(xyz_from_rgb).unwrap();
        let out = desaturate([1.2, 0.5, 0.5], &space);
        let s = 0.325 / 0.525;
        let want = [1.0, 0.675 + s * (0.5 - 0.675), 0.675 + s * (0.5 - 0.675)];
        for (g, w) in out.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{out:?}");
        }
        assert!((space.luminance(out) - 0.675).abs() < 1e-12);
        // A negative channel: (0.8, −0.2, 0.4), Y = 0.2: s = 0.2/0.4 = 0.5 → (0.5, 0, 0.3).
        let out = desaturate([0.8, -0.2, 0.4], &space);
        for (g, w) in out.iter().zip([0.5, 0.0, 0.3]) {
            assert!((g - w).abs() < 1e-12, "{out:?}");
        }
    }

    #[test]
    fn desaturate_extremes() {
        let space = Primaries::Seed.space();
        assert_eq!(desaturate([-1.0, -2.0, 0.5], &space), [0.0; 3], "negative luminance is black");
        assert_eq!(desaturate([5.0, 5.0, 5.0], &space), [1.0; 3], "above white is white");
        assert_eq!(desaturate([0.3, 0.4, 0.5], &space), [0.3, 0.4, 0.5], "in gamut untouched");
    }

    #[test]
    fn aces_distance_curve_matches_independent_values() {
        // Python: scl = (lim−thr)/(((1−thr)/(lim−thr))^−p − 1)^(1/p); thr + scl·n/(1+n^p)^(1/p).
        let c = |d| aces_compress_distance(d, 1.147, 0.815, 1.2);
        assert!((c(2.0) - 1.0935504508785596).abs() < 1e-12);
        assert!((c(0.9) - 0.8881041213395453).abs() < 1e-12);
        assert!((c(1.147) - 1.0).abs() < 1e-12);
        assert_eq!(c(0.5), 0.5);
        let m = |d| aces_compress_distance(d, 1.264, 0.803, 1.2);
        assert!((m(1.0) - 0.9334795472100008).abs() < 1e-12);
        let y = |d| aces_compress_distance(d, 1.312, 0.880, 1.2);
        assert!((y(2.0) - 1.0169284167013881).abs() < 1e-12);
    }

    #[test]
    fn compress_leaves_the_protected_core_and_rolls_off_the_rest() {
        assert_eq!(compress_aces([0.5, 0.4, 0.3]), [0.5, 0.4, 0.3]);
        // Blue distance 1.5 beyond the yellow limit: compressed just above 1, residue clipped.
        let out = compress_aces([1.0, 0.5, -0.5]);
        assert_eq!(out[2], 0.0);
        assert_eq!(out[0], 1.0);
        assert_eq!(out[1], 0.5, "green's distance 0.5 is below the magenta threshold");
        // a > 1 divides by a: (2, 1.8, 1.6) → distances (0, 0.1, 0.2) untouched → (1, 0.9, 0.8).
        let out = compress_aces([2.0, 1.8, 1.6]);
        for (g, w) in out.iter().zip([1.0, 0.9, 0.8]) {
            assert!((g - w).abs() < 1e-15);
        }
        assert_eq!(compress_aces([-1.0, -0.5, 0.0]), [0.0; 3]);
    }

    #[test]
    fn oklch_keeps_lightness_and_hue() {
        let space = Primaries::Seed.space();
        let ok = OklabSpace::new(&space);
        let rgb = [1.2, 0.5, -0.3];
        let origin = ok.oklab_from_rgb(rgb).to_lch();
        let m = oklch_css(rgb, &ok);
        assert!(!out_of_gamut(m.rgb));
        let got = ok.oklab_from_rgb(m.rgb).to_lch();
        assert!((got.l - origin.l).abs() < OKLCH_JND, "{got:?} vs {origin:?}");
        assert!((got.h - origin.h).abs() < 0.1, "hue drifts little: {got:?} vs {origin:?}");
        assert!(m.search_point.c < origin.c);
        assert!(ok.oklab_from_rgb(m.rgb).delta_eok(m.search_point.to_lab()) < OKLCH_JND);
        assert_eq!(oklch_css([0.2, 0.3, 0.4], &ok).rgb, [0.2, 0.3, 0.4]);
        assert_eq!(oklch_css([3.0, 3.0, 3.0], &ok).rgb, [1.0; 3], "L ≥ 1 is white");
        assert_eq!(oklch_css([-1.0, -1.0, -1.0], &ok).rgb, [0.0; 3], "L ≤ 0 is black");
    }

    #[test]
    fn map_rules_for_bad_and_overflowing_input() {
        let space = Primaries::Seed.space();
        for g in GamutStrategy::ALL {
            assert_eq!(g.map([f64::NAN, 0.5, 0.5], &space), [0.0; 3], "{g}");
            assert_eq!(g.map([f64::INFINITY, 0.5, 0.5], &space), [0.0; 3], "{g}");
            let huge = g.map([f64::MAX, -f64::MAX, f64::MAX], &space);
            assert!(huge.iter().all(|c| (0.0..=1.0).contains(c)), "{g}: {huge:?}");
        }
    }
}

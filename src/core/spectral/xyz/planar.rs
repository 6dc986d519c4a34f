//! The per-pixel kernel run straight from band planes (one line of samples per band), for a
//! reader whose decoded blocks hold each band as its own line: no interleaving copy first.
//!
//! Bit for bit the interleaved kernel by construction: each pixel keeps, per channel, the same
//! [`LANES`] partial sums its `dot_f64`/`dot_f32` keeps (band `b` into lane `b % LANES`, bands in
//! ascending order, the same products and additions), reduces them in lane order as
//! `iter().sum()` does, adds the tail bands one by one in order, and stores and checks the sum as
//! the interleaved kernel does. Only the loop nest differs: a tile's samples are loaded band by
//! band, then [`GROUP`] pixels at a time keep one lane's sums in registers over that lane's bands,
//! so the inner loop runs over pixels (which the compiler vectorises) and reads each sample once.

use std::iter::Sum;
use std::ops::{Add, Mul};

use super::{to_f32_keeping_chromaticity, PlanarWeights, SampleReport, LANES};
use crate::core::spectral::method::Accumulation;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(target_arch = "x86_64")]
mod registers;

/// Pixels per tile: a tile's samples (`TILE` f32 per band, 16 KiB at 31 bands) stay in cache.
const TILE: usize = 128;

/// Pixels whose sums one pass keeps in registers: one AVX2 register of f64 per channel.
const GROUP: usize = 4;

/// XYZ of `out.len()` pixels; `load(b, x, samples)` writes band `b` of pixels `x..x + samples.len()`.
///
/// On an x86-64 CPU with AVX-512F or AVX2, f64 sums are kept eight or four pixels to a register
/// ([`avx512`], [`avx2`]): the same additions and multiplications in the same order, so the same
/// bits.
pub(super) fn integrate_planes(
    weights: &PlanarWeights,
    accumulation: Accumulation,
    mut load: impl FnMut(usize, usize, &mut [f32]),
    out: &mut [[f32; 3]],
) -> SampleReport {
    #[cfg(target_arch = "x86_64")]
    if accumulation == Accumulation::F64 && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked on the line above.
        let each =
            |tile: &Copied, w: &[Vec<f64>; 3], n, store: &mut Store<f64>| unsafe { simd_each_group(tile, w, n, store) };
        return integrate_tiles(&weights.f64s, &mut load, out, each);
    }
    integrate_portable(weights, accumulation, &mut load, out)
}

/// [`integrate_planes`] of pixels whose band `b` is `rows[b]` (`out.len()` samples each), read
/// where they lie instead of copied into tiles first.
pub(super) fn integrate_rows(
    weights: &PlanarWeights,
    accumulation: Accumulation,
    rows: &[&[f32]],
    out: &mut [[f32; 3]],
) -> SampleReport {
    #[cfg(target_arch = "x86_64")]
    if accumulation == Accumulation::F64 && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked on the line above.
        let each =
            |rows: &Rows, w: &[Vec<f64>; 3], n, store: &mut Store<f64>| unsafe { simd_each_group(rows, w, n, store) };
        return integrate_rows_with(&weights.f64s, rows, out, each);
    }
    match accumulation {
        Accumulation::F64 => {
            integrate_rows_with(&weights.f64s, rows, out, |r: &Rows, w, n, s: &mut Store<_>| each_group(r, w, n, s))
        }
        Accumulation::F32 => {
            integrate_rows_with(&weights.f32s, rows, out, |r: &Rows, w, n, s: &mut Store<_>| each_group(r, w, n, s))
        }
    }
}

/// [`integrate_planes`] without CPU-specific code.
fn integrate_portable(
    weights: &PlanarWeights,
    accumulation: Accumulation,
    load: &mut impl FnMut(usize, usize, &mut [f32]),
    out: &mut [[f32; 3]],
) -> SampleReport {
    match accumulation {
        Accumulation::F64 => {
            integrate_tiles(&weights.f64s, load, out, |t: &Copied, w, n, s: &mut Store<_>| each_group(t, w, n, s))
        }
        Accumulation::F32 => {
            integrate_tiles(&weights.f32s, load, out, |t: &Copied, w, n, s: &mut Store<_>| each_group(t, w, n, s))
        }
    }
}

/// [`integrate_planes`] in precision `A`, tile by tile, with one buffer of samples; `each` hands
/// groups' sums over as [`each_group`] does.
fn integrate_tiles<A: Accumulator>(
    w: &[Vec<A>; 3],
    load: &mut impl FnMut(usize, usize, &mut [f32]),
    out: &mut [[f32; 3]],
    each: impl Fn(&Copied, &[Vec<A>; 3], usize, &mut Store<A>),
) -> SampleReport {
    let mut samples = vec![0.0; w[0].len() * TILE];
    let mut report = SampleReport::default();
    for (t, out) in out.chunks_mut(TILE).enumerate() {
        let mut negative = 0;
        for (b, band) in samples.chunks_exact_mut(TILE).enumerate() {
            load(b, t * TILE, &mut band[..out.len()]);
            negative += count_negative(&band[..out.len()]);
        }
        let mut tile = SampleReport { nonfinite_pixels: 0, negative_samples: negative };
        let groups = out.len().div_ceil(GROUP);
        each(&Copied(&samples), w, groups, &mut |g, sums| store_group(&mut tile, sums, group_of(out, g)));
        report = report.merge(tile);
    }
    report
}

/// [`integrate_rows`] in precision `A`: whole groups straight from the rows, the last few pixels
/// from a copy padded to a group.
fn integrate_rows_with<A: Accumulator>(
    w: &[Vec<A>; 3],
    rows: &[&[f32]],
    out: &mut [[f32; 3]],
    each: impl Fn(&Rows, &[Vec<A>; 3], usize, &mut Store<A>),
) -> SampleReport {
    let n = out.len();
    let negative = rows.iter().map(|row| count_negative(&row[..n])).sum();
    let mut report = SampleReport { nonfinite_pixels: 0, negative_samples: negative };
    let whole = n / GROUP * GROUP;
    let (head, tail) = out.split_at_mut(whole);
    each(&Rows(rows), w, whole / GROUP, &mut |g, sums| store_group(&mut report, sums, group_of(head, g)));
    if !tail.is_empty() {
        let mut padded = vec![0.0; rows.len() * GROUP];
        for (group, row) in padded.chunks_exact_mut(GROUP).zip(rows) {
            group[..tail.len()].copy_from_slice(&row[whole..n]);
        }
        let padded: Vec<&[f32]> = padded.chunks_exact(GROUP).collect();
        each(&Rows(&padded), w, 1, &mut |_, sums| store_group(&mut report, sums, tail));
    }
    report
}

/// [`each_group`] for f64 in the widest registers this CPU has: AVX-512F's, else AVX2's.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
unsafe fn simd_each_group<S: GroupSource>(source: &S, w: &[Vec<f64>; 3], groups: usize, store: &mut Store<f64>) {
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked on the line above.
        unsafe { avx512::each_group(source, w, groups, store) }
    } else {
        // SAFETY: this function's caller guarantees AVX2.
        unsafe { avx2::each_group(source, w, groups, store) }
    }
}

/// Takes the sums of group `g` (the group's index and its [`GROUP`] pixels' sums per channel).
type Store<'a, A> = dyn FnMut(usize, [[A; GROUP]; 3]) + 'a;

/// The pixels of group `g` of `out` (fewer than [`GROUP`] at its end).
fn group_of(out: &mut [[f32; 3]], g: usize) -> &mut [[f32; 3]] {
    let (start, len) = (g * GROUP, out.len());
    &mut out[start..(start + GROUP).min(len)]
}

/// The sums of groups `0..groups` of `source`, each handed to `store` with its index, in order.
fn each_group<A: Accumulator, S: GroupSource>(source: &S, w: &[Vec<A>; 3], groups: usize, store: &mut Store<A>) {
    for g in 0..groups {
        store(g, group_sums(source, w, g * GROUP));
    }
}

/// Stores a group's sums (as many pixels as `out` holds) and counts the pixels that are not finite.
fn store_group<A: Accumulator>(report: &mut SampleReport, sums: [[A; GROUP]; 3], out: &mut [[f32; 3]]) {
    let sum = |i: usize| [sums[0][i], sums[1][i], sums[2][i]];
    // The common case, without the per-pixel scaling and checks: every sum finite and within
    // f32's range, where `A::store` is the rounding alone and the check passes.
    if (0..out.len()).all(|i| sum(i).into_iter().all(A::fits_f32)) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = sum(i).map(A::round_to_f32);
        }
        return;
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = report.checked(A::store(sum(i)));
    }
}

/// An accumulator precision: how a sample enters the sum and how the sum is stored.
trait Accumulator: Copy + Default + Add<Output = Self> + Mul<Output = Self> + for<'a> Sum<&'a Self> {
    fn of(sample: f32) -> Self;
    fn store(sum: [Self; 3]) -> [f32; 3];
    /// Whether the sum is finite and rounds to a finite f32 (false for NaN).
    fn fits_f32(self) -> bool;
    /// The nearest f32: what [`Self::store`] gives for sums that all [`Self::fits_f32`].
    fn round_to_f32(self) -> f32;
}

impl Accumulator for f64 {
    fn of(sample: f32) -> Self {
        f64::from(sample)
    }

    fn store(sum: [f64; 3]) -> [f32; 3] {
        to_f32_keeping_chromaticity(sum)
    }

    fn fits_f32(self) -> bool {
        self.abs() <= f64::from(f32::MAX)
    }

    fn round_to_f32(self) -> f32 {
        self as f32
    }
}

impl Accumulator for f32 {
    fn of(sample: f32) -> Self {
        sample
    }

    fn store(sum: [f32; 3]) -> [f32; 3] {
        sum
    }

    fn fits_f32(self) -> bool {
        self.is_finite()
    }

    fn round_to_f32(self) -> f32 {
        self
    }
}

/// Where a group's samples are read: `group(b, x)` is band `b` of the [`GROUP`] pixels from `x`.
trait GroupSource {
    fn group(&self, b: usize, x: usize) -> &[f32; GROUP];
}

/// A tile's samples copied band-major: band `b` of pixel `x` at `b * TILE + x`. Slots past the
/// tile's pixels hold stale values, whose sums are computed and never stored.
struct Copied<'a>(&'a [f32]);

impl GroupSource for Copied<'_> {
    #[inline]
    fn group(&self, b: usize, x: usize) -> &[f32; GROUP] {
        self.0[b * TILE + x..][..GROUP].try_into().expect("GROUP divides TILE")
    }
}

/// Each band's own row of samples.
struct Rows<'a>(&'a [&'a [f32]]);

impl GroupSource for Rows<'_> {
    #[inline]
    fn group(&self, b: usize, x: usize) -> &[f32; GROUP] {
        self.0[b][x..][..GROUP].try_into().expect("a whole group lies in the row")
    }
}

/// The sums of the [`GROUP`] pixels from pixel `x` of `source`: each lane over its bands (from
/// `0 + w·s`, as `+=` on a zeroed lane does), folded in lane order from the start value of
/// `Iterator::sum`, then the tail bands in order.
fn group_sums<A: Accumulator, S: GroupSource>(source: &S, w: &[Vec<A>; 3], x: usize) -> [[A; GROUP]; 3] {
    let bands = w[0].len();
    let chunks = bands / LANES * LANES;
    let mut sums = [[std::iter::empty::<&A>().sum::<A>(); GROUP]; 3];
    for l in 0..LANES {
        let mut lane = [[A::default(); GROUP]; 3];
        for b in (l..chunks).step_by(LANES) {
            add_products(&mut lane, [w[0][b], w[1][b], w[2][b]], source.group(b, x));
        }
        for (sum, lane) in sums.iter_mut().zip(&lane) {
            for (s, &l) in sum.iter_mut().zip(lane) {
                *s = *s + l;
            }
        }
    }
    let tail = w[0].iter().zip(&w[1]).zip(&w[2]).enumerate().skip(chunks);
    for (b, ((&wx, &wy), &wz)) in tail {
        add_products(&mut sums, [wx, wy, wz], source.group(b, x));
    }
    sums
}

/// `acc[c][i] += w[c]·s[i]` for the three channels.
fn add_products<A: Accumulator>(acc: &mut [[A; GROUP]; 3], w: [A; 3], s: &[f32; GROUP]) {
    for (acc, w) in acc.iter_mut().zip(w) {
        for (a, &s) in acc.iter_mut().zip(s) {
            *a = *a + w * A::of(s);
        }
    }
}

/// Samples below zero (−∞ included, NaN not), as the interleaved kernel counts them: in AVX2
/// registers where the CPU has them (eight lanes where the baseline's SSE2 has four: this pass
/// over every sample, with the rest of `integrate_rows`, showed a third of the sums' share in
/// the job's profile).
fn count_negative(samples: &[f32]) -> usize {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked on the line above.
        return unsafe { count_negative_avx2(samples) };
    }
    count_negative_portable(samples)
}

/// [`count_negative_portable`] compiled for AVX2: the same loop, vectorised twice as wide.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn count_negative_avx2(samples: &[f32]) -> usize {
    count_negative_portable(samples)
}

/// [`count_negative`] for any CPU.
#[inline(always)]
fn count_negative_portable(samples: &[f32]) -> usize {
    // u32 lanes: four to a register where usize gives two; a row has far fewer than 2³² samples.
    samples.iter().map(|&s| u32::from(s < 0.0)).sum::<u32>() as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::cmf::Observer;
    use crate::core::spectral::method::IntegrationMethod;
    use crate::core::spectral::xyz::PixelIntegrator;

    /// Pseudo-random samples with negatives, huge values of both signs, NaN and ±∞ sprinkled in.
    fn samples(n: usize) -> Vec<f32> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        (0..n)
            .map(|i| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let v = ((state >> 40) as f32) / (1u64 << 22) as f32 - 0.7;
                match i % 211 {
                    5 => f32::NAN,
                    77 => f32::INFINITY,
                    150 => f32::NEG_INFINITY,
                    199 => 3.0e38,
                    // Huge products of both signs in neighbouring lanes.
                    _ if i % 7 == 0 => 1.0e20,
                    _ if i % 7 == 1 => -1.0e20,
                    _ => v,
                }
            })
            .collect()
    }

    /// The f64 sums themselves, before they are rounded to f32 (where an op in another order
    /// would mostly vanish): each register kernel this CPU has against the portable loop.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn register_kernels_give_the_portable_sums_bit_for_bit() {
        let cmf = Observer::Cie1931.cmf();
        for bands in [1, 7, 8, 17, 31, 81] {
            let edges: Vec<f64> = (0..=bands).map(|i| 380.0 + 5.0 * i as f64).collect();
            let weights = IntegrationMethod::Exact.weights_for_bins(&Bins::from_edges(&edges).unwrap(), cmf, None);
            let w = &PixelIntegrator::new(&weights, Accumulation::F64).planar.f64s;
            for groups in [1, 2, 3, 4, 5, 7, 75] {
                let rows: Vec<Vec<f32>> = (0..bands).map(|b| samples(groups * GROUP + b)[b..].to_vec()).collect();
                let rows: Vec<&[f32]> = rows.iter().map(Vec::as_slice).collect();
                let sums = |each: &dyn Fn(&Rows, &mut Store<f64>)| {
                    let mut all = Vec::new();
                    // Every NaN alike: which NaN an invalid operation gives is the hardware's.
                    let bits = |v: f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
                    each(&Rows(&rows), &mut |g, s| all.push((g, s.map(|c| c.map(bits)))));
                    all
                };
                let want = sums(&|r, s| each_group(r, w, groups, s));
                let case = format!("{bands} bands, {groups} groups");
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2, checked on the line above.
                    assert!(sums(&|r, s| unsafe { avx2::each_group(r, w, groups, s) }) == want, "{case}, AVX2");
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F, checked on the line above.
                    assert!(sums(&|r, s| unsafe { avx512::each_group(r, w, groups, s) }) == want, "{case}, AVX-512F");
                }
            }
        }
    }

    /// Says which register kernels this CPU cannot run, so that a machine without them does not
    /// pass the tests of the kernels silently.
    #[cfg(target_arch = "x86_64")]
    fn say_which_kernels_run() {
        for (name, has) in [
            ("AVX2", std::arch::is_x86_feature_detected!("avx2")),
            ("AVX-512F", std::arch::is_x86_feature_detected!("avx512f")),
        ] {
            if !has {
                eprintln!("the {name} kernel is not tested here: this CPU has no {name}");
            }
        }
    }

    /// Runs each x86-64 kernel this CPU has on `rows` and hands `check` its name, XYZ and
    /// report (the dispatched route runs the widest; [`say_which_kernels_run`] names the others).
    #[cfg(target_arch = "x86_64")]
    fn each_simd_kernel(
        w: &[Vec<f64>; 3],
        rows: &[&[f32]],
        width: usize,
        check: impl Fn(&str, Vec<[f32; 3]>, SampleReport),
    ) {
        let mut got = vec![[1.0f32; 3]; width];
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked on the line above.
            let each = |r: &Rows, w: &[Vec<f64>; 3], n, s: &mut Store<f64>| unsafe { avx2::each_group(r, w, n, s) };
            let report = integrate_rows_with(w, rows, &mut got, each);
            check("AVX2", got.clone(), report);
        }
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked on the line above.
            let each = |r: &Rows, w: &[Vec<f64>; 3], n, s: &mut Store<f64>| unsafe { avx512::each_group(r, w, n, s) };
            let report = integrate_rows_with(w, rows, &mut got, each);
            check("AVX-512F", got, report);
        }
    }

    #[test]
    fn planes_give_the_interleaved_kernels_bits() {
        #[cfg(target_arch = "x86_64")]
        say_which_kernels_run();
        let cmf = Observer::Cie1931.cmf();
        for bands in [1, 7, 8, 17, 31, 81] {
            let edges: Vec<f64> = (0..=bands).map(|i| 380.0 + 5.0 * i as f64).collect();
            let bins = Bins::from_edges(&edges).unwrap();
            let weights = IntegrationMethod::Exact.weights_for_bins(&bins, cmf, None);
            for width in [1, 127, 128, 129, 300] {
                let mut pixels = samples(width * bands);
                // A pixel of −0 samples: the sums must start at +0 (+0 + −0 = +0), as the lanes do.
                pixels[..bands].fill(-0.0);
                for accumulation in [Accumulation::F64, Accumulation::F32] {
                    let kernel = PixelIntegrator::new(&weights, accumulation);
                    let mut want = vec![[0.0f32; 3]; width];
                    let want_report = kernel.integrate_pixels(&pixels, bands, &mut want);
                    let mut load = |b: usize, x: usize, out: &mut [f32]| {
                        for (i, o) in out.iter_mut().enumerate() {
                            *o = pixels[(x + i) * bands + b];
                        }
                    };
                    let rows: Vec<Vec<f32>> =
                        (0..bands).map(|b| (0..width).map(|x| pixels[x * bands + b]).collect()).collect();
                    let rows: Vec<&[f32]> = rows.iter().map(Vec::as_slice).collect();
                    let planar = &kernel.planar;
                    // The dispatched kernels (AVX2 where the CPU has it) and the portable ones, from
                    // tiles and from rows.
                    for route in ["tiles", "portable tiles", "rows", "portable rows"] {
                        let mut got = vec![[1.0f32; 3]; width];
                        let got_report = match (route, accumulation) {
                            ("tiles", _) => kernel.integrate_planes(&mut load, &mut got),
                            ("portable tiles", _) => integrate_portable(planar, accumulation, &mut load, &mut got),
                            ("rows", _) => kernel.integrate_rows(&rows, &mut got),
                            (_, Accumulation::F64) => integrate_rows_with(
                                &planar.f64s,
                                &rows,
                                &mut got,
                                |r: &Rows, w, n, s: &mut Store<_>| each_group(r, w, n, s),
                            ),
                            (_, Accumulation::F32) => integrate_rows_with(
                                &planar.f32s,
                                &rows,
                                &mut got,
                                |r: &Rows, w, n, s: &mut Store<_>| each_group(r, w, n, s),
                            ),
                        };
                        let bits = |p: &[[f32; 3]]| p.iter().map(|v| v.map(f32::to_bits)).collect::<Vec<_>>();
                        let case = format!("{bands} bands, width {width}, {accumulation:?}, {route}");
                        assert!(bits(&got) == bits(&want), "{case}");
                        assert_eq!(got_report, want_report, "{case}");
                    }
                    #[cfg(target_arch = "x86_64")]
                    if accumulation == Accumulation::F64 {
                        let case = format!("{bands} bands, width {width}");
                        each_simd_kernel(&planar.f64s, &rows, width, |name, got, got_report| {
                            let bits = |p: &[[f32; 3]]| p.iter().map(|v| v.map(f32::to_bits)).collect::<Vec<_>>();
                            assert!(bits(&got) == bits(&want), "{case}, {name}");
                            assert_eq!(got_report, want_report, "{case}, {name}");
                        });
                    }
                    assert!(want_report.nonfinite_pixels > 0 || width * bands < 211);
                }
            }
        }
    }
}

//! The per-pixel kernel run straight from band planes (one line of samples per band), for a
//! reader whose decoded blocks hold each band as its own line: no interleaving copy first.
//!
//! Bit for bit the interleaved kernel by construction: a tile of [`TILE`] pixels keeps, per
//! channel, the same [`LANES`] partial sums each pixel's `dot_f64`/`dot_f32` keeps (band `b`
//! into lane `b % LANES`, bands in ascending order, the same products and additions), then
//! reduces each pixel's lanes with the same `iter().sum()`, adds the tail bands one by one in
//! order, and stores and checks the sum as the interleaved kernel does. Only the loop nest
//! differs: the inner loop runs over the pixels of a tile, which the compiler vectorises.

use std::iter::Sum;
use std::ops::{Add, Mul};

use super::{to_f32_keeping_chromaticity, PlanarWeights, SampleReport, LANES};
use crate::core::spectral::method::Accumulation;

/// Pixels per tile: the partial sums (3 × [`LANES`] × `TILE` f64, 24 KiB) stay in L1 cache.
/// On the 1024²×31 job 64, 128 and 256 were within the machine's noise.
const TILE: usize = 128;

/// XYZ of `out.len()` pixels; `load(b, x, samples)` writes band `b` of pixels `x..x + samples.len()`.
pub(super) fn integrate_planes(
    weights: &PlanarWeights,
    accumulation: Accumulation,
    mut load: impl FnMut(usize, usize, &mut [f32]),
    out: &mut [[f32; 3]],
) -> SampleReport {
    match accumulation {
        Accumulation::F64 => integrate_tiles(&weights.f64s, &mut load, out),
        Accumulation::F32 => integrate_tiles(&weights.f32s, &mut load, out),
    }
}

/// [`integrate_planes`] in precision `A`, tile by tile, with one set of partial sums.
fn integrate_tiles<A: Accumulator>(
    w: &[Vec<A>; 3],
    load: &mut impl FnMut(usize, usize, &mut [f32]),
    out: &mut [[f32; 3]],
) -> SampleReport {
    let mut tile = Tile { lanes: [[[A::default(); TILE]; LANES]; 3] };
    let mut report = SampleReport::default();
    for (t, out) in out.chunks_mut(TILE).enumerate() {
        report = report.merge(tile.integrate(w, load, t * TILE, out));
    }
    report
}

/// An accumulator precision: how a sample enters the sum and how the sum is stored.
trait Accumulator: Copy + Default + Add<Output = Self> + Mul<Output = Self> + for<'a> Sum<&'a Self> {
    fn of(sample: f32) -> Self;
    fn store(sum: [Self; 3]) -> [f32; 3];
}

impl Accumulator for f64 {
    fn of(sample: f32) -> Self {
        f64::from(sample)
    }

    fn store(sum: [f64; 3]) -> [f32; 3] {
        to_f32_keeping_chromaticity(sum)
    }
}

impl Accumulator for f32 {
    fn of(sample: f32) -> Self {
        sample
    }

    fn store(sum: [f32; 3]) -> [f32; 3] {
        sum
    }
}

/// The partial sums of one tile: `lanes[c][l][x]` is lane `l` of channel `c` of pixel `x`.
/// Bands `0..LANES` set the lanes (as `0 + w·s`, the interleaved kernel's first addition), so
/// the sums need no clearing between tiles.
struct Tile<A> {
    lanes: [[[A; TILE]; LANES]; 3],
}

impl<A: Accumulator> Tile<A> {
    /// XYZ of the pixels `x0..x0 + out.len()` (at most [`TILE`]) and their sample report.
    fn integrate(
        &mut self,
        w: &[Vec<A>; 3],
        load: &mut impl FnMut(usize, usize, &mut [f32]),
        x0: usize,
        out: &mut [[f32; 3]],
    ) -> SampleReport {
        let n = out.len();
        let bands = w[0].len();
        let chunks = bands / LANES * LANES;
        let mut samples = [0.0f32; TILE];
        let samples = &mut samples[..n];
        let mut negative = 0;
        for b in 0..chunks {
            load(b, x0, samples);
            negative += count_negative(samples);
            let [x, y, z] = &mut self.lanes;
            let (x, y, z) = (&mut x[b % LANES][..n], &mut y[b % LANES][..n], &mut z[b % LANES][..n]);
            let (wx, wy, wz) = (w[0][b], w[1][b], w[2][b]);
            if b < LANES {
                for i in 0..n {
                    let s = A::of(samples[i]);
                    x[i] = A::default() + wx * s;
                    y[i] = A::default() + wy * s;
                    z[i] = A::default() + wz * s;
                }
            } else {
                for i in 0..n {
                    let s = A::of(samples[i]);
                    x[i] = x[i] + wx * s;
                    y[i] = y[i] + wy * s;
                    z[i] = z[i] + wz * s;
                }
            }
        }
        // Each pixel's lanes summed in lane order, as `dot_f64` does (all 0 below LANES bands).
        let mut sums = [[A::default(); TILE]; 3];
        for (c, sums) in sums.iter_mut().enumerate() {
            for (i, sum) in sums[..n].iter_mut().enumerate() {
                let lanes: [A; LANES] =
                    std::array::from_fn(|l| if chunks == 0 { A::default() } else { self.lanes[c][l][i] });
                *sum = lanes.iter().sum();
            }
        }
        let tail = w[0].iter().zip(&w[1]).zip(&w[2]).enumerate().skip(chunks);
        for (b, ((&wx, &wy), &wz)) in tail {
            load(b, x0, samples);
            negative += count_negative(samples);
            for (sums, w) in sums.iter_mut().zip([wx, wy, wz]) {
                for (sum, &s) in sums[..n].iter_mut().zip(samples.iter()) {
                    *sum = *sum + w * A::of(s);
                }
            }
        }
        let mut report = SampleReport { nonfinite_pixels: 0, negative_samples: negative };
        for (i, o) in out.iter_mut().enumerate() {
            *o = report.checked(A::store([sums[0][i], sums[1][i], sums[2][i]]));
        }
        report
    }
}

/// Samples below zero (−∞ included, NaN not), as the interleaved kernel counts them.
fn count_negative(samples: &[f32]) -> usize {
    // u32 lanes: four to a register where usize gives two; a tile has at most TILE samples.
    samples.iter().map(|&s| u32::from(s < 0.0)).sum::<u32>() as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::bins::Bins;
    use crate::core::spectral::cmf::Observer;
    use crate::core::spectral::method::IntegrationMethod;
    use crate::core::spectral::xyz::PixelIntegrator;

    /// Pseudo-random samples with negatives, huge values, NaN and ±∞ sprinkled in.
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
                    _ => v,
                }
            })
            .collect()
    }

    #[test]
    fn planes_give_the_interleaved_kernels_bits() {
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
                    let mut got = vec![[1.0f32; 3]; width];
                    let load = |b: usize, x: usize, out: &mut [f32]| {
                        for (i, o) in out.iter_mut().enumerate() {
                            *o = pixels[(x + i) * bands + b];
                        }
                    };
                    let got_report = kernel.integrate_planes(load, &mut got);
                    let bits = |p: &[[f32; 3]]| p.iter().map(|v| v.map(f32::to_bits)).collect::<Vec<_>>();
                    assert!(bits(&got) == bits(&want), "{bands} bands, width {width}, {accumulation:?}");
                    assert_eq!(got_report, want_report, "{bands} bands, width {width}, {accumulation:?}");
                    assert!(want_report.nonfinite_pixels > 0 || width * bands < 211);
                }
            }
        }
    }
}

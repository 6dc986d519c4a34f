//! [`super::group_sums`] for f64 with AVX-512F intrinsics: two groups' eight pixels in one
//! register per channel, two registers at a time, where [`super::avx2`] holds one group per
//! register. On a core with 512-bit floating-point units (AMD Zen 5, Intel's server cores) a
//! register's multiplications and additions cost what an AVX2 one's do, so the sums take half
//! the instructions. Each lane is one pixel, added exactly as the portable code adds it (`w·s`
//! then `+`, no fused multiply-add, in its order), so the bits are the same (`super::tests`).

use std::arch::x86_64::{
    __m512d, _mm256_set_m128, _mm256_zextps128_ps256, _mm512_add_pd, _mm512_cvtps_pd, _mm512_mul_pd, _mm512_set1_pd,
    _mm512_setzero_pd, _mm512_storeu_pd, _mm_loadu_ps,
};

use super::{GroupSource, GROUP, LANES};

/// Pixels in one register: two groups.
const PIXELS: usize = 2 * GROUP;

/// The sums of groups `0..groups` of `source` (pixels `g·GROUP..`), each handed to `store`
/// with its group's index, in order.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn each_group<S: GroupSource>(
    source: &S,
    w: &[Vec<f64>; 3],
    groups: usize,
    store: &mut dyn FnMut(usize, [[f64; GROUP]; 3]),
) {
    const { assert!(PIXELS == 8, "one __m512d holds eight f64") };
    let mut g = 0;
    let mut store_pairs = |g: usize, registers: &[[[f64; PIXELS]; 3]], groups: usize| {
        for (i, group) in (g..g + groups).enumerate() {
            let half = |channel: &[f64; PIXELS]| -> [f64; GROUP] {
                channel[i % 2 * GROUP..][..GROUP].try_into().expect("a register holds two groups")
            };
            let sums = &registers[i / 2];
            store(group, [half(&sums[0]), half(&sums[1]), half(&sums[2])]);
        }
    };
    while g + 4 <= groups {
        // SAFETY: this function's caller guarantees AVX-512F.
        let registers = unsafe { sums::<S, 2, 2>(source, w, g * GROUP) };
        store_pairs(g, &registers, 4);
        g += 4;
    }
    if g + 2 <= groups {
        // SAFETY: as above.
        let registers = unsafe { sums::<S, 1, 2>(source, w, g * GROUP) };
        store_pairs(g, &registers, 2);
        g += 2;
    }
    if g < groups {
        // SAFETY: as above. The upper half of the register sums zeros and is not stored.
        let registers = unsafe { sums::<S, 1, 1>(source, w, g * GROUP) };
        store_pairs(g, &registers, 1);
    }
}

/// The sums of the `N` registers of pixels from pixel `x`, each register `HALVES` groups (1:
/// its upper half is zeros): each pixel exactly as [`super::group_sums`] adds it (each lane over
/// its bands, lanes folded in order from the start value of `Iterator::sum`, then the tail
/// bands), `N` registers side by side so that each weight is broadcast once for all of them.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn sums<S: GroupSource, const N: usize, const HALVES: usize>(
    source: &S,
    w: &[Vec<f64>; 3],
    x: usize,
) -> [[[f64; PIXELS]; 3]; N] {
    let bands = w[0].len();
    let chunks = bands / LANES * LANES;
    let (wx, wy, wz) = (&w[0][..bands], &w[1][..bands], &w[2][..bands]);
    let add_products = |acc: &mut [[__m512d; 3]; N], b: usize| {
        let weights = [_mm512_set1_pd(wx[b]), _mm512_set1_pd(wy[b]), _mm512_set1_pd(wz[b])];
        for (n, acc) in acc.iter_mut().enumerate() {
            let first = x + n * PIXELS;
            // SAFETY: each group is four readable f32; the loads have no alignment requirement.
            let low = unsafe { _mm_loadu_ps(source.group(b, first).as_ptr()) };
            let eight = if HALVES == 2 {
                // SAFETY: as above.
                _mm256_set_m128(unsafe { _mm_loadu_ps(source.group(b, first + GROUP).as_ptr()) }, low)
            } else {
                _mm256_zextps128_ps256(low)
            };
            let s = _mm512_cvtps_pd(eight);
            for (a, w) in acc.iter_mut().zip(weights) {
                *a = _mm512_add_pd(*a, _mm512_mul_pd(w, s));
            }
        }
    };
    let mut total = [[_mm512_set1_pd(std::iter::empty::<&f64>().sum::<f64>()); 3]; N];
    for l in 0..LANES {
        let mut lane = [[_mm512_setzero_pd(); 3]; N];
        for b in (l..chunks).step_by(LANES) {
            add_products(&mut lane, b);
        }
        for (total, lane) in total.iter_mut().zip(lane) {
            for (t, l) in total.iter_mut().zip(lane) {
                *t = _mm512_add_pd(*t, l);
            }
        }
    }
    for b in chunks..bands {
        add_products(&mut total, b);
    }
    // Loops rather than `array::map`, as in `super::avx2`: std's `map` would call the closure.
    let mut sums = [[[0.0; PIXELS]; 3]; N];
    for (sums, total) in sums.iter_mut().zip(total) {
        for (sum, total) in sums.iter_mut().zip(total) {
            // SAFETY: `sum` is eight writable f64; the store has no alignment requirement.
            unsafe { _mm512_storeu_pd(sum.as_mut_ptr(), total) };
        }
    }
    sums
}

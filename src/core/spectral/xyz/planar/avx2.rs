//! [`super::group_sums`] for f64 with AVX2 intrinsics: a group's four pixels in one register per
//! channel, two groups at a time. The compiler's own vectorisation of the portable loop nest
//! shuffles scalars in and out of registers; this keeps the lanes' sums in registers over each
//! lane's bands, and the loop over groups is compiled with AVX2 too, so each group's sums are
//! inlined into it (a call per group, through the feature check, cost more than the sums). The
//! operations are the portable code's, in its order (`w·s` then `+`, no fused multiply-add), so
//! the bits are the same (tested in `super::tests`).

use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_cvtps_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    _mm_loadu_ps,
};

use super::{GroupSource, GROUP, LANES};

/// The sums of groups `0..groups` of `source` (pixels `g·GROUP..`), each handed to `store`
/// with its group's index, in order.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn each_group<S: GroupSource>(
    source: &S,
    w: &[Vec<f64>; 3],
    groups: usize,
    store: &mut dyn FnMut(usize, [[f64; GROUP]; 3]),
) {
    const { assert!(GROUP == 4, "one __m256d holds four f64") };
    let mut g = 0;
    while g + 2 <= groups {
        // SAFETY: this function's caller guarantees AVX2.
        let [first, second] = unsafe { sums::<S, 2>(source, w, g * GROUP) };
        store(g, first);
        store(g + 1, second);
        g += 2;
    }
    if g < groups {
        // SAFETY: as above.
        let [last] = unsafe { sums::<S, 1>(source, w, g * GROUP) };
        store(g, last);
    }
}

/// The sums of the `N` groups from pixel `x`: each group's pixels exactly as
/// [`super::group_sums`] adds them (each lane over its bands, lanes folded in order from the
/// start value of `Iterator::sum`, then the tail bands), `N` groups side by side so that each
/// weight is broadcast once for all of them.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn sums<S: GroupSource, const N: usize>(source: &S, w: &[Vec<f64>; 3], x: usize) -> [[[f64; GROUP]; 3]; N] {
    let bands = w[0].len();
    let chunks = bands / LANES * LANES;
    let (wx, wy, wz) = (&w[0][..bands], &w[1][..bands], &w[2][..bands]);
    let add_products = |acc: &mut [[__m256d; 3]; N], b: usize| {
        let weights = [_mm256_set1_pd(wx[b]), _mm256_set1_pd(wy[b]), _mm256_set1_pd(wz[b])];
        for (n, acc) in acc.iter_mut().enumerate() {
            let four = source.group(b, x + n * GROUP);
            // SAFETY: `four` is four readable f32; the load has no alignment requirement.
            let s = _mm256_cvtps_pd(unsafe { _mm_loadu_ps(four.as_ptr()) });
            for (a, w) in acc.iter_mut().zip(weights) {
                *a = _mm256_add_pd(*a, _mm256_mul_pd(w, s));
            }
        }
    };
    let mut total = [[_mm256_set1_pd(std::iter::empty::<&f64>().sum::<f64>()); 3]; N];
    for l in 0..LANES {
        let mut lane = [[_mm256_setzero_pd(); 3]; N];
        for b in (l..chunks).step_by(LANES) {
            add_products(&mut lane, b);
        }
        for (total, lane) in total.iter_mut().zip(lane) {
            for (t, l) in total.iter_mut().zip(lane) {
                *t = _mm256_add_pd(*t, l);
            }
        }
    }
    for b in chunks..bands {
        add_products(&mut total, b);
    }
    // Loops rather than `array::map`: a closure handed to std's (non-AVX2) `map` is called, not
    // inlined, once per group and channel, with its register passed through memory.
    let mut sums = [[[0.0; GROUP]; 3]; N];
    for (sums, total) in sums.iter_mut().zip(total) {
        for (sum, total) in sums.iter_mut().zip(total) {
            // SAFETY: `sum` is four writable f64; the store has no alignment requirement.
            unsafe { _mm256_storeu_pd(sum.as_mut_ptr(), total) };
        }
    }
    sums
}

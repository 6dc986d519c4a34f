//! [`super::group_sums`] for f64 with AVX2 intrinsics: a group's four pixels in one register per
//! channel, two groups at a time ([`super::registers`]' lane loop). The compiler's own
//! vectorisation of the portable loop nest shuffles scalars in and out of registers; this keeps
//! the lanes' sums in registers over each lane's bands, and the loop over groups is compiled with
//! AVX2 too, so each group's sums are inlined into it (a call per group, through the feature
//! check, cost more than the sums). Same operations in the same order, so the same bits (tested
//! in `super::tests`).

use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_cvtps_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm_loadu_ps,
};

use super::registers::{sums, F64Lanes};
use super::{GroupSource, GROUP};

impl F64Lanes for __m256d {
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn splat(value: f64) -> Self {
        _mm256_set1_pd(value)
    }

    /// A register is one group: `whole` is always so.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn load<S: GroupSource>(source: &S, b: usize, x: usize, _whole: bool) -> Self {
        // SAFETY: a group is four readable f32; the load has no alignment requirement.
        _mm256_cvtps_pd(unsafe { _mm_loadu_ps(source.group(b, x).as_ptr()) })
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn add_product(self, w: Self, s: Self) -> Self {
        _mm256_add_pd(self, _mm256_mul_pd(w, s))
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn add(self, other: Self) -> Self {
        _mm256_add_pd(self, other)
    }
}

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
    while g < groups {
        let n = if g + 2 <= groups { 2 } else { 1 };
        // SAFETY: this function's caller guarantees AVX2.
        let registers: [[__m256d; 3]; 2] = if n == 2 {
            unsafe { sums::<__m256d, S, 2>(source, w, (g * GROUP, GROUP), true) }
        } else {
            let [last] = unsafe { sums::<__m256d, S, 1>(source, w, (g * GROUP, GROUP), true) };
            [last, last]
        };
        for (i, channels) in registers.iter().take(n).enumerate() {
            // Loops rather than `array::map`: a closure handed to std's (non-AVX2) `map` is
            // called, not inlined, once per group and channel, with its register passed
            // through memory.
            let mut group = [[0.0; GROUP]; 3];
            for (sum, &register) in group.iter_mut().zip(channels) {
                // SAFETY: `sum` is four writable f64; the store has no alignment requirement.
                unsafe { _mm256_storeu_pd(sum.as_mut_ptr(), register) };
            }
            store(g + i, group);
        }
        g += n;
    }
}

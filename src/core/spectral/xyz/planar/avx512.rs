//! [`super::group_sums`] for f64 with AVX-512F intrinsics: two groups' eight pixels in one
//! register per channel, two registers at a time, where [`super::avx2`] holds one group per
//! register ([`super::registers`]' lane loop). On a core with 512-bit floating-point units (AMD
//! Zen 5, Intel's server cores) a register's multiplications and additions cost what an AVX2
//! one's do, so the sums take half the instructions. Same operations in the same order, so the
//! same bits (`super::tests`).

use std::arch::x86_64::{
    __m512d, _mm256_set_m128, _mm256_zextps128_ps256, _mm512_add_pd, _mm512_cvtps_pd, _mm512_mul_pd, _mm512_set1_pd,
    _mm512_storeu_pd, _mm_loadu_ps,
};

use super::registers::{sums, F64Lanes};
use super::{GroupSource, GROUP};

/// Pixels in one register: two groups.
const PIXELS: usize = 2 * GROUP;

impl F64Lanes for __m512d {
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn splat(value: f64) -> Self {
        _mm512_set1_pd(value)
    }

    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn load<S: GroupSource>(source: &S, b: usize, x: usize, whole: bool) -> Self {
        // SAFETY: each group is four readable f32; the loads have no alignment requirement.
        let low = unsafe { _mm_loadu_ps(source.group(b, x).as_ptr()) };
        let eight = if whole {
            // SAFETY: as above.
            _mm256_set_m128(unsafe { _mm_loadu_ps(source.group(b, x + GROUP).as_ptr()) }, low)
        } else {
            _mm256_zextps128_ps256(low)
        };
        _mm512_cvtps_pd(eight)
    }

    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn add_product(self, w: Self, s: Self) -> Self {
        _mm512_add_pd(self, _mm512_mul_pd(w, s))
    }

    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn add(self, other: Self) -> Self {
        _mm512_add_pd(self, other)
    }
}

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
    while g < groups {
        // Four groups in two registers, else two in one, else the last alone in half of one
        // (its upper half sums zeros and is not stored).
        let n = (groups - g).min(4);
        // SAFETY: this function's caller guarantees AVX-512F.
        let registers: [[__m512d; 3]; 2] = match n {
            4 => unsafe { sums::<__m512d, S, 2>(source, w, (g * GROUP, PIXELS), true) },
            _ => {
                let [first] = unsafe { sums::<__m512d, S, 1>(source, w, (g * GROUP, PIXELS), n >= 2) };
                [first, first]
            }
        };
        let n = if n == 3 { 2 } else { n };
        let mut pixels = [[[0.0; PIXELS]; 3]; 2];
        for (sums, channels) in pixels.iter_mut().zip(&registers).take(n.div_ceil(2)) {
            for (sum, &register) in sums.iter_mut().zip(channels) {
                // SAFETY: `sum` is eight writable f64; the store has no alignment requirement.
                unsafe { _mm512_storeu_pd(sum.as_mut_ptr(), register) };
            }
        }
        for i in 0..n {
            let half = |channel: &[f64; PIXELS]| -> [f64; GROUP] {
                channel[i % 2 * GROUP..][..GROUP].try_into().expect("a register holds two groups")
            };
            let sums = &pixels[i / 2];
            store(g + i, [half(&sums[0]), half(&sums[1]), half(&sums[2])]);
        }
        g += n;
    }
}

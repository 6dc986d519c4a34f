//! [`super::group_sums`] for f64 with AVX2 intrinsics: a group's four pixels in one register per
//! channel. The compiler's own vectorisation of the portable loop nest shuffles scalars in and
//! out of registers; this keeps the lanes' sums in registers over each lane's bands. The
//! operations are the portable code's, in its order (`w·s` then `+`, no fused multiply-add), so
//! the bits are the same (tested in `super::tests`).

use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_cvtps_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    _mm_loadu_ps,
};

use super::{GroupSource, GROUP, LANES};

/// The sums of the four pixels from pixel `x` of `source`.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn group_sums<S: GroupSource>(source: &S, w: &[Vec<f64>; 3], x: usize) -> [[f64; GROUP]; 3] {
    const { assert!(GROUP == 4, "one __m256d holds four f64") };
    let bands = w[0].len();
    let chunks = bands / LANES * LANES;
    let group = |b: usize| -> __m256d {
        let four = source.group(b, x);
        // SAFETY: `four` is four readable f32; the load has no alignment requirement.
        _mm256_cvtps_pd(unsafe { _mm_loadu_ps(four.as_ptr()) })
    };
    let add_products = |acc: &mut [__m256d; 3], b: usize, s: __m256d| {
        for (a, w) in acc.iter_mut().zip(w) {
            *a = _mm256_add_pd(*a, _mm256_mul_pd(_mm256_set1_pd(w[b]), s));
        }
    };
    let mut sums = [_mm256_set1_pd(std::iter::empty::<&f64>().sum::<f64>()); 3];
    for l in 0..LANES {
        let mut lane = [_mm256_setzero_pd(); 3];
        for b in (l..chunks).step_by(LANES) {
            add_products(&mut lane, b, group(b));
        }
        for (sum, lane) in sums.iter_mut().zip(lane) {
            *sum = _mm256_add_pd(*sum, lane);
        }
    }
    for b in chunks..bands {
        add_products(&mut sums, b, group(b));
    }
    let mut out = [[0.0; GROUP]; 3];
    for (o, sum) in out.iter_mut().zip(sums) {
        // SAFETY: `o` is four writable f64; the store has no alignment requirement.
        unsafe { _mm256_storeu_pd(o.as_mut_ptr(), sum) };
    }
    out
}

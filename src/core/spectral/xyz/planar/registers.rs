//! The lane loop of the register kernels ([`super::avx2`], [`super::avx512`]): each pixel in one
//! lane of a register of f64, its sums added exactly as [`super::group_sums`] adds them (each of
//! [`LANES`] lanes of bands from `0 + w·s`, folded in lane order from the start value of
//! `Iterator::sum`, then the tail bands in order; `w·s` rounded, then `+`, no fused
//! multiply-add), so every kernel gives the portable loop's bits. Only the register differs.

use super::{GroupSource, LANES};

/// A register of f64, a pixel in each lane, and the operations the sums take. Its functions are
/// compiled for the register's instructions and inlined into a kernel compiled for them too.
pub(super) trait F64Lanes: Copy {
    /// Every lane `value`.
    ///
    /// # Safety
    /// The CPU must support the register's instructions (so for every function here).
    unsafe fn splat(value: f64) -> Self;

    /// Band `b` of the register's pixels from pixel `x`, as f64; with `whole` false, only
    /// the first group's pixels are read and the other lanes are 0.
    ///
    /// # Safety
    /// As [`Self::splat`].
    unsafe fn load<S: GroupSource>(source: &S, b: usize, x: usize, whole: bool) -> Self;

    /// `self + w·s`, the product rounded before the sum.
    ///
    /// # Safety
    /// As [`Self::splat`].
    unsafe fn add_product(self, w: Self, s: Self) -> Self;

    /// `self + other`.
    ///
    /// # Safety
    /// As [`Self::splat`].
    unsafe fn add(self, other: Self) -> Self;
}

/// The sums of `N` registers of pixels side by side from pixel `x`, `pixels` apart (`whole`:
/// as [`F64Lanes::load`]), each weight broadcast once for all of them.
///
/// # Safety
/// As [`F64Lanes::splat`].
#[inline(always)]
pub(super) unsafe fn sums<R: F64Lanes, S: GroupSource, const N: usize>(
    source: &S,
    w: &[Vec<f64>; 3],
    (x, pixels): (usize, usize),
    whole: bool,
) -> [[R; 3]; N] {
    let bands = w[0].len();
    let chunks = bands / LANES * LANES;
    // SAFETY (every block below): this function's caller guarantees the register's instructions.
    let start = std::iter::empty::<&f64>().sum::<f64>();
    let mut total = [[unsafe { R::splat(start) }; 3]; N];
    for l in 0..LANES {
        let mut lane = [[unsafe { R::splat(0.0) }; 3]; N];
        for b in (l..chunks).step_by(LANES) {
            unsafe { add_products(&mut lane, source, w, b, (x, pixels), whole) };
        }
        for (total, lane) in total.iter_mut().zip(lane) {
            for (t, l) in total.iter_mut().zip(lane) {
                *t = unsafe { t.add(l) };
            }
        }
    }
    for b in chunks..bands {
        unsafe { add_products(&mut total, source, w, b, (x, pixels), whole) };
    }
    total
}

/// `acc[n][c] += w[c][b]·s` for band `b` of each of the `N` registers' pixels (as [`sums`]
/// places them): a function inlined whole, where a closure would be called once per band.
///
/// # Safety
/// As [`F64Lanes::splat`].
#[inline(always)]
unsafe fn add_products<R: F64Lanes, S: GroupSource, const N: usize>(
    acc: &mut [[R; 3]; N],
    source: &S,
    w: &[Vec<f64>; 3],
    b: usize,
    (x, pixels): (usize, usize),
    whole: bool,
) {
    // SAFETY (both blocks): this function's caller guarantees the register's instructions.
    let weights = unsafe { [R::splat(w[0][b]), R::splat(w[1][b]), R::splat(w[2][b])] };
    for (n, acc) in acc.iter_mut().enumerate() {
        let s = unsafe { R::load(source, b, x + n * pixels, whole) };
        for (a, w) in acc.iter_mut().zip(weights) {
            *a = unsafe { a.add_product(w, s) };
        }
    }
}

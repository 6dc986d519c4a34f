//! The chroma where CSS Color 4 oklch gamut mapping stops, tabulated per hue and lightness once
//! per RGB space, so the slider maps a pixel with one table look-up instead of a bisection.
//!
//! CSS Color Module Level 4 §13.2 reduces OKLCh chroma at constant L and h until the clipped colour
//! is within ΔEOK 0.02 (the JND) of the unclipped one. Along one (L, h) line the answer depends on
//! L and h only: the colour whose chroma C is at most the stopping chroma c*(L, h) maps to its
//! clip (that is itself when it is in gamut), a colour beyond maps to the clip of (L, c*, h)
//! (see [`crate::core::render::slider`]). So c* is a function on the (L, h) plane, built here by running
//! the reference bisection ([`oklch_css`]) at every node of a grid.
//!
//! c*(L) at one hue rises from 0 at black to a cusp and falls back to 0 at white, with a kink at
//! the cusp (Ottosson, "sRGB gamut clipping", 2021, <https://bottosson.github.io/posts/gamutclipping/>,
//! describes the same shape of the gamut boundary). A uniform grid in L would smear that kink by
//! half a cell, so each hue column has its own nodes: [`NODES_PER_SIDE`] from black to its cusp
//! (dense near black) and as many evenly spaced from the cusp to white, the cusp on a node.
//! Between nodes the table is interpolated linearly; between two hue columns it is interpolated at
//! the same node, not the same L (the lightness axis follows the cusp interpolated between the
//! columns), so the kink stays on a node at every hue.

use rayon::prelude::*;

use std::sync::OnceLock;

use super::colorspace::{Primaries, RgbSpace};
use super::gamut::oklch_css;
use super::oklab::{OklabSpace, Oklch};

/// Hue columns over the full turn (Δh = 2π/1024 ≈ 0.35°).
pub const HUES: usize = 1024;
/// Lightness nodes between black and the cusp, and again between the cusp and white.
pub const NODES_PER_SIDE: usize = 32;
/// Lightness nodes of one hue column, black to white.
pub const NODES: usize = 2 * NODES_PER_SIDE + 1;
/// A chroma beyond every RGB gamut spectone offers (sRGB reaches 0.32, at blue), where the
/// search starts.
const PROBE_CHROMA: f64 = 0.6;

/// c*(L, h) on the grid, for one RGB space.
#[derive(Debug, Clone)]
pub struct StoppingChroma {
    /// Lightness of each hue column's cusp (the L of its largest c*).
    cusp_l: Vec<f32>,
    /// `HUES × NODES` chromas, column by column.
    chroma: Vec<f32>,
    /// Per cell (hue column × node interval, `HUES × NODES`): how far linear interpolation
    /// missed the reference at the cell's middle in L and in hue, 0 where it was within
    /// [`SMOOTH`]. Where E(c) has a plateau near the JND (the sRGB blue cusp, near black) c*
    /// changes abruptly and such cells need the search, in a bracket of that width.
    miss: Vec<f32>,
}

/// An interpolation miss below this (in chroma) is taken as exact.
pub const SMOOTH: f32 = 4e-4;

/// c* read from the table: interpolated, and the half-width of the bracket the search must
/// still look in (0 when the interpolated value is good as it is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableChroma {
    /// Interpolated c*.
    pub chroma: f32,
    /// Half-width of the bracket around `chroma`.
    pub uncertainty: f32,
}

impl StoppingChroma {
    /// Runs the reference bisection at every node and at the middle of every cell: 1024 × 65 × 3
    /// searches plus a cusp search per hue, about 0.3 s on one core, in parallel over the hues.
    pub fn new(space: &RgbSpace) -> Self {
        let oklab = OklabSpace::new(space);
        let columns: Vec<(f32, Vec<f32>)> =
            (0..HUES).into_par_iter().map(|i| column(&oklab, hue_angle(i as f64))).collect();
        let cusp_l = columns.iter().map(|c| c.0).collect();
        let chroma = columns.into_iter().flat_map(|c| c.1).collect();
        let mut table = Self { cusp_l, chroma, miss: Vec::new() };
        table.miss = (0..HUES).into_par_iter().flat_map_iter(|i| table.column_misses(&oklab, i)).collect();
        table
    }

    /// The table of `primaries`, built on first use and kept for the process (the slider's f32
    /// path reads it).
    pub fn of(primaries: Primaries) -> &'static StoppingChroma {
        static SEED: OnceLock<StoppingChroma> = OnceLock::new();
        static SRGB: OnceLock<StoppingChroma> = OnceLock::new();
        let cell = match primaries {
            Primaries::Seed => &SEED,
            Primaries::Srgb => &SRGB,
        };
        cell.get_or_init(|| StoppingChroma::new(&primaries.space()))
    }

    /// The interpolation misses of column `i`'s cells (see `miss`): at each cell's middle node in
    /// the column itself, and halfway to the next column.
    fn column_misses(&self, oklab: &OklabSpace, i: usize) -> Vec<f32> {
        let h = hue_angle(i as f64);
        let half_hue = hue_angle(i as f64 + 0.5);
        let miss = |got: f32, want: f64| {
            let m = (f64::from(got) - want).abs() as f32;
            if m < SMOOTH {
                0.0
            } else {
                m
            }
        };
        (0..NODES)
            .map(|j| {
                let node = j as f32 + 0.5;
                let l = node_l(self.cusp_l[i], node);
                let along_l = miss(self.interpolated(l, i as f32), reference_chroma(oklab, f64::from(l), h));
                let hue = i as f32 + 0.5;
                let l = node_l(self.cusp_at(hue).3, node);
                let across = miss(self.interpolated(l, hue), reference_chroma(oklab, f64::from(l), half_hue));
                along_l.max(across)
            })
            .collect()
    }

    /// The table's hue coordinate of OKLab (a, b): h/(2π)·[`HUES`], in [0, HUES].
    pub fn hue_coordinate(a: f64, b: f64) -> f32 {
        let turn = b.atan2(a).rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
        // A turn of exactly 1 gives HUES, which `at` reads as column 0 (the same hue).
        ((turn * HUES as f64) as f32).clamp(0.0, HUES as f32)
    }

    /// c* at lightness `l` ∈ (0, 1) and hue coordinate `hue` (from [`Self::hue_coordinate`]),
    /// with the uncertainty of the cells it was read from.
    #[inline]
    pub fn at(&self, l: f32, hue: f32) -> TableChroma {
        let (chroma, [a, b]) = self.lookup(l, hue);
        TableChroma { chroma, uncertainty: bracket(self.miss[a].max(self.miss[b])) }
    }

    /// c* interpolated, and the two cells (index into `miss`) it was read from.
    #[inline]
    fn lookup(&self, l: f32, hue: f32) -> (f32, [usize; 2]) {
        let (i, next, t, cusp) = self.cusp_at(hue);
        let (j, f) = node_cell(node_of(cusp, l));
        let chroma = (1.0 - t) * self.in_column(i, j, f) + t * self.in_column(next, j, f);
        (chroma, [i * NODES + j, next * NODES + j])
    }

    /// c* interpolated, without the uncertainty (what `miss` measures).
    fn interpolated(&self, l: f32, hue: f32) -> f32 {
        self.lookup(l, hue).0
    }

    /// The two hue columns around `hue`, the weight of the second, and the cusp's L between them.
    #[inline]
    fn cusp_at(&self, hue: f32) -> (usize, usize, f32, f32) {
        let i = (hue as usize).min(HUES - 1);
        let next = if i + 1 == HUES { 0 } else { i + 1 };
        let t = hue - i as f32;
        (i, next, t, (1.0 - t) * self.cusp_l[i] + t * self.cusp_l[next])
    }

    /// c* of column `i` at fraction `f` of the way from node `j` to node `j + 1`.
    #[inline]
    fn in_column(&self, i: usize, j: usize, f: f32) -> f32 {
        let at = i * NODES + j;
        (1.0 - f) * self.chroma[at] + f * self.chroma[at + 1]
    }
}

/// The half-width of the search's bracket around an interpolated c* whose cell missed by
/// `miss`: four times the miss and a margin of 1e-3 (0 for a certain cell). Increasing in the
/// miss, so the larger bracket of two cells is the bracket of the larger miss.
fn bracket(miss: f32) -> f32 {
    if miss > 0.0 {
        4.0 * miss + 1e-3
    } else {
        0.0
    }
}

/// The (fractional) node of lightness `l` on an axis whose cusp is at `cusp`, in [0, NODES − 1]:
/// quadratic from black to the cusp, linear from the cusp to white.
#[inline]
fn node_of(cusp: f32, l: f32) -> f32 {
    let side = NODES_PER_SIDE as f32;
    let node = if l <= cusp { (l / cusp).sqrt() * side } else { side + (l - cusp) / (1.0 - cusp) * side };
    node.clamp(0.0, (NODES - 1) as f32)
}

/// The node interval of fractional node `node` and the fraction into it.
#[inline]
fn node_cell(node: f32) -> (usize, f32) {
    let j = (node as usize).min(NODES - 2);
    (j, node - j as f32)
}

/// The lightness of fractional node `node` on an axis whose cusp is at `cusp` (the inverse of
/// [`node_of`]).
fn node_l(cusp: f32, node: f32) -> f32 {
    let side = NODES_PER_SIDE as f32;
    if node <= side {
        cusp * (node / side).powi(2)
    } else {
        (cusp + (1.0 - cusp) * (node - side) / side).min(1.0)
    }
}

/// The hue angle of column `i` (radians, 0 to 2π).
fn hue_angle(i: f64) -> f64 {
    i / HUES as f64 * std::f64::consts::TAU
}

/// The stopping chroma of the reference bisection at (L, h): start from a colour far outside the
/// gamut and read where [`oklch_css`] stopped.
///
/// At L = 0 and L = 1 the search does not run (CSS maps L ≤ 0 to black and L ≥ 1 to white), but
/// just inside them it stops well away from the axis (the clip of a nearly black or white colour
/// is within the JND of it), so the end nodes hold the limits, taken 1e-6 inside.
fn reference_chroma(oklab: &OklabSpace, l: f64, h: f64) -> f64 {
    let l = l.clamp(1e-6, 1.0 - 1e-6);
    let rgb = oklab.rgb_from_oklab(Oklch { l, c: PROBE_CHROMA, h }.to_lab());
    oklch_css(rgb, oklab).search_point.c
}

/// One hue column: the cusp (golden-section search for the largest c* over L) and c* at the
/// column's nodes.
fn column(oklab: &OklabSpace, h: f64) -> (f32, Vec<f32>) {
    let c = |l: f64| reference_chroma(oklab, l, h);
    let golden = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (0.02, 0.999);
    while hi - lo > 1e-6 {
        let (a, b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        if c(a) < c(b) {
            lo = a;
        } else {
            hi = b;
        }
    }
    let cusp = 0.5 * (lo + hi);
    let side = NODES_PER_SIDE as f64;
    let nodes = (0..NODES).map(|j| {
        let j = j as f64;
        let l = if j <= side { cusp * (j / side).powi(2) } else { cusp + (1.0 - cusp) * (j - side) / side };
        c(l) as f32
    });
    (cusp as f32, nodes.collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::colour::colorspace::Primaries;

    #[test]
    fn table_or_its_bracket_holds_the_bisection_between_nodes() {
        // Off-grid points (between hue columns and lightness nodes) against a direct search: a
        // certain cell interpolates within 0.002 (the slider's ΔEOK tolerance), an uncertain one
        // brackets the answer.
        for primaries in Primaries::ALL {
            let space = primaries.space();
            let table = StoppingChroma::new(&space);
            let oklab = OklabSpace::new(&space);
            let (mut worst, mut uncertain) = (0f64, 0);
            for i in 0..97 {
                let h = (i as f64 + 0.37) / 97.0 * std::f64::consts::TAU;
                for j in 0..80 {
                    let l = j as f64 / 80.0 + 0.0031;
                    let want = reference_chroma(&oklab, l, h);
                    let got = table.at(l as f32, StoppingChroma::hue_coordinate(h.cos(), h.sin()));
                    let miss = (f64::from(got.chroma) - want).abs();
                    if got.uncertainty == 0.0 {
                        worst = worst.max(miss);
                    } else {
                        uncertain += 1;
                        assert!(miss <= f64::from(got.uncertainty), "{primaries} L {l} h {h}: {got:?} vs {want}");
                    }
                }
            }
            assert!(worst < 2e-3, "{primaries}: largest chroma error {worst}");
            assert!(uncertain < 97 * 80 / 10, "{primaries}: {uncertain} uncertain cells");
        }
    }

    #[test]
    fn srgb_blue_cusp_is_where_ottosson_puts_it() {
        // Ottosson 2021: the sRGB blue primary (0, 0, 1) is the cusp of its hue, at OKLab
        // L 0.452, C 0.313 (oklch of #0000ff in CSS Color 4: 45.2% 0.313 264.05°).
        let table = StoppingChroma::new(&Primaries::Srgb.space());
        let h = 264.052f64.to_radians();
        let hue = StoppingChroma::hue_coordinate(h.cos(), h.sin());
        let i = hue.round() as usize;
        assert!((table.cusp_l[i] - 0.452).abs() < 0.01, "{}", table.cusp_l[i]);
        // c* sits a little beyond the boundary (the clip is within the JND of it).
        let c = table.at(0.452, hue).chroma;
        assert!(c > 0.313 && c < 0.36, "{c}");
    }
}

//! Luminance/chroma images (`Y`, `RY`, `BY`) back to RGB, the way OpenEXR's RGBA interface reads
//! them (`ImfRgbaYca.cpp`, `ImfRgbaFile.cpp` `RgbaInputFile::FromYca`):
//!
//! 1. chroma sampled 2×2 is upsampled by OpenEXR's 27-tap filter, first along each chroma row,
//!    then down each column; the image's edges are padded with the first and the last chroma
//!    sample (OpenEXR pads with the first and the second-to-last pixel, which is the same sample
//!    where the width or height is even);
//! 2. R = (RY + 1)·Y, B = (BY + 1)·Y, G = (Y − R·yw.x − B·yw.z) / yw.y, with yw the luminance
//!    weights of the file's chromaticities; RY = BY = 0 gives R = G = B = Y exactly;
//! 3. a pixel much more saturated than its four diagonal neighbours is desaturated towards them
//!    at constant luminance (`fixSaturation`), which removes the filter's ringing at hard edges.
//!
//! Chroma at full resolution needs neither the filter nor step 3 (OpenEXR's RGBA interface does
//! not read it; the formula of step 2 is applied as is). OpenEXR keeps each step in `half`; this
//! keeps `f32`, within a half's rounding of it.

use std::path::Path;

use super::error::{ExrError, LayoutProblem};
use super::placer::Plane;

/// How the chroma channels are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ChromaSampling {
    /// RY and BY at every pixel.
    Full,
    /// RY and BY at every second pixel of every second row, as OpenEXR's RGBA interface writes.
    Half,
}

impl ChromaSampling {
    /// The sampling of RY (`ry`) and BY (`by`); they must agree and be 1×1 or 2×2.
    pub(super) fn of(path: &Path, ry: (usize, usize), by: (usize, usize), name: &str) -> Result<Self, ExrError> {
        match (ry, by) {
            ((1, 1), (1, 1)) => Ok(ChromaSampling::Full),
            ((2, 2), (2, 2)) => Ok(ChromaSampling::Half),
            _ => Err(ExrError::Layout {
                path: path.to_path_buf(),
                reason: LayoutProblem::ChromaSampling { channel: name.to_string(), ry, by },
            }),
        }
    }

    /// The sampling factors (x, y).
    pub(super) fn factors(self) -> (usize, usize) {
        match self {
            ChromaSampling::Full => (1, 1),
            ChromaSampling::Half => (2, 2),
        }
    }
}

/// The half-band filter's taps at odd distances 1, 3, …, 13 from a missing sample
/// (`reconstructChromaHoriz`, `reconstructChromaVert`; symmetric, summing to 1 within 2e-6).
const TAPS: [f32; 7] = [0.627123, -0.186077, 0.087929, -0.043159, 0.019597, -0.007540, 0.002128];

/// R, G, B planes over Y's grid (the data window).
pub(super) fn reconstruct_rgb(
    y: &Plane,
    ry: &Plane,
    by: &Plane,
    sampling: ChromaSampling,
    yw: [f64; 3],
) -> [Vec<f32>; 3] {
    let (w, h) = (y.cols, y.rows);
    let yw = yw.map(|v| v as f32);
    match sampling {
        ChromaSampling::Full => {
            let mut rgb = [vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]];
            for i in 0..w * h {
                let chroma = |p: &Plane| p.data.get(i).copied().unwrap_or(0.0);
                let c = yca_to_rgb(y.data[i], chroma(ry), chroma(by), yw);
                for (plane, v) in rgb.iter_mut().zip(c) {
                    plane[i] = v;
                }
            }
            rgb
        }
        ChromaSampling::Half => {
            let r_rows = upsample_rows(ry, w);
            let b_rows = upsample_rows(by, w);
            // Rows −1 and h are the neighbours `fixSaturation` sees at the edges.
            let row_rgb = |v: i64| -> Vec<[f32; 3]> {
                let luma = &y.data[clamp_row(v, h) * w..][..w];
                let cr = column_chroma(&r_rows, v, h, w);
                let cb = column_chroma(&b_rows, v, h, w);
                (0..w).map(|x| yca_to_rgb(luma[x], cr[x], cb[x], yw)).collect()
            };
            let mut rgb = [vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]];
            let (mut above, mut here) = (row_rgb(-1), row_rgb(0));
            for row in 0..h {
                let below = row_rgb(row as i64 + 1);
                let fixed = fix_saturation(yw, &above, &here, &below);
                for (x, p) in fixed.iter().enumerate() {
                    for (plane, v) in rgb.iter_mut().zip(p) {
                        plane[row * w + x] = *v;
                    }
                }
                above = std::mem::replace(&mut here, below);
            }
            rgb
        }
    }
}

/// The data row OpenEXR reads for virtual row `v` (`readYCAScanLine`): rows above the image
/// are the first, rows below it the second-to-last.
fn clamp_row(v: i64, h: usize) -> usize {
    if v < 0 {
        0
    } else if v as usize >= h {
        h.saturating_sub(2)
    } else {
        v as usize
    }
}

/// Each chroma row upsampled to `w` pixels (`reconstructChromaHoriz`): even pixels are the
/// samples, odd ones the filter over the even neighbours.
fn upsample_rows(plane: &Plane, w: usize) -> Vec<Vec<f32>> {
    if plane.cols == 0 {
        return Vec::new();
    }
    (0..plane.rows)
        .map(|r| {
            let row = &plane.data[r * plane.cols..][..plane.cols];
            let s = |i: i64| row[i.clamp(0, plane.cols as i64 - 1) as usize];
            (0..w as i64)
                .map(|j| {
                    if j % 2 == 0 {
                        s(j / 2)
                    } else {
                        half_band(|k| s((j - k).div_euclid(2)) + s((j + k).div_euclid(2)))
                    }
                })
                .collect()
        })
        .collect()
}

/// `Σ TAPS[i] · pair(2i + 1)`: the filter, given the sum of the two samples at each distance.
fn half_band(pair: impl Fn(i64) -> f32) -> f32 {
    TAPS.iter().enumerate().map(|(i, t)| t * pair(2 * i as i64 + 1)).sum()
}

/// The chroma of virtual row `v` (`reconstructChromaVert` on odd rows): an even row is its own
/// (upsampled) chroma row, an odd one the filter over the even rows around it.
fn column_chroma(rows: &[Vec<f32>], v: i64, h: usize, w: usize) -> Vec<f32> {
    let at = |e: i64, x: usize| chroma_row(rows, e, h).get(x).copied().unwrap_or(0.0);
    if v.rem_euclid(2) == 0 {
        return (0..w).map(|x| at(v, x)).collect();
    }
    (0..w).map(|x| half_band(|k| at(v - k, x) + at(v + k, x))).collect()
}

/// The upsampled chroma row of even virtual row `e` (empty where there is no chroma).
fn chroma_row(rows: &[Vec<f32>], e: i64, h: usize) -> &[f32] {
    let r = (clamp_row(e, h) / 2).min(rows.len().saturating_sub(1));
    rows.get(r).map_or(&[][..], Vec::as_slice)
}

/// `YCAtoRGBA`: R = (RY + 1)·Y, B = (BY + 1)·Y, G from Y = yw · RGB; no chroma is grey.
///
/// Example: Y = 1, RY = 0.5, BY = 0 with Rec.709 weights gives R = 1.5, B = 1, and
/// G = (1 − 1.5·0.2126 − 0.0722) / 0.7152 = 0.851370.
pub(super) fn yca_to_rgb(y: f32, ry: f32, by: f32, yw: [f32; 3]) -> [f32; 3] {
    if ry == 0.0 && by == 0.0 {
        return [y; 3];
    }
    let r = (ry + 1.0) * y;
    let b = (by + 1.0) * y;
    [r, (y - r * yw[0] - b * yw[2]) / yw[1], b]
}

/// 1 − min/max of a pixel's R, G, B (0 for a non-positive maximum).
fn saturation(p: [f32; 3]) -> f32 {
    let max = p[0].max(p[1]).max(p[2]);
    let min = p[0].min(p[1]).min(p[2]);
    if max > 0.0 {
        1.0 - min / max
    } else {
        0.0
    }
}

/// `fixSaturation`: a pixel more saturated than 1 − (1 − s̄)/4, s̄ the mean saturation of its
/// four diagonal neighbours (at most 1), is pulled to that saturation towards its maximum and
/// rescaled to its luminance.
fn fix_saturation(yw: [f32; 3], above: &[[f32; 3]], here: &[[f32; 3]], below: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let n = here.len();
    if n == 0 {
        return Vec::new();
    }
    let neighbour = |row: &[[f32; 3]], i: usize| saturation(row[i.min(n - 1)]);
    (0..n)
        .map(|i| {
            let left = i.saturating_sub(1);
            let right = (i + 1).min(n - 1);
            let mean = (0.25
                * (neighbour(above, left)
                    + neighbour(above, right)
                    + neighbour(below, left)
                    + neighbour(below, right)))
            .min(1.0);
            let s = saturation(here[i]);
            let limit = (1.0 - (1.0 - mean) * 0.25).min(1.0);
            if s > mean && s > limit {
                desaturate(here[i], limit / s, yw)
            } else {
                here[i]
            }
        })
        .collect()
}

/// `desaturate`: each channel moved to `max − (max − c)·f` (not below 0), then scaled back to
/// the input's luminance.
fn desaturate(p: [f32; 3], f: f32, yw: [f32; 3]) -> [f32; 3] {
    let max = p[0].max(p[1]).max(p[2]);
    let out = p.map(|c| (max - (max - c) * f).max(0.0));
    let luminance = |q: [f32; 3]| q[0] * yw[0] + q[1] * yw[1] + q[2] * yw[2];
    let (y_in, y_out) = (luminance(p), luminance(out));
    if y_out > 0.0 {
        out.map(|c| c * y_in / y_out)
    } else {
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REC709: [f32; 3] = [0.2126, 0.7152, 0.0722];

    #[test]
    fn the_documented_formula_and_its_grey_case() {
        let [r, g, b] = yca_to_rgb(1.0, 0.5, 0.0, REC709);
        assert_eq!((r, b), (1.5, 1.0));
        assert!((g - 0.851_370).abs() < 1e-6, "{g}");
        assert_eq!(yca_to_rgb(0.3, 0.0, 0.0, REC709), [0.3; 3]);
    }

    #[test]
    fn the_filter_keeps_a_constant_and_halves_a_step() {
        assert!((half_band(|_| 2.0) - 1.0).abs() < 5e-6);
        // Samples 0 left of a missing pixel and 1 right of it: the filter's value there is ½.
        let step = half_band(|_| 1.0);
        assert!((step - 0.5).abs() < 5e-6, "{step}");
    }

    #[test]
    fn an_oversaturated_pixel_among_grey_neighbours_is_desaturated_at_its_luminance() {
        let grey = [[0.5f32; 3]; 3];
        let here = [[0.5, 0.5, 0.5], [1.0, 0.0, 0.0], [0.5, 0.5, 0.5]];
        let fixed = fix_saturation(REC709, &grey, &here, &grey);
        // s̄ = 0, so the limit is 0.75: f = 0.75, giving (1, 0.25, 0.25) before rescaling to
        // Y = 0.2126: Y_out = 0.2126 + 0.25·0.7874 = 0.40945, scale 0.519233.
        let scale = 0.2126 / (0.2126 + 0.25 * (0.7152 + 0.0722));
        for (got, want) in fixed[1].iter().zip([scale, 0.25 * scale, 0.25 * scale]) {
            assert!((got - want).abs() < 1e-6, "{:?}", fixed[1]);
        }
        assert_eq!(fixed[0], here[0]);
    }
}

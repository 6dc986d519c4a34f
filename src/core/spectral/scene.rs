//! The seed page's built-in scene and its closed form.
//!
//! L(x, y, λ) = (y/n_y)·δ(λ − (420·x/n_x + 380)), so X = 683·(y/n_y)·x̄(λ(x)) (likewise Y, Z):
//! no spectral sampling at all. Pixel convention: x is the column from the left; y = n_y − 1 − row,
//! so row 0 (top) is the brightest and the bottom row is black.

use rayon::prelude::*;
use thiserror::Error;

use super::bins::Bins;
use super::cmf::Cmf;
use super::spectrum::Delta;
use super::units::{K_M, SEED_LAMBDA_MIN, SEED_LAMBDA_SPAN};
use crate::core::spectral::image::{Quantity, SpectralImage, XyzImage};

/// The largest width or height of the seed scene: 65535² pixels of XYZ (51 GB) is already far
/// beyond any use, and the bound keeps width × height × bands from overflowing.
pub const MAX_SEED_SIDE: usize = 65_535;

/// Why a seed-scene size was refused.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("the seed scene cannot be {width}×{height}: width and height must be 1–{MAX_SEED_SIDE}")]
pub struct SeedSizeError {
    /// The width asked for.
    pub width: usize,
    /// The height asked for.
    pub height: usize,
}

/// The seed scene at a chosen size (512×512 on the original page): width and height are
/// 1–[`MAX_SEED_SIDE`], so λ(x) and y/n_y are always defined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "gui", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "gui", serde(try_from = "(usize, usize)", into = "(usize, usize)"))]
pub struct SeedScene {
    width: usize,
    height: usize,
}

impl Default for SeedScene {
    fn default() -> Self {
        Self { width: 512, height: 512 }
    }
}

impl TryFrom<(usize, usize)> for SeedScene {
    type Error = SeedSizeError;
    fn try_from((width, height): (usize, usize)) -> Result<Self, SeedSizeError> {
        Self::new(width, height)
    }
}

impl From<SeedScene> for (usize, usize) {
    fn from(scene: SeedScene) -> Self {
        (scene.width, scene.height)
    }
}

impl SeedScene {
    /// The scene at `width` × `height` pixels.
    pub fn new(width: usize, height: usize) -> Result<Self, SeedSizeError> {
        let side = 1..=MAX_SEED_SIDE;
        if side.contains(&width) && side.contains(&height) {
            Ok(Self { width, height })
        } else {
            Err(SeedSizeError { width, height })
        }
    }

    /// n_x, columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// n_y, rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// λ(x) = 380 + 420·x/n_x nm. Example: column 256 of 512 is 590 nm.
    pub fn lambda(&self, col: usize) -> f64 {
        SEED_LAMBDA_MIN + SEED_LAMBDA_SPAN * col as f64 / self.width as f64
    }

    /// y/n_y with y = n_y − 1 − row. Example: row 0 of 512 is 511/512.
    pub fn brightness(&self, row: usize) -> f64 {
        (self.height - 1 - row) as f64 / self.height as f64
    }

    /// The delta at pixel (`col`, `row`).
    pub fn delta(&self, col: usize, row: usize) -> Delta {
        Delta { lambda: self.lambda(col), energy: self.brightness(row) }
    }

    /// Closed-form XYZ: 683·(y/n_y)·c̄(λ(x)), with c̄ linearly interpolated from the table.
    pub fn closed_form_xyz(&self, cmf: &Cmf) -> XyzImage {
        let column_cmf: Vec<[f64; 3]> = (0..self.width).map(|c| cmf.at(self.lambda(c))).collect();
        let data: Vec<[f32; 3]> = (0..self.height)
            .into_par_iter()
            .flat_map_iter(|row| {
                let scale = K_M * self.brightness(row);
                column_cmf.iter().map(move |c| c.map(|v| (scale * v) as f32))
            })
            .collect();
        XyzImage::new(self.width, self.height, data).expect("width × height triples")
    }

    /// The same scene as a binned spectral image: each delta's energy goes into the bin holding
    /// λ(x), as a density (energy / bin width). Deltas outside every bin are lost.
    pub fn binned(&self, bins: &Bins) -> SpectralImage {
        let b = bins.len();
        let column_bin: Vec<Option<(usize, f32)>> = (0..self.width)
            .map(|c| bins.find(self.lambda(c)).map(|i| (i, (1.0 / bins.as_slice()[i].width()) as f32)))
            .collect();
        let mut data = vec![0.0f32; self.width * self.height * b];
        data.par_chunks_mut(self.width * b).enumerate().for_each(|(row, out)| {
            let energy = self.brightness(row) as f32;
            for (col, slot) in column_bin.iter().enumerate() {
                if let Some((band, inv_width)) = slot {
                    out[col * b + band] = energy * inv_width;
                }
            }
        });
        SpectralImage::new(self.width, self.height, bins.clone(), Quantity::Radiance, data)
            .expect("buffer sized width × height × bands")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::spectral::cmf::Observer;

    #[test]
    fn corners_follow_the_pixel_convention() {
        let s = SeedScene::default();
        assert_eq!(s.lambda(0), 380.0);
        assert_eq!(s.lambda(256), 590.0);
        assert_eq!(s.brightness(0), 511.0 / 512.0);
        assert_eq!(s.brightness(511), 0.0);
        let xyz = s.closed_form_xyz(Observer::Cie1931.cmf());
        // Row 0, column 0: 683 · 511/512 · (0.001368, 3.9e-05, 0.006450001) from the table at 380 nm.
        let want = [0.001368, 3.9e-05, 0.006450001].map(|v| 683.0 * 511.0 / 512.0 * v);
        for (g, w) in xyz.pixel(0, 0).unwrap().iter().zip(want) {
            assert!((f64::from(*g) - w).abs() < 1e-6 * w);
        }
        assert_eq!(xyz.pixel(100, 511), Some([0.0; 3]));
    }

    #[test]
    fn binned_scene_keeps_each_deltas_energy() {
        let s = SeedScene::new(8, 4).unwrap();
        let bins = Bins::uniform(380.0, 800.0, 10.0).unwrap();
        let img = s.binned(&bins);
        // Column 1: λ = 432.5 nm, bin [430, 440); row 0 energy 3/4 → density 0.075.
        let p = img.pixel(1, 0).unwrap();
        assert_eq!(p.iter().filter(|v| **v != 0.0).count(), 1);
        assert!((p[5] - 0.075).abs() < 1e-7);
    }

    #[test]
    fn sizes_outside_one_to_65535_are_refused() {
        assert_eq!(SeedScene::new(0, 4), Err(SeedSizeError { width: 0, height: 4 }));
        assert_eq!(SeedScene::new(4, 65_536), Err(SeedSizeError { width: 4, height: 65_536 }));
        assert_eq!(
            SeedScene::new(0, 4).unwrap_err().to_string(),
            "the seed scene cannot be 0×4: width and height must be 1–65535"
        );
        let big = SeedScene::new(65_535, 1).unwrap();
        assert_eq!((big.width(), big.height()), (65_535, 1));
    }
}

//! Image containers: a spectral cube, and the XYZ image every later stage works on.
//!
//! Both are flat `Vec`s in row-major order (row 0 at the top). The spectral cube is
//! band-interleaved (all bands of a pixel are adjacent), so XYZ integration reads it once,
//! front to back, with a 3×B dot product per pixel.

use thiserror::Error;

use super::bins::Bins;
use crate::core::choice::named_choice;

/// Why an image could not be built.
#[derive(Debug, Error, PartialEq)]
pub enum ImageError {
    /// Width or height is 0.
    #[error("image size {width}×{height} has no pixels")]
    ZeroSize { width: usize, height: usize },
    /// The buffer length does not match width × height × bands.
    #[error("image data has {found} values, expected {width}×{height}×{bands} = {expected}")]
    DataLength { width: usize, height: usize, bands: usize, expected: usize, found: usize },
}

/// What the band values of a spectral image measure; decides which stages run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Spectral radiance density, W·m⁻²·sr⁻¹·nm⁻¹: integrate against the CMFs ×683.
    Radiance,
    /// Reflectance or transmittance (unitless): multiply by an illuminant first, normalised so a
    /// perfect white reflector has Y = 1.
    Reflectance,
}

impl Quantity {
    /// Both, in the order `--quantity` lists them.
    pub const ALL: [Self; 2] = [Self::Radiance, Self::Reflectance];

    /// The name `--quantity` and Python's `quantity=` take (`Display` and `FromStr` use it).
    pub const fn id(self) -> &'static str {
        match self {
            Self::Radiance => "radiance",
            Self::Reflectance => "reflectance",
        }
    }

    /// What one band value is, as a plot axis, a legend or a CSV header says it.
    pub const fn unit(self) -> &'static str {
        match self {
            Self::Radiance => "radiance per nm",
            Self::Reflectance => "reflectance (unitless)",
        }
    }

    /// The kind of image, as a message names it ("A is radiance (emissive), B is …").
    pub const fn wording(self) -> &'static str {
        match self {
            Self::Radiance => "radiance (emissive)",
            Self::Reflectance => "reflectance (reflective)",
        }
    }
}

named_choice!(Quantity, "quantity");

/// An H×W image with B bands; each band is a bin `[lo, hi]` of a [`Bins`] list.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralImage {
    width: usize,
    height: usize,
    bins: Bins,
    quantity: Quantity,
    /// `data[(row·width + col)·B + band]`, density per nm (already divided by bin width).
    data: Vec<f32>,
    /// S1–S3 when this is S0 of a polarised emissive image (colour uses S0 alone).
    stokes: Option<Box<StokesBands>>,
}

/// The Stokes components S1, S2, S3 that come with an emissive image's S0 (Fichet et al.,
/// "An OpenEXR Layout for Spectral Images", JCGT 10(3), 2021, §3.2: `S1.<λ>` … `S3.<λ>`), each a
/// cube of the same size as S0. Their bins are as read; `core::polarisation` checks they match
/// S0's before combining them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StokesBands {
    /// S1, S2, S3 (index 0 is S1); `None` where the file has no such component.
    components: [Option<SpectralImage>; 3],
}

impl StokesBands {
    /// Component `n` (1–3), if the file has it.
    pub fn component(&self, n: u8) -> Option<&SpectralImage> {
        usize::from(n).checked_sub(1).and_then(|i| self.components.get(i)).and_then(Option::as_ref)
    }
}

impl SpectralImage {
    /// Builds from per-nm *density* values (band-interleaved, row-major).
    pub fn new(
        width: usize,
        height: usize,
        bins: Bins,
        quantity: Quantity,
        data: Vec<f32>,
    ) -> Result<Self, ImageError> {
        if width == 0 || height == 0 {
            return Err(ImageError::ZeroSize { width, height });
        }
        let bands = bins.len();
        let expected = width.checked_mul(height).and_then(|p| p.checked_mul(bands)).unwrap_or(usize::MAX);
        if data.len() != expected {
            return Err(ImageError::DataLength { width, height, bands, expected, found: data.len() });
        }
        Ok(Self { width, height, bins, quantity, data, stokes: None })
    }

    /// This image (S0) with the Stokes components `(n, cube)` (n = 1–3; others are not Stokes
    /// components beside S0 and are left out) read beside it. Sizes and bins are checked where
    /// they are combined (`core::polarisation`), which names a mismatch.
    #[must_use]
    pub fn with_stokes(mut self, components: Vec<(u8, SpectralImage)>) -> Self {
        let mut bands = StokesBands::default();
        for (n, cube) in components {
            if let Some(slot) = usize::from(n).checked_sub(1).and_then(|i| bands.components.get_mut(i)) {
                *slot = Some(cube);
            }
        }
        if bands.components.iter().any(Option::is_some) {
            self.stokes = Some(Box::new(bands));
        }
        self
    }

    /// S1–S3, when this is S0 of a polarised image.
    pub fn stokes(&self) -> Option<&StokesBands> {
        self.stokes.as_deref()
    }

    /// Builds from band-*integrated* values ∫_lo^hi L dλ (the seed's ray-tracer output): each
    /// value is divided by its bin width to give a density.
    pub fn from_band_integrated(
        width: usize,
        height: usize,
        bins: Bins,
        quantity: Quantity,
        mut data: Vec<f32>,
    ) -> Result<Self, ImageError> {
        let widths: Vec<f32> = bins.as_slice().iter().map(|b| b.width() as f32).collect();
        for pixel in data.chunks_mut(widths.len()) {
            for (v, w) in pixel.iter_mut().zip(&widths) {
                *v /= w;
            }
        }
        Self::new(width, height, bins, quantity, data)
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }
    /// The bands' wavelength bins.
    pub fn bins(&self) -> &Bins {
        &self.bins
    }
    /// Radiance or reflectance.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }
    /// All samples, band-interleaved.
    pub fn data(&self) -> &[f32] {
        &self.data
    }
    /// The B density values of pixel (`col`, `row`), or `None` outside the image.
    pub fn pixel(&self, col: usize, row: usize) -> Option<&[f32]> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let b = self.bins.len();
        let start = (row * self.width + col) * b;
        self.data.get(start..start + b)
    }
}

/// A file's colour image as XYZ, with the colour channels its file lacked (read as 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ColourImage {
    /// The pixels.
    pub xyz: XyzImage,
    /// Names of the R, G, B channels the file does not have (`["B"]`), each read as 0.
    pub missing: Vec<&'static str>,
}

/// CIE XYZ per pixel (cd/m² for radiance input; Y = 1 is a white reflector for reflectance).
#[derive(Debug, Clone, PartialEq)]
pub struct XyzImage {
    width: usize,
    height: usize,
    /// Row-major; a non-finite pixel is stored as NaN in all three channels.
    data: Vec<[f32; 3]>,
}

/// An image is its own XYZ (for holders of either, such as `tiling::xyz_pyramid::FullXyz`).
impl AsRef<XyzImage> for XyzImage {
    fn as_ref(&self) -> &XyzImage {
        self
    }
}

impl XyzImage {
    /// Builds from row-major XYZ triples.
    pub fn new(width: usize, height: usize, data: Vec<[f32; 3]>) -> Result<Self, ImageError> {
        if width == 0 || height == 0 {
            return Err(ImageError::ZeroSize { width, height });
        }
        let expected = width.saturating_mul(height);
        if data.len() != expected {
            return Err(ImageError::DataLength {
                width,
                height,
                bands: 3,
                expected: expected * 3,
                found: data.len() * 3,
            });
        }
        Ok(Self { width, height, data })
    }
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }
    /// XYZ triples, row-major.
    pub fn data(&self) -> &[[f32; 3]] {
        &self.data
    }
    /// XYZ of pixel (`col`, `row`), or `None` outside the image.
    pub fn pixel(&self, col: usize, row: usize) -> Option<[f32; 3]> {
        (col < self.width && row < self.height).then(|| self.data[row * self.width + col])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantity_reads_its_own_name_and_lists_both_when_wrong() {
        for q in Quantity::ALL {
            assert_eq!(q.to_string().parse::<Quantity>(), Ok(q));
        }
        assert_eq!("reflectance".parse::<Quantity>(), Ok(Quantity::Reflectance));
        let wrong = "light".parse::<Quantity>().unwrap_err().to_string();
        assert_eq!(wrong, "unknown quantity `light`; expected one of radiance, reflectance");
    }

    #[test]
    fn band_integrated_values_become_densities() {
        let bins = Bins::from_limits([(400.0, 410.0), (410.0, 412.0)]).unwrap();
        let img = SpectralImage::from_band_integrated(1, 1, bins, Quantity::Radiance, vec![5.0, 5.0]).unwrap();
        assert_eq!(img.pixel(0, 0), Some(&[0.5, 2.5][..]));
        assert_eq!(img.pixel(1, 0), None);
    }

    #[test]
    fn sizes_are_checked() {
        let bins = Bins::from_limits([(400.0, 410.0)]).unwrap();
        assert_eq!(
            SpectralImage::new(0, 3, bins.clone(), Quantity::Radiance, vec![]),
            Err(ImageError::ZeroSize { width: 0, height: 3 })
        );
        assert_eq!(
            SpectralImage::new(2, 2, bins, Quantity::Radiance, vec![0.0; 3]).unwrap_err().to_string(),
            "image data has 3 values, expected 2×2×1 = 4"
        );
    }
}

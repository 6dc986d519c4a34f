//! Multi-band TIFF and folders of band images: files written here with the `tiff` encoder and
//! the `image` crate's PNG writer, read back against the values they were made from (integers
//! scaled by the type's maximum), in the order of the numbers in their names.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

mod common;

use std::path::Path;

use spectone::core::formats::band_folder::read_band_folder;
use spectone::core::formats::band_stack::BandStackOptions;
use spectone::core::formats::multiband_tiff::read_multiband_tiff;
use spectone::core::spectral::image::Quantity;
use tiff::encoder::{colortype, TiffEncoder};

const W: u32 = 4;
const H: u32 = 3;

fn value(r: u32, c: u32, b: u32) -> u32 {
    1 + b + 5 * c + 20 * r
}

fn options(wavelengths: Option<Vec<f64>>) -> BandStackOptions {
    BandStackOptions { wavelengths, quantity: Quantity::Radiance, max_memory: 1 << 30 }
}

fn band<T: From<u16>>(b: u32) -> Vec<T> {
    (0..H).flat_map(|r| (0..W).map(move |c| T::from(value(r, c, b) as u16))).collect()
}

fn check(image: &spectone::core::spectral::image::SpectralImage, bands: u32, max: f32) {
    assert_eq!((image.width(), image.height(), image.bins().len()), (W as usize, H as usize, bands as usize));
    for r in 0..H {
        for c in 0..W {
            let want: Vec<f32> = (0..bands).map(|b| value(r, c, b) as f32 / max).collect();
            assert_eq!(image.pixel(c as usize, r as usize), Some(&want[..]), "pixel ({c}, {r})");
        }
    }
}

#[test]
fn one_page_per_band_in_every_sample_type() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pages.tif");
    let mut encoder = TiffEncoder::new(std::fs::File::create(&path).unwrap()).unwrap();
    encoder
        .write_image::<colortype::Gray8>(W, H, &band::<u16>(0).iter().map(|&v| v as u8).collect::<Vec<_>>())
        .unwrap();
    encoder.write_image::<colortype::Gray16>(W, H, &band::<u16>(1)).unwrap();
    encoder.write_image::<colortype::Gray32>(W, H, &band::<u32>(2)).unwrap();
    encoder.write_image::<colortype::Gray32Float>(W, H, &band::<f32>(3)).unwrap();
    drop(encoder);
    let image = read_multiband_tiff(&path, &options(Some(vec![400.0, 500.0, 600.0, 700.0]))).unwrap().image;
    for r in 0..H {
        for c in 0..W {
            let want = [
                value(r, c, 0) as f32 / 255.0,
                value(r, c, 1) as f32 / 65535.0,
                (value(r, c, 2) as f64 / u32::MAX as f64) as f32,
                value(r, c, 3) as f32,
            ];
            assert_eq!(image.pixel(c as usize, r as usize), Some(&want[..]));
        }
    }
}

/// Five 16-bit samples per pixel (TIFF 6.0 allows any SamplesPerPixel with BlackIsZero).
struct Bands5;
impl colortype::ColorType for Bands5 {
    type Inner = u16;
    const TIFF_VALUE: tiff::tags::PhotometricInterpretation = tiff::tags::PhotometricInterpretation::BlackIsZero;
    const BITS_PER_SAMPLE: &'static [u16] = &[16; 5];
    const SAMPLE_FORMAT: &'static [tiff::tags::SampleFormat] = &[tiff::tags::SampleFormat::Uint; 5];
    fn horizontal_predict(row: &[u16], result: &mut Vec<u16>) {
        result.extend_from_slice(row);
    }
}

#[test]
fn samples_per_pixel_are_bands_with_a_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chunky.tiff");
    let data: Vec<u16> =
        (0..H).flat_map(|r| (0..W).flat_map(move |c| (0..5).map(move |b| value(r, c, b) as u16))).collect();
    TiffEncoder::new(std::fs::File::create(&path).unwrap()).unwrap().write_image::<Bands5>(W, H, &data).unwrap();
    let none = read_multiband_tiff(&path, &options(None)).unwrap_err().to_string();
    assert!(none.contains("the band wavelengths are needed: none were given and there is no"), "{none}");
    std::fs::write(dir.path().join("wavelengths.txt"), "# CAVE-like\n400\n450\n500\n550\n600\n").unwrap();
    let image = read_multiband_tiff(&path, &options(None)).unwrap().image;
    check(&image, 5, 65535.0);
    let edges: Vec<f64> = image.bins().as_slice().iter().map(|b| b.lo()).collect();
    assert_eq!(edges, [375.0, 425.0, 475.0, 525.0, 575.0]);
}

fn write_png(path: &Path, b: u32) {
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(W, H, band::<u16>(b)).unwrap();
    img.save(path).unwrap();
}

#[test]
fn a_folder_is_ordered_by_the_numbers_in_its_names() {
    let dir = tempfile::tempdir().unwrap();
    // Lexical order would put 10 before 2.
    for (b, name) in ["scene_ms_1.png", "scene_ms_2.png", "scene_ms_10.png"].iter().enumerate() {
        write_png(&dir.path().join(name), b as u32);
    }
    std::fs::write(dir.path().join("wavelengths.txt"), "400:600:100").unwrap();
    let folder = read_band_folder(dir.path(), &options(None)).unwrap();
    let names: Vec<String> =
        folder.order.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["scene_ms_1.png", "scene_ms_2.png", "scene_ms_10.png"]);
    check(&folder.image, 3, 65535.0);
}

#[test]
fn bad_folders_and_tiffs_are_named() {
    let dir = tempfile::tempdir().unwrap();
    write_png(&dir.path().join("a_1.png"), 0);
    write_png(&dir.path().join("b_01.png"), 1);
    let err = read_band_folder(dir.path(), &options(Some(vec![400.0, 500.0]))).unwrap_err().to_string();
    assert!(err.ends_with("have the same band number 1"), "{err}");
    std::fs::remove_file(dir.path().join("b_01.png")).unwrap();
    let small = image::ImageBuffer::<image::Luma<u8>, _>::from_raw(2, 2, vec![0u8; 4]).unwrap();
    small.save(dir.path().join("a_2.png")).unwrap();
    let err = read_band_folder(dir.path(), &options(Some(vec![400.0, 500.0]))).unwrap_err().to_string();
    assert!(err.ends_with(&format!("it is 2×2, but {} is 4×3", dir.path().join("a_1.png").display())), "{err}");
    let err = read_band_folder(dir.path(), &options(Some(vec![400.0]))).unwrap_err().to_string();
    assert_eq!(err, format!("{}: 1 wavelengths for 2 band images", dir.path().display()));
    let rgb = image::ImageBuffer::<image::Rgb<u8>, _>::from_raw(4, 3, vec![0u8; 36]).unwrap();
    rgb.save(dir.path().join("a_2.png")).unwrap();
    let err = read_band_folder(dir.path(), &options(Some(vec![400.0, 500.0]))).unwrap_err().to_string();
    assert!(err.ends_with("a band image must be 8- or 16-bit greyscale, not Rgb8"), "{err}");
    let tiny = BandStackOptions { max_memory: 10, ..options(Some(vec![400.0, 500.0])) };
    std::fs::remove_file(dir.path().join("a_2.png")).unwrap();
    write_png(&dir.path().join("a_2.png"), 1);
    let err = read_band_folder(dir.path(), &tiny).unwrap_err().to_string();
    assert!(err.contains("more than the limit of 10 bytes"), "{err}");
    let other = tempfile::tempdir().unwrap();
    let bogus = other.path().join("x.tif");
    std::fs::write(&bogus, b"II*\0garbage").unwrap();
    let err = read_multiband_tiff(&bogus, &options(Some(vec![500.0]))).unwrap_err().to_string();
    assert!(err.starts_with(&format!("{}: ", bogus.display())), "{err}");
}

#[test]
fn truncated_and_corrupted_tiffs_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pages.tif");
    let mut encoder = TiffEncoder::new(std::fs::File::create(&path).unwrap()).unwrap();
    for b in 0..3 {
        encoder.write_image::<colortype::Gray16>(W, H, &band::<u16>(b)).unwrap();
    }
    drop(encoder);
    let original = std::fs::read(&path).unwrap();
    let bad = dir.path().join("bad.tif");
    let opts = options(Some(vec![400.0, 500.0, 600.0]));
    let mut rng = common::Rng(0x2545_f491_4f6c_dd1d);
    for n in 0..original.len() {
        std::fs::write(&bad, &original[..n]).unwrap();
        assert!(read_multiband_tiff(&bad, &opts).is_err(), "truncated at {n}");
        // One randomly chosen byte flipped: an error or an image, never a panic.
        let mut flipped = original.clone();
        flipped[rng.below(original.len())] ^= (rng.next() >> 32) as u8 | 1;
        std::fs::write(&bad, &flipped).unwrap();
        let _ = read_multiband_tiff(&bad, &opts);
    }
}

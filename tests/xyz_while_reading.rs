//! `Pipeline::write_xyz_exr` on a streamed EXR writes the XYZ file block by block while the
//! input is read (`ExrStream::write_xyz`, for output compressions none, zip and zips) or falls
//! back to integrating the image (piz, a vision): either way the file is byte for byte the one
//! the old path writes (`Pipeline::xyz`, then `write_xyz_exr` of the image), and a failed read
//! leaves nothing at the output path.
#![allow(clippy::unwrap_used)] // test code: an unwrap is an assertion

use std::path::{Path, PathBuf};

use exr::image::{AnyChannel, AnyChannels, Encoding, Image, Layer};
use exr::math::Vec2;
use exr::meta::attribute::{IntegerBounds, Text};
use exr::meta::header::{ImageAttributes, LayerAttributes};
use exr::prelude::{f16, Blocks, Compression, FlatSamples, LineOrder, SmallVec, WritableImage};
use spectone::core::colour::vision::Vision;
use spectone::core::formats::exr::compression::OutputCompression;
use spectone::core::formats::exr::write::{wavelength_text, write_spectral_exr, write_xyz_exr, WriteOptions};
use spectone::core::input::Input;
use spectone::core::pipeline::{Pipeline, XyzOptions};
use spectone::core::source::Source;
use spectone::core::spectral::bins::Bins;
use spectone::core::spectral::cmf::Observer;
use spectone::core::spectral::illuminant::Illuminant;
use spectone::core::spectral::image::{Quantity, SpectralImage};

/// The output compressions compared: the three the new path encodes itself, and PIZ, which
/// falls back to the image (so it must be identical trivially, and must not break).
const COMPRESSIONS: [OutputCompression; 4] =
    [OutputCompression::None, OutputCompression::Zip, OutputCompression::Zips, OutputCompression::Piz];

/// Deterministic samples in [−0.5, 0.5) with the odd NaN and ∞, so that a pixel integrated into
/// the wrong place, or a block written out of turn, changes the output's bytes.
fn values(n: usize, seed: u64) -> Vec<f32> {
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|i| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            match i % 613 {
                17 => f32::NAN,
                300 => f32::INFINITY,
                _ => ((state >> 40) as f32) / (1u64 << 24) as f32 - 0.5,
            }
        })
        .collect()
}

/// `bands` bins of 10 nm from 400 nm: the project's own bins, so the channel names are those
/// `write_spectral_exr` gives them.
fn bins(bands: usize) -> Bins {
    Bins::uniform(400.0, 400.0 + 10.0 * bands as f64, 10.0).unwrap()
}

/// A `width`×`height` cube of `bands` bands written by the project's writer (scanline, FLOAT)
/// in `compression`: the files spectone itself makes.
fn project_cube(
    dir: &Path,
    name: &str,
    (width, height, bands): (usize, usize, usize),
    quantity: Quantity,
    compression: OutputCompression,
) -> PathBuf {
    let data = values(width * height * bands, (width * height + bands) as u64);
    let cube = SpectralImage::new(width, height, bins(bands), quantity, data).unwrap();
    let path = dir.join(name);
    write_spectral_exr(&cube, &path, WriteOptions { force: false, compression }).unwrap();
    path
}

/// The band channels `prefix.<λ>` of `bins(bands)` (as `wavelength_text` names them), each
/// `pixels` samples, FLOAT or, with `half`, HALF: for the files the project's writer cannot make.
fn band_channels(prefix: &str, bands: usize, pixels: usize, half: bool) -> SmallVec<[AnyChannel<FlatSamples>; 4]> {
    let bins = bins(bands);
    let channels = bins.as_slice().iter().enumerate().map(|(i, bin)| {
        let samples = values(pixels, 100 + i as u64);
        let samples = if half {
            FlatSamples::F16(samples.into_iter().map(f16::from_f32).collect())
        } else {
            FlatSamples::F32(samples)
        };
        AnyChannel::new(Text::from(format!("{prefix}.{}", wavelength_text(bin.centre())).as_str()), samples)
    });
    channels.collect()
}

/// A one-layer file written with the `exr` crate: its data window `data` (position, size)
/// inside or across the display window `display` (position, size), in `encoding`
/// (tiled or not); the band channels as [`band_channels`] makes them.
struct CrateFile {
    display: ((i32, i32), (usize, usize)),
    data: ((i32, i32), (usize, usize)),
    encoding: Encoding,
    bands: usize,
    prefix: &'static str,
    half: bool,
}

impl CrateFile {
    /// A FLOAT radiance file whose data window is its display window.
    fn plain(size: (usize, usize), bands: usize, compression: Compression, blocks: Blocks) -> Self {
        Self {
            display: ((0, 0), size),
            data: ((0, 0), size),
            encoding: Encoding { compression, blocks, line_order: LineOrder::Increasing },
            bands,
            prefix: "S0",
            half: false,
        }
    }

    fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let ((x, y), size) = self.data;
        let channels = AnyChannels::sort(band_channels(self.prefix, self.bands, size.0 * size.1, self.half));
        let mut layer = Layer::new(size, LayerAttributes::default(), self.encoding, channels);
        layer.attributes.layer_position = Vec2(x, y);
        let attributes = ImageAttributes::new(IntegerBounds::new(self.display.0, self.display.1));
        let path = dir.join(name);
        Image::from_layers(attributes, vec![layer]).write().to_file(&path).unwrap();
        path
    }
}

/// `path` as the `spectone xyz` command opens it: the cube left in its file.
fn streamed(path: &Path) -> Input {
    Input::file(path).streamed()
}

/// The old path, computed here on its own: the whole XYZ image integrated, then written.
fn old_path(input: &Input, options: &XyzOptions, out: &Path, compression: OutputCompression) -> Vec<u8> {
    let mut pipeline = Pipeline::new();
    let stage = pipeline.xyz(input, options).unwrap_or_else(|e| panic!("{input}: {e}"));
    write_xyz_exr(&stage.xyz, out, WriteOptions { force: false, compression }).unwrap();
    std::fs::read(out).unwrap()
}

/// The new path, and whether it wrote while reading: after a streamed write the XYZ is not
/// cached, so asking for it integrates a second time; after the fallback it is cached.
fn new_path(input: &Input, options: &XyzOptions, out: &Path, compression: OutputCompression) -> (Vec<u8>, bool) {
    let mut pipeline = Pipeline::new();
    let (source, _) = pipeline.source(input).unwrap();
    assert!(matches!(*source, Source::Streamed(_)), "{input} did not stream");
    let written = pipeline
        .write_xyz_exr(input, options, out, WriteOptions { force: false, compression })
        .unwrap_or_else(|e| panic!("{input}, {compression}: {e}"));
    let bytes = std::fs::read(out).unwrap();
    assert_eq!(written.bytes, bytes.len() as u64, "{input}, {compression}: the size it reports");
    assert_eq!(pipeline.stats().integrations, 1, "{input}, {compression}");
    pipeline.xyz(input, options).unwrap();
    (bytes, pipeline.stats().integrations == 2)
}

/// Where an OpenEXR offset table of `chunks` entries starts in a single-part file: the first
/// place whose first entry points just past the table (headers, table, chunks).
fn offset_table_start(bytes: &[u8], chunks: usize) -> Option<usize> {
    let entry = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
    (8..bytes.len().checked_sub(8 * chunks)?).find(|&at| entry(at) == at + 8 * chunks)
}

/// The chunk entries of a single-part file's offset table.
fn offset_table(bytes: &[u8], chunks: usize) -> Vec<usize> {
    let start = offset_table_start(bytes, chunks).unwrap();
    (0..chunks)
        .map(|k| u64::from_le_bytes(bytes[start + 8 * k..start + 8 * k + 8].try_into().unwrap()) as usize)
        .collect()
}

/// Where `new` first differs from `old` (an XYZ file of `height` rows in `compression`): the
/// byte, and whether it is in the header, the offset table or which output block.
fn first_difference(old: &[u8], new: &[u8], height: usize, compression: OutputCompression) -> Option<String> {
    let at =
        old.iter().zip(new).position(|(a, b)| a != b).or((old.len() != new.len()).then(|| old.len().min(new.len())))?;
    let lines = match compression {
        OutputCompression::None | OutputCompression::Zips | OutputCompression::Rle => 1,
        OutputCompression::Zip | OutputCompression::Pxr24 => 16,
        OutputCompression::Piz | OutputCompression::B44 => 32,
    };
    let chunks = height.div_ceil(lines);
    let place = match offset_table_start(old, chunks) {
        Some(table) if at < table => "in the header".to_string(),
        Some(table) if at < table + 8 * chunks => format!("in offset-table entry {}", (at - table) / 8),
        Some(_) => {
            let offsets = offset_table(old, chunks);
            let block = offsets.iter().rposition(|&o| o <= at).unwrap_or(0);
            format!(
                "in output block {block} of {chunks} (rows {}..{})",
                block * lines,
                ((block + 1) * lines).min(height)
            )
        }
        None => "(no offset table found)".to_string(),
    };
    Some(format!("byte {at} {place}; old file {} bytes, new file {} bytes", old.len(), new.len()))
}

/// The new path's file is the old path's, byte for byte, for every output compression of
/// [`COMPRESSIONS`], and it is written while reading exactly for none, zip and zips.
fn assert_same_files(input_path: &Path, options: &XyzOptions) {
    let input = streamed(input_path);
    let height = Pipeline::new().xyz(&input, options).unwrap().xyz.height();
    let dir = tempfile::tempdir().unwrap();
    for compression in COMPRESSIONS {
        let old = old_path(&input, options, &dir.path().join(format!("old-{compression}.exr")), compression);
        let (new, while_reading) =
            new_path(&input, options, &dir.path().join(format!("new-{compression}.exr")), compression);
        if let Some(difference) = first_difference(&old, &new, height, compression) {
            panic!("{}, {compression}, {options:?}: the files differ at {difference}", input_path.display());
        }
        let expected = compression != OutputCompression::Piz && options.vision.is_none();
        assert_eq!(while_reading, expected, "{}, {compression}: written while reading", input_path.display());
    }
}

/// The output folder's entries, to check that a failed write leaves nothing behind.
fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// The error the new path gives for `input_path` (which must fail), after checking that it left
/// no file at the output path and no temporary file in the output folder.
fn failed_write(input_path: &Path, compression: OutputCompression) -> String {
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("xyz.exr");
    let mut pipeline = Pipeline::new();
    let result = pipeline.write_xyz_exr(
        &streamed(input_path),
        &XyzOptions::default(),
        &out,
        WriteOptions { force: false, compression },
    );
    let e = match result {
        Err(e) => e.to_string(),
        Ok(w) => panic!("{}, {compression}: a damaged file was written ({} bytes)", input_path.display(), w.bytes),
    };
    assert!(!out.exists(), "{compression}: {out:?} was left after `{e}`");
    assert_eq!(names_in(out_dir.path()), Vec::<String>::new(), "{compression}: left after `{e}`");
    e
}

#[test]
fn an_uncompressed_scanline_cube_with_odd_sizes_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "cube.exr", (37, 23, 31), Quantity::Radiance, OutputCompression::None);
    assert_same_files(&path, &XyzOptions::default());
}

#[test]
fn a_tall_cube_of_many_blocks_gives_the_same_file() {
    // 301 rows: 301 zips blocks and 19 zip blocks finished by many workers in any order.
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "tall.exr", (41, 301, 9), Quantity::Radiance, OutputCompression::Zips);
    assert_same_files(&path, &XyzOptions::default());
}

#[test]
fn zip_and_piz_inputs_give_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    for (name, compression) in [("zip.exr", OutputCompression::Zip), ("piz.exr", OutputCompression::Piz)] {
        let path = project_cube(dir.path(), name, (37, 23, 31), Quantity::Radiance, compression);
        assert_same_files(&path, &XyzOptions::default());
    }
}

#[test]
fn a_tiled_input_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    for (k, compression) in [Compression::Uncompressed, Compression::ZIP16].into_iter().enumerate() {
        let file = CrateFile::plain((37, 23), 31, compression, Blocks::Tiles(Vec2(16, 16)));
        let path = file.write(dir.path(), &format!("tiled-{k}.exr"));
        let meta = exr::meta::MetaData::read_from_file(&path, false).unwrap();
        assert!(matches!(meta.headers[0].blocks, exr::meta::BlockDescription::Tiles(_)), "the fixture is tiled");
        assert_same_files(&path, &XyzOptions::default());
    }
}

#[test]
fn a_data_window_inside_the_display_window_gives_the_same_file_with_blank_pixels_around() {
    let dir = tempfile::tempdir().unwrap();
    // Display window 37×70; data rows 20..35 only: zip blocks 0, 3 and 4 (and most zips blocks)
    // have no chunk at all and must be the blank pixel's XYZ, written in their turn.
    for (k, blocks) in [Blocks::ScanLines, Blocks::Tiles(Vec2(16, 16))].into_iter().enumerate() {
        let file = CrateFile {
            display: ((0, 0), (37, 70)),
            data: ((5, 20), (19, 15)),
            ..CrateFile::plain((0, 0), 31, Compression::ZIP16, blocks)
        };
        let path = file.write(dir.path(), &format!("window-{k}.exr"));
        assert_same_files(&path, &XyzOptions::default());
    }
}

#[test]
fn data_windows_across_or_around_an_offset_display_window_give_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    // Display window (−3, 2), 20×40: a data window that hangs over its left and top edges, and
    // one larger than it on every side (only the columns inside count toward a block).
    for (k, data) in [((-6, -1), (12, 9)), ((-8, -4), (31, 50))].into_iter().enumerate() {
        for (j, blocks) in [Blocks::ScanLines, Blocks::Tiles(Vec2(16, 16))].into_iter().enumerate() {
            let file = CrateFile {
                display: ((-3, 2), (20, 40)),
                data,
                prefix: "T",
                ..CrateFile::plain((0, 0), 9, Compression::Uncompressed, blocks)
            };
            assert_same_files(&file.write(dir.path(), &format!("across-{k}-{j}.exr")), &XyzOptions::default());
        }
    }
}

#[test]
fn a_half_sample_input_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = CrateFile { half: true, ..CrateFile::plain((37, 23), 31, Compression::ZIP16, Blocks::ScanLines) };
    assert_same_files(&file.write(dir.path(), "half.exr"), &XyzOptions::default());
}

#[test]
fn a_reflectance_input_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "reflectance.exr", (37, 23, 31), Quantity::Reflectance, OutputCompression::Zip);
    assert_same_files(&path, &XyzOptions::default());
}

#[test]
fn another_observer_illuminant_or_method_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let radiance = project_cube(dir.path(), "radiance.exr", (37, 23, 31), Quantity::Radiance, OutputCompression::Zip);
    let reflectance =
        project_cube(dir.path(), "reflectance.exr", (37, 23, 31), Quantity::Reflectance, OutputCompression::Zip);
    let options = [
        XyzOptions { observer: Observer::Cie1964, ..XyzOptions::default() },
        XyzOptions { observer: Observer::Cie2015, method: "wyman-multi".parse().unwrap(), ..XyzOptions::default() },
        XyzOptions { method: "exact-f32".parse().unwrap(), ..XyzOptions::default() },
        XyzOptions { method: "riemann5".parse().unwrap(), ..XyzOptions::default() },
    ];
    for options in &options {
        assert_same_files(&radiance, options);
    }
    let lit = [
        XyzOptions { illuminant: Illuminant::A, ..XyzOptions::default() },
        XyzOptions { illuminant: "f11".parse().unwrap(), observer: Observer::Cie1964, ..XyzOptions::default() },
    ];
    for options in &lit {
        assert_same_files(&reflectance, options);
    }
}

#[test]
fn a_vision_goes_through_the_image_and_gives_the_same_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "cube.exr", (37, 23, 31), Quantity::Radiance, OutputCompression::Zip);
    for vision in ["deutan", "protan:0.6", "tritan:0.5"] {
        let options = XyzOptions { vision: Some(vision.parse::<Vision>().unwrap()), ..XyzOptions::default() };
        // `assert_same_files` also checks that a vision is not written while reading.
        assert_same_files(&path, &options);
    }
}

#[test]
fn a_truncated_input_names_the_block_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    // 200 rows in ZIP blocks of 16: 13 chunks; the cut falls in the middle of chunk 10 (of 13,
    // counting from 1), after the blocks before it could already have been written.
    let path = project_cube(dir.path(), "tall.exr", (41, 200, 9), Quantity::Radiance, OutputCompression::Zip);
    let bytes = std::fs::read(&path).unwrap();
    let offsets = offset_table(&bytes, 13);
    let cut_at = (offsets[9] + offsets[10]) / 2;
    let cut = dir.path().join("cut.exr");
    std::fs::write(&cut, &bytes[..cut_at]).unwrap();
    for compression in COMPRESSIONS {
        let e = failed_write(&cut, compression);
        assert!(e.contains(&cut.display().to_string()), "{compression}: {e}");
        assert!(
            e.contains("block 10 of 13") && e.contains("the file ends before this block does"),
            "{compression}: {e}"
        );
    }
}

#[test]
fn an_offset_table_pointing_at_the_wrong_place_names_the_block_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    // 40 rows in ZIP blocks of 16: three chunks.
    let path = project_cube(dir.path(), "good.exr", (32, 40, 7), Quantity::Radiance, OutputCompression::Zip);
    let good = std::fs::read(&path).unwrap();
    let table = offset_table_start(&good, 3).unwrap();
    let offsets = offset_table(&good, 3);
    let with_entries = |name: &str, entries: [usize; 3]| {
        let mut bytes = good.clone();
        for (k, entry) in entries.into_iter().enumerate() {
            bytes[table + 8 * k..table + 8 * k + 8].copy_from_slice(&(entry as u64).to_le_bytes());
        }
        let damaged = dir.path().join(name);
        std::fs::write(&damaged, bytes).unwrap();
        damaged
    };
    // Entries 0 and 1 swapped: the first chunk in the file (y = 0) is where the table says y = 16.
    let swapped = with_entries("swapped.exr", [offsets[1], offsets[0], offsets[2]]);
    // The last entry past the end of the file.
    let past = with_entries("past.exr", [offsets[0], offsets[1], good.len() + 100]);
    for compression in COMPRESSIONS {
        let e = failed_write(&swapped, compression);
        assert!(e.contains("block 1 of 3") && e.contains("the chunk holds y = 0"), "{compression}: {e}");
        let e = failed_write(&past, compression);
        assert!(e.contains("block 3 of 3") && e.contains("the file ends before this block does"), "{compression}: {e}");
    }
}

#[test]
fn an_existing_output_without_force_is_refused_and_left_as_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "cube.exr", (37, 23, 31), Quantity::Radiance, OutputCompression::Zip);
    let out = dir.path().join("xyz.exr");
    let before = b"not an EXR, and not to be touched".to_vec();
    for compression in COMPRESSIONS {
        std::fs::write(&out, &before).unwrap();
        let mut pipeline = Pipeline::new();
        let e = pipeline
            .write_xyz_exr(&streamed(&path), &XyzOptions::default(), &out, WriteOptions { force: false, compression })
            .unwrap_err()
            .to_string();
        assert_eq!(e, format!("{} already exists", out.display()), "{compression}");
        assert_eq!(std::fs::read(&out).unwrap(), before, "{compression}: the existing file changed");
        assert!(!names_in(dir.path()).iter().any(|n| n.ends_with(".tmp")), "{compression}");
        // With force it is replaced by the old path's file.
        pipeline
            .write_xyz_exr(&streamed(&path), &XyzOptions::default(), &out, WriteOptions { force: true, compression })
            .unwrap();
        let old = old_path(&streamed(&path), &XyzOptions::default(), &dir.path().join("old.exr"), compression);
        assert!(std::fs::read(&out).unwrap() == old, "{compression}: the forced file differs");
        std::fs::remove_file(dir.path().join("old.exr")).unwrap();
    }
}

#[test]
fn writing_a_streamed_exr_counts_one_integration() {
    let dir = tempfile::tempdir().unwrap();
    let path = project_cube(dir.path(), "cube.exr", (37, 23, 31), Quantity::Radiance, OutputCompression::Zip);
    for compression in COMPRESSIONS {
        let mut pipeline = Pipeline::new();
        let out = dir.path().join(format!("xyz-{compression}.exr"));
        let written = pipeline
            .write_xyz_exr(&streamed(&path), &XyzOptions::default(), &out, WriteOptions { force: false, compression })
            .unwrap();
        assert_eq!(pipeline.stats().integrations, 1, "{compression}");
        assert_eq!(pipeline.stats().opens, 1, "{compression}");
        assert_eq!(written.size, (37, 23), "{compression}");
    }
}

//! How many files a batch works on at once: `--jobs N`, or as many as the cores and the memory
//! budget allow, and how many threads each job's inner (rayon) work gets so that the jobs
//! together use the cores once, not once each.

use std::num::NonZeroUsize;
use std::path::Path;

use crate::core::formats::enmap::open_enmap_stream;
use crate::core::formats::exr::open_exr_stream;
use crate::core::formats::hdf::stream::open_hdf_stream;
use crate::core::formats::npy_stream::open_npy_stream;
use crate::core::formats::registry::{enmap_product, format_of, Reader, WholeMemory};
use crate::core::formats::tiff_stream::open_tiff_stream;
use crate::core::input::Input;
use crate::core::source::OpenOptions;
use crate::core::spectral::scene::SeedScene;

/// Bytes per pixel a job that reads the whole cube holds besides it: XYZ (3 × f32), the display
/// image (3 × f32) and the encoder's 8- or 16-bit rows, rounded up.
const PER_PIXEL_OUTPUT: u64 = 40;

/// Bytes per pixel of the XYZ image (3 × f32).
const XYZ_PER_PIXEL: u64 = 12;

/// What one job keeps in memory, for its estimate ([`job_memory`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobHolding {
    /// The whole cube, decoded, and its outputs (`convert`; and any input that cannot stream).
    WholeCube,
    /// A spectral EXR, `.npy` or HDF5 product integrated while it is decoded: the XYZ image and
    /// the blocks in flight (`ExrStream::streaming_bytes`, `NpyStream::streaming_bytes`,
    /// `HdfStream::streaming_bytes`, `TiffStream::streaming_bytes`), plus what the
    /// output holds beside the XYZ image: `output_per_pixel` bytes a pixel (`xyz`: 0, its EXR
    /// is cut into blocks straight from the XYZ image; `render`:
    /// [`encoding_bytes_per_pixel`](crate::core::render::export::encoding_bytes_per_pixel)).
    Streamed { output_per_pixel: u64 },
}

/// What every job holds whatever its input: buffers, the encoder, the thread stacks.
const PER_JOB_OVERHEAD: u64 = 32 << 20;

/// The number of jobs and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JobCount {
    /// Files worked on at once.
    pub jobs: usize,
    /// Threads of each job's own pool (1 when `jobs` ≥ cores).
    pub threads_per_job: usize,
}

/// The jobs for `files` inputs: `asked` (at most one per file), else min(cores, files,
/// budget / the largest job).
/// `largest_job` is the estimate of the input that needs most ([`job_memory`]).
pub fn job_count(asked: Option<NonZeroUsize>, files: usize, cores: usize, budget: u64, largest_job: u64) -> JobCount {
    let cores = cores.max(1);
    let jobs = match asked {
        Some(n) => n.get().min(files.max(1)),
        None => {
            let by_memory = usize::try_from(budget / largest_job.max(1)).unwrap_or(usize::MAX);
            cores.min(by_memory).min(files).max(1)
        }
    };
    JobCount { jobs, threads_per_job: (cores / jobs).max(1) }
}

/// `--jobs N`: a whole number, at least 1.
pub fn parse_jobs(s: &str) -> Result<NonZeroUsize, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .and_then(NonZeroUsize::new)
        .ok_or_else(|| format!("`{s}` is not a number of files to work on at once (1 or more)"))
}

/// The cores this process may use.
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map_or(1, NonZeroUsize::get)
}

/// An upper bound of the memory one job on `input` holds, opened with `options`.
///
/// [`JobHolding::WholeCube`]: the decoded samples and their f32 cube, as the whole-cube reader
/// keeps them, plus the XYZ and display images. An EXR's size comes from its header, an HDF5
/// product's from its datasets' shapes (cheap: no pixels are read); any other file counts twice its size on disk (a folder the sum of its
/// files), the seed scene its pixels. [`JobHolding::Streamed`]: a spectral EXR, `.npy` or HDF5 product
/// that streams counts what streaming holds (from its header and offset tables) and its output; the
/// seed scene its XYZ image and output; any other input, or an EXR that is read whole (colour,
/// several spectral parts), the whole-cube figure. An unreadable input counts only the
/// overhead: its job will fail on its own.
pub fn job_memory(input: &Path, seed: SeedScene, holding: JobHolding, options: &OpenOptions) -> u64 {
    let bytes = match holding {
        JobHolding::WholeCube => whole_cube_memory(input, seed, options),
        JobHolding::Streamed { output_per_pixel } => streamed_memory(input, seed, output_per_pixel, options)
            .unwrap_or_else(|| whole_cube_memory(input, seed, options)),
    };
    bytes.saturating_add(PER_JOB_OVERHEAD)
}

/// The whole-cube estimate of [`job_memory`], without the overhead: by the rule of the input's
/// entry in the format registry ([`WholeMemory`]).
fn whole_cube_memory(input: &Path, seed: SeedScene, options: &OpenOptions) -> u64 {
    if Input::names_seed(input) {
        return pixels(seed.width(), seed.height()).saturating_mul(PER_PIXEL_OUTPUT);
    }
    let from_header = match format_of(input) {
        Some(f) if f.memory == WholeMemory::FromHeader => match f.reader {
            Reader::Hdf => hdf_memory(input, options),
            _ => exr_memory(input),
        },
        _ => None,
    };
    from_header.unwrap_or_else(|| disk_size(input).saturating_mul(2))
}

/// What streaming `input` holds plus `output_per_pixel` bytes a pixel; `None` when the input
/// does not stream (or cannot be read: the whole-cube estimate then decides).
fn streamed_memory(input: &Path, seed: SeedScene, output_per_pixel: u64, options: &OpenOptions) -> Option<u64> {
    let output = |(w, h): (usize, usize)| pixels(w, h).saturating_mul(output_per_pixel);
    if Input::names_seed(input) {
        let area = pixels(seed.width(), seed.height());
        Some(area.saturating_mul(XYZ_PER_PIXEL).saturating_add(output((seed.width(), seed.height()))))
    } else {
        let format = format_of(input).filter(|f| f.streams)?;
        let (bytes, size) = match format.reader {
            Reader::Exr => open_exr_stream(input, &options.exr()).ok()?.map(|s| (s.streaming_bytes(), s.size()))?,
            Reader::Npy => {
                let stream = open_npy_stream(input, options.wavelengths.as_deref()?).ok()?;
                (stream.streaming_bytes(), stream.size())
            }
            Reader::Hdf => {
                let stream = open_hdf_stream(input, &options.hdf()).ok()?;
                (stream.streaming_bytes(), stream.size())
            }
            Reader::MultibandTiff => {
                let stream = open_tiff_stream(input, &options.band_stack()).ok()??;
                (stream.streaming_bytes(), stream.size())
            }
            Reader::Enmap => {
                let product = enmap_product(input)?;
                let stream = open_enmap_stream(input, &product, options.max_memory).ok()??;
                (stream.streaming_bytes(), stream.size())
            }
            Reader::Envi | Reader::BandFolder => return None,
        };
        Some(bytes.saturating_add(output(size)))
    }
}

fn pixels(width: usize, height: usize) -> u64 {
    (width as u64).saturating_mul(height as u64)
}

/// Decoded samples + f32 cube + outputs, from the header of every part.
fn exr_memory(path: &Path) -> Option<u64> {
    let meta = exr::meta::MetaData::read_from_file(path, false).ok()?;
    let mut total = 0u64;
    for header in meta.headers.iter() {
        let area = pixels(header.layer_size.x(), header.layer_size.y());
        let decoded: u64 = header.channels.list.iter().map(|c| c.sample_type.bytes_per_sample() as u64).sum();
        let cube = 4 * header.channels.list.len() as u64;
        total = total.saturating_add(area.saturating_mul(decoded + cube + PER_PIXEL_OUTPUT));
    }
    Some(total)
}

/// What reading an HDF5 product whole holds (from its datasets' shapes) + outputs.
fn hdf_memory(path: &Path, options: &OpenOptions) -> Option<u64> {
    let stream = open_hdf_stream(path, &options.hdf()).ok()?;
    let (w, h) = stream.size();
    Some(stream.whole_read_bytes().saturating_add(pixels(w, h).saturating_mul(PER_PIXEL_OUTPUT)))
}

/// A file's length, or the sum of a folder's files (one level: band folders are flat).
fn disk_size(path: &Path) -> u64 {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => std::fs::read_dir(path)
            .map(|entries| entries.flatten().filter_map(|e| e.metadata().ok()).map(|m| m.len()).sum())
            .unwrap_or(0),
        Ok(m) => m.len(),
        Err(_) => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::render::export::{encoding_bytes_per_pixel, BitDepth};

    const MIB: u64 = 1 << 20;

    #[test]
    fn jobs_follow_cores_memory_and_files() {
        let n = |v| NonZeroUsize::new(v);
        // Enough memory: one job per core, and the cores shared out.
        assert_eq!(job_count(None, 100, 8, 64 << 30, 100 * MIB), JobCount { jobs: 8, threads_per_job: 1 });
        // 1 GiB budget, 300 MiB jobs: 3 fit.
        assert_eq!(job_count(None, 100, 8, 1 << 30, 300 * MIB), JobCount { jobs: 3, threads_per_job: 2 });
        // A job larger than the budget still runs alone (and refuses itself with the figure).
        assert_eq!(job_count(None, 100, 8, 100 * MIB, 300 * MIB), JobCount { jobs: 1, threads_per_job: 8 });
        // No more jobs than files.
        assert_eq!(job_count(None, 2, 8, 64 << 30, MIB), JobCount { jobs: 2, threads_per_job: 4 });
        // --jobs wins, even above the cores.
        assert_eq!(job_count(n(3), 100, 2, 1, u64::MAX), JobCount { jobs: 3, threads_per_job: 1 });
        assert_eq!(job_count(n(1), 100, 2, 1, 1), JobCount { jobs: 1, threads_per_job: 2 });
        assert_eq!(job_count(n(8), 2, 8, 1, 1), JobCount { jobs: 2, threads_per_job: 4 });
    }

    #[test]
    fn an_exr_counts_its_header_sizes() {
        // cornell: 256 × 256, 31 FLOAT channels: (31·4 decoded + 31·4 cube + 40) B per pixel.
        let cornell = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/cornell_box_31.exr");
        let seed = SeedScene::new(512, 512).unwrap();
        let (whole, options) = (JobHolding::WholeCube, OpenOptions::default());
        assert_eq!(job_memory(&cornell, seed, whole, &options), 256 * 256 * (31 * 4 + 31 * 4 + 40) + PER_JOB_OVERHEAD);
        assert_eq!(job_memory(Path::new("seed"), seed, whole, &options), 512 * 512 * 40 + PER_JOB_OVERHEAD);
        assert_eq!(job_memory(Path::new("/no/such.npy"), seed, whole, &options), PER_JOB_OVERHEAD);
    }

    #[test]
    fn a_streaming_job_counts_the_xyz_image_the_blocks_in_flight_and_its_output() {
        // cornell: 256 × 256, 31 FLOAT channels, ZIP (16 lines a block): a block decodes to
        // 256·16·31·4 = 507 904 bytes, a row of pixel values is 256·31·4 = 31 744 bytes; per
        // worker its read buffer and the decoded block (`ExrStream`); the image has a lock per
        // row (a `Mutex` of a slice, 24 bytes on a 64-bit target).
        let cornell = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/cornell_box_31.exr");
        let (seed, options) = (SeedScene::new(512, 512).unwrap(), OpenOptions::default());
        let workers = rayon::current_num_threads() as u64;
        let streaming = 256 * 256 * 12 + 256 * 24 + 2 * workers * 507_904 + workers * 31_744;
        let xyz = JobHolding::Streamed { output_per_pixel: 0 };
        assert_eq!(job_memory(&cornell, seed, xyz, &options), streaming + PER_JOB_OVERHEAD);
        // render at 8 bits: 3 bytes a pixel of code values and as much of PNG's stream; 16: 6 and 6.
        for (depth, per_pixel) in [(BitDepth::Eight, 6), (BitDepth::Sixteen, 12)] {
            let render = JobHolding::Streamed { output_per_pixel: encoding_bytes_per_pixel(depth) };
            assert_eq!(
                job_memory(&cornell, seed, render, &options),
                streaming + 256 * 256 * per_pixel + PER_JOB_OVERHEAD
            );
            // The seed scene holds only its XYZ image (12 bytes a pixel) besides the output.
            let expected = 512 * 512 * (12 + per_pixel) + PER_JOB_OVERHEAD;
            assert_eq!(job_memory(Path::new("seed"), seed, render, &options), expected);
        }
        // Far below the whole-cube figure: (124 + 124 + 40) bytes a pixel.
        assert!(streaming < 256 * 256 * (31 * 4 + 31 * 4 + 40) / 3);
        // An input that does not stream (ENVI: 2 × its size on disk) keeps the whole-cube figure.
        let envi = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/envi/emit_like.img");
        let on_disk = std::fs::metadata(&envi).unwrap().len();
        assert_eq!(job_memory(&envi, seed, xyz, &options), 2 * on_disk + PER_JOB_OVERHEAD);
        assert_eq!(job_memory(Path::new("/no/such.exr"), seed, xyz, &options), PER_JOB_OVERHEAD);
    }
}

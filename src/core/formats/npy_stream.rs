//! A `.npy` cube integrated row by row from its file, never held whole: rows are read with plain
//! positioned reads (not a memory map, whose touched pages would count as the process's memory)
//! in groups of about [`GROUP_BYTES`], each group's rows integrated in parallel.
//!
//! The samples are C-order H×W×B, so each row is already band-interleaved; f64 samples become
//! f32 as the whole-cube reader makes them (`as f32`), so both paths give the same bits.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::npy::{NpyError, NpyHeader, NpyInvalid, NpyUnsupported};
use crate::core::spectral::bins::Bins;
use crate::core::spectral::image::XyzImage;
use crate::core::spectral::xyz::RowKernel;

/// About this many bytes of samples are read and integrated between two progress reports.
const GROUP_BYTES: u64 = 32 << 20;

/// A `.npy` cube opened for streaming.
#[derive(Debug, Clone)]
pub struct NpyStream {
    path: PathBuf,
    header: NpyHeader,
    /// Where the samples start.
    data_offset: u64,
    /// Bytes of one row of pixels as stored (W × B × sample bytes, checked when opened).
    row_bytes: u64,
    bins: Bins,
}

/// Opens `path` and checks what [`super::npy::read_npy_cube`] checks, and that the file holds
/// every sample its header declares.
pub fn open_npy_stream(path: &Path, wavelengths: &[f64]) -> Result<NpyStream, NpyError> {
    let p = || path.to_path_buf();
    let (_, header) = NpyHeader::read(path, wavelengths)?;
    if !matches!(header.sample_bytes, 4 | 8) {
        return Err(NpyError::Unsupported { path: p(), reason: NpyUnsupported::SampleWidth(header.sample_bytes) });
    }
    let bins = header.bins(path, wavelengths)?;
    if header.width == 0 || header.height == 0 {
        let reason = NpyInvalid::NoPixels { width: header.width, height: header.height };
        return Err(NpyError::Invalid { path: p(), reason });
    }
    let mut file = File::open(path).map_err(|source| NpyError::Io { path: p(), source })?;
    let data_offset = data_offset(&mut file).map_err(|source| NpyError::Io { path: p(), source })?;
    let length = file.metadata().map_err(|source| NpyError::Io { path: p(), source })?.len();
    // The header's sizes are the file's word: a product that does not fit u64 is refused here,
    // and every offset read later lies below `needed`, so it fits too.
    let sizes = [header.height, header.width, header.bands].map(|n| n as u64);
    let row_bytes = sizes[1].checked_mul(sizes[2]).and_then(|v| v.checked_mul(header.sample_bytes));
    let needed = row_bytes.and_then(|r| r.checked_mul(sizes[0])).and_then(|v| v.checked_add(data_offset));
    let (Some(row_bytes), Some(needed)) = (row_bytes, needed) else {
        return Err(NpyError::Invalid { path: p(), reason: NpyInvalid::ShapeTooLarge(sizes.to_vec()) });
    };
    if length < needed {
        let row = ((length.saturating_sub(data_offset)) / row_bytes.max(1)) as usize;
        return Err(NpyError::Truncated { path: p(), length, needed, row, rows: header.height });
    }
    Ok(NpyStream { path: p(), header, data_offset, row_bytes, bins })
}

/// The byte where a `.npy` file's samples start: magic (6), version (2), header length (u16 in
/// version 1, u32 in 2 and 3), header (NEP 1).
fn data_offset(file: &mut File) -> std::io::Result<u64> {
    let mut preamble = [0u8; 12];
    file.read_exact(&mut preamble[..10])?;
    if preamble[6] == 1 {
        return Ok(10 + u64::from(u16::from_le_bytes([preamble[8], preamble[9]])));
    }
    file.read_exact(&mut preamble[10..])?;
    Ok(12 + u64::from(u32::from_le_bytes([preamble[8], preamble[9], preamble[10], preamble[11]])))
}

impl NpyStream {
    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Width and height.
    pub fn size(&self) -> (usize, usize) {
        (self.header.width, self.header.height)
    }

    /// Bins between the midpoints of the band centres.
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// Bytes reading the whole cube would hold (what `read_npy_cube` checks).
    pub fn whole_read_bytes(&self) -> u64 {
        self.header.whole_read_bytes()
    }

    /// Bytes [`Self::integrate`] holds: the XYZ image and one group of rows as stored and as f32.
    pub fn streaming_bytes(&self) -> u64 {
        let (w, h) = self.size();
        let xyz = (w as u64).saturating_mul(h as u64).saturating_mul(12);
        let rows = self.rows_per_group() as u64;
        let group = rows.saturating_mul(self.row_bytes()).saturating_mul(1 + 4 / self.header.sample_bytes);
        xyz.saturating_add(group)
    }

    fn row_bytes(&self) -> u64 {
        self.row_bytes
    }

    fn rows_per_group(&self) -> usize {
        ((GROUP_BYTES / self.row_bytes().max(1)) as usize).clamp(1, self.header.height)
    }

    /// XYZ of every pixel by `kernel`, a group of rows at a time (rows in parallel);
    /// `on_progress` gets the fraction of rows done and may cancel.
    pub fn integrate<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Option<(XyzImage, K::Totals)>, NpyError> {
        assert_eq!(kernel.values_per_pixel(), self.header.bands, "kernel built for these bands");
        let (w, h) = self.size();
        let mut data = vec![[0.0f32; 3]; w * h];
        let mut totals = K::Totals::default();
        let group = self.rows_per_group();
        for (g, out) in data.chunks_mut(w * group).enumerate() {
            let first = g * group;
            let part = out
                .par_chunks_mut(w)
                .enumerate()
                .map(|(r, row)| {
                    let pixels = self.read_rows(first + r..first + r + 1, 0..w)?;
                    Ok(kernel.integrate_row(&pixels, row))
                })
                .try_reduce(K::Totals::default, |a, b| Ok(K::merge(a, b)))?;
            totals = K::merge(totals, part);
            if on_progress(((first + out.len() / w) as f64 / h as f64).min(1.0)).is_break() {
                return Ok(None);
            }
        }
        let xyz =
            XyzImage::new(w, h, data).map_err(|e| NpyError::Invalid { path: self.path.clone(), reason: e.into() })?;
        Ok(Some((xyz, totals)))
    }

    /// The samples of `cols` × `rows`, band-interleaved, row-major, as f32.
    pub fn read_region(&self, cols: Range<usize>, rows: Range<usize>) -> Result<Vec<f32>, NpyError> {
        let (w, h) = self.size();
        if cols.start >= cols.end || rows.start >= rows.end || cols.end > w || rows.end > h {
            let reason = NpyInvalid::RegionOutside { cols, rows, width: w, height: h };
            return Err(NpyError::Invalid { path: self.path.clone(), reason });
        }
        self.read_rows(rows, cols)
    }

    /// Reads columns `cols` of `rows` and converts them to f32.
    fn read_rows(&self, rows: Range<usize>, cols: Range<usize>) -> Result<Vec<f32>, NpyError> {
        let (w, b, sb) = (self.header.width as u64, self.header.bands as u64, self.header.sample_bytes);
        let failed = |source| NpyError::Rows { path: self.path.clone(), first: rows.start, last: rows.end - 1, source };
        let mut file = File::open(&self.path).map_err(failed)?;
        let span = cols.len() as u64 * b * sb;
        let mut bytes = vec![0u8; (span as usize) * rows.len()];
        for (y, chunk) in rows.clone().zip(bytes.chunks_exact_mut(span as usize)) {
            let at = self.data_offset + ((y as u64 * w + cols.start as u64) * b) * sb;
            file.seek(SeekFrom::Start(at)).and_then(|_| file.read_exact(chunk)).map_err(failed)?;
        }
        Ok(self.to_f32(&bytes))
    }

    /// Samples as stored → f32 (f64 by `as f32`, as `read_npy_cube` does).
    fn to_f32(&self, bytes: &[u8]) -> Vec<f32> {
        let big = self.header.big_endian;
        if self.header.sample_bytes == 4 {
            bytes
                .chunks_exact(4)
                .map(|c| {
                    let c = [c[0], c[1], c[2], c[3]];
                    if big {
                        f32::from_be_bytes(c)
                    } else {
                        f32::from_le_bytes(c)
                    }
                })
                .collect()
        } else {
            bytes
                .chunks_exact(8)
                .map(|c| {
                    let c: [u8; 8] = c.try_into().expect("chunks_exact(8) yields slices of exactly 8 bytes");
                    (if big { f64::from_be_bytes(c) } else { f64::from_le_bytes(c) }) as f32
                })
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A version 1.0 `.npy` file (NEP 1): magic, version, header length, the header dictionary
    /// padded with spaces to a multiple of 64 bytes and ended by a newline, then `samples`.
    fn write_npy_header(path: &Path, dict: &str, samples: &[u8]) {
        let mut header = dict.to_string();
        while !(10 + header.len() + 1).is_multiple_of(64) {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&u16::try_from(header.len()).unwrap().to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(samples);
        std::fs::write(path, bytes).unwrap();
    }

    #[test]
    fn a_header_whose_row_bytes_overflow_is_refused_not_multiplied() {
        // 2⁶² columns × 2 bands × 8 bytes = 2⁶⁶ bytes a row: more than u64 holds.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("huge.npy");
        let dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 4611686018427387904, 2), }";
        write_npy_header(&path, dict, &[0; 16]);
        let e = open_npy_stream(&path, &[500.0, 600.0]).unwrap_err();
        assert!(
            matches!(&e, NpyError::Invalid { reason: NpyInvalid::ShapeTooLarge(s), .. } if s == &[1, 1 << 62, 2]),
            "{e:?}"
        );
        assert_eq!(e.to_string(), format!("{}: shape [1, 4611686018427387904, 2] is too large", path.display()));
        // Rows × row bytes overflowing is refused the same way: 2⁶¹ rows of 16 bytes.
        let dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2305843009213693952, 1, 2), }";
        write_npy_header(&path, dict, &[0; 16]);
        let e = open_npy_stream(&path, &[500.0, 600.0]).unwrap_err();
        assert!(matches!(e, NpyError::Invalid { reason: NpyInvalid::ShapeTooLarge(_), .. }), "{e:?}");
    }

    #[test]
    fn a_well_formed_crafted_file_opens() {
        // The same writer, with a shape the samples fill: the refusal above is the shape's doing.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("small.npy");
        let samples: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        write_npy_header(&path, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 2), }", &samples);
        let stream = open_npy_stream(&path, &[500.0, 600.0]).unwrap();
        assert_eq!(stream.size(), (1, 1));
        assert_eq!(stream.read_region(0..1, 0..1).unwrap(), vec![1.0, 2.0]);
    }
}

//! A streamed EXR's XYZ written to an XYZ EXR while the file is read, without the XYZ image:
//! the worker that integrates an output block's last pixels encodes it, and writes it if it is
//! the next in the file (with any blocks after it that came early); else it leaves it for the
//! worker writing. So the job holds only the blocks in flight, its output is written while its
//! input is read, by the same threads (a writing thread beside a worker on every core would
//! get a core only by taking turns with them, a context switch per block), and no image-sized
//! memory is ever touched for the first time (on a machine that returns freed memory to its
//! host, that first touch costs more than integrating the same bytes: docs/performance.md).
//!
//! The file is the one [`super::write::write_xyz_exr`] writes from the integrated image, byte
//! for byte (`tests/xyz_while_reading.rs`): the same header and blocks, in increasing y.
//!
//! When a block is complete is known before reading: the chunk table says which display rows,
//! and how many columns of each, every chunk lands on, so each output block counts down its
//! pixels still to come. A block that no chunk covers (a data window smaller than the display
//! window) is the blank pixel's XYZ, as in the image, and is written when its turn comes; a
//! block that never counts down to zero (rows with no lines at all, as when every channel is
//! sampled every other line) is written as it is once the workers are done.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use exr::block::writer::ChunksWriter;
use exr::error::UnitResult;
use thiserror::Error;

use super::chunk_table::ChunkTable;
use super::compression::OutputCompression;
use super::error::ExrError;
use super::scanline_blocks::{encodes, lines_per_block, write_block, Encoder};
use super::stream::{worker_count, ExrStream, RowSink};
use super::write::{append_xyz_block, write_exr_file, xyz_header, WriteOptions};
use crate::core::render::export::ExportError;
use crate::core::spectral::xyz::RowKernel;

/// Why a streamed EXR's XYZ file was not written (nothing is left at the output path).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum XyzFileError {
    /// Reading or integrating the input failed (the message names the block).
    #[error(transparent)]
    Read(ExrError),
    /// Writing the output failed, or it exists and overwriting was not allowed.
    #[error(transparent)]
    Write(#[from] ExportError),
}

impl ExrStream {
    /// XYZ of every pixel by `kernel`, written to `path` as [`super::write::write_xyz_exr`]
    /// writes it, block by block as the rows are integrated, with the kernel's totals and the
    /// file's size; the XYZ image is never held. `None`, with nothing read or written, when the
    /// output's compression is one the `exr` crate encodes (those go through the image).
    pub fn write_xyz<K: RowKernel>(
        &self,
        kernel: &K,
        path: &Path,
        options: WriteOptions,
    ) -> Result<Option<(u64, K::Totals)>, XyzFileError> {
        if !encodes(options.compression) {
            return Ok(None);
        }
        let table = self.table(|_| true).map_err(XyzFileError::Read)?;
        let (header, order) = xyz_header(self.size(), options.compression);
        let lines_per_block = lines_per_block(options.compression);
        let mut failed_read = None;
        let mut totals = None;
        let written = write_exr_file(path, options.force, header, |_, chunks| {
            let blocks = OutputBlocks::new(self, &table.1, kernel, (lines_per_block, order), chunks);
            let workers = (0..worker_count()).map(|_| BlockWorker::new(options.compression)).collect();
            // Nothing to report: this thread waits for the workers, who write as they go.
            let run = self.run_workers(kernel, &blocks, workers, &table, |_, _| ());
            match run {
                Ok((read_totals, _, ())) => {
                    totals = Some(read_totals);
                    blocks.finish(&mut BlockWorker::new(options.compression))
                }
                Err(e) => {
                    failed_read = Some(e);
                    Err(exr::error::Error::Aborted)
                }
            }
        });
        match (written, failed_read) {
            (_, Some(e)) => Err(XyzFileError::Read(e)),
            // The file is written only once the workers ran, so their totals are there.
            (Ok(size), None) => Ok(Some((size, totals.unwrap_or_default()))),
            (Err(e), None) => Err(XyzFileError::Write(e)),
        }
    }
}

/// The output's blocks while they are integrated: each block's lines (allocated at the first
/// pixel integrated into them, each behind its own lock as the image's rows are), how many of
/// its pixels are still to come, and the file they go to in increasing index.
struct OutputBlocks<'w, W> {
    width: usize,
    height: usize,
    lines_per_block: usize,
    /// The channel order of the output's header.
    order: Vec<usize>,
    /// A line of the blank pixel's XYZ.
    blank: Vec<[f32; 3]>,
    lines: Vec<Mutex<Vec<[f32; 3]>>>,
    remaining: Vec<AtomicUsize>,
    /// Whether any chunk lands on the block (else it is blank).
    covered: Vec<bool>,
    /// The file and the index of the next block it takes; held by the worker writing.
    file: Mutex<InOrder<'w, W>>,
    /// Encoded blocks that came before their turn.
    early: Mutex<BTreeMap<usize, Vec<u8>>>,
    /// Whether a write failed: nothing is written after it, and the workers stop.
    failed: AtomicBool,
    /// The first write that failed.
    write_failure: Mutex<Option<exr::error::Error>>,
}

/// The file's chunk writer and the index of the next block it takes.
struct InOrder<'w, W> {
    chunks: &'w mut W,
    next: usize,
}

/// What one worker keeps from block to block, so that the workers share no more than the
/// blocks themselves: its encoder, and memory already touched for the next blocks to reuse.
pub(super) struct BlockWorker {
    encoder: Encoder,
    /// Lines of blocks this worker encoded.
    spare_lines: Vec<Vec<[f32; 3]>>,
    /// Buffers to encode blocks into, one made after each block this worker writes: the `exr`
    /// crate frees a block's bytes once written, and the allocator hands that memory to the
    /// next buffer, where a buffer grown anew for every block would fault in fresh pages.
    block_buffers: Vec<Vec<u8>>,
}

impl BlockWorker {
    fn new(compression: OutputCompression) -> Self {
        Self { encoder: Encoder::new(compression), spare_lines: Vec::new(), block_buffers: Vec::new() }
    }
}

/// Block buffers a worker keeps at most: enough for the blocks it encodes while another writes.
const BLOCK_BUFFERS: usize = 8;

impl<'w, W: ChunksWriter + Send> OutputBlocks<'w, W> {
    /// The blocks of `stream`'s XYZ image in blocks of `lines_per_block` lines with the
    /// channels in `order`, each counting the pixels that the chunks of `table` will integrate
    /// into it, for `chunks`.
    fn new<K: RowKernel>(
        stream: &ExrStream,
        table: &ChunkTable,
        kernel: &K,
        (lines_per_block, order): (usize, Vec<usize>),
        chunks: &'w mut W,
    ) -> Self {
        let (width, height) = stream.size();
        let mut counts = vec![0; height.div_ceil(lines_per_block)];
        for k in 0..table.len() {
            if let Some((rows, cols)) = stream.placed_rows(table.block(k)) {
                for y in rows {
                    counts[y / lines_per_block] += cols;
                }
            }
        }
        Self {
            width,
            height,
            lines_per_block,
            order,
            blank: vec![stream.blank_pixel(kernel); width],
            lines: (0..height).map(|_| Mutex::new(Vec::new())).collect(),
            covered: counts.iter().map(|&c| c > 0).collect(),
            remaining: counts.into_iter().map(AtomicUsize::new).collect(),
            file: Mutex::new(InOrder { chunks, next: 0 }),
            early: Mutex::new(BTreeMap::new()),
            failed: AtomicBool::new(false),
            write_failure: Mutex::new(None),
        }
    }

    /// The display rows of block `index`.
    fn rows_of(&self, index: usize) -> Range<usize> {
        index * self.lines_per_block..((index + 1) * self.lines_per_block).min(self.height)
    }

    /// Block `index`'s stored bytes, its lines handed to `worker`'s spare ones (a line never
    /// integrated into is blank).
    fn encode(&self, index: usize, worker: &mut BlockWorker) -> Vec<u8> {
        let BlockWorker { encoder, spare_lines, block_buffers } = worker;
        let buffer = block_buffers.pop().unwrap_or_default();
        encoder.block_into(buffer, |bytes| {
            for y in self.rows_of(index) {
                let line = std::mem::take(&mut *lock(&self.lines[y]));
                append_xyz_block(if line.is_empty() { &self.blank } else { &line }, self.width, &self.order, bytes);
                if !line.is_empty() {
                    spare_lines.push(line);
                }
            }
        })
    }

    /// Block `index`, complete, goes to the file: written now with the blocks after it that
    /// came early if it is the next and no other worker is writing, else left for that worker.
    fn hand_over(&self, index: usize, bytes: Vec<u8>, worker: &mut BlockWorker) {
        let mut bytes = Some(bytes);
        loop {
            let Ok(mut file) = self.file.try_lock() else {
                // Left for the worker writing, which looks again once it hands the file back:
                // so try again after leaving it, in case it already had.
                match bytes.take() {
                    Some(bytes) => lock(&self.early).insert(index, bytes),
                    None => return,
                };
                continue;
            };
            if let Some(ours) = bytes.take() {
                if file.next == index {
                    self.write(&mut file, ours, worker);
                } else {
                    lock(&self.early).insert(index, ours);
                }
            }
            self.write_ready(&mut file, worker);
            let next = file.next;
            drop(file);
            // A block left early while the file was held, after the holder last looked.
            if !lock(&self.early).contains_key(&next) {
                return;
            }
        }
    }

    /// Writes blocks from the next on while they are ready: complete, or covered by no chunk.
    fn write_ready(&self, file: &mut InOrder<'w, W>, worker: &mut BlockWorker) {
        while file.next < self.covered.len() {
            let bytes = match lock(&self.early).remove(&file.next) {
                Some(bytes) => bytes,
                None if !self.covered[file.next] => self.encode(file.next, worker),
                None => return,
            };
            self.write(file, bytes, worker);
        }
    }

    /// Writes the next block's bytes, unless a write failed before (this one's failure is kept).
    fn write(&self, file: &mut InOrder<'w, W>, bytes: Vec<u8>, worker: &mut BlockWorker) {
        if !self.failed.load(Ordering::Relaxed) {
            if let Err(e) = write_block(file.chunks, self.lines_per_block, file.next, bytes) {
                *lock(&self.write_failure) = Some(e);
                self.failed.store(true, Ordering::Relaxed);
            }
            if worker.block_buffers.len() < BLOCK_BUFFERS {
                worker
                    .block_buffers
                    .push(Vec::with_capacity(self.width * self.lines_per_block * std::mem::size_of::<[f32; 3]>()));
            }
        }
        file.next += 1;
    }

    /// Once the workers are done: writes the blocks not written yet (those whose count never
    /// reached zero are written as they are), or returns the first failed write.
    fn finish(&self, worker: &mut BlockWorker) -> UnitResult {
        let mut file = lock(&self.file);
        while file.next < self.covered.len() {
            let bytes = lock(&self.early).remove(&file.next).unwrap_or_else(|| self.encode(file.next, worker));
            self.write(&mut file, bytes, worker);
        }
        lock(&self.write_failure).take().map_or(Ok(()), Err)
    }
}

/// Locks `mutex`; no thread panics while holding one of these locks.
fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex.lock().expect("no panics while held")
}

impl<W: ChunksWriter + Send> RowSink for OutputBlocks<'_, W> {
    type Worker = BlockWorker;

    /// After a failed write: the rest is not worth reading.
    fn stopped(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// Integrates into the row's line of its block; the worker that integrates a block's last
    /// pixels encodes it and hands it over to the file.
    fn row<T>(
        &self,
        worker: &mut BlockWorker,
        y: usize,
        cols: Range<usize>,
        integrate: impl FnOnce(&mut [[f32; 3]]) -> T,
    ) -> T {
        let n = cols.len();
        let made = {
            let mut line = lock(&self.lines[y]);
            if line.is_empty() {
                *line = worker.spare_lines.pop().unwrap_or_default();
                line.clear();
                line.extend_from_slice(&self.blank);
            }
            integrate(&mut line[cols])
        };
        let index = y / self.lines_per_block;
        // The pixels are counted from the chunk table, so the count never goes below zero; the
        // one whose pixels bring it to zero sees the block complete, every line's lock released.
        if self.remaining[index].fetch_sub(n, Ordering::AcqRel) == n {
            let bytes = self.encode(index, worker);
            self.hand_over(index, bytes, worker);
        }
        made
    }
}

//! Reading a spectral OpenEXR block by block instead of into whole cubes: each decoded block
//! (a scanline block or a tile) becomes its rows of XYZ at once, so only the XYZ image and the
//! blocks in flight are ever held; and a pixel's or a region's values are read on demand by
//! random access to the blocks that hold them.
//!
//! One worker per core takes the next of the chosen part's level-0 chunks in file order, reads
//! it by its position into its own buffer ([`super::chunk_table`]), decompresses it
//! (`UncompressedBlock::decompress_chunk`),
//! spreads its lines into band-interleaved pixels exactly as the whole-cube reader's `Placer`
//! does (same display window, same HALF/UINT → f32 conversion, 0 where no channel fills a
//! value), and integrates each row with the caller's [`RowKernel`] straight into the image's
//! row. Each image row has its own lock, so workers wait for one another only where two blocks
//! land on the same row at once (tiles side by side, or a file whose blocks overlap), and no
//! block's rows are held or copied apart. The kernel is the one the whole-cube path runs, so
//! both give the same bits.
//!
//! When a pixel is nothing but its bands, each one channel sampled at every pixel (a plain
//! emissive or reflective layer, whatever other channels lie beside it), and the kernel is the
//! plain band kernel, a block's lines are integrated as band planes instead
//! ([`crate::core::spectral::xyz::PixelIntegrator::integrate_planes`], the same bits): no interleaving copy.

use std::fs::File;
use std::io::BufReader;
use std::ops::{ControlFlow, Range};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex};

use exr::block::chunk::Chunk;
use exr::block::{BlockIndex, UncompressedBlock};
use exr::math::Vec2;
use exr::meta::attribute::SampleType;
use exr::meta::header::Header;
use exr::meta::MetaData;
use exr::prelude::f16;

use super::chunk_table::ChunkTable;
use super::error::{map_exr_error, BlockAt, BlockProblem, ExrError, LayoutProblem};
use super::info::{ExrInfo, Window};
use super::options::ReadOptions;
use super::read::{HeaderPlan, Plan};
use super::spectral_plan::PixelLayout;
use crate::core::huge_pages;
use crate::core::spectral::bins::Bins;
use crate::core::spectral::image::{Quantity, XyzImage};
use crate::core::spectral::xyz::{BandKernel, RowKernel};

/// A spectral OpenEXR opened for streaming: its header, and where each channel of the chosen
/// layer goes in a pixel's values.
#[derive(Debug, Clone)]
pub struct ExrStream {
    path: PathBuf,
    meta: MetaData,
    display: Window,
    layout: PixelLayout,
    info: ExrInfo,
    whole_read_bytes: u64,
    tables_start: u64,
}

/// Reads the header of `path` and plans its chosen layer; `None` when that layer cannot be
/// streamed (a colour image, or spectral channels spread over several parts).
pub fn open_exr_stream(path: &Path, options: &ReadOptions) -> Result<Option<ExrStream>, ExrError> {
    let file = File::open(path).map_err(|source| ExrError::Io { path: path.to_path_buf(), source })?;
    let header = HeaderPlan::read(&mut BufReader::new(file), path, options)?;
    let Plan::Spectral(plan) = &header.plan else { return Ok(None) };
    let Some(layout) = plan.pixel_layout(path, &header.meta.headers)? else { return Ok(None) };
    let info = header.info(path)?;
    let whole_read_bytes = header.whole_read_bytes();
    let HeaderPlan { meta, display, tables_start, .. } = header;
    Ok(Some(ExrStream { path: path.to_path_buf(), meta, display, layout, info, whole_read_bytes, tables_start }))
}

impl ExrStream {
    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The header facts (as [`super::read_exr`] gathers them).
    pub fn info(&self) -> &ExrInfo {
        &self.info
    }

    /// Width and height of the image (the display window).
    pub fn size(&self) -> (usize, usize) {
        self.display.size
    }

    /// The bins of the bands (of the diagonal, for a bispectral layer).
    pub fn bins(&self) -> &Bins {
        &self.layout.bins
    }

    /// Radiance or reflectance.
    pub fn quantity(&self) -> Quantity {
        self.layout.quantity
    }

    /// The (λi, λo) band indices of a bispectral layer's off-diagonal terms, whose values follow
    /// the bands in each pixel; `None` for an emissive or reflective layer.
    pub fn entries(&self) -> Option<&[(usize, usize)]> {
        self.layout.entries.as_deref()
    }

    /// Values per pixel: the bands, then any off-diagonal terms.
    pub fn values_per_pixel(&self) -> usize {
        self.layout.values_per_pixel
    }

    /// Bytes reading the whole file into cubes would hold (what [`super::read_exr`] checks).
    pub fn whole_read_bytes(&self) -> u64 {
        self.whole_read_bytes
    }

    /// Bytes [`Self::integrate`] holds: the XYZ image with a lock per row, and per worker its
    /// read buffer and one decoded block (each at most a block's decoded size), plus one row of
    /// f32 pixel values.
    pub fn streaming_bytes(&self) -> u64 {
        let (w, h) = self.display.size;
        let row_locks = (h as u64).saturating_mul(std::mem::size_of::<RowLock>() as u64);
        let xyz = (w as u64).saturating_mul(h as u64).saturating_mul(12).saturating_add(row_locks);
        let header = &self.meta.headers[self.layout.part];
        let block = header.max_block_byte_size() as u64;
        let row = (header.max_block_pixel_size().x() as u64).saturating_mul(self.layout.values_per_pixel as u64 * 4);
        let workers = worker_count() as u64;
        let in_flight = BLOCKS_PER_WORKER.saturating_mul(workers).saturating_mul(block);
        xyz.saturating_add(in_flight).saturating_add(workers.saturating_mul(row))
    }

    /// XYZ of every pixel by `kernel`, block by block, with the kernel's totals; `on_progress`
    /// gets the fraction of blocks read and may cancel. An error names the block.
    pub fn integrate<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<(XyzImage, K::Totals), ExrError> {
        self.integrate_counting(kernel, on_progress).map(|(xyz, totals, _)| (xyz, totals))
    }

    /// [`Self::integrate`], and how many blocks were integrated from band planes.
    pub fn integrate_counting<K: RowKernel>(
        &self,
        kernel: &K,
        on_progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<(XyzImage, K::Totals, BlockPaths), ExrError> {
        let (w, h) = self.display.size;
        let mut data = huge_pages::filled(w * h, self.blank_pixel(kernel));
        let image: Vec<RowLock> = data.chunks_mut(w.max(1)).map(Mutex::new).collect();
        let table = self.table(|_| true)?;
        let workers = (0..worker_count()).map(|_| ()).collect();
        let (totals, paths, ()) = self.run_workers(kernel, &image[..], workers, &table, |turns, finished| {
            for () in finished.iter() {
                if on_progress(turns.fraction_finished()).is_break() {
                    turns.fail(turns.total, ExrError::Cancelled { path: self.path.clone() });
                    break;
                }
            }
        })?;
        drop(image);
        let xyz = XyzImage::new(w, h, data).map_err(|e| self.layout_error(LayoutProblem::Image(e)))?;
        Ok((xyz, totals, paths))
    }

    /// Integrates every chunk of `table` by `kernel` into `sink`, one thread per worker state
    /// in `workers`, while `main` runs on this thread with the workers' turns and a signal
    /// every `turns.stride` finished blocks (it ends when the workers do); the kernel's totals,
    /// how the blocks were integrated, and what `main` returned. The error is the earliest
    /// failed block's in file order, or the one `main` failed the turns with.
    pub(super) fn run_workers<K: RowKernel, S: RowSink + ?Sized, R>(
        &self,
        kernel: &K,
        sink: &S,
        workers: Vec<S::Worker>,
        (file, table): &(File, ChunkTable),
        main: impl FnOnce(&Turns, mpsc::Receiver<()>) -> R,
    ) -> Result<(K::Totals, BlockPaths, R), ExrError> {
        assert_eq!(kernel.values_per_pixel(), self.layout.values_per_pixel, "kernel built for this layout");
        let planes = kernel.bands_only().filter(|_| self.lines_are_band_planes());
        let turns = Turns::new(table.len());
        let planes = planes.as_ref();
        let (done, finished) = mpsc::channel::<()>();
        let (landed, made) = std::thread::scope(|scope| {
            let workers: Vec<_> = workers
                .into_iter()
                .map(|worker| {
                    let done = done.clone();
                    let turns = &turns;
                    scope.spawn(move || {
                        self.integrate_blocks(kernel, planes, (file, table), (sink, worker), turns, &done)
                    })
                })
                .collect();
            drop(done);
            let made = main(&turns, finished);
            let joined =
                workers.into_iter().map(|worker| worker.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
            (joined.fold((0, K::Totals::default()), |(n, a), (m, b)| (n + m, K::merge(a, b))), made)
        });
        if let Some((_, error)) = turns.failure.into_inner().expect("no panics while held") {
            return Err(error);
        }
        let (blocks, totals) = landed;
        let paths = if planes.is_some() {
            BlockPaths { planar: blocks, interleaved: 0 }
        } else {
            BlockPaths { planar: 0, interleaved: blocks }
        };
        Ok((totals, paths, made))
    }

    /// One worker of [`Self::run_workers`]: takes the next chunk in file order until none is
    /// left or a block failed, integrates it into `sink`, and signals `done` every
    /// `turns.stride` blocks; the number of its blocks that landed in the window, and their totals.
    fn integrate_blocks<K: RowKernel, S: RowSink + ?Sized>(
        &self,
        kernel: &K,
        planes: Option<&BandKernel<K::Totals>>,
        (file, table): (&File, &ChunkTable),
        (sink, mut worker): (&S, S::Worker),
        turns: &Turns,
        done: &mpsc::Sender<()>,
    ) -> (usize, K::Totals) {
        let mut landed = (0, K::Totals::default());
        let mut buffer = Vec::new();
        while let Some(k) = turns.take().filter(|_| !sink.stopped()) {
            let integrated = table
                .read_chunk(file, k, buffer)
                .and_then(|c| self.integrate_chunk(kernel, planes, c, (sink, &mut worker)));
            match integrated {
                Ok((totals, data)) => {
                    buffer = data;
                    if let Some(totals) = totals {
                        landed = (landed.0 + 1, K::merge(landed.1, totals));
                    }
                }
                Err(e) => {
                    turns.fail(k, self.block_error(k, turns.total, &table.describe(k), e));
                    break;
                }
            }
            if turns.finish_one() {
                // The receiver may be gone: a caller that reports no progress drops it.
                let _ = done.send(());
            }
        }
        landed
    }

    /// The XYZ of a pixel no block covers: such pixels are 0 in the cube, so theirs is the
    /// kernel's of a zero pixel.
    pub(super) fn blank_pixel<K: RowKernel>(&self, kernel: &K) -> [f32; 3] {
        let mut zero = [[0.0f32; 3]];
        let _ = kernel.integrate_row(&vec![0.0; self.layout.values_per_pixel], &mut zero);
        zero[0]
    }

    /// The display rows block `block` lands on, and how many columns of each; `None` when it
    /// lies outside the display window.
    pub(super) fn placed_rows(&self, block: BlockIndex) -> Option<(Range<usize>, usize)> {
        let place = self.placement(block)?;
        let first = place.display_row(place.rows.start);
        Some((first..first + place.rows.len(), place.cols.len()))
    }

    /// Whether a pixel's values are nothing but its bands, each one channel sampled at every
    /// pixel: then a block's lines of those channels are the bands' planes.
    fn lines_are_band_planes(&self) -> bool {
        let header = &self.meta.headers[self.layout.part];
        let mut filled = vec![false; self.layout.values_per_pixel];
        for (channel, slot) in self.layout.slots.iter().enumerate() {
            let Some(slot) = *slot else { continue };
            let sampled_everywhere = header.channels.list[channel].sampling == Vec2(1, 1);
            match filled.get_mut(slot) {
                Some(once @ false) if sampled_everywhere => *once = true,
                _ => return false,
            }
        }
        self.layout.entries.is_none() && filled.iter().all(|&f| f)
    }

    /// The values of the pixels in `cols` × `rows` (display window), `values_per_pixel` each,
    /// row-major, read from the blocks that hold them: a region's spectra without the cube.
    pub fn read_region(&self, cols: Range<usize>, rows: Range<usize>) -> Result<Vec<f32>, ExrError> {
        let (w, h) = self.display.size;
        if cols.start >= cols.end || rows.start >= rows.end || cols.end > w || rows.end > h {
            return Err(self.layout_error(LayoutProblem::RegionOutside { cols, rows, width: w, height: h }));
        }
        let vpp = self.layout.values_per_pixel;
        let mut values = vec![0.0f32; cols.len() * rows.len() * vpp];
        let wanted = self.data_rect(&cols, &rows);
        let (file, table) = self.table(|block| overlaps(block, &wanted))?;
        let total = table.len();
        let header = &self.meta.headers[self.layout.part];
        for k in 0..total {
            let block = table
                .read_chunk(&file, k, Vec::new())
                .and_then(|chunk| UncompressedBlock::decompress_chunk(chunk, &self.meta, false))
                .map_err(|e| self.block_error(k, total, &table.describe(k), e))?;
            let Some(place) = self.placement(block.index) else { continue };
            let mut row = vec![0.0f32; place.cols.len() * vpp];
            let spread = |row: &mut Vec<f32>, slot, (bytes, sample_type)| {
                scatter(bytes, sample_type, place.cols.clone(), row, vpp, slot);
            };
            self.for_each_row(&block, header, &place, &mut row, spread, |y, pixels| {
                let y = place.display_row(y);
                if !rows.contains(&y) {
                    return;
                }
                for (i, pixel) in pixels.chunks_exact(vpp).enumerate() {
                    let x = place.display_x0 + i;
                    if cols.contains(&x) {
                        let at = ((y - rows.start) * cols.len() + x - cols.start) * vpp;
                        values[at..at + vpp].copy_from_slice(pixel);
                    }
                }
            });
        }
        Ok(values)
    }

    /// The file, and the chosen part's level-0 chunks whose block passes `keep`, in file order.
    pub(super) fn table(&self, keep: impl FnMut(&BlockIndex) -> bool) -> Result<(File, ChunkTable), ExrError> {
        let file = File::open(&self.path).map_err(|source| ExrError::Io { path: self.path.clone(), source })?;
        let table = ChunkTable::read(&file, &self.meta, self.tables_start, self.layout.part, keep)
            .map_err(|e| map_exr_error(&self.path, e, false))?;
        Ok((file, table))
    }

    /// Decompresses one chunk and integrates the rows of it that fall in the display window
    /// into `sink`; hands back the decoded bytes' buffer for the next chunk.
    fn integrate_chunk<K: RowKernel, S: RowSink + ?Sized>(
        &self,
        kernel: &K,
        planes: Option<&BandKernel<K::Totals>>,
        chunk: Chunk,
        (sink, worker): (&S, &mut S::Worker),
    ) -> Result<Integrated<K::Totals>, exr::error::Error> {
        let block = UncompressedBlock::decompress_chunk(chunk, &self.meta, false)?;
        let Some(place) = self.placement(block.index) else { return Ok((None, block.data)) };
        let header = &self.meta.headers[self.layout.part];
        let cols = place.display_x0..place.display_x0 + place.cols.len();
        let mut totals = K::Totals::default();
        let mut add = |y: usize, integrate: &mut dyn FnMut(&mut [[f32; 3]]) -> K::Totals| {
            let row_totals = sink.row(worker, place.display_row(y), cols.clone(), integrate);
            totals = K::merge(std::mem::take(&mut totals), row_totals);
        };
        if let Some(planes) = planes {
            let mut lines = vec![(&[][..], SampleType::F32); self.layout.values_per_pixel];
            self.for_each_row(
                &block,
                header,
                &place,
                &mut lines,
                |lines, band, line| lines[band] = line,
                |y, lines| {
                    let rows: Option<Vec<&[f32]>> = lines.iter().map(|&line| f32_row(line, &place.cols)).collect();
                    if let Some(rows) = rows {
                        add(y, &mut |out| (planes.totals)(planes.integrator.integrate_rows(&rows, out)));
                    } else {
                        let load =
                            |b: usize, x: usize, samples: &mut [f32]| load(lines[b], place.cols.start + x, samples);
                        add(y, &mut |out| (planes.totals)(planes.integrator.integrate_planes(load, out)));
                    }
                },
            );
        } else {
            let (vpp, cols) = (self.layout.values_per_pixel, place.cols.clone());
            let mut row = vec![0.0f32; cols.len() * vpp];
            let spread = |row: &mut Vec<f32>, slot, (bytes, sample_type)| {
                scatter(bytes, sample_type, cols.clone(), row, vpp, slot);
            };
            self.for_each_row(&block, header, &place, &mut row, spread, |y, row| {
                add(y, &mut |out| kernel.integrate_row(row, out));
            });
        }
        Ok((Some(totals), block.data))
    }

    /// Goes through the lines of each block row that lands in the display window, handing each
    /// line of a channel the layout uses to `line` with its slot, then the row to `row_done`
    /// with its block-local index.
    fn for_each_row<'b, S>(
        &self,
        block: &'b UncompressedBlock,
        header: &Header,
        place: &Placement,
        state: &mut S,
        mut line: impl FnMut(&mut S, usize, (&'b [u8], SampleType)),
        mut row_done: impl FnMut(usize, &S),
    ) {
        let top = block.index.pixel_position.y();
        let mut current = None;
        for l in block.lines(&header.channels) {
            let y = l.location.position.y() - top;
            if current != Some(y) {
                if let Some(done) = current.filter(|r| place.rows.contains(r)) {
                    row_done(done, state);
                }
                current = Some(y);
            }
            if !place.rows.contains(&y) {
                continue;
            }
            let channel = l.location.channel;
            if let Some(slot) = self.layout.slots.get(channel).copied().flatten() {
                line(state, slot, (l.value, header.channels.list[channel].sample_type));
            }
        }
        if let Some(done) = current.filter(|r| place.rows.contains(r)) {
            row_done(done, state);
        }
    }

    /// Where a block lands in the display window; `None` when it lies outside.
    fn placement(&self, index: BlockIndex) -> Option<Placement> {
        let position = self.meta.headers[self.layout.part].own_attributes.layer_position;
        // Data-window pixel (x, y) sits at display pixel (pos.x − display.min.x + x, …), as in `Placer`.
        let x0 = i64::from(position.x()) - i64::from(self.display.min.0) + index.pixel_position.x() as i64;
        let y0 = i64::from(position.y()) - i64::from(self.display.min.1) + index.pixel_position.y() as i64;
        let inside = |start: i64, len: usize, limit: usize| {
            let lo = (-start).max(0) as usize;
            let hi = ((limit as i64 - start).min(len as i64)).max(0) as usize;
            (lo < hi).then_some(lo..hi)
        };
        let cols = inside(x0, index.pixel_size.x(), self.display.size.0)?;
        let rows = inside(y0, index.pixel_size.y(), self.display.size.1)?;
        Some(Placement { display_x0: (x0 + cols.start as i64) as usize, y0, cols, rows })
    }

    /// The display-window rectangle `cols` × `rows` in data-window block coordinates.
    fn data_rect(&self, cols: &Range<usize>, rows: &Range<usize>) -> (Range<i64>, Range<i64>) {
        let position = self.meta.headers[self.layout.part].own_attributes.layer_position;
        let dx = i64::from(self.display.min.0) - i64::from(position.x());
        let dy = i64::from(self.display.min.1) - i64::from(position.y());
        (cols.start as i64 + dx..cols.end as i64 + dx, rows.start as i64 + dy..rows.end as i64 + dy)
    }

    fn block_error(&self, k: usize, total: usize, at: &str, error: exr::error::Error) -> ExrError {
        // The `exr` crate reports a read past the end as "reference to missing bytes".
        let problem = match error {
            exr::error::Error::Invalid(m) if m == "reference to missing bytes" => BlockProblem::EndsEarly,
            exr::error::Error::Io(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => BlockProblem::EndsEarly,
            exr::error::Error::Invalid(m) => BlockProblem::Damaged(m.to_string()),
            exr::error::Error::NotSupported(m) => BlockProblem::Unsupported(m.to_string()),
            exr::error::Error::Io(e) => BlockProblem::Io(e),
            exr::error::Error::Aborted => BlockProblem::Cancelled,
        };
        let at = (!at.is_empty()).then(|| at.to_string());
        ExrError::Block { path: self.path.clone(), block: BlockAt { number: k + 1, total, at }, problem }
    }

    fn layout_error(&self, reason: LayoutProblem) -> ExrError {
        ExrError::Layout { path: self.path.clone(), reason }
    }
}

/// Where the workers' integrated rows go: the rows of the XYZ image ([`RowLock`]s), or the
/// blocks of an XYZ file written while it is integrated ([`super::xyz_while_reading`]).
pub(super) trait RowSink: Sync {
    /// What one worker keeps from row to row (an encoder, its way to the writer).
    type Worker: Send;

    /// Whether the workers are to stop taking chunks (the sink failed and keeps its error).
    fn stopped(&self) -> bool {
        false
    }

    /// Runs `integrate`, which writes the XYZ of display row `y`'s columns `cols`, into the
    /// place those pixels have here.
    fn row<T>(
        &self,
        worker: &mut Self::Worker,
        y: usize,
        cols: Range<usize>,
        integrate: impl FnOnce(&mut [[f32; 3]]) -> T,
    ) -> T;
}

/// One row of the XYZ image being integrated, behind its own lock: the workers write rows of
/// different blocks at once, and wait for one another only on a row two blocks share.
type RowLock<'a> = Mutex<&'a mut [[f32; 3]]>;

impl RowSink for [RowLock<'_>] {
    type Worker = ();

    fn row<T>(&self, (): &mut (), y: usize, cols: Range<usize>, integrate: impl FnOnce(&mut [[f32; 3]]) -> T) -> T {
        integrate(&mut self[y].lock().expect("no panics while held")[cols])
    }
}

/// Blocks a worker holds at most at once: its read buffer and the decoded block.
const BLOCKS_PER_WORKER: u64 = 2;

/// How many times, at most, a file's integration reports its progress (besides the end).
const PROGRESS_REPORTS: usize = 200;

/// Whose turn each chunk of one integration is: the workers take chunks in file order, count
/// the finished ones, and stop at the first failure, which keeps the error of the earliest
/// failed block in file order (or of the cancel, after all blocks).
pub(super) struct Turns {
    total: usize,
    next: AtomicUsize,
    finished: AtomicUsize,
    /// Waking the progress thread costs a context switch on a core a worker wants: a worker
    /// reports every `stride` blocks (about [`PROGRESS_REPORTS`] per file), and the last block.
    stride: usize,
    stop: AtomicBool,
    failure: Mutex<Option<(usize, ExrError)>>,
}

impl Turns {
    fn new(total: usize) -> Self {
        let stride = total.div_ceil(PROGRESS_REPORTS).max(1);
        let (next, finished, stop, failure) =
            (AtomicUsize::new(0), AtomicUsize::new(0), AtomicBool::new(false), Mutex::new(None));
        Self { total, next, finished, stride, stop, failure }
    }

    /// The next chunk to integrate; `None` when all are taken or one failed.
    fn take(&self) -> Option<usize> {
        if self.stop.load(Ordering::Relaxed) {
            return None;
        }
        let k = self.next.fetch_add(1, Ordering::Relaxed);
        (k < self.total).then_some(k)
    }

    /// Counts a finished chunk; whether progress is to be reported now.
    fn finish_one(&self) -> bool {
        let count = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        count.is_multiple_of(self.stride) || count == self.total
    }

    fn fraction_finished(&self) -> f64 {
        self.finished.load(Ordering::Relaxed) as f64 / self.total.max(1) as f64
    }

    /// Stops the workers; keeps `error` if block `k` comes before any failed block kept so far.
    fn fail(&self, k: usize, error: ExrError) {
        self.stop.store(true, Ordering::Relaxed);
        let mut first = self.failure.lock().expect("no panics while held");
        if first.as_ref().is_none_or(|(j, _)| k < *j) {
            *first = Some((k, error));
        }
    }
}

/// One worker per core rayon would use (`RAYON_NUM_THREADS` is respected).
pub(super) fn worker_count() -> usize {
    rayon::current_num_threads().max(1)
}

/// A block's rectangle clipped to the display window: block-local `cols` and `rows`, the
/// display column of block column `cols.start`, and the display row of block row 0 (negative
/// when the block starts above the window).
struct Placement {
    cols: Range<usize>,
    rows: Range<usize>,
    display_x0: usize,
    y0: i64,
}

impl Placement {
    /// The display row of block row `r` (one of `rows`).
    fn display_row(&self, r: usize) -> usize {
        (self.y0 + r as i64) as usize
    }
}

/// Whether a block (data-window coordinates) overlaps a data-window rectangle.
fn overlaps(block: &BlockIndex, (cols, rows): &(Range<i64>, Range<i64>)) -> bool {
    let (x, y) = (block.pixel_position.x() as i64, block.pixel_position.y() as i64);
    let (w, h) = (block.pixel_size.x() as i64, block.pixel_size.y() as i64);
    x < cols.end && cols.start < x + w && y < rows.end && rows.start < y + h
}

/// A block's totals (none when it lies outside the display window), and the buffer of its
/// decoded bytes for the next chunk to be read into.
type Integrated<T> = (Option<T>, Vec<u8>);

/// The blocks of one [`ExrStream::integrate_counting`] by how they were integrated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BlockPaths {
    /// Blocks integrated straight from their bands' lines, as band planes.
    pub planar: usize,
    /// Blocks whose lines were first spread into band-interleaved pixels.
    pub interleaved: usize,
}

/// The FLOAT samples of `line` in `cols`, read in place: `None` for another sample type, a line
/// shorter than `cols`, or bytes not aligned for f32 (then [`load`] copies them).
fn f32_row<'a>((bytes, sample_type): (&'a [u8], SampleType), cols: &Range<usize>) -> Option<&'a [f32]> {
    if sample_type != SampleType::F32 {
        return None;
    }
    bytemuck::try_cast_slice(bytes.get(cols.start * 4..cols.end * 4)?).ok()
}

/// Writes the samples of `line` from column `from` on into `samples`, as f32 (HALF and UINT
/// converted as in [`scatter`]); 0 past the line's end, as in the cube.
fn load((bytes, sample_type): (&[u8], SampleType), from: usize, samples: &mut [f32]) {
    let filled = match sample_type {
        SampleType::F32 => convert(bytes, from, samples, f32::from_ne_bytes),
        SampleType::F16 => convert(bytes, from, samples, |b| f16::from_ne_bytes(b).to_f32()),
        SampleType::U32 => convert(bytes, from, samples, |b| u32::from_ne_bytes(b) as f32),
    };
    samples[filled..].fill(0.0);
}

/// Converts the `N`-byte samples of `bytes` from sample `from` on into `samples`; how many.
fn convert<const N: usize>(bytes: &[u8], from: usize, samples: &mut [f32], f: impl Fn([u8; N]) -> f32) -> usize {
    let line = bytes.get(from * N..).unwrap_or_default().chunks_exact(N);
    let filled = line.len().min(samples.len());
    for (s, b) in samples.iter_mut().zip(line) {
        *s = f(b.try_into().expect("chunks_exact(N) yields slices of exactly N bytes"));
    }
    filled
}

/// Writes the samples of one line's `cols` into slot `slot` of each pixel of `row`.
fn scatter(bytes: &[u8], sample_type: SampleType, cols: Range<usize>, row: &mut [f32], vpp: usize, slot: usize) {
    let pixels = row.chunks_exact_mut(vpp);
    match sample_type {
        SampleType::F32 => {
            for (pixel, b) in pixels.zip(bytes.chunks_exact(4).skip(cols.start)) {
                pixel[slot] = f32::from_ne_bytes([b[0], b[1], b[2], b[3]]);
            }
        }
        SampleType::F16 => {
            for (pixel, b) in pixels.zip(bytes.chunks_exact(2).skip(cols.start)) {
                pixel[slot] = f16::from_ne_bytes([b[0], b[1]]).to_f32();
            }
        }
        SampleType::U32 => {
            for (pixel, b) in pixels.zip(bytes.chunks_exact(4).skip(cols.start)) {
                pixel[slot] = u32::from_ne_bytes([b[0], b[1], b[2], b[3]]) as f32;
            }
        }
    }
}

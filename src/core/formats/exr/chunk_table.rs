//! A part's chunks read by their position in the file, by whichever worker is free, each into
//! that worker's own buffer.
//!
//! OpenEXR file layout (openexr.com, "OpenEXR File Layout": "Offset Tables", "Chunk Layout"):
//! after the headers come the parts' offset tables, one `u64` file position per chunk (blocks
//! in increasing y, tiles by level, then row, then column), then the chunks, each
//! `[part number: i32, multi-part files only] [y: i32 | tile x, y, level x, level y: 4 × i32]
//! [byte count: i32] [bytes]`. OpenEXR refuses a chunk whose coordinates are not those its
//! table entry stands for (`ImfScanLineInputFile.cpp`, "Unexpected data block y coordinate"),
//! and so does this reader: a table that points at the wrong bytes is damage, not a reordering.
//!
//! The `exr` crate's sequential reader zero-fills a new vector for every chunk it reads on one
//! thread; here every worker reads by position (`preadv`, a chunk's prefix and bytes in one
//! call) into its buffer, and the buffer an uncompressed block hands back is the next chunk's,
//! so a chunk's bytes are neither zeroed nor faulted in.

use std::fs::File;
use std::io::{ErrorKind, Read, Seek, SeekFrom};

use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock, CompressedTileBlock, TileCoordinates};
use exr::block::BlockIndex;
use exr::error::Error;
use exr::meta::header::Header;
use exr::meta::MetaData;

/// Bytes of one offset-table entry.
const OFFSET_BYTES: usize = 8;

/// The level-0 chunks of one part that a reader wants, in file order.
pub(super) struct ChunkTable {
    chunks: Vec<TableChunk>,
    part: usize,
    multipart: bool,
    tiled: bool,
    /// The part's data window top, which a scanline chunk's y is relative to.
    layer_y: i64,
    max_block_bytes: usize,
    file_len: u64,
}

/// One chunk: where it starts (and where the part's next chunk, or the file, does) and which
/// block its table entry says it holds.
struct TableChunk {
    offset: u64,
    next_offset: u64,
    location: TileCoordinates,
    block: BlockIndex,
}

impl ChunkTable {
    /// Reads the offset tables that start at `tables_start` and keeps the level-0 chunks of
    /// `part` whose block passes `keep`.
    pub(super) fn read(
        file: &File,
        meta: &MetaData,
        tables_start: u64,
        part: usize,
        mut keep: impl FnMut(&BlockIndex) -> bool,
    ) -> Result<Self, Error> {
        let file_len = file.metadata()?.len();
        let header = &meta.headers[part];
        let all: usize = meta.headers.iter().map(|h| h.chunk_count).sum();
        let tables_end = tables_start + (all * OFFSET_BYTES) as u64;
        let offsets = part_offsets(&mut &*file, &meta.headers, tables_start, part)?;
        let mut chunks = Vec::new();
        for (offset, tile) in offsets.into_iter().zip(header.blocks_increasing_y_order()) {
            if tile.location.level_index != exr::math::Vec2(0, 0) {
                continue;
            }
            let data = header.get_absolute_block_pixel_coordinates(tile.location)?;
            let block = BlockIndex {
                layer: part,
                level: tile.location.level_index,
                pixel_position: data.position.to_usize("block position")?,
                pixel_size: data.size,
            };
            if keep(&block) {
                if offset < tables_end {
                    return Err(invalid(format!(
                        "the offset table places a chunk at byte {offset}, before the chunks start at {tables_end}"
                    )));
                }
                chunks.push(TableChunk { offset, next_offset: file_len, location: tile.location, block });
            }
        }
        chunks.sort_unstable_by_key(|c| c.offset);
        if let Some(pair) = chunks.windows(2).find(|p| p[0].offset == p[1].offset) {
            return Err(invalid(format!("the offset table places two chunks at byte {}", pair[0].offset)));
        }
        for k in 1..chunks.len() {
            chunks[k - 1].next_offset = chunks[k].offset;
        }
        Ok(Self {
            chunks,
            part,
            multipart: meta.requirements.is_multilayer(),
            tiled: header.blocks.has_tiles(),
            layer_y: i64::from(header.own_attributes.layer_position.y()),
            max_block_bytes: header.max_block_byte_size(),
            file_len,
        })
    }

    /// How many chunks the reader wants.
    pub(super) fn len(&self) -> usize {
        self.chunks.len()
    }

    /// The block chunk `k`'s table entry stands for.
    pub(super) fn block(&self, k: usize) -> BlockIndex {
        self.chunks[k].block
    }

    /// Which pixels chunk `k` holds, for messages: `scanlines from y = 16` or `tile (2, 0)`.
    pub(super) fn describe(&self, k: usize) -> String {
        let chunk = &self.chunks[k];
        if self.tiled {
            format!("tile ({}, {})", chunk.location.tile_index.x(), chunk.location.tile_index.y())
        } else {
            format!("scanlines from y = {}", self.layer_y + chunk.block.pixel_position.y() as i64)
        }
    }

    /// Reads chunk `k` into `buffer` (its old contents are overwritten), checking that it is
    /// the chunk its table entry stands for and that it lies in the file.
    ///
    /// A file written without gaps between its chunks (as OpenEXR and the `exr` crate write
    /// them) holds each chunk's bytes up to the next chunk: those are read with the prefix in
    /// one call, and kept only when the prefix's byte count says they are the chunk's.
    pub(super) fn read_chunk(&self, file: &File, k: usize, mut buffer: Vec<u8>) -> Result<Chunk, Error> {
        let chunk = &self.chunks[k];
        let mut prefix = [0u8; 4 * 6];
        let words = usize::from(self.multipart) + if self.tiled { 4 } else { 1 } + 1;
        let prefix = &mut prefix[..4 * words];
        let start = chunk.offset + prefix.len() as u64;
        let guess =
            usize::try_from(chunk.next_offset.saturating_sub(start)).unwrap_or(usize::MAX).min(self.max_block_bytes);
        buffer.resize(guess, 0);
        let read_together = read_two_at(file, prefix, &mut buffer, chunk.offset)?;
        if read_together < prefix.len() {
            read_at(file, prefix, chunk.offset)?;
        }
        let mut word = prefix.chunks_exact(4).map(|b| i32::from_le_bytes(b.try_into().expect("4 bytes")));
        let mut next = || word.next().expect("the prefix holds `words` words");
        if self.multipart && next() as i64 != self.part as i64 {
            return Err(invalid(String::from("the chunk belongs to another part than its offset table")));
        }
        let location = if self.tiled { [next(), next(), next(), next()] } else { [0, next(), 0, 0] };
        let expected = self.expected_location(chunk);
        if location != expected {
            return Err(invalid(format!(
                "the chunk holds {}, but the offset table stands for {} here",
                self.words(location),
                self.words(expected)
            )));
        }
        let count = usize::try_from(next()).map_err(|_| invalid(String::from("negative chunk byte count")))?;
        if count > self.max_block_bytes {
            return Err(invalid(format!(
                "the chunk claims {count} bytes, more than its block can take ({})",
                self.max_block_bytes
            )));
        }
        if start + count as u64 > self.file_len {
            return Err(Error::Io(ErrorKind::UnexpectedEof.into()));
        }
        if count != guess || read_together != prefix.len() + guess {
            buffer.resize(count, 0);
            read_at(file, &mut buffer, start)?;
        }
        let compressed_block = if self.tiled {
            CompressedBlock::Tile(CompressedTileBlock { coordinates: chunk.location, compressed_pixels_le: buffer })
        } else {
            let y_coordinate = location[1];
            CompressedBlock::ScanLine(CompressedScanLineBlock { y_coordinate, compressed_pixels_le: buffer })
        };
        Ok(Chunk { layer_index: self.part, compressed_block })
    }

    /// A chunk's location words, for messages: `y = 16` or `tile (2, 0) of level (0, 0)`.
    fn words(&self, [x, y, level_x, level_y]: [i32; 4]) -> String {
        if self.tiled {
            format!("tile ({x}, {y}) of level ({level_x}, {level_y})")
        } else {
            format!("y = {y}")
        }
    }

    /// The words a chunk's prefix must hold for its table entry: its tile and level, or (in
    /// the y slot) its first scanline's y.
    fn expected_location(&self, chunk: &TableChunk) -> [i32; 4] {
        let as_i32 = |v: usize| i32::try_from(v).unwrap_or(i32::MAX);
        if self.tiled {
            let (t, l) = (chunk.location.tile_index, chunk.location.level_index);
            [as_i32(t.x()), as_i32(t.y()), as_i32(l.x()), as_i32(l.y())]
        } else {
            let y = self.layer_y + chunk.block.pixel_position.y() as i64;
            [0, i32::try_from(y).unwrap_or(i32::MAX), 0, 0]
        }
    }
}

/// The offset table of `part`, one file position per chunk in the order of
/// `Header::blocks_increasing_y_order`: the parts' tables follow one another from `tables_start`.
pub(super) fn part_offsets<R: Read + Seek>(
    reader: &mut R,
    headers: &[Header],
    tables_start: u64,
    part: usize,
) -> std::io::Result<Vec<u64>> {
    let before: usize = headers[..part].iter().map(|h| h.chunk_count).sum();
    reader.seek(SeekFrom::Start(tables_start + (before * OFFSET_BYTES) as u64))?;
    let mut table = vec![0u8; headers[part].chunk_count * OFFSET_BYTES];
    reader.read_exact(&mut table)?;
    Ok(table.chunks_exact(OFFSET_BYTES).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes"))).collect())
}

/// The `exr` crate's error for damaged bytes, in these words.
fn invalid(message: String) -> Error {
    Error::Invalid(message.into())
}

/// Fills `buffer` from byte `offset` of `file`, from any thread (no shared cursor).
#[cfg(unix)]
fn read_at(file: &File, buffer: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buffer, offset)
}

/// Reads from byte `offset` of `file` into `first`, then `second`, in one call; how many bytes
/// it read (short at the end of the file).
#[cfg(unix)]
fn read_two_at(file: &File, first: &mut [u8], second: &mut [u8], offset: u64) -> std::io::Result<usize> {
    use std::os::fd::AsRawFd;
    let offset = libc::off_t::try_from(offset).map_err(|_| std::io::Error::from(ErrorKind::InvalidInput))?;
    let parts = [
        libc::iovec { iov_base: first.as_mut_ptr().cast(), iov_len: first.len() },
        libc::iovec { iov_base: second.as_mut_ptr().cast(), iov_len: second.len() },
    ];
    loop {
        // SAFETY: both parts point at writable slices that outlive the call, at their lengths.
        let read = unsafe { libc::preadv(file.as_raw_fd(), parts.as_ptr(), 2, offset) };
        match usize::try_from(read) {
            Ok(read) => return Ok(read),
            Err(_) => match std::io::Error::last_os_error() {
                e if e.kind() == ErrorKind::Interrupted => continue,
                e => return Err(e),
            },
        }
    }
}

/// [`read_two_at`] where no vectored positioned read is at hand: `first` alone.
#[cfg(windows)]
fn read_two_at(file: &File, first: &mut [u8], _second: &mut [u8], offset: u64) -> std::io::Result<usize> {
    read_at(file, first, offset).map(|()| first.len())
}

/// Fills `buffer` from byte `offset` of `file`, from any thread (no shared cursor).
#[cfg(windows)]
fn read_at(file: &File, mut buffer: &mut [u8], mut offset: u64) -> std::io::Result<()> {
    while !buffer.is_empty() {
        match std::os::windows::fs::FileExt::seek_read(file, buffer, offset)? {
            0 => return Err(ErrorKind::UnexpectedEof.into()),
            n => {
                buffer = &mut buffer[n..];
                offset += n as u64;
            }
        }
    }
    Ok(())
}

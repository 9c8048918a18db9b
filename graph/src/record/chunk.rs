//! [`Chunks`]: the messages of a recording, written as MCAP chunks by hand.
//!
//! The `mcap` crate's writer feeds every field of every message record through its CRC and zstd
//! stream writers one small `write` at a time (about seven zstd stream calls per message); on
//! Experiment 1 that bookkeeping cost more than the compression itself. Here a chunk's records
//! are appended to a plain buffer, with their message indexes, and compressed in one call when
//! the chunk closes; the chunk record, its message indexes and, at the end, the summary
//! ([`summary`](super::seal::summary), the same code that finalises a file whose writing failed)
//! are written directly. The records are MCAP's own (opcodes and layouts from `mcap::records`),
//! so every MCAP reader reads the file as before.

use super::seal::{summary, Chunk, Indexes, Registry};
use binrw::BinWrite;
use mcap::records::{op, ChunkHeader, ChunkIndex, MessageIndex, MessageIndexEntry};
use std::collections::BTreeMap;
use std::io::{self, Cursor, Write};

/// zstd level of the chunks. On Experiment 1's 126 chunks (51.2 MB of records) level 1 gives
/// 7.97 MB in 0.10 s of CPU, level 3 (zstd's default, the `mcap` writer's) 9.03 MB in 0.20 s:
/// these JSON records compress better with the fast strategy, at half the cost.
const ZSTD_LEVEL: i32 = 1;

/// The open chunk and the indexes of the chunks written.
pub(crate) struct Chunks {
    /// The open chunk's uncompressed records.
    records: Vec<u8>,
    /// Per channel id: the open chunk's message index entries (log time, offset in `records`).
    entries: Vec<Vec<MessageIndexEntry>>,
    /// Log time bounds of the open chunk's messages.
    bounds: Option<(u64, u64)>,
    compressor: zstd::bulk::Compressor<'static>,
    /// Scratch: the compressed records, then the bytes of a chunk and its message indexes.
    compressed: Vec<u8>,
    out: Vec<u8>,
    /// File offset where the next record goes.
    pos: u64,
    /// Every record of the file before `pos`, indexed for the summary.
    indexes: Indexes,
}

impl Chunks {
    /// Chunks for a file whose records up to `pos` are indexed in `indexes` (the header,
    /// metadata, attachments and the chunk of schemas and channels the `mcap` writer wrote).
    pub(crate) fn new(pos: u64, indexes: Indexes) -> io::Result<Self> {
        let compressor = zstd::bulk::Compressor::new(ZSTD_LEVEL)?;
        Ok(Self {
            records: Vec::new(),
            entries: Vec::new(),
            bounds: None,
            compressor,
            compressed: Vec::new(),
            out: Vec::new(),
            pos,
            indexes,
        })
    }

    /// Uncompressed bytes in the open chunk.
    pub(crate) fn open_len(&self) -> usize {
        self.records.len()
    }

    /// Appends a message record to the open chunk.
    pub(crate) fn message(&mut self, channel_id: u16, sequence: u32, log_time: u64, data: &[u8]) {
        let id = usize::from(channel_id);
        if self.entries.len() <= id {
            self.entries.resize_with(id + 1, Vec::new);
        }
        self.entries[id].push(MessageIndexEntry { log_time, offset: self.records.len() as u64 });
        let (lo, hi) = self.bounds.unwrap_or((log_time, log_time));
        self.bounds = Some((lo.min(log_time), hi.max(log_time)));
        // Message record: opcode, length, channel id, sequence, log time, publish time, data.
        let r = &mut self.records;
        r.push(op::MESSAGE);
        r.extend_from_slice(&(22 + data.len() as u64).to_le_bytes());
        r.extend_from_slice(&channel_id.to_le_bytes());
        r.extend_from_slice(&sequence.to_le_bytes());
        r.extend_from_slice(&log_time.to_le_bytes());
        r.extend_from_slice(&log_time.to_le_bytes());
        r.extend_from_slice(data);
    }

    /// Closes the open chunk, if it holds a message: writes the chunk record and its message
    /// indexes (in channel id order) to `file`. The caller flushes.
    pub(crate) fn close(&mut self, file: &mut impl Write) -> io::Result<()> {
        let Some((start, end)) = self.bounds else {
            return Ok(());
        };
        self.compressed.clear();
        self.compressed.reserve(zstd::zstd_safe::compress_bound(self.records.len()));
        self.compressor.compress_to_buffer(&self.records[..], &mut self.compressed)?;
        let header = ChunkHeader {
            message_start_time: start,
            message_end_time: end,
            uncompressed_size: self.records.len() as u64,
            uncompressed_crc: crc32fast::hash(&self.records),
            compression: "zstd".into(),
            compressed_size: self.compressed.len() as u64,
        };
        self.out.clear();
        let mut c = Cursor::new(std::mem::take(&mut self.out));
        c.write_all(&[op::CHUNK])?;
        c.write_all(&[0; 8])?; // the record's length, below
        header.write_le(&mut c).map_err(io::Error::other)?;
        c.write_all(&self.compressed)?;
        let mut out = c.into_inner();
        let chunk_length = out.len() as u64;
        out[1..9].copy_from_slice(&(chunk_length - 9).to_le_bytes());
        let chunk_start = self.pos;
        let mut offsets = BTreeMap::new();
        let mut counts = BTreeMap::new();
        for (id, entries) in self.entries.iter_mut().enumerate().filter(|(_, e)| !e.is_empty()) {
            let id = id as u16;
            offsets.insert(id, chunk_start + out.len() as u64);
            counts.insert(id, entries.len() as u64);
            let index = MessageIndex { channel_id: id, records: std::mem::take(entries) };
            let at = out.len();
            let mut c = Cursor::new(out);
            c.set_position(at as u64);
            c.write_all(&[op::MESSAGE_INDEX])?;
            c.write_all(&[0; 8])?;
            index.write_le(&mut c).map_err(io::Error::other)?;
            out = c.into_inner();
            let len = (out.len() - at - 9) as u64;
            out[at + 1..at + 9].copy_from_slice(&len.to_le_bytes());
            // Keep the entries' room for the next chunk.
            *entries = index.records;
            entries.clear();
        }
        let message_index_length = out.len() as u64 - chunk_length;
        let written = file.write_all(&out);
        self.out = out;
        written?;
        self.pos += self.out.len() as u64;
        self.indexes.chunks.push(Chunk {
            index: ChunkIndex {
                message_start_time: start,
                message_end_time: end,
                chunk_start_offset: chunk_start,
                chunk_length,
                message_index_offsets: offsets,
                message_index_length,
                compression: header.compression,
                compressed_size: header.compressed_size,
                uncompressed_size: header.uncompressed_size,
            },
            counts,
            bounds: Some((start, end)),
        });
        self.records.clear();
        self.bounds = None;
        Ok(())
    }

    /// Closes the open chunk and writes the data end, the summary and the footer.
    pub(crate) fn finish(&mut self, file: &mut impl Write, registry: &Registry) -> io::Result<()> {
        self.close(file)?;
        file.write_all(&summary(&self.indexes, self.pos, registry))
    }
}

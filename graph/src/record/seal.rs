//! [`seal`]: finalises a recording whose writing failed part-way (a full disk, a file-size
//! limit): cuts the file back to the end of its last complete chunk (which frees the bytes of the
//! chunk that did not fit) and appends the data end, the summary (schemas, channels, statistics,
//! chunk, attachment and metadata indexes, summary offsets) and the footer, so that the file
//! reads as is, without `pa-graph recover`, up to that chunk.
//!
//! The indexes are rebuilt from the file's own top-level records (chunk headers, message indexes,
//! metadata and attachment records); no chunk is decompressed. The schemas and channels come
//! from the writer, which registered them (in the file they sit inside the chunks).

use super::writer::Output;
use binrw::{BinRead, BinWrite};
use mcap::records::{
    op, AttachmentHeader, AttachmentIndex, Channel, ChunkHeader, ChunkIndex, DataEnd, Footer, MessageIndex, Metadata,
    MetadataIndex, SchemaHeader, Statistics, SummaryOffset,
};
use std::collections::BTreeMap;
use std::io::{self, Cursor, Seek, SeekFrom, Write};

/// The schemas and channels a writer registered, by id, for the summary.
#[derive(Default)]
pub(crate) struct Registry {
    /// Schema id -> (name, encoding, data).
    pub schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    /// Channel id -> channel record.
    pub channels: BTreeMap<u16, Channel>,
}

impl Registry {
    /// `mcap.add_schema`, remembered.
    pub fn schema<W: Write + Seek>(
        &mut self,
        mcap: &mut mcap::Writer<W>,
        name: &str,
        data: &[u8],
    ) -> mcap::McapResult<u16> {
        let id = mcap.add_schema(name, "jsonschema", data)?;
        self.schemas.entry(id).or_insert_with(|| (name.to_string(), "jsonschema".to_string(), data.to_vec()));
        Ok(id)
    }

    /// `mcap.add_channel` with message encoding `json`, remembered.
    pub fn channel<W: Write + Seek>(
        &mut self,
        mcap: &mut mcap::Writer<W>,
        schema_id: u16,
        topic: &str,
        metadata: BTreeMap<String, String>,
    ) -> mcap::McapResult<u16> {
        let id = mcap.add_channel(schema_id, topic, "json", &metadata)?;
        let channel = Channel { id, schema_id, topic: topic.to_string(), message_encoding: "json".into(), metadata };
        self.channels.entry(id).or_insert(channel);
        Ok(id)
    }
}

/// What a sealed file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Sealed {
    /// Messages in the kept chunks.
    pub messages: u64,
    /// Log time of the last message kept (ns), if any.
    pub last_time_ns: Option<u64>,
    /// Size of the sealed file (bytes).
    pub bytes: u64,
}

/// A complete chunk: its index, and its messages per channel and time bounds (from its message
/// indexes).
pub(crate) struct Chunk {
    pub index: ChunkIndex,
    pub counts: BTreeMap<u16, u64>,
    pub bounds: Option<(u64, u64)>,
}

/// The indexes of the records before the cut.
#[derive(Default)]
pub(crate) struct Indexes {
    pub chunks: Vec<Chunk>,
    pub attachments: Vec<AttachmentIndex>,
    pub metadata: Vec<MetadataIndex>,
}

/// Reads the top-level records of `file` from the end of the magic up to `good` (the end of the
/// last record known complete) and indexes them. Returns the indexes and where the last complete
/// record ends.
pub(crate) fn index(mut file: &mut dyn Output, good: u64) -> io::Result<(Indexes, u64)> {
    let mut ix = Indexes::default();
    let mut at = mcap::MAGIC.len() as u64;
    while at + 9 <= good {
        file.seek(SeekFrom::Start(at))?;
        let mut head = [0u8; 9];
        file.read_exact(&mut head)?;
        let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
        let end = match (at + 9).checked_add(len) {
            Some(end) if end <= good => end,
            _ => break,
        };
        let bad = |e: binrw::Error| io::Error::new(io::ErrorKind::InvalidData, e.to_string());
        match head[0] {
            op::CHUNK => {
                let h = ChunkHeader::read_le(&mut file).map_err(bad)?;
                let index = ChunkIndex {
                    message_start_time: h.message_start_time,
                    message_end_time: h.message_end_time,
                    chunk_start_offset: at,
                    chunk_length: end - at,
                    message_index_offsets: BTreeMap::new(),
                    message_index_length: 0,
                    compression: h.compression,
                    compressed_size: h.compressed_size,
                    uncompressed_size: h.uncompressed_size,
                };
                ix.chunks.push(Chunk { index, counts: BTreeMap::new(), bounds: None });
            }
            op::MESSAGE_INDEX => {
                let mut body = vec![0u8; len as usize];
                file.read_exact(&mut body)?;
                let m = MessageIndex::read_le(&mut Cursor::new(&body)).map_err(bad)?;
                if let Some(chunk) = ix.chunks.last_mut() {
                    chunk.index.message_index_offsets.insert(m.channel_id, at);
                    chunk.index.message_index_length += end - at;
                    *chunk.counts.entry(m.channel_id).or_default() += m.records.len() as u64;
                    for e in &m.records {
                        let (lo, hi) = chunk.bounds.unwrap_or((e.log_time, e.log_time));
                        chunk.bounds = Some((lo.min(e.log_time), hi.max(e.log_time)));
                    }
                }
            }
            op::METADATA => {
                let mut body = vec![0u8; len as usize];
                file.read_exact(&mut body)?;
                let m = Metadata::read_le(&mut Cursor::new(&body)).map_err(bad)?;
                ix.metadata.push(MetadataIndex { offset: at, length: end - at, name: m.name });
            }
            op::ATTACHMENT => {
                let h = AttachmentHeader::read_le(&mut file).map_err(bad)?;
                let data_size = u64::read_le(&mut file).map_err(bad)?;
                ix.attachments.push(AttachmentIndex {
                    offset: at,
                    length: end - at,
                    log_time: h.log_time,
                    create_time: h.create_time,
                    data_size,
                    name: h.name,
                    media_type: h.media_type,
                });
            }
            op::DATA_END | op::FOOTER => break,
            _ => {}
        }
        at = end;
    }
    Ok((ix, at))
}

/// Appends one record (`op`, length, `body`) to `out`.
fn record(out: &mut Vec<u8>, opcode: u8, body: &[u8]) {
    out.push(opcode);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

/// `value` serialised (little-endian, as MCAP).
fn bytes<T: for<'a> BinWrite<Args<'a> = ()>>(value: &T) -> Vec<u8> {
    let mut c = Cursor::new(Vec::new());
    value.write_le(&mut c).expect("writing to memory does not fail");
    c.into_inner()
}

/// Cuts `file` back to its last complete record at or before `good` (the end of the last chunk
/// and its message indexes that were written without error) and appends the summary and footer.
/// If even the summary does not fit, drops the last chunk (its room is freed) and tries again,
/// down to no chunk. Fails if the file cannot be read, cut or written (no room even for the
/// summary of the metadata alone, a device such as `/dev/full` that cannot be cut).
pub(crate) fn seal(file: &mut dyn Output, good: u64, registry: &Registry) -> io::Result<Sealed> {
    let (mut ix, mut cut) = index(file, good)?;
    loop {
        file.set_len(cut)?;
        file.seek(SeekFrom::Start(cut))?;
        let out = summary(&ix, cut, registry);
        let written = file.write_all(&out).and_then(|()| file.flush());
        match (written, ix.chunks.pop()) {
            (Ok(()), last) => {
                ix.chunks.extend(last);
                let messages = ix.chunks.iter().flat_map(|c| c.counts.values()).sum();
                let last_time_ns = ix.chunks.iter().filter_map(|c| c.bounds).map(|b| b.1).max();
                return Ok(Sealed { messages, last_time_ns, bytes: cut + out.len() as u64 });
            }
            (Err(e), None) => return Err(e),
            (Err(_), Some(last)) => {
                cut = last.index.chunk_start_offset;
                ix.attachments.retain(|a| a.offset < cut);
                ix.metadata.retain(|m| m.offset < cut);
            }
        }
    }
}

/// The data end, summary section, summary offsets, footer and magic of a file whose data section
/// ends at `cut` and holds `ix`.
pub(crate) fn summary(ix: &Indexes, cut: u64, registry: &Registry) -> Vec<u8> {
    let mut out = Vec::new();
    record(&mut out, op::DATA_END, &bytes(&DataEnd { data_section_crc: 0 }));
    let summary_start = cut + out.len() as u64;
    let mut offsets = Vec::new();
    let mut group = |out: &mut Vec<u8>, opcode: u8, records: Vec<Vec<u8>>| {
        if records.is_empty() {
            return;
        }
        let start = cut + out.len() as u64;
        for body in records {
            record(out, opcode, &body);
        }
        let length = cut + out.len() as u64 - start;
        offsets.push(SummaryOffset { group_opcode: opcode, group_start: start, group_length: length });
    };
    let schemas = registry.schemas.iter().map(|(&id, (name, encoding, data))| {
        let mut body = bytes(&SchemaHeader { id, name: name.clone(), encoding: encoding.clone() });
        body.extend_from_slice(&(data.len() as u32).to_le_bytes());
        body.extend_from_slice(data);
        body
    });
    group(&mut out, op::SCHEMA, schemas.collect());
    group(&mut out, op::CHANNEL, registry.channels.values().map(bytes).collect());
    let mut counts = BTreeMap::<u16, u64>::new();
    for (&channel, &n) in ix.chunks.iter().flat_map(|c| &c.counts) {
        *counts.entry(channel).or_default() += n;
    }
    let bounds = ix.chunks.iter().filter_map(|c| c.bounds);
    let start = bounds.clone().map(|b| b.0).min().unwrap_or(0);
    let end = bounds.map(|b| b.1).max().unwrap_or(0);
    let stats = Statistics {
        message_count: counts.values().sum(),
        schema_count: registry.schemas.len() as u16,
        channel_count: registry.channels.len() as u32,
        attachment_count: ix.attachments.len() as u32,
        metadata_count: ix.metadata.len() as u32,
        chunk_count: ix.chunks.len() as u32,
        message_start_time: start,
        message_end_time: end,
        channel_message_counts: counts,
    };
    group(&mut out, op::STATISTICS, vec![bytes(&stats)]);
    group(&mut out, op::CHUNK_INDEX, ix.chunks.iter().map(|c| bytes(&c.index)).collect());
    group(&mut out, op::ATTACHMENT_INDEX, ix.attachments.iter().map(bytes).collect());
    group(&mut out, op::METADATA_INDEX, ix.metadata.iter().map(bytes).collect());
    let summary_offset_start = cut + out.len() as u64;
    for o in &offsets {
        record(&mut out, op::SUMMARY_OFFSET, &bytes(o));
    }
    // The footer's CRC covers the summary up to and including its own `summary_offset_start`.
    out.push(op::FOOTER);
    out.extend_from_slice(&20u64.to_le_bytes());
    out.extend_from_slice(&summary_start.to_le_bytes());
    out.extend_from_slice(&summary_offset_start.to_le_bytes());
    let crc = crc32fast::hash(&out[(summary_start - cut) as usize..]);
    out.extend_from_slice(&crc.to_le_bytes());
    debug_assert_eq!(bytes(&Footer { summary_start, summary_offset_start, summary_crc: crc }).len(), 20);
    out.extend_from_slice(mcap::MAGIC);
    out
}

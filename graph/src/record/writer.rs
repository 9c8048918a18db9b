//! The writer: opens the MCAP file (header, metadata, schemas, channels, with the `mcap` crate's
//! writer, on the caller's thread, so that a bad path fails in
//! [`Recorder::create`](super::Recorder::create)), then, on its own thread, turns queued frames
//! into JSON messages, writes them in chunks ([`Chunks`]) and the summary at the end.
//!
//! Everything in the file derives from the diagram and the values: channel ids follow the spec
//! order, chunks close at a fixed uncompressed size, zstd runs single-threaded (its output does
//! not depend on the machine's core count) and no wall-clock time is written.

use super::channel::{time_ns, ChannelSpec};
use super::chunk::Chunks;
use super::error::RecordError;
use super::extras::{Extras, Publisher, Tee};
use super::json;
use super::queue::{FrameConsumer, Pop};
use super::seal::{index, seal, Registry};
use super::RecordMeta;
use crate::port::PortType;
use mcap::records::Metadata;
use mcap::{Compression, McapError, WriteOptions};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// Name of the MCAP metadata record holding [`RecordMeta`].
pub const META_NAME: &str = "pa-graph";

/// Uncompressed size at which a chunk is closed (bytes), if a simulated second has not closed
/// it before.
const CHUNK_SIZE: u64 = 1 << 20;

/// Where the MCAP bytes go: the file, or (in tests) a writer that fails on purpose. Read and
/// cut only to [`seal`] a file whose writing failed.
pub(crate) trait Output: Read + Write + Seek + Send {
    /// Size written so far (bytes).
    fn len(&mut self) -> std::io::Result<u64>;

    /// Cuts (or extends) the file to `len` bytes.
    fn set_len(&mut self, len: u64) -> std::io::Result<()>;
}

impl Output for File {
    fn len(&mut self) -> std::io::Result<u64> {
        Ok(self.metadata()?.len())
    }

    fn set_len(&mut self, len: u64) -> std::io::Result<()> {
        File::set_len(self, len)
    }
}

/// The output with the end of the bytes known to be in the file: on every successful flush (the
/// MCAP writer flushes when a chunk closes, after its message indexes), everything written so far
/// is in the file, so the file is complete up to there if a later write fails.
struct Tracked {
    inner: Box<dyn Output>,
    /// Stream position.
    pos: u64,
    /// Furthest byte written.
    end: u64,
    /// `end` at the last successful flush.
    flushed: Arc<AtomicU64>,
}

impl Write for Tracked {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pos += n as u64;
        self.end = self.end.max(self.pos);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()?;
        self.flushed.store(self.end, Ordering::Relaxed);
        Ok(())
    }
}

impl Seek for Tracked {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.pos = self.inner.seek(to)?;
        Ok(self.pos)
    }
}

/// One channel as the writer sees it.
struct SinkChannel {
    id: u16,
    topic: String,
    ty: PortType,
    width: usize,
    every: u64,
    sequence: u32,
}

/// An open recording file.
pub(crate) struct Sink {
    path: PathBuf,
    /// The file, after the records the `mcap` writer wrote.
    out: BufWriter<Tracked>,
    /// The messages' chunks and the indexes for the summary.
    chunks: Chunks,
    /// End of the bytes known to be in the file (see [`Tracked`]).
    flushed: Arc<AtomicU64>,
    /// The schemas and channels, for [`seal`].
    registry: Registry,
    channels: Vec<SinkChannel>,
    rate_hz: f64,
    /// A chunk is closed and flushed to the file on every tick that is a multiple of this (one
    /// simulated second), so that a killed run loses at most the last second.
    ticks_per_chunk: u64,
    /// Set on the first write error, for the tick thread to stop the run.
    failed: Arc<AtomicBool>,
    json: String,
    messages: u64,
    non_finite: Option<(String, u64)>,
    derived: Vec<Derived>,
    tees: Vec<Box<dyn Tee>>,
}

/// A publisher with its channel ids, sequences and input channels.
struct Derived {
    publisher: Box<dyn Publisher>,
    ids: Vec<u16>,
    sequences: Vec<u32>,
    inputs: Vec<usize>,
    /// Number of this publisher's first channel for the tees.
    first: usize,
}

/// What the writer wrote.
pub(crate) struct Written {
    /// MCAP messages.
    pub messages: u64,
    /// Final file size (bytes).
    pub bytes: u64,
}

/// Creates the file, failing clearly on a missing folder or an unwritable path.
fn create_file(path: &Path) -> Result<File, RecordError> {
    if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
        if !folder.exists() {
            return Err(RecordError::MissingFolder { path: path.to_path_buf(), folder: folder.to_path_buf() });
        }
    }
    // read as well as write: a file whose writing fails is read back to be finalised (`seal`)
    File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(path)
        .map_err(|source| RecordError::Create { path: path.to_path_buf(), source })
}

impl Sink {
    /// Creates the file and writes everything that precedes the messages.
    pub(crate) fn create(
        path: &Path,
        meta: &RecordMeta,
        specs: &[ChannelSpec],
        extras: Extras,
        failed: Arc<AtomicBool>,
    ) -> Result<Self, RecordError> {
        let file = create_file(path)?;
        Self::with_output(path, Box::new(file), meta, specs, extras, failed)
    }

    /// [`create`](Self::create) onto `output` instead of a new file (`path` names it in errors).
    pub(crate) fn with_output(
        path: &Path,
        output: Box<dyn Output>,
        meta: &RecordMeta,
        specs: &[ChannelSpec],
        extras: Extras,
        failed: Arc<AtomicBool>,
    ) -> Result<Self, RecordError> {
        let flushed = Arc::new(AtomicU64::new(0));
        let file = Tracked { inner: output, pos: 0, end: 0, flushed: flushed.clone() };
        let write_err = |source: McapError| RecordError::Write { path: path.to_path_buf(), source };
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE));
        let mut mcap = options.create(BufWriter::new(file)).map_err(write_err)?;
        let mut registry = Registry::default();
        let fields = BTreeMap::from([
            ("diagram".to_string(), meta.diagram.clone()),
            ("rate_hz".to_string(), format!("{:?}", meta.rate_hz)),
            ("duration_s".to_string(), format!("{:?}", meta.duration_s)),
            ("plots".to_string(), meta.plots.clone()),
        ]);
        mcap.write_metadata(&Metadata { name: META_NAME.to_string(), metadata: fields }).map_err(write_err)?;
        for (name, metadata) in extras.metadata {
            mcap.write_metadata(&Metadata { name, metadata }).map_err(write_err)?;
        }
        for a in &extras.attachments {
            let attachment = mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: a.name.clone(),
                media_type: a.media_type.clone(),
                data: std::borrow::Cow::Borrowed(&a.data),
            };
            mcap.attach(&attachment).map_err(write_err)?;
        }
        let mut tees = extras.tees;
        let mut channels = Vec::with_capacity(specs.len());
        for spec in specs {
            let schema = json::schema(spec.ty);
            for t in &mut tees {
                t.channel(&spec.topic, &json::schema_name(spec.ty), &schema);
            }
            let schema_id =
                registry.schema(&mut mcap, &json::schema_name(spec.ty), schema.as_bytes()).map_err(write_err)?;
            let info = BTreeMap::from([
                ("port_type".to_string(), spec.ty.to_string()),
                ("every".to_string(), spec.every.to_string()),
            ]);
            let id = registry.channel(&mut mcap, schema_id, &spec.topic, info).map_err(write_err)?;
            channels.push(SinkChannel {
                id,
                topic: spec.topic.clone(),
                ty: spec.ty,
                width: spec.width(),
                every: spec.every,
                sequence: 0,
            });
        }
        let mut derived = Vec::with_capacity(extras.publishers.len());
        let mut first = specs.len();
        for publisher in extras.publishers {
            let mut ids = Vec::new();
            for c in publisher.channels() {
                for t in &mut tees {
                    t.channel(&c.topic, &c.schema_name, &c.schema);
                }
                let schema_id = registry.schema(&mut mcap, &c.schema_name, c.schema.as_bytes()).map_err(write_err)?;
                ids.push(registry.channel(&mut mcap, schema_id, &c.topic, BTreeMap::new()).map_err(write_err)?);
            }
            let mut inputs = Vec::new();
            for topic in publisher.inputs() {
                let Some(i) = specs.iter().position(|s| s.topic == topic) else {
                    return Err(RecordError::Channel {
                        path: path.to_path_buf(),
                        topic,
                        reason: "a derived channel reads it, but it is not recorded".into(),
                    });
                };
                inputs.push(i);
            }
            let n = ids.len();
            derived.push(Derived { publisher, sequences: vec![0; n], ids, inputs, first });
            first += n;
        }
        // The header, metadata and attachments into the file: a file that cannot take them fails
        // here, before tick 0, and a later failure keeps them.
        mcap.flush().map_err(write_err)?;
        // From here on the chunks are written by hand ([`Chunks`]), after the records above,
        // which are indexed for the summary from the file itself.
        let mut out = mcap.into_inner();
        let io_err = |e: std::io::Error| write_err(McapError::Io(e));
        out.flush().map_err(io_err)?;
        let tracked = out.get_mut();
        let end = tracked.end;
        let (indexes, at) = index(&mut *tracked.inner, end).map_err(io_err)?;
        tracked.pos = tracked.inner.seek(SeekFrom::Start(end)).map_err(io_err)?;
        if at != end {
            return Err(RecordError::Malformed {
                path: path.to_path_buf(),
                reason: format!("internal error: the file's first records end at byte {at}, not {end}"),
            });
        }
        let chunks = Chunks::new(end, indexes).map_err(io_err)?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            chunks,
            flushed,
            registry,
            channels,
            rate_hz: meta.rate_hz,
            ticks_per_chunk: (meta.rate_hz.round() as u64).max(1),
            failed,
            json: String::new(),
            messages: 0,
            non_finite: None,
            derived,
            tees,
        })
    }

    /// Number of values in the frame of `tick`.
    fn frame_len(&self, tick: u64) -> usize {
        self.channels.iter().filter(|c| tick.is_multiple_of(c.every)).map(|c| c.width).sum()
    }

    /// Writes one message per channel due on `tick`, in channel order.
    fn write_frame(&mut self, tick: u64, frame: &[f64]) -> Result<(), McapError> {
        if tick > 0 && tick.is_multiple_of(self.ticks_per_chunk) {
            self.flush_chunk()?; // closes the chunk of the past second and writes it to the file
        }
        let t = time_ns(tick, self.rate_hz);
        let mut values = frame;
        for (i, c) in self.channels.iter_mut().enumerate().filter(|(_, c)| tick.is_multiple_of(c.every)) {
            let (v, rest) = values.split_at(c.width);
            values = rest;
            if !json::write_message(&mut self.json, c.ty, v) && self.non_finite.is_none() {
                self.non_finite = Some((c.topic.clone(), tick));
            }
            if self.chunks.open_len() as u64 > CHUNK_SIZE {
                self.chunks.close(&mut self.out)?;
            }
            self.chunks.message(c.id, c.sequence, t, self.json.as_bytes());
            for tee in &mut self.tees {
                tee.message(i, t, self.json.as_bytes());
            }
            c.sequence = c.sequence.wrapping_add(1);
            self.messages += 1;
        }
        if !self.derived.is_empty() {
            self.write_derived(tick, t, frame)?;
        }
        Ok(())
    }

    /// Lets every publisher whose inputs are all due on `tick` write its messages.
    fn write_derived(&mut self, tick: u64, t: u64, frame: &[f64]) -> Result<(), McapError> {
        let mut slices: Vec<Option<&[f64]>> = vec![None; self.channels.len()];
        let mut at = 0;
        for (i, c) in self.channels.iter().enumerate().filter(|(_, c)| tick.is_multiple_of(c.every)) {
            slices[i] = Some(&frame[at..at + c.width]);
            at += c.width;
        }
        let mut result = Ok(());
        for d in &mut self.derived {
            let Some(inputs) = d.inputs.iter().map(|&i| slices[i]).collect::<Option<Vec<&[f64]>>>() else {
                continue;
            };
            let (chunks, out, messages, tees) = (&mut self.chunks, &mut self.out, &mut self.messages, &mut self.tees);
            let (ids, sequences, first) = (&d.ids, &mut d.sequences, d.first);
            d.publisher.publish(tick, t, &inputs, &mut |k, data| {
                for tee in tees.iter_mut() {
                    tee.message(first + k, t, data);
                }
                let sequence = sequences[k];
                sequences[k] = sequences[k].wrapping_add(1);
                *messages += 1;
                if result.is_ok() && chunks.open_len() as u64 > CHUNK_SIZE {
                    result = chunks.close(out).map_err(McapError::Io);
                }
                if result.is_ok() {
                    chunks.message(ids[k], sequence, t, data);
                }
            });
        }
        result
    }

    /// The writer thread's body: writes frames until the queue is closed and empty, then the
    /// summary. After a failure it raises the `failed` flag (the run stops), keeps draining the
    /// queue (so the tick never waits forever), tries to finalise the file with what was
    /// written, and reports the first failure.
    pub(crate) fn run(mut self, mut queue: FrameConsumer) -> Result<Written, RecordError> {
        let mut scratch = Vec::new();
        let mut failure = None;
        loop {
            match queue.pop(&mut scratch, |tick| self.frame_len(tick)) {
                Some(Pop::Frame(tick)) => {
                    if failure.is_none() {
                        if let Err(source) = self.write_frame(tick, &scratch) {
                            self.failed.store(true, Ordering::Release);
                            failure = Some(RecordError::Write { path: self.path.clone(), source });
                        }
                    }
                }
                Some(Pop::Empty) => queue.wait(),
                Some(Pop::Finished) => break,
                None => {
                    failure.get_or_insert_with(|| RecordError::Malformed {
                        path: self.path.clone(),
                        reason: "internal error: a queued frame has the wrong length".into(),
                    });
                }
            }
        }
        match failure {
            Some(RecordError::Write { source, .. }) => Err(self.seal(source)),
            Some(e) => {
                let _ = self.close();
                Err(e)
            }
            None => self.close(),
        }
    }

    /// Closes the open chunk and writes it to the file (the flush marks the file complete up to
    /// there, see [`Tracked`]).
    fn flush_chunk(&mut self) -> Result<(), McapError> {
        self.chunks.close(&mut self.out)?;
        self.out.flush()?;
        Ok(())
    }

    /// Writes the summary and closes the file; if that fails (the disk filled up with the last
    /// chunk or the summary), seals it ([`sealed`]).
    fn close(mut self) -> Result<Written, RecordError> {
        if let Err(e) = self.flush_chunk() {
            return Err(self.seal(e));
        }
        if let Err(e) = self.chunks.finish(&mut self.out, &self.registry) {
            return Err(self.seal(McapError::Io(e)));
        }
        let mut buffered = self.out;
        if let Err(e) = buffered.flush() {
            return Err(sealed(self.path, &self.registry, &self.flushed, buffered, McapError::Io(e)));
        }
        let path = self.path;
        let io_err = |source: std::io::Error| RecordError::Write { path: path.clone(), source: McapError::Io(source) };
        let mut file = buffered.into_inner().map_err(|e| io_err(e.into_error()))?.inner;
        let bytes = file.len().map_err(io_err)?;
        if let Some((topic, tick)) = self.non_finite {
            return Err(RecordError::NonFinite { path, topic, tick });
        }
        Ok(Written { messages: self.messages, bytes })
    }

    /// After the write error `source`: [`sealed`].
    fn seal(self, source: McapError) -> RecordError {
        sealed(self.path, &self.registry, &self.flushed, self.out, source)
    }
}

/// After the write error `source`: cuts the file `path` back to the last chunk written whole
/// (`flushed`) and finalises it there ([`seal`]), so that it reads as is; the error says how much
/// it holds or, if even that failed, why.
fn sealed(
    path: PathBuf,
    registry: &Registry,
    flushed: &AtomicU64,
    buffered: BufWriter<Tracked>,
    source: McapError,
) -> RecordError {
    let (mut tracked, _unwritten) = buffered.into_parts();
    match seal(&mut *tracked.inner, flushed.load(Ordering::Relaxed), registry) {
        Ok(s) => RecordError::WriteSealed {
            path,
            source,
            kept_s: s.last_time_ns.map(|t| t as f64 / 1e9),
            messages: s.messages,
        },
        Err(seal) => RecordError::WriteUnsealed { path, source, seal },
    }
}

//! [`Recorder`]: the tick thread's handle on a recording. [`Recorder::record`] copies the due
//! values into the frame queue; a writer thread does the JSON and the I/O.

use super::channel::{self, ChannelSpec};
use super::error::RecordError;
use super::extras::Extras;
use super::queue::{frame_queue, FrameProducer, HEADER};
#[cfg(test)]
use super::writer::Output;
use super::writer::{Sink, Written};
use super::{RecordMeta, RecordStats};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::{self, JoinHandle};

/// Queue size of [`Recorder::create`], in `f64` slots (8 MiB): about a second of a 1 kHz diagram
/// recording a thousand numbers per tick.
pub const DEFAULT_QUEUE_SLOTS: usize = 1 << 20;

/// Ticks at or above this cannot be queued exactly (they travel as `f64`).
const MAX_TICK: u64 = 1 << 53;

/// Where a channel's values are in the signal buffer, and when it is due.
struct Due {
    offset: usize,
    width: usize,
    every: u64,
}

/// Largest period of the due pattern (the least common multiple of the channels' `every`) that
/// [`Schedule`] tabulates.
const MAX_PERIOD: u64 = 4096;

/// Which slots are recorded on a tick, tabulated by the tick's phase in the due pattern's
/// period: the tick thread then finds a tick's frame without a division per channel (on
/// Experiment 1, 29 channels every 10 ticks: 29 `u64` divisions on every tick before).
struct Schedule {
    /// The least common multiple of every channel's `every`.
    period: u64,
    /// Per phase: whether a channel is due (it may have no slots), its values' count and its
    /// runs of consecutive slots (a range of `runs`).
    frames: Vec<(bool, usize, Range<usize>)>,
    /// (first slot, slots): the due channels' values, adjacent channels merged.
    runs: Vec<(usize, usize)>,
    /// The phase of the tick after the last recorded one (`next_tick % period`).
    phase: u64,
}

impl Schedule {
    /// The table for `due`, or `None` if its period exceeds [`MAX_PERIOD`].
    fn new(due: &[Due]) -> Option<Self> {
        fn gcd(a: u64, b: u64) -> u64 {
            if b == 0 {
                a
            } else {
                gcd(b, a % b)
            }
        }
        let mut period = 1u64;
        for c in due {
            period = (period / gcd(period, c.every)).checked_mul(c.every)?;
            if period > MAX_PERIOD {
                return None;
            }
        }
        let (mut frames, mut runs) = (Vec::new(), Vec::<(usize, usize)>::new());
        for phase in 0..period {
            let first = runs.len();
            let (mut any, mut n) = (false, 0);
            for c in due.iter().filter(|c| phase.is_multiple_of(c.every)) {
                any = true;
                n += c.width;
                let open = runs.len() > first;
                match runs.last_mut() {
                    Some((start, len)) if open && *start + *len == c.offset => *len += c.width,
                    _ => runs.push((c.offset, c.width)),
                }
            }
            frames.push((any, n, first..runs.len()));
        }
        Some(Self { period, frames, runs, phase: 0 })
    }
}

/// Records signals of a running diagram to an MCAP file (see the [module](super) for the
/// format). Create it before tick 0, call [`record`](Self::record) once per tick, then
/// [`finish`](Self::finish). Dropping it without `finish` still completes the file, but errors
/// are lost.
pub struct Recorder {
    path: PathBuf,
    due: Vec<Due>,
    schedule: Option<Schedule>,
    min_len: usize,
    next_tick: u64,
    queue: FrameProducer,
    writer: Option<JoinHandle<Result<Written, RecordError>>>,
    failed: Arc<AtomicBool>,
}

fn check_meta(path: &Path, meta: &RecordMeta) -> Result<(), RecordError> {
    let bad = |reason: String| Err(RecordError::Meta { path: path.to_path_buf(), reason });
    if !(meta.rate_hz.is_finite() && meta.rate_hz > 0.0) {
        return bad(format!("rate must be a positive number of Hz, got {}", meta.rate_hz));
    }
    if !(meta.duration_s.is_finite() && meta.duration_s >= 0.0) {
        return bad(format!("duration must be a non-negative number of s, got {}", meta.duration_s));
    }
    Ok(())
}

impl Recorder {
    /// Creates the file at `path` (its folder must exist), writes the metadata, schemas and
    /// channels (ids in the order of `channels`), and starts the writer thread with a queue of
    /// [`DEFAULT_QUEUE_SLOTS`].
    ///
    /// Fails on a missing folder, an unwritable path, an invalid channel (topic not
    /// `/<block>/<port>`, duplicate topic, `every` of 0) or invalid metadata (rate not positive,
    /// duration negative or NaN).
    pub fn create(path: &Path, meta: &RecordMeta, channels: Vec<ChannelSpec>) -> Result<Self, RecordError> {
        Self::with_queue(path, meta, channels, DEFAULT_QUEUE_SLOTS)
    }

    /// [`create`](Self::create) with a queue of `queue_slots` `f64`s, raised if needed to hold
    /// the largest frame (two header slots plus the width of every channel). A small queue makes
    /// the tick wait for the writer more often; the file is the same.
    pub fn with_queue(
        path: &Path,
        meta: &RecordMeta,
        channels: Vec<ChannelSpec>,
        queue_slots: usize,
    ) -> Result<Self, RecordError> {
        Self::with_extras(path, meta, channels, queue_slots, Extras::default())
    }

    /// [`with_queue`](Self::with_queue), writing `extras` too: metadata records and
    /// attachments before the messages, derived channels made on the writer thread. Fails also
    /// if a publisher reads a topic that is not recorded.
    pub fn with_extras(
        path: &Path,
        meta: &RecordMeta,
        channels: Vec<ChannelSpec>,
        queue_slots: usize,
        extras: Extras,
    ) -> Result<Self, RecordError> {
        check_meta(path, meta)?;
        channel::validate(path, &channels)?;
        let failed = Arc::new(AtomicBool::new(false));
        let sink = Sink::create(path, meta, &channels, extras, failed.clone())?;
        Self::start(path, sink, channels, queue_slots, failed)
    }

    /// [`create`](Self::create) onto `output` (tests inject failing writers with it).
    #[cfg(test)]
    pub(crate) fn with_output(
        path: &Path,
        output: Box<dyn Output>,
        meta: &RecordMeta,
        channels: Vec<ChannelSpec>,
    ) -> Result<Self, RecordError> {
        check_meta(path, meta)?;
        channel::validate(path, &channels)?;
        let failed = Arc::new(AtomicBool::new(false));
        let sink = Sink::with_output(path, output, meta, &channels, Extras::default(), failed.clone())?;
        Self::start(path, sink, channels, DEFAULT_QUEUE_SLOTS, failed)
    }

    /// Starts the writer thread on `sink`.
    fn start(
        path: &Path,
        sink: Sink,
        channels: Vec<ChannelSpec>,
        queue_slots: usize,
        failed: Arc<AtomicBool>,
    ) -> Result<Self, RecordError> {
        let largest = HEADER + channels.iter().map(ChannelSpec::width).sum::<usize>();
        let (mut queue, consumer) = frame_queue(queue_slots.max(largest));
        let writer = thread::Builder::new()
            .name("pa-graph-recorder".into())
            .spawn(move || sink.run(consumer))
            .map_err(|source| RecordError::Create { path: path.to_path_buf(), source })?;
        queue.set_writer(writer.thread().clone());
        let min_len = channels.iter().map(|c| c.offset + c.width()).max().unwrap_or(0);
        let due: Vec<Due> =
            channels.iter().map(|c| Due { offset: c.offset, width: c.width(), every: c.every }).collect();
        let schedule = Schedule::new(&due);
        Ok(Self { path: path.to_path_buf(), due, schedule, min_len, next_tick: 0, queue, writer: Some(writer), failed })
    }

    /// True once writing the file has failed (disk full, I/O error): the run should stop, and
    /// [`finish`](Self::finish) reports the error. One atomic load: cheap enough for every tick.
    pub fn failed(&self) -> bool {
        self.failed.load(Ordering::Acquire)
    }

    /// The recording file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records the channels due on `tick` (`tick % every == 0`) from the whole signal buffer.
    /// Called once per tick after the output phase. Never allocates, never locks, never does
    /// I/O: it copies the due values into the queue, waiting for the writer if the queue is
    /// full (counted in [`RecordStats::stalls`]).
    ///
    /// # Panics
    /// If `signals` is shorter than a channel's `offset + width`, or if `tick` is not larger
    /// than the previous call's (both are bugs of the caller).
    pub fn record(&mut self, tick: u64, signals: &[f64]) {
        assert!(
            signals.len() >= self.min_len,
            "recorder: signal buffer of {} slots, channels need {}",
            signals.len(),
            self.min_len
        );
        assert!(
            tick >= self.next_tick && tick < MAX_TICK,
            "recorder: tick {tick} after tick {} (ticks must increase)",
            self.next_tick.wrapping_sub(1)
        );
        if let Some(s) = self.schedule.as_mut() {
            let phase = if tick == self.next_tick { s.phase } else { tick % s.period };
            s.phase = if phase + 1 == s.period { 0 } else { phase + 1 };
            self.next_tick = tick + 1;
            let (any, n, runs) = s.frames[phase as usize].clone();
            if any {
                let values = s.runs[runs].iter().flat_map(|&(o, len)| signals[o..o + len].iter().copied());
                self.queue.push(tick, n, values);
            }
            return;
        }
        self.next_tick = tick + 1;
        let due = || self.due.iter().filter(move |c| tick.is_multiple_of(c.every));
        if due().next().is_none() {
            return;
        }
        let n = due().map(|c| c.width).sum();
        let values = due().flat_map(|c| signals[c.offset..c.offset + c.width].iter().copied());
        self.queue.push(tick, n, values);
    }

    /// Drains the queue, writes the summary and closes the file.
    pub fn finish(mut self) -> Result<RecordStats, RecordError> {
        self.queue.close();
        let Some(writer) = self.writer.take() else {
            return Err(RecordError::WriterPanicked { path: self.path.clone() });
        };
        let written = writer.join().map_err(|_| RecordError::WriterPanicked { path: self.path.clone() })??;
        Ok(RecordStats { messages: written.messages, bytes: written.bytes, stalls: self.queue.stalls() })
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.queue.close();
        if let Some(writer) = self.writer.take() {
            let _ = writer.join();
        }
    }
}

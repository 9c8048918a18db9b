//! Recording a run to MCAP, and reading it back.
//!
//! # The recording contract
//! A public interface that Foxglove layouts, plots and other tools rely on:
//! - each recorded signal is one MCAP channel, topic `/<block>/<port>`, message encoding
//!   `json`, channel ids in the order of the [`ChannelSpec`]s, channel metadata `port_type`
//!   (e.g. `vec3`, `matrix[6x7]`) and `every`;
//! - its schema has encoding `jsonschema`, named after the port type (`pa_graph.f64`,
//!   `pa_graph.vector7`...), describing `{"value": number}`, `{"value": boolean}` or
//!   `{"value": array of numbers}` (vectors, quaternions `[x, y, z, w]`, matrices
//!   column-major), the port type in its description;
//! - each message is exactly `{"value":V}`, numbers in Rust's shortest round-trip form;
//! - log time = publish time = simulated time of the tick in ns, `round(tick * 1e9 / rate_hz)`
//!   ([`time_ns`]); a channel is recorded on ticks where `tick % every == 0`;
//! - a metadata record named `pa-graph` holds `diagram`, `rate_hz` and `duration_s`;
//! - added: further metadata records, attachments and derived channels ([`Extras`]; `pa-graph
//!   run` writes `pa-graph.provenance`, the robot's URDF and a Foxglove 3D scene); derived
//!   channels have no `port_type` metadata, and [`read`] skips them;
//! - zstd-compressed chunks, one per simulated second (or 1 MiB uncompressed, whichever comes
//!   first), each written to the file when it closes, with the full summary and indexes at the
//!   end. A killed run (SIGKILL, power loss) loses at most its last second: [`recover`] rebuilds
//!   a valid file from the complete chunks. A write error during the run (a full disk) stops it
//!   and cuts the file back to its last chunk written whole, finalised there (`seal`): the
//!   file reads as is.
//!
//! The file depends only on the diagram and its values: two runs of the same diagram give
//! byte-identical files (no wall-clock time, single-threaded compression, whatever the queue
//! size or the timing of the writer thread).
//!
//! # Threads
//! [`Recorder::record`] runs on the tick thread: it copies the due values into a bounded
//! preallocated lock-free queue and returns. A writer thread formats JSON and writes the file.
//! A full queue makes the tick wait (back-pressure, counted in [`RecordStats::stalls`]); no
//! data is ever dropped.
//!
//! Read a file back with [`read`]; check it with `tests/python/check_mcap.py` (the official
//! `mcap` Python reader: `pip install mcap zstandard`).

mod channel;
mod chunk;
mod error;
mod extras;
mod json;
mod queue;
mod reader;
mod recorder;
mod recover;
mod seal;
#[cfg(test)]
mod tests;
mod writer;

pub use channel::{time_ns, ChannelSpec};
pub use error::RecordError;
pub use extras::{Attachment, DerivedChannel, Extras, Publisher, Tee};
pub use reader::{read, read_attachments, read_metadata, Recording, Series};
pub use recorder::{Recorder, DEFAULT_QUEUE_SLOTS};
pub use recover::{recover, Recovered};
pub use writer::META_NAME;

/// What the recording says about its run, written as MCAP metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordMeta {
    /// The diagram's `name:`.
    pub diagram: String,
    /// Tick rate (Hz).
    pub rate_hz: f64,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// The diagram's `plots:` section as YAML text (empty if none), for `pa-graph plot`.
    pub plots: String,
}

/// What [`Recorder::finish`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordStats {
    /// MCAP messages written (one per channel per due tick).
    pub messages: u64,
    /// Size of the file (bytes).
    pub bytes: u64,
    /// Ticks on which [`Recorder::record`] had to wait for the writer (full queue).
    pub stalls: u64,
}

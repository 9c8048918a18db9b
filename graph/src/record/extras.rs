//! What a recording may hold beyond its signal channels (all added to the recording contract,
//! none replacing it): further metadata records (provenance), attachments (the robot's URDF)
//! and [`Publisher`]s, which derive messages of their own channels (a 3D scene) from the
//! recorded values on the writer thread, off the tick.

use std::collections::BTreeMap;

/// A channel of a [`Publisher`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DerivedChannel {
    /// MCAP topic, e.g. `/tf`.
    pub topic: String,
    /// Schema name, e.g. `foxglove.FrameTransforms`.
    pub schema_name: String,
    /// The schema (JSON Schema text).
    pub schema: String,
}

/// Makes messages of its own channels from the recorded signals, on the recorder's writer
/// thread (so it may allocate and compute freely: the tick never waits for it, except through
/// the queue's back-pressure).
pub trait Publisher: Send {
    /// Its channels, written after the signal channels (ids in this order).
    fn channels(&self) -> Vec<DerivedChannel>;

    /// The recorded topics (`/<block>/<port>`) it reads, in the order [`publish`](Self::publish)
    /// receives them. Each must be a recorded channel.
    fn inputs(&self) -> Vec<String>;

    /// Called for every tick on which all its inputs are recorded, with their values (in
    /// [`inputs`](Self::inputs) order) and the tick's log time (ns). `emit(channel, json)`
    /// writes one message on channel `channel` (an index into [`channels`](Self::channels))
    /// at that time.
    fn publish(&mut self, tick: u64, time_ns: u64, inputs: &[&[f64]], emit: &mut dyn FnMut(usize, &[u8]));
}

/// Sees every channel and message the recording writes, on the writer thread (a live view
/// serves them as the file is written).
pub trait Tee: Send {
    /// Called once per channel, signal channels then derived ones, before any message: its
    /// topic, schema name and JSON schema. Channels are numbered in this order from 0.
    fn channel(&mut self, topic: &str, schema_name: &str, schema: &str);

    /// Called for every message: channel number, log time (ns), JSON bytes.
    fn message(&mut self, channel: usize, log_time: u64, data: &[u8]);
}

/// A file attached to the recording (log and create time 0, so the file stays reproducible).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attachment {
    /// File name, e.g. `kuka_lwr4plus.urdf`.
    pub name: String,
    /// Media type, e.g. `application/xml`.
    pub media_type: String,
    /// The bytes.
    pub data: Vec<u8>,
}

/// Everything beyond the signals; [`Default`] is nothing.
#[derive(Default)]
pub struct Extras {
    /// Metadata records (name, key -> value), written after the `pa-graph` record.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// Attachments.
    pub attachments: Vec<Attachment>,
    /// Derived channels.
    pub publishers: Vec<Box<dyn Publisher>>,
    /// Observers of everything written.
    pub tees: Vec<Box<dyn Tee>>,
}

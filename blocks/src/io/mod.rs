//! Input/output blocks: signals read from files.

pub mod mcap_source;
pub mod track;

use pa_graph_engine::Registry;

/// Registers the I/O blocks.
pub fn register(r: &mut Registry) {
    r.add::<mcap_source::McapSource>();
}

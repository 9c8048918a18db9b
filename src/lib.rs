//! The `pa-graph` command's library: the figures of a recording ([`plot`]) and the report of
//! a run ([`report`]), shared by the binary and the end-to-end tests.

pub mod foxglove;
pub mod plot;
pub mod provenance;
pub mod report;

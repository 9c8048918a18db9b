//! The `pa-graph` command's library: the run summary (and, later, plots), shared by the
//! binary and the end-to-end tests.

pub mod foxglove;
pub mod plot;
pub mod provenance;
pub mod summary;

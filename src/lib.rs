//! The `pa-graph` command's library: the whole command line ([`Cli`], also for a user's own
//! block kinds), the figures of a recording ([`plot`]) and the report of a run ([`report`]),
//! shared by the binary and the end-to-end tests.

// the commands name this crate `pa_graph::...`, as the binary did
extern crate self as pa_graph;

#[macro_use]
mod output;
mod cli;
mod commands;
pub mod foxglove;
mod interrupt;
pub mod plot;
pub mod provenance;
pub mod report;

pub use cli::{registry, Cli};

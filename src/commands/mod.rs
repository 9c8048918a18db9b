//! The subcommands of `pa-graph`, one per file.

pub mod blocks;
pub mod check;
pub mod graph;
pub mod live;
pub mod plot;
pub mod realtime;
pub mod run;

use pa_graph_engine::diagram::{self, Override};
use pa_graph_engine::Diagram;
use std::path::Path;

/// Loads and checks `file` with the `--set` overrides, as a printable error.
pub fn load(file: &Path, set: &[String]) -> Result<Diagram, String> {
    let overrides = set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    diagram::load_file(file, &pa_graph_blocks::registry(), &overrides).map_err(|e| e.to_string())
}

//! A user's own block kind, outside the pa-graph repository's block library: `deadband`,
//! and the registry that adds it to the library's kinds ([`registry`]). `src/main.rs` is the
//! whole `pa-graph` command line with it (`pa_graph::Cli::with_registry`).

pub mod deadband;

use pa_graph_engine::Registry;

/// The library's block kinds and this crate's own (`deadband`).
pub fn registry() -> Registry {
    let mut r = pa_graph_blocks::registry();
    r.add::<deadband::Deadband>();
    r
}

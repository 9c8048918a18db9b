//! `pa-graph graph FILE`: the diagram as Graphviz DOT.

use std::path::Path;

/// Prints the DOT text of the diagram.
pub fn graph(file: &Path) -> Result<(), String> {
    let d = super::load(file, &[])?;
    out!("{}", pa_graph_engine::dot::to_dot(&d));
    Ok(())
}

//! The subcommands of `pa-graph`, one per file.

pub mod blocks;
pub mod check;
pub mod graph;
pub mod plot;
pub mod plot_topics;
pub mod run;
pub mod schema;

use pa_graph_engine::diagram::{self, Override};
use pa_graph_engine::Diagram;
use std::path::Path;

/// Loads and checks `file` with the `--set` overrides, as a printable error.
pub fn load(file: &Path, set: &[String]) -> Result<Diagram, String> {
    load_as(file, set, false)
}

/// [`load`], with every error as a report with the source line and a caret
/// (in colour on a terminal), or as JSON (`{"errors": [...]}`) if `json`.
pub fn load_as(file: &Path, set: &[String], json: bool) -> Result<Diagram, String> {
    let show = |e: diagram::DiagramError| show(&e, json);
    let overrides = set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>().map_err(show)?;
    diagram::load_file(file, &pa_graph_blocks::registry(), &overrides).map_err(show)
}

/// An error as the CLI prints it: a report with snippets (colour on a terminal), or JSON.
pub fn show(e: &diagram::DiagramError, json: bool) -> String {
    if json {
        diagram::report::to_json(e).to_string()
    } else {
        use std::io::IsTerminal;
        diagram::report::render(e, std::io::stderr().is_terminal()).trim_end().to_string()
    }
}

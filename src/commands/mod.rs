//! The subcommands of `pa-graph`, one per file.

pub mod blocks;
pub mod check;
pub mod graph;
pub mod live;
pub mod plot;
pub mod plot_topics;
pub mod realtime;
pub mod recover;
pub mod run;
pub mod schema;
pub mod sweep;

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
    let d = diagram::load_file(file, crate::registry(), &overrides).map_err(show)?;
    let text = std::fs::read_to_string(file).map_err(|e| format!("error: cannot read {}: {e}", file.display()))?;
    check_plots(&text, &file.display().to_string(), &d)?;
    Ok(d)
}

/// An error as the CLI prints it: a report with snippets (colour on a terminal), or JSON.
pub fn show(e: &diagram::DiagramError, json: bool) -> String {
    if json {
        diagram::report::to_json(e).to_string()
    } else {
        diagram::report::render(e, colour()).trim_end().to_string()
    }
}

/// Whether error reports are in colour: only when stderr is a terminal, and never when the
/// `NO_COLOR` environment variable is set to a non-empty value (<https://no-color.org>).
pub fn colour() -> bool {
    use std::io::IsTerminal;
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    !no_color && std::io::stderr().is_terminal()
}

/// Refuses, before tick 0, a `plots:` section that `pa-graph plot` would refuse after the run.
/// `text` is the diagram as loaded, `file` names it in messages.
pub fn check_plots(text: &str, file: &str, d: &Diagram) -> Result<(), String> {
    if d.plots.is_null() {
        return Ok(());
    }
    let figures = pa_graph::plot::spec::parse(text, file).map_err(|e| e.to_string())?;
    let max = pa_graph_engine::limits::MAX_NAME_LEN;
    match figures.iter().find(|f| f.file.len() > max) {
        Some(f) => Err(format!(
            "error: invalid `plots:` section in {}: figure file `{}` is {} bytes long, more than the limit of {max}",
            file,
            pa_graph_engine::limits::quote(&f.file),
            f.file.len()
        )),
        None => Ok(()),
    }
}

//! Diagrams: YAML files of blocks and wires, checked before tick 0.
//!
//! [`load_file`] reads, marks (line/column of every key), applies `--set`
//! overrides, builds every block, resolves and type-checks every wire, checks
//! that every input is connected, sorts the schedule, and compiles the
//! `metrics:` and `checks:` ([`crate::metrics`]). Every problem is a
//! [`DiagramError`] naming the file, line, block and port.
//! [`load_file_with`] also takes metrics and checks from outside the file
//! ([`Criteria`], e.g. a sweep's or the command line's).

mod build;
pub mod error;
pub mod marks;
mod metrics;
pub mod overrides;
pub mod schedule;

pub use error::{DiagramError, ErrorKind};
pub use marks::Pos;
pub use overrides::Override;

use crate::block::Block;
use crate::metrics::Metrics;
use crate::port::{InputPort, OutputPort};
use crate::registry::Registry;
use std::collections::BTreeMap;
use std::path::Path;

/// A block of a built diagram.
pub struct BlockInstance {
    /// Name in the diagram.
    pub name: String,
    /// Kind name.
    pub kind: String,
    /// Where the block is defined.
    pub pos: Pos,
    /// The block itself.
    pub block: Box<dyn Block>,
    /// Its input ports.
    pub inputs: Vec<InputPort>,
    /// Its output ports.
    pub outputs: Vec<OutputPort>,
    /// Its parameters with every default filled in (JSON), as it was built.
    pub params: serde_json::Value,
}

/// A wire from output `from = (block, port)` to input `to = (block, port)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wire {
    /// Source (block index, output index).
    pub from: (usize, usize),
    /// Destination (block index, input index).
    pub to: (usize, usize),
}

/// A recorded output port.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Probe {
    /// Block index.
    pub block: usize,
    /// Output index.
    pub port: usize,
    /// Record on ticks where `tick % every == 0`.
    pub every: u64,
}

/// A checked diagram, ready to simulate.
pub struct Diagram {
    /// Diagram name (the recording is `<name>.mcap`).
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// The file it came from.
    pub file: String,
    /// Tick rate (Hz).
    pub rate_hz: f64,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Blocks in file order.
    pub blocks: Vec<BlockInstance>,
    /// Every wire.
    pub wires: Vec<Wire>,
    /// Schedule: block indices in output-phase order.
    pub order: Vec<usize>,
    /// What to record.
    pub record: Vec<Probe>,
    /// The `plots:` section, for `pa-graph plot` (not interpreted by the engine).
    pub plots: serde_yaml::Value,
    /// The `metrics:` and `checks:`, compiled (plus any [`Criteria`] added).
    pub metrics: Metrics,
}

impl Diagram {
    /// Index of the block named `name`.
    pub fn block_index(&self, name: &str) -> Option<usize> {
        self.blocks.iter().position(|b| b.name == name)
    }

    /// The schedule as block names.
    pub fn schedule_names(&self) -> Vec<&str> {
        self.order.iter().map(|&i| self.blocks[i].name.as_str()).collect()
    }
}

/// Loads and checks the diagram in `path`.
pub fn load_file(path: &Path, registry: &Registry, overrides: &[Override]) -> Result<Diagram, DiagramError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        DiagramError::new(ErrorKind::MissingFile, &file, format!("cannot read the diagram: {e}"))
            .help("check the path; diagrams live in `diagrams/`")
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, &file, &base, registry, overrides)
}

/// Loads and checks a diagram from `text`; `file` names it in errors and
/// `base_dir` resolves relative file parameters.
pub fn load_str(
    text: &str,
    file: &str,
    base_dir: &Path,
    registry: &Registry,
    overrides: &[Override],
) -> Result<Diagram, DiagramError> {
    let marks = marks::mark(text).map_err(|e| {
        let kind = if e.path.is_some() { ErrorKind::DuplicateName } else { ErrorKind::Syntax };
        let mut err = DiagramError::new(kind, file, e.message).at(e.pos);
        if let Some(p) = e.path.as_deref().and_then(|p| p.strip_prefix("blocks/")) {
            err = err.block(p.split('/').next().unwrap_or(p));
        }
        if e.path.as_deref() == Some("blocks") {
            err = err.help("give every block its own name");
        }
        err
    })?;
    let mut root: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| {
        let pos = e.location().map(|l| Pos { line: l.line(), col: l.column() });
        let mut err = DiagramError::new(ErrorKind::Syntax, file, e.to_string());
        err.pos = pos;
        err
    })?;
    let mut overridden = BTreeMap::new();
    for o in overrides {
        o.apply(&mut root)?;
        overridden.insert(format!("blocks/{}/params/{}", o.block, o.param), o.text.clone());
    }
    let src = build::Source { file, text, marks: &marks, overridden: &overridden, base_dir };
    build::build(&src, &root, registry)
}

/// Metrics and checks from outside a diagram file, added to it as if written in
/// its `metrics:` and `checks:` (a metric of the same name replaces the file's).
#[derive(Clone, Debug, PartialEq)]
pub struct Criteria {
    /// Names the source in errors (a file, or e.g. `--metric`).
    pub origin: String,
    /// YAML text holding the sections.
    pub text: String,
    /// Path, within `text`, of the mapping that holds `metrics:` and/or `checks:`
    /// (keys joined by `/`, list items by index, e.g. `scenarios/2`; empty for the
    /// top level). Its other keys are ignored.
    pub at: String,
}

impl Criteria {
    /// Criteria at the top level of `text`.
    pub fn new(origin: impl Into<String>, text: impl Into<String>) -> Self {
        Self { origin: origin.into(), text: text.into(), at: String::new() }
    }
}

/// Like [`load_file`], then adds each of `criteria` in order.
pub fn load_file_with(
    path: &Path,
    registry: &Registry,
    overrides: &[Override],
    criteria: &[Criteria],
) -> Result<Diagram, DiagramError> {
    let mut d = load_file(path, registry, overrides)?;
    for c in criteria {
        add_criteria(&mut d, c)?;
    }
    Ok(d)
}

/// Adds the metrics and checks of `c` to a built diagram; errors are located in `c.origin`.
pub fn add_criteria(d: &mut Diagram, c: &Criteria) -> Result<(), DiagramError> {
    let file = c.origin.as_str();
    let marks = marks::mark(&c.text).map_err(|e| DiagramError::new(ErrorKind::Syntax, file, e.message).at(e.pos))?;
    let root: serde_yaml::Value = serde_yaml::from_str(&c.text).map_err(|e| {
        let mut err = DiagramError::new(ErrorKind::Syntax, file, e.to_string());
        err.pos = e.location().map(|l| Pos { line: l.line(), col: l.column() });
        err
    })?;
    let mut node = &root;
    for key in c.at.split('/').filter(|k| !k.is_empty()) {
        let next = match node {
            serde_yaml::Value::Sequence(s) => key.parse::<usize>().ok().and_then(|i| s.get(i)),
            other => other.get(key),
        };
        node = next.ok_or_else(|| {
            DiagramError::new(ErrorKind::BadMetric, file, format!("nothing at `{}` to take metrics from", c.at))
        })?;
    }
    let Some(map) = node.as_mapping() else {
        return Err(DiagramError::new(ErrorKind::BadMetric, file, "metrics and checks must sit in a mapping")
            .at(marks.value(&c.at)));
    };
    let overridden = BTreeMap::new();
    let src = build::Source { file, text: &c.text, marks: &marks, overridden: &overridden, base_dir: Path::new("") };
    metrics::read(&src, map, &c.at, &d.blocks, &mut d.metrics)
}

#[cfg(test)]
mod tests;

//! Diagrams: YAML files of blocks and wires, checked before tick 0.
//!
//! [`load_file`] reads, marks (line/column of every key), applies `--set`
//! overrides, builds every block, resolves and type-checks every wire, checks
//! that every input is connected, and sorts the schedule. Every problem is a
//! [`DiagramError`] naming the file, line, block and port.

mod build;
pub mod error;
mod hints;
pub mod marks;
pub mod overrides;
pub mod plain;
pub mod report;
pub mod schedule;
pub mod subsystem;

pub use error::{DiagramError, ErrorKind};
pub use marks::Pos;
pub use overrides::Override;

use crate::block::Block;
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
        if kind == ErrorKind::Syntax {
            err = hints::syntax(text, err);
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
    // `--set` on a subsystem use first (its params pass through), then on the flattened blocks
    let (outer, inner): (Vec<&Override>, Vec<&Override>) =
        overrides.iter().partition(|o| subsystem::is_use(&root, &o.block));
    for o in outer {
        o.apply(&mut root)?;
    }
    let mut origins = subsystem::Origins::new();
    subsystem::expand(&mut root, file, &marks, base_dir, &mut origins)?;
    for o in inner {
        o.apply(&mut root)?;
        overridden.insert(format!("blocks/{}/params/{}", o.block, o.param), o.text.clone());
    }
    let src = build::Source { file, marks: &marks, overridden: &overridden, base_dir, origins: &origins };
    build::build(&src, &root, registry)
}

#[cfg(test)]
mod tests;

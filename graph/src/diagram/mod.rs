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
mod hints;
pub mod marks;
mod metrics;
pub mod overrides;
pub mod plain;
pub mod report;
pub mod schedule;
pub mod subsystem;

pub use error::{DiagramError, ErrorKind};
pub use marks::Pos;
pub use overrides::Override;

use crate::block::Block;
use crate::input_files::{InputFiles, InputMap};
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
    /// The text of every subsystem file it loaded, by resolved path ([`subsystem::Files`]).
    pub subsystem_files: subsystem::Files,
    /// Every file its blocks read (a URDF, a recording to replay), by absolute path
    /// ([`crate::input_files`]).
    pub input_files: InputMap,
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
    let text = read_text(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, &path.display().to_string(), &base, registry, overrides)
}

/// The text of the diagram file `path`: refused if larger than
/// [`crate::limits::MAX_DIAGRAM_BYTES`] (unread), unreadable, or not UTF-8 (located).
pub fn read_text(path: &Path) -> Result<String, DiagramError> {
    let file = path.display().to_string();
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    if size > crate::limits::MAX_DIAGRAM_BYTES {
        return Err(DiagramError::new(
            ErrorKind::MissingFile,
            &file,
            format!("the diagram is {size} bytes, more than the limit of {} bytes", crate::limits::MAX_DIAGRAM_BYTES),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| {
        let help = if path.is_dir() {
            "give the diagram's YAML file, not a folder"
        } else {
            "check the path; diagrams live in `diagrams/`"
        };
        DiagramError::new(ErrorKind::MissingFile, &file, format!("cannot read the diagram: {e}")).help(help)
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let col = String::from_utf8_lossy(&good[line_start..]).chars().count() + 1;
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let byte = e.as_bytes()[good.len()];
        DiagramError::new(ErrorKind::Syntax, &file, format!("the diagram is not UTF-8 text: byte 0x{byte:02x} here"))
            .at(Pos { line, col })
            .help("save the file as UTF-8")
    })?;
    Ok(text)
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
    load_str_with(text, file, base_dir, registry, overrides, None, &InputFiles::new())
}

/// Like [`load_str`], with the subsystem files' texts taken from `files` where it holds their
/// resolved path (the others are read from disk), and the blocks' files read through `inputs`
/// (which may hold their bytes): a rerun from a recording uses the texts and bytes it
/// recorded, whatever the files hold now.
pub fn load_str_with(
    text: &str,
    file: &str,
    base_dir: &Path,
    registry: &Registry,
    overrides: &[Override],
    files: Option<&subsystem::Files>,
    inputs: &InputFiles,
) -> Result<Diagram, DiagramError> {
    load_checked(text, file, base_dir, registry, overrides, (files, inputs)).map_err(|e| blame_overrides(e, overrides))
}

/// The error with its position inside the `--set` value it is about, and no field longer than
/// [`crate::limits::MAX_MESSAGE_CHARS`] (a huge value is quoted, not echoed).
fn blame_overrides(mut e: DiagramError, overrides: &[Override]) -> DiagramError {
    if let Some(o) = overrides.iter().find(|o| e.pos.is_none() && e.file == o.label()) {
        e.pos = Some(o.locate(e.port.as_deref().unwrap_or(&o.param)));
    }
    let cut = |s: &str| crate::limits::cut(s, crate::limits::MAX_MESSAGE_CHARS);
    e.file = cut(&e.file);
    e.message = cut(&e.message);
    e.help = e.help.as_deref().map(cut);
    e.block = e.block.as_deref().map(crate::limits::quote);
    e.port = e.port.as_deref().map(crate::limits::quote);
    e
}

fn load_checked(
    text: &str,
    file: &str,
    base_dir: &Path,
    registry: &Registry,
    overrides: &[Override],
    (files, inputs): (Option<&subsystem::Files>, &InputFiles),
) -> Result<Diagram, DiagramError> {
    // A byte-order mark (editors on Windows write one) is not part of the YAML.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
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
        match pos {
            Some(p) => DiagramError::new(ErrorKind::Syntax, file, e.to_string()).at(p),
            None => unlocated_syntax(text, file, &e.to_string()),
        }
    })?;
    // The rate sets every block's dt: refuse an absurd one before any block is built.
    if let Some(rate) = root.get("rate").and_then(serde_yaml::Value::as_f64) {
        let in_limits = (crate::limits::MIN_RATE_HZ..=crate::limits::MAX_RATE_HZ).contains(&rate);
        if rate.is_finite() && rate > 0.0 && !in_limits {
            let m = crate::limits::ticks(1.0, rate).err().unwrap_or_default();
            return Err(DiagramError::new(ErrorKind::Schema, file, m).at(marks.value("rate")));
        }
    }
    let max = crate::limits::MAX_NAME_LEN;
    let names = root.get("blocks").and_then(serde_yaml::Value::as_mapping).into_iter().flat_map(|m| m.keys());
    if let Some(long) = names.filter_map(serde_yaml::Value::as_str).find(|n| n.len() > max) {
        let m = format!(
            "block name `{}` is {} bytes long, more than the limit of {max}",
            crate::limits::quote(long),
            long.len()
        );
        return Err(DiagramError::new(ErrorKind::Schema, file, m).at(marks.key(&format!("blocks/{long}"))));
    }
    let mut overridden = BTreeMap::new();
    // `--set` on a subsystem use first (its params pass through), then on the flattened blocks
    let (outer, inner): (Vec<&Override>, Vec<&Override>) =
        overrides.iter().partition(|o| subsystem::is_use(&root, &o.block));
    for o in outer {
        o.apply(&mut root)?;
    }
    let mut origins = subsystem::Origins::new();
    let mut sources = subsystem::Sources { given: files, read: subsystem::Files::new() };
    subsystem::expand(&mut root, file, &marks, base_dir, &mut origins, &mut sources)?;
    for o in inner {
        o.apply(&mut root)?;
        let label = o.label();
        let text = label.strip_prefix("--set ").unwrap_or(&label);
        if o.param == "kind" {
            overridden.insert(format!("blocks/{}/kind", o.block), text.to_string());
            continue;
        }
        for sub in o.value_paths() {
            overridden.insert(format!("blocks/{}/params/{}{sub}", o.block, o.param), text.to_string());
        }
    }
    let src = build::Source {
        file,
        text,
        marks: &marks,
        overridden: &overridden,
        base_dir,
        origins: &origins,
        files: inputs,
    };
    let mut d = build::build(&src, &root, registry)?;
    check_limits(&d, file, &marks)?;
    check_times_with(&d, d.duration_s, |name, msg| src.err(ErrorKind::BadParam, &format!("blocks/{name}"), msg))?;
    d.subsystem_files = sources.read;
    Ok(d)
}

/// Every block's [`Block::check_times`] for a run of `duration_s` (e.g. a `--duration` other than
/// the diagram's): the first refusal, naming the block. [`load_str`] checks the diagram's own
/// duration.
///
/// [`Block::check_times`]: crate::Block::check_times
pub fn check_times(d: &Diagram, duration_s: f64) -> Result<(), DiagramError> {
    check_times_with(d, duration_s, |name, msg| {
        let at = d.blocks.iter().find(|b| b.name == name).map(|b| b.pos);
        let e = DiagramError::new(ErrorKind::BadParam, &d.file, msg);
        match at {
            // a flattened subsystem block's position is in another file: none then
            Some(p) if d.subsystem_files.is_empty() => e.at(p),
            _ => e,
        }
    })
}

fn check_times_with(
    d: &Diagram,
    duration_s: f64,
    err: impl Fn(&str, String) -> DiagramError,
) -> Result<(), DiagramError> {
    // the last tick's time, as the simulation computes it (`Tick::new`)
    let ticks = (duration_s * d.rate_hz).round() as u64;
    let t_last = ticks.saturating_sub(1) as f64 * (1.0 / d.rate_hz);
    for b in &d.blocks {
        if let Err(m) = b.block.check_times(t_last) {
            return Err(err(&b.name, format!("block `{}` ({}): {m}", b.name, b.kind)).block(&b.name));
        }
    }
    Ok(())
}

/// A YAML error serde gives without a position: a second document is the usual one (a `---` or
/// `...` line after the first content), located at its marker; anything else at the start.
fn unlocated_syntax(text: &str, file: &str, message: &str) -> DiagramError {
    let content = |l: &str| !l.trim().is_empty() && !l.trim_start().starts_with('#');
    let first = text.lines().position(content).unwrap_or(0);
    let marker = text.lines().enumerate().skip(first + 1).find(|(_, l)| l.starts_with("---") || l.starts_with("..."));
    match marker {
        Some((i, _)) => {
            DiagramError::new(ErrorKind::Syntax, file, "a diagram is one YAML document, this line starts another")
                .at(Pos { line: i + 1, col: 1 })
                .help("remove the `---` or `...` line (or split the file)")
        }
        None => DiagramError::new(ErrorKind::Syntax, file, message).at(Pos { line: 1, col: 1 }),
    }
}

/// The [`crate::limits`] a built diagram must respect: ticks, name length.
fn check_limits(d: &Diagram, file: &str, marks: &marks::Marks) -> Result<(), DiagramError> {
    use crate::limits::{self, MAX_NAME_LEN};
    if let Err(m) = limits::ticks(d.duration_s, d.rate_hz) {
        let key = if (limits::MIN_RATE_HZ..=limits::MAX_RATE_HZ).contains(&d.rate_hz) { "duration" } else { "rate" };
        return Err(DiagramError::new(ErrorKind::Schema, file, m).at(marks.value(key)));
    }
    if d.name.len() > MAX_NAME_LEN {
        let m = format!("`name` is {} bytes long, more than the limit of {MAX_NAME_LEN}", d.name.len());
        return Err(DiagramError::new(ErrorKind::Schema, file, m).at(marks.value("name")));
    }
    Ok(())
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

/// What [`add_section`] reads: a `metrics:` mapping, or checks (a list, or one check).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// `NAME: {reducer: expression, ...}` entries (the body of a `metrics:` section).
    Metrics,
    /// `{metric: NAME, min: X, max: Y}`, or a list of them.
    Checks,
}

/// Adds metrics or checks written as `text` alone (e.g. a command-line option's value,
/// `origin` naming it in errors): `text` is the body of a `metrics:` section or checks.
pub fn add_section(d: &mut Diagram, origin: &str, text: &str, section: Section) -> Result<(), DiagramError> {
    let (marks, root) = parse_criteria(origin, text)?;
    let overridden = BTreeMap::new();
    let origins = subsystem::Origins::new();
    let src = build::Source {
        file: origin,
        text,
        marks: &marks,
        overridden: &overridden,
        base_dir: Path::new(""),
        origins: &origins,
        files: &InputFiles::new(),
    };
    match section {
        Section::Metrics => metrics::read_metrics(&src, &root, "", &d.blocks, &mut d.metrics),
        Section::Checks => metrics::read_checks(&src, &root, "", &mut d.metrics),
    }
}

fn parse_criteria(file: &str, text: &str) -> Result<(marks::Marks, serde_yaml::Value), DiagramError> {
    let marks = marks::mark(text).map_err(|e| DiagramError::new(ErrorKind::Syntax, file, e.message).at(e.pos))?;
    let root: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| {
        let mut err = DiagramError::new(ErrorKind::Syntax, file, e.to_string());
        err.pos = e.location().map(|l| Pos { line: l.line(), col: l.column() });
        err
    })?;
    Ok((marks, root))
}

/// Adds the metrics and checks of `c` to a built diagram; errors are located in `c.origin`.
pub fn add_criteria(d: &mut Diagram, c: &Criteria) -> Result<(), DiagramError> {
    let file = c.origin.as_str();
    let (marks, root) = parse_criteria(file, &c.text)?;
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
    let origins = subsystem::Origins::new();
    let src = build::Source {
        file,
        text: &c.text,
        marks: &marks,
        overridden: &overridden,
        base_dir: Path::new(""),
        origins: &origins,
        files: &InputFiles::new(),
    };
    metrics::read(&src, map, &c.at, &d.blocks, &mut d.metrics)
}

#[cfg(test)]
mod tests;

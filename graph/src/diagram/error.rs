//! Diagram errors: each names the file, line and column, the block and the
//! port, and says how to fix it.

use super::marks::Pos;
use std::fmt;

/// The class of a diagram error (stable, for tests and tools).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read.
    MissingFile,
    /// Not valid YAML.
    Syntax,
    /// Valid YAML, but not a diagram (missing or mistyped field, unknown top-level key...).
    Schema,
    /// Two blocks share a name (or any other duplicate key).
    DuplicateName,
    /// `kind:` names no registered block.
    UnknownKind,
    /// A parameter is unknown or its value is invalid.
    BadParam,
    /// A wire names a block that does not exist.
    UnknownBlock,
    /// A wire or record entry names a port the block does not have.
    UnknownPort,
    /// The two ends of a wire have different types or sizes.
    TypeMismatch,
    /// An input port has no source.
    Unconnected,
    /// A cycle of direct-feedthrough connections.
    AlgebraicLoop,
    /// A `--set` override is malformed or names nothing.
    BadOverride,
    /// A `metrics:` or `checks:` entry is malformed (syntax of an expression, unknown key...).
    BadMetric,
}

impl ErrorKind {
    /// Short stable name, e.g. `unknown-port`.
    pub fn code(self) -> &'static str {
        match self {
            ErrorKind::MissingFile => "missing-file",
            ErrorKind::Syntax => "syntax",
            ErrorKind::Schema => "schema",
            ErrorKind::DuplicateName => "duplicate-name",
            ErrorKind::UnknownKind => "unknown-kind",
            ErrorKind::BadParam => "bad-param",
            ErrorKind::UnknownBlock => "unknown-block",
            ErrorKind::UnknownPort => "unknown-port",
            ErrorKind::TypeMismatch => "type-mismatch",
            ErrorKind::Unconnected => "unconnected-input",
            ErrorKind::AlgebraicLoop => "algebraic-loop",
            ErrorKind::BadOverride => "bad-override",
            ErrorKind::BadMetric => "bad-metric",
        }
    }
}

/// An error found while loading or building a diagram, before tick 0.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagramError {
    /// Class of the error.
    pub kind: ErrorKind,
    /// The diagram file (or `--set ...` for a command-line override).
    pub file: String,
    /// Line and column in `file`, when known.
    pub pos: Option<Pos>,
    /// The block concerned, if any.
    pub block: Option<String>,
    /// The port (or parameter) concerned, if any.
    pub port: Option<String>,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
}

impl DiagramError {
    /// A new error of `kind` in `file`.
    pub fn new(kind: ErrorKind, file: &str, message: impl Into<String>) -> Self {
        Self { kind, file: file.to_string(), pos: None, block: None, port: None, message: message.into(), help: None }
    }

    /// Sets the position.
    pub fn at(mut self, pos: Pos) -> Self {
        self.pos = Some(pos);
        self
    }

    /// Sets the block.
    pub fn block(mut self, block: &str) -> Self {
        self.block = Some(block.to_string());
        self
    }

    /// Sets the port or parameter.
    pub fn port(mut self, port: &str) -> Self {
        self.port = Some(port.to_string());
        self
    }

    /// Sets the help text.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for DiagramError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(p) = self.pos {
            write!(f, ":{}:{}", p.line, p.col)?;
        }
        write!(f, ": error[{}]: {}", self.kind.code(), self.message)?;
        match (&self.block, &self.port) {
            (Some(b), Some(p)) => write!(f, "\n  at: block `{b}`, `{p}`")?,
            (Some(b), None) => write!(f, "\n  at: block `{b}`")?,
            _ => {}
        }
        if let Some(h) = &self.help {
            write!(f, "\n  help: {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for DiagramError {}

/// "did you mean `x`?" for the candidate closest to `name`, if close enough:
/// within a third of its length in edits (transpositions count one), or with a
/// Jaro-Winkler similarity of at least 0.8 (shared prefixes).
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let max_edits = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, f64, &str)> = None;
    for c in candidates {
        let edits = strsim::damerau_levenshtein(name, c);
        let jw = strsim::jaro_winkler(name, c);
        if edits > max_edits && jw < 0.8 {
            continue;
        }
        if best.is_none_or(|(e, j, _)| (edits, -jw) < (e, -j)) {
            best = Some((edits, jw, c));
        }
    }
    best.map(|(_, _, c)| format!("did you mean `{c}`?"))
}

/// A help line: the suggestion, if any, then the valid names.
pub fn suggest<'a>(what: &str, name: &str, candidates: impl IntoIterator<Item = &'a str> + Clone) -> String {
    let list: Vec<&str> = candidates.clone().into_iter().collect();
    let valid = if list.is_empty() {
        "none".to_string()
    } else {
        list.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
    };
    match did_you_mean(name, candidates) {
        Some(d) => format!("{d} valid {what}: {valid}"),
        None => format!("valid {what}: {valid}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestion_picks_the_closest_name() {
        assert_eq!(did_you_mean("robto", ["robot", "dmp", "kappa"]).as_deref(), Some("did you mean `robot`?"));
        assert_eq!(did_you_mean("zzz", ["robot", "dmp"]), None);
        assert_eq!(did_you_mean("scr", ["g", "src"]).as_deref(), Some("did you mean `src`?"));
        assert_eq!(did_you_mean("kk", ["k", "width"]).as_deref(), Some("did you mean `k`?"));
    }

    #[test]
    fn display_names_everything() {
        let e = DiagramError::new(ErrorKind::UnknownPort, "d.yaml", "no input `x`")
            .at(Pos { line: 3, col: 5 })
            .block("b")
            .port("x")
            .help("valid inputs: `u`");
        let s = e.to_string();
        assert!(s.starts_with("d.yaml:3:5: error[unknown-port]: no input `x`"), "{s}");
        assert!(s.contains("block `b`, `x`") && s.contains("help: valid inputs"), "{s}");
    }
}

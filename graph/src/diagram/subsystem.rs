//! Subsystems: a diagram file used as a block.
//!
//! ```yaml
//! # in the outer diagram
//! fig2:
//!   kind: subsystem
//!   file: fig2.yaml            # relative to this file
//!   params: {h: 150.0}         # the subsystem file's `params:` say which inner parameters
//!   inputs: {F_h: operator.F_h, normal: surface.normal}
//!   prefix: ""                 # prepended to inner block names (default none)
//! operator:
//!   inputs: {p: fig2.p}        # an exposed output
//! ```
//!
//! The subsystem file has `blocks:` like any diagram, plus `inputs:` (exposed
//! input name to a doc line; inner blocks read them as `in.<name>`), `outputs:`
//! (exposed name to the inner `block.port`) and `params:` (exposed name to the
//! list of inner `block.param` it sets). Before the diagram is built, each use is
//! replaced by the inner blocks (flattened, named `prefix` + inner name, so
//! recorded topics stay `/<block>/<port>` and `--set block.param=` reaches inner
//! blocks), `in.X` by the outer source and `fig2.X` by the inner source. The
//! exposed ports carry the inner ports' types and units, checked on every wire as
//! usual. Subsystems nest; errors inside one name the inner file and line, with a
//! note pointing to the outer use.

use super::error::{suggest, DiagramError, ErrorKind};
use super::marks::{mark, Marks, Pos};
use serde_yaml::{Mapping, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The `kind:` of a subsystem use.
pub const KIND: &str = "subsystem";
const USE_KEYS: [&str; 6] = ["kind", "file", "params", "inputs", "prefix", "description"];
const FILE_KEYS: [&str; 6] = ["name", "description", "inputs", "outputs", "params", "blocks"];

/// Where a flattened block was written.
#[derive(Clone, Debug)]
pub struct Origin {
    /// The subsystem file.
    pub file: String,
    /// Its marks.
    pub marks: Rc<Marks>,
    /// The block's name in that file.
    pub inner: String,
    /// Folder of that file (relative file parameters resolve against it).
    pub base_dir: PathBuf,
    /// The uses, innermost first: (file, position of the subsystem block).
    pub used_at: Vec<(String, Pos)>,
}

/// Origins of flattened blocks, by their name in the flattened diagram.
pub type Origins = BTreeMap<String, Origin>;

/// Subsystem files' texts by their path as resolved (the using file's folder joined with its
/// `file:`), e.g. `/home/me/diagrams/fig2.yaml`.
pub type Files = BTreeMap<String, String>;

/// Where subsystem files are read from, and what was read.
#[derive(Debug, Default)]
pub struct Sources<'a> {
    /// Texts to use instead of reading the file (a rerun from a recording's provenance).
    pub given: Option<&'a Files>,
    /// Every subsystem file the diagram loaded, with the text used.
    pub read: Files,
}

/// True if `root` has a block `name` of kind `subsystem`.
pub fn is_use(root: &Value, name: &str) -> bool {
    root.get("blocks").and_then(|b| b.get(name)).and_then(|b| b.get("kind")).and_then(Value::as_str) == Some(KIND)
}

struct Ctx<'a> {
    file: &'a str,
    marks: &'a Marks,
}

impl Ctx<'_> {
    fn err(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        DiagramError::new(kind, self.file, msg).at(self.marks.key(path))
    }
    fn err_value(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        DiagramError::new(kind, self.file, msg).at(self.marks.value(path))
    }
}

fn s(k: &Value) -> String {
    k.as_str().map(str::to_string).unwrap_or_else(|| serde_yaml::to_string(k).unwrap_or_default().trim().to_string())
}

/// Replaces every subsystem use in `root` (the diagram `file`, marked `marks`, in
/// `base_dir`) by its blocks; records where each flattened block came from, and in `sources`
/// the text of every subsystem file used (taken from `sources.given` when it holds the path).
pub fn expand(
    root: &mut Value,
    file: &str,
    marks: &Marks,
    base_dir: &Path,
    origins: &mut Origins,
    sources: &mut Sources,
) -> Result<(), DiagramError> {
    expand_in(root, &Ctx { file, marks }, base_dir, &mut vec![PathBuf::from(file)], origins, sources)
}

fn expand_in(
    root: &mut Value,
    cx: &Ctx,
    base_dir: &Path,
    stack: &mut Vec<PathBuf>,
    origins: &mut Origins,
    sources: &mut Sources,
) -> Result<(), DiagramError> {
    let Some(blocks) = root.get("blocks").and_then(Value::as_mapping) else { return Ok(()) };
    if !blocks.values().any(|b| b.get("kind").and_then(Value::as_str) == Some(KIND)) {
        return Ok(());
    }
    let mut out = Mapping::new();
    // `use.X` -> inner source, per use
    let mut exposed: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    let mut errs = Vec::new();
    for (k, spec) in blocks {
        let name = s(k);
        if spec.get("kind").and_then(Value::as_str) != Some(KIND) {
            insert(&mut out, &name, spec.clone(), cx, &format!("blocks/{name}"), &mut errs);
            continue;
        }
        match inline(&name, spec, cx, base_dir, stack, origins, sources) {
            Ok((inner, outs)) => {
                for (n, b) in inner {
                    insert(&mut out, &n, b, cx, &format!("blocks/{name}"), &mut errs);
                }
                exposed.insert(name, outs);
            }
            Err(e) => errs.push(e),
        }
    }
    if let Some(e) = DiagramError::collect(errs) {
        return Err(e);
    }
    // outer references to exposed outputs
    let mut errs = Vec::new();
    for (k, b) in out.iter_mut() {
        let name = s(k);
        if let Some(inputs) = b.get_mut("inputs").and_then(Value::as_mapping_mut) {
            for (port, v) in inputs.iter_mut() {
                let path = format!("blocks/{name}/inputs/{}", s(port));
                if let Err(e) = rewrite_exposed(v, &exposed, cx, &path) {
                    errs.push(e.block(&name).port(&s(port)));
                }
            }
        }
    }
    if let Some(list) = root.get_mut("record").and_then(Value::as_sequence_mut) {
        for (i, item) in list.iter_mut().enumerate() {
            let v = match item {
                Value::Mapping(m) => m.get_mut("signal"),
                v => Some(v),
            };
            if let Some(v) = v {
                if let Err(e) = rewrite_exposed(v, &exposed, cx, &format!("record/{i}")) {
                    errs.push(e);
                }
            }
        }
    }
    // a subsystem file's own outputs may be those of a subsystem it uses
    if let Some(outputs) = root.get_mut("outputs").and_then(Value::as_mapping_mut) {
        for (k, v) in outputs.iter_mut() {
            if let Err(e) = rewrite_exposed(v, &exposed, cx, &format!("outputs/{}", s(k))) {
                errs.push(e);
            }
        }
    }
    if let Some(e) = DiagramError::collect(errs) {
        return Err(e);
    }
    root["blocks"] = Value::Mapping(out);
    Ok(())
}

fn insert(out: &mut Mapping, name: &str, b: Value, cx: &Ctx, path: &str, errs: &mut Vec<DiagramError>) {
    if out.contains_key(name) {
        errs.push(
            cx.err(
                ErrorKind::DuplicateName,
                path,
                format!("two blocks are named `{name}` once subsystems are flattened"),
            )
            .block(name)
            .help("give the subsystem use a `prefix:` (e.g. `prefix: left_`) or rename one of them"),
        );
    } else {
        out.insert(Value::from(name), b);
    }
}

/// `use.X` (an exposed output) -> the inner source.
fn rewrite_exposed(
    v: &mut Value,
    exposed: &BTreeMap<String, BTreeMap<String, String>>,
    cx: &Ctx,
    path: &str,
) -> Result<(), DiagramError> {
    let Some((b, p)) = v.as_str().and_then(|t| t.split_once('.')) else { return Ok(()) };
    let Some(outs) = exposed.get(b) else { return Ok(()) };
    match outs.get(p) {
        Some(src) => {
            *v = Value::from(src.as_str());
            Ok(())
        }
        None => Err(cx
            .err_value(ErrorKind::UnknownPort, path, format!("subsystem `{b}` has no output `{p}`"))
            .help(suggest("outputs", p, outs.keys().map(String::as_str)))),
    }
}

type Inlined = (Vec<(String, Value)>, BTreeMap<String, String>);

/// The blocks of subsystem use `name` (flattened, renamed, wired) and its exposed outputs.
fn inline(
    name: &str,
    spec: &Value,
    cx: &Ctx,
    base_dir: &Path,
    stack: &mut Vec<PathBuf>,
    origins: &mut Origins,
    sources: &mut Sources,
) -> Result<Inlined, DiagramError> {
    let path = format!("blocks/{name}");
    let at_use = |kind, p: &str, msg: String| cx.err(kind, p, msg).block(name);
    let map = spec.as_mapping().cloned().unwrap_or_default();
    for k in map.keys().map(s) {
        if !USE_KEYS.contains(&k.as_str()) {
            return Err(at_use(
                ErrorKind::Schema,
                &format!("{path}/{k}"),
                format!("unknown key `{k}` in subsystem `{name}`"),
            )
            .help(suggest("keys", &k, USE_KEYS)));
        }
    }
    let Some(rel) = map.get("file").and_then(Value::as_str) else {
        return Err(at_use(ErrorKind::Schema, &path, format!("subsystem `{name}` has no `file:`"))
            .help("add `file: <diagram>.yaml`, relative to this file"));
    };
    let prefix = map.get("prefix").and_then(Value::as_str).unwrap_or("").to_string();
    let inner_path = base_dir.join(rel);
    let canon = inner_path.canonicalize().unwrap_or(inner_path.clone());
    if stack.contains(&canon) {
        return Err(at_use(
            ErrorKind::Schema,
            &format!("{path}/file"),
            format!("subsystem `{name}` uses `{rel}`, which uses itself"),
        ));
    }
    let inner_file = inner_path.display().to_string();
    let text = match sources.given.and_then(|g| g.get(&inner_file)) {
        Some(t) => t.clone(),
        None => std::fs::read_to_string(&inner_path).map_err(|e| {
            at_use(
                ErrorKind::MissingFile,
                &format!("{path}/file"),
                format!("subsystem `{name}`: cannot read `{inner_file}`: {e}"),
            )
        })?,
    };
    sources.read.insert(inner_file.clone(), text.clone());
    let text = text.trim_start_matches('\u{feff}');
    let marks = Rc::new(mark(text).map_err(|e| {
        let kind = if e.path.is_some() { ErrorKind::DuplicateName } else { ErrorKind::Syntax };
        super::hints::syntax(text, DiagramError::new(kind, &inner_file, e.message).at(e.pos))
    })?);
    let mut root: Value =
        serde_yaml::from_str(text).map_err(|e| DiagramError::new(ErrorKind::Syntax, &inner_file, e.to_string()))?;
    let icx = Ctx { file: &inner_file, marks: &marks };
    let inner_base = inner_path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut inner_origins = Origins::new();
    stack.push(canon);
    let nested = expand_in(&mut root, &icx, &inner_base, stack, &mut inner_origins, sources);
    stack.pop();
    nested?;
    let top = root.as_mapping().cloned().unwrap_or_default();
    for k in top.keys().map(s) {
        if !FILE_KEYS.contains(&k.as_str()) {
            return Err(icx
                .err(ErrorKind::Schema, &k, format!("unknown key `{k}` in a subsystem file"))
                .help(suggest("keys", &k, FILE_KEYS))
                .related(cx.file, cx.marks.key(&path), format!("used as subsystem `{name}` here")));
        }
    }
    let mut blocks = top.get("blocks").and_then(Value::as_mapping).cloned().unwrap_or_default();
    let declared: Vec<String> =
        top.get("inputs").and_then(Value::as_mapping).map(|m| m.keys().map(s).collect()).unwrap_or_default();
    // params passed through to the named inner parameters
    let targets = top.get("params").and_then(Value::as_mapping).cloned().unwrap_or_default();
    for (k, v) in map.get("params").and_then(Value::as_mapping).into_iter().flatten() {
        let k = s(k);
        let Some(list) = targets.get(k.as_str()) else {
            return Err(at_use(
                ErrorKind::BadParam,
                &format!("{path}/params/{k}"),
                format!("subsystem `{name}` has no parameter `{k}`"),
            )
            .port(&k)
            .help(suggest(
                "parameters",
                &k,
                targets.keys().map(s).collect::<Vec<_>>().iter().map(String::as_str),
            )));
        };
        let list: Vec<&str> = match list {
            Value::String(t) => vec![t.as_str()],
            Value::Sequence(l) => l.iter().filter_map(Value::as_str).collect(),
            _ => Vec::new(),
        };
        for t in list {
            let ppath = format!("params/{k}");
            let Some((b, p)) = t.split_once('.') else {
                return Err(icx.err_value(ErrorKind::Schema, &ppath, format!("`{t}` is not `block.param`")));
            };
            let Some(block) = blocks.get_mut(b).and_then(Value::as_mapping_mut) else {
                return Err(icx.err_value(
                    ErrorKind::UnknownBlock,
                    &ppath,
                    format!("parameter `{k}` sets `{t}`, but there is no block `{b}`"),
                ));
            };
            let params = block.entry(Value::from("params")).or_insert_with(|| Value::Mapping(Mapping::new()));
            if params.is_null() {
                *params = Value::Mapping(Mapping::new());
            }
            if let Some(m) = params.as_mapping_mut() {
                m.insert(Value::from(p), v.clone());
            }
        }
    }
    // exposed inputs: `in.X` -> the outer source
    let given = map.get("inputs").and_then(Value::as_mapping).cloned().unwrap_or_default();
    for k in given.keys().map(s) {
        if !declared.contains(&k) {
            return Err(at_use(
                ErrorKind::UnknownPort,
                &format!("{path}/inputs/{k}"),
                format!("subsystem `{name}` ({rel}) has no input `{k}`"),
            )
            .port(&k)
            .help(suggest("inputs", &k, declared.iter().map(String::as_str))));
        }
    }
    if let Some(missing) = declared.iter().find(|d| !given.contains_key(d.as_str())) {
        return Err(at_use(
            ErrorKind::Unconnected,
            &path,
            format!("subsystem `{name}`: input `{missing}` not connected"),
        )
        .port(missing)
        .help(format!("add `inputs: {{{missing}: <block>.<port>}}` to `{name}`")));
    }
    let inner_names: Vec<String> = blocks.keys().map(s).collect();
    let rename = |t: &str| -> Option<String> {
        let (b, p) = t.split_once('.')?;
        if b == "in" {
            return given.get(p).and_then(Value::as_str).map(str::to_string);
        }
        inner_names.contains(&b.to_string()).then(|| format!("{prefix}{b}.{p}"))
    };
    let mut result = Vec::with_capacity(blocks.len());
    for (k, mut b) in blocks {
        let inner = s(&k);
        if let Some(inputs) = b.get_mut("inputs").and_then(Value::as_mapping_mut) {
            for (port, v) in inputs.iter_mut() {
                if let Some(t) = v.as_str().map(str::to_string) {
                    if let Some(new) = rename(&t) {
                        *v = Value::from(new);
                    } else if let Some(x) = t.strip_prefix("in.") {
                        return Err(icx
                            .err_value(
                                ErrorKind::UnknownPort,
                                &format!("blocks/{inner}/inputs/{}", s(port)),
                                format!("`{t}`: the subsystem file declares no input `{x}`"),
                            )
                            .block(&inner)
                            .help(format!(
                                "declare it under the file's `inputs:`; {}",
                                suggest("inputs", x, declared.iter().map(String::as_str))
                            )));
                    }
                }
            }
        }
        let flat = format!("{prefix}{inner}");
        let use_at = (cx.file.to_string(), cx.marks.key(&path));
        let origin = match inner_origins.remove(&inner) {
            Some(mut o) => {
                o.used_at.push(use_at);
                o
            }
            None => Origin {
                file: inner_file.clone(),
                marks: marks.clone(),
                inner: inner.clone(),
                base_dir: inner_base.clone(),
                used_at: vec![use_at],
            },
        };
        origins.insert(flat.clone(), origin);
        result.push((flat, b));
    }
    let mut outs = BTreeMap::new();
    for (k, v) in top.get("outputs").and_then(Value::as_mapping).into_iter().flatten() {
        let t = v.as_str().unwrap_or_default();
        match rename(t) {
            Some(src) if !t.starts_with("in.") => {
                outs.insert(s(k), src);
            }
            _ => {
                return Err(icx
                    .err_value(
                        ErrorKind::UnknownBlock,
                        &format!("outputs/{}", s(k)),
                        format!("output `{}` is `{t}`, not an inner `block.port`", s(k)),
                    )
                    .help(suggest("blocks", t.split('.').next().unwrap_or(t), inner_names.iter().map(String::as_str))))
            }
        }
    }
    Ok((result, outs))
}

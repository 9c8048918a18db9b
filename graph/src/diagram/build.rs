//! From a marked YAML tree to a checked [`Diagram`]: blocks built, wires
//! resolved and type-checked, every input connected, the schedule sorted.

use super::error::{suggest, DiagramError, ErrorKind};
use super::marks::{Marks, Pos};
use super::plain;
use super::schedule::{schedule, Edge};
use super::subsystem::{Origin, Origins};
use super::{BlockInstance, Diagram, Probe, Wire};
use crate::block::BuildCtx;
use crate::input_files::InputFiles;
use crate::metrics::Metrics;
use crate::params::ParamError;
use crate::registry::Registry;
use serde_yaml::{Mapping, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const TOP_KEYS: [&str; 10] =
    ["name", "description", "rate", "duration", "blocks", "record", "plots", "metrics", "checks", "foxglove"];
const BLOCK_KEYS: [&str; 4] = ["kind", "params", "inputs", "description"];

/// Context of one build: the file name for errors, marks, and paths touched by `--set`.
pub(super) struct Source<'a> {
    pub file: &'a str,
    /// The text `marks` were taken from (to place errors inside expressions).
    pub text: &'a str,
    pub marks: &'a Marks,
    pub overridden: &'a BTreeMap<String, String>,
    pub base_dir: &'a Path,
    /// Where flattened subsystem blocks were written.
    pub origins: &'a Origins,
    /// Where blocks' file parameters are read from (and the log of what they read).
    pub files: &'a InputFiles,
}

impl Source<'_> {
    /// The origin of the block a `blocks/<name>/...` path is in, with the path in its file.
    fn origin(&self, path: &str) -> Option<(&Origin, String)> {
        let rest = path.strip_prefix("blocks/")?;
        let (name, tail) = rest.split_once('/').map_or((rest, ""), |(n, t)| (n, t));
        let o = self.origins.get(name)?;
        let inner = if tail.is_empty() { format!("blocks/{}", o.inner) } else { format!("blocks/{}/{tail}", o.inner) };
        Some((o, inner))
    }

    fn located(&self, kind: ErrorKind, path: &str, msg: impl Into<String>, value: bool) -> DiagramError {
        if let Some(text) = self.overridden.get(path) {
            return DiagramError::new(kind, &format!("--set {text}"), msg);
        }
        let pick = |m: &Marks, p: &str| if value { m.value(p) } else { m.key(p) };
        match self.origin(path) {
            Some((o, inner)) => {
                let mut e = DiagramError::new(kind, &o.file, msg).at(pick(&o.marks, &inner));
                for (f, pos) in &o.used_at {
                    e = e.related(f, *pos, "used as a subsystem here");
                }
                e
            }
            None => DiagramError::new(kind, self.file, msg).at(pick(self.marks, path)),
        }
    }

    pub(super) fn err(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        self.located(kind, path, msg, false)
    }

    pub(super) fn err_value(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        self.located(kind, path, msg, true)
    }

    fn pos(&self, path: &str) -> Pos {
        match self.origin(path) {
            Some((o, inner)) => o.marks.key(&inner),
            None => self.marks.key(path),
        }
    }

    /// The build context of block `name`: relative files resolve against its own file's folder.
    fn ctx_for(&self, name: &str, ctx: &BuildCtx) -> BuildCtx {
        match self.origins.get(name) {
            Some(o) => BuildCtx { dt: ctx.dt, base_dir: o.base_dir.clone(), files: ctx.files.clone() },
            None => ctx.clone(),
        }
    }
}

fn as_str_key(k: &Value) -> String {
    match k {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other).unwrap_or_default().trim().to_string(),
    }
}

fn positive_number(src: &Source, root: &Mapping, key: &str, default: Option<f64>) -> Result<f64, DiagramError> {
    let v = match root.get(key) {
        None => match default {
            Some(d) => return Ok(d),
            None => {
                return Err(src
                    .err(ErrorKind::Schema, "", format!("the diagram has no `{key}`"))
                    .help(format!("add `{key}: <number>` at the top level")))
            }
        },
        Some(v) => v,
    };
    match v.as_f64() {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(src.err_value(
            ErrorKind::Schema,
            key,
            format!("`{key}` must be a finite number > 0, got {}", as_str_key(v)),
        )),
    }
}

/// Every key of `map` not in `allowed`, as errors (with a suggestion).
fn check_keys(src: &Source, map: &Mapping, path: &str, allowed: &[&str], what: &str) -> Vec<DiagramError> {
    let mut errs = Vec::new();
    for k in map.keys() {
        let k = as_str_key(k);
        if !allowed.contains(&k.as_str()) {
            let p = if path.is_empty() { k.clone() } else { format!("{path}/{k}") };
            errs.push(src.err(ErrorKind::Schema, &p, format!("unknown key `{k}` in {what}")).help(suggest(
                "keys",
                &k,
                allowed.iter().copied(),
            )));
        }
    }
    errs
}

/// Errors sorted in file order (errors without a position, e.g. `--set`, first).
fn in_file_order(mut errs: Vec<DiagramError>) -> DiagramError {
    errs.sort_by_key(|e| e.pos.map(|p| (p.line, p.col)));
    DiagramError::collect(errs).unwrap_or_else(|| DiagramError::new(ErrorKind::Schema, "", "no error"))
}

/// Builds the diagram from its YAML tree. Independent errors are all reported
/// (the first carries the others in [`DiagramError::also`]); a block that fails
/// to build hides the errors of wires to and from it.
pub(super) fn build(src: &Source, root: &Value, registry: &Registry) -> Result<Diagram, DiagramError> {
    let Some(top) = root.as_mapping() else {
        return Err(src.err(
            ErrorKind::Schema,
            "",
            "a diagram is a YAML mapping with `name`, `rate`, `duration`, `blocks`",
        ));
    };
    let mut errs = check_keys(src, top, "", &TOP_KEYS, "the diagram");
    let name = match top.get("name") {
        Some(Value::String(s)) if !s.is_empty() && s.chars().all(|c| c.is_alphanumeric() || "_-".contains(c)) => {
            s.clone()
        }
        Some(v) => {
            errs.push(src.err_value(
                ErrorKind::Schema,
                "name",
                format!("`name` must be a word of letters, digits, `_` or `-`, got {}", as_str_key(v)),
            ));
            String::new()
        }
        None => {
            Path::new(src.file).file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "diagram".into())
        }
    };
    let mut number = |key: &str| {
        positive_number(src, top, key, None).unwrap_or_else(|e| {
            errs.push(e);
            1.0
        })
    };
    let rate_hz = number("rate");
    let duration_s = number("duration");
    let description = top.get("description").and_then(Value::as_str).map(str::to_string);
    let ctx = BuildCtx { dt: 1.0 / rate_hz, base_dir: src.base_dir.to_path_buf(), files: src.files.clone() };

    let Some(blocks_map) = top.get("blocks").and_then(Value::as_mapping) else {
        errs.push(
            src.err(ErrorKind::Schema, "blocks", "`blocks` must be a mapping of block name to block")
                .help("blocks:\n    my_gain: {kind: gain, params: {k: 2}, inputs: {u: src.y}}"),
        );
        return Err(in_file_order(errs));
    };
    let mut blocks = Vec::with_capacity(blocks_map.len());
    let mut failed = BTreeSet::new();
    let mut previous: Option<String> = None;
    for (k, spec) in blocks_map {
        let name = as_str_key(k);
        if let (true, Some(prev)) = (BLOCK_KEYS.contains(&name.as_str()), previous.as_deref()) {
            // `inputs:` (or `params:`...) dedented to block level, under the block before it
            let col = src.pos(&format!("blocks/{prev}/kind")).col;
            errs.push(
                src.err(
                    ErrorKind::Schema,
                    &format!("blocks/{name}"),
                    format!("`{name}:` is at block level, so it reads as a block named `{name}`"),
                )
                .block(prev)
                .help(format!(
                    "it belongs to block `{prev}`: indent `{name}:` to column {col}, under `{prev}:` like its `kind:`"
                )),
            );
            blocks.retain(|b: &BlockInstance| b.name != prev);
            failed.insert(prev.to_string());
            continue;
        }
        match build_block(src, registry, &src.ctx_for(&name, &ctx), &name, spec) {
            Ok(b) => blocks.push(b),
            Err(e) => {
                errs.extend(e);
                failed.insert(name.clone());
            }
        }
        previous = Some(name);
    }
    let wires = connect(src, blocks_map, &blocks, &failed, &mut errs);
    let record = record(src, top.get("record"), &blocks, &failed, &mut errs);
    if !errs.is_empty() {
        return Err(in_file_order(errs));
    }
    let edges: Vec<Edge> = wires
        .iter()
        .filter(|w| blocks[w.to.0].inputs[w.to.1].feedthrough)
        .map(|w| Edge { from: w.from.0, from_port: w.from.1, to: w.to.0, to_port: w.to.1 })
        .collect();
    let order = schedule(blocks.len(), &edges).map_err(|cycle| loop_error(src, &blocks, &cycle))?;
    let mut metrics = Metrics::default();
    super::metrics::read(src, top, "", &blocks, &mut metrics)?;
    Ok(Diagram {
        name,
        description,
        file: src.file.to_string(),
        rate_hz,
        duration_s,
        blocks,
        wires,
        order,
        record,
        plots: top.get("plots").cloned().unwrap_or(Value::Null),
        metrics,
        subsystem_files: Default::default(),
        input_files: ctx.files.log(),
    })
}

fn build_block(
    src: &Source,
    registry: &Registry,
    ctx: &BuildCtx,
    name: &str,
    spec: &Value,
) -> Result<BlockInstance, Vec<DiagramError>> {
    let path = format!("blocks/{name}");
    if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(vec![src
            .err(ErrorKind::Schema, &path, format!("block name `{name}` must be letters, digits and `_`"))
            .block(name)]);
    }
    let Some(map) = spec.as_mapping() else {
        return Err(vec![src
            .err_value(ErrorKind::Schema, &path, format!("block `{name}` must be a mapping with `kind`"))
            .block(name)
            .help("write `name: {kind: <kind>, params: {...}, inputs: {...}}` or one key per line, indented under the name")]);
    };
    let Some(kind) = map.get("kind").and_then(Value::as_str) else {
        let mut errs = vec![src
            .err(ErrorKind::Schema, &path, format!("block `{name}` has no `kind`"))
            .block(name)
            .help("add `kind: <kind>`; `pa-graph blocks` lists them")];
        errs.extend(
            check_keys(src, map, &path, &BLOCK_KEYS, &format!("block `{name}`")).into_iter().map(|e| e.block(name)),
        );
        return Err(errs);
    };
    let Some(entry) = registry.get(kind) else {
        let mut errs = vec![src
            .err_value(ErrorKind::UnknownKind, &format!("{path}/kind"), format!("unknown block kind `{kind}`"))
            .block(name)
            .help(format!("{}; `pa-graph blocks` lists every kind", suggest("kinds", kind, registry.names())))];
        errs.extend(
            check_keys(src, map, &path, &BLOCK_KEYS, &format!("block `{name}`")).into_iter().map(|e| e.block(name)),
        );
        return Err(errs);
    };
    let docs = (entry.params)();
    let params = map.get("params").cloned().unwrap_or(Value::Null);
    if !params.is_null() && !params.is_mapping() {
        return Err(vec![src
            .err_value(
                ErrorKind::BadParam,
                &format!("{path}/params"),
                format!("`params` of block `{name}` must be a mapping"),
            )
            .block(name)]);
    }
    let built = (entry.make)(&params, ctx).map_err(|e| {
        let names: Vec<&str> = docs.iter().map(|d| d.name).collect();
        let (ppath, help, message) = match &e.param {
            Some(p) => {
                let top = p.split(['.', '[']).next().unwrap_or(p);
                let help =
                    if names.contains(&top) { None } else { Some(suggest("parameters", top, names.iter().copied())) };
                let message = match docs.iter().find(|d| d.name == p.as_str()) {
                    Some(d) => ParamError::new(p, plain::serde_message(&e.message, d.ty, params.get(p.as_str()))),
                    None => e.clone(),
                };
                (format!("{path}/params/{}", p.replace(['.', '['], "/").replace(']', "")), help, message)
            }
            None => (format!("{path}/params"), None, e.clone()),
        };
        let mut err =
            src.err(ErrorKind::BadParam, &ppath, format!("block `{name}` (kind `{kind}`): {message}")).block(name);
        if let Some(p) = &e.param {
            err = err.port(p);
        }
        if let Some(h) = help {
            err = err.help(h);
        }
        err
    });
    // Keys at the wrong level: a port or parameter name written beside `kind:`.
    let (ins, outs) = match &built {
        Ok(b) => (b.inputs(), b.outputs()),
        Err(_) => (Vec::new(), Vec::new()),
    };
    let key_errs: Vec<DiagramError> = check_keys(src, map, &path, &BLOCK_KEYS, &format!("block `{name}`"))
        .into_iter()
        .zip(map.keys().map(as_str_key).filter(|k| !BLOCK_KEYS.contains(&k.as_str())))
        .map(|(e, k)| {
            let e = e.block(name);
            if ins.iter().any(|p| p.name == k) {
                e.port(&k).help(format!("`{k}` is an input of `{kind}`: indent it under `inputs:` (`inputs: {{{k}: <block>.<port>}}`)"))
            } else if docs.iter().any(|d| d.name == k) {
                e.port(&k).help(format!("`{k}` is a parameter of `{kind}`: indent it under `params:` (`params: {{{k}: ...}}`)"))
            } else if outs.iter().any(|p| p.name == k) {
                e.port(&k).help(format!("`{k}` is an output of `{kind}`: outputs are not wired here; wire them from the reading block's `inputs:` as `{name}.{k}`"))
            } else {
                e
            }
        })
        .collect();
    match built {
        Ok(block) if key_errs.is_empty() => {
            let inputs = block.inputs();
            let outputs = block.outputs();
            let params = (entry.resolve)(&params).unwrap_or(serde_json::Value::Null);
            Ok(BlockInstance {
                name: name.to_string(),
                kind: kind.to_string(),
                pos: src.pos(&path),
                block,
                inputs,
                outputs,
                params,
            })
        }
        Ok(_) => Err(key_errs),
        Err(e) => Err(std::iter::once(e).chain(key_errs).collect()),
    }
}

/// Units that may meet on a wire: equal, or one of them generic (`""`, e.g. the math blocks).
fn units_fit(from: &str, to: &str) -> bool {
    from.is_empty() || to.is_empty() || from == to
}

fn connect(
    src: &Source,
    blocks_map: &Mapping,
    blocks: &[BlockInstance],
    failed: &BTreeSet<String>,
    errs: &mut Vec<DiagramError>,
) -> Vec<Wire> {
    let index: BTreeMap<&str, usize> = blocks.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
    let mut wires = Vec::new();
    for (bi, b) in blocks.iter().enumerate() {
        let path = format!("blocks/{}/inputs", b.name);
        let inputs = blocks_map.get(b.name.as_str()).and_then(|s| s.get("inputs"));
        let mut connected = vec![false; b.inputs.len()];
        let mut skipped = false;
        if let Some(inputs) = inputs {
            let Some(map) = inputs.as_mapping() else {
                errs.push(
                    src.err_value(ErrorKind::Schema, &path, "`inputs` must map input ports to `block.port`")
                        .block(&b.name),
                );
                continue;
            };
            for (k, v) in map {
                let port = as_str_key(k);
                let ppath = format!("{path}/{port}");
                let Some(ii) = b.inputs.iter().position(|p| p.name == port) else {
                    errs.push(
                        src.err(
                            ErrorKind::UnknownPort,
                            &ppath,
                            format!("block `{}` (kind `{}`) has no input `{port}`", b.name, b.kind),
                        )
                        .block(&b.name)
                        .port(&port)
                        .help(suggest(
                            "inputs",
                            &port,
                            b.inputs.iter().map(|p| p.name.as_str()),
                        )),
                    );
                    skipped = true; // likely a misspelt input: its `not connected` twin says nothing new
                    continue;
                };
                let (from, out) = match resolve(src, &ppath, v, blocks, &index, failed) {
                    Ok(Some(r)) => r,
                    Ok(None) => {
                        skipped = true;
                        continue;
                    }
                    Err(e) => {
                        errs.push(e.block(&b.name).port(&port));
                        connected[ii] = true;
                        continue;
                    }
                };
                connected[ii] = true;
                let (o, i) = (&blocks[from].outputs[out], &b.inputs[ii]);
                if o.ty != i.ty {
                    errs.push(src
                        .err_value(
                            ErrorKind::TypeMismatch,
                            &ppath,
                            format!(
                                "input `{}.{port}` is {} ({}) but `{}.{}` is {} ({})",
                                b.name, i.ty, plain::port_type(i.ty), blocks[from].name, o.name, o.ty, plain::port_type(o.ty)
                            ),
                        )
                        .block(&b.name)
                        .port(&port)
                        .help("wire an output of the same type and size, or convert it with a block (mux, demux, gain...)"));
                    continue;
                }
                if !units_fit(o.unit, i.unit) {
                    errs.push(
                        src.err_value(
                            ErrorKind::UnitMismatch,
                            &ppath,
                            format!(
                                "input `{}.{port}` is in [{}] but `{}.{}` is in [{}]",
                                b.name, i.unit, blocks[from].name, o.name, o.unit
                            ),
                        )
                        .block(&b.name)
                        .port(&port)
                        .help(format!(
                            "wire a signal in [{}], or convert it on purpose with a `unit_convert` block: \
                             `{{kind: unit_convert, params: {{from: \"{}\", to: \"{}\", k: <{} per {}>}}}}`",
                            i.unit, o.unit, i.unit, i.unit, o.unit
                        )),
                    );
                    continue;
                }
                wires.push(Wire { from: (from, out), to: (bi, ii) });
            }
        }
        let missing: Vec<&str> =
            b.inputs.iter().zip(&connected).filter(|(_, c)| !**c).map(|(p, _)| p.name.as_str()).collect();
        if let (Some(first), false) = (missing.first(), skipped) {
            let list = missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ");
            errs.push(
                src.err(
                    ErrorKind::Unconnected,
                    &format!("blocks/{}", b.name),
                    format!("block `{}` (kind `{}`): input {list} not connected", b.name, b.kind),
                )
                .block(&b.name)
                .port(first)
                .help(format!("add `inputs: {{{first}: <block>.<port>}}`; a constant block can feed a fixed value")),
            );
        }
    }
    wires
}

/// Resolves `block.port` to (block index, output index).
fn resolve(
    src: &Source,
    path: &str,
    v: &Value,
    blocks: &[BlockInstance],
    index: &BTreeMap<&str, usize>,
    failed: &BTreeSet<String>,
) -> Result<Option<(usize, usize)>, DiagramError> {
    let Some(s) = v.as_str() else {
        return Err(src.err_value(
            ErrorKind::Schema,
            path,
            format!("a source is written `block.port`, got {}", as_str_key(v)),
        ));
    };
    let Some((bname, pname)) = s.split_once('.') else {
        return Err(src.err_value(ErrorKind::Schema, path, format!("a source is written `block.port`, got `{s}`")));
    };
    if failed.contains(bname) {
        return Ok(None);
    }
    let Some(&bi) = index.get(bname) else {
        let names = index.keys().copied().chain(failed.iter().map(String::as_str));
        return Err(src
            .err_value(ErrorKind::UnknownBlock, path, format!("no block `{bname}` (in source `{s}`)"))
            .help(suggest("blocks", bname, names)));
    };
    let b = &blocks[bi];
    match b.outputs.iter().position(|p| p.name == pname) {
        Some(oi) => Ok(Some((bi, oi))),
        None => Err(src
            .err_value(
                ErrorKind::UnknownPort,
                path,
                format!("block `{bname}` (kind `{}`) has no output `{pname}`", b.kind),
            )
            .help(suggest("outputs", pname, b.outputs.iter().map(|p| p.name.as_str())))),
    }
}

fn loop_error(src: &Source, blocks: &[BlockInstance], cycle: &[Edge]) -> DiagramError {
    let mut path = Vec::new();
    for e in cycle {
        let (f, t) = (&blocks[e.from], &blocks[e.to]);
        path.push(format!("{}.{} -> {}.{}", f.name, f.outputs[e.from_port].name, t.name, t.inputs[e.to_port].name));
    }
    let first = &blocks[cycle[0].to];
    let in_port = &first.inputs[cycle[0].to_port].name;
    src.err(ErrorKind::AlgebraicLoop, &format!("blocks/{}/inputs/{in_port}", first.name), format!("algebraic loop through direct-feedthrough inputs: {}", path.join(" => ")))
        .block(&first.name)
        .port(in_port)
        .help("break the loop with a `delay` block on one of these wires, or use a block whose input is not direct feedthrough (e.g. a plant or integrator state input)")
}

fn record(
    src: &Source,
    spec: Option<&Value>,
    blocks: &[BlockInstance],
    failed: &BTreeSet<String>,
    errs: &mut Vec<DiagramError>,
) -> Vec<Probe> {
    let mut probes: Vec<Probe> = Vec::new();
    for (i, item) in spec.and_then(Value::as_sequence).into_iter().flatten().enumerate() {
        match record_entry(src, i, item, blocks, failed) {
            Ok(p) => {
                for p in p {
                    if !probes.iter().any(|pr| pr.block == p.block && pr.port == p.port) {
                        probes.push(p);
                    }
                }
            }
            Err(e) => errs.push(e),
        }
    }
    if spec.is_some_and(|s| !s.is_sequence()) {
        errs.push(src.err_value(
            ErrorKind::Schema,
            "record",
            "`record` must be a list of `block`, `block.port` or `{signal: ..., every: N}`",
        ));
    }
    probes
}

/// The probes of record entry `i`.
fn record_entry(
    src: &Source,
    i: usize,
    item: &Value,
    blocks: &[BlockInstance],
    failed: &BTreeSet<String>,
) -> Result<Vec<Probe>, DiagramError> {
    {
        let path = format!("record/{i}");
        let (signal, every) = match item {
            Value::String(s) => (s.clone(), 1u64),
            Value::Mapping(m) => {
                if let Some(e) = check_keys(src, m, &path, &["signal", "every"], "a record entry").into_iter().next() {
                    return Err(e);
                }
                let Some(s) = m.get("signal").and_then(Value::as_str) else {
                    return Err(src.err_value(
                        ErrorKind::Schema,
                        &path,
                        "a record entry needs `signal: block` or `signal: block.port`",
                    ));
                };
                let every = match m.get("every") {
                    None => 1,
                    Some(v) => match v.as_u64() {
                        Some(n) if n > 0 => n,
                        _ => {
                            return Err(src.err_value(
                                ErrorKind::Schema,
                                &format!("{path}/every"),
                                "`every` must be a whole number >= 1",
                            ))
                        }
                    },
                };
                (s.to_string(), every)
            }
            _ => {
                return Err(src.err_value(
                    ErrorKind::Schema,
                    &path,
                    "a record entry is `block`, `block.port` or `{signal: ..., every: N}`",
                ))
            }
        };
        let (bname, pname) = match signal.split_once('.') {
            Some((b, p)) => (b, Some(p)),
            None => (signal.as_str(), None),
        };
        if failed.contains(bname) {
            return Ok(Vec::new());
        }
        let Some(bi) = blocks.iter().position(|b| b.name == bname) else {
            return Err(src
                .err_value(ErrorKind::UnknownBlock, &path, format!("record: no block `{bname}`"))
                .help(suggest("blocks", bname, blocks.iter().map(|b| b.name.as_str()))));
        };
        let b = &blocks[bi];
        let ports: Vec<usize> = match pname {
            None => (0..b.outputs.len()).collect(),
            Some(p) => match b.outputs.iter().position(|o| o.name == p) {
                Some(oi) => vec![oi],
                None => {
                    return Err(src
                        .err_value(
                            ErrorKind::UnknownPort,
                            &path,
                            format!("record: block `{bname}` (kind `{}`) has no output `{p}`", b.kind),
                        )
                        .block(bname)
                        .port(p)
                        .help(suggest("outputs", p, b.outputs.iter().map(|o| o.name.as_str()))))
                }
            },
        };
        Ok(ports.into_iter().map(|oi| Probe { block: bi, port: oi, every }).collect())
    }
}

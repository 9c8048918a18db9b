//! From a marked YAML tree to a checked [`Diagram`]: blocks built, wires
//! resolved and type-checked, every input connected, the schedule sorted.

use super::error::{suggest, DiagramError, ErrorKind};
use super::marks::{Marks, Pos};
use super::schedule::{schedule, Edge};
use super::{BlockInstance, Diagram, Probe, Wire};
use crate::block::BuildCtx;
use crate::metrics::Metrics;
use crate::registry::Registry;
use serde_yaml::{Mapping, Value};
use std::collections::BTreeMap;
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
}

impl Source<'_> {
    pub(super) fn err(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        if let Some(text) = self.overridden.get(path) {
            return DiagramError::new(kind, &format!("--set {text}"), msg);
        }
        DiagramError::new(kind, self.file, msg).at(self.marks.key(path))
    }

    pub(super) fn err_value(&self, kind: ErrorKind, path: &str, msg: impl Into<String>) -> DiagramError {
        if let Some(text) = self.overridden.get(path) {
            return DiagramError::new(kind, &format!("--set {text}"), msg);
        }
        DiagramError::new(kind, self.file, msg).at(self.marks.value(path))
    }

    fn pos(&self, path: &str) -> Pos {
        self.marks.key(path)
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

fn check_keys(src: &Source, map: &Mapping, path: &str, allowed: &[&str], what: &str) -> Result<(), DiagramError> {
    for k in map.keys() {
        let k = as_str_key(k);
        if !allowed.contains(&k.as_str()) {
            let p = if path.is_empty() { k.clone() } else { format!("{path}/{k}") };
            return Err(src.err(ErrorKind::Schema, &p, format!("unknown key `{k}` in {what}")).help(suggest(
                "keys",
                &k,
                allowed.iter().copied(),
            )));
        }
    }
    Ok(())
}

/// Builds the diagram from its YAML tree.
pub(super) fn build(src: &Source, root: &Value, registry: &Registry) -> Result<Diagram, DiagramError> {
    let Some(top) = root.as_mapping() else {
        return Err(src.err(
            ErrorKind::Schema,
            "",
            "a diagram is a YAML mapping with `name`, `rate`, `duration`, `blocks`",
        ));
    };
    check_keys(src, top, "", &TOP_KEYS, "the diagram")?;
    let name = match top.get("name") {
        Some(Value::String(s)) if !s.is_empty() && s.chars().all(|c| c.is_alphanumeric() || "_-".contains(c)) => {
            s.clone()
        }
        Some(v) => {
            return Err(src.err_value(
                ErrorKind::Schema,
                "name",
                format!("`name` must be a word of letters, digits, `_` or `-`, got {}", as_str_key(v)),
            ))
        }
        None => {
            Path::new(src.file).file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "diagram".into())
        }
    };
    let rate_hz = positive_number(src, top, "rate", None)?;
    let duration_s = positive_number(src, top, "duration", None)?;
    let description = top.get("description").and_then(Value::as_str).map(str::to_string);
    let ctx = BuildCtx { dt: 1.0 / rate_hz, base_dir: src.base_dir.to_path_buf() };

    let Some(blocks_map) = top.get("blocks").and_then(Value::as_mapping) else {
        return Err(src
            .err(ErrorKind::Schema, "blocks", "`blocks` must be a mapping of block name to block")
            .help("blocks:\n    my_gain: {kind: gain, params: {k: 2}, inputs: {u: src.y}}"));
    };
    let mut blocks = Vec::with_capacity(blocks_map.len());
    for (k, spec) in blocks_map {
        blocks.push(build_block(src, registry, &ctx, &as_str_key(k), spec)?);
    }
    let wires = connect(src, blocks_map, &blocks)?;
    let edges: Vec<Edge> = wires
        .iter()
        .filter(|w| blocks[w.to.0].inputs[w.to.1].feedthrough)
        .map(|w| Edge { from: w.from.0, from_port: w.from.1, to: w.to.0, to_port: w.to.1 })
        .collect();
    let order = schedule(blocks.len(), &edges).map_err(|cycle| loop_error(src, &blocks, &cycle))?;
    let record = record(src, top.get("record"), &blocks)?;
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
    })
}

fn build_block(
    src: &Source,
    registry: &Registry,
    ctx: &BuildCtx,
    name: &str,
    spec: &Value,
) -> Result<BlockInstance, DiagramError> {
    let path = format!("blocks/{name}");
    if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(src
            .err(ErrorKind::Schema, &path, format!("block name `{name}` must be letters, digits and `_`"))
            .block(name));
    }
    let Some(map) = spec.as_mapping() else {
        return Err(src
            .err_value(ErrorKind::Schema, &path, format!("block `{name}` must be a mapping with `kind`"))
            .block(name));
    };
    check_keys(src, map, &path, &BLOCK_KEYS, &format!("block `{name}`")).map_err(|e| e.block(name))?;
    let Some(kind) = map.get("kind").and_then(Value::as_str) else {
        return Err(src
            .err(ErrorKind::Schema, &path, format!("block `{name}` has no `kind`"))
            .block(name)
            .help("add `kind: <kind>`; `pa-graph blocks` lists them"));
    };
    let Some(entry) = registry.get(kind) else {
        return Err(src
            .err_value(ErrorKind::UnknownKind, &format!("{path}/kind"), format!("unknown block kind `{kind}`"))
            .block(name)
            .help(format!("{}; `pa-graph blocks` lists every kind", suggest("kinds", kind, registry.names()))));
    };
    let params = map.get("params").cloned().unwrap_or(Value::Null);
    if !params.is_null() && !params.is_mapping() {
        return Err(src
            .err_value(
                ErrorKind::BadParam,
                &format!("{path}/params"),
                format!("`params` of block `{name}` must be a mapping"),
            )
            .block(name));
    }
    let block = (entry.make)(&params, ctx).map_err(|e| {
        let names: Vec<&str> = (entry.params)().iter().map(|d| d.name).collect();
        let (ppath, help) = match &e.param {
            Some(p) => {
                let top = p.split(['.', '[']).next().unwrap_or(p);
                let help =
                    if names.contains(&top) { None } else { Some(suggest("parameters", top, names.iter().copied())) };
                (format!("{path}/params/{}", p.replace(['.', '['], "/").replace(']', "")), help)
            }
            None => (format!("{path}/params"), None),
        };
        let mut err = src.err(ErrorKind::BadParam, &ppath, format!("block `{name}` (kind `{kind}`): {e}")).block(name);
        if let Some(p) = &e.param {
            err = err.port(p);
        }
        if let Some(h) = help {
            err = err.help(h);
        }
        err
    })?;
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

fn connect(src: &Source, blocks_map: &Mapping, blocks: &[BlockInstance]) -> Result<Vec<Wire>, DiagramError> {
    let index: BTreeMap<&str, usize> = blocks.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
    let mut wires = Vec::new();
    for (bi, b) in blocks.iter().enumerate() {
        let path = format!("blocks/{}/inputs", b.name);
        let inputs = blocks_map.get(b.name.as_str()).and_then(|s| s.get("inputs"));
        let mut connected = vec![false; b.inputs.len()];
        if let Some(inputs) = inputs {
            let Some(map) = inputs.as_mapping() else {
                return Err(src
                    .err_value(ErrorKind::Schema, &path, "`inputs` must map input ports to `block.port`")
                    .block(&b.name));
            };
            for (k, v) in map {
                let port = as_str_key(k);
                let ppath = format!("{path}/{port}");
                let Some(ii) = b.inputs.iter().position(|p| p.name == port) else {
                    return Err(src
                        .err(
                            ErrorKind::UnknownPort,
                            &ppath,
                            format!("block `{}` (kind `{}`) has no input `{port}`", b.name, b.kind),
                        )
                        .block(&b.name)
                        .port(&port)
                        .help(suggest("inputs", &port, b.inputs.iter().map(|p| p.name.as_str()))));
                };
                let (from, out) = resolve(src, &ppath, v, blocks, &index).map_err(|e| e.block(&b.name).port(&port))?;
                let (src_ty, dst_ty) = (blocks[from].outputs[out].ty, b.inputs[ii].ty);
                if src_ty != dst_ty {
                    return Err(src
                        .err_value(
                            ErrorKind::TypeMismatch,
                            &ppath,
                            format!("input `{}.{port}` is {dst_ty} but `{}.{}` is {src_ty}", b.name, blocks[from].name, blocks[from].outputs[out].name),
                        )
                        .block(&b.name)
                        .port(&port)
                        .help("wire an output of the same type and size, or convert it with a block (mux, demux, gain...)"));
                }
                connected[ii] = true;
                wires.push(Wire { from: (from, out), to: (bi, ii) });
            }
        }
        let missing: Vec<&str> =
            b.inputs.iter().zip(&connected).filter(|(_, c)| !**c).map(|(p, _)| p.name.as_str()).collect();
        if let Some(first) = missing.first() {
            let list = missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ");
            return Err(src
                .err(
                    ErrorKind::Unconnected,
                    &format!("blocks/{}", b.name),
                    format!("block `{}` (kind `{}`): input {list} not connected", b.name, b.kind),
                )
                .block(&b.name)
                .port(first)
                .help(format!("add `inputs: {{{first}: <block>.<port>}}`; a constant block can feed a fixed value")));
        }
    }
    Ok(wires)
}

/// Resolves `block.port` to (block index, output index).
fn resolve(
    src: &Source,
    path: &str,
    v: &Value,
    blocks: &[BlockInstance],
    index: &BTreeMap<&str, usize>,
) -> Result<(usize, usize), DiagramError> {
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
    let Some(&bi) = index.get(bname) else {
        return Err(src
            .err_value(ErrorKind::UnknownBlock, path, format!("no block `{bname}` (in source `{s}`)"))
            .help(suggest("blocks", bname, index.keys().copied())));
    };
    let b = &blocks[bi];
    match b.outputs.iter().position(|p| p.name == pname) {
        Some(oi) => Ok((bi, oi)),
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
    DiagramError::new(ErrorKind::AlgebraicLoop, src.file, format!("algebraic loop through direct-feedthrough inputs: {}", path.join(" => ")))
        .at(src.pos(&format!("blocks/{}/inputs/{in_port}", first.name)))
        .block(&first.name)
        .port(in_port)
        .help("break the loop with a `delay` block on one of these wires, or use a block whose input is not direct feedthrough (e.g. a plant or integrator state input)")
}

fn record(src: &Source, spec: Option<&Value>, blocks: &[BlockInstance]) -> Result<Vec<Probe>, DiagramError> {
    let Some(spec) = spec else { return Ok(Vec::new()) };
    let Some(list) = spec.as_sequence() else {
        return Err(src.err_value(
            ErrorKind::Schema,
            "record",
            "`record` must be a list of `block`, `block.port` or `{signal: ..., every: N}`",
        ));
    };
    let mut probes: Vec<Probe> = Vec::new();
    for (i, item) in list.iter().enumerate() {
        let path = format!("record/{i}");
        let (signal, every) = match item {
            Value::String(s) => (s.clone(), 1u64),
            Value::Mapping(m) => {
                check_keys(src, m, &path, &["signal", "every"], "a record entry")?;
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
        for oi in ports {
            if !probes.iter().any(|pr| pr.block == bi && pr.port == oi) {
                probes.push(Probe { block: bi, port: oi, every });
            }
        }
    }
    Ok(probes)
}

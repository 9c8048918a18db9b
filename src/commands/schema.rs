//! `pa-graph schema`: a JSON Schema (draft-07) of the diagram format, generated
//! from the registry: every kind with its parameters (types, defaults, units,
//! docs) and its input ports, plus `kind: subsystem`.

use super::blocks::example;
use pa_graph_engine::diagram::plain;
use pa_graph_engine::registry::{KindEntry, Registry};
use serde_json::{json, Map, Value};

/// Prints the schema.
pub fn schema() -> Result<(), String> {
    let s = build(crate::registry());
    outln!("{}", serde_json::to_string_pretty(&s).map_err(|e| e.to_string())?);
    Ok(())
}

/// The JSON Schema of a parameter's Rust type (as written in `params!`).
fn param_schema(rust: &str) -> Value {
    let t = rust.replace(' ', "");
    let number = json!({"type": "number"});
    if let Some(inner) = t.strip_prefix("Option<").and_then(|s| s.strip_suffix('>')) {
        return json!({"anyOf": [param_schema(inner), {"type": "null"}]});
    }
    if let Some(rest) = t.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
        if let Some((elem, n)) = rest.split_once(';') {
            let n: u64 = n.parse().unwrap_or(0);
            return json!({"type": "array", "items": param_schema(elem), "minItems": n, "maxItems": n});
        }
    }
    match t.as_str() {
        "f64" | "f32" => number,
        "usize" | "u64" | "u32" => json!({"type": "integer", "minimum": 0}),
        "bool" => json!({"type": "boolean"}),
        "String" => json!({"type": "string"}),
        "Vec<f64>" => json!({"type": "array", "items": number}),
        "ScalarOrList" => json!({"anyOf": [number, {"type": "array", "items": number}]}),
        "ConstantValue" => json!({"anyOf": [number, {"type": "boolean"}, {"type": "array"}]}),
        _ => json!({"type": ["array", "object", "string", "number", "boolean", "null"]}),
    }
}

/// `block.port`
const SOURCE: &str = r"^[A-Za-z0-9_]+\.[A-Za-z0-9_]+$";

fn kind_schema(e: &KindEntry) -> Value {
    let mut params = Map::new();
    for p in (e.params)() {
        let mut s = param_schema(p.ty);
        let unit = if p.unit.is_empty() { String::new() } else { format!(" [{}]", p.unit) };
        let details = if p.details.is_empty() { String::new() } else { format!("\n\n{}", p.details) };
        s["description"] = json!(format!("{} ({}){unit}{details}", p.doc, plain::param_type(p.ty)));
        if let Ok(d) = serde_json::from_str::<Value>(&p.default) {
            s["default"] = d;
        }
        params.insert(p.name.to_string(), s);
    }
    let mut inputs = Map::new();
    let mut required = Vec::new();
    let mut inputs_extra = json!(false);
    match example(e) {
        Some((b, "")) => {
            for i in b.inputs() {
                let d = format!("{} ({}{}) from `block.port`", i.doc, plain::port_type(i.ty), unit(i.unit));
                inputs.insert(i.name.clone(), json!({"type": "string", "pattern": SOURCE, "description": d}));
                required.push(i.name.clone());
            }
        }
        // ports that depend on the parameters (mux, sum...): any names
        _ => inputs_extra = json!({"type": "string", "pattern": SOURCE}),
    }
    let props = json!({
        "kind": {"const": e.kind, "description": e.summary},
        "description": {"type": "string"},
        "params": {"type": ["object", "null"], "properties": params, "additionalProperties": false},
        "inputs": {"type": "object", "properties": inputs, "additionalProperties": inputs_extra},
    });
    json!({
        "type": "object",
        "description": e.summary,
        "required": ["kind"],
        "properties": props,
        "additionalProperties": false,
    })
}

fn unit(u: &str) -> String {
    if u.is_empty() {
        String::new()
    } else {
        format!(", {u}")
    }
}

/// The schema of a diagram for the kinds of `reg`.
pub fn build(reg: &Registry) -> Value {
    let mut kinds: Vec<Value> = reg.entries().map(kind_schema).collect();
    kinds.push(json!({
        "type": "object",
        "description": "another diagram file used as a block (its inner blocks are flattened in)",
        "required": ["kind", "file"],
        "properties": {
            "kind": {"const": "subsystem"},
            "file": {"type": "string", "description": "the subsystem's diagram, relative to this file"},
            "prefix": {"type": "string", "description": "prepended to the inner block names"},
            "description": {"type": "string"},
            "params": {"type": "object", "description": "the subsystem file's `params:` names"},
            "inputs": {"type": "object", "additionalProperties": {"type": "string", "pattern": SOURCE}},
        },
        "additionalProperties": false,
    }));
    let names: Vec<&str> = reg.names().into_iter().chain(["subsystem"]).collect();
    let signal = json!({"type": "string", "pattern": r"^[A-Za-z0-9_]+(\.[A-Za-z0-9_]+)?$"});
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "pa-graph diagram",
        "description": "A block diagram of pa-graph (generated by `pa-graph schema` from the block registry).",
        "type": "object",
        "properties": {
            "name": {"type": "string", "pattern": "^[A-Za-z0-9_-]+$"},
            "description": {"type": "string"},
            "rate": {"type": "number", "exclusiveMinimum": 0, "description": "tick rate [Hz]"},
            "duration": {"type": "number", "exclusiveMinimum": 0, "description": "simulated duration [s]"},
            "inputs": {"type": "object", "description": "a subsystem file's exposed inputs (name: doc)"},
            "outputs": {"type": "object", "description": "a subsystem file's exposed outputs (name: block.port)",
                        "additionalProperties": {"type": "string", "pattern": SOURCE}},
            "params": {"type": "object", "description": "a subsystem file's parameters (name: [block.param, ...])"},
            "blocks": {
                "type": "object",
                "propertyNames": {"pattern": "^[A-Za-z0-9_]+$"},
                "additionalProperties": {
                    "type": "object",
                    "required": ["kind"],
                    "properties": {"kind": {"enum": names}},
                    "oneOf": kinds,
                },
            },
            "record": {"type": "array", "items": {"anyOf": [
                signal,
                {"type": "object", "required": ["signal"], "additionalProperties": false,
                 "properties": {"signal": signal, "every": {"type": "integer", "minimum": 1}}},
            ]}},
            "plots": {"type": "array", "description": "figures for `pa-graph plot`"},
            "metrics": {"type": "object", "description": "metrics computed during the run"},
            "checks": {"type": "array", "description": "bounds on the metrics"},
            "foxglove": {"type": "object", "description": "Foxglove 3D scene: every, robot, surface, force"},
        },
        "additionalProperties": false,
    })
}

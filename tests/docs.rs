//! Docs that cannot drift: docs/fig2-wiring.md is what `pa-graph blocks --markdown` prints
//! from the registry, and every diagram of the repository validates against the JSON Schema
//! that `pa-graph schema` prints (the one a YAML language server is given).

use std::path::Path;
use std::process::Command;

fn pa_graph(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(args).output().unwrap();
    assert!(out.status.success(), "pa-graph {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn repo(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn the_port_contract_is_generated_from_the_registry() {
    let committed = std::fs::read_to_string(repo("docs/fig2-wiring.md")).unwrap();
    let generated = pa_graph(&["blocks", "--markdown"]);
    assert!(generated.contains("### `frequency_extractor`") && generated.contains("| `hold` | in |"), "{generated}");
    assert!(
        committed == generated,
        "docs/fig2-wiring.md is out of date: run `cargo run --release -- blocks --markdown > docs/fig2-wiring.md`"
    );
}

fn diagrams() -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for dir in ["diagrams", "diagrams/examples"] {
        for e in std::fs::read_dir(repo(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "yaml") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

fn yaml_as_json(text: &str) -> serde_json::Value {
    let v: serde_yaml::Value = serde_yaml::from_str(text).unwrap();
    serde_json::to_value(v).unwrap()
}

/// The schema's block entry for `kind` (its `oneOf` alternative).
fn kind_schema<'a>(schema: &'a serde_json::Value, kind: &str) -> Option<&'a serde_json::Value> {
    schema["properties"]["blocks"]["additionalProperties"]["oneOf"]
        .as_array()?
        .iter()
        .find(|k| k["properties"]["kind"]["const"] == kind)
}

/// The schema's rules that a diagram breaks, checked here without a JSON Schema library
/// (the jsonschema crate rebuilt half the workspace's dependencies): top-level keys, each
/// block's kind, keys, parameter names and JSON types, and input names.
fn violations(schema: &serde_json::Value, doc: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    let top = schema["properties"].as_object().unwrap();
    for k in doc.as_object().unwrap().keys() {
        if !top.contains_key(k) {
            out.push(format!("top-level key `{k}`"));
        }
    }
    for (name, b) in doc["blocks"].as_object().into_iter().flatten() {
        let kind = b["kind"].as_str().unwrap_or_default();
        let Some(ks) = kind_schema(schema, kind) else {
            out.push(format!("{name}: kind `{kind}`"));
            continue;
        };
        for k in b.as_object().unwrap().keys() {
            if ks["properties"].get(k).is_none() {
                out.push(format!("{name}: key `{k}`"));
            }
        }
        for (p, v) in b["params"].as_object().into_iter().flatten() {
            let Some(ps) = ks["properties"]["params"]["properties"].get(p) else {
                if kind != "subsystem" {
                    out.push(format!("{name}: parameter `{p}`"));
                }
                continue;
            };
            if !json_type_fits(ps, v) {
                out.push(format!("{name}: parameter `{p}` = {v} is not {ps}"));
            }
        }
        let inputs = &ks["properties"]["inputs"];
        for (i, v) in b["inputs"].as_object().into_iter().flatten() {
            let fixed = inputs["additionalProperties"] == false;
            if fixed && inputs["properties"].get(i).is_none() {
                out.push(format!("{name}: input `{i}`"));
            }
            if !v.as_str().is_some_and(|s| s.split_once('.').is_some_and(|(a, b)| !a.is_empty() && !b.is_empty())) {
                out.push(format!("{name}: input `{i}` = {v} is not `block.port`"));
            }
        }
    }
    out
}

/// `v` has one of the JSON types `s` allows (`type`, or any branch of `anyOf`).
fn json_type_fits(s: &serde_json::Value, v: &serde_json::Value) -> bool {
    if let Some(alts) = s["anyOf"].as_array() {
        return alts.iter().any(|a| json_type_fits(a, v));
    }
    let of = |t: &str| match t {
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        "null" => v.is_null(),
        _ => true,
    };
    match &s["type"] {
        serde_json::Value::String(t) => of(t),
        serde_json::Value::Array(ts) => ts.iter().any(|t| of(t.as_str().unwrap_or_default())),
        _ => true,
    }
}

#[test]
fn every_diagram_validates_against_the_schema() {
    let schema: serde_json::Value = serde_json::from_str(&pa_graph(&["schema"])).unwrap();
    assert_eq!(schema["$schema"], "http://json-schema.org/draft-07/schema#");
    let files = diagrams();
    assert!(files.len() >= 6, "{files:?}");
    for f in &files {
        let doc = yaml_as_json(&std::fs::read_to_string(f).unwrap());
        let v = violations(&schema, &doc);
        assert!(v.is_empty(), "{}: {v:#?}", f.display());
    }
    // and the schema rejects what `check` rejects: a misspelt parameter, an unknown kind,
    // a parameter of the wrong type, a wire that is not `block.port`, an unknown input
    for bad in [
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: gain, params: {kk: 2}, inputs: {u: g.y}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: gian}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: lowpass, params: {tau: fast}, inputs: {u: g.y}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  n: {kind: norm, inputs: {u: nodot}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  n: {kind: norm, inputs: {uu: g.y}}\n",
    ] {
        assert!(!violations(&schema, &yaml_as_json(bad)).is_empty(), "accepted: {bad}");
    }
}

//! Docs that cannot drift: docs/fig2-wiring.md is what `pa-graph blocks --markdown` prints
//! from the registry, and every diagram of the repository validates against the JSON Schema
//! that `pa-graph schema` prints (the one a YAML language server is given), checked by the
//! Python `jsonschema` package.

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

#[test]
fn every_diagram_validates_against_the_schema() {
    // a real JSON Schema validator (the Python `jsonschema` package, tests/python/validate_schema.py)
    let text = pa_graph(&["schema"]);
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(schema["$schema"], "http://json-schema.org/draft-07/schema#");
    let dir = tempfile::tempdir().unwrap();
    let schema_path = dir.path().join("pa-graph.schema.json");
    std::fs::write(&schema_path, &text).unwrap();
    let files = diagrams();
    assert!(files.len() >= 6, "{files:?}");
    // and the schema rejects what `check` rejects: a misspelt parameter, an unknown kind,
    // a parameter of the wrong type, a wire that is not `block.port`, an unknown input, an
    // unknown top-level key
    let broken = [
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: gain, params: {kk: 2}, inputs: {u: g.y}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: gian}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  g: {kind: lowpass, params: {tau: fast}, inputs: {u: g.y}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  n: {kind: norm, inputs: {u: nodot}}\n",
        "name: b\nrate: 10\nduration: 1\nblocks:\n  n: {kind: norm, inputs: {uu: g.y}}\n",
        "name: b\nrate: 10\nduration: 1\nrecrod: []\nblocks:\n  c: {kind: constant}\n",
    ];
    let mut rejected = Vec::new();
    for (i, b) in broken.iter().enumerate() {
        let p = dir.path().join(format!("broken{i}.yaml"));
        std::fs::write(&p, b).unwrap();
        rejected.push(p);
    }
    let out = Command::new("python3")
        .arg(repo("tests/python/validate_schema.py"))
        .arg(&schema_path)
        .args(&files)
        .arg("--reject")
        .args(&rejected)
        .output()
        .expect("python3 runs (scripts/test.sh installs tests/python/requirements.txt)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(stdout.lines().filter(|l| l.ends_with(": valid")).count(), files.len(), "{stdout}");
    assert_eq!(stdout.lines().filter(|l| l.contains(": rejected at")).count(), broken.len(), "{stdout}");
}

#[test]
fn the_readmes_error_report_is_what_check_prints() {
    // README, "Diagram schema": the snippet-and-caret report of a unit mismatch, as
    // `pa-graph check tests/broken/mistake_units.yaml` prints it off a terminal
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    let start = readme.find("```text\nerror[unit-mismatch]").expect("README shows a unit-mismatch report") + 8;
    let shown = &readme[start..start + readme[start..].find("```").unwrap()];
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .current_dir(repo(""))
        .args(["check", "tests/broken/mistake_units.yaml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let printed = String::from_utf8_lossy(&out.stderr);
    assert!(printed.contains("│") && printed.contains("┬"), "a snippet with a caret: {printed}");
    assert!(printed.starts_with(shown), "README:\n{shown}\nprinted:\n{printed}");
}

#[test]
fn blocks_shows_plain_types_ports_the_script_grammar_and_h() {
    // issue #13's list of `pa-graph blocks` problems, each checked on every kind
    let list = pa_graph(&["blocks"]);
    let kinds: Vec<&str> =
        list.lines().take_while(|l| !l.is_empty()).filter_map(|l| l.split_whitespace().next()).collect();
    assert!(kinds.len() >= 40 && kinds.contains(&"unit_convert"), "{kinds:?}");
    for k in &kinds {
        let text = pa_graph(&["blocks", k]);
        // plain-language types, no Rust type names
        for rust in ["ScalarOrList", "Vec<", "Option<", "RotationEntry", "ConstantValue", "[f64;"] {
            assert!(!text.contains(rust), "`blocks {k}` shows `{rust}`:\n{text}");
        }
        // every kind shows its ports (mux and demux with example parameters), but those that
        // read them from a file say so
        let ports = text.contains("\ninputs") && text.contains("\noutputs:\n");
        let from_file = text.contains("ports depend on parameters") && text.contains("\n  file ");
        assert!(ports || from_file, "`blocks {k}` has no ports:\n{text}");
    }
    let mux = pa_graph(&["blocks", "mux"]);
    assert!(mux.contains("  u0 ") && mux.contains("  y "), "{mux}");
    let demux = pa_graph(&["blocks", "demux"]);
    assert!(demux.contains("  u ") && demux.contains("  y0 "), "{demux}");
    // the operator's script grammar, not "(see the block docs)"
    let op = pa_graph(&["blocks", "operator"]);
    assert!(op.contains("{do: demonstrate, pattern: circle|figure8|ellipse") && op.contains("{do: grab"), "{op}");
    // `h`: a factor times the number of kernels, not newtons
    for k in ["periodic_dmp", "force_rbf"] {
        let t = pa_graph(&["blocks", k]);
        let h = t.lines().find(|l| l.trim_start().starts_with("h ")).unwrap_or_default();
        assert!(h.contains("10 x N") && h.contains("not newtons"), "`blocks {k}`: {h}");
    }
    // both are the blocks' own parameter docs, read from the registry (no notes in the CLI)
    let reg = pa_graph_blocks::registry();
    let param = |kind: &str, name: &str| {
        let docs = (reg.get(kind).unwrap().params)();
        docs.into_iter().find(|p| p.name == name).unwrap()
    };
    let script = param("operator", "script");
    assert!(script.details.contains("{do: grab") && op.contains(&script.details), "{}", script.details);
    for k in ["periodic_dmp", "force_rbf"] {
        let h = param(k, "h");
        assert!(h.doc.contains("10 x N") && h.doc.contains("not newtons"), "{k}: {}", h.doc);
    }
}

#[test]
fn blocks_compatible_lists_each_roles_alternative_and_not_the_others() {
    // the alternatives of the README's table, each found from the paper's kind of its role
    for (paper, alternative) in [
        ("normal_estimator", "plane_fit_normal"),
        ("frequency_extractor", "zero_crossing_frequency"),
        ("hybrid_controller", "impedance_controller"),
        ("robot", "point_mass"),
    ] {
        let listed = pa_graph(&["blocks", "--compatible", paper]);
        let kinds: Vec<&str> = listed.lines().filter_map(|l| l.split_whitespace().next()).collect();
        assert!(kinds.contains(&alternative), "`blocks --compatible {paper}`: {listed}");
        assert!(!kinds.contains(&paper), "`{paper}` listed as its own alternative: {listed}");
        // a kind of another role, with other ports, is not offered
        for other in ["gain", "periodic_dmp", "surface"] {
            assert!(!kinds.contains(&other), "`blocks --compatible {paper}` offers `{other}`: {listed}");
        }
    }
}

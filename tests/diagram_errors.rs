//! One deliberately broken diagram per error class (tests/broken/), each with the
//! expected error: class, file, line, block and port named in the message.

use pa_graph_engine::diagram::{load_file, ErrorKind, Override};
use std::path::{Path, PathBuf};
use std::process::Command;

fn broken(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken").join(name)
}

/// Loads `file`, expects an error of `kind` at `line` naming `block` and `port`,
/// with every string of `says` in the message.
fn expect(file: &str, kind: ErrorKind, line: Option<usize>, block: Option<&str>, port: Option<&str>, says: &[&str]) {
    let path = broken(file);
    let err = match load_file(&path, &pa_graph_blocks::registry(), &[]) {
        Ok(_) => panic!("{file}: expected an error"),
        Err(e) => e,
    };
    let text = err.to_string();
    assert_eq!(err.kind, kind, "{file}: {text}");
    assert!(text.starts_with(&path.display().to_string()), "{file}: the message names the file: {text}");
    if let Some(l) = line {
        assert_eq!(err.pos.map(|p| p.line), Some(l), "{file}: {text}");
        assert!(text.contains(&format!(":{l}:")), "{file}: line in the message: {text}");
    }
    assert_eq!(err.block.as_deref(), block, "{file}: {text}");
    assert_eq!(err.port.as_deref(), port, "{file}: {text}");
    for s in says {
        assert!(text.contains(s), "{file}: expected `{s}` in: {text}");
    }
    assert!(text.contains(kind.code()), "{file}: {text}");
}

#[test]
fn syntax_error() {
    expect("syntax.yaml", ErrorKind::Syntax, None, None, None, &[]);
}

#[test]
fn bad_rate_and_duration() {
    expect("zero_rate.yaml", ErrorKind::Schema, Some(2), None, None, &["`rate` must be a finite number > 0"]);
    expect("negative_duration.yaml", ErrorKind::Schema, Some(3), None, None, &["`duration`", "-2"]);
}

#[test]
fn unknown_top_level_key() {
    expect(
        "unknown_top_key.yaml",
        ErrorKind::Schema,
        Some(7),
        None,
        None,
        &["unknown key `recrod`", "did you mean `record`"],
    );
}

#[test]
fn duplicate_block_name() {
    expect("duplicate_block.yaml", ErrorKind::DuplicateName, Some(10), None, None, &["duplicate key `src`", "line 5"]);
}

#[test]
fn unknown_kind() {
    expect("unknown_kind.yaml", ErrorKind::UnknownKind, Some(8), Some("g"), None, &["`gian`", "did you mean `gain`"]);
}

#[test]
fn unknown_parameter() {
    expect(
        "unknown_param.yaml",
        ErrorKind::BadParam,
        Some(10),
        Some("g"),
        Some("kk"),
        &["did you mean `k`", "`width`"],
    );
}

#[test]
fn nan_parameter() {
    expect("nan_param.yaml", ErrorKind::BadParam, Some(10), Some("g"), Some("tau"), &["NaN"]);
}

#[test]
fn unknown_block_in_a_wire() {
    expect(
        "unknown_block.yaml",
        ErrorKind::UnknownBlock,
        Some(10),
        Some("g"),
        Some("u"),
        &["no block `scr`", "did you mean `src`"],
    );
}

#[test]
fn unknown_ports() {
    expect(
        "unknown_input.yaml",
        ErrorKind::UnknownPort,
        Some(10),
        Some("g"),
        Some("uu"),
        &["no input `uu`", "did you mean `u`"],
    );
    expect("unknown_output.yaml", ErrorKind::UnknownPort, Some(10), Some("g"), Some("u"), &["no output `out`", "`y`"]);
    expect("bad_record.yaml", ErrorKind::UnknownPort, Some(9), Some("src"), Some("nope"), &["no output `nope`"]);
}

#[test]
fn malformed_wire() {
    expect("bad_wire.yaml", ErrorKind::Schema, Some(10), Some("g"), Some("u"), &["`block.port`"]);
}

#[test]
fn type_mismatch() {
    expect("type_mismatch.yaml", ErrorKind::TypeMismatch, Some(11), Some("g"), Some("u"), &["vector[3]", "f64"]);
}

#[test]
fn unconnected_input() {
    expect("unconnected.yaml", ErrorKind::Unconnected, Some(7), Some("g"), Some("u1"), &["`u1` not connected"]);
}

#[test]
fn algebraic_loop_is_the_port_level_cycle() {
    let path = broken("algebraic_loop.yaml");
    let err = load_file(&path, &pa_graph_blocks::registry(), &[]).err().expect("an error");
    let text = err.to_string();
    assert_eq!(err.kind, ErrorKind::AlgebraicLoop, "{text}");
    assert!(text.contains("err.y -> fb.u") && text.contains("fb.y -> err.u1"), "{text}");
    assert!(text.contains("`delay` block"), "{text}");
    assert!(matches!(err.pos.map(|p| p.line), Some(10) | Some(15)), "{text}");
}

#[test]
fn missing_file() {
    let err = load_file(&broken("does_not_exist.yaml"), &pa_graph_blocks::registry(), &[]).err().expect("an error");
    assert_eq!(err.kind, ErrorKind::MissingFile);
    assert!(err.to_string().contains("does_not_exist.yaml"), "{err}");
}

#[test]
fn bad_override_names_the_command_line() {
    let o = [Override::parse("filter.tau=-1").unwrap()];
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/examples/filtered_sine.yaml");
    let err = load_file(&path, &pa_graph_blocks::registry(), &o).err().expect("an error");
    assert_eq!(err.kind, ErrorKind::BadParam);
    assert!(err.to_string().contains("--set filter.tau=-1"), "{err}");
    assert_eq!(err.port.as_deref(), Some("tau"));
}

#[test]
fn the_cli_reports_errors_without_panicking() {
    for f in ["syntax.yaml", "unknown_kind.yaml", "algebraic_loop.yaml", "does_not_exist.yaml"] {
        let out = Command::new(env!("CARGO_BIN_EXE_pa-graph")).arg("check").arg(broken(f)).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{f}: {stderr}");
        assert!(stderr.contains(f) && stderr.contains("error["), "{f}: {stderr}");
        assert!(!stderr.contains("panicked"), "{f}: {stderr}");
    }
}

/// The common mistakes: each error names what is wrong in plain words and says how to fix it.
#[test]
fn common_mistakes_get_hints() {
    expect("mistake_indent.yaml", ErrorKind::Syntax, Some(7), None, None, &["bad indentation", "column 3 (2 spaces)"]);
    expect(
        "mistake_dedent.yaml",
        ErrorKind::Schema,
        Some(9),
        Some("g"),
        None,
        &["block level", "indent `inputs:` to column 5"],
    );
    expect("mistake_portlevel.yaml", ErrorKind::Schema, Some(9), Some("g"), Some("u"), &["indent it under `inputs:`"]);
    expect(
        "mistake_scalar.yaml",
        ErrorKind::BadParam,
        Some(9),
        Some("f"),
        Some("tau"),
        &["must be a number or a list of numbers, got `fast`"],
    );
    expect(
        "mistake_units.yaml",
        ErrorKind::UnitMismatch,
        Some(12),
        Some("normal"),
        Some("F_c"),
        &["[N]", "[m]", "`unit_convert`", "from: \"m\", to: \"N\""],
    );
    expect(
        "syntax.yaml",
        ErrorKind::Syntax,
        Some(8),
        None,
        None,
        &["unclosed `{` (opened on line 7)", "7:13: this `{` is never closed"],
    );
}

#[test]
fn independent_errors_are_reported_together() {
    let err = load_file(&broken("mistake_two.yaml"), &pa_graph_blocks::registry(), &[]).err().expect("an error");
    let all: Vec<_> = err.all().map(|e| (e.kind, e.pos.map(|p| p.line))).collect();
    // the unknown kind, the unknown parameter and the missing output of `g`, in file order;
    // `h`'s wire from `g` is not blamed on `g`'s failure
    assert_eq!(all, [(ErrorKind::UnknownKind, Some(6)), (ErrorKind::BadParam, Some(9))], "{err}");
    assert!(err.to_string().ends_with("2 errors"), "{err}");
}

#[test]
fn the_cli_shows_snippets_and_json() {
    let out =
        Command::new(env!("CARGO_BIN_EXE_pa-graph")).arg("check").arg(broken("unknown_kind.yaml")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("    kind: gian") && stderr.contains("──┬─"), "the source line and a caret: {stderr}");
    assert!(!stderr.contains('\u{1b}'), "no colour off a terminal: {stderr}");
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["check", "--json"])
        .arg(broken("mistake_two.yaml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&out.stderr).expect("JSON on stderr");
    let errors = j["errors"].as_array().expect("a list");
    assert_eq!(errors.len(), 2, "{j}");
    assert_eq!((errors[0]["code"].as_str(), errors[0]["line"].as_u64()), (Some("unknown-kind"), Some(6)));
    assert_eq!((errors[1]["block"].as_str(), errors[1]["port"].as_str()), (Some("g"), Some("kk")));
}

#[test]
fn check_validates_plot_topics_before_the_run() {
    let out =
        Command::new(env!("CARGO_BIN_EXE_pa-graph")).arg("check").arg(broken("bad_plot_topic.yaml")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("reads `/src/yy`, which is not recorded") && stderr.contains("did you mean `/src/y`"),
        "{stderr}"
    );
    assert!(stderr.contains("reads `/src/y[1]`, but `/src/y` has 1 element(s)"), "{stderr}");
    assert!(stderr.contains("bad_plot_topic.yaml:11:"), "located in the file: {stderr}");
}

#[test]
fn metric_names_an_unknown_port() {
    // `check` rejects it too: the expression is resolved when the diagram is built
    expect("bad_metric.yaml", ErrorKind::UnknownPort, Some(10), None, None, &[":10:22:", "no output `yy`", "`y`"]);
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["check", broken("bad_metric.yaml").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no output `yy`"));
}

#[test]
fn the_unit_mismatchs_help_is_a_fix_that_loads() {
    // the help's `unit_convert` between the two ports: the same diagram then loads
    let text = std::fs::read_to_string(broken("mistake_units.yaml")).unwrap();
    let wire = "F_c: surface.point";
    assert!(text.contains(wire));
    let fixed = text.replace(wire, "F_c: conv.y")
        + "  conv:\n    kind: unit_convert\n    params: {from: m, to: N, k: 2000.0, type: vec3}\n    inputs: {u: surface.point}\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fixed.yaml");
    std::fs::write(&path, &fixed).unwrap();
    load_file(&path, &pa_graph_blocks::registry(), &[]).unwrap_or_else(|e| panic!("{e}\n{fixed}"));
    // and a `unit_convert` that declares the wrong unit is itself a mismatch
    std::fs::write(&path, fixed.replace("from: m,", "from: mm,")).unwrap();
    let err = load_file(&path, &pa_graph_blocks::registry(), &[]).err().expect("a unit mismatch");
    assert_eq!(err.kind, ErrorKind::UnitMismatch, "{err}");
    assert!(err.to_string().contains("is in [mm] but `surface.point` is in [m]"), "{err}");
}

//! A recording says how it was made (diagram text, `--set`s, version, parameters after
//! defaults), and `pa-graph run --from RUN.mcap` remakes it byte for byte.

use pa_graph::provenance::META_NAME;
use pa_graph_engine::record;
use std::process::Command;

fn cli(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(args).output().unwrap();
    // 3: the run ended but a check of the diagram failed (a short run does not take over)
    assert!(matches!(out.status.code(), Some(0 | 3)), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

#[test]
fn a_rerun_from_the_recording_is_byte_identical() {
    let (a, b, c) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let wipe = concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/wipe.yaml");
    let a_dir = a.path().to_str().unwrap();
    cli(&["run", wipe, "--out", a_dir, "--set", "controller.k_t=1500", "--duration", "0.5", "--json"]);
    let first = a.path().join("wipe.mcap");
    let meta = record::read_metadata(&first, META_NAME).unwrap().expect("provenance record");
    assert_eq!(meta["diagram_yaml"], std::fs::read_to_string(wipe).unwrap());
    assert_eq!(meta["set"], r#"["controller.k_t=1500"]"#);
    assert_eq!(meta["duration_s"], "0.5");
    assert_eq!(meta["version"], env!("CARGO_PKG_VERSION"));
    let blocks: serde_json::Value = serde_json::from_str(&meta["blocks"]).unwrap();
    let block = |name: &str| blocks.as_array().unwrap().iter().find(|b| b["name"] == name).unwrap().clone();
    assert_eq!(block("controller")["params"]["k_t"], 1500.0);
    assert_eq!(block("robot")["params"]["urdf"], "builtin:kuka_lwr4plus", "a default filled in");
    assert_eq!(block("dmp")["kind"], "periodic_dmp");
    // The contract's record is still there, unchanged.
    assert_eq!(record::read(&first).unwrap().meta.diagram, "wipe");

    cli(&["run", "--from", first.to_str().unwrap(), "--out", b.path().to_str().unwrap(), "--json"]);
    let again = std::fs::read(b.path().join("wipe.mcap")).unwrap();
    assert!(again == std::fs::read(&first).unwrap(), "the rerun differs from the original");

    // A further --set on top of the recorded ones makes a different run.
    let c_dir = c.path().to_str().unwrap();
    cli(&["run", "--from", first.to_str().unwrap(), "--out", c_dir, "--set", "controller.k_t=2000", "--json"]);
    let meta = record::read_metadata(&c.path().join("wipe.mcap"), META_NAME).unwrap().unwrap();
    assert_eq!(meta["set"], r#"["controller.k_t=1500","controller.k_t=2000"]"#);
}

#[test]
fn from_a_file_without_provenance_fails_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("plain.mcap");
    let meta = record::RecordMeta { diagram: "plain".into(), rate_hz: 10.0, duration_s: 1.0, plots: String::new() };
    record::Recorder::create(&f, &meta, vec![]).unwrap().finish().unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(["run", "--from", f.to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("plain.mcap") && err.contains(META_NAME), "{err}");
}

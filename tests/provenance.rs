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
    // Built from a git checkout: its commit (build.rs rebuilds when HEAD moves).
    let head = Command::new("git").args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"]).output();
    if let Some(head) = head.ok().filter(|o| o.status.success()) {
        assert_eq!(meta.get("git_commit").map(String::as_str), Some(String::from_utf8_lossy(&head.stdout).trim()));
    }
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

#[test]
fn a_rerun_uses_the_recorded_subsystem_file_even_when_it_changed_or_is_gone() {
    let (dir, a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let repo = |f: &str| std::fs::read_to_string(format!("{}/diagrams/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let (wipe, fig2) = (dir.path().join("wipe.yaml"), dir.path().join("fig2.yaml"));
    std::fs::write(&wipe, repo("wipe.yaml")).unwrap();
    let original = repo("fig2.yaml");
    std::fs::write(&fig2, &original).unwrap();
    let run = |args: &[&str], out: &std::path::Path| {
        let mut all = args.to_vec();
        all.extend(["--out", out.to_str().unwrap(), "--json"]);
        cli(&all);
        std::fs::read(out.join("wipe.mcap")).unwrap()
    };
    let first = run(&["run", wipe.to_str().unwrap(), "--duration", "0.3"], a.path());
    let recording = a.path().join("wipe.mcap");
    let meta = record::read_metadata(&recording, META_NAME).unwrap().unwrap();
    let files: std::collections::BTreeMap<String, String> = serde_json::from_str(&meta["subsystem_files"]).unwrap();
    let resolved = std::path::absolute(&fig2).unwrap().display().to_string();
    assert_eq!(files.keys().collect::<Vec<_>>(), [&resolved], "the subsystem files recorded");
    assert_eq!(files[&resolved], original, "fig2.yaml's text as loaded");

    // fig2.yaml changed: a fresh run differs, the rerun from the recording does not.
    let changed = original.replacen("joint_friction: 0.5", "joint_friction: 3.0", 1);
    assert_ne!(changed, original);
    std::fs::write(&fig2, &changed).unwrap();
    let fresh = run(&["run", wipe.to_str().unwrap(), "--duration", "0.3"], c.path());
    assert!(fresh != first, "the changed fig2.yaml does not change the run: the test cannot tell");
    let again = run(&["run", "--from", recording.to_str().unwrap()], b.path());
    assert!(again == first, "the rerun with fig2.yaml changed differs from the original");

    // fig2.yaml gone: the rerun still remakes the original.
    std::fs::remove_file(&fig2).unwrap();
    std::fs::remove_file(b.path().join("wipe.mcap")).unwrap();
    let again = run(&["run", "--from", recording.to_str().unwrap()], b.path());
    assert!(again == first, "the rerun with fig2.yaml gone differs from the original");
}

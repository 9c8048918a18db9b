//! A recording says how it was made (diagram text, `--set`s, version, parameters after
//! defaults), and `pa-graph run --from RUN.mcap` remakes it byte for byte.

use pa_graph::provenance::META_NAME;
use pa_graph_engine::record;
use std::collections::BTreeMap;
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

/// Runs `args` with `--out out --json`; the recording `out/<name>.mcap`'s bytes.
fn run_to(args: &[&str], out: &std::path::Path, name: &str) -> Vec<u8> {
    let mut all = args.to_vec();
    all.extend(["--out", out.to_str().unwrap(), "--json"]);
    cli(&all);
    std::fs::read(out.join(format!("{name}.mcap"))).unwrap()
}

/// The `input_files` field of a recording's provenance: (bytes, sha256, attachment) by path.
fn input_files(recording: &std::path::Path) -> BTreeMap<String, serde_json::Value> {
    let meta = record::read_metadata(recording, META_NAME).unwrap().unwrap();
    serde_json::from_str(&meta["input_files"]).unwrap()
}

#[test]
fn a_rerun_uses_the_recorded_user_urdf_even_when_it_changed_or_is_gone() {
    let (dir, a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let repo = |f: &str| std::fs::read_to_string(format!("{}/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    // wipe.yaml whose robot reads a user's URDF file (a copy of the built-in arm) beside it
    std::fs::write(dir.path().join("wipe.yaml"), repo("diagrams/wipe.yaml")).unwrap();
    let fig2 = repo("diagrams/fig2.yaml");
    assert!(fig2.contains("    kind: robot\n    params: {"));
    let fig2 = fig2.replacen("    kind: robot\n    params: {", "    kind: robot\n    params: {urdf: arm.urdf, ", 1);
    std::fs::write(dir.path().join("fig2.yaml"), fig2).unwrap();
    let urdf = dir.path().join("arm.urdf");
    let original = repo("robots/kuka_lwr4plus.urdf");
    std::fs::write(&urdf, &original).unwrap();
    let wipe = dir.path().join("wipe.yaml");
    let wipe = wipe.to_str().unwrap();

    let first = run_to(&["run", wipe, "--duration", "0.3"], a.path(), "wipe");
    let recording = a.path().join("wipe.mcap");
    let files = input_files(&recording);
    let key = std::path::absolute(&urdf).unwrap().display().to_string();
    assert_eq!(files.keys().collect::<Vec<_>>(), [&key], "the URDF is the one input file");
    assert_eq!(files[&key]["bytes"], original.len());
    assert_eq!(files[&key]["sha256"], pa_graph_engine::input_files::sha256_hex(original.as_bytes()));
    let attached = record::read_attachments(&recording, pa_graph::provenance::INPUT_PREFIX).unwrap();
    assert_eq!(attached.len(), 1);
    assert_eq!(files[&key]["attachment"], attached[0].name.as_str());
    assert_eq!(attached[0].data, original.as_bytes(), "the URDF's bytes are in the recording");

    // the URDF changed (a heavier first link): a fresh run differs, the rerun does not
    let heavier = original.replacen("<mass value=\"", "<mass value=\"1", 1);
    assert_ne!(heavier, original);
    std::fs::write(&urdf, &heavier).unwrap();
    let fresh = run_to(&["run", wipe, "--duration", "0.3"], c.path(), "wipe");
    assert!(fresh != first, "the changed URDF does not change the run: the test cannot tell");
    let again = run_to(&["run", "--from", recording.to_str().unwrap()], b.path(), "wipe");
    assert!(again == first, "the rerun with the URDF changed differs from the original");

    // the URDF gone: the rerun still remakes the original
    std::fs::remove_file(&urdf).unwrap();
    std::fs::remove_file(b.path().join("wipe.mcap")).unwrap();
    let again = run_to(&["run", "--from", recording.to_str().unwrap()], b.path(), "wipe");
    assert!(again == first, "the rerun with the URDF gone differs from the original");
}

#[test]
fn a_rerun_uses_the_recorded_replayed_recording_even_when_it_changed_or_is_gone() {
    let (dir, a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let sine = concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/examples/filtered_sine.yaml");
    let input = dir.path().join("filtered_sine.mcap");
    run_to(&["run", sine], dir.path(), "filtered_sine");
    let replay = dir.path().join("replay.yaml");
    std::fs::write(
        &replay,
        "name: replay\nrate: 1000\nduration: 1.0\nblocks:\n  \
         src: {kind: mcap_source, params: {file: filtered_sine.mcap, topic: /mix/y}}\n  \
         g: {kind: gain, params: {k: 2}, inputs: {u: src.y}}\nrecord:\n  - {signal: g.y, every: 1}\n",
    )
    .unwrap();
    let replay = replay.to_str().unwrap();
    let first = run_to(&["run", replay], a.path(), "replay");
    let recording = a.path().join("replay.mcap");
    let files = input_files(&recording);
    let key = std::path::absolute(&input).unwrap().display().to_string();
    assert_eq!(files.keys().collect::<Vec<_>>(), [&key], "the replayed recording is the one input file");
    let bytes = std::fs::read(&input).unwrap();
    assert_eq!(files[&key]["sha256"], pa_graph_engine::input_files::sha256_hex(&bytes));
    assert!(files[&key]["attachment"].is_string(), "{:?}", files[&key]);

    // the replayed recording remade with a larger ripple: a fresh run differs, the rerun does not
    run_to(&["run", sine, "--set", "ripple.amplitude=0.5"], dir.path(), "filtered_sine");
    let fresh = run_to(&["run", replay], c.path(), "replay");
    assert!(fresh != first, "the changed input does not change the run: the test cannot tell");
    let again = run_to(&["run", "--from", recording.to_str().unwrap()], b.path(), "replay");
    assert!(again == first, "the rerun with its input changed differs from the original");

    std::fs::remove_file(&input).unwrap();
    std::fs::remove_file(b.path().join("replay.mcap")).unwrap();
    let again = run_to(&["run", "--from", recording.to_str().unwrap()], b.path(), "replay");
    assert!(again == first, "the rerun with its input gone differs from the original");
}

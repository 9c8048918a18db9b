//! The installed binary needs no repository: a copied diagram (with the subsystem file it
//! uses, diagrams/fig2.yaml) runs from any folder (the arm's URDF is built in), and a missing
//! URDF file is named by its absolute path.

use std::process::Command;

fn cli(cwd: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pa-graph")).current_dir(cwd).args(args).output().unwrap()
}

#[test]
fn a_copied_wipe_diagram_runs_from_a_foreign_folder() {
    let dir = tempfile::tempdir().unwrap();
    let wipe = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/wipe.yaml")).unwrap();
    std::fs::write(dir.path().join("wipe.yaml"), wipe).unwrap();
    let fig2 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/fig2.yaml")).unwrap();
    std::fs::write(dir.path().join("fig2.yaml"), fig2).unwrap();
    let out = cli(dir.path(), &["run", "wipe.yaml", "--duration", "0.2", "--out", "runs"]);
    // 3: the run ended but a check of the diagram failed (0.2 s do not take over)
    assert!(matches!(out.status.code(), Some(0 | 3)), "{}", String::from_utf8_lossy(&out.stderr));
    let rec = pa_graph_engine::record::read(&dir.path().join("runs/wipe.mcap")).unwrap();
    assert_eq!(rec.series("/robot/p").unwrap().len(), 20);
    let out = cli(dir.path(), &["blocks", "robot"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("builtin:kuka_lwr4plus"));
}

#[test]
fn a_missing_urdf_file_is_named_by_its_absolute_path() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("diagrams");
    std::fs::create_dir(&sub).unwrap();
    let wipe = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/wipe.yaml")).unwrap();
    std::fs::write(sub.join("wipe.yaml"), wipe).unwrap();
    let fig2 = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/diagrams/fig2.yaml")).unwrap();
    assert!(fig2.contains("    kind: robot\n    params: {"));
    let fig2 =
        fig2.replacen("    kind: robot\n    params: {", "    kind: robot\n    params: {urdf: arms/lwr.urdf, ", 1);
    std::fs::write(sub.join("fig2.yaml"), fig2).unwrap();
    let out = cli(dir.path(), &["check", "diagrams/wipe.yaml"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let cwd = std::fs::canonicalize(dir.path()).unwrap();
    assert!(err.contains(&cwd.join("diagrams/arms/lwr.urdf").display().to_string()), "{err}");
    assert!(err.contains(&format!("relative to the diagram's folder `{}`", cwd.join("diagrams").display())), "{err}");
}

/// Copies wipe.yaml and its subsystem file fig2.yaml into `folder`.
fn copy_wipe(folder: &std::path::Path) {
    std::fs::create_dir_all(folder).unwrap();
    for f in ["wipe.yaml", "fig2.yaml"] {
        let text = std::fs::read_to_string(format!("{}/diagrams/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        std::fs::write(folder.join(f), text).unwrap();
    }
}

/// Runs `binary` (an installed copy) on `jobs/wipe.yaml` from the sibling folder `elsewhere`:
/// the subsystem file resolves against the diagram's folder, not the working folder, and the
/// robot's URDF is the built-in one.
fn run_installed(binary: &std::path::Path, root: &std::path::Path) {
    copy_wipe(&root.join("jobs"));
    let elsewhere = root.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let out = Command::new(binary)
        .current_dir(&elsewhere)
        .args(["run", "../jobs/wipe.yaml", "--duration", "0.2", "--out", "runs"])
        .output()
        .unwrap();
    // 3: the run ended but a check of the diagram failed (0.2 s do not take over)
    assert!(matches!(out.status.code(), Some(0 | 3)), "{}", String::from_utf8_lossy(&out.stderr));
    let file = elsewhere.join("runs/wipe.mcap");
    let rec = pa_graph_engine::record::read(&file).unwrap();
    assert_eq!(rec.series("/robot/p").unwrap().len(), 20);
    let meta = pa_graph_engine::record::read_metadata(&file, pa_graph::provenance::META_NAME).unwrap().unwrap();
    // the subsystem file read is the copy beside the diagram
    let files: std::collections::BTreeMap<String, String> = serde_json::from_str(&meta["subsystem_files"]).unwrap();
    let (path, text) = files.iter().next().expect("fig2.yaml recorded");
    assert!(path.ends_with("jobs/fig2.yaml"), "{path}");
    assert_eq!(text, &std::fs::read_to_string(root.join("jobs/fig2.yaml")).unwrap());
    assert!(meta["blocks"].contains("builtin:kuka_lwr4plus"));
}

/// The built binary copied out of the repository (what `cargo install` puts in `~/.cargo/bin`)
/// runs a copied wipe.yaml from a folder that is neither the repository nor the diagram's.
#[test]
fn a_binary_copied_out_of_the_repository_runs_a_copied_wipe_from_another_folder() {
    let root = tempfile::tempdir().unwrap();
    let bin = root.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let binary = bin.join("pa-graph");
    std::fs::copy(env!("CARGO_BIN_EXE_pa-graph"), &binary).unwrap();
    run_installed(&binary, root.path());
}

/// The same through a real `cargo install --path . --root <tmp>`. Ignored by default: it builds
/// the workspace again in its own target folder (minutes). Run it with
/// `cargo test --release --test portable -- --ignored`; set `PA_GRAPH_INSTALL_TARGET_DIR` to a
/// target folder to reuse (not the one `cargo test` is using).
#[test]
#[ignore = "builds the workspace again (minutes): cargo test --release --test portable -- --ignored"]
fn cargo_install_then_the_installed_binary_runs_a_copied_wipe_from_another_folder() {
    let root = tempfile::tempdir().unwrap();
    let target = std::env::var("PA_GRAPH_INSTALL_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| root.path().join("target"));
    let install = root.path().join("install");
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["install", "--locked", "--path", env!("CARGO_MANIFEST_DIR"), "--root"])
        .arg(&install)
        .arg("--target-dir")
        .arg(&target)
        .status()
        .unwrap();
    assert!(status.success(), "cargo install failed");
    run_installed(&install.join("bin/pa-graph"), root.path());
}

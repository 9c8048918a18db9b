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
    assert!(fig2.contains("    kind: robot\n"));
    let fig2 = fig2.replacen("    kind: robot\n", "    kind: robot\n    params: {urdf: arms/lwr.urdf}\n", 1);
    std::fs::write(sub.join("fig2.yaml"), fig2).unwrap();
    let out = cli(dir.path(), &["check", "diagrams/wipe.yaml"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let cwd = std::fs::canonicalize(dir.path()).unwrap();
    assert!(err.contains(&cwd.join("diagrams/arms/lwr.urdf").display().to_string()), "{err}");
    assert!(err.contains(&format!("relative to the diagram's folder `{}`", cwd.join("diagrams").display())), "{err}");
}

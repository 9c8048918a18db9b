//! The example crate's `my-pa-graph` is the whole CLI with the `deadband` kind added: it
//! lists, checks, runs and describes a diagram that uses it.

use std::path::Path;
use std::process::{Command, Output};

fn my_pa_graph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_my-pa-graph")).args(args).output().unwrap()
}

fn diagram() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("diagram.yaml").display().to_string()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn the_own_kind_is_listed_described_and_in_the_schema() {
    let list = my_pa_graph(&["blocks"]);
    assert!(list.status.success());
    let list = text(&list);
    assert!(list.contains("deadband") && list.contains("hybrid_controller"), "{list}");
    let one = text(&my_pa_graph(&["blocks", "deadband"]));
    assert!(one.contains("width") && one.contains("dead zone"), "{one}");
    let schema = text(&my_pa_graph(&["schema"]));
    assert!(schema.contains("\"deadband\""), "the schema has no deadband");
}

#[test]
fn a_diagram_with_the_own_kind_checks_and_runs() {
    let out = tempfile_dir();
    let check = my_pa_graph(&["check", &diagram()]);
    assert!(check.status.success(), "{}", text(&check));
    let run = my_pa_graph(&["run", &diagram(), "--out", &out, "--json"]);
    assert!(run.status.success(), "{}", text(&run));
    let report = String::from_utf8_lossy(&run.stdout).to_string();
    // a 1 Hz unit sine through a 0.5 dead zone peaks at 0.5 (to the sampling)
    let v: serde_json::Value = serde_json::from_str(&report).unwrap();
    let peak = v["metrics"]["zone_max"].as_f64().unwrap_or_else(|| panic!("{report}"));
    assert!((peak - 0.5).abs() < 1e-4, "{report}");
    assert!(Path::new(&out).join("deadband_sine.mcap").exists());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_misspelt_parameter_of_the_own_kind_is_located() {
    let dir = tempfile_dir();
    let bad = Path::new(&dir).join("bad.yaml");
    std::fs::write(&bad, std::fs::read_to_string(diagram()).unwrap().replace("width: 0.5", "widht: 0.5")).unwrap();
    let check = my_pa_graph(&["check", bad.to_str().unwrap()]);
    assert!(!check.status.success());
    let msg = text(&check);
    assert!(msg.contains("widht") && msg.contains("zone"), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A fresh folder under the target directory (no tempfile dependency for this crate).
fn tempfile_dir() -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d =
        std::env::temp_dir().join(format!("my-pa-graph-{}-{}", std::process::id(), N.fetch_add(1, Ordering::SeqCst)));
    std::fs::create_dir_all(&d).unwrap();
    d.display().to_string()
}

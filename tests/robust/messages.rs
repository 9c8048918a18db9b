//! Defect 6: every error located, long values cut, BOM accepted, invalid UTF-8 located, `plot`
//! telling its bad inputs apart.

use super::cli::{pa_graph, s, stderr};
use pa_graph_engine::diagram::{load_str, Override};
use std::path::Path;

fn pi_loop_text() -> String {
    std::fs::read_to_string(crate::common::repo("diagrams/examples/pi_loop.yaml")).unwrap()
}

fn check_file(dir: &Path, bytes: &[u8]) -> (Option<i32>, String, String) {
    let path = dir.join("d.yaml");
    std::fs::write(&path, bytes).unwrap();
    let out = pa_graph(&["check", s(&path)]);
    (out.status.code(), String::from_utf8_lossy(&out.stdout).into_owned(), stderr(&out))
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(pi_loop_text().bytes());
    let (code, out, err) = check_file(dir.path(), &bytes);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains(": ok (8 blocks"), "{out}");
}

#[test]
fn invalid_utf8_is_located() {
    let dir = tempfile::tempdir().unwrap();
    let mut raw = pi_loop_text().replacen("kind: step", "kind: st#p", 1).into_bytes();
    let at = raw.windows(4).position(|w| w == b"st#p").unwrap() + 2;
    raw[at] = 0xff; // line 10, column 13
    let (code, _, err) = check_file(dir.path(), &raw);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("d.yaml:10:13: error[syntax]: the diagram is not UTF-8 text: byte 0xff"), "{err}");
}

#[test]
fn errors_inside_nested_set_values_point_into_the_value() {
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    for (set, at) in [
        ("robot.q0=[0, 0.5, x, -1, 0, 1, 0]", ":1:19: error[bad-param]"),
        ("surface.schedule=[{t: 0, angle: foo}]", ":1:20: error[bad-param]"),
        ("robot.substeps=0", ":1:16: error[bad-param]"),
    ] {
        let out = pa_graph(&["check", s(&wipe), "--set", set]);
        let err = stderr(&out);
        assert!(err.starts_with(&format!("--set {set}{at}")), "{set}: {err}");
    }
}

#[test]
fn huge_values_are_cut_to_a_short_prefix() {
    // In a file (10 M characters) and in a `--set` value (in process: too long for argv).
    let dir = tempfile::tempdir().unwrap();
    let huge = "a".repeat(10_000_000);
    let text = pi_loop_text().replacen("name: pi_loop", &format!("name: [{huge}]"), 1);
    let (code, _, err) = check_file(dir.path(), text.as_bytes());
    assert_eq!(code, Some(1));
    assert!(err.len() < 2500 && err.contains("d.yaml:1:"), "{} bytes: {}", err.len(), &err[..err.len().min(2000)]);
    let reg = pa_graph_blocks::registry();
    for set in [format!("ref.at={huge}"), format!("ref.at=[{huge}"), format!("{huge}.at=1"), format!("ref.{huge}=1")] {
        let e = match Override::parse(&set) {
            Err(e) => e,
            Ok(o) => load_str(&pi_loop_text(), "pi_loop.yaml", Path::new("."), &reg, &[o]).err().unwrap(),
        };
        let shown = e.to_string();
        assert!(shown.len() < 2500, "{} bytes", shown.len());
        assert!(shown.contains("characters"), "the cut is said: {shown}");
    }
}

#[test]
fn plot_tells_its_bad_inputs_apart() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    std::fs::write(d.join("text.mcap"), b"name: not a recording\n").unwrap();
    let mut magic = b"\x89MCAP0\r\n".to_vec();
    magic.extend([0u8; 100]);
    std::fs::write(d.join("cut.mcap"), &magic).unwrap();
    for (file, needle) in [
        (d.join("missing.mcap"), "does not exist"),
        (d.to_path_buf(), "is a folder, not a recording"),
        (d.join("empty.mcap"), "is empty (0 bytes)"),
        ("/dev/null".into(), "is empty (0 bytes)"),
        (d.join("text.mcap"), "is not an MCAP recording"),
        (d.join("cut.mcap"), "is truncated"),
    ] {
        let out = pa_graph(&["plot", s(&file)]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{file:?}: {err}");
        assert!(err.contains(needle), "{file:?}: {err}");
        if needle == "is truncated" {
            assert!(err.contains("pa-graph recover"), "{err}");
        }
    }
}

#[test]
fn a_negative_duration_gets_a_clear_message() {
    let out = pa_graph(&["run", s(&crate::common::repo("diagrams/examples/pi_loop.yaml")), "--duration", "-1"]);
    let err = stderr(&out);
    assert!(err.contains("--duration must be a finite number of seconds > 0, got -1"), "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
}

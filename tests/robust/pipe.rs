//! Defect 2: a closed pipe ends the command quietly (exit 141), never a panic.

use super::cli::{command, s};
use std::process::Stdio;

/// Runs `pa-graph args` with stdout read by nobody (the read end closed at once).
fn closed_stdout(args: &[&str]) -> (Option<i32>, String) {
    let mut child = command().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take()); // the reader goes away, like `| head -0`
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn check_blocks_graph_end_quietly_on_a_closed_pipe() {
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    for args in [vec!["check", s(&wipe)], vec!["blocks"], vec!["blocks", "robot"], vec!["graph", s(&wipe)]] {
        for _ in 0..5 {
            let (code, err) = closed_stdout(&args);
            assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
            assert!(code == Some(141) || code == Some(0), "{args:?}: exit {code:?}: {err}");
        }
    }
}

#[test]
fn run_and_plot_end_quietly_on_a_closed_pipe() {
    let dir = tempfile::tempdir().unwrap();
    let (wipe, out) = (crate::common::repo("diagrams/wipe.yaml"), dir.path().join("runs"));
    let figures = dir.path().join("figures");
    for args in [
        vec!["run", s(&wipe), "--duration", "0.3", "--out", s(&out)],
        vec!["plot", s(&out.join("wipe.mcap")), "--out", s(&figures)],
    ] {
        for _ in 0..3 {
            let (code, err) = closed_stdout(&args);
            assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
            // run: 141 (or 3, a check of the short run failing, if it printed nothing yet)
            assert!(matches!(code, Some(141 | 0 | 3)), "{args:?}: exit {code:?}: {err}");
        }
    }
    assert!(figures.join("fig4.png").exists(), "plot drew nothing");
}

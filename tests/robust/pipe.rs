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

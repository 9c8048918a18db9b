//! Running the binary and reading its files back with the official `mcap` Python reader.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `pa-graph args` to the end.
pub fn pa_graph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(args).output().expect("pa-graph runs")
}

/// `pa-graph` as a command to spawn.
pub fn command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pa-graph"))
}

/// Stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `tests/python/check_mcap.py file`: (passed, its output).
pub fn python_check(file: &Path) -> (bool, String) {
    let out = Command::new("python3")
        .arg(crate::common::repo("tests/python/check_mcap.py"))
        .arg(file)
        .output()
        .expect("python3 runs (scripts/test.sh installs the Python requirements)");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_ne!(out.status.code(), Some(2), "check_mcap.py could not run or open the file: {text}");
    (out.status.success(), text)
}

/// The path as `&str`.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

//! Defect 1: SIGINT and SIGTERM finalise the recording; after SIGKILL `recover` rebuilds it.

use super::cli::{command, python_check, s};
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Starts `pa-graph run diagrams/wipe.yaml --out dir` and waits until the recording has its
/// first complete chunk (a simulated second) on disk.
fn start_wipe(dir: &Path) -> Child {
    let child = command()
        .args(["run", s(&crate::common::repo("diagrams/wipe.yaml")), "--out", s(dir)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let file = dir.join("wipe.mcap");
    let start = Instant::now();
    while std::fs::metadata(&file).map_or(0, |m| m.len()) < 100_000 {
        assert!(start.elapsed() < Duration::from_secs(120), "no chunk written within 120 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

fn send(child: &Child, signal: &str) {
    let ok = Command::new("kill").args(["-s", signal, &child.id().to_string()]).status().unwrap().success();
    assert!(ok, "kill -s {signal}");
}

fn interrupted_run_is_finalised(signal: &str, code: i32) {
    let dir = tempfile::tempdir().unwrap();
    let child = start_wipe(dir.path());
    send(&child, signal);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(err.contains(&format!("interrupted by {signal}")) && err.contains("at t = "), "{err}");
    let (ok, text) = python_check(&dir.path().join("wipe.mcap"));
    assert!(ok, "the interrupted recording does not pass check_mcap.py: {text}");
    // It stopped before the end (125 s) and kept what it had simulated.
    let rec = pa_graph_engine::record::read(&dir.path().join("wipe.mcap")).unwrap();
    let t_end = rec.series("/kappa/kappa").unwrap().times.last().copied().unwrap();
    assert!((1.0..125.0).contains(&t_end), "last message at {t_end} s");
}

#[test]
fn sigint_stops_at_a_tick_and_finalises_the_recording() {
    interrupted_run_is_finalised("SIGINT", 130);
}

#[test]
fn sigterm_stops_at_a_tick_and_finalises_the_recording() {
    interrupted_run_is_finalised("SIGTERM", 143);
}

#[test]
fn after_sigkill_recover_rebuilds_all_but_the_last_second() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = start_wipe(dir.path());
    std::thread::sleep(Duration::from_millis(300));
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9));
    let broken = dir.path().join("wipe.mcap");
    let on_disk = std::fs::metadata(&broken).unwrap().len();
    let fixed = dir.path().join("fixed.mcap");
    let out = command().args(["recover", s(&broken), s(&fixed)]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (ok, text) = python_check(&fixed);
    assert!(ok, "the recovered recording does not pass check_mcap.py: {text}");
    let rec = pa_graph_engine::record::read(&fixed).unwrap();
    let kappa = rec.series("/kappa/kappa").unwrap();
    // Every tick from 0 on, without a gap, up to at least the first full second.
    assert_eq!(kappa.times_ns[0], 0);
    let step = kappa.times_ns[1];
    assert!(kappa.times_ns.windows(2).all(|w| w[1] - w[0] == step), "gap in the recovered ticks");
    assert!(kappa.times.last().copied().unwrap() >= 0.999, "recovered {} s of {on_disk} bytes", kappa.len());
    assert_eq!(rec.meta.diagram, "wipe");
}

#[test]
fn recover_refuses_a_file_that_is_not_mcap() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, "not a recording").unwrap();
    let out = command().args(["recover", s(&junk), s(&dir.path().join("f.mcap"))]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an MCAP file"));
}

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

/// Starts a wipe run whose every 100-tick batch takes a long time (the most sub-steps the
/// robot allows), and waits until its recording exists: the handlers are installed by then.
fn start_slow_wipe(dir: &Path) -> Child {
    let child = command()
        .args(["run", s(&crate::common::repo("diagrams/wipe.yaml")), "--out", s(dir)])
        .args(["--set", &format!("robot.substeps={}", pa_graph_engine::limits::MAX_SUBSTEPS)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir.join("wipe.mcap").exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "no recording created within 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    // Into the first batch, early: it starts as the file is created and takes about 340 ms
    // here (wipe.yaml at the most sub-steps, 2-core VM). Signalled 200 ms in, only 140 ms of it
    // were left, under the premise's 150 ms, once the plant got faster.
    std::thread::sleep(Duration::from_millis(20));
    child
}

/// Sends `signals` (SIGINT, SIGTERM) 50 ms apart; returns the time from the last signal to
/// the exit, the exit code and stderr.
fn interrupt_slow_run(signals: &[&str]) -> (Duration, Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let mut child = start_slow_wipe(dir.path());
    for (i, signal) in signals.iter().enumerate() {
        if i > 0 {
            std::thread::sleep(Duration::from_millis(50));
        }
        send(&child, signal);
    }
    let sent = Instant::now();
    let status = child.wait().unwrap();
    let waited = sent.elapsed();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    (waited, status.code(), err)
}

/// A second `second` 50 ms after a first `first`, while the first is still waiting for the
/// batch of ticks under way: the process ends at once with `code`, without finalising.
fn a_second_signal_aborts_at_once(first: &str, second: &str, first_code: i32, code: i32) {
    // The premise: one signal is handled at the end of the batch of ticks under way, which
    // takes a while here, then the run finalises its file and says so.
    let (once, exit, err) = interrupt_slow_run(&[first]);
    assert_eq!(exit, Some(first_code), "{err}");
    assert!(err.contains(&format!("interrupted by {first}")), "{err}");
    assert!(once > Duration::from_millis(150), "one {first} took only {once:?}: too fast to test a second one");
    let (twice, exit, err) = interrupt_slow_run(&[first, second]);
    assert_eq!(exit, Some(code), "{err}");
    assert!(!err.contains("interrupted by"), "the second signal waited for the first to be handled: {err}");
    assert!(
        twice < Duration::from_millis(100).max(once / 2),
        "the second signal ({second}) took {twice:?} to end the run (one {first}: {once:?})"
    );
    eprintln!("one {first}: exit {once:?} after it; {second} 50 ms later: exit {twice:?} after it");
}

#[test]
fn a_second_sigint_while_the_first_is_handled_aborts_at_once() {
    a_second_signal_aborts_at_once("SIGINT", "SIGINT", 130, 130);
}

#[test]
fn a_second_sigterm_while_the_first_is_handled_aborts_at_once() {
    a_second_signal_aborts_at_once("SIGTERM", "SIGTERM", 143, 143);
}

#[test]
fn a_sigint_after_a_sigterm_aborts_at_once_with_the_sigints_code() {
    a_second_signal_aborts_at_once("SIGTERM", "SIGINT", 143, 130);
}

//! Memory stays flat however long the run: one hour of simulated Experiment 1 with its
//! recording, then its figures, each as a child process whose peak resident set size is read
//! from the OS (`getrusage(RUSAGE_CHILDREN)`, the largest of the children waited for).
//! `run` computes its metrics online (it reads nothing back) and `plot` streams the recording.

mod common;

use std::process::Command;

/// Peak RSS bound for a 1 h run and its plot (MB).
const BOUND_MB: f64 = 50.0;

/// The largest peak RSS of the children waited for so far (MB).
fn children_peak_mb() -> f64 {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a rusage into the pointer it is given.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, usage.as_mut_ptr()) };
    assert_eq!(rc, 0, "getrusage failed");
    // SAFETY: initialised by the successful call.
    let kb = unsafe { usage.assume_init() }.ru_maxrss;
    kb as f64 / 1024.0 // Linux reports kilobytes
}

fn pa_graph(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "pa-graph {args:?}: {text}{}", String::from_utf8_lossy(&out.stderr));
    text
}

#[cfg(target_os = "linux")]
#[test]
fn an_hour_of_wipe_runs_and_plots_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let wipe = common::repo("diagrams/wipe.yaml");
    let report = pa_graph(&["run", wipe.to_str().unwrap(), "--duration", "3600", "--out", out, "--json"]);
    let run_mb = children_peak_mb();
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(report["sim_time_s"].as_f64(), Some(3600.0));
    let messages = report["messages"].as_u64().unwrap();
    let file_mb = std::fs::metadata(dir.path().join("wipe.mcap")).unwrap().len() as f64 / 1e6;
    eprintln!("run: {messages} messages, {file_mb:.0} MB recorded, peak RSS {run_mb:.1} MB");
    assert!(messages > 8_000_000, "the recording is an hour's: {messages} messages");
    assert!(run_mb <= BOUND_MB, "pa-graph run: peak RSS {run_mb:.1} MB > {BOUND_MB} MB");

    pa_graph(&["plot", dir.path().join("wipe.mcap").to_str().unwrap()]);
    let plot_mb = children_peak_mb();
    eprintln!("plot: peak RSS (largest child so far) {plot_mb:.1} MB");
    assert!(plot_mb <= BOUND_MB, "pa-graph plot: peak RSS {plot_mb:.1} MB > {BOUND_MB} MB");
    assert!(dir.path().join("fig4.png").is_file() && dir.path().join("fig4_path.svg").is_file());
}

//! Defect 3: a write error stops the run at once, with a message saying where it stopped, and
//! leaves a finalised recording up to the last chunk that fit.

use super::cli::{command, pa_graph, python_check, s, stderr};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::Command;

/// The `t = X s` of "the run stopped at t = X s".
fn stopped_at(err: &str) -> f64 {
    let rest = err.split("the run stopped at t = ").nth(1).unwrap_or_else(|| panic!("no stop time in: {err}"));
    rest.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn a_full_disk_stops_the_run_at_once() {
    // /dev/full: every write fails with ENOSPC, like a disk that is full from the start.
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.path().join("wipe.mcap")).unwrap();
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    let out = pa_graph(&["run", s(&wipe), "--out", s(dir.path()), "--duration", "200"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left on device") && err.contains("wipe.mcap"), "{err}");
    // The header and metadata fill the write buffer, so the error comes before tick 0 or, at
    // the latest, with the first chunk (one simulated second) and the run notices it in a batch.
    assert!(err.starts_with("error: cannot write recording") || stopped_at(&err) <= 2.0, "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `pa-graph args` with its files limited to `limit` bytes (`ulimit -f`, RLIMIT_FSIZE: no root
/// needed, the same on every Linux file system): a write past the limit is cut there and the
/// next fails with EFBIG, as on a disk that fills up; SIGXFSZ is ignored (its default would
/// kill the process), as `trap '' XFSZ` does in a shell.
fn pa_graph_with_file_limit(args: &[&str], limit: u64) -> std::process::Output {
    let mut cmd = command();
    cmd.args(args);
    // SAFETY: between fork and exec only async-signal-safe calls (setrlimit, signal).
    unsafe {
        cmd.pre_exec(move || {
            let rl = libc::rlimit { rlim_cur: limit as libc::rlim_t, rlim_max: limit as libc::rlim_t };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &rl) != 0
                || libc::signal(libc::SIGXFSZ, libc::SIG_IGN) == libc::SIG_ERR
            {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.output().expect("pa-graph runs")
}

#[test]
fn a_disk_that_fills_mid_run_stops_it_at_once_and_leaves_a_finalised_recording() {
    let dir = tempfile::tempdir().unwrap();
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    // 3 MB: about 20 of the 125 simulated seconds' recording
    let limit = 3_000_000;
    let out = pa_graph_with_file_limit(&["run", s(&wipe), "--out", s(dir.path())], limit);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let file = dir.path().join("wipe.mcap");
    assert!(err.contains("File too large") && err.contains(s(&file)), "{err}");
    assert!(err.contains("finalised") && !err.contains("pa-graph recover"), "{err}");
    let stopped = stopped_at(&err);
    // The file as it is, without `recover`: the official reader, summary and CRCs included.
    let (ok, text) = python_check(&file);
    assert!(ok, "the recording left by the full disk does not pass check_mcap.py: {text}");
    assert!(std::fs::metadata(&file).unwrap().len() <= limit);
    let rec = pa_graph_engine::record::read(&file).unwrap();
    let kappa = rec.series("/kappa/kappa").unwrap();
    let kept = kappa.times.last().copied().unwrap();
    // Every tick from 0 without a gap, up to the end of a whole simulated second (a chunk).
    assert_eq!(kappa.times_ns[0], 0);
    let dt = kappa.times[1]; // its decimation (`every`) in s
    assert_eq!(kappa.len() as f64, (kept / dt).round() + 1.0, "a gap in /kappa/kappa");
    assert!(((kept + dt) % 1.0).abs() < 1e-9, "not cut at a second: {kept}");
    assert!(err.contains(&format!("up to t = {kept} s")), "{err}");
    // It stopped at once, far from the 125 s end: after what it kept, the chunk under way (1 s),
    // a batch of ticks (0.1 s) and what the writer thread lagged behind (measured 1.1-1.7 s in
    // all; the bound leaves room for a loaded machine).
    assert!(kept >= 5.0 && stopped > kept && stopped <= kept + 5.0, "kept {kept} s, stopped at {stopped} s: {err}");
    // and `plot` reads it as any other recording
    let out = pa_graph(&["plot", s(&file), "--out", s(dir.path())]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// A tmpfs of 1 MiB (needs root; skipped with a note where mounting is not allowed).
struct SmallDisk(tempfile::TempDir);

impl SmallDisk {
    fn mount() -> Option<Self> {
        let dir = tempfile::tempdir().ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs", s(dir.path())])
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then_some(Self(dir))
    }

    fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.0.path()).status();
    }
}

#[test]
fn a_disk_that_fills_up_stops_the_run_and_the_recording_keeps_the_written_seconds() {
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("note: cannot mount a tmpfs here (not root?): the file-size limit test covers it");
        return;
    };
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    let out = pa_graph(&["run", s(&wipe), "--out", s(disk.path()), "--duration", "200"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left on device") && err.contains("finalised"), "{err}");
    let t = stopped_at(&err);
    assert!(t < 200.0, "{err}");
    let file = disk.path().join("wipe.mcap");
    let (ok, text) = python_check(&file);
    assert!(ok, "{text}");
    let rec = pa_graph_engine::record::read(&file).unwrap();
    let last = rec.series("/kappa/kappa").unwrap().times.last().copied().unwrap();
    assert!((0.9..=t).contains(&last), "kept up to {last} s of a run stopped at {t} s");
}

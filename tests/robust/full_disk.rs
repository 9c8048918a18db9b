//! Defect 3: a write error stops the run at once, with a message saying where it stopped.

use super::cli::{pa_graph, python_check, s, stderr};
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
fn a_disk_that_fills_up_stops_the_run_and_recover_keeps_the_written_seconds() {
    let Some(disk) = SmallDisk::mount() else {
        eprintln!("note: cannot mount a tmpfs here (not root?): the /dev/full test covers the stop");
        return;
    };
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    let out = pa_graph(&["run", s(&wipe), "--out", s(disk.path()), "--duration", "200"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    let t = stopped_at(&err);
    assert!(t < 200.0, "{err}");
    assert!(err.contains("pa-graph recover"), "{err}");
    let fixed_dir = tempfile::tempdir().unwrap();
    let fixed = fixed_dir.path().join("fixed.mcap");
    let out = pa_graph(&["recover", s(&disk.path().join("wipe.mcap")), s(&fixed)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (ok, text) = python_check(&fixed);
    assert!(ok, "{text}");
    let rec = pa_graph_engine::record::read(&fixed).unwrap();
    let last = rec.series("/kappa/kappa").unwrap().times.last().copied().unwrap();
    assert!((1.0..=t).contains(&last), "recovered up to {last} s of a run stopped at {t} s");
}

//! Defects 4 and 5: every limit refused before tick 0 with a parameter error naming the limit
//! and the value, by `check` as by `run` (no empty recording, no run that never ends).

use super::cli::{pa_graph, s, stderr};
use std::path::{Path, PathBuf};

/// `pi_loop.yaml` with `from` replaced by `to` (one line), in `dir`.
fn pi_loop_with(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(crate::common::repo("diagrams/examples/pi_loop.yaml")).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join("mutated.yaml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// Both `check` and `run` refuse `args`, with every `needle` in the message, and `run` writes
/// no recording.
fn refused(file: &Path, extra: &[&str], needles: &[&str]) {
    let out_dir = tempfile::tempdir().unwrap();
    for cmd in ["check", "run"] {
        let mut args = vec![cmd, s(file)];
        args.extend_from_slice(extra);
        if cmd == "run" {
            args.extend_from_slice(&["--out", s(out_dir.path())]);
        }
        let out = pa_graph(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
        }
        // a report: the message, the source line with its caret, the help (box-drawing
        // characters are 3 bytes each); the plain message alone stays under 1000
        assert!(err.len() < 2500, "{args:?}: {} bytes of message", err.len());
    }
    assert!(std::fs::read_dir(out_dir.path()).unwrap().next().is_none(), "run wrote a recording");
}

#[test]
fn block_parameters_beyond_the_limits_are_refused() {
    let wipe = crate::common::repo("diagrams/wipe.yaml");
    for (set, needles) in [
        ("dmp.max_step=1e-12", ["`max_step`", "1e-12", "MAX_SUBSTEPS"]),
        ("robot.substeps=100000", ["`substeps`", "100000", "MAX_SUBSTEPS"]),
        ("frequency.n_v=2000000000", ["`n_v`", "2000000000", "MAX_WINDOW"]),
        ("dmp.n=100000000", ["`n`", "100000000", "MAX_KERNELS"]),
        ("dmp.n=1e8", ["`n`", "100000000", "whole number"]),
    ] {
        let mut all = vec!["error[bad-param]"];
        all.extend(needles);
        refused(&wipe, &["--set", set], &all);
    }
}

#[test]
fn rates_durations_and_names_beyond_the_limits_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (from, to, needles) in [
        ("rate: 1000", "rate: 1e300", vec!["mutated.yaml:6:", "rate 1e300 Hz", "[0.001, 100000.0]"]),
        ("rate: 1000", "rate: 5e-324", vec!["mutated.yaml:6:", "rate 5e-324 Hz"]),
        ("duration: 6.0", "duration: 1e9", vec!["mutated.yaml:7:", "more than the limit of 1e8 ticks"]),
        ("duration: 6.0", "duration: 1e-9", vec!["mutated.yaml:7:", "less than one tick"]),
    ] {
        refused(&pi_loop_with(dir.path(), from, to), &[], &needles);
    }
    let long = "n".repeat(300);
    refused(
        &pi_loop_with(dir.path(), "name: pi_loop", &format!("name: {long}")),
        &[],
        &["mutated.yaml:1:", "300 bytes", "limit of 64"],
    );
    refused(&pi_loop_with(dir.path(), "  ref:\n", &format!("  {long}:\n")), &[], &["300 bytes", "limit of 64"]);
}

#[test]
fn run_duration_option_beyond_the_limits_is_refused() {
    let pi = crate::common::repo("diagrams/examples/pi_loop.yaml");
    for (d, needle) in [
        ("1e300", "more than the limit"),
        ("1e9", "more than the limit"),
        ("1e-9", "less than one tick"),
        ("-1", "> 0, got -1"),
    ] {
        let out_dir = tempfile::tempdir().unwrap();
        let out = pa_graph(&["run", s(&pi), "--duration", d, "--out", s(out_dir.path())]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{d}: {err}");
        assert!(err.contains("--duration") && err.contains(needle), "{d}: {err}");
        assert!(std::fs::read_dir(out_dir.path()).unwrap().next().is_none(), "{d}: run wrote a recording");
    }
}

#[test]
fn plots_that_plot_would_refuse_are_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let plots = |file: &str| format!("plots:\n  - file: {file}\n    panels: [{{y: u, series: [/plant/y]}}]\nblocks:\n");
    refused(&pi_loop_with(dir.path(), "blocks:\n", &plots("../../fig4")), &[], &["plots:", "../../fig4"]);
    refused(&pi_loop_with(dir.path(), "blocks:\n", &plots(&"f".repeat(300))), &[], &["plots:", "300 bytes"]);
}

#[test]
fn a_diagram_file_beyond_the_size_limit_is_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let limit = pa_graph_engine::limits::MAX_DIAGRAM_BYTES;
    let text = std::fs::read_to_string(crate::common::repo("diagrams/examples/pi_loop.yaml")).unwrap();
    let pad = "# padding\n".repeat(limit as usize / 10 + 1);
    let path = dir.path().join("huge.yaml");
    std::fs::write(&path, format!("{text}{pad}")).unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size > limit);
    refused(&path, &[], &[&format!("{size} bytes"), &format!("limit of {limit} bytes")]);
}

#[test]
fn recordings_beyond_the_size_limit_are_refused_unread() {
    // a sparse file one byte over the limit: no disk space, and nothing may read it whole
    let dir = tempfile::tempdir().unwrap();
    let limit = pa_graph_engine::limits::MAX_RECORDING_BYTES;
    let huge = dir.path().join("huge.mcap");
    let f = std::fs::File::create(&huge).unwrap();
    std::io::Write::write_all(&mut &f, b"\x89MCAP0\r\n").unwrap();
    f.set_len(limit + 1).unwrap();
    let needles = [format!("{}", limit + 1), format!("limit of {limit} bytes")];
    for args in [vec!["plot", s(&huge)], vec!["recover", s(&huge), s(&dir.path().join("fixed.mcap"))]] {
        let out = pa_graph(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(needles.iter().all(|n| err.contains(n.as_str())), "{args:?}: {err}");
    }
    // a block that reads a file: before tick 0, by `check` as by `run`
    let replay = dir.path().join("replay.yaml");
    std::fs::write(
        &replay,
        "name: replay\nrate: 100\nduration: 1\nblocks:\n  \
         src: {kind: mcap_source, params: {file: huge.mcap, topic: /x/y}}\nrecord: [src]\n",
    )
    .unwrap();
    refused(&replay, &[], &["error[bad-param]", "`file`", &needles[0], &needles[1]]);
}

#[test]
fn blocks_that_would_preallocate_more_than_max_block_bytes_are_refused() {
    // A too-wide signal (mux, demux, a vector type) and a too-long window (plane fit): refused
    // before tick 0 by `check` and `run`, located at the parameter, naming the limit's value,
    // before anything is allocated (no abort on a failed allocation, no waiting).
    let limit = format!("{} bytes", pa_graph_engine::limits::MAX_BLOCK_BYTES);
    let dir = tempfile::tempdir().unwrap();
    let head = "name: wide\nrate: 1000\nduration: 1.0\nblocks:\n";
    for (name, blocks, at, param) in [
        ("mux", "  m:\n    kind: mux\n    params: {type: vector, width: 30000000}\n", "mux.yaml:7:28", "`width`"),
        ("demux", "  d:\n    kind: demux\n    params: {type: vector, width: 30000000}\n", "demux.yaml:7:28", "`width`"),
        (
            "vector",
            "  c:\n    kind: noise\n    params: {type: vector, width: 40000000}\n",
            "vector.yaml:7:28",
            "`width`",
        ),
        (
            "window",
            "  v: {kind: constant, params: {value: [0, 0, 0]}}\n  k: {kind: constant, params: {value: 0.0}}\n  \
             n:\n    kind: plane_fit_normal\n    params: {window: 1000000.0, sample_every: 0.000001}\n    \
             inputs: {v: v.y, F_c: v.y, kappa: k.y}\n",
            "window.yaml:9:14",
            "`window`",
        ),
    ] {
        let path = dir.path().join(format!("{name}.yaml"));
        std::fs::write(&path, format!("{head}{blocks}")).unwrap();
        let start = std::time::Instant::now();
        refused(&path, &[], &["error[bad-param]", at, param, &limit, "MAX_BLOCK_BYTES"]);
        assert!(start.elapsed().as_secs() < 20, "{name}: {:?} to refuse", start.elapsed());
    }
}

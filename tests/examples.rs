//! The example diagrams run end to end through the CLI and behave as their physics says.

mod common;

use pa_graph_engine::record;
use std::process::Command;

fn run_cli(rel: &str, dir: &std::path::Path) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["run", common::repo(rel).to_str().unwrap(), "--out", dir.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{rel}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn filtered_sine_attenuates_the_ripple_as_a_first_order_filter() {
    let dir = tempfile::tempdir().unwrap();
    let summary = run_cli("diagrams/examples/filtered_sine.yaml", dir.path());
    assert_eq!(summary["sim_time_s"].as_f64(), Some(5.0));
    let rec = record::read(&dir.path().join("filtered_sine.mcap")).unwrap();
    let (mix, filt) = (rec.series("/mix/y").unwrap(), rec.series("/filter/y").unwrap());
    assert_eq!(filt.len(), 5000);
    // Exact discrete response of y += a (u - y), a = 1 - exp(-dt/tau), to the recorded input.
    let a = 1.0 - (-0.001f64 / 0.02).exp();
    let mut y = 0.0;
    for (k, u) in mix.values.iter().enumerate() {
        assert!((filt.values[k][0] - y).abs() < 1e-12, "tick {k}");
        y += a * (u[0] - y);
    }
    // After the transient, the output is each sine through H(z) = a / (z - (1 - a)).
    let response = |amp: f64, w: f64, t: f64| {
        let (c, s) = ((w * 0.001).cos(), (w * 0.001).sin());
        let (re, im) = (c - (1.0 - a), s); // denominator e^{jw dt} - (1 - a)
        let gain = a / (re * re + im * im).sqrt();
        amp * gain * (w * t - im.atan2(re)).sin()
    };
    for (k, f) in filt.values.iter().enumerate().skip(1000) {
        let t = k as f64 * 0.001;
        let expected = response(1.0, std::f64::consts::TAU, t) + response(0.2, 20.0 * std::f64::consts::TAU, t);
        assert!((f[0] - expected).abs() < 1e-6, "tick {k}: {} vs {expected}", f[0]);
    }
}

#[test]
fn pi_loop_removes_the_steady_state_error() {
    let dir = tempfile::tempdir().unwrap();
    let report = run_cli("diagrams/examples/pi_loop.yaml", dir.path());
    // The declared metrics, computed during the run, agree with the recording.
    let metrics = report["metrics"].as_object().unwrap();
    assert!(metrics.len() >= 4 && metrics.values().all(|v| v.is_f64()), "{report}");
    assert_eq!(report["passed"], serde_json::json!(true), "{report}");
    let rec = record::read(&dir.path().join("pi_loop.mcap")).unwrap();
    let (t, y) = (&rec.series("/plant/y").unwrap().times, &rec.series("/plant/y").unwrap().values);
    let t90 = t.iter().zip(y).find(|(_, v)| v[0] >= 0.9).map(|(t, _)| t - 0.5).unwrap();
    assert!((metrics["rise_time"].as_f64().unwrap() - t90).abs() < 1e-9, "{report}");
    let fin = (1.0 - y.last().unwrap()[0]).abs();
    assert!((metrics["final_error"].as_f64().unwrap() - fin).abs() < 1e-15, "{report}");
    let y = rec.series("/plant/y").unwrap();
    assert!(y.values[400][0].abs() < 1e-12, "nothing moves before the step");
    let last = y.last().unwrap()[0];
    assert!((last - 1.0).abs() < 1e-3, "final output {last}");
    assert_eq!(rec.series("/integral/y").unwrap().len(), 600, "every 10th tick of 6000");
}

#[test]
fn a_failed_check_sets_exit_status_3() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let pi = common::repo("diagrams/examples/pi_loop.yaml");
        let mut args = vec!["run", pi.to_str().unwrap(), "--out", dir.path().to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(&args).output().unwrap()
    };
    let out = run(&["--metric", "peak: {max: plant.y}", "--check", "{metric: peak, max: 0.5}"]);
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["passed"], serde_json::json!(false));
    assert!((report["metrics"]["peak"].as_f64().unwrap() - 1.0).abs() < 1e-5, "{report}");
    // an error in an added metric is an error (status 1), located in the option
    let out = run(&["--metric", "peak: {max: plant.yy}"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    // `--json`: the error as JSON too, located in the option's text
    let j: serde_json::Value = serde_json::from_str(&err).unwrap_or_else(|e| panic!("{e}: {err}"));
    let e = &j["errors"][0];
    assert_eq!(e["file"], "--metric peak: {max: plant.yy}", "{j}");
    assert_eq!((e["line"].as_u64(), e["col"].as_u64(), e["code"].as_str()), (Some(1), Some(19), Some("unknown-port")));
}

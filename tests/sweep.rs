//! `pa-graph sweep`: the envelope's CI subset passes; the table is reproducible, merged shards
//! equal the unsharded table, a scenario built to fail fails, and the online criteria equal
//! the same figures computed from the scenario's recording (tests/common/metrics.rs).

mod common;

use common::metrics::{mean, path_rms, rms, Run};
use pa_graph_engine::record;
use std::f64::consts::TAU;
use std::path::Path;
use std::process::{Command, Output};

fn sweep(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph")).arg("sweep").args(args).output().unwrap();
    eprintln!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    out
}

/// A small sweep: an ellipse to learn and a demonstration far too short (5 s) to be learned.
fn small_sweep(dir: &Path) -> std::path::PathBuf {
    let wipe = common::repo("diagrams/wipe.yaml");
    let text = format!(
        r#"name: small
diagram: {}
duration: 36.0
criteria:
  first_demo:
    - {{metric: periods_to_kappa99, max: 8}}
    - {{metric: omega_err_pct, max: 3}}
    - {{metric: path_mm, max: 5}}
    - {{metric: force_rms, max: 1}}
groups:
  - class: learned
    name: "ellipse_seed{{s}}"
    period: 3.5
    criteria: [first_demo]
    grid: {{s: [1, 2]}}
    set:
      - "ft.noise_std=0.1"
      - "ft.seed={{s}}"
      - "operator.script=[{{do: approach}}, {{do: demonstrate, pattern: ellipse, size: [0.10, 0.05], period: 3.5, force: 10.0, until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0}}, {{do: let_go, duration: 100.0}}]"
  - class: built_to_fail
    name: "too_short_demo"
    period: 3.0
    duration: 16.0
    criteria: [first_demo]
    set: ["operator.script=[{{do: approach}}, {{do: demonstrate, pattern: circle, size: 0.08, period: 3.0, force: 10.0, max_duration: 5.0}}, {{do: let_go, duration: 100.0}}]"]
"#,
        wipe.display()
    );
    let p = dir.join("small.yaml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The demonstration's start as the probe takes it (src/commands/sweep/probe.rs), from the
/// recording: the first sample in the person's phase 1 whose intended point is not held (it
/// differs from the next sample's, in phase 1, and from the previous one's if that is in phase 1).
fn demo_start(r: &Run) -> f64 {
    let (phase, target) = (r.s("/operator/phase"), r.s("/operator/target"));
    assert_eq!(phase.times, target.times);
    let n = phase.times.len();
    (0..n.saturating_sub(1))
        .find(|&i| {
            let moving_on = phase.values[i + 1][0] == 1.0 && target.values[i + 1] != target.values[i];
            let held_before = i > 0 && phase.values[i - 1][0] == 1.0 && target.values[i - 1] == target.values[i];
            phase.values[i][0] == 1.0 && moving_on && !held_before
        })
        .map(|i| phase.times[i])
        .expect("a demonstration")
}

fn rows(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn metric(row: &serde_json::Value, name: &str) -> Option<f64> {
    row["metrics"].as_array().unwrap().iter().find(|m| m[0] == name).and_then(|m| m[1].as_f64())
}

#[test]
fn tables_are_reproducible_shards_merge_and_a_short_demonstration_fails() {
    let dir = tempfile::tempdir().unwrap();
    let file = small_sweep(dir.path());
    let (a, b, s) = (dir.path().join("a"), dir.path().join("b"), dir.path().join("s"));
    let f = file.to_str().unwrap();
    let run_a = sweep(&[f, "--out", a.to_str().unwrap(), "--jobs", "2"]);
    // The built-to-fail scenario fails the sweep (exit status 1) and only it.
    assert!(!run_a.status.success(), "a sweep with a failing scenario must exit with failure");
    let table = rows(&a.join("small.jsonl"));
    assert_eq!(table.len(), 3);
    let verdicts: Vec<(&str, bool)> =
        table.iter().map(|r| (r["scenario"].as_str().unwrap(), r["pass"].as_bool().unwrap())).collect();
    assert_eq!(verdicts, [("ellipse_seed1", true), ("ellipse_seed2", true), ("too_short_demo", false)]);
    let short = &table[2];
    assert_eq!(metric(short, "periods_to_kappa99"), None, "a 5 s demonstration cannot reach kappa 0.99");
    let failed: Vec<&str> = short["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| !c["pass"].as_bool().unwrap())
        .map(|c| c["metric"].as_str().unwrap())
        .collect();
    assert!(failed.contains(&"periods_to_kappa99"), "{failed:?}");

    // Same numbers on a rerun, with one thread instead of two.
    sweep(&[f, "--out", b.to_str().unwrap(), "--jobs", "1"]);
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert_eq!(read(&a.join("small.jsonl")), read(&b.join("small.jsonl")));
    assert_eq!(read(&a.join("small.csv")), read(&b.join("small.csv")));

    // Two shards merged give the unsharded table, byte for byte.
    for k in ["1/2", "2/2"] {
        sweep(&[f, "--out", s.to_str().unwrap(), "--shard", k, "--jobs", "1"]);
    }
    let merged = dir.path().join("merged");
    let m = sweep(&[
        "merge",
        s.join("small.shard-2-of-2.jsonl").to_str().unwrap(),
        s.join("small.shard-1-of-2.jsonl").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(m.status.success());
    assert_eq!(read(&merged.with_extension("jsonl")), read(&a.join("small.jsonl")));
    assert_eq!(read(&merged.with_extension("csv")), read(&a.join("small.csv")));
    // A shard missing is an error, not a short table.
    let part =
        sweep(&["merge", s.join("small.shard-1-of-2.jsonl").to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(!part.status.success());

    // The online criteria against the same figures from the recording (tests/variants.rs's way).
    let r = Run { rec: record::read(&a.join("ellipse_seed1.mcap")).unwrap() };
    let period = 3.5;
    let end = *r.s("/kappa/kappa").times.last().unwrap();
    let t_demo = demo_start(&r);
    // Without a hold before it, the demonstration starts with phase 1 (as tests/wipe.rs takes it).
    assert_eq!(Some(t_demo), r.first("/operator/phase", 0.0, |p| p == 1.0));
    let t_alone = r.first("/operator/phase", t_demo, |p| p == 2.0).unwrap();
    let t_99 = r.first("/kappa/kappa", t_demo, |k| k >= 0.99).unwrap();
    let w = TAU / period;
    let omega_err = r
        .times("/frequency/Omega", (t_demo + 5.0 * period).min(t_99), end)
        .iter()
        .map(|&t| 100.0 * (r.f("/frequency/Omega", t) - w).abs() / w)
        .fold(0.0, f64::max);
    // The robot alone against the tool's demonstrated path, and against the person's intended path.
    let alone = r.points("/robot/p", t_alone + 1.0, end);
    let demonstrated = r.points("/robot/p", t_alone - 2.0 * period, t_alone);
    let intended = r.points("/operator/target", t_alone - 2.0 * period, t_alone);
    let path = path_rms(&alone, &demonstrated) * 1e3;
    let path_target = path_rms(&alone, &intended) * 1e3;
    let demo_lag = path_rms(&demonstrated, &intended) * 1e3;
    // The probe judges the true contact force (`robot.F_contact`, the sensor's `ft.F_c`
    // without its 0.1 N noise), sampled like the recording: the figures agree to rounding.
    let ts = r.times("/robot/F_contact", t_alone + 1.0, end);
    let force = rms(&ts
        .iter()
        .map(|&t| {
            let n = r.v3("/surface/normal", t);
            -r.v3("/robot/F_contact", t).dot(&n) - r.v3("/rotation/F_d", t).dot(&n)
        })
        .collect::<Vec<_>>());
    let row = &table[0];
    let close = |name: &str, expected: f64, tol: f64| {
        let got = metric(row, name).unwrap();
        eprintln!("{name}: online {got:.6}, from the recording {expected:.6}");
        assert!((got - expected).abs() <= tol, "{name}: online {got} vs recording {expected}");
    };
    close("periods_to_kappa99", (t_99 - t_demo) / period, 1e-9);
    close("omega_err_pct", omega_err, 1e-9);
    close("path_mm", path, 1e-9);
    close("path_target_mm", path_target, 1e-9);
    close("demo_lag_mm", demo_lag, 1e-9);
    close("force_rms", force, 1e-9);
    let _ = mean;
}

/// The CI subset of diagrams/sweeps/envelope.yaml: scenarios spread over the classes that
/// pass today (the README's table has the whole envelope's counts). `SWEEP_SUBSET=a,b` runs others.
#[test]
fn envelope_ci_subset_passes() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::repo("diagrams/sweeps/envelope.yaml");
    let subset = std::env::var("SWEEP_SUBSET").unwrap_or_else(|_| CI_SUBSET.join(","));
    let out = sweep(&[file.to_str().unwrap(), "--out", dir.path().to_str().unwrap(), "--filter", &subset]);
    let table = rows(&dir.path().join("envelope.jsonl"));
    assert!(table.len() >= 12, "the CI subset has {} scenarios", table.len());
    let failed: Vec<&str> =
        table.iter().filter(|r| !r["pass"].as_bool().unwrap()).map(|r| r["scenario"].as_str().unwrap()).collect();
    assert!(failed.is_empty() && out.status.success(), "failing: {failed:?}");

    // A person holding the tool still (a `grab` step, phase 1) for 3 s before demonstrating:
    // the demonstration, and its periods, start with the motion, not with the hold.
    let hold = "hold_still_3.0s";
    if let Some(row) = table.iter().find(|r| r["scenario"] == hold) {
        let r = Run { rec: record::read(&dir.path().join(format!("{hold}.mcap"))).unwrap() };
        let t_hold = r.first("/operator/phase", 0.0, |p| p == 1.0).unwrap();
        let t_demo = metric(row, "t_demo").unwrap();
        eprintln!("{hold}: hold from {t_hold:.3} s, demonstration from {t_demo:.3} s");
        assert!((t_demo - demo_start(&r)).abs() < 1e-9, "{t_demo} vs the recording's {}", demo_start(&r));
        assert!(
            (t_demo - t_hold - 3.0).abs() <= 0.0105,
            "the demonstration starts {} s after the hold",
            t_demo - t_hold
        );
    }
}

/// Names of the CI subset: one or two per class that passes (README, "Sweeps"; the `grab` one
/// passes since eq. (9)'s Omega is corrected after a grab, `reseeded_frequency`). The noise ones: F/T noise and tremor together, and F/T noise through the
/// pause (they failed `kappa_before_demo` until the person felt a low-passed force and eq. (4)
/// rose only with a pattern and the DMP's anchor stopped following the still tool). The two
/// `crossed` ones failed until the contact thresholds were under 2 N (the window's 2 N
/// figure-8 never made contact) and the first pattern's Omega was corrected by its extrema.
/// Two material ones (a surface five times stiffer; friction 0.6, whose normal was 5.96 deg off
/// 1 s after the re-contact until n_c(0) was the force without its friction), the random grab to
/// a 2.21 s figure-8, which failed until eq. (4)'s rise was timed in periods, and the random 40 N
/// grab from a 4 cm circle, whose kappa took 1.31 s to 0.1 (bound 1) until the person held the
/// robot after the push until it yielded (the operator's `grab`).
const CI_SUBSET: [&str; 22] = [
    "rotating_surface",
    "tilt_x_30",
    "table_low_circle",
    "window_x_circle",
    "figure8_3cm",
    "circle_T4.0",
    "circle_2.0N",
    "pause_circle_10.0N_xz40",
    "turn_x2",
    "turn_ym2",
    "circle_20.0N",
    "hold_still_3.0s",
    "let_go_at_kappa0.7",
    "noise_both_seed4",
    "noise_pause_ft0.5_seed2",
    "grab40_figure8_T4.0",
    "cross_window_x_figure8_2N_T5",
    "cross_figure8_3cm_T6",
    "material_stiffness_1e5",
    "material_friction_0.6",
    "rnd_grab_table_circle11cm_T3.88_18.2N_grab54_figure8_T2.21_s3566",
    "rnd_grab_table_circle4cm_T3.13_2.7N_grab40_circle_T2.93_s6518",
];

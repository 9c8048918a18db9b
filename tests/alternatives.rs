//! Alternative kinds per role, each a one-line `kind:` swap in diagrams/fig2.yaml that runs
//! Experiment 1's first part (a circle demonstrated until the robot takes over, then wiped
//! alone): the paper's block against each alternative, with the thresholds of tests/wipe.rs.
//! `cargo test --release --test alternatives -- --nocapture` prints the README's table.

mod common;

use common::metrics::{angle_deg, mean, path_rms, Run};
use pa_graph_engine::diagram::{load_file, Override};
use pa_graph_engine::{record, Simulation};
use std::f64::consts::TAU;

const T_CIRCLE: f64 = 3.0;

struct Row {
    t_99: Option<f64>,
    omega_err: f64,
    normal_deg: f64,
    path_mm: f64,
}

/// Runs wipe.yaml for 40 s with each `from` replaced by its `to` in fig2.yaml (a copy in a
/// temporary folder).
fn run(swap: &[(&str, &str)]) -> Row {
    let dir = tempfile::tempdir().unwrap();
    let mut fig2 = std::fs::read_to_string(common::repo("diagrams/fig2.yaml")).unwrap();
    for (from, to) in swap {
        assert!(fig2.contains(from), "fig2.yaml has `{from}`");
        fig2 = fig2.replacen(from, to, 1);
    }
    std::fs::write(dir.path().join("fig2.yaml"), fig2).unwrap();
    std::fs::copy(common::repo("diagrams/wipe.yaml"), dir.path().join("wipe.yaml")).unwrap();
    let urdf = format!("robot.urdf={}", common::repo("robots/kuka_lwr4plus.urdf").display());
    let o = [Override::parse(&urdf).unwrap()];
    let d =
        load_file(&dir.path().join("wipe.yaml"), &pa_graph_blocks::registry(), &o).unwrap_or_else(|e| panic!("{e}"));
    let path = dir.path().join("wipe.mcap");
    let mut sim = Simulation::new(d);
    sim.set_duration(40.0);
    sim.record_to(&path).unwrap();
    sim.run().unwrap_or_else(|e| panic!("{swap:?}: {e}"));
    sim.finish().unwrap();
    let r = Run { rec: record::read(&path).unwrap() };
    let t_demo = r.first("/operator/phase", 0.0, |p| p == 1.0).expect("a demonstration");
    let t_alone = r.first("/operator/phase", t_demo, |p| p == 2.0).unwrap_or(40.0);
    // the circle's part ends when the person grabs the arm for the figure-8
    let end = r.first("/operator/phase", t_alone, |p| p == 1.0).unwrap_or(40.0);
    let t_99 = r.first("/kappa/kappa", t_demo, |k| k >= 0.99).map(|t| t - t_demo);
    let w = TAU / T_CIRCLE;
    let omega_err = r
        .times("/frequency/Omega", t_demo + 5.0 * T_CIRCLE, end)
        .iter()
        .map(|&t| (r.f("/frequency/Omega", t) - w).abs() / w)
        .fold(0.0, f64::max);
    let in_contact: Vec<f64> = r
        .times("/normal/n_c", t_demo + 2.0, end)
        .iter()
        .filter(|&&t| r.f("/normal/contact", t) > 0.5)
        .map(|&t| angle_deg(&r.v3("/normal/n_c", t), &r.v3("/surface/normal", t)))
        .collect();
    let demonstrated = r.points("/operator/target", t_alone - 2.0 * T_CIRCLE, t_alone);
    let alone = r.points("/robot/p", t_alone + 1.0, end);
    let path_mm =
        if alone.is_empty() || demonstrated.is_empty() { f64::NAN } else { 1e3 * path_rms(&alone, &demonstrated) };
    Row { t_99, omega_err, normal_deg: mean(&in_contact), path_mm }
}

/// The normal estimator's parameters in fig2.yaml.
const NORMAL_PARAMS: &str = "params: {debounce: 0.8, gamma_n: 600.0, beta_n: 3.0, force_tau: 0.05}";

#[test]
fn each_alternative_is_a_one_line_swap_that_learns_the_circle() {
    let swaps = [
        ("paper (normal_estimator, frequency_extractor)", vec![]),
        // the kind, and the normal estimator's own gains (gamma_n, beta_n) left out
        (
            "normal: plane_fit_normal",
            vec![
                ("kind: normal_estimator", "kind: plane_fit_normal"),
                (NORMAL_PARAMS, "params: {debounce: 0.8, force_tau: 0.05}"),
            ],
        ),
        ("frequency: zero_crossing_frequency", vec![("kind: frequency_extractor", "kind: zero_crossing_frequency")]),
    ];
    println!("| block swapped in fig2.yaml | kappa 0.99 after (periods) | max Omega error | mean normal error in contact | path RMS alone |");
    println!("|---|---|---|---|---|");
    for (what, swap) in swaps {
        let r = run(&swap);
        let periods = r.t_99.map_or("never".to_string(), |t| format!("{:.1}", t / T_CIRCLE));
        println!(
            "| {what} | {periods} | {:.2} % | {:.2} deg | {:.1} mm |",
            100.0 * r.omega_err,
            r.normal_deg,
            r.path_mm
        );
        // tests/wipe.rs's thresholds for the first part of Experiment 1
        assert!(r.t_99.is_some_and(|t| t <= 8.0 * T_CIRCLE), "{what}: kappa 0.99 after {:?} s", r.t_99);
        assert!(r.omega_err < 0.03, "{what}: Omega off by {}", r.omega_err);
        assert!(r.normal_deg < 2.0, "{what}: normal off by {} deg", r.normal_deg);
        assert!(r.path_mm < 5.0, "{what}: path {} mm RMS", r.path_mm);
    }
}

//! Alternative kinds per role, each swapped into diagrams/fig2.yaml (a `--set block.kind=KIND`
//! override, or the `kind:` line and the parameters the alternative does not take), running
//! Experiment 1's first part (a circle demonstrated until the robot takes over, then wiped
//! alone; 40 s of the 125 s, to keep CI short): the paper's block against each alternative,
//! with what each is expected to do. `cargo test --release --test alternatives -- --nocapture`
//! prints the README's table (section "Alternative kinds").

mod common;

use common::metrics::{angle_deg, mean, path_rms, rms, Run};
use pa_graph_engine::diagram::{load_file, Override};
use pa_graph_engine::{record, Simulation};
use std::f64::consts::TAU;

const T_CIRCLE: f64 = 3.0;

struct Row {
    wall_s: f64,
    t_99: Option<f64>,
    omega_err: f64,
    normal_deg: f64,
    path_mm: f64,
    force_n: f64,
}

/// Runs wipe.yaml for 40 s with each `from` replaced by its `to` in fig2.yaml (a copy in a
/// temporary folder) and the `--set` overrides `set`.
fn run(swap: &[(&str, &str)], set: &[Override]) -> Row {
    let dir = tempfile::tempdir().unwrap();
    let mut fig2 = std::fs::read_to_string(common::repo("diagrams/fig2.yaml")).unwrap();
    for (from, to) in swap {
        assert!(fig2.contains(from), "fig2.yaml has `{from}`");
        fig2 = fig2.replacen(from, to, 1);
    }
    std::fs::write(dir.path().join("fig2.yaml"), &fig2).unwrap();
    std::fs::copy(common::repo("diagrams/wipe.yaml"), dir.path().join("wipe.yaml")).unwrap();
    // the arm from the repository's URDF (the point mass has none)
    let urdf = format!("robot.urdf={}", common::repo("robots/kuka_lwr4plus.urdf").display());
    let point_mass = set.iter().any(|o| o.block == "robot" && o.param == "kind");
    let mut o: Vec<Override> = set.to_vec();
    if fig2.contains("kind: robot\n") && !point_mass {
        o.push(Override::parse(&urdf).unwrap());
    }
    let d =
        load_file(&dir.path().join("wipe.yaml"), &pa_graph_blocks::registry(), &o).unwrap_or_else(|e| panic!("{e}"));
    let path = dir.path().join("wipe.mcap");
    let mut sim = Simulation::new(d);
    sim.set_duration(40.0);
    sim.record_to(&path).unwrap();
    let start = std::time::Instant::now();
    sim.run().unwrap_or_else(|e| panic!("{swap:?}: {e}"));
    let wall_s = start.elapsed().as_secs_f64();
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
    // tests/wipe.rs's force_error_alone: the normal force error while wiping alone in contact
    let force: Vec<f64> = r
        .times("/ft/F_c", t_alone + 1.0, end)
        .iter()
        .filter(|&&t| r.f("/normal/contact", t) > 0.5 && r.f("/supervisor/mode", t) == 0.0)
        .map(|&t| (r.v3("/rotation/F_d", t) + r.v3("/ft/F_c", t)).dot(&r.v3("/surface/normal", t)))
        .collect();
    Row { wall_s, t_99, omega_err, normal_deg: mean(&in_contact), path_mm, force_n: rms(&force) }
}

/// The normal estimator's parameters in fig2.yaml.
const NORMAL_PARAMS: &str = "params: {debounce: 0.8, gamma_n: 600.0, beta_n: 3.0, force_tau: 0.05}";
/// The hybrid controller's parameters in fig2.yaml (the impedance controller has no friction
/// compensation and no joint-limit barrier parameters).
const CONTROLLER_PARAMS: &str = "params: {joint_friction: 0.5, q_min: [-2.96706, -2.0944, -2.96706, -2.0944, -2.96706, -2.0944, -2.96706], q_max: [2.96706, 2.0944, 2.96706, 2.0944, 2.96706, 2.0944, 2.96706]}";

/// The `--set` overrides of the README's "swap one line" command (section "Alternative
/// kinds"): the test runs what the README shows.
fn readme_swap() -> Vec<Override> {
    let readme = std::fs::read_to_string(common::repo("README.md")).unwrap();
    let section = readme.split("### Alternative kinds").nth(1).expect("README has `### Alternative kinds`");
    let line = section
        .lines()
        .find(|l| l.starts_with("pa-graph run diagrams/wipe.yaml --set "))
        .expect("README shows `pa-graph run diagrams/wipe.yaml --set ...`");
    let words: Vec<&str> = line.split_whitespace().collect();
    let set: Vec<Override> =
        words.windows(2).filter(|w| w[0] == "--set").map(|w| Override::parse(w[1]).unwrap()).collect();
    assert!(set.iter().any(|o| o.param == "kind"), "the README's example swaps a kind: {line}");
    set
}

fn periods(t: Option<f64>) -> String {
    t.map_or("never".to_string(), |t| format!("{:.1}", t / T_CIRCLE))
}

/// One alternative: its table label, the text swaps in fig2.yaml, the `--set` overrides.
type Alternative<'a> = (&'a str, Vec<(&'a str, &'a str)>, Vec<Override>);

#[test]
fn each_alternative_swaps_in_and_does_what_it_is_for() {
    let set = |s: &str| vec![Override::parse(s).unwrap()];
    let rows: Vec<Alternative> = vec![
        ("paper: normal_estimator, frequency_extractor, hybrid_controller, robot", vec![], vec![]),
        // the kind, and the normal estimator's own gains (gamma_n, beta_n) left out
        (
            "normal: `plane_fit_normal` (least-squares plane of the last 3 s of contact points)",
            vec![
                ("kind: normal_estimator", "kind: plane_fit_normal"),
                (NORMAL_PARAMS, "params: {debounce: 0.8, force_tau: 0.05}"),
            ],
            vec![],
        ),
        ("frequency: `zero_crossing_frequency` (the README's `--set frequency.kind=...`)", vec![], readme_swap()),
        (
            "controller: `impedance_controller` (Cartesian impedance, no force loop)",
            vec![("kind: hybrid_controller", "kind: impedance_controller"), (CONTROLLER_PARAMS, "")],
            vec![],
        ),
        ("plant: `point_mass` (`--set robot.kind=point_mass`)", vec![], set("robot.kind=point_mass")),
    ];
    println!("| block swapped in fig2.yaml | kappa 0.99 after (periods) | max Omega error | mean normal error in contact | path RMS alone | normal force RMS error alone | wall time of the 40 s run |");
    println!("|---|---|---|---|---|---|---|");
    let mut out = Vec::new();
    for (what, swap, o) in rows {
        let r = run(&swap, &o);
        println!(
            "| {what} | {} | {:.2} % | {:.3} deg | {:.1} mm | {:.2} N | {:.1} s |",
            periods(r.t_99),
            100.0 * r.omega_err,
            r.normal_deg,
            r.path_mm,
            r.force_n,
            r.wall_s
        );
        out.push((what, r));
    }
    let [paper, plane, zero, impedance, point] = &out[..] else { unreachable!() };
    // every alternative learns the circle and wipes it alone (tests/wipe.rs's thresholds)
    for (what, r) in &out {
        assert!(r.t_99.is_some_and(|t| t <= 8.0 * T_CIRCLE), "{what}: kappa 0.99 after {:?} s", r.t_99);
        assert!(r.path_mm < 5.0, "{what}: path {} mm RMS", r.path_mm);
        assert!(r.omega_err < 0.03, "{what}: Omega off by {}", r.omega_err);
    }
    let (paper, plane, zero, impedance, point) = (&paper.1, &plane.1, &zero.1, &impedance.1, &point.1);
    // the paper's blocks: the references the alternatives are measured against
    assert!(paper.normal_deg < 2.0 && paper.force_n < 1.0, "paper: {} deg, {} N", paper.normal_deg, paper.force_n);
    // a plane fitted to a flat table's contact points: the normal within 1 deg (eqs. (1)-(2)
    // only converge to it)
    assert!(plane.normal_deg < 1.0, "plane fit: normal off by {} deg", plane.normal_deg);
    // zero crossings of the demonstrated circle: Omega within 3 % (asserted above) without oscillators
    assert!(zero.omega_err < 0.03, "zero crossing: {}", zero.omega_err);
    // no force loop: the normal force follows from the stiffness and the learned path, so its
    // error is larger than the hybrid controller's, but bounded (the pressing stays in contact)
    assert!(impedance.force_n > paper.force_n, "impedance {} N vs hybrid {} N", impedance.force_n, paper.force_n);
    assert!(impedance.force_n < 10.0, "impedance: force error {} N of the 10 N demanded", impedance.force_n);
    // the point mass has no arm dynamics: the same learning loop (asserted above) on a plant
    // that follows the controller closely (wall time is printed, not asserted: the machine's
    // load decides it)
    assert!(point.path_mm < paper.path_mm, "point mass {} mm vs robot {} mm", point.path_mm, paper.path_mm);
}

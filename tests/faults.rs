//! `diagrams/examples/faults.yaml` end to end (issue #11): after each fault injected on the F/T
//! signal (spike, dropout, stuck, bias drift, lag), on the tool (a bump) and on the surface
//! (raised, another material), the robot recovers: kappa back to 1, in contact, the normal force
//! within 1 N RMS of its target, within a bounded time, and no joint limit reached. A dead F/T
//! sensor must not be recovered from: the robot ends in the supervisor's safe stop.

mod common;

use common::metrics::{rms, Run};

/// Each fault: name, onset, end (s).
const FAULTS: [(&str, f64, f64); 8] = [
    ("spike 100 N, 20 ms", 40.0, 40.02),
    ("dropout 100 ms", 50.0, 50.1),
    ("stuck 100 ms", 60.0, 60.1),
    ("bias 2 N/s, 1 s", 70.0, 71.0),
    ("lag 20 ms for 2 s", 80.0, 82.0),
    ("bump 30 N sideways, 0.2 s", 90.0, 90.2),
    ("table raised 5 mm in 0.5 s", 100.0, 100.5),
    ("material: stiffness x2, friction x2", 110.0, 110.0),
];

/// The F/T sensor dies (reads zero) from this time to the end (s).
const SENSOR_DEAD: f64 = 120.0;

/// The supervisor's `contact_timeout` in faults.yaml (s) and the normal estimator's debounce.
const CONTACT_TIMEOUT: f64 = 3.0;
const DEBOUNCE: f64 = 0.8;

/// Lift of the safe stop (m) and its duration (s): 15 lift / (8 speed), speed 0.05 m/s.
const LIFT: f64 = 0.10;
const LIFT_TIME: f64 = 15.0 * LIFT / (8.0 * 0.05);

/// Longest time to recover allowed after a fault ends (s).
const RECOVERY_BOUND: f64 = 8.0;

/// Window over which the force error must be within 1 N RMS once recovered (s).
const SETTLED: f64 = 1.5;

/// Normal force error, as the metrics contract defines it: dot(F_d + F_c, n).
fn force_err(run: &Run, t: f64) -> f64 {
    (run.v3("/rotation/F_d", t) + run.v3("/ft/F_c", t)).dot(&run.v3("/surface/normal", t))
}

/// First time after `from` when kappa >= 0.99, the contact is on and the force error over the
/// next [`SETTLED`] s is within 1 N RMS.
fn recovered(run: &Run, from: f64) -> Option<(f64, f64)> {
    run.times("/kappa/kappa", from, from + RECOVERY_BOUND).into_iter().find_map(|t| {
        if run.f("/kappa/kappa", t) < 0.99 || run.f("/normal/contact", t) < 0.5 {
            return None;
        }
        let errs: Vec<f64> = run.times("/ft/F_c", t, t + SETTLED).iter().map(|&s| force_err(run, s)).collect();
        let e = rms(&errs);
        (e <= 1.0).then_some((t, e))
    })
}

#[test]
fn the_robot_recovers_from_each_fault_and_stops_safely_when_the_sensor_dies() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::run_recorded("diagrams/examples/faults.yaml", &[], dir.path(), None);
    let run = Run { rec: pa_graph_engine::record::read(&file).unwrap() };
    // The faults did reach the loop: the spike in the loop's force, the bump on the tool, the
    // table's new height and material.
    let seen = run.v3("/fault/y", 40.01).z - run.v3("/ft/F_c", 40.01).z;
    assert!(seen > 40.0, "the spike is not in the loop's force: {seen} N");
    assert_eq!(run.at("/bump/y", 90.1)[1], 30.0, "the bump is not on the tool");
    assert!((run.v3("/surface/point", 101.0).z - 0.305).abs() < 1e-12, "the table did not rise");
    assert_eq!(run.at("/surface/material", 111.0)[0], 40000.0, "the material did not change");
    for (name, onset, end) in FAULTS {
        assert!(run.f("/kappa/kappa", onset - 0.5) >= 0.99, "{name}: the robot was not autonomous before the fault");
        let kappa_min = run
            .times("/kappa/kappa", onset, end + RECOVERY_BOUND)
            .iter()
            .map(|&t| run.f("/kappa/kappa", t))
            .fold(1.0, f64::min);
        let lost: f64 = run
            .times("/normal/contact", onset, end + RECOVERY_BOUND)
            .iter()
            .filter(|&&t| run.f("/normal/contact", t) < 0.5)
            .count() as f64
            * 0.01;
        let Some((t, e)) = recovered(&run, end) else {
            panic!(
                "{name}: no recovery within {RECOVERY_BOUND} s (kappa min {kappa_min:.2}, contact lost {lost:.2} s)"
            );
        };
        eprintln!("fault {name} at {onset} s: recovered {:.2} s after its end (kappa min {kappa_min:.2}, contact lost {lost:.2} s, force error {e:.2} N RMS)", t - end);
    }
    let limit = run.s("/robot/limit");
    assert!(limit.values.iter().all(|v| v[0] == 0.0), "a joint limit was reached");

    // The dead sensor: no safe stop before it, then one within debounce + contact_timeout.
    let mode = run.s("/supervisor/mode");
    let t_safe = mode.times.iter().zip(&mode.values).find(|(_, v)| v[0] == 3.0).map(|(t, _)| *t);
    let t_safe = t_safe.expect("no safe stop after the F/T sensor died");
    assert!(
        (SENSOR_DEAD..=SENSOR_DEAD + DEBOUNCE + CONTACT_TIMEOUT + 0.1).contains(&t_safe),
        "safe stop at {t_safe} s"
    );
    // Latched to the end; lifted off by `lift` along the normal, still, out of contact.
    let end = run.s("/robot/p").times.last().copied().unwrap();
    let settled = t_safe + LIFT_TIME + 0.5;
    assert!(end > settled + 1.0, "the run ends too soon after the safe stop");
    let mut blind: f64 = 0.0;
    for t in run.times("/robot/F_contact", SENSOR_DEAD, end) {
        blind = blind.max(run.v3("/robot/F_contact", t).norm());
    }
    for t in run.times("/robot/p", t_safe, end) {
        assert_eq!(run.f("/supervisor/mode", t), 3.0, "left the safe stop at {t} s");
    }
    for t in run.times("/robot/p", settled, end) {
        let height = -(run.v3("/robot/p", t) - run.v3("/surface/point", t)).dot(&run.v3("/surface/normal", t));
        assert!(height > 0.9 * LIFT, "{t} s: the tool is {height} m above the table");
        assert!(run.v3("/robot/F_contact", t).norm() == 0.0, "{t} s: still touching");
    }
    eprintln!(
        "F/T sensor dead at {SENSOR_DEAD} s: safe stop at {t_safe:.2} s ({:.2} s later), lifted {LIFT} m; largest true contact force meanwhile {blind:.1} N",
        t_safe - SENSOR_DEAD
    );
}

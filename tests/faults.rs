//! `diagrams/examples/faults.yaml` end to end (issue #11): after each fault injected on the F/T
//! signal, the robot recovers: kappa back to 1, in contact, the normal force within 1 N RMS of
//! its target, within a bounded time, and no joint limit reached.

mod common;

use common::metrics::{rms, Run};

/// Each fault: name, onset, end (s).
const FAULTS: [(&str, f64, f64); 4] = [
    ("spike 100 N, 20 ms", 40.0, 40.02),
    ("dropout 100 ms", 50.0, 50.1),
    ("stuck 100 ms", 60.0, 60.1),
    ("bias 2 N/s, 1 s", 70.0, 71.0),
];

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
fn the_robot_recovers_from_each_fault() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::run_recorded("diagrams/examples/faults.yaml", &[], dir.path(), None);
    let run = Run { rec: pa_graph_engine::record::read(&file).unwrap() };
    // The fault chain did corrupt the signal the loop sees (the spike is in the recording).
    let seen = run.v3("/fault/y", 40.01).z - run.v3("/ft/F_c", 40.01).z;
    assert!(seen > 40.0, "the spike is not in the loop's force: {seen} N");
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
}

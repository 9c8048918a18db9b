//! The robot's adaptive RK4 sub-stepping against a fine-step reference over the whole
//! of Experiment 1 (diagrams/wipe.yaml, 125 s, closed loop: person, learning,
//! controller): the default run (error-controlled sub-steps: one per millisecond unless
//! the local error estimate needs more) and the same diagram with at least 16 sub-steps per
//! tick, stepped side by side. Bounds (issue #10): the tool tip within 1 um and the contact
//! force within 20 mN of the reference at every tick (measured with the error control,
//! `TOL_FORCE` 3e-5 N: 0.098 um and 4.49 mN, both at t = 91.97 s; with the Runge-Kutta-Nyström
//! stage positions: 0.083 um at t = 91.384 s, 4.19 mN at t = 91.379 s; with the former stiffness
//! bound at 1.25: 0.145 um, 6.5 mN; at 4a0ddcb: 0.226 um, 1.54 mN; the old fixed 4
//! sub-steps: 0.20 um, 4.4 mN).

mod common;

use pa_graph_engine::Simulation;

const REFERENCE_SUBSTEPS: usize = 16;

/// Euclidean distance of two signals.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn adaptive_steps_follow_a_16_substep_reference_over_experiment_1() {
    let mut adaptive = Simulation::new(common::load("diagrams/wipe.yaml", &[]));
    let set = format!("robot.substeps={REFERENCE_SUBSTEPS}");
    let mut reference = Simulation::new(common::load("diagrams/wipe.yaml", &[&set]));
    assert_eq!(adaptive.ticks_total(), 125_000);
    let (mut tip, mut force, mut max_force) = (0.0f64, 0.0f64, 0.0f64);
    let (mut tip_at, mut force_at) = (0.0, 0.0);
    while !adaptive.done() {
        adaptive.step().unwrap();
        reference.step().unwrap();
        let t = adaptive.time();
        let d = distance(adaptive.value("robot.p").unwrap(), reference.value("robot.p").unwrap());
        if d > tip {
            (tip, tip_at) = (d, t);
        }
        let f_ref = reference.value("robot.F_contact").unwrap();
        let d = distance(adaptive.value("robot.F_contact").unwrap(), f_ref);
        if d > force {
            (force, force_at) = (d, t);
        }
        max_force = max_force.max(f_ref.iter().map(|x| x * x).sum::<f64>().sqrt());
    }
    eprintln!(
        "vs {REFERENCE_SUBSTEPS} sub-steps: tip {:.3} um (t = {tip_at:.3} s), contact force {:.2} mN (t = {force_at:.3} s); largest force {max_force:.1} N",
        tip * 1e6,
        force * 1e3
    );
    // The run did touch the surface hard enough for the friction to matter.
    assert!(max_force > 9.0, "{max_force}");
    assert!(tip < 1e-6, "tip {tip} m off the reference at t = {tip_at}");
    assert!(force < 20e-3, "contact force {force} N off the reference at t = {force_at}");
}

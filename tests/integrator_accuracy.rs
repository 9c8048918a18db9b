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
//!
//! The contact force is compared on the ticks where both runs are in the same contact state.
//! At a touch-down the penalty damper makes the force jump (100 N s/m times the approach
//! speed: 0.69 N at the re-approach after the pause), so a tip 19 nm apart puts the first
//! contact one tick apart: those ticks (one run touching, the other not) are counted
//! instead, and must be isolated ticks (the touch-down at most one tick apart, never two in
//! a row) and few. Measured on main with the DMP's completed visits and `f_min_retaught`:
//! one such tick (t = 78.191 s, tip 18.5 nm apart); elsewhere 0.098 um and 2.69 mN.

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
    // Ticks where one run touches and the other does not, and whether the last tick was one.
    let (mut onsets, mut last_onset) = (0usize, false);
    while !adaptive.done() {
        adaptive.step().unwrap();
        reference.step().unwrap();
        let t = adaptive.time();
        let d = distance(adaptive.value("robot.p").unwrap(), reference.value("robot.p").unwrap());
        if d > tip {
            (tip, tip_at) = (d, t);
        }
        let f_ref = reference.value("robot.F_contact").unwrap();
        let f_ada = adaptive.value("robot.F_contact").unwrap();
        let touching = |f: &[f64]| f.iter().any(|x| *x != 0.0);
        let onset = touching(f_ref) != touching(f_ada);
        assert!(!(onset && last_onset), "contact states differ on two ticks in a row at t = {t}");
        last_onset = onset;
        if onset {
            onsets += 1;
        } else {
            let d = distance(f_ada, f_ref);
            if d > force {
                (force, force_at) = (d, t);
            }
        }
        max_force = max_force.max(f_ref.iter().map(|x| x * x).sum::<f64>().sqrt());
    }
    eprintln!(
        "vs {REFERENCE_SUBSTEPS} sub-steps: tip {:.3} um (t = {tip_at:.3} s), contact force {:.2} mN (t = {force_at:.3} s); largest force {max_force:.1} N; {onsets} touch-down ticks apart",
        tip * 1e6,
        force * 1e3
    );
    assert!(onsets <= 5, "{onsets} ticks with one run in contact and the other not");
    // The run did touch the surface hard enough for the friction to matter.
    assert!(max_force > 9.0, "{max_force}");
    assert!(tip < 1e-6, "tip {tip} m off the reference at t = {tip_at}");
    assert!(force < 20e-3, "contact force {force} N off the reference at t = {force_at}");
}

//! Experiment 1 (diagrams/wipe.yaml) beyond the one scripted run: other surfaces, frequencies,
//! sizes and patterns through `--set`-style overrides, each checked against the SAME thresholds
//! as tests/wipe.rs for the first demonstration and the autonomous wiping that follows it.
//!
//! Each variant replaces the operator's whole script by: approach, one `demonstrate` (ended by
//! kappa >= 0.99 held 1 s, at most 45 s), and a long `let_go`; the run is cut with
//! `duration` some seconds after the takeover, so no `grab` ever happens.
//!
//! Variants tried and left out because they miss a threshold (numbers at the time of writing):
//! - the 8 cm circle (period 3 s) on a table tilted by 25 degrees about x: Omega off by 4.1 %
//!   after 5 periods, kappa 0.99 after 9.1 periods; at a period of 4 s, Omega off by 8.2 %;
//!   about y, kappa 0.99 only after ~10 periods; at 15 and 10 degrees the robot never takes over
//!   (kappa max 0.13, Omega at 1.75 and 0.52 rad/s for 2.09). On a tilted plane the z axis moves
//!   too (standard deviation 0.08 sin(tilt) / sqrt 2: about 1 cm at 10 degrees, the variance
//!   threshold p0 of eq. (9)), and its oscillator drags Omega; below the threshold (10 degrees
//!   with a 5 cm circle, or 5 degrees with 8 cm) everything passes.
//! - the circle of 6 cm at a period of 2 s (12 N): Omega off by 4.8 % at 5 periods (10 s) and
//!   kappa 0.99 after 9.7 periods (the learning takes about as many seconds, not periods, as
//!   for the 3 s circle); normal force 1.17 N RMS.
//! - the 8 cm circle at 3 s on the vertical window: normal force 1.064 N RMS (1.057 N at 8 N);
//!   everything else passes (Omega 0.9 %, kappa at 5.8 periods, path 1.3 mm).

mod common;

use common::metrics::{mean, path_rms, rms, Run};
use pa_graph_engine::record;
use std::f64::consts::TAU;

/// Runs wipe.yaml with the overrides `set` for `duration` seconds.
fn run(set: &[&str], duration: f64) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let path = common::run_recorded("diagrams/wipe.yaml", set, dir.path(), Some(duration));
    Run { rec: record::read(&path).unwrap() }
}

/// The operator's script: approach, demonstrate `demo` (flow-mapping fields without braces),
/// then hands off for the rest of the run.
fn script(demo: &str) -> String {
    format!(
        "operator.script=[{{do: approach}}, {{do: demonstrate, {demo}, until_kappa: 0.99, hold_time: 1.0, \
         max_duration: 45.0}}, {{do: let_go, duration: 100.0}}]"
    )
}

/// Runs one variant and checks the thresholds of tests/wipe.rs for its first part.
fn check_variant(name: &str, set: &[&str], period: f64, duration: f64) {
    let r = run(set, duration);
    let end = *r.s("/kappa/kappa").times.last().unwrap();
    let t_demo = r.first("/operator/phase", 0.0, |p| p == 1.0).expect("a demonstration");
    let t_alone = r.first("/operator/phase", t_demo, |p| p == 2.0);
    eprintln!("[{name}] events: demo {t_demo:.2} alone {t_alone:?} end {end:.2}");
    let Some(t_alone) = t_alone else {
        let t_99 = r.first("/kappa/kappa", t_demo, |k| k >= 0.99);
        panic!(
            "[{name}] never let go: kappa max {:.3}, first >= 0.99 at {t_99:?}, final {:.3}, Omega final {:.4} (target {:.4})",
            max_of(&r, "/kappa/kappa", t_demo, end),
            r.f("/kappa/kappa", end),
            r.f("/frequency/Omega", end),
            TAU / period
        );
    };
    // Autonomous wiping long enough to be judged: at least 5 s after the settling second, as the
    // 6 s let-go of tests/wipe.rs.
    assert!(end - (t_alone + 1.0) >= 5.0, "[{name}] only {:.2} s alone", end - t_alone);

    // A trace, one sample a second: relative Omega error (%) and kappa.
    let mut trace = String::new();
    let mut t = t_demo;
    while t <= end {
        let e = 100.0 * (r.f("/frequency/Omega", t) - TAU / period) / (TAU / period);
        trace += &format!(" {:.0}:{e:+.1}%/{:.2}", t - t_demo, r.f("/kappa/kappa", t));
        t += 1.0;
    }
    eprintln!("[{name}] trace (s after demo: Omega error / kappa):{trace}");

    // Omega within 3 % of 2 pi / period from 5 periods after the demonstration's start on.
    let w = TAU / period;
    let mut worst_demo: f64 = 0.0;
    for t in r.times("/frequency/Omega", t_demo + 5.0 * period, t_alone) {
        worst_demo = worst_demo.max((r.f("/frequency/Omega", t) - w).abs() / w);
    }
    let mut worst_all: f64 = 0.0;
    for t in r.times("/frequency/Omega", t_demo + 5.0 * period, end) {
        worst_all = worst_all.max((r.f("/frequency/Omega", t) - w).abs() / w);
    }
    eprintln!(
        "[{name}] Omega: worst relative error {worst_demo:.4} until the let-go, {worst_all:.4} to the end \
         (target {w:.4} rad/s, final {:.4})",
        r.f("/frequency/Omega", end)
    );

    // kappa reaches 0.99 within 8 periods of the demonstration's start.
    let t_99 = r.first("/kappa/kappa", t_demo, |k| k >= 0.99);
    match t_99 {
        Some(t) => eprintln!("[{name}] kappa 0.99 after {:.2} s = {:.2} periods", t - t_demo, (t - t_demo) / period),
        None => eprintln!("[{name}] kappa never reached 0.99 (max {:.3})", max_of(&r, "/kappa/kappa", t_demo, end)),
    }

    // Alone: path within 5 mm RMS of the demonstrated path, normal force within 1 N RMS of the
    // desired, mean normal force within 1 N of the demonstrated mean.
    let demonstrated = r.points("/operator/target", t_alone - 2.0 * period, t_alone);
    let alone = r.points("/robot/p", t_alone + 1.0, end);
    let path_err = path_rms(&alone, &demonstrated);
    let normal_force = |t: f64| -r.v3("/ft/F_c", t).dot(&r.v3("/surface/normal", t));
    let desired_force = |t: f64| r.v3("/rotation/F_d", t).dot(&r.v3("/surface/normal", t));
    let ts_alone = r.times("/ft/F_c", t_alone + 1.0, end);
    let force_err = rms(&ts_alone.iter().map(|&t| normal_force(t) - desired_force(t)).collect::<Vec<_>>());
    let mean_alone = mean(&ts_alone.iter().map(|&t| normal_force(t)).collect::<Vec<_>>());
    let ts_demo = r.times("/ft/F_c", t_demo + 2.0 * period, t_alone);
    let mean_demo = mean(&ts_demo.iter().map(|&t| normal_force(t)).collect::<Vec<_>>());
    eprintln!(
        "[{name}] alone: path {:.2} mm RMS, force error {force_err:.3} N RMS, mean force {mean_alone:.2} N \
         (demonstrated {mean_demo:.2} N), kappa min {:.3}",
        path_err * 1e3,
        min_of(&r, "/kappa/kappa", t_alone + 1.0, end)
    );

    assert!(worst_demo < 0.03, "[{name}] Omega off by {worst_demo} before the let-go");
    assert!(worst_all < 0.03, "[{name}] Omega off by {worst_all} while alone");
    let t_99 = t_99.unwrap_or_else(|| panic!("[{name}] kappa never reached 0.99"));
    assert!(t_99 - t_demo <= 8.0 * period, "[{name}] kappa 0.99 after {:.2} periods", (t_99 - t_demo) / period);
    assert!(path_err < 5e-3, "[{name}] path {path_err} m RMS");
    assert!(force_err < 1.0, "[{name}] force error {force_err} N RMS");
    assert!((mean_alone - mean_demo).abs() < 1.0, "[{name}] mean force {mean_alone} vs {mean_demo} N");
}

fn max_of(r: &Run, topic: &str, from: f64, to: f64) -> f64 {
    r.times(topic, from, to).iter().map(|&t| r.f(topic, t)).fold(f64::NEG_INFINITY, f64::max)
}

fn min_of(r: &Run, topic: &str, from: f64, to: f64) -> f64 {
    r.times(topic, from, to).iter().map(|&t| r.f(topic, t)).fold(f64::INFINITY, f64::min)
}

/// A table tilted by 10 degrees about x, a circle of 5 cm radius. (The paper's 8 cm circle at
/// 10 to 25 degrees fails: see the note at the top.)
#[test]
fn tilted_surface_circle() {
    let s = script("pattern: circle, size: 0.05, period: 3.0, force: 10.0");
    check_variant("tilted 10 deg, r 5 cm", &["surface.normal=[0, 0.1736, -0.9848]", &s], 3.0, 40.0);
}

/// A faster, smaller circle with a higher force on the table: period 2.5 s, radius 6 cm, 12 N.
#[test]
fn fast_small_circle() {
    let s = script("pattern: circle, size: 0.06, period: 2.5, force: 12.0");
    check_variant("fast small circle", &[&s], 2.5, 40.0);
}

/// A slower, smaller circle with a higher force on the table: period 4 s, radius 6 cm, 12 N.
#[test]
fn slow_small_circle() {
    let s = script("pattern: circle, size: 0.06, period: 4.0, force: 12.0");
    check_variant("slow small circle", &[&s], 4.0, 45.0);
}

/// An ellipse on the table: half-axes 10 and 5 cm, period 3.5 s.
#[test]
fn ellipse() {
    let s = script("pattern: ellipse, size: [0.10, 0.05], period: 3.5, force: 10.0");
    check_variant("ellipse", &[&s], 3.5, 40.0);
}

/// A vertical surface like a window: the tool starts pointing down at (0.55, 0, 0.35) and the
/// person's hand turns it to the window. Circle of 8 cm at a period of 4 s (at 3 s the normal
/// force misses the 1 N RMS bound: see the note at the top).
#[test]
fn vertical_window_circle() {
    let s = script("pattern: circle, size: 0.08, period: 4.0, force: 10.0");
    let set = ["surface.normal=[1, 0, 0]", "surface.point=[0.70, 0.0, 0.45]", &s];
    // 50 s: the approach to the window takes 10 s, and 45 s left room for kappa 0.99 within 7
    // periods only (demonstration + 1 s hold + 6 s alone), stricter than the 8 periods of the
    // other variants and of the sweep's criterion.
    check_variant("vertical window", &set, 4.0, 50.0);
}

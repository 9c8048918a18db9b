//! Closed-loop tests of the operator: a point mass on a table with penalty contact, no
//! controller (or a test "robot" that does the task by itself), all written here.

use super::*;
use pa_graph_engine::Harness;
use std::f64::consts::{PI, TAU};

const DT: f64 = 0.001;
const SUB: usize = 10;

/// The table: plane z = 0, inward normal -z, the surface block's default material.
struct Table {
    k: f64,
    d: f64,
    mu: f64,
    v_eps: f64,
}

const TABLE: Table = Table { k: 20000.0, d: 100.0, mu: 0.2, v_eps: 0.01 };

impl Table {
    fn n(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -1.0)
    }

    /// Force of the table on the point (penalty spring-damper, no pull, regularised Coulomb).
    fn force(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let n = self.n();
        let depth = p.dot(&n); // > 0 inside
        if depth <= 0.0 {
            return Vector3::zeros();
        }
        let f_n = (self.k * depth + self.d * v.dot(&n)).max(0.0);
        let vt = v - n * v.dot(&n);
        -n * f_n - vt * (self.mu * f_n / (vt.norm_squared() + self.v_eps * self.v_eps).sqrt())
    }
}

/// One recorded tick.
#[derive(Clone, Copy, Debug)]
struct Rec {
    t: f64,
    p: Vector3<f64>,
    v: Vector3<f64>,
    f_felt: f64,
    f_h: Vector3<f64>,
    target: Vector3<f64>,
    phase: f64,
    pause: bool,
}

/// Runs the operator on a 3 kg point mass starting at rest at `p0` for `duration`, with
/// `kappa(t)` and an optional robot force `robot(t, p, v, target)` added to the mass.
fn run(
    params: OperatorParams,
    p0: Vector3<f64>,
    duration: f64,
    kappa: impl Fn(f64) -> f64,
    robot: impl Fn(f64, &Vector3<f64>, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
) -> Vec<Rec> {
    let mass = 3.0;
    let mut h = Harness::with_params::<OperatorBlock>(params, DT);
    let (mut p, mut v) = (p0, Vector3::zeros());
    h.set_vec3("normal", TABLE.n()).set_vec3("point", Vector3::zeros());
    let mut out = Vec::new();
    let steps = (duration / DT).round() as usize;
    for k in 0..steps {
        let t = k as f64 * DT;
        let f_c = TABLE.force(&p, &v);
        h.set_vec3("p", p).set_vec3("v", v).set_vec3("F_c", f_c).set_f64("kappa", kappa(t)).tick();
        let f_h = h.vec3("F_h");
        let target = h.vec3("target");
        out.push(Rec {
            t,
            p,
            v,
            f_felt: -f_c.dot(&TABLE.n()),
            f_h,
            target,
            phase: h.f64("phase"),
            pause: h.bool("pause"),
        });
        let f_robot = robot(t, &p, &v, &target);
        for _ in 0..SUB {
            let a = (f_h + f_robot + TABLE.force(&p, &v)) / mass;
            v += a * (DT / SUB as f64);
            p += v * (DT / SUB as f64);
        }
    }
    out
}

fn params(script: &str) -> OperatorParams {
    serde_yaml::from_str(&format!("script:\n{script}")).unwrap()
}

/// Index of the first record at or after `from` with `phase == ph`.
fn first(rec: &[Rec], from: usize, ph: f64) -> usize {
    from + rec[from..].iter().position(|r| r.phase == ph).unwrap_or_else(|| panic!("no phase {ph} after {from}"))
}

const SCRIPT: &str = "
  - do: approach
  - do: demonstrate
    pattern: circle
    size: 0.1
    period: 2
    offset: [0.05, 0.0]
    force: 10
    force_amplitude: 2
    max_duration: 10
  - {do: let_go, duration: 1}
  - {do: grab, force: 30, duration: 0.3}
  - {do: demonstrate, pattern: figure8, size: [0.1, 0.05], period: 3, offset: [0.05, 0.0], force: 8, max_duration: 9}
  - {do: pause, duration: 1}
  - do: resume
  - {do: let_go, duration: 0.5}
";

#[test]
fn closed_loop_point_mass_follows_the_script() {
    let rec = run(params(SCRIPT), Vector3::new(0.12, 0.03, 0.04), 25.0, |_| 0.0, |_, _, _, _| Vector3::zeros());
    let c = Vector3::new(0.05, 0.0, 0.0);
    let (r, w) = (0.1, PI); // circle: radius, rad/s

    // approach: phase 0, reaches contact at the circle's start point with ~10 N, well before 10 s.
    let i_demo = first(&rec, 0, 1.0);
    let t_demo = rec[i_demo].t;
    let end = &rec[i_demo - 1];
    eprintln!(
        "approach: {t_demo:.3} s, ended {:.2} mm from the start point with {:.2} N",
        (end.p - Vector3::new(0.15, 0.0, 0.0)).norm() * 1e3,
        end.f_felt
    );
    assert!(t_demo < 5.0, "approach took {t_demo} s");
    assert!((end.p - Vector3::new(0.15, 0.0, 0.0)).norm() < 3e-3, "approach ended at {}", end.p);
    assert!((end.f_felt - 10.0).abs() < 0.5, "approach force {}", end.f_felt);
    assert!(rec[..i_demo].iter().all(|x| x.phase == 0.0 && !x.pause));

    // demonstrate (circle): target on the analytic circle after the blend (1 s); the mass follows;
    // the felt force follows 10 + 2 sin(theta).
    let i_letgo = first(&rec, i_demo, 2.0);
    assert!((rec[i_letgo].t - t_demo - 10.0).abs() < 1.5 * DT, "max_duration");
    let (mut e_pos, mut e_force, mut e_target): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut f_h_max: f64 = 0.0;
    for x in &rec[i_demo..i_letgo] {
        let tau = x.t - t_demo;
        if tau >= 1.0 {
            let th = w * tau;
            let expected = c + Vector3::new(r * th.cos(), r * th.sin(), 0.0);
            e_target = e_target.max((x.target - expected).norm());
        }
        if tau >= 3.0 {
            e_pos = e_pos.max((x.p - x.target).norm());
            e_force = e_force.max((x.f_felt - (10.0 + 2.0 * (w * tau).sin())).abs());
            f_h_max = f_h_max.max(x.f_h.norm());
        }
    }
    eprintln!(
        "circle: target error {e_target:.1e} m, tracking {:.2} mm, force {e_force:.2} N, |F_h| <= {f_h_max:.1} N",
        e_pos * 1e3
    );
    assert!(e_target < 1e-12);
    assert!(e_pos < 6e-3, "mass-target {e_pos}");
    assert!(e_force < 1.0, "force error {e_force}");

    // let_go: exactly zero force, phase 2.
    let i_grab = first(&rec, i_letgo, 1.0);
    assert!((rec[i_grab].t - rec[i_letgo].t - 1.0).abs() < 1.5 * DT);
    assert!(rec[i_letgo..i_grab].iter().all(|x| x.f_h == Vector3::zeros() && x.phase == 2.0));

    // grab: a force spike against the tool's motion (on a free 3 kg mass the push soon reverses
    // the motion and the hand's spring-damper then opposes it, so the peak stays below 30 N + D v).
    let v0 = rec[i_grab].v;
    let spike = rec[i_grab..i_grab + 300].iter().map(|x| x.f_h.norm()).fold(0.0, f64::max);
    let early = rec[i_grab + 30].f_h;
    let before = rec[i_grab - 1000..i_grab - 300].iter().map(|x| x.f_h.norm()).fold(0.0, f64::max);
    eprintln!("grab: |F_h| peak {spike:.1} N, tool speed at grab {:.3} m/s", v0.norm());
    assert!(spike > 15.0, "spike {spike}");
    assert!(early.dot(&v0) < -0.9 * early.norm() * v0.norm(), "push against the motion: {early} vs {v0}");
    assert_eq!(before, 0.0);

    // demonstrate (figure 8): target on the analytic lemniscate after the blend (1.5 s).
    let i_fig = i_grab + 300;
    assert_eq!(rec[i_fig].phase, 1.0);
    let t_fig = rec[i_fig].t;
    let i_pause = first(&rec, i_fig, 3.0);
    let (mut e_target, mut e_pos, mut e_force): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for x in &rec[i_fig..i_pause] {
        let tau = x.t - t_fig;
        let th = TAU / 3.0 * tau;
        if tau >= 1.5 {
            let expected = c + Vector3::new(0.1 * th.sin(), 0.05 * (2.0 * th).sin(), 0.0);
            e_target = e_target.max((x.target - expected).norm());
        }
        if tau >= 4.0 {
            e_pos = e_pos.max((x.p - x.target).norm());
            e_force = e_force.max((x.f_felt - 8.0).abs());
        }
    }
    eprintln!("figure8: target error {e_target:.1e} m, tracking {:.2} mm, force {e_force:.2} N", e_pos * 1e3);
    assert!(e_target < 1e-12);
    assert!(e_pos < 6e-3, "mass-target {e_pos}");
    assert!(e_force < 1.0, "force error {e_force}");

    // pause: zero force, pause = true, for 1 s; resume: pause false, hands off.
    let i_resume = i_pause + rec[i_pause..].iter().position(|x| !x.pause).unwrap();
    assert!((rec[i_resume].t - rec[i_pause].t - 1.0).abs() < 1.5 * DT);
    assert!(rec[i_pause..i_resume].iter().all(|x| x.f_h == Vector3::zeros() && x.phase == 3.0 && x.pause));
    assert_eq!(rec[i_resume].phase, 0.0);
    assert_eq!(rec[i_resume].f_h, Vector3::zeros());
    assert!(rec[i_resume + 1..].iter().all(|x| x.f_h == Vector3::zeros() && !x.pause));
    // After the script: idle.
    assert_eq!(rec.last().map(|x| x.phase), Some(0.0));
}

#[test]
fn the_person_lets_the_robot_do_the_work() {
    // A test robot that tracks the person's target stiffly and presses 10 N by itself.
    let script = "
  - do: approach
  - {do: demonstrate, pattern: ellipse, size: [0.1, 0.06], period: 2.5, force: 10, max_duration: 12}
";
    let n = TABLE.n();
    let robot_on = 6.0;
    let robot = |t: f64, p: &Vector3<f64>, v: &Vector3<f64>, target: &Vector3<f64>| {
        if t < robot_on {
            return Vector3::zeros();
        }
        let e = target - p;
        let et = e - n * e.dot(&n);
        // Tangential PD on the target (velocity damping only), plus the full pressing force.
        et * 20000.0 - (v - n * v.dot(&n)) * 50.0 + n * 10.0
    };
    let rec = run(params(script), Vector3::new(0.1, 0.0, 0.01), 16.0, |_| 0.0, robot);
    let before = rec.iter().filter(|x| x.t > 4.0 && x.t < robot_on).map(|x| x.f_h.norm()).fold(0.0, f64::max);
    let (mut f_n, mut f_t): (f64, f64) = (0.0, 0.0);
    for x in rec.iter().filter(|x| x.t > robot_on + 3.0 && x.phase == 1.0) {
        f_n = f_n.max(x.f_h.dot(&n).abs());
        f_t = f_t.max((x.f_h - n * x.f_h.dot(&n)).norm());
        assert!((x.f_felt - 10.0).abs() < 0.5, "contact force {} at {}", x.f_felt, x.t);
    }
    eprintln!("robot alone: person |F_h| {before:.1} N before, then normal {f_n:.3} N, tangential {f_t:.3} N");
    assert!(before > 8.0);
    assert!(f_n < 0.3, "person still presses {f_n} N");
    assert!(f_t < 1.5, "person still pulls {f_t} N");
}

#[test]
fn demonstrate_ends_when_kappa_has_held() {
    let script = "
  - do: approach
  - {do: demonstrate, pattern: circle, size: 0.08, period: 2, force: 10, until_kappa: 0.9, hold_time: 0.5, max_duration: 30}
  - {do: let_go, duration: 1}
";
    // kappa rises from 0 at t = 4 s to 1 at t = 6 s: reaches 0.9 at 5.8 s.
    let kappa = |t: f64| ((t - 4.0) / 2.0).clamp(0.0, 1.0);
    let rec = run(params(script), Vector3::new(0.08, 0.0, 0.01), 8.0, kappa, |_, _, _, _| Vector3::zeros());
    let i = first(&rec, 0, 2.0);
    eprintln!("let_go starts at {:.3} s (expected 6.3 s)", rec[i].t);
    assert!((rec[i].t - 6.3).abs() <= 2.5 * DT, "{}", rec[i].t);
}

#[test]
fn a_grab_holds_the_tool_until_the_robot_yields() {
    // The grab's push lasts 0.3 s; a stiff robot (kappa 1 until 1.2 s, then 0.05) keeps pulling the
    // tool along +x with 10 N while kappa > 0.1. The person holds the grab point until kappa has
    // fallen (the step ends at the first tick that sees kappa <= 0.1), not at the push's end.
    let script = "  - {do: grab, force: 20, duration: 0.3, direction: [0, 1, 0]}\n  - {do: let_go, duration: 1}\n";
    let kappa = |t: f64| if t < 1.2 { 1.0 } else { 0.05 };
    let pull = |t: f64, _: &Vector3<f64>, _: &Vector3<f64>, _: &Vector3<f64>| {
        if kappa(t) > 0.1 {
            Vector3::new(10.0, 0.0, 0.0)
        } else {
            Vector3::zeros()
        }
    };
    let p0 = Vector3::new(0.0, 0.0, 0.01);
    let rec = run(params(script), p0, 3.0, kappa, pull);
    let i_let_go = first(&rec, 0, 2.0);
    eprintln!("grab held until {:.3} s (kappa falls at 1.2 s)", rec[i_let_go].t);
    assert!((rec[i_let_go].t - 1.2).abs() <= 1.5 * DT, "{}", rec[i_let_go].t);
    let held = &rec[i_let_go - 100];
    eprintln!("held: target {} (grabbed at {p0}), F_h {}", held.target, held.f_h);
    // The push ends after 300 ticks; the grip then holds the tip where the push left it.
    let anchor = rec[300].target;
    assert!(rec[..i_let_go].iter().all(|x| x.phase == 1.0));
    assert!(rec[300..i_let_go].iter().all(|x| x.target == anchor), "the hold point moved");
    assert!((anchor - rec[299].p).norm() < 1e-3, "held {anchor} away from the tip at the push's end");
    assert!((held.f_h.x + 10.0).abs() < 0.5, "the hand holds against the robot: {}", held.f_h);
    assert!((held.p - anchor).norm() < 0.005, "the grip let the tool go to {}", held.p);

    // The robot already yielded at the push's end: the grab ends there; it never yields: the
    // person stops waiting after max_duration.
    let soft = run(params(script), p0, 3.0, |_| 0.05, |_, _, _, _| Vector3::zeros());
    assert!((soft[first(&soft, 0, 2.0)].t - 0.3).abs() <= 1.5 * DT);
    let stiff = run(
        params("  - {do: grab, force: 20, max_duration: 2}\n  - {do: let_go, duration: 1}\n"),
        p0,
        3.0,
        |_| 1.0,
        |_, _, _, _| Vector3::zeros(),
    );
    assert!((stiff[first(&stiff, 0, 2.0)].t - 2.0).abs() <= 1.5 * DT);
}

#[test]
fn tremor_is_band_limited_with_the_stated_std_and_seeded() {
    let p = |seed| -> OperatorParams {
        let mut p = params("  - {do: grab, force: 0, duration: 1000}\n");
        p.tremor_std = 0.5;
        p.tremor_hz = 8.0;
        p.seed = seed;
        p
    };
    let series = |seed| {
        let mut h = Harness::with_params::<OperatorBlock>(p(seed), DT);
        h.set_vec3("normal", TABLE.n());
        // Tip still at the grab point, no contact: F_h is the tremor alone.
        (0..200_000).map(|_| h.tick().vec3("F_h")).collect::<Vec<_>>()
    };
    let a = series(1);
    assert_eq!(a, series(1));
    assert_ne!(a[..100], series(2)[..100]);
    let n = a.len() as f64;
    let (mut s2, mut lag) = (0.0, 0.0);
    for k in 1..a.len() {
        s2 += a[k].x * a[k].x;
        lag += a[k].x * a[k - 1].x;
    }
    let sd = (s2 / n).sqrt();
    let rho = lag / s2;
    let rho_expected = (-TAU * 8.0 * DT).exp();
    eprintln!("tremor: std {sd:.3} N (0.5), lag-1 correlation {rho:.4} ({rho_expected:.4})");
    assert!((sd - 0.5).abs() < 0.05, "std {sd}");
    assert!((rho - rho_expected).abs() < 0.01, "rho {rho}");
}

#[test]
fn idle_without_script_and_block_level_validation() {
    let mut h = Harness::with_defaults::<OperatorBlock>(DT);
    h.set_vec3("p", Vector3::new(1.0, 2.0, 3.0)).run(10);
    assert_eq!(h.vec3("F_h"), Vector3::zeros());
    assert_eq!(h.vec3("target"), Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(h.f64("phase"), 0.0);
    let ctx = BuildCtx::new(DT, ".");
    let bad = params(
        "  - {do: approach}\n  - {do: demonstrate, pattern: square, size: 0.1, period: 2, force: 5, max_duration: 3}\n",
    );
    let e = OperatorBlock::build(bad, &ctx).err().unwrap();
    assert_eq!(e.param.as_deref(), Some("script[1].pattern"));
    assert!(e.message.contains("square"), "{e}");
    let light = params("  - {do: demonstrate, pattern: circle, size: 0.1, period: 2, force: 5, force_amplitude: 4.5, max_duration: 3}\n");
    let e = OperatorBlock::build(light, &ctx).err().unwrap();
    assert_eq!(e.param.as_deref(), Some("script[0].force_amplitude"));
    let e = OperatorBlock::build(OperatorParams { hand_stiffness: 0.0, ..Default::default() }, &ctx).err().unwrap();
    assert_eq!(e.param.as_deref(), Some("hand_stiffness"));
}

#[test]
fn pattern_lies_in_a_tilted_plane() {
    // Surface tilted 40 degrees about x through p_t; the tip follows the target exactly.
    let th = 40f64.to_radians();
    let n = Vector3::new(0.0, th.sin(), -th.cos());
    let pt = Vector3::new(0.5, 0.0, 0.3);
    let script = "  - {do: demonstrate, pattern: circle, size: 0.1, period: 2, offset: [0.02, -0.03], force: 10, blend: 0, max_duration: 5}\n";
    let mut h = Harness::with_params::<OperatorBlock>(params(script), DT);
    let frame = PlaneFrame::new(&n, &pt);
    let c = pt + frame.e1 * 0.02 + frame.e2 * -0.03;
    h.set_vec3("normal", n).set_vec3("point", pt).set_vec3("p", c + frame.e1 * 0.1);
    for k in 0..3000 {
        h.tick();
        let target = h.vec3("target");
        assert!((target - pt).dot(&n).abs() < 1e-12, "off the plane at tick {k}");
        assert!(((target - c).norm() - 0.1).abs() < 1e-12);
        let tau = k as f64 * DT;
        let expected = c + frame.e1 * (0.1 * (PI * tau).cos()) + frame.e2 * (0.1 * (PI * tau).sin());
        assert!((target - expected).norm() < 1e-12);
        // The hand's pull is tangential (no contact felt: the normal part is the spring-mode press).
        h.set_vec3("p", target);
    }
    // e1 is base x projected on the plane: x itself for a rotation about x.
    assert!((frame.e1 - Vector3::x()).norm() < 1e-15);
}

/// The environment blocks inside a diagram: parameters (schedule, script) come through the
/// diagram loader, ports are wired and scheduled.
const ENV_DIAGRAM: &str = "
name: env
rate: 1000
duration: 1.7
blocks:
  surface:
    kind: surface
    params:
      point: [0.5, 0.0, 0.0]
      schedule:
        - {at: 0.5, axis: [1, 0, 0], angle_deg: 40}
  tip: {kind: constant, params: {value: [0.6, 0.0, 0.0]}}
  vel: {kind: constant, params: {value: [0.0, 0.0, 0.0], type: vec3}}
  touch: {kind: constant, params: {value: [0.0, 0.0, 10.0]}}
  kappa: {kind: constant, params: {value: 0.0}}
  down: {kind: constant, params: {value: [1.0, 0.0, 0.0, 0.0], type: quat}}
  ft:
    kind: ft_sensor
    params: {bias: [0.0, 0.0, 1.0]}
    inputs: {F_contact: touch.y}
  operator:
    kind: operator
    params:
      script:
        - {do: demonstrate, pattern: circle, size: 0.1, period: 2, force: 10, max_duration: 0.2}
        - {do: let_go, duration: 0.2}
        - {do: pause, duration: 0.2}
        - do: resume
    inputs: {p: tip.y, v: vel.y, F_c: ft.F_c, kappa: kappa.y, normal: surface.normal, point: surface.point, quat: down.y, w: vel.y}
  contact: {kind: constant, params: {value: true}}
  supervisor:
    kind: task_supervisor
    inputs: {pause: operator.pause, contact: contact.y, p: tip.y, n_c: surface.normal, p_d: tip.y, v_d: vel.y, F_d: vel.y, F_c: vel.y}
";

#[test]
fn environment_blocks_run_in_a_diagram() {
    use pa_graph_engine::diagram::load_str;
    use pa_graph_engine::Simulation;
    let reg = crate::registry();
    let d = load_str(ENV_DIAGRAM, "env.yaml", std::path::Path::new("."), &reg, &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(d);
    let v3 = |s: &Simulation, name: &str| Vector3::from_column_slice(s.value(name).unwrap());
    let mut modes = Vec::new();
    for k in 0..1700 {
        sim.step().unwrap();
        let t = k as f64 * DT;
        assert_eq!(v3(&sim, "ft.F_c"), Vector3::new(0.0, 0.0, 11.0));
        let n = v3(&sim, "surface.normal");
        let th = if t >= 0.5 { 40f64.to_radians() } else { 0.0 };
        assert!((n - Vector3::new(0.0, th.sin(), -th.cos())).norm() < 1e-12);
        let phase = sim.value("operator.phase").unwrap()[0];
        let expected_phase = if t < 0.2 {
            1.0
        } else if t < 0.4 {
            2.0
        } else if t < 0.6 {
            3.0
        } else {
            0.0
        };
        assert_eq!(phase, expected_phase, "t {t}");
        modes.push(sim.value("supervisor.mode").unwrap()[0]);
    }
    // The operator's pause (0.4 s to 0.6 s) drives the supervisor: lift, then re-approach, then
    // run again on contact (the constant contact input is true: one tick of re-approach, then
    // the supervisor's 1 s blend onto the task reference, still mode 2).
    assert_eq!(modes[399], 0.0);
    assert!(modes[400..600].iter().all(|&m| m == 1.0));
    assert_eq!(modes[600], 2.0);
    let back = 600 + modes[600..].iter().position(|&m| m == 0.0).expect("back to run");
    assert!((1599..=1602).contains(&back), "run again at tick {back}");
}

#[test]
fn a_bad_script_in_a_diagram_names_the_step_and_field() {
    use pa_graph_engine::diagram::load_str;
    let reg = crate::registry();
    let text = ENV_DIAGRAM.replace("pattern: circle", "pattern: cirle");
    let e = load_str(&text, "env.yaml", std::path::Path::new("."), &reg, &[]).err().unwrap();
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(msg.contains("script[0].pattern") && msg.contains("cirle"), "{msg}");
}

/// Start of the first `demonstrate` (s) on the point mass, the sensed force carrying white
/// Gaussian noise of `noise_std` per axis (the F/T sensor's model), `tremor_std` of tremor, the
/// person feeling over `feel_tau`; `None` if the approach never ended within 12 s.
fn approach_end(noise_std: f64, tremor_std: f64, seed: u64, feel_tau: f64) -> Option<f64> {
    let mut p = params(
        "  - do: approach\n  - {do: demonstrate, pattern: circle, size: 0.08, period: 3, force: 10, max_duration: 5}\n",
    );
    p.tremor_std = tremor_std;
    p.seed = seed;
    p.feel_tau = feel_tau;
    let mass = 3.0;
    let mut h = Harness::with_params::<OperatorBlock>(p, DT);
    let mut gauss = Gaussian::new(seed + 100);
    let (mut pos, mut v) = (Vector3::new(0.12, 0.03, 0.04), Vector3::zeros());
    h.set_vec3("normal", TABLE.n()).set_vec3("point", Vector3::zeros());
    for k in 0..12_000 {
        let f_c = TABLE.force(&pos, &v) + gauss.vec3() * noise_std;
        h.set_vec3("p", pos).set_vec3("v", v).set_vec3("F_c", f_c).tick();
        if h.f64("phase") == 1.0 {
            return Some(k as f64 * DT);
        }
        let f_h = h.vec3("F_h");
        for _ in 0..SUB {
            let a = (f_h + TABLE.force(&pos, &v)) / mass;
            v += a * (DT / SUB as f64);
            pos += v * (DT / SUB as f64);
        }
    }
    None
}

/// The person notices contact and judges the approach's force on the felt force low-passed
/// over `feel_tau`: with 0.5 N of sensor noise per axis or 1 N of tremor (any seed) the
/// approach ends within 0.3 s of the noise-free one. On the raw force (`feel_tau` one
/// hundredth of a tick) 0.5 N of noise keeps it from ending (within 0.5 N of 10 N only 68 % of
/// the ticks, never 0.2 s in a row).
#[test]
fn the_approach_ends_under_sensor_noise_and_tremor() {
    let tau = OperatorParams::default().feel_tau;
    let clean = approach_end(0.0, 0.0, 1, tau).expect("noise-free approach");
    eprintln!("approach ends at {clean:.3} s without noise");
    assert!(clean < 5.0, "{clean}");
    for seed in 1..=4 {
        for (noise, tremor) in [(0.5, 0.0), (0.0, 1.0), (0.5, 1.0)] {
            let t = approach_end(noise, tremor, seed, tau);
            eprintln!("noise {noise} N, tremor {tremor} N, seed {seed}: approach ends at {t:?} s");
            let t = t.unwrap_or(f64::INFINITY);
            assert!((t - clean).abs() < 0.3, "noise {noise}, tremor {tremor}, seed {seed}: {t} vs {clean}");
        }
    }
    let raw = approach_end(0.5, 0.0, 1, 1e-5);
    eprintln!("raw force, 0.5 N of noise: approach ends at {raw:?} s");
    assert!(raw.is_none_or(|t| t > 9.9), "{raw:?}");
}

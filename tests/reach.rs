//! Every placement and tilt scenario of diagrams/sweeps/envelope.yaml is reachable by the LWR 4+
//! over its whole pattern with the tool normal to the surface: each point has a posture within
//! the joint limits (pa_graph_blocks::plant::reach), and the arm starts on the free side of the
//! surface. The table_far ellipse first shipped at p_t = (0.68, 0.10, 0.25) m is not reachable:
//! its far end needs the wrist 0.80 m from the shoulder, beyond the arm's 0.79 m; the sweep uses
//! the farthest centre along x (1 cm steps) that is. The high table's start posture (robot.q0)
//! puts the tip above the table.

mod common;

use nalgebra::{DVector, Vector3};
use pa_graph_blocks::plant::dynamics::Chain;
use pa_graph_blocks::plant::operator::pattern::{Pattern, PlaneFrame, Shape};
use pa_graph_blocks::plant::reach;
use pa_graph_blocks::plant::robot::DEFAULT_Q0;
use serde_yaml::Value;

/// LWR 4+ elbow: joint_4.
const ELBOW: Option<usize> = Some(3);

fn lwr() -> Chain {
    Chain::from_urdf_file(&common::repo("robots/kuka_lwr4plus.urdf"), "base_link", "tool_tip").unwrap()
}

/// 48 points of the pattern `shape` of sizes `a`, `b` centred at `point` on the plane.
fn pattern_points(shape: Shape, a: f64, b: f64, normal: &Vector3<f64>, point: &Vector3<f64>) -> Vec<Vector3<f64>> {
    let frame = PlaneFrame::new(normal, point);
    let pat = Pattern { shape, a, b, omega: std::f64::consts::TAU };
    (0..48).map(|k| frame.point(&frame.origin, &pat.eval(k as f64 / 48.0).0)).collect()
}

/// The smallest margin over the pattern (rad), or None if a point has no exact posture.
fn pattern_margin(
    chain: &Chain,
    shape: Shape,
    a: f64,
    b: f64,
    normal: &Vector3<f64>,
    point: &Vector3<f64>,
) -> Option<f64> {
    let n = normal.normalize();
    let q0 = DVector::from_column_slice(&DEFAULT_Q0);
    let r = reach::along(chain, &pattern_points(shape, a, b, &n, point), &n, &q0, ELBOW);
    if r.iter().all(|r| r.ok(f64::NEG_INFINITY)) {
        let worst = r.iter().min_by(|a, b| a.margin.total_cmp(&b.margin)).unwrap();
        eprintln!("  binding joint_{} at {:.1} deg", worst.joint + 1, worst.q[worst.joint].to_degrees());
        Some(worst.margin)
    } else {
        None
    }
}

fn vec3(v: &Value) -> Vector3<f64> {
    let s = v.as_str().map(str::to_string).unwrap_or_else(|| serde_yaml::to_string(v).unwrap());
    let x: Vec<f64> = serde_yaml::from_str(&s).unwrap();
    Vector3::new(x[0], x[1], x[2])
}

fn sizes(v: &Value) -> (f64, f64) {
    let s = v.as_str().map(str::to_string).unwrap_or_else(|| serde_yaml::to_string(v).unwrap());
    match serde_yaml::from_str::<Value>(&s).unwrap() {
        Value::Sequence(x) => (x[0].as_f64().unwrap(), x[1].as_f64().unwrap()),
        x => (x.as_f64().unwrap(), x.as_f64().unwrap()),
    }
}

/// (name, shape, a, b, normal, point) of a scenario's pattern.
type Surface = (String, Shape, f64, f64, Vector3<f64>, Vector3<f64>);

/// (name, start tip, normal, point) of a placement scenario.
type Start = (String, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// The envelope's placement and tilt scenarios.
fn envelope_surfaces() -> Vec<Surface> {
    let text = std::fs::read_to_string(common::repo("diagrams/sweeps/envelope.yaml")).unwrap();
    let doc: Value = serde_yaml::from_str(&text).unwrap();
    let mut out = Vec::new();
    for g in doc["groups"].as_sequence().unwrap() {
        let class = g["class"].as_str().unwrap_or("");
        if class != "placement" && class != "tilt" {
            continue;
        }
        for c in g["cases"].as_sequence().unwrap() {
            let n = vec3(&c["n"]);
            if class == "tilt" {
                // wipe.yaml's p_t, an 8 cm circle (the group's script)
                let name = format!(
                    "tilt_{}_{}",
                    c["axis"].as_str().unwrap(),
                    serde_yaml::to_string(&c["deg"]).unwrap().trim()
                );
                out.push((name, Shape::Circle, 0.08, 0.08, n, Vector3::new(0.55, 0.0, 0.30)));
            } else {
                let shape = Shape::parse(c["P"].as_str().unwrap()).unwrap();
                let (a, b) = sizes(&c["S"]);
                let name = format!("{}_{}", c["where"].as_str().unwrap(), c["P"].as_str().unwrap());
                out.push((name, shape, a, b, n, vec3(&c["pt"])));
            }
        }
    }
    out
}

#[test]
fn every_placement_and_tilt_scenario_is_reachable_with_the_tool_normal() {
    let chain = lwr();
    let scenarios = envelope_surfaces();
    assert!(scenarios.len() >= 16, "{} scenarios", scenarios.len());
    let mut bad = Vec::new();
    for (name, shape, a, b, n, pt) in &scenarios {
        let m = pattern_margin(&chain, *shape, *a, *b, n, pt);
        eprintln!("{name:24} margin {}", m.map_or("unreachable".into(), |m| format!("{:.3} rad", m)));
        if m.is_none_or(|m| m <= 0.0) {
            bad.push(name.clone());
        }
    }
    assert!(bad.is_empty(), "out of reach with the tool normal: {bad:?}");
}

#[test]
fn the_first_table_far_ellipse_is_out_of_reach_and_the_sweeps_is_the_farthest() {
    let chain = lwr();
    let down = Vector3::new(0.0, 0.0, -1.0);
    let margin = |x: f64| pattern_margin(&chain, Shape::Ellipse, 0.10, 0.05, &down, &Vector3::new(x, 0.10, 0.25));
    // the centre first shipped: the far end of the ellipse has no posture at all
    assert_eq!(margin(0.68), None);
    // the sweep's table_far: reachable with the barrier's margin, 1 cm farther is not
    let (_, _, _, _, _, pt) =
        envelope_surfaces().into_iter().find(|s| s.0 == "table_far_ellipse").expect("table_far_ellipse in the sweep");
    assert!((pt.y - 0.10).abs() < 1e-12 && (pt.z - 0.25).abs() < 1e-12, "{pt}");
    let here = margin(pt.x);
    assert!(here.is_some_and(|m| m > 0.0), "{here:?} at x = {}", pt.x);
    let farther = margin(pt.x + 0.01);
    assert!(farther.is_none(), "x = {} is reachable too: {farther:?}", pt.x + 0.01);
}

/// A scan of the table_far centre along x (run with --ignored --nocapture).
#[test]
#[ignore]
fn scan_table_far() {
    let chain = lwr();
    let down = Vector3::new(0.0, 0.0, -1.0);
    for k in 0..16 {
        let x = 0.55 + 0.01 * k as f64;
        let m = pattern_margin(&chain, Shape::Ellipse, 0.10, 0.05, &down, &Vector3::new(x, 0.10, 0.25));
        eprintln!("x = {x:.2}: {m:?}");
    }
}

/// The posture that puts the tool tip at `p` with the tool down, from the default start.
fn down_posture(chain: &Chain, p: &Vector3<f64>) -> DVector<f64> {
    let q0 = DVector::from_column_slice(&DEFAULT_Q0);
    let sol = pa_graph_blocks::plant::dynamics::ik::solve(chain, p, &-Vector3::z(), &q0, &q0, 2000);
    assert!(sol.position_error < 1e-9 && sol.axis_error < 1e-9, "{sol:?}");
    sol.q
}

/// (name, start tip, normal, point) of every placement scenario: the tip of its `robot.q0`
/// override, else of the default start.
fn placement_starts(chain: &Chain) -> Vec<Start> {
    let text = std::fs::read_to_string(common::repo("diagrams/sweeps/envelope.yaml")).unwrap();
    let doc: Value = serde_yaml::from_str(&text).unwrap();
    let mut out = Vec::new();
    for g in doc["groups"].as_sequence().unwrap() {
        if g["class"].as_str() != Some("placement") {
            continue;
        }
        let q0 = g["set"].as_sequence().unwrap().iter().filter_map(|s| s.as_str()?.strip_prefix("robot.q0=")).next();
        let q0: Vec<f64> = q0.map_or(DEFAULT_Q0.to_vec(), |s| serde_yaml::from_str(s).unwrap());
        let mut k = pa_graph_blocks::plant::dynamics::Kinematics::new(chain);
        k.update(chain, &DVector::from_vec(q0));
        let tip = k.tip(chain).pos;
        for c in g["cases"].as_sequence().unwrap() {
            let name = format!("{}_{}", c["where"].as_str().unwrap(), c["P"].as_str().unwrap());
            out.push((name, tip, vec3(&c["n"]).normalize(), vec3(&c["pt"])));
        }
    }
    out
}

#[test]
fn every_placement_starts_on_the_free_side_of_its_surface() {
    let chain = lwr();
    let starts = placement_starts(&chain);
    assert!(starts.len() >= 7);
    for (name, tip, n, pt) in &starts {
        // the inward normal points into the surface: the free side is (p - p_t) . n < 0
        let side = (tip - pt).dot(n);
        assert!(side < -0.01, "{name}: the tool starts {side:.3} m behind its surface (tip {tip})");
    }
    // the high table's start is the default start's x, y, 5 cm above the table top, tool down
    let (_, tip, _, _) = starts.iter().find(|s| s.0 == "table_high_circle").unwrap();
    assert!((tip - Vector3::new(0.55, 0.0, 0.55)).norm() < 1e-9, "{tip}");
    let q = down_posture(&chain, &Vector3::new(0.55, 0.0, 0.55));
    assert!(reach::margin(&chain, &q, ELBOW) > 0.3, "{q}");
}

//! [`Scene`]: the [`Publisher`] that turns recorded joint angles, surface and force into
//! Foxglove 3D messages on the recorder's writer thread.
//!
//! Channels (JSON, with Foxglove's published schemas, `docs/foxglove/schemas/`):
//! - `/tf`: `foxglove.FrameTransform`, one message per URDF joint (parent link -> child link)
//!   per 3D frame;
//! - `/scene`: `foxglove.SceneUpdate` with the surface (a thin square plate through the
//!   surface point, normal to it) and the F/T force (an arrow from the tool tip, 1 cm per N);
//! - `/robot_description`: the URDF once, `{"data": "<robot ...>"}` (`std_msgs/String`), for
//!   the 3D panel's URDF layer (also attached to the file).

use super::kinematics::LinkJoint;
use nalgebra::{UnitQuaternion, Vector3};
use pa_graph_engine::record::{DerivedChannel, Publisher};
use serde_json::{json, Value};

/// Foxglove's `foxglove.FrameTransform` JSON schema.
pub const FRAME_TRANSFORM_SCHEMA: &str = include_str!("../../docs/foxglove/schemas/FrameTransform.json");
/// Foxglove's `foxglove.SceneUpdate` JSON schema.
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("../../docs/foxglove/schemas/SceneUpdate.json");
/// `std_msgs/String` as a JSON schema (the robot description topic).
const STRING_SCHEMA: &str = r#"{"title":"std_msgs/String","type":"object","properties":{"data":{"type":"string"}}}"#;

/// Arrow length per newton (m/N).
pub const ARROW_M_PER_N: f64 = 0.01;
/// Side of the surface plate (m).
pub const PLATE_SIDE: f64 = 0.6;

/// The 3D scene publisher (see the module documentation).
pub struct Scene {
    /// Publish on ticks where `tick % every == 0`.
    pub every: u64,
    /// The URDF's joints.
    pub joints: Vec<LinkJoint>,
    /// The URDF text.
    pub urdf: String,
    /// The base link (the scene's frame).
    pub base: String,
    /// The tip link (the force arrow's tail).
    pub tip: String,
    /// Recorded topics: joint angles, then optionally surface normal and point, then force.
    pub topics: Topics,
}

/// The recorded topics a [`Scene`] reads.
#[derive(Clone, Debug)]
pub struct Topics {
    /// Joint angles (`vector[n]`).
    pub q: String,
    /// Surface normal and point (`vec3`, `vec3`), if shown.
    pub surface: Option<(String, String)>,
    /// A force (`vec3`, N) drawn at the tool tip, if shown.
    pub force: Option<String>,
}

fn stamp(t: u64) -> Value {
    json!({"sec": t / 1_000_000_000, "nsec": t % 1_000_000_000})
}

fn v3(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat(q: &UnitQuaternion<f64>) -> Value {
    json!({"x": q.i, "y": q.j, "z": q.k, "w": q.w})
}

fn pose(p: &Vector3<f64>, q: &UnitQuaternion<f64>) -> Value {
    json!({"position": v3(p), "orientation": quat(q)})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A scene entity with every field of Foxglove's schema (empty lists for unused primitives).
fn entity(t: u64, frame: &str, id: &str, arrows: Vec<Value>, cubes: Vec<Value>) -> Value {
    json!({
        "timestamp": stamp(t), "frame_id": frame, "id": id, "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": false, "metadata": [], "arrows": arrows, "cubes": cubes, "spheres": [],
        "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": [],
    })
}

/// The rotation taking `from` to `to` (both non-zero).
fn turn(from: &Vector3<f64>, to: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(from, to).unwrap_or_else(|| {
        // Opposite vectors: half a turn about any perpendicular axis.
        let axis = if from.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(from.cross(&axis)), std::f64::consts::PI)
    })
}

impl Scene {
    /// Every link's transform at angles `q`, as `/tf` messages.
    pub fn transforms(&self, t: u64, q: &[f64]) -> Vec<Value> {
        self.joints
            .iter()
            .map(|j| {
                let (p, r) = j.pose(q);
                json!({"timestamp": stamp(t), "parent_frame_id": j.parent, "child_frame_id": j.child,
                       "translation": v3(&p), "rotation": quat(&r)})
            })
            .collect()
    }

    /// The tip link's position in the base frame at angles `q`.
    pub fn tip_position(&self, q: &[f64]) -> Vector3<f64> {
        let (mut at, mut p, mut r) = (self.tip.as_str(), Vector3::zeros(), UnitQuaternion::identity());
        // Walk tip -> base, composing child poses from the outside in.
        while at != self.base {
            let Some(j) = self.joints.iter().find(|j| j.child == at) else { break };
            let (jp, jr) = j.pose(q);
            p = jp + jr * p;
            r = jr * r;
            at = j.parent.as_str();
        }
        let _ = r;
        p
    }

    fn scene(&self, t: u64, q: &[f64], inputs: &[&[f64]]) -> Value {
        let mut entities = Vec::new();
        let mut k = 1;
        if self.topics.surface.is_some() {
            let (n, point) = (Vector3::from_column_slice(inputs[k]), Vector3::from_column_slice(inputs[k + 1]));
            k += 2;
            let r = turn(&Vector3::z(), &n);
            let cube = json!({"pose": pose(&point, &r), "size": {"x": PLATE_SIDE, "y": PLATE_SIDE, "z": 0.002},
                              "color": color(0.6, 0.7, 0.8, 0.6)});
            entities.push(entity(t, &self.base, "surface", vec![], vec![cube]));
        }
        if self.topics.force.is_some() {
            let f = Vector3::from_column_slice(inputs[k]);
            let tip = self.tip_position(q);
            let r = if f.norm() > 1e-9 { turn(&Vector3::x(), &f) } else { UnitQuaternion::identity() };
            let arrow = json!({"pose": pose(&tip, &r), "shaft_length": f.norm() * ARROW_M_PER_N,
                               "shaft_diameter": 0.008, "head_length": 0.02, "head_diameter": 0.02,
                               "color": color(0.9, 0.2, 0.1, 1.0)});
            entities.push(entity(t, &self.base, "force", vec![arrow], vec![]));
        }
        json!({"deletions": [], "entities": entities})
    }
}

impl Publisher for Scene {
    fn channels(&self) -> Vec<DerivedChannel> {
        let c = |topic: &str, name: &str, schema: &str| DerivedChannel {
            topic: topic.into(),
            schema_name: name.into(),
            schema: schema.into(),
        };
        vec![
            c("/tf", "foxglove.FrameTransform", FRAME_TRANSFORM_SCHEMA),
            c("/scene", "foxglove.SceneUpdate", SCENE_UPDATE_SCHEMA),
            c("/robot_description", "std_msgs/String", STRING_SCHEMA),
        ]
    }

    fn inputs(&self) -> Vec<String> {
        let mut v = vec![self.topics.q.clone()];
        if let Some((n, p)) = &self.topics.surface {
            v.extend([n.clone(), p.clone()]);
        }
        v.extend(self.topics.force.clone());
        v
    }

    fn publish(&mut self, tick: u64, t: u64, inputs: &[&[f64]], emit: &mut dyn FnMut(usize, &[u8])) {
        if !tick.is_multiple_of(self.every) {
            return;
        }
        if tick == 0 {
            emit(2, json!({"data": self.urdf}).to_string().as_bytes());
        }
        let q = inputs[0];
        for tf in self.transforms(t, q) {
            emit(0, tf.to_string().as_bytes());
        }
        if self.topics.surface.is_some() || self.topics.force.is_some() {
            emit(1, self.scene(t, q, inputs).to_string().as_bytes());
        }
    }
}

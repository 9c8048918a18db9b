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
use serde::Serialize;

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

// The messages as typed structs, serialised straight to JSON text: the same bytes as the
// `serde_json::Value` trees built before (their maps sorted their keys, so every struct's fields
// are in alphabetical order), without building and dropping a tree of maps for every message
// (that was half of the recorder's writer thread on Experiment 1).

/// An empty JSON array.
type None0 = [u8; 0];

#[derive(Serialize)]
struct Stamp {
    nsec: u64,
    sec: u64,
}

fn stamp(t: u64) -> Stamp {
    Stamp { nsec: t % 1_000_000_000, sec: t / 1_000_000_000 }
}

#[derive(Serialize)]
struct V3 {
    x: f64,
    y: f64,
    z: f64,
}

fn v3(v: &Vector3<f64>) -> V3 {
    V3 { x: v.x, y: v.y, z: v.z }
}

#[derive(Serialize)]
struct Quat {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

fn quat(q: &UnitQuaternion<f64>) -> Quat {
    Quat { w: q.w, x: q.i, y: q.j, z: q.k }
}

#[derive(Serialize)]
struct Pose {
    orientation: Quat,
    position: V3,
}

fn pose(p: &Vector3<f64>, q: &UnitQuaternion<f64>) -> Pose {
    Pose { orientation: quat(q), position: v3(p) }
}

#[derive(Serialize)]
struct Color {
    a: f64,
    b: f64,
    g: f64,
    r: f64,
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { a, b, g, r }
}

/// `foxglove.FrameTransform`.
#[derive(Serialize)]
struct Transform<'a> {
    child_frame_id: &'a str,
    parent_frame_id: &'a str,
    rotation: Quat,
    timestamp: Stamp,
    translation: V3,
}

#[derive(Serialize)]
struct Cube {
    color: Color,
    pose: Pose,
    size: V3,
}

#[derive(Serialize)]
struct Arrow {
    color: Color,
    head_diameter: f64,
    head_length: f64,
    pose: Pose,
    shaft_diameter: f64,
    shaft_length: f64,
}

/// A scene entity with every field of Foxglove's schema (empty lists for unused primitives).
#[derive(Serialize)]
struct Entity<'a> {
    arrows: Vec<Arrow>,
    cubes: Vec<Cube>,
    cylinders: None0,
    frame_id: &'a str,
    frame_locked: bool,
    id: &'a str,
    lifetime: Stamp,
    lines: None0,
    metadata: None0,
    models: None0,
    spheres: None0,
    texts: None0,
    timestamp: Stamp,
    triangles: None0,
}

fn entity<'a>(t: u64, frame: &'a str, id: &'a str, arrows: Vec<Arrow>, cubes: Vec<Cube>) -> Entity<'a> {
    Entity {
        arrows,
        cubes,
        cylinders: [],
        frame_id: frame,
        frame_locked: false,
        id,
        lifetime: Stamp { nsec: 0, sec: 0 },
        lines: [],
        metadata: [],
        models: [],
        spheres: [],
        texts: [],
        timestamp: stamp(t),
        triangles: [],
    }
}

/// `foxglove.SceneUpdate`.
#[derive(Serialize)]
struct SceneUpdate<'a> {
    deletions: None0,
    entities: Vec<Entity<'a>>,
}

/// `std_msgs/String`.
#[derive(Serialize)]
struct Text<'a> {
    data: &'a str,
}

/// `value` as compact JSON into `buf` (cleared first).
fn to_json<'b>(buf: &'b mut Vec<u8>, value: &impl Serialize) -> &'b [u8] {
    buf.clear();
    // Serialising these structs to memory cannot fail.
    let _ = serde_json::to_writer(&mut *buf, value);
    buf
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
    /// Link `j`'s transform at angles `q`, as a `/tf` message.
    fn transform<'a>(t: u64, j: &'a LinkJoint, q: &[f64]) -> Transform<'a> {
        let (p, r) = j.pose(q);
        Transform {
            child_frame_id: &j.child,
            parent_frame_id: &j.parent,
            rotation: quat(&r),
            timestamp: stamp(t),
            translation: v3(&p),
        }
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

    fn scene(&self, t: u64, q: &[f64], inputs: &[&[f64]]) -> SceneUpdate<'_> {
        let mut entities = Vec::new();
        let mut k = 1;
        if self.topics.surface.is_some() {
            let (n, point) = (Vector3::from_column_slice(inputs[k]), Vector3::from_column_slice(inputs[k + 1]));
            k += 2;
            let r = turn(&Vector3::z(), &n);
            let cube = Cube {
                color: color(0.6, 0.7, 0.8, 0.6),
                pose: pose(&point, &r),
                size: V3 { x: PLATE_SIDE, y: PLATE_SIDE, z: 0.002 },
            };
            entities.push(entity(t, &self.base, "surface", vec![], vec![cube]));
        }
        if self.topics.force.is_some() {
            let f = Vector3::from_column_slice(inputs[k]);
            let tip = self.tip_position(q);
            let r = if f.norm() > 1e-9 { turn(&Vector3::x(), &f) } else { UnitQuaternion::identity() };
            let arrow = Arrow {
                color: color(0.9, 0.2, 0.1, 1.0),
                head_diameter: 0.02,
                head_length: 0.02,
                pose: pose(&tip, &r),
                shaft_diameter: 0.008,
                shaft_length: f.norm() * ARROW_M_PER_N,
            };
            entities.push(entity(t, &self.base, "force", vec![arrow], vec![]));
        }
        SceneUpdate { deletions: [], entities }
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
        let mut buf = Vec::with_capacity(1024);
        if tick == 0 {
            emit(2, to_json(&mut buf, &Text { data: &self.urdf }));
        }
        let q = inputs[0];
        for j in &self.joints {
            emit(0, to_json(&mut buf, &Self::transform(t, j, q)));
        }
        if self.topics.surface.is_some() || self.topics.force.is_some() {
            emit(1, to_json(&mut buf, &self.scene(t, q, inputs)));
        }
    }
}

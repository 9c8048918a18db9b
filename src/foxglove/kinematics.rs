//! The arm's link frames from its URDF and joint angles: one parent -> child transform per
//! URDF joint (`origin`, then the rotation about `axis` for a moving joint), for Foxglove's
//! transform tree. Independent of the simulator's lumped model (a test compares the two).

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use std::collections::BTreeMap;

/// One URDF joint as a transform from its parent link to its child link.
#[derive(Clone, Debug)]
pub struct LinkJoint {
    /// Parent link (frame id).
    pub parent: String,
    /// Child link (frame id).
    pub child: String,
    /// Origin translation (parent frame).
    pub xyz: Vector3<f64>,
    /// Origin rotation (child -> parent).
    pub rot: Matrix3<f64>,
    /// Unit axis (joint frame) and the index of its angle in `q`, for a moving joint.
    pub moving: Option<(Unit<Vector3<f64>>, usize)>,
}

/// Every joint of `urdf` below `base`; the moving ones on the path `base` -> `tip` take the
/// angles of `q` in path order (as the `robot` block numbers them).
pub fn joints(urdf: &str, base: &str, tip: &str) -> Result<Vec<LinkJoint>, String> {
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| format!("URDF is malformed: {e}"))?;
    let by_child: BTreeMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let mut path = Vec::new();
    let mut at = tip;
    while at != base {
        let j = by_child.get(at).ok_or_else(|| format!("link `{at}` is not below `{base}`"))?;
        path.push(j.name.as_str());
        at = j.parent.link.as_str();
    }
    path.reverse();
    let moving: Vec<&str> = path
        .iter()
        .copied()
        .filter(|n| robot.joints.iter().any(|j| j.name == *n && !matches!(j.joint_type, urdf_rs::JointType::Fixed)))
        .collect();
    Ok(robot
        .joints
        .iter()
        .map(|j| {
            let (o, r) = (j.origin.xyz.0, j.origin.rpy.0);
            LinkJoint {
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                xyz: Vector3::from(o),
                rot: *Rotation3::from_euler_angles(r[0], r[1], r[2]).matrix(),
                moving: moving
                    .iter()
                    .position(|n| *n == j.name)
                    .map(|i| (Unit::new_normalize(Vector3::from(j.axis.xyz.0)), i)),
            }
        })
        .collect())
}

impl LinkJoint {
    /// The child's pose in the parent frame at angles `q`: translation and rotation.
    pub fn pose(&self, q: &[f64]) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let turn = match self.moving {
            Some((axis, i)) => *Rotation3::from_axis_angle(&axis, q[i]).matrix(),
            None => Matrix3::identity(),
        };
        let rot = Rotation3::from_matrix_unchecked(self.rot * turn);
        (self.xyz, UnitQuaternion::from_rotation_matrix(&rot))
    }
}

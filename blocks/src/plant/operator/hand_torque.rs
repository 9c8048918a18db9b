//! The torque of the person's hand on the tool: the hand keeps the wiping pad flat, that is
//! the tool's +z axis along the surface's inward normal, as a person guiding a robot by its
//! wrist does without thinking.
//!
//! `T_h = sat(k_rot θ a) - d_rot (ω - (ω·n) n)`, where `θ a` (angle times unit axis) is the
//! minimal rotation taking the tool's +z axis to `n` and `sat` caps the spring torque's norm at
//! `max_torque` (a wrist turns a tilted tool at a bounded rate, about `max_torque / d_rot`). Only the tilt is held and damped: the hand
//! neither turns the tool about its own axis nor damps that rotation (the last joint is very
//! light, and the person does not care about the pad's yaw).

use nalgebra::{UnitQuaternion, Vector3};

/// The hand's torque (N m, base frame) for tool orientation `rot`, angular velocity `w`
/// (rad/s) and inward normal `n`, with stiffness `k_rot` (N m/rad), damping `d_rot`
/// (N m s/rad) and the spring's largest torque `max_torque` (N m).
pub fn hand_torque(
    k_rot: f64,
    d_rot: f64,
    max_torque: f64,
    rot: &UnitQuaternion<f64>,
    w: &Vector3<f64>,
    n: &Vector3<f64>,
) -> Vector3<f64> {
    let z = rot * Vector3::z();
    let tilt = match UnitQuaternion::rotation_between(&z, n) {
        Some(q) => q.scaled_axis(),
        // Antiparallel: turn about any axis perpendicular to z.
        None => z.cross(&Vector3::x()).try_normalize(1e-9).unwrap_or_else(Vector3::y) * std::f64::consts::PI,
    };
    let w_tilt = w - n * w.dot(n);
    let spring = tilt * k_rot;
    let cap = max_torque / spring.norm().max(max_torque);
    spring * cap - w_tilt * d_rot
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_torque_when_flat_and_still() {
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let t = hand_torque(30.0, 2.0, 5.0, &down, &Vector3::new(0.0, 0.0, 5.0), &Vector3::new(0.0, 0.0, -1.0));
        assert!(t.norm() < 1e-12, "{t}");
    }

    #[test]
    fn a_tilt_is_pulled_back_about_the_right_axis() {
        // Tool z tilted by 0.1 rad about x away from the normal -z.
        let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI + 0.1);
        let t = hand_torque(30.0, 0.0, 5.0, &rot, &Vector3::zeros(), &Vector3::new(0.0, 0.0, -1.0));
        assert!((t - Vector3::new(-3.0, 0.0, 0.0)).norm() < 1e-9, "{t}");
        // Damping acts on the tilt rate only.
        let t = hand_torque(0.0, 2.0, 5.0, &rot, &Vector3::new(1.0, 0.0, 4.0), &Vector3::new(0.0, 0.0, -1.0));
        assert!((t - Vector3::new(-2.0, 0.0, 0.0)).norm() < 1e-9, "{t}");
        // The spring's torque is capped in norm, along the same axis.
        let t = hand_torque(30.0, 0.0, 1.5, &rot, &Vector3::zeros(), &Vector3::new(0.0, 0.0, -1.0));
        assert!((t - Vector3::new(-1.5, 0.0, 0.0)).norm() < 1e-9, "{t}");
    }
}

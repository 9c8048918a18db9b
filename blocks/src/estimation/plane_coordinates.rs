//! `plane_coordinates`: a position in the estimated surface frame, `p_s = R (p - p_t)`.
//!
//! `R` is the normal estimator's base-to-task rotation (third row `n_c^T`), so `p_s[0]`
//! and `p_s[1]` are the in-plane coordinates and `p_s[2]` the coordinate along the
//! normal. Fed to the oscillators and the frequency extractor, it lets eq. (9) discard the
//! motionless normal axis whatever the surface's tilt: on a table tilted by `theta`, the
//! base z axis moves by `size sin(theta)` (1.4 cm at 10 degrees for an 8 cm circle, above
//! the 1 cm threshold of eq. (9)), while the normal coordinate moves by the contact's
//! compliance only (issue #9, class 4; README: deviations). Positions are taken from the
//! surface point `p_t` (known to the robot, Fig. 1): as the estimate `n_c` settles after the
//! first contact the frame turns, and measured from the base origin (0.6 m away) the turn
//! would move `p_s` by decimetres, a step that collapses the oscillators' frequencies
//! (measured: on a table tilted by 20 degrees about y, omega_x fell to 0 at the first
//! contact and took 18 s to recover).
//!
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `p` | in | `vec3` | m | yes (position, base frame) |
//! | `R` | in | `mat3` | 1 | yes (base to surface frame) |
//! | `point` | in | `vec3` | m | yes (the surface point `p_t`) |
//! | `p_s` | out | `vec3` | m | position in the surface frame |
//!
//! No parameters.

use nalgebra::{Matrix3, Vector3};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `p_s = R (p - p_t)`.
pub fn plane_coordinates(r: &Matrix3<f64>, p: &Vector3<f64>, p_t: &Vector3<f64>) -> Vector3<f64> {
    r * (p - p_t)
}

params! {
    /// Parameters of [`PlaneCoordinatesBlock`] (none).
    pub struct PlaneCoordinatesParams {}
}

/// `plane_coordinates` block: see the module doc.
pub struct PlaneCoordinatesBlock;

impl BlockKind for PlaneCoordinatesBlock {
    const KIND: &'static str = "plane_coordinates";
    const SUMMARY: &'static str = "p_s = R (p - p_t): a position in the estimated surface frame (in-plane, normal)";
    type Params = PlaneCoordinatesParams;

    fn build(_p: PlaneCoordinatesParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        Ok(Self)
    }
}

impl Block for PlaneCoordinatesBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::feedthrough("p", PortType::Vec3, "m", "position (base frame)"),
            InputPort::feedthrough("R", PortType::Mat3, "1", "base to surface frame, third row n_c^T"),
            InputPort::feedthrough("point", PortType::Vec3, "m", "surface point p_t"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("p_s", PortType::Vec3, "m", "position in the surface frame (in-plane, in-plane, normal)")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        y.set_vec3(0, &plane_coordinates(&u.mat3(1), &u.vec3(0), &u.vec3(2)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    /// A table tilted by 30 degrees about x: n = (0, sin 30, -cos 30). A frame with that third
    /// row maps the in-plane direction (0, cos 30, sin 30) to a zero normal coordinate and the
    /// normal to (0, 0, 1).
    #[test]
    fn the_normal_coordinate_ignores_in_plane_motion() {
        let (s, c) = (0.5, 0.75f64.sqrt());
        let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, s, -c);
        let mut h = Harness::new(PlaneCoordinatesBlock, 0.001);
        let p_t = Vector3::new(0.5, 0.0, 0.3);
        h.set_mat3("R", &r).set_vec3("point", p_t).set_vec3("p", p_t + Vector3::new(0.2, 0.1 * c, 0.1 * s)).tick();
        let p_s = h.vec3("p_s");
        assert!((p_s - Vector3::new(0.2, 0.1, 0.0)).norm() < 1e-12, "{p_s}");
        h.set_vec3("p", p_t + Vector3::new(0.0, s, -c)).tick();
        assert!((h.vec3("p_s") - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
    }
}

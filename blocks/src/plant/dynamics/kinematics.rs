//! Forward kinematics and geometric Jacobians of a [`Chain`], in the base frame.
//!
//! [`Kinematics::update`] places every moving body at configuration `q` and
//! computes what the dynamics algorithms need: each joint's motion subspace
//! `S_i = (z_i, o_i × z_i)` (unit twist of joint i, about the base origin) and each
//! body's inertia in base coordinates. No allocation after [`Kinematics::new`].
//!
//! Two shortcuts, both exact to rounding: a joint whose axis is a coordinate axis of
//! its frame (every joint of the LWR) turns its parent's rotation by combining two
//! columns (12 products instead of the general Rodrigues matrix and a 3 x 3 product);
//! and `sin q`, `cos q` come from a reference angle's by the angle-sum formula when
//! `q` is within [`TRIG_REUSE`] of it (the four RK4 stages of a tick and the next
//! ticks, until the joint has turned that far: about one `sin_cos` per joint in many
//! ticks instead of four per tick). The results depend on the sequence of calls only
//! at the level of rounding, and not at all for a repeated `q`.

use super::model::Chain;
use super::spatial::{Frame, Spatial, SpatialInertia};
use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};

/// Largest `|q - q_ref|` (rad) for which `sin q`, `cos q` are taken from the
/// reference's by the angle sum with a Taylor series of the small angle (truncation
/// below `TRIG_REUSE^9 / 9! < 3e-24`, far under the rounding of the sum).
pub const TRIG_REUSE: f64 = 0.01;

/// `(sin d, cos d)` of a small angle (`|d| <= TRIG_REUSE`) by Taylor series.
fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sin = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    let cos = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
    (sin, cos)
}

/// A joint axis that is a coordinate axis of the joint frame: its index (0 = x) and sign.
fn coordinate_axis(a: &Vector3<f64>) -> Option<(usize, f64)> {
    (0..3).find_map(|k| {
        let others_zero = (0..3).all(|o| o == k || a[o] == 0.0);
        (others_zero && a[k].abs() == 1.0).then_some((k, a[k]))
    })
}

/// How a joint turns its frame, decided once at construction: about coordinate axis
/// `A` of the joint frame (columns `B`, `C`, cyclic after `A`, turn in their plane), with
/// the axis' sign; or about a general axis (Rodrigues).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Turn {
    /// About +-x.
    X(f64),
    /// About +-y.
    Y(f64),
    /// About +-z.
    Z(f64),
    /// About a general unit axis.
    General,
}

impl Turn {
    fn of(axis: &Vector3<f64>) -> Turn {
        match coordinate_axis(axis) {
            Some((0, sign)) => Turn::X(sign),
            Some((1, sign)) => Turn::Y(sign),
            Some((2, sign)) => Turn::Z(sign),
            _ => Turn::General,
        }
    }
}

/// The joint frame `jrot` turned by the angle with sine `sin` and cosine `cos` about its
/// coordinate axis `A` of sign `sign` (`B`, `C` the next two, cyclic): columns `B` and `C`
/// turn in their plane (12 products). Returns the turned rotation and the axis in the
/// parent's coordinates. The indices are constants, so the columns stay in registers.
#[inline(always)]
fn turn_about<const A: usize, const B: usize, const C: usize>(
    jrot: &Matrix3<f64>,
    sin: f64,
    cos: f64,
    sign: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let sin = sign * sin;
    let mut rot = *jrot;
    let (rb, rc) = (jrot.column(B).into_owned(), jrot.column(C).into_owned());
    rot.set_column(B, &(rb * cos + rc * sin));
    rot.set_column(C, &(rc * cos - rb * sin));
    (rot, jrot.column(A) * sign)
}

/// `(sin q, cos q)` of a joint whose reference angle and its sine and cosine are
/// `reference`, from the reference when `q` is near it (which then stays the
/// reference), else directly (`q` the new reference).
#[inline(always)]
fn sin_cos(reference: &mut (f64, f64, f64), q: f64) -> (f64, f64) {
    let (q_ref, s_ref, c_ref) = *reference;
    let d = q - q_ref;
    if d.abs() <= TRIG_REUSE {
        let (sd, cd) = small_sin_cos(d);
        (s_ref * cd + c_ref * sd, c_ref * cd - s_ref * sd)
    } else {
        let (sin, cos) = q.sin_cos();
        *reference = (q, sin, cos);
        (sin, cos)
    }
}

/// Workspace and result of forward kinematics at one configuration.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// Pose of moving body i's frame in the base frame.
    pub body: Vec<Frame>,
    /// Unit twist of joint i in the base frame: `(z_i, o_i × z_i)`.
    pub s: Vec<Spatial>,
    /// Inertia of moving body i in the base frame.
    pub inertia: Vec<SpatialInertia>,
    /// Per joint, `K` and `K²` of the axis' cross-product matrix (Rodrigues:
    /// `R(θ) = I + sin θ K + (1 - cos θ) K²`).
    rodrigues: Vec<(Matrix3<f64>, Matrix3<f64>)>,
    /// Per joint, how it turns (a coordinate axis or a general one).
    turn: Vec<Turn>,
    /// Per joint, whether its origin has no rotation (then the joint frame keeps the
    /// parent's rotation: no 3 x 3 product). Decided at construction.
    origin_unrotated: Vec<bool>,
    /// Per joint, the reference angle and its sine and cosine (NaN: none yet).
    trig: Vec<(f64, f64, f64)>,
    /// Per body: mass, centre of mass and inertia about it, in the body frame.
    central: Vec<Central>,
}

/// A body's inertia in its own frame: mass, centre of mass and the rotational inertia
/// about the centre of mass (constant).
#[derive(Clone, Debug)]
struct Central {
    m: f64,
    c: Vector3<f64>,
    i_c: Matrix3<f64>,
}

impl Central {
    /// The body's spatial inertia in base coordinates about the base origin, its frame at
    /// `(rot, pos)`: `h = m c_B`, `I_O = R I_c R^T + m (|c_B|² E - c_B c_B^T)`, each
    /// symmetric entry computed once (`R I_c` then the upper triangle of `(R I_c) R^T`).
    #[inline(always)]
    fn in_base(&self, rot: &Matrix3<f64>, pos: &Vector3<f64>) -> SpatialInertia {
        let m = self.m;
        let c = rot * self.c + pos;
        let a = rot * self.i_c;
        let c2 = c.norm_squared();
        let mut i = Matrix3::zeros();
        for r in 0..3 {
            for s in r..3 {
                let mut v = a[(r, 0)] * rot[(s, 0)] + a[(r, 1)] * rot[(s, 1)] + a[(r, 2)] * rot[(s, 2)];
                v -= m * c[r] * c[s];
                if r == s {
                    v += m * c2;
                }
                i[(r, s)] = v;
                i[(s, r)] = v;
            }
        }
        SpatialInertia { mass: m, h: c * m, i }
    }
}

impl Kinematics {
    /// A workspace for `chain`. It keeps a copy of the chain's joint axes, body
    /// inertias and which joint origins have no rotation: build a new one if those
    /// change (the origins themselves, tip and limits are read from the chain at every
    /// call).
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        let rodrigues = chain
            .joints
            .iter()
            .map(|j| {
                let a = &j.axis;
                let k = Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
                (k, k * k)
            })
            .collect();
        let central = chain.bodies.iter().map(|b| Central { m: b.mass, c: b.com(), i_c: b.inertia_at_com() }).collect();
        Self {
            turn: chain.joints.iter().map(|j| Turn::of(&j.axis)).collect(),
            origin_unrotated: chain.joints.iter().map(|j| j.origin.rot == Matrix3::identity()).collect(),
            trig: vec![(f64::NAN, f64::NAN, f64::NAN); n],
            body: vec![Frame::identity(); n],
            s: vec![Spatial::zero(); n],
            inertia: vec![SpatialInertia::zero(); n],
            rodrigues,
            central,
        }
    }

    /// Forward kinematics at `q` (length `chain.dof()`).
    pub fn update(&mut self, chain: &Chain, q: &DVector<f64>) {
        // The sizes of the project's arms at a compile-time size (the loop unrolled, no
        // bounds checks); the same body, so the same operations in the same order.
        match self.body.len() {
            7 => self.update_n::<true>(chain, q, 7),
            6 => self.update_n::<true>(chain, q, 6),
            n => self.update_n::<true>(chain, q, n),
        }
    }

    /// The bodies' poses and the joints' twists `s` at `q`, not their inertias (`inertia`
    /// is left as it was): what the tip's and the handle's positions, velocities and
    /// Jacobians need. The same poses and twists as [`Kinematics::update`], bit for bit.
    pub fn update_frames(&mut self, chain: &Chain, q: &DVector<f64>) {
        match self.body.len() {
            7 => self.update_n::<false>(chain, q, 7),
            6 => self.update_n::<false>(chain, q, 6),
            n => self.update_n::<false>(chain, q, n),
        }
    }

    #[inline(always)]
    fn update_n<const INERTIA: bool>(&mut self, chain: &Chain, q: &DVector<f64>, n: usize) {
        let identity = Matrix3::identity();
        let joints = &chain.joints[..n];
        let q = &q.as_slice()[..n];
        let (turn, unrotated, trig) = (&self.turn[..n], &self.origin_unrotated[..n], &mut self.trig[..n]);
        let (rodrigues, central) = (&self.rodrigues[..n], &self.central[..n]);
        let (s_out, inertia, bodies) = (&mut self.s[..n], &mut self.inertia[..n], &mut self.body[..n]);
        let mut parent = Frame::identity();
        for i in 0..n {
            let j = &joints[i];
            // The joint frame, parent ∘ origin (an origin without rotation, as every URDF
            // joint of the LWR, keeps the parent's rotation: no 3 x 3 product).
            let pos = parent.rot * j.origin.pos + parent.pos;
            let jrot = if unrotated[i] { parent.rot } else { parent.rot * j.origin.rot };
            let (sin, cos) = sin_cos(&mut trig[i], q[i]);
            let (rot, z) = match turn[i] {
                Turn::X(sign) => turn_about::<0, 1, 2>(&jrot, sin, cos, sign),
                Turn::Y(sign) => turn_about::<1, 2, 0>(&jrot, sin, cos, sign),
                Turn::Z(sign) => turn_about::<2, 0, 1>(&jrot, sin, cos, sign),
                Turn::General => {
                    let (k, k2) = &rodrigues[i];
                    (jrot * (identity + k * sin + k2 * (1.0 - cos)), jrot * j.axis)
                }
            };
            s_out[i] = Spatial::new(z, pos.cross(&z));
            if INERTIA {
                inertia[i] = central[i].in_base(&rot, &pos);
            }
            let body = Frame { rot, pos };
            bodies[i] = body;
            parent = body;
        }
    }

    /// Pose of the last moving body (the link the tip and the handle are on).
    pub fn last(&self) -> &Frame {
        &self.body[self.body.len() - 1]
    }

    /// Pose of the tip frame in the base frame.
    pub fn tip(&self, chain: &Chain) -> Frame {
        self.last().compose(&chain.tip)
    }

    /// Orientation of the tip frame as a unit quaternion.
    pub fn tip_quaternion(&self, chain: &Chain) -> UnitQuaternion<f64> {
        rotation_to_quaternion(&self.tip(chain).rot)
    }

    /// A point given in the last moving body's frame, in base coordinates.
    pub fn point_on_last(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.last().point(local)
    }

    /// Geometric Jacobian (6 x n) of the last body's point `p` (base coordinates):
    /// rows 0-2 the point's linear velocity, rows 3-5 the angular velocity, both in
    /// the base frame (pinocchio's LOCAL_WORLD_ALIGNED). Writes into `j`.
    pub fn jacobian(&self, p: &Vector3<f64>, j: &mut DMatrix<f64>) {
        for (i, s) in self.s.iter().enumerate() {
            let lin = s.point_velocity(p);
            let mut col = j.column_mut(i);
            col.fixed_rows_mut::<3>(0).copy_from(&lin);
            col.fixed_rows_mut::<3>(3).copy_from(&s.ang);
        }
    }

    /// Joint torques `J(p)^T F` of a force `F` applied at the last body's point `p`
    /// (base coordinates), added to `tau`.
    pub fn add_point_force(&self, p: &Vector3<f64>, f: &Vector3<f64>, tau: &mut DVector<f64>) {
        self.add_wrench(p, f, &Vector3::zeros(), tau);
    }

    /// Adds `J^T [f; t]` to `tau`: a force `f` at point `p` of the last body plus a pure
    /// torque `t` on it (base frame), `tau_i += S_i . (p x f + t, f)`.
    pub fn add_wrench(&self, p: &Vector3<f64>, f: &Vector3<f64>, t: &Vector3<f64>, tau: &mut DVector<f64>) {
        let mut w = Spatial::force_at(p, f);
        w.ang += t;
        let tau = &mut tau.as_mut_slice()[..self.s.len()];
        for (tau_i, s) in tau.iter_mut().zip(&self.s) {
            *tau_i += s.dot(&w);
        }
    }

    /// Twist of every moving body for joint velocities `qd`: `v_i = v_{i-1} + S_i qd_i`.
    pub fn velocities(&self, qd: &DVector<f64>, v: &mut [Spatial]) {
        let mut prev = Spatial::zero();
        for (i, s) in self.s.iter().enumerate() {
            prev = prev.add_scaled(s, qd[i]);
            v[i] = prev;
        }
    }
}

/// The unit quaternion of a rotation matrix (no allocation).
pub fn rotation_to_quaternion(r: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const LWR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");

    fn lwr() -> Chain {
        Chain::from_urdf_file(Path::new(LWR), "base_link", "tool_tip").unwrap()
    }

    #[test]
    fn straight_up_at_zero() {
        let c = lwr();
        let mut k = Kinematics::new(&c);
        k.update(&c, &DVector::zeros(7));
        let tip = k.tip(&c);
        let h = 0.3105 + 0.40 + 0.39 + 0.078 + 0.12;
        assert!((tip.pos - Vector3::new(0.0, 0.0, h)).norm() < 1e-12);
        assert!((tip.rot - Matrix3::identity()).norm() < 1e-12);
    }

    #[test]
    fn elbow_bend_moves_tip_along_x() {
        // Joint 4 (axis +y) by +90 deg: the forearm points along +x.
        let c = lwr();
        let mut k = Kinematics::new(&c);
        let mut q = DVector::zeros(7);
        q[3] = std::f64::consts::FRAC_PI_2;
        k.update(&c, &q);
        let tip = k.tip(&c);
        let expected = Vector3::new(0.39 + 0.078 + 0.12, 0.0, 0.3105 + 0.40);
        assert!((tip.pos - expected).norm() < 1e-12, "{}", tip.pos);
    }

    #[test]
    fn shortcuts_agree_with_the_direct_formulas() {
        let c = lwr();
        let q = DVector::from_vec(vec![0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2]);
        let mut fresh = Kinematics::new(&c);
        fresh.update(&c, &q);
        // Reached through references a little away from q (the angle-sum path).
        let mut warm = Kinematics::new(&c);
        warm.update(&c, &q.add_scalar(0.009));
        warm.update(&c, &q);
        // The general Rodrigues turn with direct sin_cos, by hand.
        let mut parent = Frame::identity();
        for (i, j) in c.joints.iter().enumerate() {
            let joint = parent.compose(&j.origin);
            let rot = joint.rot * super::super::spatial::axis_angle(&j.axis, q[i]);
            for k in [&fresh, &warm] {
                assert!((k.body[i].rot - rot).amax() < 1e-15, "joint {i}");
                assert!((k.body[i].pos - joint.pos).amax() < 1e-15, "joint {i}");
            }
            parent = Frame { rot, pos: joint.pos };
        }
        // A repeated q gives the same numbers bit for bit.
        let before = warm.body.clone();
        warm.update(&c, &q);
        assert_eq!(warm.body, before);
        for d in [0.0, 1e-7, -3e-4, 0.01, -0.01] {
            let (s, co) = small_sin_cos(d);
            assert!((s - d.sin()).abs() <= 4.0 * f64::EPSILON * d.abs() && (co - d.cos()).abs() <= f64::EPSILON, "{d}");
        }
        assert_eq!(coordinate_axis(&Vector3::new(0.0, -1.0, 0.0)), Some((1, -1.0)));
        assert_eq!(coordinate_axis(&Vector3::new(0.6, 0.8, 0.0)), None);
    }

    /// The compile-time 7-joint instance computes what the run-time-size body does, bit
    /// for bit (from a cold start and through the angle-sum path).
    #[test]
    fn fixed_size_is_bit_identical_to_the_run_time_size() {
        let c = lwr();
        let (mut fixed, mut dynamic) = (Kinematics::new(&c), Kinematics::new(&c));
        for k in 0..4 {
            let q = DVector::from_vec(vec![0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2]).add_scalar(0.004 * k as f64);
            fixed.update(&c, &q);
            dynamic.update_n::<true>(&c, &q, std::hint::black_box(7));
            assert_eq!((&fixed.body, &fixed.s, &fixed.inertia), (&dynamic.body, &dynamic.s, &dynamic.inertia), "{k}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let c = lwr();
        let mut k = Kinematics::new(&c);
        let q = DVector::from_vec(vec![0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2]);
        k.update(&c, &q);
        let p = k.tip(&c).pos;
        let mut j = DMatrix::zeros(6, 7);
        k.jacobian(&p, &mut j);
        let eps = 1e-6;
        for i in 0..7 {
            let mut qp = q.clone();
            qp[i] += eps;
            k.update(&c, &qp);
            let pp = k.tip(&c).pos;
            let mut qm = q.clone();
            qm[i] -= eps;
            k.update(&c, &qm);
            let pm = k.tip(&c).pos;
            let fd = (pp - pm) / (2.0 * eps);
            assert!((fd - j.fixed_view::<3, 1>(0, i)).norm() < 1e-8, "column {i}");
        }
    }
}

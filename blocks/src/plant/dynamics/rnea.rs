//! Recursive Newton-Euler algorithm: inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`.
//!
//! Featherstone (2008), Table 5.1, in base coordinates: with the base accelerating
//! upwards (`a_0 = -gravity`) instead of gravity pulling down,
//! - forward: `v_i = v_{i-1} + S_i q̇_i`, `a_i = a_{i-1} + S_i q̈_i + v_i × S_i q̇_i`,
//!   `f_i = I_i a_i + v_i ×* I_i v_i`;
//! - backward: `F_i = f_i + F_{i+1}`, `τ_i = S_i · F_i`.
//!
//! With `q̈ = 0` it gives the bias `C q̇ + g`. [`gravity`] is the cheaper `q̇ = q̈ = 0` case.

use super::kinematics::Kinematics;
use super::spatial::{Spatial, SpatialInertia};
use nalgebra::{DVector, Vector3};

/// Gravity of the base frame (m/s²): z up, so gravity along -z.
pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Workspace of [`rnea`]: body twists and forces.
#[derive(Clone, Debug)]
pub struct RneaWork {
    /// Twist of each moving body (base frame), valid after [`rnea`].
    pub v: Vec<Spatial>,
    /// Momentum `I_i v_i` of each moving body (base frame), valid after [`rnea`].
    pub iv: Vec<Spatial>,
    f: Vec<Spatial>,
}

impl RneaWork {
    /// A workspace for `n` joints.
    pub fn new(n: usize) -> Self {
        Self { v: vec![Spatial::zero(); n], iv: vec![Spatial::zero(); n], f: vec![Spatial::zero(); n] }
    }
}

/// Inverse dynamics at the configuration of `kin`: writes
/// `τ = M q̈ + C(q, q̇) q̇ + g(q)` into `tau` (gravity `gravity`, base frame).
/// Pass `qdd = None` for `q̈ = 0` (the bias `C q̇ + g`).
pub fn rnea(
    kin: &Kinematics,
    qd: &DVector<f64>,
    qdd: Option<&DVector<f64>>,
    gravity: &Vector3<f64>,
    w: &mut RneaWork,
    tau: &mut DVector<f64>,
) {
    // The sizes of the project's arms at a compile-time size (unrolled, no bounds
    // checks): the same body, the same operations in the same order.
    match (kin.s.len(), qdd) {
        (7, None) => rnea_n(kin, qd, None, gravity, w, tau, 7),
        (n, qdd) => rnea_n(kin, qd, qdd, gravity, w, tau, n),
    }
}

#[inline(always)]
fn rnea_n(
    kin: &Kinematics,
    qd: &DVector<f64>,
    qdd: Option<&DVector<f64>>,
    gravity: &Vector3<f64>,
    w: &mut RneaWork,
    tau: &mut DVector<f64>,
    n: usize,
) {
    let (s_all, inertia, qd) = (&kin.s[..n], &kin.inertia[..n], &qd.as_slice()[..n]);
    let qdd = qdd.map(|a| &a.as_slice()[..n]);
    let (wv, wiv, wf) = (&mut w.v[..n], &mut w.iv[..n], &mut w.f[..n]);
    let mut v_prev = Spatial::zero();
    let mut a_prev = Spatial::new(Vector3::zeros(), -gravity);
    for i in 0..n {
        let s = &s_all[i];
        let sqd = Spatial::new(s.ang * qd[i], s.lin * qd[i]);
        let v = v_prev + sqd;
        let mut a = a_prev + v.cross_motion(&sqd);
        if let Some(qdd) = qdd {
            a = a.add_scaled(s, qdd[i]);
        }
        let iv = inertia[i].apply(&v);
        wf[i] = inertia[i].apply(&a) + v.cross_force(&iv);
        wv[i] = v;
        wiv[i] = iv;
        v_prev = v;
        a_prev = a;
    }
    let tau = &mut tau.as_mut_slice()[..n];
    let mut f = Spatial::zero();
    for i in (0..n).rev() {
        f += wf[i];
        tau[i] = s_all[i].dot(&f);
    }
}

/// Gravity torques `g(q)` at the configuration of `kin`, into `tau`.
pub fn gravity(kin: &Kinematics, gravity: &Vector3<f64>, tau: &mut DVector<f64>) {
    let a0 = Spatial::new(Vector3::zeros(), -gravity);
    let mut f = Spatial::zero();
    for i in (0..kin.s.len()).rev() {
        f += kin.inertia[i].apply(&a0);
        tau[i] = kin.s[i].dot(&f);
    }
}

/// Gravity torques `g(q)` from the composite inertias of [`super::crba::crba`]
/// (`composite[i]` the inertia of bodies `i..n`): `g_i = S_i · (I^c_i a_0)` with
/// `a_0 = (0, -gravity)`, i.e. `S_i · (h^c_i × (-gravity), -m^c_i gravity)`: no pass
/// over the bodies of its own. The same torques as [`gravity`] up to rounding.
pub fn gravity_from_composite(
    kin: &Kinematics,
    composite: &[SpatialInertia],
    gravity: &Vector3<f64>,
    tau: &mut DVector<f64>,
) {
    let up = -gravity;
    let n = kin.s.len();
    let tau = &mut tau.as_mut_slice()[..n];
    for ((tau_i, s), c) in tau.iter_mut().zip(&kin.s).zip(&composite[..n]) {
        *tau_i = s.dot(&Spatial::new(c.h.cross(&up), up * c.mass));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamics::model::Chain;

    /// The compile-time 7-joint instance of the bias computes what the run-time-size
    /// body does, bit for bit.
    #[test]
    fn fixed_size_is_bit_identical_to_the_run_time_size() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");
        let c = Chain::from_urdf_file(std::path::Path::new(path), "base_link", "tool_tip").unwrap();
        let mut k = Kinematics::new(&c);
        k.update(&c, &DVector::from_vec(vec![0.2, -0.8, 0.6, 1.1, -0.5, 0.7, 0.3]));
        let qd = DVector::from_vec(vec![0.9, -1.2, 0.4, 1.5, -2.0, 1.1, 2.5]);
        let (mut w1, mut w2) = (RneaWork::new(7), RneaWork::new(7));
        let (mut t1, mut t2) = (DVector::zeros(7), DVector::zeros(7));
        rnea(&k, &qd, None, &GRAVITY, &mut w1, &mut t1);
        rnea_n(&k, &qd, None, &GRAVITY, &mut w2, &mut t2, std::hint::black_box(7));
        assert_eq!((t1, w1.v), (t2, w2.v));
    }

    /// A planar double pendulum (point masses m1, m2 at l1, l2, joints about y):
    /// the textbook closed form of M, C q̇ and g.
    #[test]
    fn double_pendulum_closed_form() {
        let (m1, m2, l1, l2) = (1.3, 0.7, 0.5, 0.4);
        let urdf = format!(
            r#"<robot name="p">
            <link name="base"/>
            <link name="a"><inertial><origin xyz="{l1} 0 0"/><mass value="{m1}"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
            <link name="b"><inertial><origin xyz="{l2} 0 0"/><mass value="{m2}"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
            <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/></joint>
            <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><origin xyz="{l1} 0 0"/><axis xyz="0 1 0"/></joint>
            </robot>"#
        );
        let c = Chain::from_urdf_str(&urdf, "p", "base", "b").unwrap();
        let mut k = Kinematics::new(&c);
        let (q1, q2, qd1, qd2, qdd1, qdd2) = (0.4, -1.1, 0.8, -1.7, 0.3, 2.1);
        k.update(&c, &DVector::from_vec(vec![q1, q2]));
        let mut w = RneaWork::new(2);
        let mut tau = DVector::zeros(2);
        let (qd, qdd) = (DVector::from_vec(vec![qd1, qd2]), DVector::from_vec(vec![qdd1, qdd2]));
        rnea(&k, &qd, Some(&qdd), &GRAVITY, &mut w, &mut tau);
        // Angles about +y from the +x axis: x = l cos θ, z = -l sin θ; height z, gravity -z.
        let g = 9.81;
        let c2 = q2.cos();
        let m11 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
        let m12 = m2 * (l2 * l2 + l1 * l2 * c2);
        let m22 = m2 * l2 * l2;
        let hs = m2 * l1 * l2 * q2.sin();
        let cqd1 = -hs * (2.0 * qd1 * qd2 + qd2 * qd2);
        let cqd2 = hs * qd1 * qd1;
        // V = -g (m1 l1 sin q1 + m2 (l1 sin q1 + l2 sin(q1 + q2))), g_i = ∂V/∂q_i.
        let g1 = -g * (m1 * l1 * q1.cos() + m2 * (l1 * q1.cos() + l2 * (q1 + q2).cos()));
        let g2 = -g * m2 * l2 * (q1 + q2).cos();
        let t1 = m11 * qdd1 + m12 * qdd2 + cqd1 + g1;
        let t2 = m12 * qdd1 + m22 * qdd2 + cqd2 + g2;
        assert!((tau[0] - t1).abs() < 1e-12 && (tau[1] - t2).abs() < 1e-12, "{tau} vs {t1} {t2}");
        let mut gt = DVector::zeros(2);
        gravity(&k, &GRAVITY, &mut gt);
        assert!((gt[0] - g1).abs() < 1e-12 && (gt[1] - g2).abs() < 1e-12);
        let (mut m, mut comp) = (nalgebra::DMatrix::zeros(2, 2), vec![SpatialInertia::zero(); 2]);
        super::super::crba::crba(&k, &mut comp, &mut m);
        gravity_from_composite(&k, &comp, &GRAVITY, &mut gt);
        assert!((gt[0] - g1).abs() < 1e-12 && (gt[1] - g2).abs() < 1e-12);
    }
}

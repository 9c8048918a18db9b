//! `C(q, q̇)^T q̇`, the term the momentum observer needs (`ṗ = τ - g + C^T q̇ + τ_ext`
//! for the generalized momentum `p = M q̇`).
//!
//! For any C with `Ṁ = C + C^T` (pinocchio's, the Christoffel one),
//! `C^T q̇ = Ṁ q̇ - C q̇ = ∂T/∂q` (Lagrange: `C q̇ = Ṁ q̇ - ∂T/∂q`), the partial
//! derivative of the kinetic energy `T = ½ q̇^T M q̇` at fixed `q̇`. Turning joint k by
//! `δ` rigidly turns the bodies `i ≥ k` about `S_k`, which changes their twist by
//! `-δ S_k × v_{k-1}` seen in their own frame, hence
//! `(C^T q̇)_k = -H_k · (S_k × v_{k-1})`, with `H_k = Σ_{i ≥ k} I_i v_i` the momentum
//! of the subtree and `v_{k-1}` the twist of joint k's parent body (0 for the base).
//! Exact, O(n), no allocation.

use super::kinematics::Kinematics;
use super::spatial::Spatial;
use nalgebra::DVector;

/// Writes `C(q, q̇)^T q̇` into `out`, given the body twists `v` (from
/// [`Kinematics::velocities`] or [`super::rnea::RneaWork::v`]) at the same state.
pub fn ctqd(kin: &Kinematics, v: &[Spatial], out: &mut DVector<f64>) {
    let n = kin.s.len();
    let mut h = Spatial::zero();
    for k in (0..n).rev() {
        h += kin.inertia[k].apply(&v[k]);
        out[k] = if k == 0 { 0.0 } else { -h.dot(&kin.s[k].cross_motion(&v[k - 1])) };
    }
}

/// [`ctqd`] with the bodies' momenta `iv[k] = I_k v_k` given (the last
/// [`super::rnea::RneaWork`]'s at the same state): the same operations, bit for bit.
pub fn ctqd_from_momenta(kin: &Kinematics, v: &[Spatial], iv: &[Spatial], out: &mut DVector<f64>) {
    let n = kin.s.len();
    let mut h = Spatial::zero();
    for k in (0..n).rev() {
        h += iv[k];
        out[k] = if k == 0 { 0.0 } else { -h.dot(&kin.s[k].cross_motion(&v[k - 1])) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamics::crba::crba;
    use crate::plant::dynamics::model::Chain;
    use crate::plant::dynamics::spatial::SpatialInertia;
    use nalgebra::DMatrix;
    use std::path::Path;

    fn kinetic(c: &Chain, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
        let mut k = Kinematics::new(c);
        k.update(c, q);
        let mut m = DMatrix::zeros(7, 7);
        let mut comp = vec![SpatialInertia::zero(); 7];
        crba(&k, &mut comp, &mut m);
        0.5 * qd.dot(&(&m * qd))
    }

    #[test]
    fn equals_gradient_of_kinetic_energy() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");
        let c = Chain::from_urdf_file(Path::new(path), "base_link", "tool_tip").unwrap();
        let q = DVector::from_vec(vec![0.2, -0.8, 0.6, 1.1, -0.5, 0.7, 0.3]);
        let qd = DVector::from_vec(vec![0.9, -1.2, 0.4, 1.5, -2.0, 1.1, 2.5]);
        let mut k = Kinematics::new(&c);
        k.update(&c, &q);
        let mut v = vec![Spatial::zero(); 7];
        k.velocities(&qd, &mut v);
        let mut out = DVector::zeros(7);
        ctqd(&k, &v, &mut out);
        // From an RNEA's momenta at the same state: the same numbers.
        let mut w = crate::plant::dynamics::rnea::RneaWork::new(7);
        let mut tau = DVector::zeros(7);
        crate::plant::dynamics::rnea::rnea(&k, &qd, None, &nalgebra::Vector3::zeros(), &mut w, &mut tau);
        let mut from_rnea = DVector::zeros(7);
        ctqd_from_momenta(&k, &w.v, &w.iv, &mut from_rnea);
        assert_eq!(from_rnea, out);
        let eps = 1e-6;
        for i in 0..7 {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += eps;
            qm[i] -= eps;
            let fd = (kinetic(&c, &qp, &qd) - kinetic(&c, &qm, &qd)) / (2.0 * eps);
            assert!((fd - out[i]).abs() < 1e-7, "joint {i}: {fd} vs {}", out[i]);
        }
    }
}

//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)`.
//!
//! Featherstone (2008), Table 6.2, in base coordinates, where inertias simply add:
//! `I^c_i = Σ_{j ≥ i} I_j`, `M_ij = M_ji = S_i · (I^c_j S_j)` for `i ≤ j`.

use super::kinematics::Kinematics;
use super::spatial::SpatialInertia;
use nalgebra::DMatrix;

/// Writes the mass matrix at the configuration of `kin` into `m` (n x n, both
/// triangles). `composite` is a workspace of n inertias; afterwards it holds the
/// composite inertia of each subtree.
pub fn crba(kin: &Kinematics, composite: &mut [SpatialInertia], m: &mut DMatrix<f64>) {
    // The sizes of the project's arms at a compile-time size (unrolled, no bounds
    // checks): the same body, the same operations in the same order.
    match kin.s.len() {
        7 => crba_n(kin, composite, m, 7),
        n => crba_n(kin, composite, m, n),
    }
}

#[inline(always)]
fn crba_n(kin: &Kinematics, composite: &mut [SpatialInertia], m: &mut DMatrix<f64>, n: usize) {
    let (s, inertia, composite) = (&kin.s[..n], &kin.inertia[..n], &mut composite[..n]);
    let m = &mut m.as_mut_slice()[..n * n]; // column-major
    let mut acc = SpatialInertia::zero();
    for j in (0..n).rev() {
        acc += inertia[j];
        composite[j] = acc;
        let f = acc.apply(&s[j]);
        for i in 0..=j {
            let mij = s[i].dot(&f);
            m[i + n * j] = mij;
            m[j + n * i] = mij;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamics::model::Chain;
    use crate::plant::dynamics::rnea::{rnea, RneaWork};
    use nalgebra::{DVector, Vector3};
    use std::path::Path;

    #[test]
    fn columns_match_rnea_without_gravity_and_velocity() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");
        let c = Chain::from_urdf_file(Path::new(path), "base_link", "tool_tip").unwrap();
        let mut k = Kinematics::new(&c);
        k.update(&c, &DVector::from_vec(vec![0.1, 0.5, -0.3, -1.2, 0.7, 0.4, -0.6]));
        let mut m = DMatrix::zeros(7, 7);
        let mut comp = vec![SpatialInertia::zero(); 7];
        crba(&k, &mut comp, &mut m);
        let mut w = RneaWork::new(7);
        let mut tau = DVector::zeros(7);
        for i in 0..7 {
            let mut e = DVector::zeros(7);
            e[i] = 1.0;
            rnea(&k, &DVector::zeros(7), Some(&e), &Vector3::zeros(), &mut w, &mut tau);
            assert!((m.column(i) - &tau).norm() < 1e-12, "column {i}");
        }
        assert!(m.clone().cholesky().is_some());
        // The compile-time 7-joint instance computes what the run-time-size body does, bit for bit.
        let (mut m2, mut comp2) = (DMatrix::zeros(7, 7), vec![SpatialInertia::zero(); 7]);
        crba_n(&k, &mut comp2, &mut m2, std::hint::black_box(7));
        assert_eq!((m, comp), (m2, comp2));
    }
}

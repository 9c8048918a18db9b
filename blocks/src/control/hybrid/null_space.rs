//! A posture term for the redundant degrees of freedom (not in the paper).
//!
//! The paper's eqs. (18)-(20) leave the null space of a 7-joint arm undamped
//! and uncontrolled; in simulation the elbow then drifts. We add
//! `τ_n = N^T τ_0`, `τ_0 = -k_n (q - q_rest) - d_n q̇`, with the dynamically
//! consistent projector `N^T = I - J^T J^{#T}`, `J^# = M^{-1} J^T Λ`, i.e.
//! `τ_n = τ_0 - J^T Λ J M^{-1} τ_0`. By construction `τ_n` produces no
//! acceleration of the tool (`J M^{-1} τ_n = 0`), so it does not disturb the
//! hand guidance nor eqs. (19)-(20). It stays on at `κ = 0` (the posture
//! is held while the person guides the tool); for a square full-rank `J` it is 0.

use super::inertia::TaskInertia;
use nalgebra::Vector6;

/// Buffers for the posture term of `n` joints.
#[derive(Clone, Debug)]
pub struct NullSpace {
    tau0: Vec<f64>,
    y: Vec<f64>,
}

impl NullSpace {
    /// Buffers for `n` joints.
    pub fn new(n: usize) -> Self {
        Self { tau0: vec![0.0; n], y: vec![0.0; n] }
    }

    /// Adds `τ_n = N^T (-k_n (q - q_rest) - d_n q̇)` to `tau`, with `j` the `6 x n`
    /// Jacobian (column-major) and `inertia` already updated for this configuration.
    #[allow(clippy::too_many_arguments)]
    pub fn add_torque(
        &mut self,
        inertia: &TaskInertia,
        j: &[f64],
        q: &[f64],
        qdot: &[f64],
        q_rest: &[f64],
        k_n: f64,
        d_n: f64,
        tau: &mut [f64],
    ) {
        self.add_torque_n(self.tau0.len(), inertia, j, q, qdot, q_rest, k_n, d_n, tau);
    }

    /// [`Self::add_torque`] with `n` the number of joints the buffers were made for, inlined
    /// into its caller (which knows `n` at compile time for the project's arms).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn add_torque_n(
        &mut self,
        n: usize,
        inertia: &TaskInertia,
        j: &[f64],
        q: &[f64],
        qdot: &[f64],
        q_rest: &[f64],
        k_n: f64,
        d_n: f64,
        tau: &mut [f64],
    ) {
        debug_assert_eq!(n, self.tau0.len());
        let (j, tau0, y) = (&j[..6 * n], &mut self.tau0[..n], &mut self.y[..n]);
        for i in 0..n {
            tau0[i] = -k_n * (q[i] - q_rest[i]) - d_n * qdot[i];
        }
        if tau0.iter().all(|t| *t == 0.0) {
            return;
        }
        y.copy_from_slice(tau0);
        inertia.solve_m(y);
        let mut z = Vector6::zeros();
        for (r, zr) in z.iter_mut().enumerate() {
            *zr = (0..n).map(|k| j[r + 6 * k] * y[k]).sum();
        }
        let w = inertia.lambda * z;
        for k in 0..n {
            let jt_w: f64 = (0..6).map(|r| j[r + 6 * k] * w[r]).sum();
            tau[k] += tau0[k] - jt_w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn posture_torque_does_not_accelerate_the_tool() {
        let n = 7;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i == j { 0.6 } else { 0.0 });
        let m = &a * a.transpose();
        let j =
            DMatrix::from_fn(6, n, |r, c| ((r * 5 + c * 11) % 7) as f64 * 0.1 - 0.3 + if r == c { 1.0 } else { 0.0 });
        let mut ti = TaskInertia::new(n);
        ti.update(j.as_slice(), m.as_slice(), &nalgebra::Vector6::repeat(100.0));
        let q = [0.3, -0.2, 0.1, 0.5, 0.0, -0.4, 0.2];
        let qdot = [0.1, 0.0, -0.2, 0.0, 0.3, 0.0, 0.1];
        let mut tau = vec![0.0; n];
        NullSpace::new(n).add_torque(&ti, j.as_slice(), &q, &qdot, &[0.0; 7], 2.0, 0.5, &mut tau);
        let tau = DVector::from_vec(tau);
        assert!(tau.norm() > 0.1);
        // Tool acceleration caused by tau: J M^{-1} tau = 0.
        let acc = &j * m.clone().try_inverse().unwrap() * &tau;
        assert!(acc.norm() < 1e-9 * tau.norm(), "{acc}");
        // The torque is the posture torque minus its task-space part: for the
        // 1-dimensional null space, tau0 - tau lies in the range of J^T.
        let tau0 = DVector::from_fn(n, |i, _| -2.0 * q[i] - 0.5 * qdot[i]);
        let jt = j.transpose();
        let coeff = jt.clone().svd(true, true).solve(&(&tau0 - &tau), 1e-12).unwrap();
        assert!((jt * coeff - (&tau0 - &tau)).norm() < 1e-9);
    }

    #[test]
    fn square_jacobian_has_no_null_space() {
        let mut ti = TaskInertia::new(6);
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 2.0, 2.0, 0.1, 0.1, 0.1]));
        ti.update(DMatrix::<f64>::identity(6, 6).as_slice(), m.as_slice(), &nalgebra::Vector6::repeat(100.0));
        let mut tau = vec![0.0; 6];
        NullSpace::new(6).add_torque(
            &ti,
            DMatrix::<f64>::identity(6, 6).as_slice(),
            &[0.1; 6],
            &[0.2; 6],
            &[0.0; 6],
            5.0,
            1.0,
            &mut tau,
        );
        assert!(tau.iter().all(|t| t.abs() < 1e-12));
    }
}

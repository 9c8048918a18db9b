//! A joint-limit barrier (not in the paper).
//!
//! Within `margin` of a position limit, joint `i` gets
//! `τ_l,i = -k_l (q_i - (q_max,i - margin)) - d_l q̇_i` (and the mirror image at `q_min,i`),
//! the damping only while the joint moves toward the limit. It is added to the joint torque
//! directly, not through the null-space projector: where the task itself (a far, low table, a
//! window close to the base) asks for a joint beyond its range, a small error of the tool is
//! better than the arm's inelastic stop, whose velocity jump the momentum observer reads as a
//! hundreds-of-newtons `F_h` (README: deviations). Zero away from the limits.

/// Barrier gains and the limits (empty limits: off).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct JointLimits {
    /// Lower position limits (rad).
    pub q_min: Vec<f64>,
    /// Upper position limits (rad).
    pub q_max: Vec<f64>,
    /// Width of the zone before a limit where the barrier acts (rad).
    pub margin: f64,
    /// Barrier stiffness `k_l` (N m/rad).
    pub stiffness: f64,
    /// Barrier damping `d_l` (N m s/rad).
    pub damping: f64,
}

impl JointLimits {
    /// Adds the barrier torque of joints `q`, `qdot` to `tau`.
    pub fn add_torque(&self, q: &[f64], qdot: &[f64], tau: &mut [f64]) {
        if self.margin <= 0.0 {
            return;
        }
        let n = tau.len().min(self.q_min.len()).min(self.q_max.len());
        for i in 0..n {
            let (hi, lo) = (self.q_max[i] - self.margin, self.q_min[i] + self.margin);
            if q[i] > hi {
                tau[i] -= self.stiffness * (q[i] - hi) + self.damping * qdot[i].max(0.0);
            } else if q[i] < lo {
                tau[i] -= self.stiffness * (q[i] - lo) + self.damping * qdot[i].min(0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits { q_min: vec![-2.0; 2], q_max: vec![2.0; 2], margin: 0.2, stiffness: 100.0, damping: 5.0 }
    }

    #[test]
    fn pushes_back_only_near_a_limit() {
        let l = limits();
        let mut tau = [1.0, 1.0];
        l.add_torque(&[0.5, 1.79], &[1.0, 1.0], &mut tau);
        assert_eq!(tau, [1.0, 1.0], "outside the margin: untouched");
        let mut tau = [0.0, 0.0];
        l.add_torque(&[1.9, -1.95], &[0.5, 0.5], &mut tau);
        assert!((tau[0] - (-100.0 * 0.1 - 5.0 * 0.5)).abs() < 1e-12, "{tau:?}");
        // Moving away from the lower limit: the spring only.
        assert!((tau[1] - 100.0 * 0.15).abs() < 1e-12, "{tau:?}");
    }

    #[test]
    fn off_without_limits_or_margin() {
        let mut tau = [0.0; 2];
        JointLimits::default().add_torque(&[5.0, -5.0], &[1.0, 1.0], &mut tau);
        JointLimits { margin: 0.0, ..limits() }.add_torque(&[5.0, -5.0], &[1.0, 1.0], &mut tau);
        assert_eq!(tau, [0.0; 2]);
    }
}

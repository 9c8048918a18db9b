//! A joint-limit barrier (not in the paper): a braking term and a narrow spring.
//!
//! With `d_i` the distance of joint `i` to the edge of the spring zone (`q_max,i - margin - q_i`
//! toward the upper limit, the mirror image at `q_min,i`) and `u_i` its velocity toward that
//! limit:
//! - **braking**: the joint may approach no faster than it can stop at the deceleration
//!   `a_b` (`braking`) before the zone, `u_max = sqrt(2 a_b max(d_i, 0))`; above it,
//!   `τ_b,i = -M_ii r_b (u_i - u_max)` (`brake_rate` `r_b`, scaled by the joint's own inertia
//!   so the same rate is stable on the wrist and the shoulder). A joint that only *sits* near a
//!   limit, or swings toward it as slowly as a wiping pattern does, feels nothing;
//! - **spring** within `margin` of the limit: `τ_l,i = -k_l (q_i - (q_max,i - margin)) - d_l q̇_i`
//!   (the damping only while the joint moves toward the limit).
//!
//! It is added to the joint torque directly, not through the null-space projector: where the
//! task itself asks for a joint beyond its range (a far, low table, a window close to the base),
//! a small error of the tool is better than the arm's inelastic stop, whose velocity jump the
//! momentum observer reads as a hundreds-of-newtons `F_h` (README: deviations). The braking
//! term replaces the wide (0.2 rad) spring zone of the first barrier, which pushed on an elbow
//! that a reachable tool pose itself bends to within 0.06 rad of its limit (tilt_ny_25, the
//! elbow angle fixed by the shoulder-wrist distance): 12 mm path error (README: deviations).
//! The block's spring zone, 0.02 rad, is narrower than the closest approach of any reachable
//! envelope scenario (door_y_ellipse's elbow, 0.027 rad; tests/reach.rs prints them).
//! Zero away from the limits and for slow joints.

/// Barrier gains and the limits (empty limits: off).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct JointLimits {
    /// Lower position limits (rad).
    pub q_min: Vec<f64>,
    /// Upper position limits (rad).
    pub q_max: Vec<f64>,
    /// Width of the zone before a limit where the spring acts (rad).
    pub margin: f64,
    /// Spring stiffness `k_l` (N m/rad).
    pub stiffness: f64,
    /// Spring-zone damping `d_l` (N m s/rad).
    pub damping: f64,
    /// Braking deceleration `a_b` (rad/s^2; 0: no braking term).
    pub braking: f64,
    /// Braking rate `r_b` (1/s).
    pub brake_rate: f64,
}

impl JointLimits {
    /// Adds the barrier torque of joints `q`, `qdot` to `tau`; `m` is the `n x n` mass matrix
    /// (column-major; its diagonal scales the braking term).
    pub fn add_torque(&self, q: &[f64], qdot: &[f64], m: &[f64], tau: &mut [f64]) {
        if self.margin <= 0.0 && self.braking <= 0.0 {
            return;
        }
        let n = tau.len().min(self.q_min.len()).min(self.q_max.len());
        let stride = tau.len();
        for i in 0..n {
            let (hi, lo) = (self.q_max[i] - self.margin, self.q_min[i] + self.margin);
            if q[i] > hi {
                tau[i] -= self.stiffness * (q[i] - hi) + self.damping * qdot[i].max(0.0);
            } else if q[i] < lo {
                tau[i] -= self.stiffness * (q[i] - lo) + self.damping * qdot[i].min(0.0);
            }
            if self.braking > 0.0 {
                let m_ii = m.get(i + stride * i).copied().unwrap_or(0.0).max(0.0);
                // toward the upper limit (u = qdot) and toward the lower one (u = -qdot)
                for (d, u, sign) in [(hi - q[i], qdot[i], 1.0), (q[i] - lo, -qdot[i], -1.0)] {
                    let u_max = (2.0 * self.braking * d.max(0.0)).sqrt();
                    if u > u_max {
                        tau[i] -= sign * m_ii * self.brake_rate * (u - u_max);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits {
            q_min: vec![-2.0; 2],
            q_max: vec![2.0; 2],
            margin: 0.2,
            stiffness: 100.0,
            damping: 5.0,
            braking: 0.0,
            brake_rate: 0.0,
        }
    }

    const M: [f64; 4] = [2.0, 0.0, 0.0, 0.5];

    #[test]
    fn pushes_back_only_near_a_limit() {
        let l = limits();
        let mut tau = [1.0, 1.0];
        l.add_torque(&[0.5, 1.79], &[1.0, 1.0], &M, &mut tau);
        assert_eq!(tau, [1.0, 1.0], "outside the margin: untouched");
        let mut tau = [0.0, 0.0];
        l.add_torque(&[1.9, -1.95], &[0.5, 0.5], &M, &mut tau);
        assert!((tau[0] - (-100.0 * 0.1 - 5.0 * 0.5)).abs() < 1e-12, "{tau:?}");
        // Moving away from the lower limit: the spring only.
        assert!((tau[1] - 100.0 * 0.15).abs() < 1e-12, "{tau:?}");
    }

    #[test]
    fn brakes_a_joint_too_fast_to_stop_and_leaves_a_slow_one() {
        let l = JointLimits { margin: 0.05, braking: 5.0, brake_rate: 50.0, ..limits() };
        // joint 0: 0.15 rad before the zone (u_max = sqrt(1.5) = 1.22 rad/s) at 2 rad/s;
        // joint 1: as close, toward the lower limit, at 1 rad/s: slow enough.
        let (q, qd) = ([1.8, -1.8], [2.0, -1.0]);
        let mut tau = [0.0, 0.0];
        l.add_torque(&q, &qd, &M, &mut tau);
        let u_max = (2.0f64 * 5.0 * 0.15).sqrt();
        assert!((tau[0] + 2.0 * 50.0 * (2.0 - u_max)).abs() < 1e-9, "{tau:?}");
        assert_eq!(tau[1], 0.0, "{tau:?}");
        // toward the lower limit too fast: pushed up (positive torque), by M_11
        let mut tau = [0.0, 0.0];
        l.add_torque(&q, &[0.0, -2.0], &M, &mut tau);
        assert!((tau[1] - 0.5 * 50.0 * (2.0 - u_max)).abs() < 1e-9, "{tau:?}");
        // sitting still 0.01 rad before the zone: nothing
        let mut tau = [0.0, 0.0];
        l.add_torque(&[1.94, -1.94], &[0.0, 0.0], &M, &mut tau);
        assert_eq!(tau, [0.0, 0.0]);
    }

    #[test]
    fn off_without_limits_or_margin() {
        let mut tau = [0.0; 2];
        JointLimits::default().add_torque(&[5.0, -5.0], &[1.0, 1.0], &M, &mut tau);
        JointLimits { margin: 0.0, ..limits() }.add_torque(&[5.0, -5.0], &[1.0, 1.0], &M, &mut tau);
        assert_eq!(tau, [0.0; 2]);
    }
}

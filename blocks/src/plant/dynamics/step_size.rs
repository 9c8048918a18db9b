//! How many RK4 sub-steps a tick needs: a bound on the arm's fastest mode from the
//! contact's stiffness and the joint friction.
//!
//! Linearised about a state, the arm with its penalty contact is
//! `M δq̈ + C δq̇ + K δq = 0` with `C = d I + J_c^T C_v J_c`, `K = J_c^T K_c J_c`
//! (`J_c` the tip's linear Jacobian). For an eigenpair `(s, x)` (`x^* M x = 1`),
//! `s² + (x^* C x) s + x^* K x = 0`, so `|s| ≤ |x^* C x| + sqrt(|x^* K x|)`. With
//! `A = J_c M^{-1} J_c^T` the tip's inverse effective mass ([`Mobility`]),
//! `a_n = n^T A n` its normal part and `a_t` the largest eigenvalue of its tangential
//! part `P_t A P_t` (`P_t = I - n n^T`), Cauchy-Schwarz in the `M^{-1}` metric gives
//! `|s| ≤ d tr(M^{-1}) + c a_n + mu c sqrt(a_n a_t) + (mu f_n / v_eps) a_t
//!        + sqrt(k a_n + mu k sqrt(a_n a_t))`:
//! the joint damping, the normal damper, the friction's growth with the damper's
//! force, the regularised friction's viscosity at zero slip (which grows with the
//! normal force `f_n`), and the spring with the friction's growth with it.
//!
//! A sub-step `h` is kept at `|s| h ≤ STIFF_BOUND`: RK4 is stable to 2.78 on the
//! negative real axis and to 2.83 on the imaginary one, and the bound adds the joint
//! damping's mode (the light wrist) to the contact's, which are different modes. The
//! accuracy this gives over the whole of Experiment 1 against a fine-step reference
//! is checked by `tests/integrator_accuracy.rs`.

use super::contact::Surface;
use nalgebra::{Matrix3, Vector3};

/// Largest `|s| h` allowed for the bound `|s|` of the fastest mode: half RK4's stability
/// limit, for accuracy (at 2.5, stable, the contact force after Experiment 1's re-contact came
/// 38 mN off the 16-sub-step reference once the merged controller's path changed; at 1.25,
/// 6.5 mN; `tests/integrator_accuracy.rs` bounds it at 20 mN).
pub const STIFF_BOUND: f64 = 1.25;

/// Fewest sub-steps of a tick in which the tip enters or leaves the surface: the
/// penalty force has a kink at zero penetration, across which RK4's error is of
/// first order in the sub-step (measured over Experiment 1: the contact force off a
/// 16-sub-step reference by 28 mN at one re-contact with one sub-step, 4 mN with 4).
pub const CROSSING_SUBSTEPS: usize = 8;

/// Most sub-steps per tick (guards a surface without friction regularisation,
/// `v_eps = 0`, whose friction is infinitely stiff).
pub const MAX_SUBSTEPS: usize = 64;

/// The arm's mobility at one configuration: `tr(M^{-1})` (1/(kg m²)) and the tip's
/// inverse effective mass `A = J_c M^{-1} J_c^T` (1/kg).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mobility {
    /// `tr(M^{-1})`.
    pub tr_minv: f64,
    /// `J_c M^{-1} J_c^T`.
    pub a: Matrix3<f64>,
}

/// The bound on `|s|` (1/s) with the joint damping `d` and, if `f_n` is `Some`
/// (the tip in contact with a normal force `f_n` N), the surface's material.
pub fn fastest_mode(mob: &Mobility, d: f64, surface: &Surface, f_n: Option<f64>) -> f64 {
    let mut rate = d * mob.tr_minv;
    if let Some(f_n) = f_n {
        let n = &surface.normal;
        let a_n = n.dot(&(mob.a * n)).max(0.0);
        let p_t = Matrix3::identity() - n * n.transpose();
        let t = p_t * mob.a * p_t;
        // The two non-zero eigenvalues of the rank-2 `t`: sum tr, product (tr² - tr(t²)) / 2.
        let (tr, tr2) = (t.trace(), (t * t).trace());
        let a_t = (0.5 * tr + 0.5 * (2.0 * tr2 - tr * tr).max(0.0).sqrt()).max(0.0);
        let (k, c, mu) = (surface.stiffness.max(0.0), surface.damping.abs(), surface.friction.abs());
        let cross = (a_n * a_t).sqrt();
        let viscosity = if mu == 0.0 { 0.0 } else { mu * f_n.max(0.0) / surface.v_eps.max(0.0) };
        rate += c * a_n + mu * c * cross + viscosity * a_t + (k * a_n + mu * k * cross).sqrt();
    }
    rate
}

/// The normal force to plan a tick of `dt` with, from the tip's state at its start:
/// `None` if the tip stays out of the surface over the tick at its present speed,
/// else `k d_max + c max(ḋ, 0)` with `d_max` the deepest penetration on that path.
pub fn planned_normal_force(surface: &Surface, p: &Vector3<f64>, v: &Vector3<f64>, dt: f64) -> Option<f64> {
    if surface.stiffness <= 0.0 {
        return None;
    }
    let d = surface.penetration(p);
    let d_dot = v.dot(&surface.normal).max(0.0);
    let d_max = d.max(d + d_dot * dt);
    (d_max > 0.0).then_some(surface.stiffness * d_max + surface.damping * d_dot)
}

/// True if the tip at `p` moving with `v` enters or leaves the surface within `dt`
/// at its present speed.
pub fn crosses(surface: &Surface, p: &Vector3<f64>, v: &Vector3<f64>, dt: f64) -> bool {
    if surface.stiffness <= 0.0 {
        return false;
    }
    let d = surface.penetration(p);
    (d > 0.0) != (d + v.dot(&surface.normal) * dt > 0.0)
}

/// Sub-steps for a tick of `dt` with the fastest mode `rate`: at least `min`, at
/// most [`MAX_SUBSTEPS`] (and `min` if that is larger).
pub fn substeps_for(rate: f64, dt: f64, min: usize) -> usize {
    let need = (rate * dt / STIFF_BOUND).ceil();
    let need = if need.is_finite() { need.min(MAX_SUBSTEPS as f64) as usize } else { MAX_SUBSTEPS };
    need.max(min).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Surface {
        Surface::from_signals(&[0.0, 0.0, -1.0], &[0.5, 0.0, 0.3], &[20000.0, 100.0, 0.2, 0.01])
    }

    #[test]
    fn bound_is_exact_for_one_mass_on_the_spring_damper() {
        // One tip mass m along the normal, nothing tangential: a_n = 1/m, a_t = 0, so the
        // bound is c/m + sqrt(k/m), which holds |s| of m s² + c s + k = 0 for both root kinds.
        let m = 2.0;
        let mob = Mobility { tr_minv: 1.0 / m, a: Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, 1.0 / m)) };
        let s = table();
        let rate = fastest_mode(&mob, 0.0, &s, Some(10.0));
        assert!((rate - (100.0 / m + (20000.0 / m).sqrt())).abs() < 1e-9, "{rate}");
        let (b, c) = (100.0 / m, 20000.0 / m);
        let root = if b * b > 4.0 * c { (b + (b * b - 4.0 * c).sqrt()) / 2.0 } else { c.sqrt() };
        assert!(root <= rate);
        // Out of contact only the joint damping is left.
        assert_eq!(fastest_mode(&mob, 0.5, &s, None), 0.25);
    }

    #[test]
    fn friction_stiffens_with_the_normal_force_over_the_lightest_tangent() {
        let diag = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 0.37));
        let mob = Mobility { tr_minv: 100.0, a: diag };
        let s = table();
        let r10 = fastest_mode(&mob, 0.5, &s, Some(10.0));
        let r40 = fastest_mode(&mob, 0.5, &s, Some(40.0));
        // mu f_n / v_eps a_t with a_t = 4: 0.2 * 30 / 0.01 * 4 = 2400 1/s more at 40 N.
        assert!((r40 - r10 - 2400.0).abs() < 1e-9);
        // The lightest tangential direction turned within the surface: the same bound.
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7).into_inner();
        let turned = Mobility { tr_minv: 100.0, a: r * diag * r.transpose() };
        assert!((fastest_mode(&turned, 0.5, &s, Some(10.0)) - r10).abs() < 1e-9);
        // |s| h <= STIFF_BOUND: the fewest sub-steps of 1 ms that keep it.
        for r in [r10, r40] {
            let n = substeps_for(r, 1e-3, 1);
            assert!(r * 1e-3 / n as f64 <= STIFF_BOUND && (n == 1 || r * 1e-3 / (n - 1) as f64 > STIFF_BOUND));
        }
        assert!(substeps_for(r40, 1e-3, 1) > substeps_for(r10, 1e-3, 1));
        assert_eq!(substeps_for(r10, 1e-3, 4), 4);
        assert_eq!(substeps_for(f64::INFINITY, 1e-3, 1), MAX_SUBSTEPS);
        assert_eq!(substeps_for(f64::NAN, 1e-3, 1), MAX_SUBSTEPS);
    }

    #[test]
    fn planned_force_sees_an_impact_within_the_tick() {
        let s = table();
        // 0.2 mm above the table, moving down at 0.5 m/s: 0.3 mm deep by the end of 1 ms.
        let p = Vector3::new(0.5, 0.0, 0.3002);
        let f = planned_normal_force(&s, &p, &Vector3::new(0.0, 0.0, -0.5), 1e-3).unwrap();
        assert!((f - (20000.0 * 0.0003 + 100.0 * 0.5)).abs() < 1e-9, "{f}");
        // Moving away, or too slowly to arrive: no contact planned.
        assert_eq!(planned_normal_force(&s, &p, &Vector3::new(0.0, 0.0, 0.5), 1e-3), None);
        assert_eq!(planned_normal_force(&s, &p, &Vector3::new(0.0, 0.0, -0.1), 1e-3), None);
        assert_eq!(planned_normal_force(&Surface::none(), &p, &Vector3::zeros(), 1e-3), None);
        // Entering, leaving, staying out, staying in.
        assert!(crosses(&s, &p, &Vector3::new(0.0, 0.0, -0.5), 1e-3));
        assert!(!crosses(&s, &p, &Vector3::new(0.0, 0.0, -0.1), 1e-3));
        let inside = Vector3::new(0.5, 0.0, 0.2998);
        assert!(crosses(&s, &inside, &Vector3::new(0.0, 0.0, 0.5), 1e-3));
        assert!(!crosses(&s, &inside, &Vector3::new(0.0, 0.0, 0.1), 1e-3));
        assert!(!crosses(&Surface::none(), &inside, &Vector3::new(0.0, 0.0, 0.5), 1e-3));
    }
}

//! How many RK4 sub-steps a tick needs: the local error estimate over its tolerance
//! ([`error_ratio`], [`substeps_for_error`]), and, as a stability guard, a bound on the
//! arm's fastest mode from the contact's stiffness and the joint friction.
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
//! accuracy is the error estimate's; over the whole of Experiment 1 against a fine-step
//! reference it is checked by `tests/integrator_accuracy.rs`.

use super::contact::Surface;
use nalgebra::{Matrix3, Vector3};

/// Largest `|s| h` allowed for the bound `|s|` of the fastest mode: within RK4's stability
/// limit (2.78). A stability guard only: the accuracy is the error estimate's
/// ([`error_ratio`]); as an accuracy bound it cost sub-steps where the error did not need them
/// (1.25 took two sub-steps per millisecond over 87 % of Experiment 1).
pub const STIFF_BOUND: f64 = 2.5;

/// Most attempts at one step (the first, and redos with more sub-steps when the error
/// estimate exceeds its tolerance or a stage met a stiffer contact than planned).
pub const MAX_ATTEMPTS: usize = 3;

/// The next step's sub-steps aim at this fraction of the tolerance (a step is redone above 1).
pub const ERROR_SAFETY: f64 = 0.5;

/// Tolerance of the local error estimate at the tip, per sub-step (m): the accuracy
/// bound's 1 um over 100 (out of contact it never binds in Experiment 1: those ticks take
/// one sub-step).
pub const TOL_TIP: f64 = 1e-8;

/// Tolerance of the local error estimate in contact force, per sub-step (N). Measured
/// over Experiment 1 against the 16-sub-step reference (`tests/integrator_accuracy.rs`,
/// bound 20 mN): 2e-5 gives 1.56 mN (81 % of the ticks in one sub-step), 3e-5 4.49 mN
/// (92 %), 5e-5 6.47 mN (98 %), 1e-4 38.1 mN (99 %; the same 38 mN, 0.17 s after the
/// re-contact at t = 78.08 s, as `STIFF_BOUND` 2.5 as an accuracy bound gave). 3e-5: a
/// factor three below the first tolerance that failed.
pub const TOL_FORCE: f64 = 3e-5;

/// The local error estimate of a sub-step, seen at the tip (`dp` in position, m; `dv`
/// in velocity, m/s), over its tolerance: the larger of `|dp| / TOL_TIP` and the contact
/// force it makes over `TOL_FORCE`, `(1 + mu) (k |dp·n| + c |dv·n|) + (mu f_n / v_eps) |dv_t|`
/// (the spring, the damper, the friction's growth with them, and the regularised friction's
/// viscosity with the normal force `f_n`) in contact; out of contact (`f_n` `None`) the tip's
/// part only. NaN reads as infinite.
pub fn error_ratio(surface: &Surface, f_n: Option<f64>, dp: &Vector3<f64>, dv: &Vector3<f64>) -> f64 {
    let mut r = dp.norm() / TOL_TIP;
    if let (true, Some(f_n)) = (surface.stiffness > 0.0, f_n) {
        let n = &surface.normal;
        let (dpn, dvn) = (dp.dot(n), dv.dot(n));
        let dvt = (dv - n * dvn).norm();
        let mu = surface.friction.abs();
        let viscosity = if mu > 0.0 { mu * f_n.max(0.0) / surface.v_eps.max(1e-12) } else { 0.0 };
        let df = (1.0 + mu) * (surface.stiffness * dpn.abs() + surface.damping.abs() * dvn.abs()) + viscosity * dvt;
        r = r.max(df / TOL_FORCE);
    }
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// Sub-steps for the next step after one of `steps` sub-steps whose largest error ratio
/// was `ratio`: the local error of the embedded third-order solution scales as `h^4`, so
/// `steps (ratio / ERROR_SAFETY)^(1/4)`, rounded up, at least `min`, at most [`MAX_SUBSTEPS`].
pub fn substeps_for_error(steps: usize, ratio: f64, min: usize) -> usize {
    let need = (steps as f64 * (ratio / ERROR_SAFETY).powf(0.25)).ceil();
    let need = if need.is_finite() { need.min(MAX_SUBSTEPS as f64) as usize } else { MAX_SUBSTEPS };
    need.max(min).max(1)
}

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
    fn error_ratio_weighs_the_contact_and_the_count_follows_h4() {
        let s = table();
        let z = Vector3::zeros();
        // Out of contact only the tip's tolerance: 1e-8 m is ratio 1.
        let dp = Vector3::new(0.0, 0.0, 1e-8);
        assert!((error_ratio(&s, None, &dp, &z) - 1.0).abs() < 1e-12);
        // In contact the spring makes 1e-8 m along the normal (1 + mu) k 1e-8 = 2.4e-4 N.
        let r = error_ratio(&s, Some(10.0), &dp, &z);
        assert!((r - 1.2 * 20000.0 * 1e-8 / TOL_FORCE).abs() < 1e-9, "{r}");
        // A tangential position error does not change the force; a tangential velocity
        // error does, through the friction's viscosity mu f_n / v_eps = 200 N s/m at 10 N.
        let t = Vector3::new(1e-9, 0.0, 0.0);
        assert!((error_ratio(&s, Some(10.0), &t, &z) - 0.1).abs() < 1e-12);
        let r = error_ratio(&s, Some(10.0), &z, &t);
        assert!((r - 200.0 * 1e-9 / TOL_FORCE).abs() < 1e-9, "{r}");
        assert_eq!(error_ratio(&s, Some(10.0), &Vector3::new(f64::NAN, 0.0, 0.0), &z), f64::INFINITY);
        // The count: error ~ h^4, aiming at ERROR_SAFETY.
        assert_eq!(substeps_for_error(1, ERROR_SAFETY, 1), 1);
        assert_eq!(substeps_for_error(1, 16.0 * ERROR_SAFETY, 1), 2);
        assert_eq!(substeps_for_error(1, 16.0 * ERROR_SAFETY * 1.01, 1), 3);
        assert_eq!(substeps_for_error(2, ERROR_SAFETY / 16.0, 1), 1);
        assert_eq!(substeps_for_error(2, 0.0, 4), 4);
        assert_eq!(substeps_for_error(1, f64::INFINITY, 1), MAX_SUBSTEPS);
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

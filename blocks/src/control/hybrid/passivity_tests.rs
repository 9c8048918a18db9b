//! Passivity of the variable stiffness with and without the energy tank.
//!
//! A free rigid body (a point mass `m` with an isotropic rotational inertia
//! `I_r`, so `J = I`, `Λ = M`, no gyroscopic term) is driven by the controller
//! core while `κ` switches between 0 and 1 at 3 Hz, starting with a large
//! position and orientation error, and a person pushes it with a known force.
//! The body is integrated exactly for the zero-order-held force of each tick,
//! and the person's work `W_h` is summed exactly. The storage of the controlled
//! system is `H = kinetic + ½ x̃^T K_c x̃ + T` with `K_c = 0` (see
//! `energy_tank`), the tank read after its update of the tick (it is charged
//! one tick late, see `core`): with the tank `H(t) <= H(0) + W_h(t)` must hold
//! to rounding; without it (`tank = 1`) the same run creates joules out of
//! nothing, also when the variable spring's own energy is counted.

use super::core::{ControlInput, HybridCore, HybridGains};
use crate::control::energy_tank::{EnergyTankParams, Tank};
use nalgebra::{Matrix3, Matrix6, Unit, UnitQuaternion, Vector3, Vector6};

const MASS: f64 = 2.0;
const INERTIA: f64 = 0.05;
const SWITCH_HZ: f64 = 3.0;

/// What one run measured.
struct Run {
    /// max over t of `H(t) - H(0) - W_h(t)` with `H = kinetic + T` (J).
    excess: f64,
    /// The same with the variable spring's energy `½ κ x̃^T K_max x̃` in the storage instead of `T` (J).
    excess_with_spring: f64,
    /// Smallest tank energy seen (J).
    t_lowest: f64,
    /// Largest `|W_h|` (J), to show the person did put energy in and out.
    w_h_max: f64,
}

fn kappa_at(t: f64) -> f64 {
    // 0 during the first half period, then 1, 0, 1...
    if ((t * 2.0 * SWITCH_HZ).floor() as i64) % 2 == 0 {
        0.0
    } else {
        1.0
    }
}

fn person_force(t: f64) -> Vector3<f64> {
    let tau = std::f64::consts::TAU;
    Vector3::new(4.0 * (tau * 0.7 * t).sin(), 3.0 * (tau * 1.3 * t).cos(), 0.0)
}

fn simulate(tank_params: Option<&EnergyTankParams>, dt: f64, duration: f64) -> Run {
    let with_tank = tank_params.is_some();
    let gains = HybridGains { k_null: 0.0, d_null: 0.0, ..HybridGains::default() };
    let mut core = HybridCore::new(6, gains.clone(), None);
    let mut tank = Tank::from_params(tank_params.unwrap_or(&EnergyTankParams::default()));
    let j = Matrix6::<f64>::identity();
    let m = Matrix6::from_diagonal(&Vector6::new(MASS, MASS, MASS, INERTIA, INERTIA, INERTIA));
    let zeros = [0.0; 6];
    // Table-like task frame (force axis z, which stays free: F_ref = 0).
    let n_c = Vector3::new(0.0, 0.0, -1.0);
    let r = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    // Large errors: 9 cm, and the tool tilted 0.5 rad away from n_c.
    let mut p = Vector3::new(0.08, -0.04, 0.0);
    let mut v = Vector3::zeros();
    let mut quat = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.5) * down;
    let mut w = Vector3::zeros();

    let kinetic = |v: &Vector3<f64>, w: &Vector3<f64>| 0.5 * MASS * v.norm_squared() + 0.5 * INERTIA * w.norm_squared();
    let tank_energy = |tank: &Tank| if with_tank { tank.energy() } else { 0.0 };
    let k_max = super::gains::k_max(gains.k_t, gains.k_r);
    let spring_energy = |kappa: f64, x: &Vector6<f64>| {
        // ½ κ k_T |P p̃|^2 + 2 κ k_R (1 - η_e): the potential of the spring at fixed κ.
        let pt = Vector3::new(x[0], x[1], 0.0);
        let eta = (1.0 - x.fixed_rows::<3>(3).norm_squared()).max(0.0).sqrt();
        kappa * (0.5 * k_max[0] * pt.norm_squared() + 2.0 * k_max[3] * (1.0 - eta))
    };

    let mut w_h = 0.0;
    let mut run = Run { excess: f64::MIN, excess_with_spring: f64::MIN, t_lowest: tank.energy(), w_h_max: 0.0 };
    let mut h0 = None;
    let mut s0 = None;
    let steps = (duration / dt).round() as usize;
    let mut tau = [0.0; 6];
    for k in 0..steps {
        let t = k as f64 * dt;
        let u = ControlInput {
            kappa: kappa_at(t),
            p_ref: Vector3::zeros(),
            v_ref: Vector3::zeros(),
            f_ref: Vector3::zeros(),
            n_c,
            r,
            f_c: Vector3::zeros(),
            p,
            quat,
            v,
            w,
            j: j.as_slice(),
            m: m.as_slice(),
            q: &zeros,
            qdot: &zeros,
            tank: if with_tank { tank.alpha() } else { 1.0 },
            f_ext: Vector6::zeros(),
        };
        let out = core.output(&u, dt, &mut tau);

        core.update(&u, dt);
        tank.update(out.p_var, out.p_diss, dt);

        // Storage at time t. The tank has now been charged for the work done up to t
        // (the controller reports the last tick's work at this tick).
        let h = kinetic(&v, &w) + tank_energy(&tank);
        let s = kinetic(&v, &w) + spring_energy(u.kappa, &out.x_err);
        let h0 = *h0.get_or_insert(h);
        let s0 = *s0.get_or_insert(s);
        run.excess = run.excess.max(h - h0 - w_h);
        run.excess_with_spring = run.excess_with_spring.max(s - s0 - w_h);
        run.t_lowest = run.t_lowest.min(tank.energy());
        run.w_h_max = run.w_h_max.max(w_h.abs());

        // Exact motion under the held force and torque.
        let f_h = person_force(t);
        let force = Vector3::new(tau[0], tau[1], tau[2]) + f_h;
        let torque = Vector3::new(tau[3], tau[4], tau[5]);
        let a = force / MASS;
        let dp = v * dt + a * (0.5 * dt * dt);
        w_h += f_h.dot(&dp);
        p += dp;
        v += a * dt;
        let alpha = torque / INERTIA;
        let sub = 20;
        let h_sub = dt / sub as f64;
        for i in 0..sub {
            let w_mid = w + alpha * ((i as f64 + 0.5) * h_sub);
            if let Some(axis) = Unit::try_new(w_mid, 1e-15) {
                quat = UnitQuaternion::from_axis_angle(&axis, w_mid.norm() * h_sub) * quat;
            }
        }
        w += alpha * dt;
    }
    run
}

/// A tank smaller than the energy the released spring would give the body (about
/// 1.8 J of kinetic energy at full stiffness), so that it has to cut the spring.
fn small_tank() -> EnergyTankParams {
    EnergyTankParams { t_init: 0.5, t_min: 0.1, t_max: 1.0, t_band: 0.1, refill: 1.0 }
}

#[test]
fn tank_keeps_the_variable_stiffness_passive() {
    for dt in [1e-3, 1e-4] {
        for params in [small_tank(), EnergyTankParams::default()] {
            let run = simulate(Some(&params), dt, 5.0);
            // Exact up to rounding: the reported powers are the work of the held forces.
            assert!(run.excess < 1e-9, "dt {dt}, {params:?}: {} J created", run.excess);
            assert!(run.w_h_max > 0.05, "the person did no work: {}", run.w_h_max);
            assert!(run.t_lowest > 0.0, "tank emptied: {}", run.t_lowest);
        }
        // The small tank had to act: drained into (or, by the tick lag, just below) its fading band.
        let p = small_tank();
        let run = simulate(Some(&p), dt, 5.0);
        assert!(run.t_lowest < p.t_min + p.t_band, "dt {dt}: tank never limited, lowest T = {}", run.t_lowest);
    }
}

#[test]
fn without_the_tank_the_same_run_is_not_passive() {
    for dt in [1e-3, 1e-4] {
        let run = simulate(None, dt, 5.0);
        // Kinetic energy out of nothing: the 9 cm, 0.5 rad spring switched on and released.
        assert!(run.excess > 1.0, "dt {dt}: expected a passivity violation, got {} J", run.excess);
        // Counting the variable spring's own energy does not help: switching κ on creates it.
        assert!(run.excess_with_spring > 10.0, "dt {dt}: expected a violation, got {} J", run.excess_with_spring);
    }
}

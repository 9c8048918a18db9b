//! `momentum_observer`: external joint torques by the generalized-momentum observer
//! (De Luca et al., 2006, the paper's ref. [18]) and the operator's force
//! `F_h = F_rob - F_c` (Section II-A).
//!
//! # Model
//! For a gravity-compensated robot `M(q) q'' + C(q, q') q' = tau + tau_ext` (friction
//! neglected, as the paper does), the generalized momentum `p = M(q) q'` obeys
//! `p' = tau + C^T q' + tau_ext` (using `M' = C + C^T`). The observer
//!
//! `r(t) = K_O (p(t) - p(0) - integral_0^t (tau + C^T q' + r) ds)`
//!
//! gives `r' = K_O (tau_ext - r)`: a first-order low-pass estimate of `tau_ext` with time
//! constant `1/K_O`. `p(0)` is taken at the first update and `r(0) = 0`.
//!
//! **Discretization.** Writing `y = p - p(0) - integral (tau + C^T q')`, the observer is
//! `r' = K_O (y' - r)`. Over one tick it is integrated exactly with `y'` held at its mean over
//! the tick, `dy / dt`:
//!
//! `r_k = e^{-K_O dt} r_{k-1} + (1 - e^{-K_O dt}) dy_k / dt`,
//! `dy_k = p_k - p_{k-1} - dt tau_k - dt (ctqd_k + ctqd_{k-1}) / 2`,
//!
//! so a constant `tau_ext` is recovered as `tau_ext (1 - e^{-K_O t})` without the O(K_O dt)
//! error of an Euler step. `tau_k` (robot.tau_applied at tick k) is the torque that acted over
//! the last tick `[t_{k-1}, t_k]`; `C^T q'` is integrated by the trapezoidal rule.
//!
//! **Timing.** `tau`, `qdot`, `M` and `ctqd` are state inputs: the estimate output at tick
//! k is the one for the samples of tick k-1 (one tick of delay).
//!
//! **Force mapping.** `F_rob = (J^T)^+ r` with the damped pseudo-inverse
//! `(J^T)^+ = (J J^T + lambda^2 I_6)^{-1} J` (lambda = `damping`), computed with the Jacobian
//! of the current tick; `F_h = F_rob[0..3] - F̄_c`.
//!
//! **Matched filtering of `F_c`.** `F_rob` is `tau_ext` (the contact force and the person's)
//! low-passed by the observer, `r' = K_O (tau_ext - r)`; subtracting the raw sensor reading
//! would leave in `F_h` the sensor's noise and the part of the contact force `F_rob` has not
//! yet followed (the normal force's ripple at the DMP kernels' rate, about 10 Hz). `F̄_c` is
//! `F_c` through the same first-order low-pass (`F̄_c,k = e^{-K_O dt} F̄_c,k-1 + (1 - e^{-K_O dt})
//! F_c,k`, in the update, like `r`), so `F_h` is the person's force through one filter (README:
//! deviations, with the measurement).
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | meaning |
//! |---|---|---|---|---|---|
//! | `tau` | in | `vector[n]` | N m | no | applied joint torque without gravity (robot.tau_applied) |
//! | `qdot` | in | `vector[n]` | rad/s | no | joint velocities |
//! | `M` | in | `matrix[nxn]` | kg m^2 | no | joint-space inertia matrix |
//! | `ctqd` | in | `vector[n]` | N m | no | `C(q, q')^T q'` |
//! | `J` | in | `matrix[6xn]` | | yes | geometric Jacobian at the tip, linear rows first |
//! | `F_c` | in | `vec3` | N | yes | measured contact force on the tool |
//! | `tau_ext` | out | `vector[n]` | N m | | `r`, the external torque estimate |
//! | `F_rob` | out | `vec6` | N, N m | | `(J^T)^+ r`, external wrench at the tip |
//! | `F_h` | out | `vec3` | N | | `F_rob[0..3] - F̄_c`, the operator's force |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `gain` | 50 | 1/s | `K_O` (> 0) |
//! | `joints` | 7 | 1 | n (>= 1) |
//! | `damping` | 0.01 | | lambda of the damped pseudo-inverse (> 0) |

use nalgebra::{DMatrixView, DVector, Matrix6, Vector3, Vector6};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: the momentum observer state, preallocated.
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    /// `K_O` (1/s).
    pub gain: f64,
    /// Viscous joint friction of the model, `tau_f = -d qdot` (N m s/rad; 0 as in the paper).
    pub friction: f64,
    started: bool,
    qdot_prev: DVector<f64>,
    p: DVector<f64>,
    p_prev: DVector<f64>,
    ctqd_prev: DVector<f64>,
    r: DVector<f64>,
    /// `(dt, e^{-K_O dt})`, computed once per tick period (`dt` NaN before the first update).
    decay: (f64, f64),
}

impl MomentumObserver {
    /// An observer for `n` joints with gain `K_O` (1/s).
    pub fn new(n: usize, gain: f64) -> Self {
        let z = DVector::zeros(n);
        Self {
            gain,
            friction: 0.0,
            started: false,
            qdot_prev: z.clone(),
            p: z.clone(),
            p_prev: z.clone(),
            ctqd_prev: z.clone(),
            r: z,
            decay: (f64::NAN, 0.0),
        }
    }

    /// `e^{-K_O dt}`, the weight of the last estimate in one tick's step (cached per `dt`).
    pub fn decay(&mut self, dt: f64) -> f64 {
        if self.decay.0 != dt {
            self.decay = (dt, (-self.gain * dt).exp());
        }
        self.decay.1
    }

    /// The current estimate `r` of the external joint torques (N m).
    pub fn r(&self) -> &DVector<f64> {
        &self.r
    }

    /// Advances the observer by `dt` with the samples of this tick: `tau` the torque applied
    /// over the last tick, `qdot`, `m` = M(q) and `ctqd` = C^T q'. The first call sets `p(0)`.
    pub fn update(&mut self, dt: f64, tau: &[f64], qdot: &[f64], m: &DMatrixView<f64>, ctqd: &[f64]) {
        let n = self.r.len();
        // p = M q'
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                s += m[(i, j)] * qdot[j];
            }
            self.p[i] = s;
        }
        if self.started {
            let a = self.decay(dt);
            for i in 0..n {
                let friction = -self.friction * 0.5 * (qdot[i] + self.qdot_prev[i]);
                let dy =
                    self.p[i] - self.p_prev[i] - dt * (tau[i] + friction) - 0.5 * dt * (ctqd[i] + self.ctqd_prev[i]);
                self.r[i] = a * self.r[i] + (1.0 - a) * dy / dt;
            }
        } else {
            self.started = true;
            self.r.fill(0.0);
        }
        self.p_prev.copy_from(&self.p);
        self.ctqd_prev.copy_from_slice(ctqd);
        self.qdot_prev.copy_from_slice(qdot);
    }
}

/// `F = (J J^T + lambda^2 I)^{-1} J r`: the damped least-squares wrench whose joint torques are
/// `r` (`J` is 6 x n). Falls back to zero if the system cannot be solved (only for a
/// non-finite `J`).
pub fn wrench_from_torques(j: &DMatrixView<f64>, r: &[f64], damping: f64) -> Vector6<f64> {
    // J J^T + lambda^2 I: its lower triangle (`low[k][row]`, row >= k, the part the Cholesky
    // reads), summed over the columns of J in order, mirrored to the upper one (the same
    // products, so the same sums as the full matrix summed entry by entry).
    let d2 = damping * damping;
    let mut low = [[0.0f64; 6]; 6];
    for (i, col) in low.iter_mut().enumerate() {
        col[i] = d2;
    }
    let mut b = Vector6::zeros();
    for (c, rc) in r.iter().enumerate() {
        let col: [f64; 6] = std::array::from_fn(|row| j[(row, c)]);
        for row in 0..6 {
            b[row] += col[row] * rc;
        }
        for (k, low_k) in low.iter_mut().enumerate() {
            for row in k..6 {
                low_k[row] += col[row] * col[k];
            }
        }
    }
    let a = Matrix6::from_fn(|row, k| if row >= k { low[k][row] } else { low[row][k] });
    match a.cholesky() {
        Some(ch) => ch.solve(&b),
        None => Vector6::zeros(),
    }
}

params! {
    /// Parameters of [`MomentumObserverBlock`].
    pub struct MomentumObserverParams {
        /// Observer gain K_O: bandwidth of the estimate.
        gain: f64 = 50.0, "1/s";
        /// Number of joints n.
        joints: usize = 7, "1";
        /// Damping lambda of the pseudo-inverse (J J^T + lambda^2 I)^{-1} J.
        damping: f64 = 0.01, "1";
        /// Viscous joint friction in the observer's model (`tau_f = -d qdot`). The paper
        /// neglects friction (0); give the robot's `joint_damping` when it is known, else
        /// the friction torque is read as an external (person's) torque.
        friction: f64 = 0.0, "N m s/rad";
    }
}

/// `momentum_observer` block (ports in the module docs).
pub struct MomentumObserverBlock {
    core: MomentumObserver,
    n: usize,
    damping: f64,
    /// `F̄_c`: `F_c` through the observer's low-pass (N); `None` before the first update.
    f_c_lp: Option<Vector3<f64>>,
}

impl BlockKind for MomentumObserverBlock {
    const KIND: &'static str = "momentum_observer";
    const SUMMARY: &'static str = "generalized-momentum observer of external torques; F_h = (J^T)^+ r - F_c";
    type Params = MomentumObserverParams;

    fn build(p: MomentumObserverParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("gain", p.gain)?;
        check::at_least("joints", p.joints, 1)?;
        check::positive("damping", p.damping)?;
        let mut core = MomentumObserver::new(p.joints, p.gain);
        core.friction = check::non_negative("friction", p.friction)?;
        Ok(Self { core, n: p.joints, damping: p.damping, f_c_lp: None })
    }
}

const TAU: usize = 0;
const QDOT: usize = 1;
const M: usize = 2;
const CTQD: usize = 3;
const J: usize = 4;
const F_C: usize = 5;

const TAU_EXT: usize = 0;
const F_ROB: usize = 1;
const F_H: usize = 2;

impl Block for MomentumObserverBlock {
    fn inputs(&self) -> Vec<InputPort> {
        let n = self.n;
        vec![
            InputPort::state("tau", PortType::Vector(n), "N m", "applied joint torque without gravity"),
            InputPort::state("qdot", PortType::Vector(n), "rad/s", "joint velocities"),
            InputPort::state("M", PortType::Matrix(n, n), "kg m^2", "joint-space inertia matrix"),
            InputPort::state("ctqd", PortType::Vector(n), "N m", "C(q, qdot)^T qdot"),
            InputPort::feedthrough("J", PortType::Matrix(6, n), "", "geometric Jacobian at the tip"),
            InputPort::feedthrough("F_c", PortType::Vec3, "N", "measured contact force on the tool"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("tau_ext", PortType::Vector(self.n), "N m", "external joint torque estimate r"),
            OutputPort::new("F_rob", PortType::Vec6, "N, N m", "external wrench at the tip, (J^T)^+ r"),
            OutputPort::new("F_h", PortType::Vec3, "N", "operator's force, F_rob[0..3] - F_c"),
        ]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let r = self.core.r().as_slice();
        y.set_slice(TAU_EXT, r);
        let w = wrench_from_torques(&u.dmatrix(J, 6, self.n), r, self.damping);
        y.set_vec6(F_ROB, &w);
        // Before the first update r = 0 and F̄_c = 0: the first estimate is 0.
        let f_h: Vector3<f64> = w.fixed_rows::<3>(0).into_owned() - self.f_c_lp.unwrap_or_else(Vector3::zeros);
        y.set_vec3(F_H, &f_h);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let n = self.n;
        self.core.update(tick.dt, u.slice(TAU), u.slice(QDOT), &u.dmatrix(M, n, n), u.slice(CTQD));
        // As r: 0 at the first update, then the same first-order step.
        let a = self.core.decay(tick.dt);
        let f_c = u.vec3(F_C);
        self.f_c_lp = Some(match self.f_c_lp {
            Some(prev) => prev * a + f_c * (1.0 - a),
            None => Vector3::zeros(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix2, Vector2};
    use pa_graph_engine::Harness;

    /// A 2-DOF planar arm (horizontal, so no gravity): link masses, lengths, centres of mass
    /// and inertias about the centres.
    struct Arm {
        m2: f64,
        l1: f64,
        lc2: f64,
        a: f64, // m1 lc1^2 + I1 + m2 l1^2 + m2 lc2^2 + I2
        b: f64, // m2 lc2^2 + I2
    }

    impl Arm {
        fn new() -> Self {
            let (m1, m2, l1, lc1, lc2, i1, i2) = (2.0, 1.5, 0.4, 0.2, 0.15, 0.03, 0.02);
            Self { m2, l1, lc2, a: m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2) + i2, b: m2 * lc2 * lc2 + i2 }
        }
        fn h(&self, q: &Vector2<f64>) -> f64 {
            self.m2 * self.l1 * self.lc2 * q.y.sin()
        }
        fn mass(&self, q: &Vector2<f64>) -> Matrix2<f64> {
            let c = self.m2 * self.l1 * self.lc2 * q.y.cos();
            Matrix2::new(self.a + 2.0 * c, self.b + c, self.b + c, self.b)
        }
        /// C(q, qd) (Christoffel form, so that M' = C + C^T).
        fn coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
            let h = self.h(q);
            Matrix2::new(-h * qd.y, -h * (qd.x + qd.y), h * qd.x, 0.0)
        }
        /// (q', q'') for M q'' + C q' = tau.
        fn deriv(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
            let qdd = self.mass(q).try_inverse().unwrap() * (tau - self.coriolis(q, qd) * qd);
            (*qd, qdd)
        }
        /// One RK4 step of length h with tau held.
        fn rk4(&self, q: &mut Vector2<f64>, qd: &mut Vector2<f64>, tau: &Vector2<f64>, h: f64) {
            let (k1q, k1v) = self.deriv(q, qd, tau);
            let (k2q, k2v) = self.deriv(&(*q + k1q * (h / 2.0)), &(*qd + k1v * (h / 2.0)), tau);
            let (k3q, k3v) = self.deriv(&(*q + k2q * (h / 2.0)), &(*qd + k2v * (h / 2.0)), tau);
            let (k4q, k4v) = self.deriv(&(*q + k3q * h), &(*qd + k3v * h), tau);
            *q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
            *qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
    }

    #[test]
    fn coriolis_satisfies_skew_symmetry() {
        // M' = C + C^T, checked by finite differences: the test model itself is consistent.
        let arm = Arm::new();
        let (q, qd) = (Vector2::new(0.3, 0.7), Vector2::new(1.1, -0.4));
        let e = 1e-6;
        let mdot = (arm.mass(&(q + qd * e)) - arm.mass(&(q - qd * e))) / (2.0 * e);
        let c = arm.coriolis(&q, &qd);
        assert!((mdot - (c + c.transpose())).norm() < 1e-8);
    }

    #[test]
    fn recovers_a_torque_step_with_first_order_response() {
        let arm = Arm::new();
        let (dt, k_o, t_step) = (0.001, 50.0, 0.2);
        let tau_ext = Vector2::new(1.5, -0.8);
        let mut h = Harness::with_params::<MomentumObserverBlock>(
            MomentumObserverParams { gain: k_o, joints: 2, damping: 0.01, friction: 0.0 },
            dt,
        );
        let (mut q, mut qd) = (Vector2::new(0.3, 0.9), Vector2::new(1.0, -0.5));
        let mut tau_last = Vector2::zeros(); // torque applied over the last tick
        let mut max_err: f64 = 0.0;
        let mut max_qd: f64 = 0.0;
        for k in 0..1500 {
            let t = k as f64 * dt;
            let m = arm.mass(&q);
            let ctqd = arm.coriolis(&q, &qd).transpose() * qd;
            h.set("tau", tau_last.as_slice())
                .set("qdot", qd.as_slice())
                .set("M", m.as_slice())
                .set("ctqd", ctqd.as_slice())
                .tick();
            // The output of tick k is the estimate for the samples of tick k-1.
            if k >= 1 {
                let t_est = t - dt;
                let expected =
                    if t_est >= t_step { tau_ext * (1.0 - (-k_o * (t_est - t_step)).exp()) } else { Vector2::zeros() };
                let r = Vector2::from_column_slice(h.get("tau_ext"));
                max_err = max_err.max((r - expected).amax());
            }
            // Plant over [t, t + dt]: the arm tracks a moving reference under a PD command.
            let q_d = Vector2::new(0.3 + 0.5 * (2.0 * t).sin(), 0.9 - 0.4 * (3.0 * t).sin());
            let tau = (q_d - q) * 20.0 - qd * 2.0;
            max_qd = max_qd.max(qd.amax());
            let ext = if t >= t_step - 1e-12 { tau_ext } else { Vector2::zeros() };
            for _ in 0..10 {
                arm.rk4(&mut q, &mut qd, &(tau + ext), dt / 10.0);
            }
            tau_last = tau;
        }
        assert!(max_qd > 0.8, "the arm moves: max |qdot| {max_qd}");
        assert!(max_err < 1e-3, "max error {max_err}");
        eprintln!("observer step response: max error {max_err:.2e} N m, max qdot {max_qd:.2} rad/s");
    }

    /// A deterministic full-row-rank 6x7 Jacobian.
    fn jacobian() -> DMatrix<f64> {
        DMatrix::from_fn(6, 7, |i, j| ((i * 7 + j) as f64 * 0.37).sin() * 0.5 + if i == j { 0.8 } else { 0.0 })
    }

    #[test]
    fn maps_torques_to_the_tip_wrench_and_operator_force() {
        let (dt, n) = (0.001, 7);
        let jac = jacobian();
        let w = Vector6::new(3.0, -2.0, 12.0, 0.4, -0.3, 0.1);
        let tau_ext = jac.transpose() * DVector::from_column_slice(w.as_slice());
        let f_c = Vector3::new(0.5, 0.0, 10.0);
        let mut h = Harness::with_params::<MomentumObserverBlock>(
            MomentumObserverParams { gain: 50.0, joints: n, damping: 1e-6, friction: 0.0 },
            dt,
        );
        // A robot at rest whose commanded torque balances the external one: p' = 0 = tau + tau_ext.
        let minus = -&tau_ext;
        h.set("tau", minus.as_slice())
            .set("qdot", &[0.0; 7])
            .set("M", DMatrix::<f64>::identity(n, n).as_slice())
            .set("ctqd", &[0.0; 7])
            .set("J", jac.as_slice())
            .set_vec3("F_c", f_c);
        h.run(1000); // 50 time constants
        let r = h.dvector("tau_ext");
        assert!((&r - &tau_ext).amax() < 1e-9, "{r}");
        let f_rob = h.vec6("F_rob");
        assert!((f_rob - w).amax() < 1e-6, "{f_rob}");
        let f_h = h.vec3("F_h");
        assert!((f_h - (Vector3::new(3.0, -2.0, 12.0) - f_c)).amax() < 1e-6, "{f_h}");
    }

    #[test]
    fn damped_pseudo_inverse_matches_reference() {
        // Against an SVD-based reference: (J^T)^+_lambda = U diag(s / (s^2 + lambda^2)) V^T.
        let jac = jacobian().columns(0, 4).into_owned(); // 6x4: rank-deficient rows
        let r = [1.0, -2.0, 0.5, 3.0];
        let lambda = 0.1;
        let svd = jac.clone().svd(true, true);
        let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
        let s = svd.singular_values.map(|s| s / (s * s + lambda * lambda));
        let reference = &u * DMatrix::from_diagonal(&s) * &vt * DVector::from_column_slice(&r);
        let got = wrench_from_torques(&jac.as_view(), &r, lambda);
        assert!((got - Vector6::from_column_slice(reference.as_slice())).amax() < 1e-10, "{got} vs {reference}");
        // The least-squares solution reproduces the torques (J^T F = r) when lambda -> 0.
        let got = wrench_from_torques(&jac.as_view(), &r, 1e-5);
        assert!(
            (jac.transpose() * DVector::from_column_slice(got.as_slice()) - DVector::from_column_slice(&r)).amax()
                < 1e-6
        );
    }

    #[test]
    fn rejects_bad_params() {
        let ctx = BuildCtx::new(0.001, ".");
        let err = |p| MomentumObserverBlock::build(p, &ctx).err().unwrap().param.unwrap();
        assert_eq!(err(MomentumObserverParams { gain: 0.0, ..Default::default() }), "gain");
        assert_eq!(err(MomentumObserverParams { joints: 0, ..Default::default() }), "joints");
        assert_eq!(err(MomentumObserverParams { damping: f64::NAN, ..Default::default() }), "damping");
    }
}

//! The pure core of the hybrid force/position controller, eqs. (18)-(22).
//!
//! ```text
//! τ   = τ_p + τ_f + τ_n                                              eq. (18) (+ posture)
//! τ_p = J^T U (K_d(κ) x̃ + D_d(κ) ṽ)                                  eq. (19)
//! τ_f = κ J^T (I - U) (F_d + K_P F_e + K_I ∫F_e),  F_e = F_d + F_c    eq. (20)
//! U   = blockdiag(R^T S R, I3),  S = diag(1, 1, 0)                    eq. (21)
//! K_d = blockdiag(κ k_T I3, κ k_R I3)                                 eq. (22)
//! ```
//! with `x̃ = [p_ref - p; ε_e]`, `ṽ = [v_ref - v; 0 - ω]`, wrenches `[F; 0]`
//! (only 3-D forces are learned).
//!
//! **Energy-tank split** (see [`crate::control::energy_tank`]): the constant
//! part of the stiffness is `K_c = 0` (at `κ = 0` the robot must be free, so no
//! stiffness can be constant) and the whole `K_d(κ)` is the variable part,
//! implemented scaled by the tank's `alpha ∈ [0, 1]`: the spring applied is
//! `F_s = U alpha K_d(κ) x̃`. The damping force is `F_D = U D_d U ṽ`, which is
//! eq. (19)'s `U D_d ṽ` whenever `D_d` commutes with `U` and stays dissipative
//! otherwise. In continuous time the controller would report the power the
//! spring injects into the closed-loop error system (storage
//! `½ ṽ^T Λ ṽ + ½ x̃^T K_c x̃`), `P_var = -ṽ^T F_s` (for a fixed reference,
//! `v^T F_s`, the power delivered to the robot), and the power the damping
//! dissipates, `P_diss = ṽ^T F_D >= 0`.
//!
//! **Sampled data.** The torque is held over a tick, so the instantaneous
//! `-ṽ_k^T F_s,k` misses the work `F·a dt²/2` the held force does within the
//! tick, which does not average out (it is `>= 0` while a spring accelerates
//! the robot) and would let the tank leak energy in. The block therefore
//! outputs the exact work of the forces held over the *previous* tick,
//! `P_var(t_k) = -Δx̃ · F_s(t_{k-1}) / dt` and `P_diss(t_k) = Δx̃ · F_D(t_{k-1}) / dt`,
//! with `Δx̃ = [p̃_k - p̃_{k-1}; θ(Q_d,k-1 → Q_d,k) - θ(Q_{k-1} → Q_k)]`
//! (`θ` the rotation vector): the same powers, measured one tick late
//! (both are 0 at the first tick). `P_diss` can then be slightly negative when
//! a held damper gave energy back over a tick; the tank charges that in full.
//!
//! **Force integral.** `İ = κ (I - P) F_e - (1 - κ) I / τ_I` with `P = R^T S R`: the
//! normal part is integrated, so `(I - P) I = ∫(I - P) F_e` is eq. (20)'s term for a fixed
//! normal at `κ = 1` and does not leak tangential (friction) errors when `n_c` turns.
//! Anti-windup: while the person guides (`κ < 1`) the force error is theirs as much as the
//! robot's, so it is integrated with weight `κ` and the integral forgets with the rate
//! `(1 - κ) / τ_I` (`integral_leak`): a demonstration (κ near 0) empties it, so the first
//! autonomous period does not start from what the person's pressing wound up. Frozen out
//! of contact (`|F̄_c| < contact_force`) and clamped to `|K_I I| <= integral_max`.
//!
//! **Contact.** `F̄_c` is `F_c` low-passed with `force_tau` (first order): the contact
//! test, and the tangential force below, read it, so F/T noise does not switch `U`
//! between `I` and the task projector on every tick.
//!
//! **Force/motion decoupling** (not in the paper, whose `U` is a Cartesian selection). On
//! the surface the tool cannot move along `ñ = [n; 0]`, and the normal contact force is
//! whatever keeps the normal acceleration zero: with `A = Λ^{-1} = J M^{-1} J^T`, a wrench
//! `W` presses with `-ñ·A W / ñ·A ñ`, not `-ñ·W`. The in-plane spring and damper and the
//! external forces on the tool (the surface's friction, the person's hand) and the joints'
//! viscous friction `-d q̇` (`joint_friction`) therefore press by the inertial coupling
//! `A_nt`, at the pattern's frequency and at the DMP's kernel ripple. The controller removes
//! that: with `w = A ñ`, `c = ñ·w`, `W_ext` the estimated external wrench (`F_ext`, the
//! observer's `F_rob`) without its normal force,
//!
//! ```text
//! W = W_m - ñ (w·W_m + κ (w·W_ext + (M^{-1} J^T ñ)·τ_f)) / c + κ (I - U)[F; 0],
//! ```
//!
//! `W_m` the motion wrench of eq. (19): at `κ = 1` the normal force is eq. (20)'s whatever
//! the motion and the friction (measured in README's deviations); at `κ = 0` the robot is
//! left free as before.
//!
use super::gains::k_max;
use super::inertia::TaskInertia;
use super::joint_limits::JointLimits;
use super::null_space::NullSpace;
use super::orientation::{desired_orientation, orientation_error, rotation_vector};
use crate::math::lowpass;
use nalgebra::{Matrix3, UnitQuaternion, Vector3, Vector6};

/// Gains of the controller (validated by the block).
#[derive(Clone, Debug, PartialEq)]
pub struct HybridGains {
    /// `k_T`, maximum translational stiffness (N/m).
    pub k_t: f64,
    /// `k_R`, maximum rotational stiffness (N m/rad).
    pub k_r: f64,
    /// `K_P`, proportional force gain (1).
    pub k_p: f64,
    /// `K_I`, integral force gain (1/s).
    pub k_i: f64,
    /// Damping ratio `ζ` of `D_d` (1 = critical).
    pub zeta: f64,
    /// Posture stiffness `k_n` (N m/rad).
    pub k_null: f64,
    /// Posture damping `d_n` (N m s/rad).
    pub d_null: f64,
    /// Bound of `|K_I ∫F_e|` (N).
    pub integral_max: f64,
    /// `|F_c|` below which the tool is out of contact and the integral frozen (N).
    pub contact_force: f64,
    /// Largest angular rate of the desired orientation `Q_d` (rad/s): a jump of the normal
    /// estimate (a new contact on a rotated surface) turns the tool smoothly instead of
    /// commanding `k_R` times the whole angle at once.
    pub max_rot_rate: f64,
    /// Time constant of the low-pass `F̄_c` of `F_c` read by the contact test and the
    /// tangential-force decoupling (s).
    pub force_tau: f64,
    /// `τ_I`: time the integral takes to forget at `κ = 0` (s); rate `(1 - κ) / τ_I`.
    pub integral_leak: f64,
    /// Viscous joint friction `d` of the model, `τ_f = -d q̇` (N m s/rad), decoupled from
    /// the normal force.
    pub joint_friction: f64,
}

impl Default for HybridGains {
    /// The paper's Sec. III values; our own choices for the rest.
    fn default() -> Self {
        Self {
            k_t: 2500.0,
            k_r: 100.0,
            k_p: 0.1,
            k_i: 0.1,
            zeta: 1.0,
            k_null: 2.0,
            d_null: 0.5,
            integral_max: 10.0,
            contact_force: 0.5,
            max_rot_rate: 0.5,
            force_tau: 0.02,
            integral_leak: 1.0,
            joint_friction: 0.0,
        }
    }
}

/// The inputs of one tick, as the paper names them.
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// Automation level `κ` (clamped to [0, 1]).
    pub kappa: f64,
    /// Reference position `p'_d` (m).
    pub p_ref: Vector3<f64>,
    /// Reference velocity (m/s).
    pub v_ref: Vector3<f64>,
    /// Desired force on the environment `F_d` (N).
    pub f_ref: Vector3<f64>,
    /// Estimated inward normal `n_c` (sets `Q_d`).
    pub n_c: Vector3<f64>,
    /// Rotation base -> task frame `R` (sets `U`).
    pub r: Matrix3<f64>,
    /// Measured force of the environment on the tool `F_c` (N).
    pub f_c: Vector3<f64>,
    /// Tool tip position `p` (m).
    pub p: Vector3<f64>,
    /// Tool orientation `Q`.
    pub quat: UnitQuaternion<f64>,
    /// Tip linear velocity `v` (m/s).
    pub v: Vector3<f64>,
    /// Tool angular velocity `ω` (rad/s).
    pub w: Vector3<f64>,
    /// Geometric Jacobian at the tip, `6 x n` column-major, linear rows first.
    pub j: &'a [f64],
    /// Joint mass matrix `M`, `n x n` column-major.
    pub m: &'a [f64],
    /// Joint positions (rad).
    pub q: &'a [f64],
    /// Joint velocities (rad/s).
    pub qdot: &'a [f64],
    /// Tank scale `alpha` of the variable stiffness (clamped to [0, 1]; 1 without a tank).
    pub tank: f64,
    /// Estimated external wrench at the tip `[F; M]` (N, N m), the momentum observer's
    /// `F_rob`: the surface's friction and the person's hand, decoupled from the normal force.
    pub f_ext: Vector6<f64>,
}

/// The scalar and Cartesian outputs of one tick (the torque goes to a slice).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// Power injected by the variable stiffness over the last tick,
    /// `-Δx̃ · F_s(t_{k-1}) / dt` (W), the sampled `-ṽ^T U alpha K_d x̃`.
    pub p_var: f64,
    /// Power dissipated by the damping over the last tick,
    /// `Δx̃ · F_D(t_{k-1}) / dt` (W), the sampled `ṽ^T U D_d U ṽ`.
    pub p_diss: f64,
    /// The instantaneous `-ṽ^T U alpha K_d x̃` at this tick (W).
    pub p_var_now: f64,
    /// The instantaneous `ṽ^T U D_d U ṽ` at this tick (W).
    pub p_diss_now: f64,
    /// Force error `F_e = F_d - (-F_c)` (N). // eq. (20)
    pub f_e: Vector3<f64>,
    /// Generalised tracking error `x̃ = [p̃; ε_e]` (m, 1).
    pub x_err: Vector6<f64>,
    /// The Cartesian wrench commanded at the tip, `U(alpha K_d x̃ + D_d U ṽ) + κ (I-U)[F; 0]`
    /// with, in contact, the normal decoupling term (module docs).
    pub wrench: Vector6<f64>,
}

/// The controller's state and preallocated buffers for `n` joints.
#[derive(Clone, Debug)]
pub struct HybridCore {
    gains: HybridGains,
    n: usize,
    inertia: TaskInertia,
    null_space: NullSpace,
    /// `∫(I - P) F_e` (N s).
    integral: Vector3<f64>,
    /// Reference orientation (yaw) of `Q_d`; latched at the first update.
    q_ref: Option<UnitQuaternion<f64>>,
    /// Rest posture of the null-space term.
    q_rest: Vec<f64>,
    q_rest_set: bool,
    /// What the last tick held (committed by `update`).
    prev: Option<Sample>,
    /// What this tick's `output` computed (committed by `update`).
    pending: Option<Sample>,
    /// `F̄_c`, the low-passed contact force (N); `None` before the first sample.
    f_c_lp: Option<Vector3<f64>>,
    /// Buffer: `M^{-1} J^T ñ` (n).
    minv_jt_n: Vec<f64>,
    /// The joint-limit barrier (off by default).
    joint_limits: JointLimits,
    /// Buffer: the barrier's torque this tick (n).
    tau_lim: Vec<f64>,
    /// `(dt, 1 - e^{-dt / force_tau})`: the weight of [`lowpass::step`] for `F̄_c`, computed
    /// once per tick period, not twice per tick (`dt` NaN before the first tick).
    force_weight: (f64, f64),
}

/// The errors and forces of one tick, to measure the work of the held forces.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample {
    p_err: Vector3<f64>,
    quat: UnitQuaternion<f64>,
    q_d: UnitQuaternion<f64>,
    f_spring: Vector6<f64>,
    f_damp: Vector6<f64>,
}

/// `to`, or the rotation `max_angle` (rad) from `from` toward it if it is farther.
fn rate_limited(from: &UnitQuaternion<f64>, to: &UnitQuaternion<f64>, max_angle: f64) -> UnitQuaternion<f64> {
    let angle = from.angle_to(to);
    if angle <= max_angle || angle <= 0.0 {
        *to
    } else {
        from.slerp(to, max_angle / angle)
    }
}

/// `R^T S R` with `S = diag(1, 1, 0)`: projector on the task plane. // eq. (21)
pub fn plane_projector(r: &Matrix3<f64>) -> Matrix3<f64> {
    let s = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
    r.transpose() * s * r
}

/// `U v` for a 6-vector, with `P = R^T S R`. // eq. (21)
pub fn apply_u(p: &Matrix3<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let t = p * x.fixed_rows::<3>(0);
    Vector6::new(t[0], t[1], t[2], x[3], x[4], x[5])
}

impl HybridCore {
    /// A controller for `n` joints. `q_rest` is the posture of the null-space
    /// term; `None` latches the first joint positions seen.
    pub fn new(n: usize, gains: HybridGains, q_rest: Option<Vec<f64>>) -> Self {
        let q_rest_set = q_rest.is_some();
        Self {
            gains,
            n,
            inertia: TaskInertia::new(n),
            null_space: NullSpace::new(n),
            integral: Vector3::zeros(),
            q_ref: None,
            q_rest: q_rest.unwrap_or_else(|| vec![0.0; n]),
            q_rest_set,
            prev: None,
            pending: None,
            joint_limits: JointLimits::default(),
            f_c_lp: None,
            minv_jt_n: vec![0.0; n],
            tau_lim: vec![0.0; n],
            force_weight: (f64::NAN, 0.0),
        }
    }

    /// The gains.
    pub fn gains(&self) -> &HybridGains {
        &self.gains
    }

    /// The force integral `∫(I - P) F_e` (N s).
    pub fn integral(&self) -> Vector3<f64> {
        self.integral
    }

    /// The reference orientation used for the yaw of `Q_d`, once latched.
    pub fn q_ref(&self) -> Option<UnitQuaternion<f64>> {
        self.q_ref
    }

    /// The force error `F_e = F_d - (-F_c)`. // eq. (20)
    pub fn force_error(u: &ControlInput) -> Vector3<f64> {
        u.f_ref + u.f_c
    }

    /// `F̄_c` after this tick's sample: first order with time constant `force_tau` (the
    /// project's shared [`lowpass`] step), started at the first sample.
    fn filtered_force(&mut self, u: &ControlInput, dt: f64) -> Vector3<f64> {
        match self.f_c_lp {
            Some(prev) if self.gains.force_tau > 0.0 => {
                if self.force_weight.0 != dt {
                    self.force_weight = (dt, lowpass::weight(dt, self.gains.force_tau));
                }
                lowpass::step(prev, u.f_c, self.force_weight.1)
            }
            _ => u.f_c,
        }
    }

    /// The normal force that cancels the normal acceleration the wrench `w_m` and the
    /// tangential forces cause (see the module docs): `(w·W_m, w·W_ext + y·τ_f) / c`,
    /// with `w = A ñ`, `y = M^{-1} J^T ñ`, `c = ñ·A ñ`; `(0, 0)` if `c` is not positive.
    #[inline(always)]
    fn normal_coupling(
        &mut self,
        n: usize,
        u: &ControlInput,
        n_t: &Vector3<f64>,
        w_m: &Vector6<f64>,
        ext: &Vector6<f64>,
    ) -> (f64, f64) {
        for (k, y) in self.minv_jt_n.iter_mut().enumerate() {
            *y = (0..3).map(|r| u.j[r + 6 * k] * n_t[r]).sum();
        }
        self.inertia.solve_m(&mut self.minv_jt_n);
        let mut w = Vector6::zeros();
        for (r, wr) in w.iter_mut().enumerate() {
            *wr = (0..n).map(|k| u.j[r + 6 * k] * self.minv_jt_n[k]).sum();
        }
        let c = n_t.dot(&w.fixed_rows::<3>(0));
        if !(c > 0.0 && c.is_finite()) {
            return (0.0, 0.0);
        }
        let friction: f64 = (0..n).map(|k| -self.gains.joint_friction * u.qdot[k] * self.minv_jt_n[k]).sum();
        let ext = w.dot(ext) + friction;
        // The joint-limit barrier is the controller's own torque, cancelled along ñ as W_m.
        let barrier: f64 = (0..n).map(|k| self.tau_lim[k] * self.minv_jt_n[k]).sum();
        let (s_m, s_ext) = ((w.dot(w_m) + barrier) / c, ext / c);
        if s_m.is_finite() && s_ext.is_finite() {
            (s_m, s_ext)
        } else {
            (0.0, 0.0)
        }
    }

    /// Computes `τ` (written to `tau`, length `n`) and the other outputs; `dt` (s)
    /// is the tick period, over which the powers of the last tick are averaged.
    pub fn output(&mut self, u: &ControlInput, dt: f64, tau: &mut [f64]) -> ControlOutput {
        // The project's arm sizes at a compile-time `n` (loops unrolled), any other at run
        // time: the same operations in the same order (bit-identical).
        match self.n {
            7 => self.output_n(7, u, dt, tau),
            6 => self.output_n(6, u, dt, tau),
            n => self.output_n(n, u, dt, tau),
        }
    }

    /// [`Self::output`] for `n = self.n`, inlined into each caller with `n` known.
    #[inline(always)]
    fn output_n(&mut self, n: usize, u: &ControlInput, dt: f64, tau: &mut [f64]) -> ControlOutput {
        let g = self.gains.clone(); // plain numbers: no allocation
        let kappa = clamp01(u.kappa);
        let alpha = clamp01(u.tank);

        // Generalised errors x̃ = [p̃; ε_e] and ṽ = [ṗ̃; ω̃].
        let q_ref = self.q_ref.unwrap_or(u.quat);
        let q_target = desired_orientation(&u.n_c, &q_ref);
        let q_d = match &self.prev {
            Some(prev) => rate_limited(&prev.q_d, &q_target, g.max_rot_rate * dt),
            None => q_target,
        };
        let eps = orientation_error(&q_d, &u.quat);
        let p_err = u.p_ref - u.p;
        let x_err = Vector6::new(p_err[0], p_err[1], p_err[2], eps[0], eps[1], eps[2]);
        let v_err3 = u.v_ref - u.v;
        let v_err = Vector6::new(v_err3[0], v_err3[1], v_err3[2], -u.w[0], -u.w[1], -u.w[2]);

        // eq. (21). Out of contact (|F_c| < contact_force) there is no surface to press on:
        // every axis is position-controlled (U = I), so a lift-off or a re-approach along
        // the normal (the pause mode) follows its reference, and the force reference alone
        // pushes against that spring (F_d / k_T beyond p_ref), so a demanded force still
        // brings the tool onto a surface it does not touch yet.
        let f_c_lp = self.filtered_force(u, dt);
        let in_contact = f_c_lp.norm() >= g.contact_force;
        self.tau_lim.fill(0.0);
        self.joint_limits.add_torque(&u.q[..n], &u.qdot[..n], u.m, &mut self.tau_lim);
        let p_task = plane_projector(&u.r);
        let p = if in_contact { p_task } else { Matrix3::identity() };
        let p_n = Matrix3::identity() - p_task;

        // eq. (22), K_d(κ), and D_d(κ) from the Cartesian inertia.
        let k_full = k_max(g.k_t, g.k_r);
        self.inertia.update(u.j, u.m, &k_full);
        let k_d = k_full * kappa;
        let d_d = self.inertia.damping(kappa, g.zeta); // = gains::damping(&k_d, Λ^{1/2}, Λ^{-1/2}, ζ)

        // eq. (19): spring (variable part through the tank) and damper.
        let f_spring = apply_u(&p, &k_d.component_mul(&x_err)) * alpha;
        let uv = apply_u(&p, &v_err);
        let f_damp = apply_u(&p, &(d_d * uv));
        let p_var_now = -v_err.dot(&f_spring);
        let p_diss_now = uv.dot(&f_damp);

        // The exact work of the forces held over the last tick.
        let (p_var, p_diss) = match &self.prev {
            Some(prev) if dt > 0.0 => {
                let dp = p_err - prev.p_err;
                let dr = rotation_vector(&prev.q_d, &q_d) - rotation_vector(&prev.quat, &u.quat);
                let dx = Vector6::new(dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]);
                (-dx.dot(&prev.f_spring) / dt, dx.dot(&prev.f_damp) / dt)
            }
            _ => (0.0, 0.0),
        };
        self.pending = Some(Sample { p_err, quat: u.quat, q_d, f_spring, f_damp });

        // eq. (20): force feed-forward + PI along the task z axis only.
        let f_e = Self::force_error(u);
        let f_cmd = if in_contact {
            p_n * (u.f_ref + f_e * g.k_p + self.integral * g.k_i) * kappa
        } else {
            p_n * u.f_ref * kappa
        };

        let mut wrench = f_spring + f_damp;
        if in_contact {
            // Decoupling: the motion wrench and the tangential forces press by A_nt.
            let n_t: Vector3<f64> = u.r.row(2).transpose();
            // The external wrench but its normal force (the contact's, which is controlled).
            let f_t = p_task * u.f_ext.fixed_rows::<3>(0);
            let ext = Vector6::new(f_t[0], f_t[1], f_t[2], u.f_ext[3], u.f_ext[4], u.f_ext[5]);
            let (s_m, s_ext) = self.normal_coupling(n, u, &n_t, &wrench, &ext);
            let s = s_m + kappa * s_ext;
            for i in 0..3 {
                wrench[i] -= n_t[i] * s;
            }
        }
        for i in 0..3 {
            wrench[i] += f_cmd[i];
        }

        // eq. (18): τ = J^T wrench (+ posture term).
        for (k, t) in tau.iter_mut().enumerate().take(n) {
            *t = (0..6).map(|r| u.j[r + 6 * k] * wrench[r]).sum();
        }
        let q_rest: &[f64] = if self.q_rest_set { &self.q_rest } else { u.q };
        self.null_space.add_torque_n(n, &self.inertia, u.j, u.q, u.qdot, q_rest, g.k_null, g.d_null, tau);
        for (t, l) in tau.iter_mut().zip(&self.tau_lim) {
            *t += l;
        }

        ControlOutput { p_var, p_diss, p_var_now, p_diss_now, f_e, x_err, wrench }
    }

    /// Sets the joint-limit barrier (see [`JointLimits`]).
    pub fn set_joint_limits(&mut self, limits: JointLimits) {
        self.joint_limits = limits;
    }

    /// Advances the state by `dt`: keeps what this tick's [`Self::output`] held,
    /// latches the references on the first call and integrates the normal force
    /// error with anti-windup.
    pub fn update(&mut self, u: &ControlInput, dt: f64) {
        if let Some(s) = self.pending.take() {
            self.prev = Some(s);
        }
        if self.q_ref.is_none() {
            self.q_ref = Some(u.quat);
        }
        if !self.q_rest_set {
            self.q_rest.copy_from_slice(&u.q[..self.n]);
            self.q_rest_set = true;
        }
        let f_c_lp = self.filtered_force(u, dt);
        self.f_c_lp = Some(f_c_lp);
        let g = &self.gains;
        let kappa = clamp01(u.kappa);
        if f_c_lp.norm() < g.contact_force {
            return;
        }
        // Anti-windup: weight κ, forgetting at (1 - κ) / τ_I while the person guides.
        let p_n = Matrix3::identity() - plane_projector(&u.r);
        // (At κ = 1 the exponent is -0 and e^{-0} = 1 exactly: no exp on the autonomous ticks.)
        let keep =
            if g.integral_leak > 0.0 && kappa != 1.0 { (-(1.0 - kappa) * dt / g.integral_leak).exp() } else { 1.0 };
        let next = self.integral * keep + p_n * Self::force_error(u) * (kappa * dt);
        if !next.iter().all(|x| x.is_finite()) {
            return;
        }
        self.integral = next;
        if g.k_i > 0.0 {
            let bound = g.integral_max / g.k_i;
            let norm = self.integral.norm();
            if norm > bound {
                self.integral *= bound / norm;
            }
        } else {
            self.integral = Vector3::zeros();
        }
    }
}

fn clamp01(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

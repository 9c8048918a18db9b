//! `impedance_controller`: a Cartesian impedance controller with the variable stiffness of
//! eq. (22) and no force loop, an alternative to `hybrid_controller` with the same ports.
//!
//! ```text
//! τ = J^T (alpha K_d(κ) x̃ + D_d(κ) ṽ + κ [F_d; 0]) + τ_n
//! K_d = blockdiag(κ k_T I3, κ k_R I3)                                 eq. (22)
//! ```
//! Every axis is position-controlled (eq. (19) with `U = I`, no selection of eq. (21)), and
//! the desired force `F_d` is only fed forward: the measured `F_c` never enters the torque
//! (no `K_P`, `K_I` of eq. (20)), so the force on the surface is whatever the spring and
//! the feed-forward balance against the surface's stiffness. `x̃`, `ṽ`, `Q_d` (tool +z along
//! `n_c`, slewed at `max_rot_rate`), the damping `D_d` (modal critical damping with the
//! Cartesian inertia) and the posture term `τ_n` are the hybrid controller's
//! ([`super::hybrid`]), so a swap compares the force loop alone.
//!
//! `P_var` and `P_diss` are the work of the held spring and damper over the previous tick,
//! as the hybrid controller reports them (the energy tank works the same).
//!
//! ## Ports
//! The hybrid controller's, all inputs direct feedthrough: `kappa`, `p_ref`, `v_ref`,
//! `F_ref`, `n_c`, `R`, `F_c`, `p`, `quat`, `v`, `w`, `J`, `M`, `q`, `qdot`, `tank`, `F_ext` in;
//! `tau`, `P_var`, `P_diss`, `F_e`, `x_err` out (`pa-graph blocks impedance_controller`).
//! `R` is not used (no task frame without a force axis); `F_c` only for `F_e = F_d + F_c`;
//! `F_ext` is not used (no normal force to decouple it from).
//!
//! ## Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `joints` | 7 | 1 | `n` |
//! | `k_t` | 2500 (paper) | N/m | `k_T` |
//! | `k_r` | 100 (paper) | N m/rad | `k_R` |
//! | `zeta` | 1.0 | 1 | damping ratio of `D_d` |
//! | `k_null` | 2.0 | N m/rad | posture stiffness |
//! | `d_null` | 0.5 | N m s/rad | posture damping |
//! | `q_rest` | `[]` | rad | rest posture (`[]`: the first `q`) |
//! | `max_rot_rate` | 0.5 | rad/s | largest rate of `Q_d` |

use super::hybrid::gains::k_max;
use super::hybrid::inertia::TaskInertia;
use super::hybrid::null_space::NullSpace;
use super::hybrid::orientation::{desired_orientation, orientation_error, rotation_vector};
use nalgebra::{UnitQuaternion, Vector3, Vector6};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Gains of [`ImpedanceCore`].
#[derive(Clone, Debug, PartialEq)]
pub struct ImpedanceGains {
    /// `k_T` (N/m).
    pub k_t: f64,
    /// `k_R` (N m/rad).
    pub k_r: f64,
    /// Damping ratio `ζ`.
    pub zeta: f64,
    /// Posture stiffness (N m/rad).
    pub k_null: f64,
    /// Posture damping (N m s/rad).
    pub d_null: f64,
    /// Largest rate of `Q_d` (rad/s).
    pub max_rot_rate: f64,
}

/// One tick's inputs (the hybrid controller's, less `R`).
#[derive(Clone, Copy, Debug)]
pub struct ImpedanceInput<'a> {
    /// `κ`, clamped to [0, 1].
    pub kappa: f64,
    /// Reference position (m).
    pub p_ref: Vector3<f64>,
    /// Reference velocity (m/s).
    pub v_ref: Vector3<f64>,
    /// Desired force on the environment `F_d` (N), fed forward.
    pub f_ref: Vector3<f64>,
    /// Estimated inward normal (sets `Q_d`).
    pub n_c: Vector3<f64>,
    /// Measured force of the environment on the tool (N), for `F_e` only.
    pub f_c: Vector3<f64>,
    /// Tip position (m).
    pub p: Vector3<f64>,
    /// Tool orientation.
    pub quat: UnitQuaternion<f64>,
    /// Tip velocity (m/s).
    pub v: Vector3<f64>,
    /// Tool angular velocity (rad/s).
    pub w: Vector3<f64>,
    /// Jacobian `6 x n`, column-major.
    pub j: &'a [f64],
    /// Mass matrix `n x n`, column-major.
    pub m: &'a [f64],
    /// Joint positions (rad).
    pub q: &'a [f64],
    /// Joint velocities (rad/s).
    pub qdot: &'a [f64],
    /// Tank scale `alpha` of the stiffness, clamped to [0, 1].
    pub tank: f64,
}

/// What one tick outputs besides the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImpedanceOutput {
    /// Work of the held spring over the last tick, per second (W).
    pub p_var: f64,
    /// Work of the held damper over the last tick, per second (W).
    pub p_diss: f64,
    /// `F_e = F_d + F_c` (N).
    pub f_e: Vector3<f64>,
    /// `x̃ = [p_ref - p; ε_e]`.
    pub x_err: Vector6<f64>,
    /// The commanded tip wrench.
    pub wrench: Vector6<f64>,
}

#[derive(Clone, Copy, Debug)]
struct Held {
    p_err: Vector3<f64>,
    quat: UnitQuaternion<f64>,
    q_d: UnitQuaternion<f64>,
    f_spring: Vector6<f64>,
    f_damp: Vector6<f64>,
}

/// The pure core: state (references latched at the first tick, the held forces) and buffers.
#[derive(Clone, Debug)]
pub struct ImpedanceCore {
    gains: ImpedanceGains,
    inertia: TaskInertia,
    null_space: NullSpace,
    q_ref: Option<UnitQuaternion<f64>>,
    q_rest: Vec<f64>,
    q_rest_set: bool,
    prev: Option<Held>,
    pending: Option<Held>,
}

fn clamp01(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

impl ImpedanceCore {
    /// A controller for `n` joints; `q_rest: None` latches the first posture.
    pub fn new(n: usize, gains: ImpedanceGains, q_rest: Option<Vec<f64>>) -> Self {
        Self {
            gains,
            inertia: TaskInertia::new(n),
            null_space: NullSpace::new(n),
            q_ref: None,
            q_rest_set: q_rest.is_some(),
            q_rest: q_rest.unwrap_or_else(|| vec![0.0; n]),
            prev: None,
            pending: None,
        }
    }

    /// Writes `τ` to `tau` and returns the other outputs.
    pub fn output(&mut self, u: &ImpedanceInput, dt: f64, tau: &mut [f64]) -> ImpedanceOutput {
        let g = &self.gains;
        let (kappa, alpha) = (clamp01(u.kappa), clamp01(u.tank));
        let q_ref = self.q_ref.unwrap_or(u.quat);
        let target = desired_orientation(&u.n_c, &q_ref);
        let q_d = match &self.prev {
            Some(prev) => {
                let (angle, max) = (prev.q_d.angle_to(&target), g.max_rot_rate * dt);
                if angle > max && angle > 0.0 {
                    prev.q_d.slerp(&target, max / angle)
                } else {
                    target
                }
            }
            None => target,
        };
        let eps = orientation_error(&q_d, &u.quat);
        let p_err = u.p_ref - u.p;
        let x_err = Vector6::new(p_err[0], p_err[1], p_err[2], eps[0], eps[1], eps[2]);
        let dv = u.v_ref - u.v;
        let v_err = Vector6::new(dv[0], dv[1], dv[2], -u.w[0], -u.w[1], -u.w[2]);

        let k_full = k_max(g.k_t, g.k_r);
        self.inertia.update(u.j, u.m, &k_full);
        // eq. (22) and eq. (19) with U = I
        let f_spring = (k_full * kappa).component_mul(&x_err) * alpha;
        let f_damp = self.inertia.damping(kappa, g.zeta) * v_err;
        let (p_var, p_diss) = match &self.prev {
            Some(prev) if dt > 0.0 => {
                let dp = p_err - prev.p_err;
                let dr = rotation_vector(&prev.q_d, &q_d) - rotation_vector(&prev.quat, &u.quat);
                let dx = Vector6::new(dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]);
                (-dx.dot(&prev.f_spring) / dt, dx.dot(&prev.f_damp) / dt)
            }
            _ => (0.0, 0.0),
        };
        self.pending = Some(Held { p_err, quat: u.quat, q_d, f_spring, f_damp });

        let mut wrench = f_spring + f_damp;
        for i in 0..3 {
            wrench[i] += kappa * u.f_ref[i]; // the desired force, fed forward only
        }
        for (k, t) in tau.iter_mut().enumerate() {
            *t = (0..6).map(|r| u.j[r + 6 * k] * wrench[r]).sum();
        }
        let q_rest: &[f64] = if self.q_rest_set { &self.q_rest } else { u.q };
        self.null_space.add_torque(&self.inertia, u.j, u.q, u.qdot, q_rest, g.k_null, g.d_null, tau);
        ImpedanceOutput { p_var, p_diss, f_e: u.f_ref + u.f_c, x_err, wrench }
    }

    /// Keeps what this tick held and latches the references on the first call.
    pub fn update(&mut self, u: &ImpedanceInput) {
        if let Some(s) = self.pending.take() {
            self.prev = Some(s);
        }
        self.q_ref.get_or_insert(u.quat);
        if !self.q_rest_set {
            self.q_rest.copy_from_slice(u.q);
            self.q_rest_set = true;
        }
    }
}

params! {
    /// Parameters of [`ImpedanceController`] (the hybrid controller's, less the force loop's).
    pub struct ImpedanceControllerParams {
        /// Number of joints `n` (sizes `J`, `M`, `q`, `qdot`, `tau`).
        joints: usize = 7, "1";
        /// `k_T`: translational stiffness at `κ = 1` (paper: 2500 N/m).
        k_t: f64 = 2500.0, "N/m";
        /// `k_R`: rotational stiffness at `κ = 1` (paper: 100 N m/rad).
        k_r: f64 = 100.0, "N m/rad";
        /// Damping ratio of `D_d` (1 = critical).
        zeta: f64 = 1.0, "1";
        /// Posture stiffness of the null-space term.
        k_null: f64 = 2.0, "N m/rad";
        /// Posture damping of the null-space term.
        d_null: f64 = 0.5, "N m s/rad";
        /// Rest posture of the null-space term; empty: the joint positions of the first tick.
        q_rest: Vec<f64> = Vec::new(), "rad";
        /// Largest angular rate of the desired orientation `Q_d`.
        max_rot_rate: f64 = 0.5, "rad/s";
    }
}

/// `impedance_controller` block (see the module documentation).
pub struct ImpedanceController {
    n: usize,
    core: ImpedanceCore,
}

fn input<'a>(u: &Inputs<'a>) -> ImpedanceInput<'a> {
    ImpedanceInput {
        kappa: u.f64(0),
        p_ref: u.vec3(1),
        v_ref: u.vec3(2),
        f_ref: u.vec3(3),
        n_c: u.vec3(4),
        f_c: u.vec3(6),
        p: u.vec3(7),
        quat: u.quat(8),
        v: u.vec3(9),
        w: u.vec3(10),
        j: u.slice(11),
        m: u.slice(12),
        q: u.slice(13),
        qdot: u.slice(14),
        tank: u.f64(15),
    }
}

impl BlockKind for ImpedanceController {
    const KIND: &'static str = "impedance_controller";
    const SUMMARY: &'static str =
        "Cartesian impedance controller, variable stiffness of eq. (22), no force loop (hybrid_controller's ports)";
    type Params = ImpedanceControllerParams;

    fn build(p: ImpedanceControllerParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("joints", p.joints, 1)?;
        check::all_finite("q_rest", &p.q_rest)?;
        let q_rest = match p.q_rest.len() {
            0 => None,
            len if len == p.joints => Some(p.q_rest.clone()),
            len => {
                return Err(ParamError::new("q_rest", format!("must be empty or hold {} values, got {len}", p.joints)))
            }
        };
        let gains = ImpedanceGains {
            k_t: check::positive("k_t", p.k_t)?,
            k_r: check::positive("k_r", p.k_r)?,
            zeta: check::non_negative("zeta", p.zeta)?,
            k_null: check::non_negative("k_null", p.k_null)?,
            d_null: check::non_negative("d_null", p.d_null)?,
            max_rot_rate: check::positive("max_rot_rate", p.max_rot_rate)?,
        };
        Ok(Self { n: p.joints, core: ImpedanceCore::new(p.joints, gains, q_rest) })
    }
}

impl Block for ImpedanceController {
    fn inputs(&self) -> Vec<InputPort> {
        let (n, ft) = (self.n, InputPort::feedthrough);
        vec![
            ft("kappa", PortType::F64, "1", "automation level κ"),
            ft("p_ref", PortType::Vec3, "m", "reference position p'_d"),
            ft("v_ref", PortType::Vec3, "m/s", "reference velocity"),
            ft("F_ref", PortType::Vec3, "N", "desired force on the environment F_d (fed forward)"),
            ft("n_c", PortType::Vec3, "1", "estimated inward surface normal"),
            ft("R", PortType::Mat3, "1", "rotation base -> task frame (not used: no force axis)"),
            ft("F_c", PortType::Vec3, "N", "force of the environment on the tool (for F_e only)"),
            ft("p", PortType::Vec3, "m", "tool tip position"),
            ft("quat", PortType::Quat, "1", "tool orientation"),
            ft("v", PortType::Vec3, "m/s", "tip linear velocity"),
            ft("w", PortType::Vec3, "rad/s", "tool angular velocity"),
            ft("J", PortType::Matrix(6, n), "m, 1", "geometric Jacobian at the tip"),
            ft("M", PortType::Matrix(n, n), "kg m^2", "joint mass matrix"),
            ft("q", PortType::Vector(n), "rad", "joint positions"),
            ft("qdot", PortType::Vector(n), "rad/s", "joint velocities"),
            ft("tank", PortType::F64, "1", "tank scale of the variable stiffness (1 without a tank)"),
            ft("F_ext", PortType::Vec6, "N, N m", "estimated external wrench at the tip (not used)"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("tau", PortType::Vector(self.n), "N m", "commanded joint torque"),
            OutputPort::new("P_var", PortType::F64, "W", "power injected by the variable stiffness"),
            OutputPort::new("P_diss", PortType::F64, "W", "power dissipated by the damping"),
            OutputPort::new("F_e", PortType::Vec3, "N", "force error F_d + F_c (not fed back)"),
            OutputPort::new("x_err", PortType::Vec6, "m, 1", "tracking error [p_ref - p; eps_e]"),
        ]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let out = self.core.output(&input(u), tick.dt, y.slice_mut(0));
        y.set_f64(1, out.p_var);
        y.set_f64(2, out.p_diss);
        y.set_vec3(3, &out.f_e);
        y.set_vec6(4, &out.x_err);
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        self.core.update(&input(u));
    }
}

#[cfg(test)]
mod tests {
    use super::super::hybrid::HybridController;
    use super::*;
    use nalgebra::{DMatrix, Matrix3};
    use pa_graph_engine::Harness;

    fn point_like(h: &mut Harness, f_c: f64) {
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        h.set_f64("kappa", 1.0)
            .set_f64("tank", 1.0)
            .set_vec3("p_ref", Vector3::new(0.01, 0.0, -0.002))
            .set_vec3("n_c", Vector3::new(0.0, 0.0, -1.0))
            .set_mat3("R", &Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)))
            .set_quat("quat", &down)
            .set_vec3("F_ref", Vector3::new(0.0, 0.0, -10.0))
            .set_vec3("F_c", Vector3::new(0.0, 0.0, f_c))
            .set("J", DMatrix::<f64>::identity(6, 6).as_slice())
            .set("M", DMatrix::<f64>::identity(6, 6).as_slice());
    }

    #[test]
    fn has_the_hybrid_controllers_ports() {
        let a = Harness::with_defaults::<ImpedanceController>(0.001);
        let b = Harness::with_defaults::<HybridController>(0.001);
        let sig = |h: &Harness| {
            let ins: Vec<_> = h.input_ports().iter().map(|p| (p.name.clone(), p.ty, p.unit, p.feedthrough)).collect();
            let outs: Vec<_> = h.output_ports().iter().map(|p| (p.name.clone(), p.ty, p.unit)).collect();
            (ins, outs)
        };
        assert_eq!(sig(&a), sig(&b));
    }

    #[test]
    fn springs_every_axis_and_feeds_the_force_forward_without_feedback() {
        let params = ImpedanceControllerParams { joints: 6, k_null: 0.0, d_null: 0.0, ..Default::default() };
        let mut h = Harness::with_params::<ImpedanceController>(params, 0.001);
        point_like(&mut h, 8.0);
        h.tick();
        // J = I: tau is the wrench. x: k_T 0.01 = 25. z: k_T (-0.002) + F_d = -5 - 10 (no K_P F_e).
        let tau = h.dvector("tau");
        assert!((tau[0] - 25.0).abs() < 1e-9, "{tau}");
        assert!((tau[2] + 15.0).abs() < 1e-9, "{tau}");
        assert_eq!(h.vec3("F_e"), Vector3::new(0.0, 0.0, -2.0));
        // the measured force does not change the torque, over ticks either (no integral)
        let first = tau.clone();
        point_like(&mut h, 30.0);
        h.tick();
        assert_eq!(h.dvector("tau"), first);
        // at kappa = 0 the arm is free
        h.set_f64("kappa", 0.0).tick();
        assert!(h.dvector("tau").iter().all(|t| *t == 0.0));
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let bad = |p: ImpedanceControllerParams| ImpedanceController::build(p, &ctx).err().and_then(|e| e.param);
        assert_eq!(bad(ImpedanceControllerParams { k_t: 0.0, ..Default::default() }).as_deref(), Some("k_t"));
        assert_eq!(
            bad(ImpedanceControllerParams { q_rest: vec![0.0; 3], ..Default::default() }).as_deref(),
            Some("q_rest")
        );
        assert_eq!(bad(ImpedanceControllerParams { joints: 0, ..Default::default() }).as_deref(), Some("joints"));
    }
}

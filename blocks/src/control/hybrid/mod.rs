//! `hybrid_controller`: the paper's hybrid force/position controller, eqs. (18)-(22).
//!
//! ```text
//! τ   = τ_p + τ_f (+ τ_n)                                            eq. (18)
//! τ_p = J^T U (K_d(κ) x̃ + D_d(κ) ṽ)                                  eq. (19)
//! τ_f = κ J^T (I - U) (F_d + K_P F_e + K_I ∫F_e),  F_e = F_d + F_c    eq. (20)
//! U   = blockdiag(R^T S R, I3),  S = diag(1, 1, 0)                    eq. (21)
//! K_d = blockdiag(κ k_T I3, κ k_R I3)                                 eq. (22)
//! ```
//! `x̃ = [p_ref - p; ε_e]` with `Q̃ = Q_d * Q^{-1} = [η_e, ε_e]` (short way),
//! `ṽ = [v_ref - v; -ω]`, wrenches `[F; 0]` (forces are 3-D). The commanded
//! torque is added to the robot's own gravity compensation.
//!
//! Choices the paper leaves open (details in the submodules):
//! - `Q_d` ([`orientation`]): tool +z along `n_c`, yaw kept from the tool
//!   orientation at the first tick (`Q_d = R_min(z_0 → n_c) Q_0`).
//! - `D_d` ([`gains`]): modal critical damping with the Cartesian inertia
//!   `Λ = (J M^{-1} J^T)^{-1}` ([`inertia`]), `D_d ∝ sqrt(κ)`, 0 at `κ = 0`.
//! - `τ_n` ([`null_space`]): a posture term `N^T (-k_n (q - q_rest) - d_n q̇)`
//!   in the dynamically consistent null space, not in the paper.
//! - Energy tank ([`core`], [`crate::control::energy_tank`]): `K_c = 0`, the
//!   whole spring is variable and scaled by the `tank` input `alpha`;
//!   `P_var = -ṽ^T U alpha K_d x̃`, `P_diss = ṽ^T U D_d U ṽ`, output as the exact
//!   work of the forces held over the previous tick (so one tick late).
//!   Wire `tank` to a constant 1 to run without a tank.
//! - Force integral: `İ = κ (I - P) F_e - (1 - κ) I / τ_I`, frozen out of contact, clamped.
//! - Force/motion decoupling ([`core`]): in contact the motion wrench, the measured
//!   tangential force and the modelled joint friction are kept from pressing through the
//!   inertial coupling `Λ^{-1}`, so the normal force is eq. (20)'s at any speed.
//!
//! ## Ports (all inputs direct feedthrough)
//! | port | dir | type | unit | meaning |
//! |---|---|---|---|---|
//! | `kappa` | in | `f64` | 1 | automation level `κ`, clamped to [0, 1] |
//! | `p_ref` | in | `vec3` | m | reference position `p'_d` |
//! | `v_ref` | in | `vec3` | m/s | reference velocity |
//! | `F_ref` | in | `vec3` | N | desired force on the environment `F_d` |
//! | `n_c` | in | `vec3` | 1 | estimated inward normal (sets `Q_d`) |
//! | `R` | in | `mat3` | 1 | rotation base -> task (sets `U`), third row `n_c^T` |
//! | `F_c` | in | `vec3` | N | force of the environment on the tool |
//! | `p` | in | `vec3` | m | tool tip position |
//! | `quat` | in | `quat` | 1 | tool orientation `Q` |
//! | `v` | in | `vec3` | m/s | tip linear velocity |
//! | `w` | in | `vec3` | rad/s | tool angular velocity |
//! | `J` | in | `matrix[6xn]` | m, 1 | geometric Jacobian at the tip, linear rows first |
//! | `M` | in | `matrix[nxn]` | kg m^2 | joint mass matrix |
//! | `q` | in | `vector[n]` | rad | joint positions |
//! | `qdot` | in | `vector[n]` | rad/s | joint velocities |
//! | `tank` | in | `f64` | 1 | tank scale `alpha` of the stiffness (1 = no tank) |
//! | `F_ext` | in | `vec6` | N, N m | estimated external wrench at the tip (observer.F_rob): its tangential force and moment are decoupled from the normal force |
//! | `tau` | out | `vector[n]` | N m | commanded joint torque |
//! | `P_var` | out | `f64` | W | power injected by the variable stiffness (last tick) |
//! | `P_diss` | out | `f64` | W | power dissipated by the damping (last tick) |
//! | `F_e` | out | `vec3` | N | force error `F_d + F_c` |
//! | `x_err` | out | `vec6` | m, 1 | `x̃ = [p̃; ε_e]` |
//!
//! ## Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `joints` | 7 | 1 | `n` |
//! | `k_t` | 2500 (paper) | N/m | `k_T` |
//! | `k_r` | 100 (paper) | N m/rad | `k_R` |
//! | `k_p` | 0.1 (paper) | 1 | `K_P` |
//! | `k_i` | 0.1 (paper) | 1/s | `K_I` |
//! | `zeta` | 1.0 | 1 | damping ratio of `D_d` |
//! | `k_null` | 2.0 | N m/rad | posture stiffness `k_n` |
//! | `d_null` | 0.5 | N m s/rad | posture damping `d_n` |
//! | `q_rest` | `[]` | rad | rest posture (`[]`: the first `q`) |
//! | `integral_max` | 10 | N | bound of `|K_I ∫F_e|` |
//! | `max_rot_rate` | 0.5 | rad/s | largest rate of `Q_d`: the tool turns smoothly to a new normal |
//! | `contact_force` | 0.5 | N | `|F̄_c|` below which the integral is frozen and every axis is position-controlled (no surface to press on) |
//! | `force_tau` | 0.02 | s | time constant of `F̄_c`, the low-passed `F_c` of the contact test and the decoupling |
//! | `integral_leak` | 1.0 | s | `τ_I`: the integral forgets at the rate `(1 - κ) / τ_I` while the person guides |
//! | `joint_friction` | 0 | N m s/rad | viscous joint friction of the model, decoupled from the normal force |
//! | `q_min`, `q_max` | `[]` | rad | joint limits of the barrier ([`joint_limits`]; empty: off) |
//! | `limit_margin` | 0.02 | rad | spring zone before a limit |
//! | `limit_stiffness`, `limit_damping` | 2000, 5 | N m/rad, N m s/rad | spring and damping in that zone |
//! | `limit_braking`, `limit_brake_rate` | 5, 50 | rad/s², 1/s | a joint approaches the zone no faster than it stops at `limit_braking` |

pub mod core;
pub mod gains;
pub mod inertia;
pub mod joint_limits;
pub mod null_space;
pub mod orientation;

#[cfg(test)]
mod core_tests;
#[cfg(test)]
mod passivity_tests;

pub use self::core::{ControlInput, ControlOutput, HybridCore, HybridGains};
pub use self::joint_limits::JointLimits;

use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

params! {
    /// Parameters of [`HybridController`].
    pub struct HybridControllerParams {
        /// Number of joints `n` (sizes `J`, `M`, `q`, `qdot`, `tau`).
        joints: usize = 7, "1";
        /// `k_T`: maximum translational stiffness, at `κ = 1` (paper: 2500 N/m).
        k_t: f64 = 2500.0, "N/m";
        /// `k_R`: maximum rotational stiffness, at `κ = 1` (paper: 100 N m/rad).
        k_r: f64 = 100.0, "N m/rad";
        /// `K_P`: proportional gain on the force error (paper: 0.1).
        k_p: f64 = 0.1, "1";
        /// `K_I`: integral gain on the force error (paper: 0.1).
        k_i: f64 = 0.1, "1/s";
        /// Damping ratio of `D_d` (1 = critical, the paper's choice).
        zeta: f64 = 1.0, "1";
        /// Posture stiffness `k_n` of the null-space term (not in the paper).
        k_null: f64 = 2.0, "N m/rad";
        /// Posture damping `d_n` of the null-space term (not in the paper).
        d_null: f64 = 0.5, "N m s/rad";
        /// Rest posture of the null-space term; empty: the joint positions of the first tick.
        q_rest: Vec<f64> = Vec::new(), "rad";
        /// Anti-windup bound of the integral force term `|K_I ∫F_e|`.
        integral_max: f64 = 10.0, "N";
        /// Contact threshold on `|F_c|`: below it the force integral is frozen.
        contact_force: f64 = 0.5, "N";
        /// Largest angular rate of the desired orientation `Q_d` (it slews to a new normal).
        max_rot_rate: f64 = 0.5, "rad/s";
        /// Time constant of the low-passed `F_c` read by the contact test and the decoupling.
        force_tau: f64 = 0.02, "s";
        /// `τ_I`: the force integral forgets at the rate `(1 - κ) / τ_I` (anti-windup while guided).
        integral_leak: f64 = 1.0, "s";
        /// Viscous joint friction of the model (`τ_f = -d q̇`), decoupled from the normal force.
        joint_friction: f64 = 0.0, "N m s/rad";
        /// Lower joint limits of the barrier (empty: no barrier; not in the paper).
        q_min: Vec<f64> = Vec::new(), "rad";
        /// Upper joint limits of the barrier (empty: no barrier).
        q_max: Vec<f64> = Vec::new(), "rad";
        /// Zone before a joint limit where the barrier's spring pushes back.
        limit_margin: f64 = 0.02, "rad";
        /// Barrier spring stiffness.
        limit_stiffness: f64 = 2000.0, "N m/rad";
        /// Barrier damping in the spring zone (toward the limit only).
        limit_damping: f64 = 5.0, "N m s/rad";
        /// Braking deceleration: a joint approaches the spring zone no faster than it can stop at this rate (0: off).
        limit_braking: f64 = 5.0, "rad/s^2";
        /// Braking rate of the excess velocity toward a limit (scaled by the joint's inertia).
        limit_brake_rate: f64 = 50.0, "1/s";
    }
}

/// `hybrid_controller` block: eqs. (18)-(22). See the module documentation.
pub struct HybridController {
    n: usize,
    core: HybridCore,
}

const KAPPA: usize = 0;
const P_REF: usize = 1;
const V_REF: usize = 2;
const F_REF: usize = 3;
const N_C: usize = 4;
const R: usize = 5;
const F_C: usize = 6;
const P: usize = 7;
const QUAT: usize = 8;
const V: usize = 9;
const W: usize = 10;
const J: usize = 11;
const M: usize = 12;
const Q: usize = 13;
const QDOT: usize = 14;
const TANK: usize = 15;
const F_EXT: usize = 16;

const TAU: usize = 0;
const P_VAR: usize = 1;
const P_DISS: usize = 2;
const F_E: usize = 3;
const X_ERR: usize = 4;

fn control_input<'a>(u: &Inputs<'a>) -> ControlInput<'a> {
    ControlInput {
        kappa: u.f64(KAPPA),
        p_ref: u.vec3(P_REF),
        v_ref: u.vec3(V_REF),
        f_ref: u.vec3(F_REF),
        n_c: u.vec3(N_C),
        r: u.mat3(R),
        f_c: u.vec3(F_C),
        p: u.vec3(P),
        quat: u.quat(QUAT),
        v: u.vec3(V),
        w: u.vec3(W),
        j: u.slice(J),
        m: u.slice(M),
        q: u.slice(Q),
        qdot: u.slice(QDOT),
        tank: u.f64(TANK),
        f_ext: u.vec6(F_EXT),
    }
}

impl BlockKind for HybridController {
    const KIND: &'static str = "hybrid_controller";
    const SUMMARY: &'static str = "hybrid force/position controller with variable stiffness, eqs. (18)-(22)";
    type Params = HybridControllerParams;

    fn build(p: HybridControllerParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("joints", p.joints, 1)?;
        check::positive("k_t", p.k_t)?;
        check::positive("k_r", p.k_r)?;
        check::non_negative("k_p", p.k_p)?;
        check::non_negative("k_i", p.k_i)?;
        check::non_negative("zeta", p.zeta)?;
        check::non_negative("k_null", p.k_null)?;
        check::non_negative("d_null", p.d_null)?;
        check::non_negative("integral_max", p.integral_max)?;
        check::non_negative("contact_force", p.contact_force)?;
        check::all_finite("q_rest", &p.q_rest)?;
        let q_rest = match p.q_rest.len() {
            0 => None,
            len if len == p.joints => Some(p.q_rest.clone()),
            len => {
                return Err(ParamError::new(
                    "q_rest",
                    format!("must be empty (first posture) or hold `joints` = {} values, got {len}", p.joints),
                ))
            }
        };
        let gains = HybridGains {
            k_t: p.k_t,
            k_r: p.k_r,
            k_p: p.k_p,
            k_i: p.k_i,
            zeta: p.zeta,
            k_null: p.k_null,
            d_null: p.d_null,
            integral_max: p.integral_max,
            contact_force: p.contact_force,
            max_rot_rate: check::positive("max_rot_rate", p.max_rot_rate)?,
            force_tau: check::non_negative("force_tau", p.force_tau)?,
            integral_leak: check::non_negative("integral_leak", p.integral_leak)?,
            joint_friction: check::non_negative("joint_friction", p.joint_friction)?,
        };
        check::all_finite("q_min", &p.q_min)?;
        check::all_finite("q_max", &p.q_max)?;
        let limits_given = !(p.q_min.is_empty() && p.q_max.is_empty());
        if limits_given && (p.q_min.len() != p.joints || p.q_max.len() != p.joints) {
            return Err(ParamError::new("q_min", format!("q_min and q_max need `joints` = {} values each", p.joints)));
        }
        let mut core = HybridCore::new(p.joints, gains, q_rest);
        core.set_joint_limits(JointLimits {
            q_min: p.q_min.clone(),
            q_max: p.q_max.clone(),
            margin: if limits_given { check::non_negative("limit_margin", p.limit_margin)? } else { 0.0 },
            stiffness: check::non_negative("limit_stiffness", p.limit_stiffness)?,
            damping: check::non_negative("limit_damping", p.limit_damping)?,
            braking: if limits_given { check::non_negative("limit_braking", p.limit_braking)? } else { 0.0 },
            brake_rate: check::non_negative("limit_brake_rate", p.limit_brake_rate)?,
        });
        Ok(Self { n: p.joints, core })
    }
}

impl Block for HybridController {
    fn inputs(&self) -> Vec<InputPort> {
        let n = self.n;
        let ft = InputPort::feedthrough;
        vec![
            ft("kappa", PortType::F64, "1", "automation level κ"),
            ft("p_ref", PortType::Vec3, "m", "reference position p'_d"),
            ft("v_ref", PortType::Vec3, "m/s", "reference velocity"),
            ft("F_ref", PortType::Vec3, "N", "desired force on the environment F_d"),
            ft("n_c", PortType::Vec3, "1", "estimated inward surface normal"),
            ft("R", PortType::Mat3, "1", "rotation base -> task frame"),
            ft("F_c", PortType::Vec3, "N", "force of the environment on the tool"),
            ft("p", PortType::Vec3, "m", "tool tip position"),
            ft("quat", PortType::Quat, "1", "tool orientation"),
            ft("v", PortType::Vec3, "m/s", "tip linear velocity"),
            ft("w", PortType::Vec3, "rad/s", "tool angular velocity"),
            ft("J", PortType::Matrix(6, n), "m, 1", "geometric Jacobian at the tip"),
            ft("M", PortType::Matrix(n, n), "kg m^2", "joint mass matrix"),
            ft("q", PortType::Vector(n), "rad", "joint positions"),
            ft("qdot", PortType::Vector(n), "rad/s", "joint velocities"),
            ft("tank", PortType::F64, "1", "tank scale of the variable stiffness (1 without a tank)"),
            ft("F_ext", PortType::Vec6, "N, N m", "estimated external wrench at the tip (observer F_rob)"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("tau", PortType::Vector(self.n), "N m", "commanded joint torque, eq. (18)"),
            OutputPort::new("P_var", PortType::F64, "W", "power injected by the variable stiffness"),
            OutputPort::new("P_diss", PortType::F64, "W", "power dissipated by the damping"),
            OutputPort::new("F_e", PortType::Vec3, "N", "force error F_d + F_c, eq. (20)"),
            OutputPort::new("x_err", PortType::Vec6, "m, 1", "tracking error [p_ref - p; eps_e]"),
        ]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let input = control_input(u);
        let out = self.core.output(&input, tick.dt, y.slice_mut(TAU));
        y.set_f64(P_VAR, out.p_var);
        y.set_f64(P_DISS, out.p_diss);
        y.set_vec3(F_E, &out.f_e);
        y.set_vec6(X_ERR, &out.x_err);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.update(&control_input(u), tick.dt);
    }
}

#[cfg(test)]
mod block_tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};
    use pa_graph_engine::Harness;

    fn params(joints: usize) -> HybridControllerParams {
        HybridControllerParams { joints, ..Default::default() }
    }

    #[test]
    fn ports_follow_the_contract() {
        let h = Harness::with_params::<HybridController>(params(7), 0.001);
        let names: Vec<_> = h.input_ports().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "kappa", "p_ref", "v_ref", "F_ref", "n_c", "R", "F_c", "p", "quat", "v", "w", "J", "M", "q", "qdot",
                "tank", "F_ext"
            ]
        );
        assert!(h.input_ports().iter().all(|p| p.feedthrough));
        assert_eq!(h.input_ports()[11].ty, PortType::Matrix(6, 7));
        let outs: Vec<_> = h.output_ports().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(outs, ["tau", "P_var", "P_diss", "F_e", "x_err"]);
    }

    #[test]
    fn harness_tick_matches_a_hand_computation() {
        // Point-like "robot": J = I, M = I. Table: n_c = -z, R = half turn about x.
        let mut h = Harness::with_params::<HybridController>(
            HybridControllerParams { k_null: 0.0, d_null: 0.0, ..params(6) },
            0.001,
        );
        let r = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        h.set_f64("kappa", 1.0)
            .set_f64("tank", 1.0)
            .set_vec3("p_ref", Vector3::new(0.01, 0.0, 0.0))
            .set_vec3("n_c", Vector3::new(0.0, 0.0, -1.0))
            .set_mat3("R", &r)
            .set_quat("quat", &down)
            .set_vec3("F_ref", Vector3::new(0.0, 0.0, -10.0))
            .set_vec3("F_c", Vector3::new(0.0, 0.0, 8.0))
            .set("J", DMatrix::<f64>::identity(6, 6).as_slice())
            .set("M", DMatrix::<f64>::identity(6, 6).as_slice())
            .tick();
        // tau_x = k_T 0.01 = 25; tau_z = F_d + K_P F_e = -10 + 0.1 (-2) = -10.2.
        let tau = h.dvector("tau");
        assert!((tau[0] - 25.0).abs() < 1e-9, "{tau}");
        assert!((tau[2] + 10.2).abs() < 1e-9, "{tau}");
        assert!(tau[1].abs() + tau[3].abs() + tau[4].abs() + tau[5].abs() < 1e-9);
        assert_eq!(h.vec3("F_e"), Vector3::new(0.0, 0.0, -2.0));
        assert!((h.vec6("x_err")[0] - 0.01).abs() < 1e-15);
        // The integral of F_e = -2 N along z over one tick adds K_I * (-2) * dt.
        h.tick();
        assert!((h.dvector("tau")[2] - (-10.2 + 0.1 * -2.0 * 0.001)).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let bad = |p: HybridControllerParams| HybridController::build(p, &ctx).err().and_then(|e| e.param);
        assert_eq!(bad(HybridControllerParams { k_t: 0.0, ..params(7) }).as_deref(), Some("k_t"));
        assert_eq!(bad(HybridControllerParams { k_i: f64::NAN, ..params(7) }).as_deref(), Some("k_i"));
        assert_eq!(bad(HybridControllerParams { joints: 0, ..params(7) }).as_deref(), Some("joints"));
        assert_eq!(bad(HybridControllerParams { q_rest: vec![0.0; 3], ..params(7) }).as_deref(), Some("q_rest"));
        assert!(HybridController::build(HybridControllerParams { q_rest: vec![0.1; 7], ..params(7) }, &ctx).is_ok());
    }

    #[test]
    fn default_inputs_give_zero_torque_and_no_nan() {
        let mut h = Harness::with_params::<HybridController>(params(7), 0.001);
        h.run(3);
        assert!(h.dvector("tau").iter().all(|t| *t == 0.0));
        assert_eq!(h.f64("P_var"), 0.0);
    }
}

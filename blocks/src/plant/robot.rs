//! `robot`: a torque-controlled 7-DOF arm (by default the KUKA LWR 4+ with a wiping
//! tool) with rigid-body dynamics, gravity compensation, joint limits, viscous joint
//! friction and penalty contact of the tool tip with a plane.
//!
//! The arm is read from a URDF (`urdf`: the built-in `builtin:kuka_lwr4plus`, compiled into
//! the binary, or a file resolved against the diagram's folder): the
//! revolute joints of the serial chain `base_link` -> `tip_link`, fixed links lumped
//! ([`dynamics::model`](super::dynamics::model)). The pure core is
//! [`ArmSim`].
//!
//! # Equations
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_m - d q̇ + J_c^T F_c + J_h^T [F_h; T_h] + J^T w`, where
//! - `τ_m = sat(τ + g(q))`: commanded torque plus gravity compensation from the
//!   model (as on the real robot), saturated at the URDF effort limits;
//! - `d`: `joint_damping`;
//! - `F_c = -f_n n + F_t` with penetration `d_p = (p - point) · n`, if `d_p > 0`:
//!   `f_n = max(0, k d_p + c ḋ_p)`, `F_t = -mu f_n v_t / sqrt(|v_t|² + v_eps²)`
//!   (`material = [k, c, mu, v_eps]`, `n` the inward `normal`), through the tip
//!   Jacobian `J_c`;
//! - `F_h` at the handle point (`handle_offset` in the last joint's link frame),
//!   through that point's Jacobian `J_h`;
//! - `w = [F_d; T_d]` the `disturbance`, an external wrench on the tool (a bump, a
//!   collision; fault injection, issue #11): `F_d` at the tool tip, `T_d` on the tool,
//!   through the tip Jacobian `J`. It is applied as the equivalent wrench at the handle
//!   point, `F_d` and `T_d + (p - p_h) × F_d` with the lever arm of the tick's start state,
//!   held over the tick like the person's force. All zeros: nothing is added (bit for bit
//!   the run without it).
//!
//! `M` by the composite-rigid-body algorithm, `C q̇ + g` by recursive Newton-Euler,
//! `C^T q̇ = ∂T/∂q` in closed form. Each tick is integrated in Runge-Kutta sub-steps (RK4's
//! weights; the full dynamics at one configuration per sub-step, the midpoint stages' `M`,
//! `g` and `C q̇` extrapolated from the last sub-step boundaries, their contact exact:
//! [`ArmSim`]'s doc) with the inputs held, at
//! least `substeps`, more when the local error or the contact's stiffness needs them ([`dynamics::step_size`](super::dynamics::step_size)); contact is
//! evaluated at every stage.
//! Velocities are clamped at the URDF velocity limits and positions stopped at the
//! position limits (inelastic); `limit` is true on a tick whose update reached a
//! torque, velocity or position limit.
//!
//! # Ports
//! All inputs are read in `update` only (non-feedthrough), so every output at tick
//! time `t` describes the state at `t`.
//!
//! | port | dir | type | unit | meaning |
//! |---|---|---|---|---|
//! | `tau` | in | `vector[n]` | N m | commanded torque (gravity compensation is added inside) |
//! | `F_h` | in | `vec3` | N | the person's force at the handle, base frame |
//! | `T_h` | in | `vec3` | N m | the person's torque on the last link (the hand holds the tool's orientation), base frame |
//! | `normal` | in | `vec3` | 1 | surface normal, pointing into the surface |
//! | `point` | in | `vec3` | m | a point of the surface |
//! | `material` | in | `vector[4]` | | `[stiffness N/m, damping N s/m, friction, v_eps m/s]` |
//! | `disturbance` | in | `vec6` | N, N m | external wrench `[F; T]` on the tool, force at the tip, base frame (wire a zero `constant` when unused) |
//! | `q` | out | `vector[n]` | rad | joint positions |
//! | `qdot` | out | `vector[n]` | rad/s | joint velocities |
//! | `p` | out | `vec3` | m | tool tip position |
//! | `quat` | out | `quat` | | tool tip orientation (tool +z along the tool), sign kept continuous |
//! | `v` | out | `vec3` | m/s | tip linear velocity |
//! | `w` | out | `vec3` | rad/s | tip angular velocity |
//! | `J` | out | `matrix[6xn]` | | geometric Jacobian at the tip, linear rows first, base frame |
//! | `M` | out | `matrix[nxn]` | kg m² | joint-space mass matrix |
//! | `ctqd` | out | `vector[n]` | N m | `C(q, q̇)^T q̇` |
//! | `tau_applied` | out | `vector[n]` | N m | `τ_m - g(q)` averaged over the last update (after limits, without gravity compensation) |
//! | `F_contact` | out | `vec3` | N | force of the surface on the tool at this state (surface of the last update; zero before the first) |
//! | `handle_p` | out | `vec3` | m | handle point |
//! | `handle_v` | out | `vec3` | m/s | handle point velocity |
//! | `limit` | out | `bool` | | a limit was reached in the last update |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `urdf` | `builtin:kuka_lwr4plus` | | `builtin:<name>` ([`urdf_source::BUILTIN`](super::urdf_source::BUILTIN)) or a URDF file, relative to the diagram's folder |
//! | `base_link` | `base_link` | | first link of the chain (fixed to the ground) |
//! | `tip_link` | `tool_tip` | | last link of the chain: the tool tip |
//! | `q0` | [`DEFAULT_Q0`] | rad | initial joint positions (the arm starts at rest) |
//! | `tool_length` | 0 | m | extra, massless tool length beyond `tip_link` along its +z |
//! | `handle_offset` | `[0, 0, 0.04]` | m | handle point in the last joint's link frame |
//! | `joint_damping` | 0.5 | N m s/rad | viscous joint friction |
//! | `substeps` | 1 | 1 | fewest integration sub-steps per tick (RK4; more when the contact needs them) |
//! | `surface_thickness` | 0 | m | the surface is a plate this thick: no contact deeper (0: a half-space) |
//!
//! The default `q0 = [0, -0.46394, 0, 1.42021, 0, -1.25744, 0]` rad (-26.6°, 81.4°,
//! -72.0° on joints 2, 4, 6; the others 0) puts the LWR's tool tip at (0.55, 0, 0.35) m
//! with the tool pointing straight down (tool +z along base -z), elbow up, arm in the
//! x-z plane; every joint is at least 38° from its limits (the elbow angle is set by the
//! reach). It was computed with [`dynamics::ik::solve`](super::dynamics::ik::solve)
//! from the rest posture `[0, -0.5, 0, 1.5, 0, -1, 0]` (a test checks both).

use super::dynamics::contact::Surface;
use super::dynamics::integrate::{ArmSim, Observation};
use super::dynamics::kinematics::rotation_to_quaternion;
use super::dynamics::model::Chain;
use nalgebra::Vector3;
use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Default initial posture of the LWR 4+ (rad): tip at (0.55, 0, 0.35) m, tool down.
pub const DEFAULT_Q0: [f64; 7] = [0.0, -0.463942892078, 0.0, 1.420207792700, 0.0, -1.257441968812, 0.0];

params! {
    /// Parameters of [`Robot`].
    pub struct RobotParams {
        /// The arm's URDF: `builtin:kuka_lwr4plus` (compiled in) or a file, relative to the diagram's folder.
        urdf: String = super::urdf_source::DEFAULT.to_string(), "";
        /// Base link of the chain (fixed to the ground).
        base_link: String = "base_link".to_string(), "";
        /// Tip link of the chain: the tool tip (tool +z from flange to tip).
        tip_link: String = "tool_tip".to_string(), "";
        /// Initial joint positions, one per revolute joint of the chain; the arm starts at rest.
        q0: Vec<f64> = DEFAULT_Q0.to_vec(), "rad";
        /// Extra, massless tool length beyond `tip_link` along its +z axis.
        tool_length: f64 = 0.0, "m";
        /// Where the person holds the robot, in the last joint's link frame.
        handle_offset: [f64; 3] = [0.0, 0.0, 0.04], "m";
        /// Viscous friction of every joint.
        joint_damping: f64 = 0.5, "N m s/rad";
        /// Fewest integration sub-steps per tick (fourth-order Runge-Kutta); more
        /// are taken when the contact's stiffness needs them.
        substeps: usize = 1, "1";
        /// Thickness of the contact surface (a plate): no contact deeper than this (0: a
        /// half-space, contact at any depth).
        surface_thickness: f64 = 0.0, "m";
    }
}

/// The `robot` block (see the module documentation).
pub struct Robot {
    sim: ArmSim,
    obs: Observation,
    quat: [f64; 4],
    /// Plate thickness of the contact surface (m; 0: half-space).
    thickness: f64,
}

const TAU: usize = 0;
const F_H: usize = 1;
const NORMAL: usize = 2;
const T_H: usize = 5;
const POINT: usize = 3;
const MATERIAL: usize = 4;
const DISTURBANCE: usize = 6;

const Q: usize = 0;
const QDOT: usize = 1;
const P: usize = 2;
const QUAT: usize = 3;
const V: usize = 4;
const W: usize = 5;
const J: usize = 6;
const M: usize = 7;
const CTQD: usize = 8;
const TAU_APPLIED: usize = 9;
const F_CONTACT: usize = 10;
const HANDLE_P: usize = 11;
const HANDLE_V: usize = 12;
const LIMIT: usize = 13;

impl Robot {
    /// The simulated arm (state and model).
    pub fn sim(&self) -> &ArmSim {
        &self.sim
    }

    /// The handle wrench `(F_h, T_h)` with the tool wrench `w = [F; T]` (force at the tip)
    /// moved onto the handle point: `F_h + F`, `T_h + T + (p - p_h) × F`, the lever arm of
    /// the state `output` last observed. A zero or non-finite `w` adds nothing.
    fn with_disturbance(&self, w: &[f64], f_h: Vector3<f64>, t_h: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        if w.iter().all(|x| *x == 0.0) || !w.iter().all(|x| x.is_finite()) {
            return (f_h, t_h);
        }
        let f = Vector3::new(w[0], w[1], w[2]);
        let t = Vector3::new(w[3], w[4], w[5]);
        let lever = self.obs.p - self.obs.handle_p;
        (f_h + f, t_h + t + lever.cross(&f))
    }
}

impl BlockKind for Robot {
    const KIND: &'static str = "robot";
    const SUMMARY: &'static str = "torque-controlled arm from a URDF: rigid-body dynamics, limits, tool contact";
    type Params = RobotParams;

    fn build(p: RobotParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("dt", ctx.dt)?;
        check::finite("tool_length", p.tool_length)?;
        check::all_finite("handle_offset", &p.handle_offset)?;
        check::non_negative("joint_damping", p.joint_damping)?;
        check::at_least("substeps", p.substeps, 1)?;
        check::at_most("substeps", p.substeps, limits::MAX_SUBSTEPS as usize, "limits::MAX_SUBSTEPS")?;
        check::all_finite("q0", &p.q0)?;
        let urdf = super::urdf_source::load(&p.urdf, ctx).map_err(|e| ParamError::new("urdf", e))?;
        let mut chain = Chain::from_urdf_str(&urdf.text, &urdf.source, &p.base_link, &p.tip_link)
            .map_err(|e| ParamError::new("urdf", e.0))?;
        let n = chain.dof();
        if p.q0.len() != n {
            return Err(ParamError::new(
                "q0",
                format!("needs {n} values (one per joint of `{}`), got {}", urdf.source, p.q0.len()),
            ));
        }
        for (j, q) in chain.joints.iter().zip(&p.q0) {
            if *q < j.lower || *q > j.upper {
                return Err(ParamError::new(
                    "q0",
                    format!("{q} rad is outside joint `{}`'s limits [{}, {}]", j.name, j.lower, j.upper),
                ));
            }
        }
        let extension = chain.tip.rot * Vector3::new(0.0, 0.0, p.tool_length);
        chain.tip.pos += extension;
        let mut sim = ArmSim::new(chain, &p.q0).map_err(|e| ParamError::new("urdf", e.0))?;
        sim.joint_damping = p.joint_damping;
        sim.substeps = p.substeps;
        sim.handle = Vector3::from(p.handle_offset);
        let thickness = check::non_negative("surface_thickness", p.surface_thickness)?;
        Ok(Self { sim, obs: Observation::new(n), quat: [0.0, 0.0, 0.0, 1.0], thickness })
    }
}

impl Block for Robot {
    fn inputs(&self) -> Vec<InputPort> {
        let n = self.sim.dof();
        vec![
            InputPort::state(
                "tau",
                PortType::Vector(n),
                "N m",
                "commanded joint torque (gravity compensation added inside)",
            ),
            InputPort::state("F_h", PortType::Vec3, "N", "the person's force at the handle, base frame"),
            InputPort::state("normal", PortType::Vec3, "1", "surface normal, pointing into the surface"),
            InputPort::state("point", PortType::Vec3, "m", "a point of the surface"),
            InputPort::state(
                "material",
                PortType::Vector(4),
                "",
                "[stiffness N/m, damping N s/m, friction, v_eps m/s]",
            ),
            InputPort::state("T_h", PortType::Vec3, "N m", "the person's torque on the last link, base frame"),
            InputPort::state(
                "disturbance",
                PortType::Vec6,
                "N, N m",
                "external wrench [F; T] on the tool, force at the tip, base frame",
            ),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        let n = self.sim.dof();
        vec![
            OutputPort::new("q", PortType::Vector(n), "rad", "joint positions"),
            OutputPort::new("qdot", PortType::Vector(n), "rad/s", "joint velocities"),
            OutputPort::new("p", PortType::Vec3, "m", "tool tip position"),
            OutputPort::new("quat", PortType::Quat, "1", "tool tip orientation [x, y, z, w]"),
            OutputPort::new("v", PortType::Vec3, "m/s", "tool tip linear velocity"),
            OutputPort::new("w", PortType::Vec3, "rad/s", "tool tip angular velocity"),
            OutputPort::new("J", PortType::Matrix(6, n), "", "geometric Jacobian at the tip, linear rows first"),
            OutputPort::new("M", PortType::Matrix(n, n), "kg m^2", "joint-space mass matrix"),
            OutputPort::new("ctqd", PortType::Vector(n), "N m", "C(q, qdot)^T qdot"),
            OutputPort::new("tau_applied", PortType::Vector(n), "N m", "applied torque after limits, without g(q)"),
            OutputPort::new("F_contact", PortType::Vec3, "N", "force of the surface on the tool"),
            OutputPort::new("handle_p", PortType::Vec3, "m", "handle point"),
            OutputPort::new("handle_v", PortType::Vec3, "m/s", "handle point velocity"),
            OutputPort::new("limit", PortType::Bool, "", "a torque, velocity or position limit was reached"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        self.sim.observe(&mut self.obs);
        let o = &self.obs;
        y.set_slice(Q, self.sim.q.as_slice());
        y.set_slice(QDOT, self.sim.qd.as_slice());
        y.set_vec3(P, &o.p);
        let c = rotation_to_quaternion(&o.rot).into_inner().coords;
        let dot = c.x * self.quat[0] + c.y * self.quat[1] + c.z * self.quat[2] + c.w * self.quat[3];
        let s = if dot < 0.0 { -1.0 } else { 1.0 };
        self.quat = [s * c.x, s * c.y, s * c.z, s * c.w];
        y.set_slice(QUAT, &self.quat);
        y.set_vec3(V, &o.v);
        y.set_vec3(W, &o.w);
        y.set_slice(J, o.jac.as_slice());
        y.set_slice(M, o.m.as_slice());
        y.set_slice(CTQD, o.ctqd.as_slice());
        y.set_slice(TAU_APPLIED, self.sim.tau_applied.as_slice());
        y.set_vec3(F_CONTACT, &o.f_contact);
        y.set_vec3(HANDLE_P, &o.handle_p);
        y.set_vec3(HANDLE_V, &o.handle_v);
        y.set_bool(LIMIT, self.sim.limit_reached);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let mut surface = Surface::from_signals(u.slice(NORMAL), u.slice(POINT), u.slice(MATERIAL));
        if self.thickness > 0.0 {
            surface.thickness = self.thickness;
        }
        let f_h = u.vec3(F_H);
        let f_h = if f_h.iter().all(|x| x.is_finite()) { f_h } else { Vector3::zeros() };
        let t_h = u.vec3(T_H);
        let t_h = if t_h.iter().all(|x| x.is_finite()) { t_h } else { Vector3::zeros() };
        let (f_h, t_h) = self.with_disturbance(u.slice(DISTURBANCE), f_h, t_h);
        self.sim.step(tick.dt, u.slice(TAU), &f_h, &t_h, &surface);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::dynamics::ik;
    use crate::plant::dynamics::kinematics::Kinematics;
    use nalgebra::{DMatrix, DVector};
    use pa_graph_engine::Harness;
    use std::path::{Path, PathBuf};

    const DT: f64 = 1e-3;

    fn ctx() -> BuildCtx {
        BuildCtx::new(DT, PathBuf::from(env!("CARGO_MANIFEST_DIR")))
    }

    fn harness(p: RobotParams) -> Harness {
        Harness::new(Robot::build(p, &ctx()).unwrap(), DT)
    }

    fn lwr() -> Chain {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/kuka_lwr4plus.urdf");
        Chain::from_urdf_file(&path, "base_link", "tool_tip").unwrap()
    }

    #[test]
    fn ports_follow_the_wiring_contract() {
        let h = harness(RobotParams::default());
        let ins: Vec<(&str, bool)> = h.input_ports().iter().map(|p| (p.name.as_str(), p.feedthrough)).collect();
        assert_eq!(
            ins,
            [
                ("tau", false),
                ("F_h", false),
                ("normal", false),
                ("point", false),
                ("material", false),
                ("T_h", false),
                ("disturbance", false)
            ]
        );
        let outs: Vec<String> = h.output_ports().iter().map(|p| format!("{} {}", p.name, p.ty)).collect();
        let expected = [
            "q vector[7]",
            "qdot vector[7]",
            "p vec3",
            "quat quat",
            "v vec3",
            "w vec3",
            "J matrix[6x7]",
            "M matrix[7x7]",
            "ctqd vector[7]",
            "tau_applied vector[7]",
            "F_contact vec3",
            "handle_p vec3",
            "handle_v vec3",
            "limit bool",
        ];
        assert_eq!(outs, expected);
    }

    #[test]
    fn default_q0_points_the_tool_down_at_the_documented_point() {
        let c = lwr();
        let mut k = Kinematics::new(&c);
        let q0 = DVector::from_column_slice(&DEFAULT_Q0);
        k.update(&c, &q0);
        let tip = k.tip(&c);
        assert!((tip.pos - Vector3::new(0.55, 0.0, 0.35)).norm() < 1e-9, "{}", tip.pos);
        assert!((tip.rot.column(2) + Vector3::z()).norm() < 1e-9);
        for (j, q) in c.joints.iter().zip(&DEFAULT_Q0) {
            let margin = (q - j.lower).min(j.upper - q).to_degrees();
            assert!(margin > 38.0, "{} is {margin:.1} deg from a limit", j.name);
        }
        // It is what the IK gives from the documented rest posture.
        let rest = DVector::from_vec(vec![0.0, -0.5, 0.0, 1.5, 0.0, -1.0, 0.0]);
        let sol = ik::solve(&c, &Vector3::new(0.55, 0.0, 0.35), &-Vector3::z(), &rest, &rest, 2000);
        assert!((sol.q - q0).amax() < 1e-9);
    }

    #[test]
    fn gravity_compensation_holds_the_arm() {
        let mut h = harness(RobotParams::default());
        h.run(1000);
        let q = h.dvector("q");
        assert!((q - DVector::from_column_slice(&DEFAULT_Q0)).amax() < 1e-12);
        assert!(!h.bool("limit"));
        assert!((h.vec3("p") - Vector3::new(0.55, 0.0, 0.35)).norm() < 1e-9);
        // The tool points down: tool +z = base -z.
        let z = h.quat("quat") * Vector3::z();
        assert!((z + Vector3::z()).norm() < 1e-9);
    }

    #[test]
    fn outputs_describe_the_state_before_the_update() {
        let mut h = harness(RobotParams::default());
        let tau = [5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        h.set("tau", &tau).tick();
        // Tick 0 reports the initial state: at rest, nothing applied yet.
        assert_eq!(h.dvector("qdot").amax(), 0.0);
        assert_eq!(h.dvector("tau_applied").amax(), 0.0);
        h.tick();
        assert!(h.dvector("qdot")[0] > 0.0);
        assert!((h.dvector("tau_applied")[0] - 5.0).abs() < 1e-12);
    }

    #[test]
    fn handle_force_drives_the_handle() {
        // Undamped: the damping time constant of the light joint 7 is ~1.5 ms.
        let mut h = harness(RobotParams { joint_damping: 0.0, ..RobotParams::default() });
        let f = Vector3::new(0.0, 20.0, 0.0);
        let c = lwr();
        let mut k = Kinematics::new(&c);
        k.update(&c, &DVector::from_column_slice(&DEFAULT_Q0));
        let hp = k.point_on_last(&Vector3::new(0.0, 0.0, 0.04));
        h.output();
        assert!((h.vec3("handle_p") - hp).norm() < 1e-12);
        // After two ticks q̇ ≈ 2 dt M^{-1} J_h^T F_h (to O(dt²)).
        h.set_vec3("F_h", f).run(2).output();
        let mut tau = DVector::zeros(7);
        k.add_point_force(&hp, &f, &mut tau);
        let m = h.dmatrix("M", 7, 7);
        let qd = h.dvector("qdot");
        let expected = m.clone().cholesky().unwrap().solve(&tau) * (2.0 * DT);
        assert!((&qd - &expected).norm() < 0.01 * expected.norm(), "{qd} vs {expected}");
        assert!(h.vec3("handle_v").dot(&f) > 0.0);
    }

    /// A wrench on the tool acts through the tip Jacobian: after two ticks
    /// `q̇ ≈ 2 dt M^{-1} J^T w` (to O(dt²)), and the tip moves along the force; a zero
    /// wrench leaves the run bit for bit as without it.
    #[test]
    fn disturbance_wrench_acts_at_the_tool_tip() {
        let params = || RobotParams { joint_damping: 0.0, ..RobotParams::default() };
        let w = [0.0, 15.0, -10.0, 0.3, 0.0, 0.2];
        let mut h = harness(params());
        h.output();
        let jac = h.dmatrix("J", 6, 7);
        h.set("disturbance", &w).run(2).output();
        let m = h.dmatrix("M", 7, 7);
        let expected = m.cholesky().unwrap().solve(&(jac.transpose() * DVector::from_column_slice(&w))) * (2.0 * DT);
        let qd = h.dvector("qdot");
        assert!((&qd - &expected).norm() < 0.01 * expected.norm(), "{qd} vs {expected}");
        assert!(h.vec3("v").dot(&Vector3::new(0.0, 15.0, -10.0)) > 0.0);
        // Zero: the same bits as a robot whose disturbance was never set.
        let (mut a, mut b) = (harness(params()), harness(params()));
        let tau = [1.0, -2.0, 0.5, 3.0, 0.0, 0.1, 0.0];
        a.set("tau", &tau).set("disturbance", &[0.0; 6]).run(50).output();
        b.set("tau", &tau).run(50).output();
        assert_eq!(a.get("q"), b.get("q"));
        assert_eq!(a.get("qdot"), b.get("qdot"));
    }

    #[test]
    fn limits_are_enforced_and_reported() {
        let mut h = harness(RobotParams::default());
        let c = lwr();
        let j1 = &c.joints[0];
        // 500 N m on joint 1 (vertical axis, no gravity): saturated at 176 N m.
        h.set("tau", &[500.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).run(2);
        assert!(h.bool("limit"));
        assert!((h.dvector("tau_applied")[0] - j1.effort).abs() < 1e-9);
        // The velocity saturates at 110 deg/s, then the position stops at +170 deg.
        let mut max_qd: f64 = 0.0;
        for _ in 0..3000 {
            h.tick();
            max_qd = max_qd.max(h.dvector("qdot")[0]);
            assert!(h.bool("limit"));
        }
        assert!((max_qd - j1.velocity).abs() < 1e-9, "{max_qd}");
        h.tick();
        assert_eq!(h.dvector("q")[0], j1.upper);
        assert!(h.dvector("qdot")[0].abs() < 1e-9);
        // Pulling back within limits: no limit reported any more.
        h.set("tau", &[-20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).run(2);
        assert!(!h.bool("limit"));
        assert!(h.dvector("q")[0] < j1.upper);
    }

    /// Presses on a table with a commanded tip force `J^T (0, 0, -10) N`: at rest the
    /// surface pushes back with exactly 10 N, and the tip sits 10 N / k below it.
    fn static_press(k: f64) {
        let mut h = harness(RobotParams::default());
        let c = lwr();
        let table_z = 0.35 - 0.005;
        let material = [k, 100.0, 0.2, 0.01];
        h.set_vec3("normal", -Vector3::z()).set_vec3("point", Vector3::new(0.5, 0.0, table_z));
        h.set("material", &material);
        let mut kin = Kinematics::new(&c);
        let mut jac = DMatrix::zeros(6, 7);
        let f_cmd = Vector3::new(0.0, 0.0, -10.0);
        let mut max_force: f64 = 0.0;
        for _ in 0..3000 {
            h.output();
            kin.update(&c, &h.dvector("q"));
            let p = kin.tip(&c).pos;
            kin.jacobian(&p, &mut jac);
            let tau = jac.fixed_rows::<3>(0).transpose() * f_cmd;
            max_force = max_force.max(h.vec3("F_contact").norm());
            h.set("tau", tau.as_slice()).tick();
            assert!(h.dvector("qdot").iter().all(|x| x.is_finite()));
        }
        h.output();
        let f = h.vec3("F_contact");
        let p = h.vec3("p");
        println!("k = {k}: F_contact = {f:?}, penetration = {:.3e} m, max |F| = {max_force:.2} N", table_z - p.z);
        assert!((f - Vector3::new(0.0, 0.0, 10.0)).norm() < 1e-3, "{f}");
        assert!((table_z - p.z - 10.0 / k).abs() < 1e-7, "penetration {}", table_z - p.z);
        assert!(max_force < 100.0, "the approach bounced with {max_force} N");
    }

    #[test]
    fn static_press_matches_the_spring_default_material() {
        static_press(20_000.0);
    }

    #[test]
    fn static_press_is_stable_at_1e5_n_per_m() {
        static_press(1e5);
    }

    #[test]
    fn impact_on_a_stiff_surface_is_stable_and_dissipative() {
        // The tip moves down at 0.5 m/s onto a 1e5 N/m surface 5 mm below; no command.
        let p = RobotParams { joint_damping: 0.0, ..RobotParams::default() };
        let mut robot = Robot::build(p, &ctx()).unwrap();
        let c = lwr();
        let mut kin = Kinematics::new(&c);
        kin.update(&c, &DVector::from_column_slice(&DEFAULT_Q0));
        let mut jac = DMatrix::zeros(6, 7);
        kin.jacobian(&kin.tip(&c).pos, &mut jac);
        let twist = DVector::from_vec(vec![0.0, 0.0, -0.5, 0.0, 0.0, 0.0]);
        let qd0 = jac.transpose() * (&jac * jac.transpose()).cholesky().unwrap().solve(&twist);
        robot.sim.qd.copy_from(&qd0);
        let (t0, _) = robot.sim.energy();
        let mut h = Harness::new(robot, DT);
        h.set_vec3("normal", -Vector3::z()).set_vec3("point", Vector3::new(0.5, 0.0, 0.345));
        h.set("material", &[1e5, 100.0, 0.2, 0.01]);
        let mut contact = false;
        for _ in 0..200 {
            h.tick();
            contact |= h.vec3("F_contact").z > 1.0;
            assert!(h.dvector("qdot").iter().all(|x| x.is_finite()));
        }
        h.output();
        assert!(contact);
        let m = h.dmatrix("M", 7, 7);
        let qd = h.dvector("qdot");
        let t1 = 0.5 * qd.dot(&(&m * &qd));
        assert!(t1 < t0, "kinetic energy grew through the impact: {t0} -> {t1}");
        assert!(h.vec3("v").z > 0.0, "the tool bounces back up");
        println!("impact: T {t0:.4} J -> {t1:.4} J, rebound {:.3} m/s", h.vec3("v").z);
    }

    #[test]
    fn missing_and_malformed_urdf_are_param_errors() {
        let p = RobotParams { urdf: "no/such/arm.urdf".into(), ..RobotParams::default() };
        let e = Robot::build(p, &ctx()).err().unwrap();
        assert_eq!(e.param.as_deref(), Some("urdf"));
        assert!(e.message.contains("no/such/arm.urdf"), "{e}");
        let bad = std::env::temp_dir().join("pa_graph_robot_malformed.urdf");
        std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"><joint").unwrap();
        let p = RobotParams { urdf: bad.display().to_string(), ..RobotParams::default() };
        let e = Robot::build(p, &ctx()).err().unwrap();
        assert_eq!(e.param.as_deref(), Some("urdf"));
        assert!(e.message.contains("malformed"), "{e}");
        let _ = std::fs::remove_file(&bad);
        let p = RobotParams { tip_link: "link_9".into(), ..RobotParams::default() };
        assert_eq!(Robot::build(p, &ctx()).err().unwrap().param.as_deref(), Some("urdf"));
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let p = RobotParams { q0: vec![0.0; 6], ..RobotParams::default() };
        assert_eq!(Robot::build(p, &ctx()).err().unwrap().param.as_deref(), Some("q0"));
        let p = RobotParams { q0: vec![0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0], ..RobotParams::default() };
        let e = Robot::build(p, &ctx()).err().unwrap();
        assert!(e.message.contains("joint_2"), "{e}");
        let p = RobotParams { substeps: 0, ..RobotParams::default() };
        assert_eq!(Robot::build(p, &ctx()).err().unwrap().param.as_deref(), Some("substeps"));
        let p = RobotParams { joint_damping: f64::NAN, ..RobotParams::default() };
        assert_eq!(Robot::build(p, &ctx()).err().unwrap().param.as_deref(), Some("joint_damping"));
    }

    #[test]
    fn tool_length_extends_the_tip() {
        let mut h = harness(RobotParams { tool_length: 0.05, ..RobotParams::default() });
        h.output();
        assert!((h.vec3("p") - Vector3::new(0.55, 0.0, 0.30)).norm() < 1e-9);
    }

    /// The robot in a diagram of a folder that holds no URDF (the default is built in), and
    /// a table 1 mm above the tip pushes the tool up with about k d = 20 N from the first
    /// update on (the surface is a non-feedthrough input; after 1 ms the tool already
    /// moves up at ~7 mm/s, so the damper takes ~0.7 N off).
    #[test]
    fn runs_in_a_diagram_with_the_default_urdf() {
        use pa_graph_engine::diagram::load_str;
        use pa_graph_engine::Simulation;
        let text = "
name: robot_table
rate: 1000
duration: 0.01
blocks:
  normal: {kind: constant, params: {value: [0, 0, -1], type: vec3}}
  point: {kind: constant, params: {value: [0.5, 0.0, 0.351], type: vec3}}
  material: {kind: constant, params: {value: [20000, 100, 0.2, 0.01], type: vector}}
  tau: {kind: constant, params: {value: [0, 0, 0, 0, 0, 0, 0], type: vector}}
  person: {kind: constant, params: {value: [0, 0, 0], type: vec3}}
  wrench: {kind: constant, params: {value: [0, 0, 0, 0, 0, 0], type: vec6}}
  robot:
    kind: robot
    inputs: {tau: tau.y, F_h: person.y, T_h: person.y, normal: normal.y, point: point.y, material: material.y, disturbance: wrench.y}
";
        let nowhere = Path::new("/nonexistent/folder");
        let d = load_str(text, "robot_table.yaml", nowhere, &crate::registry(), &[]).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Simulation::new(d);
        sim.step().unwrap();
        assert_eq!(sim.value("robot.F_contact").unwrap(), &[0.0, 0.0, 0.0]);
        sim.step().unwrap();
        let f = sim.value("robot.F_contact").unwrap();
        assert!((f[2] - 20.0).abs() < 1.0, "{f:?}");
        let p = sim.value("robot.p").unwrap();
        assert!(p[2] > 0.35, "the tool is pushed up: {p:?}");
    }
}

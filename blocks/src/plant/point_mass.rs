//! `point_mass`: a free rigid tool (a point mass with an isotropic rotational inertia) with
//! the `robot` block's ports, to test the learning loop fast without the arm's dynamics.
//!
//! # Equations
//! With gravity compensated (as the `robot` block does), the tool's tip `p` and
//! orientation `Q` (angular velocity `ω`, base frame) follow
//! ```text
//! m v̇ = F_τ + F_c + F_h - d v          ṗ = v
//! I ω̇ = T_τ + T_h - d ω                Q̇ = ½ [ω; 0] ⊗ Q
//! ```
//! where `[F_τ; T_τ]` are the first six entries of `tau`, `F_c` the penalty contact of
//! [`Surface`] (as `robot`), and `F_h`, `T_h` the person's force and torque plus the
//! `disturbance` wrench `[F_d; T_d]` (as `robot`: `F_d` at the tip, which is also the
//! handle here, so no lever arm; all zeros adds nothing). The joint-space view the controllers and the momentum observer
//! read is `J = [I6 0]`, `M = blockdiag(m I3, I I3, m_e I)`, `C^T q̇ = 0`: the `joints - 6`
//! extra coordinates are decoupled unit masses (`m_e` = 1 kg) with the same damping, moved
//! only by their own torque (the controllers' null-space terms), so a diagram wired for the
//! 7-joint `robot` runs unchanged. `q = [p; θ; extra]` with `θ` the rotation vector of `Q`
//! and `q̇ = [v; ω; extra]` (so `q̇` is not the derivative of the rotation part of `q`).
//!
//! Integration: semi-implicit Euler in sub-steps (inputs held), at least `substeps` per
//! tick and short enough (a tenth of `sqrt(m / k)`) for the contact stiffness `k`. There
//! are no limits: `limit` is false, `tau_applied = tau`.
//!
//! # Ports
//! The `robot` block's (`pa-graph blocks point_mass`): `tau`, `F_h`, `normal`, `point`,
//! `material`, `T_h`, `disturbance` in (state); `q`, `qdot`, `p`, `quat`, `v`, `w`, `J`, `M`, `ctqd`,
//! `tau_applied`, `F_contact`, `handle_p`, `handle_v`, `limit` out. The person holds the
//! tool at its tip: `handle_p = p`, `handle_v = v`.
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `joints` | 7 | 1 | size of the joint-space ports (at least 6) |
//! | `mass` | 3 | kg | `m`, about the LWR's Cartesian inertia at the tool |
//! | `inertia` | 0.05 | kg m^2 | `I` |
//! | `p0` | `[0.55, 0, 0.35]` | m | initial tip position (the `robot`'s default), at rest, tool +z down |
//! | `joint_damping` | 0.5 | N s/m, N m s/rad | `d` (the `robot`'s default joint friction) |
//! | `substeps` | 1 | 1 | fewest integration sub-steps per tick |
//! | `surface_thickness` | 0 | m | the surface is a plate this thick: no contact deeper (0: a half-space) |

use super::dynamics::contact::Surface;
use nalgebra::{UnitQuaternion, Vector3};
use pa_graph_engine::{
    check, limits, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType,
    Tick,
};

/// The pure core: the tool's state and its semi-implicit Euler step.
#[derive(Clone, Debug)]
pub struct PointMassSim {
    /// Tip position (m).
    pub p: Vector3<f64>,
    /// Tip velocity (m/s).
    pub v: Vector3<f64>,
    /// Orientation.
    pub quat: UnitQuaternion<f64>,
    /// Angular velocity, base frame (rad/s).
    pub w: Vector3<f64>,
    /// The extra coordinates and their velocities.
    pub extra: Vec<(f64, f64)>,
    /// `m` (kg).
    pub mass: f64,
    /// `I` (kg m^2).
    pub inertia: f64,
    /// `d`.
    pub damping: f64,
    /// Fewest sub-steps per tick.
    pub substeps: usize,
    /// The surface of the last step.
    pub surface: Surface,
}

impl PointMassSim {
    /// The force of the last step's surface on the tool at the current state (N).
    pub fn contact_force(&self) -> Vector3<f64> {
        self.surface.force(&self.p, &self.v)
    }

    /// Advances by `dt` with the generalised force `tau` (`[F; T; extra]`), the person's
    /// force and torque held over the tick, against `surface`.
    pub fn step(&mut self, dt: f64, tau: &[f64], f_h: &Vector3<f64>, t_h: &Vector3<f64>, surface: &Surface) {
        self.surface = *surface;
        let (f_tau, t_tau) = (Vector3::new(tau[0], tau[1], tau[2]), Vector3::new(tau[3], tau[4], tau[5]));
        let stiff = surface.stiffness.max(0.0);
        let h_max = if stiff > 0.0 { 0.1 * (self.mass / stiff).sqrt() } else { dt };
        let n = self.substeps.max((dt / h_max).ceil() as usize).min(limits::MAX_SUBSTEPS as usize);
        let h = dt / n as f64;
        for _ in 0..n {
            let f = f_tau + surface.force(&self.p, &self.v) + f_h - self.v * self.damping;
            self.v += f * (h / self.mass);
            self.p += self.v * h;
            let t = t_tau + t_h - self.w * self.damping;
            self.w += t * (h / self.inertia);
            self.quat = UnitQuaternion::from_scaled_axis(self.w * h) * self.quat;
        }
        for (k, (q, qd)) in self.extra.iter_mut().enumerate() {
            let t = tau.get(6 + k).copied().unwrap_or(0.0);
            *qd += (t - *qd * self.damping) * dt;
            *q += *qd * dt;
        }
    }
}

params! {
    /// Parameters of [`PointMass`].
    pub struct PointMassParams {
        /// Size of the joint-space ports (`q`, `J`, `M`, `tau`...): 6 or more, 7 as the `robot`.
        joints: usize = 7, "1";
        /// Mass `m` of the tool.
        mass: f64 = 3.0, "kg";
        /// Rotational inertia `I` of the tool (the same about every axis).
        inertia: f64 = 0.05, "kg m^2";
        /// Initial tip position; the tool starts at rest pointing down (tool +z along base -z).
        p0: [f64; 3] = [0.55, 0.0, 0.35], "m";
        /// Viscous damping `d` of every coordinate (the `robot`'s joint friction).
        joint_damping: f64 = 0.5, "N s/m";
        /// Fewest integration sub-steps per tick (more when the contact's stiffness needs them).
        substeps: usize = 1, "1";
        /// The surface is a plate this thick: no contact deeper (0: a half-space), as the `robot`'s.
        surface_thickness: f64 = 0.0, "m";
    }
}

/// `point_mass` block (see the module documentation).
pub struct PointMass {
    sim: PointMassSim,
    n: usize,
    /// Plate thickness of the contact surface (m; 0: half-space).
    thickness: f64,
}

const TAU: usize = 0;
const F_H: usize = 1;
const NORMAL: usize = 2;
const POINT: usize = 3;
const MATERIAL: usize = 4;
const T_H: usize = 5;
const DISTURBANCE: usize = 6;

impl BlockKind for PointMass {
    const KIND: &'static str = "point_mass";
    const SUMMARY: &'static str =
        "free tool (point mass, isotropic inertia) with the robot's ports: fast learning-loop tests";
    type Params = PointMassParams;

    fn build(p: PointMassParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("joints", p.joints, 6)?;
        check::positive("mass", p.mass)?;
        check::positive("inertia", p.inertia)?;
        check::all_finite("p0", &p.p0)?;
        check::non_negative("joint_damping", p.joint_damping)?;
        check::at_least("substeps", p.substeps, 1)?;
        check::at_most("substeps", p.substeps, limits::MAX_SUBSTEPS as usize, "limits::MAX_SUBSTEPS")?;
        let sim = PointMassSim {
            p: Vector3::from(p.p0),
            v: Vector3::zeros(),
            quat: UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
            w: Vector3::zeros(),
            extra: vec![(0.0, 0.0); p.joints - 6],
            mass: p.mass,
            inertia: p.inertia,
            damping: p.joint_damping,
            substeps: p.substeps,
            surface: Surface::none(),
        };
        let thickness = check::non_negative("surface_thickness", p.surface_thickness)?;
        Ok(Self { sim, n: p.joints, thickness })
    }
}

impl Block for PointMass {
    fn inputs(&self) -> Vec<InputPort> {
        let n = self.n;
        vec![
            InputPort::state(
                "tau",
                PortType::Vector(n),
                "N m",
                "generalised force [F; T; extra] (gravity compensated)",
            ),
            InputPort::state("F_h", PortType::Vec3, "N", "the person's force at the tool, base frame"),
            InputPort::state("normal", PortType::Vec3, "1", "surface normal, pointing into the surface"),
            InputPort::state("point", PortType::Vec3, "m", "a point of the surface"),
            InputPort::state(
                "material",
                PortType::Vector(4),
                "",
                "[stiffness N/m, damping N s/m, friction, v_eps m/s]",
            ),
            InputPort::state("T_h", PortType::Vec3, "N m", "the person's torque on the tool, base frame"),
            InputPort::state(
                "disturbance",
                PortType::Vec6,
                "N, N m",
                "external wrench [F; T] on the tool, force at the tip, base frame",
            ),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        let n = self.n;
        vec![
            OutputPort::new("q", PortType::Vector(n), "rad", "[p; rotation vector of quat; extra]"),
            OutputPort::new("qdot", PortType::Vector(n), "rad/s", "[v; w; extra]"),
            OutputPort::new("p", PortType::Vec3, "m", "tool tip position"),
            OutputPort::new("quat", PortType::Quat, "1", "tool tip orientation [x, y, z, w]"),
            OutputPort::new("v", PortType::Vec3, "m/s", "tool tip linear velocity"),
            OutputPort::new("w", PortType::Vec3, "rad/s", "tool tip angular velocity"),
            OutputPort::new("J", PortType::Matrix(6, n), "", "[I6 0]"),
            OutputPort::new("M", PortType::Matrix(n, n), "kg m^2", "blockdiag(m I3, I I3, 1 kg I)"),
            OutputPort::new("ctqd", PortType::Vector(n), "N m", "C^T qdot = 0"),
            OutputPort::new("tau_applied", PortType::Vector(n), "N m", "tau (no limits)"),
            OutputPort::new("F_contact", PortType::Vec3, "N", "force of the surface on the tool"),
            OutputPort::new("handle_p", PortType::Vec3, "m", "handle point (the tip)"),
            OutputPort::new("handle_v", PortType::Vec3, "m/s", "handle point velocity"),
            OutputPort::new("limit", PortType::Bool, "", "always false (no limits)"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let s = &self.sim;
        let theta = s.quat.scaled_axis();
        let n = self.n;
        let q = y.slice_mut(0);
        q[..3].copy_from_slice(s.p.as_slice());
        q[3..6].copy_from_slice(theta.as_slice());
        s.extra.iter().enumerate().for_each(|(k, e)| q[6 + k] = e.0);
        let qd = y.slice_mut(1);
        qd[..3].copy_from_slice(s.v.as_slice());
        qd[3..6].copy_from_slice(s.w.as_slice());
        s.extra.iter().enumerate().for_each(|(k, e)| qd[6 + k] = e.1);
        y.set_vec3(2, &s.p);
        let c = s.quat.as_ref().coords;
        y.set_slice(3, &[c.x, c.y, c.z, c.w]);
        y.set_vec3(4, &s.v);
        y.set_vec3(5, &s.w);
        let j = y.slice_mut(6);
        j.fill(0.0);
        (0..6).for_each(|i| j[i + 6 * i] = 1.0);
        let m = y.slice_mut(7);
        m.fill(0.0);
        (0..n).for_each(|i| {
            m[i + n * i] = [s.mass, s.inertia, 1.0][if i < 3 {
                0
            } else if i < 6 {
                1
            } else {
                2
            }]
        });
        y.slice_mut(8).fill(0.0);
        y.set_vec3(10, &s.contact_force());
        y.set_vec3(11, &s.p);
        y.set_vec3(12, &s.v);
        y.set_bool(13, false);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let mut surface = Surface::from_signals(u.slice(NORMAL), u.slice(POINT), u.slice(MATERIAL));
        if self.thickness > 0.0 {
            surface.thickness = self.thickness;
        }
        let finite = |v: Vector3<f64>| if v.iter().all(|x| x.is_finite()) { v } else { Vector3::zeros() };
        let tau = u.slice(TAU);
        // the disturbance [F_d; T_d] acts at the tip, which is the handle: added to F_h, T_h
        let w = u.slice(DISTURBANCE);
        let (f_d, t_d) = if w.iter().all(|x| x.is_finite()) {
            (Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]))
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        self.sim.step(tick.dt, tau, &(finite(u.vec3(F_H)) + f_d), &(finite(u.vec3(T_H)) + t_d), &surface);
    }
}

impl PointMass {
    /// The simulated tool.
    pub fn sim(&self) -> &PointMassSim {
        &self.sim
    }
}

#[cfg(test)]
mod tests {
    use super::super::robot::Robot;
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn has_the_robots_ports() {
        let a = Harness::with_defaults::<PointMass>(0.001);
        let b = Harness::with_defaults::<Robot>(0.001);
        let ins = |h: &Harness| h.input_ports().iter().map(|p| (p.name.clone(), p.ty, p.unit)).collect::<Vec<_>>();
        let outs = |h: &Harness| h.output_ports().iter().map(|p| (p.name.clone(), p.ty, p.unit)).collect::<Vec<_>>();
        assert_eq!(ins(&a), ins(&b));
        assert_eq!(outs(&a), outs(&b));
    }

    #[test]
    fn a_constant_force_accelerates_it_as_newton_says() {
        let mut h =
            Harness::with_params::<PointMass>(PointMassParams { joint_damping: 0.0, ..Default::default() }, 0.001);
        let mut tau = [0.0; 7];
        tau[0] = 3.0; // 1 m/s^2 on 3 kg
        tau[5] = 0.05; // 1 rad/s^2 about z
        h.set("tau", &tau);
        h.run(1000); // the outputs show the state after 999 steps, t = 0.999 s
                     // semi-implicit Euler: v exact, p = a t^2 / 2 + a h t / 2
        assert!((h.vec3("v")[0] - 0.999).abs() < 1e-12, "{} {}", h.vec3("v"), h.vec3("p"));
        assert!((h.vec3("p")[0] - (0.55 + 0.4995)).abs() < 1e-9, "{}", h.vec3("p"));
        assert!((h.vec3("w")[2] - 0.999).abs() < 1e-12);
        let quat = h.get("quat");
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(quat[3], quat[0], quat[1], quat[2]));
        let start = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        assert!(((q * start.inverse()).angle() - 0.4995).abs() < 1e-9);
        assert_eq!(h.get("J")[0], 1.0);
        assert_eq!(h.get("M")[0], 3.0);
        assert_eq!(h.get("M")[48], 1.0);
    }

    #[test]
    fn the_disturbance_pushes_it_as_the_persons_force_does() {
        let mut a = Harness::with_defaults::<PointMass>(0.001);
        let mut b = Harness::with_defaults::<PointMass>(0.001);
        a.set("disturbance", &[1.0, -2.0, 0.5, 0.01, 0.02, -0.03]).run(200);
        b.set_vec3("F_h", Vector3::new(1.0, -2.0, 0.5)).set_vec3("T_h", Vector3::new(0.01, 0.02, -0.03)).run(200);
        assert!(a.vec3("v").norm() > 0.05, "{}", a.vec3("v"));
        assert_eq!(a.get("p"), b.get("p"));
        assert_eq!(a.get("w"), b.get("w"));
        assert_eq!(a.get("quat"), b.get("quat"));
    }

    #[test]
    fn rests_on_a_table_where_the_spring_holds_the_push() {
        let mut h = Harness::with_defaults::<PointMass>(0.001);
        let mut tau = [0.0; 7];
        tau[2] = -10.0; // pressing down with 10 N
        h.set("tau", &tau)
            .set_vec3("normal", Vector3::new(0.0, 0.0, -1.0))
            .set_vec3("point", Vector3::new(0.55, 0.0, 0.35))
            .set("material", &[20000.0, 100.0, 0.2, 0.01]);
        h.run(3000);
        // 10 N into 20000 N/m: 0.5 mm deep, and the sensor's force balances the push
        assert!((h.vec3("p")[2] - (0.35 - 0.0005)).abs() < 1e-7, "{}", h.vec3("p"));
        assert!((h.vec3("F_contact")[2] - 10.0).abs() < 1e-3);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let bad = |p: PointMassParams| PointMass::build(p, &ctx).err().and_then(|e| e.param);
        assert_eq!(bad(PointMassParams { joints: 5, ..Default::default() }).as_deref(), Some("joints"));
        assert_eq!(bad(PointMassParams { mass: 0.0, ..Default::default() }).as_deref(), Some("mass"));
        assert_eq!(bad(PointMassParams { p0: [f64::NAN, 0.0, 0.0], ..Default::default() }).as_deref(), Some("p0"));
    }
}

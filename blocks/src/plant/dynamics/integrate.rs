//! Time stepping of the torque-controlled arm with contact, limits and gravity
//! compensation: the pure core of the `robot` block.
//!
//! Equations of motion (joint space, base frame):
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_m - D q̇ + J_c(q)^T F_c + J_h(q)^T F_h`, with
//! - `τ_m = sat(τ + g(q))`: the commanded torque plus the model's gravity
//!   compensation (as on the real robot), saturated at the joint torque limits;
//! - `D = d I`: viscous joint friction;
//! - `F_c`: the surface's penalty force on the tool tip ([`Surface::force`]),
//!   applied through the tip Jacobian `J_c`; `F_h`: the person's force at the
//!   handle point, through that point's Jacobian `J_h`.
//!
//! Each step of length `dt` is split into sub-steps of a Runge-Kutta-Nyström method on
//! `(q, q̇)` with the inputs held: classical RK4's weights and velocity stages, with
//! stage positions chosen so that only two configurations per sub-step need kinematics,
//! a mass matrix, its factor and `g`: `Q_2 = Q_3 = q + h/2 q̇ + h²/8 k_1` (Nyström's), and
//! `Q_4 = q + h q̇ + h²/6 (k_1 + k_2 + k_3)`, the sub-step's end position itself (the update
//! of `q` is RK4's, that same expression, so the end state's derivative, evaluated anyway
//! for the error estimate and the next sub-step, reuses stage 4's configuration: only its
//! bias `C q̇ + g` at the new velocity is computed). Contact, torque saturation and gravity
//! compensation are evaluated at every stage.
//!
//! **The order this costs, and why it is kept.** Nyström's `Q_4 = q + h q̇ + h²/2 k_3`
//! satisfies the fourth-order condition `Σ b_i Σ_j a_ij c_j = 1/24`; the end position gives
//! `1/36`, so the velocity's local error gains the term `h⁴/72 (∂f/∂q) q⃛` (the method is
//! third order in that one term, fourth order otherwise; the position stays fourth order).
//! `∂f/∂q` is the position stiffness seen through `M^{-1}`: here the contact spring,
//! `k a_n` = 20000 N/m / 2.7 kg = 7.4e3 1/s² on the wipe's table, so the term is
//! `1e-12 s⁴ × 7.4e3 / 72 × q⃛` ≈ 1e-10 m/s per millisecond for a tip jerk of 1 m/s³,
//! a contact force of 1e-8 N through the damper, three orders under the error
//! tolerance (`TOL_FORCE`, 3e-5 N per sub-step). Measured over Experiment 1 and on the
//! energy test: see `tests/integrator_accuracy.rs` and `free_arm_conserves_energy`.
//! Against Nyström's stage 4 it saves one kinematics + mass matrix + Cholesky factor
//! per sub-step (three per sub-step before, two then; one with the slow terms below). After each sub-step the
//! joint velocity is clamped to its limit and the position stopped at its limit (an
//! inelastic stop: the velocity into the limit is zeroed). Any saturation sets
//! [`ArmSim::limit_reached`] for the step. Nothing allocates after [`ArmSim::new`].
//!
//! **Adaptive sub-steps, error-controlled.** Every sub-step also evaluates the derivative
//! `k_5` at its end state (the next sub-step's first stage, so free within a tick; for the
//! tick's last sub-step one extra stage, at stage 4's configuration: its bias `C q̇ + g` is
//! computed, and with the kinematics, mass matrix and Cholesky factor cached it serves the
//! next tick's first stage and [`ArmSim::observe`]). With it the embedded third-order
//! solution `b̂ = (1/6, 1/3, 1/3, 0, 1/6)` (still third order with `Q_4` at the end
//! position) gives the local error estimate `h/6 (k_4 - k_5)` (`k_4` and `k_5` now share
//! their position: they differ by the velocity-dependent terms), which
//! is seen at the tip (`J_c e`) and weighed by the contact's stiffness
//! ([`error_ratio`](super::step_size::error_ratio)); the largest ratio of a tick's
//! sub-steps sets the next tick's count (`N (r / ERROR_SAFETY)^(1/4)`), and a tick whose
//! ratio exceeds 1 is redone from its start with the count it asks for (at most
//! `MAX_ATTEMPTS` attempts). A stability guard stays: the first RK4 stage, at the step's
//! start state, does not depend on the sub-step length, so it is evaluated first, together
//! with the arm's mobility (`tr M^{-1}`, `J_c M^{-1} J_c^T`, from the same Cholesky
//! factor); the bound on the fastest mode (`|s| h <= STIFF_BOUND`, within RK4's stability
//! limit) sets a floor on the count, at least [`ArmSim::substeps`]. If a later stage meets
//! a contact force that makes the bound exceed the allowance by more than `RETRY_SLACK`
//! (an impact the start state did not predict), the step is redone from its start with
//! the count that force needs. A step in which the tip enters or leaves the surface
//! (predicted from the start state, or met at a stage) takes at least
//! `CROSSING_SUBSTEPS`: the penalty force's kink at zero penetration leaves RK4 only
//! first-order accurate over that step. No error estimate is taken across a joint stop.
//! Free motion and most of the wiping contact at 10 N take one sub-step per millisecond
//! (Experiment 1: 92 % of its ticks, the rest 2).
//!
//! **The slow terms of stages 2 to 4 from the trajectory (issue #10).** `M`, `g` and `C q̇`
//! change slowly over a sub-step; the contact, the stiff part, does not. The exact `M`, `g`
//! and `C q̇ + g` of every sub-step boundary are computed anyway (the end state's derivative
//! `k_5`); [`SlowHistory`] keeps the last three, and their quadratic extrapolation in time
//! gives stages 2 and 3 their mass matrix (factored once per sub-step), `g` and `C q̇ + g` at
//! `t + h/2`, and stage 4 its `C q̇` at `t + h` (its `M`, factor and `g` are the end
//! configuration's, exact). Every stage's contact force, handle wrench and `J^T` stay exact:
//! stages 2 and 3 take them from the poses and joint twists at `Q_2`
//! ([`Kinematics::update_frames`], without the inertias). A sub-step then costs one
//! kinematics + mass matrix + factor (at the end position), one RNEA (the end state's bias),
//! the midpoint's poses and one more factor, against two and four. The slow part is
//! integrated as a function of time (Simpson's weights on values accurate to `O(h³)`): third
//! order in it (on `y' = λ y` with every term slow: `1 + z + z²/2 + z³/6 + 5 z⁴/144`), fourth
//! in the contact as before. The error control sees the extrapolation: stage 4's
//! extrapolated `C q̇` against `k_5`'s exact one at the same position is in the embedded
//! estimate `h/6 (k_4 - k_5)`, and the midpoint's error, estimated from the extrapolation's
//! error at the end (against the exact values there) times `ω(h/2) / ω(h)` (0.3125 for equal
//! gaps), goes as a torque error of stages 2 and 3 through `M^{-1}` into the end state, seen
//! at the tip, and its ratio is added to the embedded estimate's. With fewer than three
//! boundaries (the start, after a joint stop, a state set from outside) or an extrapolated
//! `M` that is not positive definite, the stages are computed at their states as before
//! (always with [`ArmSim::extrapolate_midpoint`] false). Measured: Experiment 1 against the
//! 16-sub-step reference 0.074 um, 1.60 mN (0.098 um, 4.49 mN with every stage exact);
//! `free_arm_conserves_energy` 1.33e-4 of the largest kinetic energy (3.6e-7; bound 1e-3);
//! `extrapolated_midpoint_follows_the_exact_stages`.
//!
//! Why RK4: semi-implicit Euler (first order, and not symplectic for the
//! configuration-dependent `M(q)`) drifted by 10 % of the kinetic energy over 10 s of a
//! free, chaotic fall of the LWR at 10 sub-steps per ms; RK4 at 4 sub-steps per ms
//! keeps it within 1.33e-4 of it with the extrapolated slow terms, 3.6e-7 with every stage
//! exact and stage 4 at the end position (test `free_arm_conserves_energy`, bound 1e-3; this
//! doc gave 1e-8 with Nyström's `Q_4`). Its stability bound,
//! `|λ h| < 2.78` for real and `|ω h| < 2.8` for oscillatory modes, is wider than
//! semi-implicit Euler's `|ω h| < 2`. The stiffest modes in the wiping task are the
//! contact spring (`ω = sqrt(k / m_n)`, `m_n` the tip's effective mass along the normal,
//! 2.7 kg vertically at the default posture) and the regularised friction, a
//! tangential viscosity `mu f_n / v_eps` over the smallest tangential effective mass
//! (0.25 kg at the default posture): `λ h = 1.6` at `f_n = 20 N` with the default
//! material and one sub-step per millisecond.
//!
//! The state's kinematics and mass matrix are cached: [`ArmSim::observe`] at the
//! current state and the first stage of the next [`ArmSim::step`] share them.

use super::cholesky;
use super::contact::Surface;
use super::coriolis::{ctqd, ctqd_from_momenta};
use super::crba::crba;
use super::kinematics::Kinematics;
use super::model::{Chain, ModelError};
use super::rnea::{gravity_from_composite, rnea, RneaWork, GRAVITY};
use super::slow_history::SlowHistory;
use super::spatial::{Spatial, SpatialInertia};
use super::step_size::{
    crosses, error_ratio, fastest_mode, planned_normal_force, substeps_for, substeps_for_error, Mobility,
    CROSSING_SUBSTEPS, MAX_ATTEMPTS, MAX_SUBSTEPS, STIFF_BOUND,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// A step is redone when a stage's contact makes the fastest-mode bound exceed
/// `STIFF_BOUND` by this factor with the planned sub-steps.
const RETRY_SLACK: f64 = 1.5;

/// Where a stage takes `M`, `g` and `C q̇` from ([`ArmSim::stage_n`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    /// Computed at the stage's state.
    Exact,
    /// Extrapolated to the sub-step's midpoint (stages 2 and 3).
    Mid,
    /// At the stage's configuration but `C q̇`, extrapolated to the sub-step's end (stage 4).
    End,
}

/// The arm's state, parameters and workspaces.
#[derive(Clone, Debug)]
pub struct ArmSim {
    /// The kinematic chain (limits included).
    pub chain: Chain,
    /// Joint positions (rad).
    pub q: DVector<f64>,
    /// Joint velocities (rad/s).
    pub qd: DVector<f64>,
    /// Viscous joint friction `d` (N m s/rad).
    pub joint_damping: f64,
    /// Fewest sub-steps per [`ArmSim::step`] (more when the contact needs them).
    pub substeps: usize,
    /// Add the model's gravity torques `g(q)` to the commanded torques (true on the robot).
    pub gravity_compensation: bool,
    /// Where the person's force applies, in the last moving body's frame (m).
    pub handle: Vector3<f64>,
    /// Mean over the last step (RK4-weighted over its stages and sub-steps) of
    /// `τ_m - g(q)`: the applied torque after saturation, without gravity
    /// compensation (N m).
    pub tau_applied: DVector<f64>,
    /// True if a torque, velocity or position limit was reached during the last step.
    pub limit_reached: bool,
    /// The surface of the last step (what the contact force is computed against).
    pub surface: Surface,
    /// Sub-steps the last step took.
    pub last_substeps: usize,
    kin: Kinematics,
    /// The configuration `kin` and `m_at` are valid at (if `kin_ok`).
    kin_at: DVector<f64>,
    kin_ok: bool,
    /// The mass matrix at `kin_at`.
    m_at: DMatrix<f64>,
    /// The gravity torques `g(q)` at `kin_at` (from CRBA's composite inertias).
    grav_at: DVector<f64>,
    rnea: RneaWork,
    composite: Vec<SpatialInertia>,
    /// The Cholesky factor of `m_at` (`L` in its lower triangle, `1 / L_ii` on the
    /// diagonal); `factor_ok` false if `m_at` is not numerically positive definite.
    m: DMatrix<f64>,
    factor_ok: bool,
    /// `C q̇ + g` at `kin_at` and `bias_qd` (valid if `bias_ok`), and the last body's twist there.
    bias: DVector<f64>,
    bias_qd: DVector<f64>,
    bias_ok: bool,
    bias_v_last: Spatial,
    /// The velocity and acceleration of a sub-step's fourth stage (for the error estimate).
    qd4: DVector<f64>,
    acc4: DVector<f64>,
    /// Tip position and, in contact, normal force at the last stage evaluated.
    tip_s: Vector3<f64>,
    f_n_s: Option<f64>,
    /// Largest error ratio of this step's sub-steps ([`error_ratio`]).
    err_ratio: f64,
    /// Sub-steps the error estimate of the last step asks for the next one.
    next_substeps: usize,
    qs: DVector<f64>,
    qds: DVector<f64>,
    acc: DVector<f64>,
    sum_v: DVector<f64>,
    sum_a: DVector<f64>,
    q0: DVector<f64>,
    qd0: DVector<f64>,
    /// Buffers for the mobility: a row, and `W^T = (L^{-1} J_c^T)^T`, 3 rows of n, row-major.
    row: DVector<f64>,
    w: Vec<f64>,
    /// Extrapolate `M`, `g` and `C q̇ + g` to the midpoint stages from the history (true
    /// by default; false: compute them there, two kinematics + mass matrix + factor per sub-step).
    pub extrapolate_midpoint: bool,
    /// `M`, `g`, `C q̇ + g` at the last sub-step boundaries ([`SlowHistory`]).
    hist: SlowHistory,
    /// The poses and joint twists at the midpoint stages' configuration.
    kin_mid: Kinematics,
    /// This sub-step's midpoint: the extrapolated factor of `M` (`mid_ok` if positive
    /// definite), `g` and `C q̇ + g`; `mid` if stages 2 and 3 use them.
    m_mid: DMatrix<f64>,
    mid_ok: bool,
    mid: bool,
    grav_mid: DVector<f64>,
    bias_mid: DVector<f64>,
    /// Stage 2's acceleration; the extrapolation to the sub-step's end (`M`, `g`, `C q̇`:
    /// stage 4's `C q̇`, and the midpoint's error); stage 4's `C q̇ + g`.
    k2: DVector<f64>,
    bias4: DVector<f64>,
    m_x: DMatrix<f64>,
    grav_x: DVector<f64>,
    bias_x: DVector<f64>,
    /// Largest contact normal force met at a stage of this step (`None`: no contact).
    stage_force: Option<f64>,
    /// A stage of this step had the tip out of a surface.
    stage_free: bool,
}

/// What the arm looks like at one state: the `robot` block's outputs.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Tip position (m).
    pub p: Vector3<f64>,
    /// Tip orientation (tip frame to base).
    pub rot: Matrix3<f64>,
    /// Tip linear velocity (m/s).
    pub v: Vector3<f64>,
    /// Tip angular velocity (rad/s).
    pub w: Vector3<f64>,
    /// Geometric Jacobian at the tip, 6 x n, linear rows first.
    pub jac: DMatrix<f64>,
    /// Mass matrix, n x n.
    pub m: DMatrix<f64>,
    /// `C(q, q̇)^T q̇` (N m).
    pub ctqd: DVector<f64>,
    /// Handle point (m).
    pub handle_p: Vector3<f64>,
    /// Handle point velocity (m/s).
    pub handle_v: Vector3<f64>,
    /// Force of the surface on the tool at this state (N).
    pub f_contact: Vector3<f64>,
}

impl Observation {
    /// Buffers for an `n`-joint arm.
    pub fn new(n: usize) -> Self {
        Self {
            p: Vector3::zeros(),
            rot: Matrix3::identity(),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
            jac: DMatrix::zeros(6, n),
            m: DMatrix::zeros(n, n),
            ctqd: DVector::zeros(n),
            handle_p: Vector3::zeros(),
            handle_v: Vector3::zeros(),
            f_contact: Vector3::zeros(),
        }
    }
}

impl ArmSim {
    /// An arm at rest at `q0`. Fails if `q0` has the wrong length or the mass matrix
    /// at `q0` is not positive definite (a joint that moves no inertia).
    pub fn new(chain: Chain, q0: &[f64]) -> Result<Self, ModelError> {
        let n = chain.dof();
        if q0.len() != n {
            return Err(ModelError(format!("q0 has {} values but the chain has {n} joints", q0.len())));
        }
        let mut sim = Self {
            kin: Kinematics::new(&chain),
            kin_mid: Kinematics::new(&chain),
            chain,
            q: DVector::from_column_slice(q0),
            qd: DVector::zeros(n),
            joint_damping: 0.0,
            substeps: 1,
            gravity_compensation: true,
            handle: Vector3::zeros(),
            tau_applied: DVector::zeros(n),
            limit_reached: false,
            surface: Surface::none(),
            last_substeps: 0,
            kin_at: DVector::zeros(n),
            kin_ok: false,
            m_at: DMatrix::zeros(n, n),
            grav_at: DVector::zeros(n),
            rnea: RneaWork::new(n),
            composite: vec![SpatialInertia::zero(); n],
            m: DMatrix::zeros(n, n),
            factor_ok: false,
            bias: DVector::zeros(n),
            bias_qd: DVector::zeros(n),
            bias_ok: false,
            bias_v_last: Spatial::zero(),
            qd4: DVector::zeros(n),
            acc4: DVector::zeros(n),
            tip_s: Vector3::zeros(),
            f_n_s: None,
            err_ratio: 0.0,
            next_substeps: 1,
            qs: DVector::zeros(n),
            qds: DVector::zeros(n),
            acc: DVector::zeros(n),
            sum_v: DVector::zeros(n),
            sum_a: DVector::zeros(n),
            q0: DVector::zeros(n),
            qd0: DVector::zeros(n),
            row: DVector::zeros(n),
            w: vec![0.0; 3 * n],
            stage_force: None,
            stage_free: false,
            extrapolate_midpoint: true,
            hist: SlowHistory::new(n),
            m_mid: DMatrix::zeros(n, n),
            mid_ok: false,
            mid: false,
            grav_mid: DVector::zeros(n),
            bias_mid: DVector::zeros(n),
            k2: DVector::zeros(n),
            bias4: DVector::zeros(n),
            m_x: DMatrix::zeros(n, n),
            grav_x: DVector::zeros(n),
            bias_x: DVector::zeros(n),
        };
        sim.qs.copy_from(&sim.q);
        sim.place_at_qs();
        if sim.m_at.clone().cholesky().is_none() {
            return Err(ModelError(
                "the mass matrix at q0 is not positive definite: some joint moves no mass or inertia".into(),
            ));
        }
        Ok(sim)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// Kinematics, mass matrix, its factor and gravity torques at `qs` into `kin`, `m_at`,
    /// `m` and `grav_at`, unless they are there already (bit-identical either way).
    fn place_at_qs(&mut self) {
        if self.kin_ok && self.kin_at.as_slice() == self.qs.as_slice() {
            return;
        }
        self.kin.update(&self.chain, &self.qs);
        crba(&self.kin, &mut self.composite, &mut self.m_at);
        gravity_from_composite(&self.kin, &self.composite, &GRAVITY, &mut self.grav_at);
        self.m.as_mut_slice().copy_from_slice(self.m_at.as_slice());
        let n = self.m_at.nrows();
        self.factor_ok = cholesky::factor(self.m.as_mut_slice(), n);
        self.bias_ok = false;
        self.kin_at.as_mut_slice().copy_from_slice(self.qs.as_slice());
        self.kin_ok = true;
    }

    /// Advances the state by `dt` with commanded torques `tau` (length n), the
    /// person's force `f_h` at the handle and the contact surface held.
    pub fn step(&mut self, dt: f64, tau: &[f64], f_h: &Vector3<f64>, t_h: &Vector3<f64>, surface: &Surface) {
        self.surface = *surface;
        self.q0.as_mut_slice().copy_from_slice(self.q.as_slice());
        self.qd0.as_mut_slice().copy_from_slice(self.qd.as_slice());
        let mut planned: Option<usize> = None;
        let mut attempt = 0;
        loop {
            attempt += 1;
            self.limit_reached = false;
            self.tau_applied.fill(0.0);
            self.stage_force = None;
            self.stage_free = false;
            self.err_ratio = 0.0;
            // The first stage: at the start state, whatever the sub-step length.
            self.qs.as_mut_slice().copy_from_slice(self.q.as_slice());
            self.qds.as_mut_slice().copy_from_slice(self.qd.as_slice());
            // The history continues if this state is the last step's end (its kinematics and
            // bias cached), else it starts here.
            let continues = self.kin_ok
                && self.bias_ok
                && self.kin_at.as_slice() == self.q.as_slice()
                && self.bias_qd.as_slice() == self.qd.as_slice();
            let start = self.accel(tau, f_h, t_h, 1.0 / 6.0, true);
            if attempt == 1 {
                if !continues {
                    self.hist.clear();
                    self.push_boundary(0.0);
                }
                self.hist.mark();
            }
            let steps = match planned {
                Some(s) => s,
                None => {
                    let (mob, p, v) = start.expect("mobility is asked for");
                    let f_n = planned_normal_force(&self.surface, &p, &v, dt);
                    let s = substeps_for(fastest_mode(&mob, self.joint_damping, &self.surface, f_n), dt, self.substeps)
                        .max(self.next_substeps);
                    if crosses(&self.surface, &p, &v, dt) {
                        s.max(CROSSING_SUBSTEPS)
                    } else {
                        s
                    }
                }
            };
            let h = dt / steps as f64;
            for k in 0..steps {
                self.substep(h, tau, f_h, t_h, k + 1 == steps);
            }
            self.last_substeps = steps;
            let by_error = substeps_for_error(steps, self.err_ratio, self.substeps);
            // The stability guard: a stage's contact stiffer than the start state showed.
            let mob = start.map(|s| s.0).unwrap_or_default();
            let met = fastest_mode(&mob, self.joint_damping, &self.surface, self.stage_force);
            let mut needed = substeps_for(met, dt, self.substeps);
            let crossed = self.stage_force.is_some() && self.stage_free;
            if crossed {
                needed = needed.max(CROSSING_SUBSTEPS);
            }
            let stiff = attempt == 1 && needed > steps && ((met * h) > STIFF_BOUND * RETRY_SLACK || crossed);
            let inaccurate = self.err_ratio > 1.0 && steps < MAX_SUBSTEPS && attempt < MAX_ATTEMPTS;
            if !(stiff || inaccurate) {
                self.tau_applied /= steps as f64;
                self.next_substeps = by_error;
                return;
            }
            // An impact, a lift-off or an error the start state did not show: again from the start, finer.
            let mut again = if stiff { needed } else { steps };
            if inaccurate {
                again = again.max(by_error).max(steps + 1);
            }
            planned = Some(again.min(MAX_SUBSTEPS));
            self.hist.rollback();
            self.q.as_mut_slice().copy_from_slice(self.q0.as_slice());
            self.qd.as_mut_slice().copy_from_slice(self.qd0.as_slice());
        }
    }

    /// One Runge-Kutta-Nyström sub-step of `(q, q̇)` from the first stage in `acc` (RK4's
    /// weights and velocity stages; the stage positions `q + h/2 q̇ + h²/8 k_1` for stages 2
    /// and 3, the end position `q + h q̇ + h²/6 (k_1 + k_2 + k_3)` for stage 4, so stages 2
    /// and 3 share their kinematics, mass matrix and factor, and stage 4 shares the end
    /// state's), then the limits, then the derivative at the new state into `acc` (the
    /// next sub-step's first stage; with `last`, evaluated for the error estimate only).
    /// The error of the embedded third-order solution that takes that derivative as a
    /// fifth stage in place of the fourth (`b̂ = (1/6, 1/3, 1/3, 0, 1/6)`),
    /// `h/6 (k_4 - k_5)`, goes into `err_ratio` ([`error_ratio`]).
    fn substep(&mut self, h: f64, tau: &[f64], f_h: &Vector3<f64>, t_h: &Vector3<f64>, last: bool) {
        // The LWR's 7 joints at a compile-time size (the loops unrolled), the same body.
        match self.dof() {
            7 => self.substep_n(h, tau, f_h, t_h, last, 7),
            n => self.substep_n(h, tau, f_h, t_h, last, n),
        }
    }

    #[inline(always)]
    fn substep_n(&mut self, h: f64, tau: &[f64], f_h: &Vector3<f64>, t_h: &Vector3<f64>, last: bool, n: usize) {
        // Stages 2 to 4: M, g and C q̇ extrapolated from the last boundaries, if there are
        // three and the extrapolated M at the midpoint is positive definite.
        self.mid = false;
        if self.extrapolate_midpoint
            && self.hist.extrapolate_mid_end(
                h,
                [self.m_mid.as_mut_slice(), self.grav_mid.as_mut_slice(), self.bias_mid.as_mut_slice()],
                [self.m_x.as_mut_slice(), self.grav_x.as_mut_slice(), self.bias_x.as_mut_slice()],
            )
        {
            self.mid_ok = cholesky::factor(self.m_mid.as_mut_slice(), n);
            self.mid = self.mid_ok;
            if self.mid {
                let (b, g) = (&mut self.bias_mid.as_mut_slice()[..n], &self.grav_mid.as_slice()[..n]);
                for i in 0..n {
                    b[i] += g[i]; // C q̇ + g
                }
            }
        }
        let mid = self.mid;
        self.sum_v.as_mut_slice().copy_from_slice(self.qd.as_slice());
        self.sum_a.as_mut_slice().copy_from_slice(self.acc.as_slice());
        for (stage, (c, w)) in [(0.5, 2.0), (0.5, 2.0), (1.0, 1.0)].into_iter().enumerate() {
            let ch = c * h;
            {
                let (q, qd, acc) = (&self.q.as_slice()[..n], &self.qd.as_slice()[..n], &self.acc.as_slice()[..n]);
                let (qs, qds, sum_v) = (
                    &mut self.qs.as_mut_slice()[..n],
                    &mut self.qds.as_mut_slice()[..n],
                    &mut self.sum_v.as_mut_slice()[..n],
                );
                for i in 0..n {
                    qds[i] = qd[i] + ch * acc[i];
                    sum_v[i] += w * qds[i];
                }
                match stage {
                    // Nyström's position for stages 2 and 3: q + h/2 (q̇ + h/4 k_1).
                    0 => {
                        for i in 0..n {
                            qs[i] = q[i] + ch * (qd[i] + 0.5 * ch * acc[i]);
                        }
                    }
                    1 => {} // stage 3 shares stage 2's position
                    // Stage 4 at the sub-step's end position q + h/6 (q̇ + 2 Q̇_2 + 2 Q̇_3 + Q̇_4)
                    // = q + h q̇ + h²/6 (k_1 + k_2 + k_3), computed as the update below computes
                    // it (bit for bit): the end state's kinematics, mass matrix and factor are
                    // this stage's (see the module doc for the order this costs).
                    _ => {
                        let h6 = h / 6.0;
                        for i in 0..n {
                            qs[i] = q[i] + h6 * sum_v[i];
                        }
                    }
                }
            }
            let mode = match (mid, stage) {
                (false, _) => Mode::Exact,
                (true, 2) => Mode::End,
                (true, _) => Mode::Mid,
            };
            if mid && stage == 0 {
                self.kin_mid.update_frames(&self.chain, &self.qs);
            }
            self.stage_n(tau, f_h, t_h, w / 6.0, false, mode, n);
            if mid && stage == 0 {
                self.k2.as_mut_slice().copy_from_slice(self.acc.as_slice());
            }
            let (acc, sum_a) = (&self.acc.as_slice()[..n], &mut self.sum_a.as_mut_slice()[..n]);
            for i in 0..n {
                sum_a[i] += w * acc[i];
            }
        }
        self.qd4.as_mut_slice().copy_from_slice(self.qds.as_slice());
        self.acc4.as_mut_slice().copy_from_slice(self.acc.as_slice());
        let h6 = h / 6.0;
        let mut clamped = false;
        {
            let (q, qd) = (&mut self.q.as_mut_slice()[..n], &mut self.qd.as_mut_slice()[..n]);
            let (sum_v, sum_a) = (&self.sum_v.as_slice()[..n], &self.sum_a.as_slice()[..n]);
            let (qs, qds) = (&mut self.qs.as_mut_slice()[..n], &mut self.qds.as_mut_slice()[..n]);
            for (i, j) in self.chain.joints[..n].iter().enumerate() {
                let (mut qi, mut qdi) = (q[i] + h6 * sum_v[i], qd[i] + h6 * sum_a[i]);
                if qdi.abs() > j.velocity {
                    qdi = qdi.clamp(-j.velocity, j.velocity);
                    clamped = true;
                }
                if qi < j.lower {
                    qi = j.lower;
                    qdi = qdi.max(0.0);
                    clamped = true;
                } else if qi > j.upper {
                    qi = j.upper;
                    qdi = qdi.min(0.0);
                    clamped = true;
                }
                q[i] = qi;
                qd[i] = qdi;
                qs[i] = qi;
                qds[i] = qdi;
            }
        }
        self.limit_reached |= clamped;
        self.stage_n(tau, f_h, t_h, if last { 0.0 } else { 1.0 / 6.0 }, false, Mode::Exact, n);
        if clamped {
            // The stop is not a smooth motion: no error estimate across it, and the
            // history starts again at the stopped state.
            self.hist.clear();
            self.push_boundary(0.0);
            return;
        }
        let r_mid = if mid { self.midpoint_error(h, n) } else { 0.0 };
        self.push_boundary(h);
        // e_q = h/6 (q̇_4 - q̇_1), e_q̇ = h/6 (q̈_4 - q̈_5), seen at the tip: J_c e.
        let (mut dp, mut dv) = (Vector3::zeros(), Vector3::zeros());
        let (qd4, qd, acc4, acc) = (
            &self.qd4.as_slice()[..n],
            &self.qd.as_slice()[..n],
            &self.acc4.as_slice()[..n],
            &self.acc.as_slice()[..n],
        );
        for (i, s) in self.kin.s[..n].iter().enumerate() {
            let col = s.point_velocity(&self.tip_s);
            dp += col * (h6 * (qd4[i] - qd[i]));
            dv += col * (h6 * (acc4[i] - acc[i]));
        }
        let r = error_ratio(&self.surface, self.f_n_s, &dp, &dv) + r_mid;
        self.err_ratio = self.err_ratio.max(r);
    }

    /// The end state's `M`, `g` and `C q̇ + g` (exact, cached) into the history, `gap`
    /// after the last boundary.
    fn push_boundary(&mut self, gap: f64) {
        self.hist.push(gap, self.m_at.as_slice(), self.grav_at.as_slice(), self.bias.as_slice());
    }

    /// The error ratio ([`error_ratio`]) of the midpoint stages' extrapolation in a
    /// sub-step of `h`: the extrapolation's error at the end (`m_x`, `grav_x`, `bias_x`),
    /// against the exact values there, times [`SlowHistory::error_scale`] estimates it at
    /// the midpoint as a torque error `e = (g - g̃) [compensated] - (C q̇ + g - C̃q̇ - g̃) - (M - M̃) k_2`;
    /// through `M^{-1}` an error `e_a` of stages 2 and 3, so `h²/3 e_a` in the end position
    /// and `2h/3 e_a` in the end velocity, seen at the tip. (Stage 4's extrapolated `C q̇`
    /// is in the embedded estimate: `k_5` has the exact one at the same position.)
    #[inline(always)]
    fn midpoint_error(&mut self, h: f64, n: usize) -> f64 {
        let Some(scale) = self.hist.error_scale(h) else {
            return 0.0;
        };
        let (m, mx, k2) = (&self.m_at.as_slice()[..n * n], &self.m_x.as_slice()[..n * n], &self.k2.as_slice()[..n]);
        let (g, gx, b, cvx) = (
            &self.grav_at.as_slice()[..n],
            &self.grav_x.as_slice()[..n],
            &self.bias.as_slice()[..n],
            &self.bias_x.as_slice()[..n],
        );
        let comp = if self.gravity_compensation { 1.0 } else { 0.0 };
        let e = &mut self.row.as_mut_slice()[..n];
        for i in 0..n {
            let dg = g[i] - gx[i];
            e[i] = comp * dg - (b[i] - g[i] - cvx[i] + dg);
        }
        // - (M - M̃) k_2 from the lower triangles.
        for j in 0..n {
            let dm = m[j + n * j] - mx[j + n * j];
            e[j] -= dm * k2[j];
            for i in j + 1..n {
                let dm = m[i + n * j] - mx[i + n * j];
                e[i] -= dm * k2[j];
                e[j] -= dm * k2[i];
            }
        }
        for e_i in e.iter_mut() {
            *e_i *= scale;
        }
        if !self.factor_ok {
            return f64::INFINITY;
        }
        cholesky::solve(self.m.as_slice(), n, e);
        let (mut dp, mut dv) = (Vector3::zeros(), Vector3::zeros());
        for (s, e_i) in self.kin.s[..n].iter().zip(e.iter()) {
            let col = s.point_velocity(&self.tip_s);
            dp += col * (h * h / 3.0 * e_i);
            dv += col * (2.0 * h / 3.0 * e_i);
        }
        error_ratio(&self.surface, self.f_n_s, &dp, &dv)
    }

    /// `q̈` at the stage state `(qs, qds)` into `acc`; adds `weight (τ_m - g)` to
    /// `tau_applied`, keeps the largest contact normal force in `stage_force` and
    /// notes a stage out of the surface in `stage_free` (with `weight` 0, a derivative
    /// for the error estimate only: none of these). The tip's position and normal
    /// force go into `tip_s` and `f_n_s`.
    /// With `mobility`, also returns the arm's [`Mobility`] and the tip's position and
    /// velocity at this state.
    fn accel(
        &mut self,
        tau: &[f64],
        f_h: &Vector3<f64>,
        t_h: &Vector3<f64>,
        weight: f64,
        mobility: bool,
    ) -> Option<(Mobility, Vector3<f64>, Vector3<f64>)> {
        match self.dof() {
            7 => self.stage_n(tau, f_h, t_h, weight, mobility, Mode::Exact, 7),
            n => self.stage_n(tau, f_h, t_h, weight, mobility, Mode::Exact, n),
        }
    }

    /// [`ArmSim::accel`] with the slow terms from where `mode` says: [`Mode::Mid`] the
    /// kinematics in `kin_mid` (poses and twists only, placed by the caller), `M`'s factor,
    /// `g` and `C q̇ + g` the history's extrapolation to the midpoint (`m_mid`, `grav_mid`,
    /// `bias_mid`); [`Mode::End`] everything at the stage's configuration but `C q̇`, the
    /// extrapolation to the sub-step's end (`bias_x`). The contact is exact in every mode.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage_n(
        &mut self,
        tau: &[f64],
        f_h: &Vector3<f64>,
        t_h: &Vector3<f64>,
        weight: f64,
        mobility: bool,
        mode: Mode,
        n: usize,
    ) -> Option<(Mobility, Vector3<f64>, Vector3<f64>)> {
        let twist = |kin: &Kinematics, qds: &DVector<f64>| {
            let mut v = Spatial::zero();
            for (s, qd) in kin.s[..n].iter().zip(&qds.as_slice()[..n]) {
                v = v.add_scaled(s, *qd);
            }
            v
        };
        let v_last = match mode {
            Mode::Mid => twist(&self.kin_mid, &self.qds),
            Mode::End => {
                self.place_at_qs();
                let (b, g, cv) =
                    (&mut self.bias4.as_mut_slice()[..n], &self.grav_at.as_slice()[..n], &self.bias_x.as_slice()[..n]);
                for i in 0..n {
                    b[i] = cv[i] + g[i];
                }
                twist(&self.kin, &self.qds)
            }
            Mode::Exact => {
                self.place_at_qs();
                if !(self.bias_ok && self.bias_qd.as_slice() == self.qds.as_slice()) {
                    rnea(&self.kin, &self.qds, None, &GRAVITY, &mut self.rnea, &mut self.bias);
                    self.bias_qd.as_mut_slice().copy_from_slice(self.qds.as_slice());
                    self.bias_v_last = self.rnea.v[n - 1];
                    self.bias_ok = true;
                }
                self.bias_v_last
            }
        };
        let compensate = self.gravity_compensation;
        let track = weight != 0.0;
        let d = self.joint_damping;
        let (joints, tau) = (&self.chain.joints[..n], &tau[..n]);
        let (grav, bias) = match mode {
            Mode::Mid => (&self.grav_mid, &self.bias_mid),
            Mode::End => (&self.grav_at, &self.bias4),
            Mode::Exact => (&self.grav_at, &self.bias),
        };
        let (grav, bias, qds) = (&grav.as_slice()[..n], &bias.as_slice()[..n], &self.qds.as_slice()[..n]);
        let (applied, acc) = (&mut self.tau_applied.as_mut_slice()[..n], &mut self.acc.as_mut_slice()[..n]);
        let mut saturated = false;
        for i in 0..n {
            let effort = joints[i].effort;
            let g_i = if compensate { grav[i] } else { 0.0 };
            let mut tau_m = tau[i] + g_i;
            if tau_m.abs() > effort {
                tau_m = tau_m.clamp(-effort, effort);
                saturated = true;
            }
            applied[i] += weight * (tau_m - g_i);
            acc[i] = tau_m - bias[i] - d * qds[i];
        }
        self.limit_reached |= saturated && track;
        let kin = if mode == Mode::Mid { &self.kin_mid } else { &self.kin };
        let tip = kin.point_on_last(&self.chain.tip.pos);
        let v_tip = v_last.point_velocity(&tip);
        let f_c = self.surface.force(&tip, &v_tip);
        self.tip_s = tip;
        self.f_n_s = None;
        if self.surface.stiffness > 0.0 {
            if self.surface.touches(self.surface.penetration(&tip)) {
                let f_n = -f_c.dot(&self.surface.normal);
                self.f_n_s = Some(f_n);
                if track {
                    self.stage_force = Some(self.stage_force.map_or(f_n, |f| f.max(f_n)));
                }
            } else if track {
                self.stage_free = true;
            }
        }
        // J_c^T F_c + J_h^T [F_h; T_h] as one wrench about the base origin: one pass over the joints.
        let handle = kin.point_on_last(&self.handle);
        let mut wrench = Spatial::force_at(&tip, &f_c) + Spatial::force_at(&handle, f_h);
        wrench.ang += t_h;
        for (a, s) in self.acc.as_mut_slice()[..n].iter_mut().zip(&kin.s[..n]) {
            *a += s.dot(&wrench);
        }
        // q̈ = M^{-1} rhs with the factor of the state.
        let (factor, ok) = if mode == Mode::Mid { (&self.m_mid, self.mid_ok) } else { (&self.m, self.factor_ok) };
        if ok {
            cholesky::solve(factor.as_slice(), n, self.acc.as_mut_slice());
        }
        if !ok || self.acc.as_slice()[..n].iter().any(|x| !x.is_finite()) {
            self.acc.fill(0.0);
            return mobility
                .then(|| (Mobility { tr_minv: f64::INFINITY, a: Matrix3::identity() * f64::INFINITY }, tip, v_tip));
        }
        mobility.then(|| self.mobility(&tip, n)).map(|m| (m, tip, v_tip))
    }

    /// `tr(M^{-1}) = |L^{-1}|²` (Frobenius) and `A = W^T W`, `W = L^{-1} J_c^T`, from
    /// the factor `L` in `m`, `J_c` the linear Jacobian of the tip point `tip`.
    #[inline(always)]
    fn mobility(&mut self, tip: &Vector3<f64>, n: usize) -> Mobility {
        let mut mob = Mobility::default();
        // Column c of L^{-1} is zero above row c: the forward solve of e_c from row c on.
        let l = &self.m.as_slice()[..n * n];
        let row = &mut self.row.as_mut_slice()[..n];
        for c in 0..n {
            row[c] = l[c + n * c]; // 1 / L_cc
            let mut sum = row[c] * row[c];
            for i in c + 1..n {
                let mut s = 0.0;
                for k in c..i {
                    s -= l[i + n * k] * row[k];
                }
                row[i] = s * l[i + n * i];
                sum += row[i] * row[i];
            }
            mob.tr_minv += sum;
        }
        let w = &mut self.w[..3 * n];
        for (i, s) in self.kin.s[..n].iter().enumerate() {
            let col = s.point_velocity(tip);
            (w[i], w[n + i], w[2 * n + i]) = (col.x, col.y, col.z);
        }
        for axis in 0..3 {
            cholesky::forward(self.m.as_slice(), n, &mut w[axis * n..(axis + 1) * n]);
        }
        let dot = |r: usize, c: usize| {
            let mut s = 0.0;
            for i in 0..n {
                s += w[r * n + i] * w[c * n + i];
            }
            s
        };
        for r in 0..3 {
            for c in r..3 {
                let v = dot(r, c); // W W^T, symmetric
                mob.a[(r, c)] = v;
                mob.a[(c, r)] = v;
            }
        }
        mob
    }

    /// The outputs at the current state, into `obs`. The contact force uses the
    /// surface of the last step (none before the first step).
    pub fn observe(&mut self, obs: &mut Observation) {
        let n = self.dof();
        self.qs.as_mut_slice().copy_from_slice(self.q.as_slice());
        self.place_at_qs();
        // The bodies' twists: the last RNEA's (at this state after a step, bit for bit
        // what `velocities` gives), else computed.
        let cached = self.bias_ok && self.bias_qd.as_slice() == self.qd.as_slice();
        if !cached {
            self.kin.velocities(&self.qd, &mut self.rnea.v);
        }
        let v_last = self.rnea.v[n - 1];
        let tip = self.kin.tip(&self.chain);
        obs.p = tip.pos;
        obs.rot = tip.rot;
        obs.v = v_last.point_velocity(&tip.pos);
        obs.w = v_last.ang;
        self.kin.jacobian(&tip.pos, &mut obs.jac);
        obs.m.as_mut_slice().copy_from_slice(self.m_at.as_slice());
        if cached {
            ctqd_from_momenta(&self.kin, &self.rnea.v, &self.rnea.iv, &mut obs.ctqd);
        } else {
            ctqd(&self.kin, &self.rnea.v, &mut obs.ctqd);
        }
        obs.handle_p = self.kin.point_on_last(&self.handle);
        obs.handle_v = v_last.point_velocity(&obs.handle_p);
        obs.f_contact = self.surface.force(&obs.p, &obs.v);
    }

    /// Kinetic energy `½ q̇^T M q̇` and potential energy `-Σ m_i gravity · c_i`
    /// (zero at the base origin's height) at the current state (J).
    pub fn energy(&mut self) -> (f64, f64) {
        self.qs.as_mut_slice().copy_from_slice(self.q.as_slice());
        self.place_at_qs();
        self.m_at.mul_to(&self.qd, &mut self.acc);
        let kinetic = 0.5 * self.qd.dot(&self.acc);
        let potential = -self.kin.inertia.iter().map(|b| GRAVITY.dot(&b.h)).sum::<f64>();
        (kinetic, potential)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const LWR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");

    fn lwr_without_limits() -> Chain {
        let mut c = Chain::from_urdf_file(Path::new(LWR), "base_link", "tool_tip").unwrap();
        for j in &mut c.joints {
            (j.lower, j.upper, j.velocity, j.effort) = (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY);
        }
        c
    }

    /// Largest `|E(t) - E(0)|` and largest kinetic energy over 10 s at 1 kHz x
    /// `substeps` of a free, undamped, uncompensated arm (no limits, no contact) falling
    /// from a bent pose under gravity: a chaotic swing with the wrist up to ~80 rad/s.
    fn energy_drift(substeps: usize) -> (f64, f64) {
        let q0 = [0.3, -1.2, 0.5, 1.0, 0.3, -0.8, 0.2];
        let mut sim = ArmSim::new(lwr_without_limits(), &q0).unwrap();
        sim.gravity_compensation = false;
        sim.substeps = substeps;
        let (t0, v0) = sim.energy();
        let e0 = t0 + v0;
        let (mut worst, mut t_max) = (0.0f64, 0.0f64);
        let tau = [0.0; 7];
        for _ in 0..10_000 {
            sim.step(1e-3, &tau, &Vector3::zeros(), &Vector3::zeros(), &Surface::none());
            let (t, v) = sim.energy();
            worst = worst.max((t + v - e0).abs());
            t_max = t_max.max(t);
        }
        assert!(!sim.limit_reached);
        (worst, t_max)
    }

    /// The midpoint stages from the history's extrapolation follow the exact ones: the free
    /// fall of [`energy_drift`] over 0.3 s at 4 sub-steps, both ways, the tips within what
    /// the error control allows each sub-step at the tip (`TOL_TIP`), summed over the sub-steps.
    #[test]
    #[cfg_attr(debug_assertions, ignore = "long: run with --release")]
    fn extrapolated_midpoint_follows_the_exact_stages() {
        let q0 = [0.3, -1.2, 0.5, 1.0, 0.3, -0.8, 0.2];
        let mut sims = [true, false].map(|extrapolate| {
            let mut sim = ArmSim::new(lwr_without_limits(), &q0).unwrap();
            (sim.gravity_compensation, sim.substeps, sim.extrapolate_midpoint) = (false, 4, extrapolate);
            sim
        });
        let (mut worst, mut sub) = (0.0f64, 0usize);
        for _ in 0..300 {
            for sim in &mut sims {
                sim.step(1e-3, &[0.0; 7], &Vector3::zeros(), &Vector3::zeros(), &Surface::none());
            }
            sub += sims[0].last_substeps;
            let tips = sims.each_ref().map(|s| {
                let mut k = Kinematics::new(&s.chain);
                k.update(&s.chain, &s.q);
                k.tip(&s.chain).pos
            });
            worst = worst.max((tips[0] - tips[1]).norm());
        }
        let bound = sub as f64 * super::super::step_size::TOL_TIP;
        println!("tips apart by {worst:.3e} m at most over {sub} sub-steps (bound {bound:.1e} m)");
        assert!(worst > 0.0 && worst < bound, "{worst} m");
    }

    /// Total energy is conserved to 0.1 % of the largest kinetic energy reached (the
    /// energy being exchanged; the potential energy's zero is arbitrary).
    #[test]
    #[cfg_attr(debug_assertions, ignore = "long: run with --release")]
    fn free_arm_conserves_energy() {
        let (worst, t_max) = energy_drift(4);
        println!("energy: max |E - E0| = {worst:.3e} J, max T = {t_max:.3} J, ratio {:.2e}", worst / t_max);
        assert!(t_max > 10.0, "the arm should swing: max T = {t_max}");
        assert!(worst < 1e-3 * t_max, "energy drift {worst} J vs max kinetic energy {t_max} J");
    }
}

//! `normal_estimator`: the surface normal `n_c` from the tool velocity, eqs. (1)-(2).
//!
//! The kinematic adaptive law of Sec. II-A (the paper's ref. \[19\]):
//!
//! ```text
//! dn_c/dt = -gamma_n (I - n_c n_c^T) L_n n_c                        eq. (1)
//! dL_n/dt = -beta_n L_n + v v^T / (1 + |v|^2)                       eq. (2)
//! n_c(0)  = -F_c / |F_c|   when contact is detected
//! ```
//!
//! The tool slides in the surface's plane, so `L_n` gathers the plane's
//! directions and `n_c` settles on the direction `L_n` does not see: the
//! normal. Friction does not disturb it (only the velocity is used after the
//! initialisation).
//!
//! # Behaviour
//! - **Contact** is detected on `|F_c|` with hysteresis: it turns on once
//!   `|F_c| >= contact_on` for `debounce` seconds without a break and off once
//!   `|F_c| < contact_off` for `debounce` seconds. At each new contact `n_c` is
//!   re-initialised from the force, `n_c = -F / |F|` with `F` the mean over the second half
//!   of the debounce window (the first impact has passed by then) of `F_c` without its
//!   friction, [`without_friction`]: `F_c - v (F_c . v) / (|v|^2 + v_s^2)` (eq. (1)'s
//!   `n_c(0)`, averaged against sensor noise), and `L_n` is reset to zero. Coulomb friction
//!   acts along the sliding velocity, so a sliding tool (`|v| >> v_s`) gives the normal
//!   force whatever the friction coefficient, where `F_c` itself leans by up to `atan(mu)`
//!   (31 degrees at 0.6); a tool at rest (`|v| << v_s`) keeps `F_c`, which is then
//!   anywhere in the friction cone: the re-approach slides for that reason
//!   (`task_supervisor.slide_speed`). Not in the paper (README: deviations).
//! - **In contact** eqs. (1)-(2) run every tick, also when autonomous
//!   (`kappa = 1`), so a rotation of the surface is followed.
//! - **Out of contact** `n_c` and `L_n` are held: a lift-off moves along the
//!   normal and would corrupt the estimate. They are also held on the ticks
//!   where `|F_c| < contact_off` while contact is still on (a loss being
//!   debounced, or a bounce).
//! - **`n_0`**, the normal "during teaching", follows `n_c` while `kappa < 1`
//!   and in contact, and is frozen while `kappa = 1`: a rotation of the surface
//!   during autonomous operation then shows in `R_rel`.
//!
//! # Outputs
//! - `R`: base to task frame, third row `n_c^T` ([`task_frame`]: a function of
//!   `n_c` alone, continuous except at `n_c = (0, 0, 1)`).
//! - `R_rel`: the paper's `R_0^T R` (Sec. II-A), as the minimal rotation taking
//!   `n_0` to `n_c` ([`min_rotation`]), so that `R_rel n_0 = n_c` and taught
//!   data rotated by it land on the current surface (docs/fig2-wiring.md).
//!
//! # Limits
//! The estimator sees only the normal: a rotation of the surface **about the
//! normal itself** changes nothing it measures, so `R_rel` misses it (the
//! paper's conclusion). For a rotation about an axis lying in the surface's
//! plane (a hinge) the minimal rotation is the true one.
//!
//! Convergence needs persistent excitation in both in-plane directions. For a
//! circle at speed `|v|`, the steady `L_n` has in-plane eigenvalues
//! `lambda = |v|^2 / (2 (1 + |v|^2) beta_n)`, and an error `theta` decays as
//! `tan(theta) ~ exp(-gamma_n lambda t)`: at the paper's gains about 2.5 /s at
//! 0.3 m/s and 14 /s at 0.94 m/s. A plane turning at a rate `w` is followed
//! with a lag near `w (1 / beta_n + 1 / (gamma_n lambda))`: `L_n` remembers
//! the plane's past orientations for `1 / beta_n` seconds, so the lag is never
//! below `w / beta_n` (2 degrees at 2 deg/s with `beta_n = 1`).
//!
//! # Integration
//! Under the tick's zero-order hold of `v`, eq. (2) is solved exactly. For a
//! frozen `L`, eq. (1) is exactly the direction of the linear flow
//! `dx/dt = -gamma_n L x` (differentiate `x / |x|`), so `n_c` is advanced as
//! `n_c <- normalize(exp(-gamma_n dt L_mid) n_c)` with `L_mid` the mean of
//! `L_n` over the tick: exact on the sphere for a frozen `L_n`, `|n_c| = 1`
//! every tick, stable for any `gamma_n dt`.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `v` | in | `vec3` | m/s | no (tool tip velocity) |
//! | `F_c` | in | `vec3` | N | no (force of the surface on the tool) |
//! | `kappa` | in | `f64` | 1 | no (automation level) |
//! | `n_c` | out | `vec3` | 1 | inward unit normal estimate |
//! | `R` | out | `mat3` | 1 | base to task rotation, third row `n_c^T` |
//! | `R_rel` | out | `mat3` | 1 | minimal rotation taking `n_0` to `n_c` |
//! | `contact` | out | `bool` | | contact detected |
//! | `n_0` | out | `vec3` | 1 | the normal while teaching |
//!
//! # Parameters
//! See [`NormalEstimatorParams`]: `gamma_n = 60`, `beta_n = 1` (Sec. III),
//! `contact_on = 1 N`, `contact_off = 0.5 N` (not in the paper: between the low-passed
//! noise floor, about 0.1 N at 0.5 N of F/T noise per axis, and the smallest demonstrated
//! force, 2 N; README: deviations), `debounce = 0.01 s`,
//! `n_init = [0, 0, -1]`, `slip_speed` `v_s = 1 mm/s` (ten times a re-contact's
//! pressing-in speed, about 0.1 mm/s, whose direction is the normal's; a twentieth of the
//! re-approach's slide).

use super::rotation::{min_rotation, task_frame};
use crate::math::lowpass;
use nalgebra::{Matrix3, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Settings of the [`NormalEstimator`] core (validated by the block).
#[derive(Clone, Debug, PartialEq)]
pub struct NormalEstimatorConfig {
    /// `gamma_n` of eq. (1) (1/s^2 with `v` in m/s).
    pub gamma_n: f64,
    /// `beta_n` of eq. (2) (1/s).
    pub beta_n: f64,
    /// Contact turns on at `|F_c| >= contact_on` (N).
    pub contact_on: f64,
    /// Contact turns off at `|F_c| < contact_off` (N).
    pub contact_off: f64,
    /// Time a threshold must stay crossed before the contact state changes (s).
    pub debounce: f64,
    /// Unit estimate before the first contact (also the first `n_0`).
    pub n_init: Vector3<f64>,
    /// Time constant of the low-pass on `F_c` that the contact thresholds see (s; 0: none).
    pub force_tau: f64,
    /// `v_s`: the sliding speed above which the friction is taken out of the initial normal
    /// ([`without_friction`]; m/s, > 0).
    pub slip_speed: f64,
}

/// The default `v_s` of [`without_friction`] (m/s): ten times the tool's pressing-in speed
/// on a re-contact (about 0.1 mm/s, along the normal: taking the force out along it would
/// tilt the estimate), a twentieth of the re-approach's slide (2 cm/s).
pub const SLIP_SPEED: f64 = 1e-3;

/// `f` without its component along the tool's velocity `v`, weighted by how surely the tool
/// slides: `f - v (f . v) / (|v|^2 + v_s^2)`. Coulomb friction, regularised or not, acts
/// along `-v` (the tangential velocity), so for a tool sliding in the surface's plane
/// (`|v| >> v_s`) what is left is the normal force alone, whatever the friction coefficient;
/// at rest (`|v| << v_s`) `f` is kept (a static tool feels no friction it does not need). A
/// non-finite `v` keeps `f`.
pub fn without_friction(f: &Vector3<f64>, v: &Vector3<f64>, v_s: f64) -> Vector3<f64> {
    let d = v.norm_squared() + v_s * v_s;
    if !(d > 0.0 && d.is_finite()) {
        return *f;
    }
    f - v * (f.dot(v) / d)
}

/// The pure core: contact detection, eqs. (1)-(2) and the teaching normal.
#[derive(Clone, Debug)]
pub struct NormalEstimator {
    cfg: NormalEstimatorConfig,
    n_c: Vector3<f64>,
    l_n: Matrix3<f64>,
    n_0: Vector3<f64>,
    contact: bool,
    /// Time the opposite threshold has been crossed (s).
    pending: f64,
    /// Sum of `F_c` while a contact is pending (for the initialisation).
    f_sum: Vector3<f64>,
    /// `F_c` low-passed with `force_tau`, for the thresholds.
    f_filt: Vector3<f64>,
    /// The bits of the step `dt` the two weights below were computed for (None: not yet).
    weights_dt: Option<u64>,
    /// The low-pass weight `lowpass::weight(dt, force_tau)` of `weights_dt`.
    force_weight: f64,
    /// Eq. (2)'s decay `exp(-beta_n dt)` over one step of `weights_dt`.
    decay: f64,
}

impl NormalEstimator {
    /// A core out of contact with `n_c = n_0 = cfg.n_init` (normalised) and `L_n = 0`.
    pub fn new(mut cfg: NormalEstimatorConfig) -> Self {
        cfg.n_init = cfg.n_init.normalize();
        let n = cfg.n_init;
        Self {
            cfg,
            n_c: n,
            l_n: Matrix3::zeros(),
            n_0: n,
            contact: false,
            pending: 0.0,
            f_sum: Vector3::zeros(),
            f_filt: Vector3::zeros(),
            weights_dt: None,
            force_weight: 0.0,
            decay: 0.0,
        }
    }

    /// Recomputes the per-step constants when `dt` changes (once at a fixed rate): the
    /// same expressions as computed per step, so the same numbers.
    fn weights_for(&mut self, dt: f64) {
        if self.weights_dt != Some(dt.to_bits()) {
            self.weights_dt = Some(dt.to_bits());
            self.force_weight = if self.cfg.force_tau > 0.0 { lowpass::weight(dt, self.cfg.force_tau) } else { 1.0 };
            self.decay = (-self.cfg.beta_n * dt).exp();
        }
    }

    /// Advances by `dt` (s) with tool velocity `v` (m/s), contact force `f_c`
    /// (N, on the tool) and automation level `kappa`, all held over the step.
    pub fn step(&mut self, v: &Vector3<f64>, f_c: &Vector3<f64>, kappa: f64, dt: f64) {
        self.detect_contact(v, f_c, dt);
        // While a loss of contact is pending (|F_c| already below `contact_off`)
        // the tool is likely lifting off: no adaptation either.
        if self.contact && self.pending == 0.0 {
            self.adapt(v, dt);
            if kappa < 1.0 {
                self.n_0 = self.n_c;
            }
        }
    }

    /// Contact hysteresis and debounce; (re-)initialises `n_c` and `L_n` at a new contact.
    fn detect_contact(&mut self, v: &Vector3<f64>, f_c: &Vector3<f64>, dt: f64) {
        // The thresholds see the force low-passed (exact first-order discretisation): with
        // 0.3-0.5 N of sensor noise per axis the raw |F_c| stays above a contact_off of 1 N
        // after a lift-off, and the loss of contact was never seen (issue #9, class 2).
        if self.cfg.force_tau > 0.0 {
            if f_c.iter().all(|x| x.is_finite()) {
                self.weights_for(dt);
                self.f_filt = lowpass::step(self.f_filt, *f_c, self.force_weight);
            }
        } else {
            self.f_filt = *f_c;
        }
        let f = self.f_filt.norm();
        // A NaN force crosses neither threshold: the state is held.
        let crossing = if self.contact { f < self.cfg.contact_off } else { f >= self.cfg.contact_on && f.is_finite() };
        if !crossing {
            self.pending = 0.0;
            self.f_sum = Vector3::zeros();
            return;
        }
        self.pending += dt;
        // The second half of the window only: the tool's first impact has settled by then.
        // The force is summed without its friction (along the sliding velocity): a tool
        // sliding on touching felt F_c tilted by up to atan(mu) (issue #9, friction 0.6).
        if self.pending > 0.5 * (self.cfg.debounce - dt) {
            self.f_sum += without_friction(f_c, v, self.cfg.slip_speed);
        }
        if self.pending < self.cfg.debounce - 0.5 * dt {
            return;
        }
        self.contact = !self.contact;
        if self.contact {
            let m = self.f_sum.norm();
            if m > 0.0 && m.is_finite() {
                self.n_c = -self.f_sum / m; // eq. (1): n_c(0) = -F_c / |F_c|
            }
            self.l_n = Matrix3::zeros();
        }
        self.pending = 0.0;
        self.f_sum = Vector3::zeros();
    }

    /// One step of eqs. (1)-(2) with `v` held over `dt` (no contact logic).
    /// A non-finite `v` is skipped (the estimate is held).
    pub fn adapt(&mut self, v: &Vector3<f64>, dt: f64) {
        if !v.iter().all(|x| x.is_finite()) {
            return;
        }
        let (gamma, beta) = (self.cfg.gamma_n, self.cfg.beta_n);
        // eq. (2), exact for v held over the step.
        let m = v * v.transpose() / (1.0 + v.norm_squared());
        self.weights_for(dt);
        let a = self.decay; // exp(-beta dt)
        let l_next = self.l_n * a + m * ((1.0 - a) / beta);
        // eq. (1): n_c is the direction of dx/dt = -gamma_n L x, exact for frozen L.
        let l_mid = (self.l_n + l_next) * 0.5;
        let x = expm(&(l_mid * (-gamma * dt))) * self.n_c;
        let nx = x.norm();
        if nx > 0.0 && nx.is_finite() {
            self.n_c = x / nx; // |n_c| = 1 kept every tick
        }
        self.l_n = l_next;
    }

    /// The inward unit normal estimate `n_c`.
    pub fn n_c(&self) -> Vector3<f64> {
        self.n_c
    }

    /// The normal while teaching, `n_0`.
    pub fn n_0(&self) -> Vector3<f64> {
        self.n_0
    }

    /// The excitation matrix `L_n` of eq. (2).
    pub fn l_n(&self) -> Matrix3<f64> {
        self.l_n
    }

    /// Whether contact is detected.
    pub fn contact(&self) -> bool {
        self.contact
    }

    /// The task frame `R` (base to task), third row `n_c^T`.
    pub fn r(&self) -> Matrix3<f64> {
        task_frame(&self.n_c)
    }

    /// `R_rel` (the paper's `R_0^T R`): the minimal rotation taking `n_0` to `n_c`.
    pub fn r_rel(&self) -> Matrix3<f64> {
        min_rotation(&self.n_0, &self.n_c)
    }
}

/// `exp(A)` by scaling and squaring with a degree-10 Taylor polynomial
/// (relative error below 1e-15 once `|A| <= 0.5`). Allocation-free.
fn expm(a: &Matrix3<f64>) -> Matrix3<f64> {
    let norm = a.norm();
    if !norm.is_finite() {
        return Matrix3::identity();
    }
    let mut squarings = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < 64 {
        scale *= 0.5;
        squarings += 1;
    }
    let a = a * scale;
    let mut term = Matrix3::identity();
    let mut e = Matrix3::identity();
    for k in 1..=10 {
        term = term * a / k as f64;
        e += term;
    }
    for _ in 0..squarings {
        e = e * e;
    }
    e
}

params! {
    /// Parameters of [`NormalEstimatorBlock`].
    pub struct NormalEstimatorParams {
        /// Adaptation gain gamma_n of eq. (1) (paper Sec. III: 60), with v in m/s.
        gamma_n: f64 = 60.0, "1/s^2";
        /// Forgetting rate beta_n of eq. (2) (paper Sec. III: 1).
        beta_n: f64 = 1.0, "1/s";
        /// Contact is detected once |F_c| >= contact_on (for `debounce` seconds).
        contact_on: f64 = 1.0, "N";
        /// Contact is lost once |F_c| < contact_off (for `debounce` seconds); < contact_on.
        contact_off: f64 = 0.5, "N";
        /// Time a threshold must stay crossed before the contact state changes;
        /// the initial normal is the mean force over the second half of this window.
        debounce: f64 = 0.01, "s";
        /// Time constant of the low-pass on `F_c` that the contact thresholds see (0: none).
        force_tau: f64 = 0.0, "s";
        /// Normal estimate before the first contact, also the first n_0 (normalised; non-zero).
        n_init: [f64; 3] = [0.0, 0.0, -1.0], "1";
        /// Sliding speed v_s above which the initial normal is the force without its
        /// component along the velocity (the friction); at rest the force as it is (> 0).
        slip_speed: f64 = SLIP_SPEED, "m/s";
    }
}

/// `normal_estimator` block: the thin wrapper of [`NormalEstimator`]; see the module doc.
pub struct NormalEstimatorBlock {
    core: NormalEstimator,
}

const V: usize = 0;
const F_C: usize = 1;
const KAPPA: usize = 2;

const N_C: usize = 0;
const R: usize = 1;
const R_REL: usize = 2;
const CONTACT: usize = 3;
const N_0: usize = 4;

impl BlockKind for NormalEstimatorBlock {
    const KIND: &'static str = "normal_estimator";
    const SUMMARY: &'static str = "surface normal n_c from the tool velocity, eqs. (1)-(2)";
    type Params = NormalEstimatorParams;

    fn build(p: NormalEstimatorParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("gamma_n", p.gamma_n)?;
        check::positive("beta_n", p.beta_n)?;
        check::positive("contact_on", p.contact_on)?;
        check::non_negative("contact_off", p.contact_off)?;
        if p.contact_off >= p.contact_on {
            return Err(ParamError::new(
                "contact_off",
                format!("must be below contact_on ({} N) for hysteresis, got {}", p.contact_on, p.contact_off),
            ));
        }
        check::non_negative("debounce", p.debounce)?;
        check::non_negative("force_tau", p.force_tau)?;
        check::positive("slip_speed", p.slip_speed)?;
        check::all_finite("n_init", &p.n_init)?;
        let n_init = Vector3::from(p.n_init);
        if n_init.norm() < 1e-9 {
            return Err(ParamError::new("n_init", "must be a non-zero vector"));
        }
        Ok(Self {
            core: NormalEstimator::new(NormalEstimatorConfig {
                gamma_n: p.gamma_n,
                beta_n: p.beta_n,
                contact_on: p.contact_on,
                contact_off: p.contact_off,
                debounce: p.debounce,
                n_init,
                force_tau: p.force_tau,
                slip_speed: p.slip_speed,
            }),
        })
    }
}

/// The normal estimator role's inputs, shared by every kind that can take its place
/// (`plane_fit_normal`).
pub fn role_inputs() -> Vec<InputPort> {
    vec![
        InputPort::state("v", PortType::Vec3, "m/s", "tool tip velocity"),
        InputPort::state("F_c", PortType::Vec3, "N", "force of the surface on the tool"),
        InputPort::state("kappa", PortType::F64, "1", "automation level"),
    ]
}

/// The normal estimator role's outputs, in index order: `n_c`, `R`, `R_rel`, `contact`, `n_0`.
pub fn role_outputs() -> Vec<OutputPort> {
    vec![
        OutputPort::new("n_c", PortType::Vec3, "1", "inward unit normal estimate"),
        OutputPort::new("R", PortType::Mat3, "1", "base to task rotation, third row n_c^T"),
        OutputPort::new("R_rel", PortType::Mat3, "1", "minimal rotation taking n_0 to n_c (R_0^T R)"),
        OutputPort::new("contact", PortType::Bool, "", "contact detected"),
        OutputPort::new("n_0", PortType::Vec3, "1", "the normal while teaching"),
    ]
}

impl Block for NormalEstimatorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        role_inputs()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        role_outputs()
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_vec3(N_C, &self.core.n_c());
        y.set_mat3(R, &self.core.r());
        y.set_mat3(R_REL, &self.core.r_rel());
        y.set_bool(CONTACT, self.core.contact());
        y.set_vec3(N_0, &self.core.n_0());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.step(&u.vec3(V), &u.vec3(F_C), u.f64(KAPPA), tick.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::rotation::angle_between;
    use nalgebra::{Rotation3, Unit};
    use pa_graph_engine::Harness;

    const DT: f64 = 0.001;
    const PRESS: f64 = 10.0;

    fn deg(x: f64) -> f64 {
        x.to_degrees()
    }

    /// Two in-plane unit axes for the inward normal `n` (rows of the task frame).
    fn plane_axes(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let r = task_frame(n);
        (r.row(0).transpose(), r.row(1).transpose())
    }

    /// Velocity of a circle of radius `rho` (m) at `f` Hz in the plane of `n`.
    fn circle_v(n: &Vector3<f64>, rho: f64, f: f64, t: f64) -> Vector3<f64> {
        let (t1, t2) = plane_axes(n);
        let w = 2.0 * std::f64::consts::PI * f;
        rho * w * (-(w * t).sin() * t1 + (w * t).cos() * t2)
    }

    /// Velocity of a figure-8 (Lissajous 1:2, amplitudes `a`, `b` in m) at `f` Hz in the plane of `n`.
    fn figure8_v(n: &Vector3<f64>, a: f64, b: f64, f: f64, t: f64) -> Vector3<f64> {
        let (t1, t2) = plane_axes(n);
        let w = 2.0 * std::f64::consts::PI * f;
        a * w * (w * t).cos() * t1 + 2.0 * b * w * (2.0 * w * t).cos() * t2
    }

    /// Coulomb-like friction on the tool, opposing the velocity (N).
    fn friction(mu: f64, v: &Vector3<f64>) -> Vector3<f64> {
        let s = v.norm();
        if s > 1e-9 {
            -mu * PRESS * v / s
        } else {
            Vector3::zeros()
        }
    }

    fn tick(h: &mut Harness, v: Vector3<f64>, f_c: Vector3<f64>, kappa: f64) {
        h.set_vec3("v", v).set_vec3("F_c", f_c).set_f64("kappa", kappa).tick();
    }

    /// Ticks until `contact` shows, pressing with `f_c`; returns the number of ticks.
    fn make_contact(h: &mut Harness, f_c: Vector3<f64>, kappa: f64) -> usize {
        for k in 0..1000 {
            tick(h, Vector3::zeros(), f_c, kappa);
            h.output();
            if h.bool("contact") {
                return k + 1;
            }
        }
        panic!("no contact");
    }

    /// From a force 30 degrees off the true normal (e.g. friction at touch-down), with the
    /// motion starting at contact and `L_n` starting from zero, the error falls under 1 degree
    /// within 1 s. With the paper's gains this needs a brisk motion: a circle of 0.1 m at 1.5 Hz
    /// (0.94 m/s) here; tan(theta) decays like exp(-gamma_n lambda (t - (1 - e^{-t}))) with
    /// lambda = 0.235, i.e. 1 degree after about 0.8 s. At 0.19 m/s it takes about 4.5 s.
    #[test]
    fn converges_from_30_degrees_within_1_s_on_several_planes() {
        let normals = [
            Vector3::new(0.0, 0.0, -1.0),              // table
            Vector3::new(1.0, 0.0, 0.0),               // vertical wall
            Vector3::new(0.0, -1.0, 0.0),              // vertical wall
            Vector3::new(1.0, 0.0, -1.0).normalize(),  // 45 degree slope
            Vector3::new(0.3, -0.5, -0.8).normalize(), // oblique
        ];
        for (i, n) in normals.iter().enumerate() {
            for figure8 in [false, true] {
                let (t1, t2) = plane_axes(n);
                // The 30 degree error about an in-plane axis that differs per case.
                let phi = 0.9 * i as f64 + if figure8 { 0.4 } else { 0.0 };
                let axis = Unit::new_normalize(phi.cos() * t1 + phi.sin() * t2);
                let n_wrong = Rotation3::from_axis_angle(&axis, 30f64.to_radians()) * n;
                let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
                make_contact(&mut h, -PRESS * n_wrong, 0.0);
                let e0 = deg(angle_between(&h.vec3("n_c"), n));
                assert!((e0 - 30.0).abs() < 1e-9, "initial error {e0}");
                let mut worst_after_1s = 0.0f64;
                let mut under_1deg_since = None;
                for k in 0..2000 {
                    let t = k as f64 * DT;
                    let v = if figure8 { figure8_v(n, 0.15, 0.08, 1.0, t) } else { circle_v(n, 0.1, 1.5, t) };
                    tick(&mut h, v, -PRESS * n + friction(0.3, &v), 0.0);
                    h.output();
                    let e = deg(angle_between(&h.vec3("n_c"), n));
                    if e >= 1.0 {
                        under_1deg_since = None;
                    } else if under_1deg_since.is_none() {
                        under_1deg_since = Some(t + DT);
                    }
                    if t + DT >= 1.0 - 1e-9 {
                        worst_after_1s = worst_after_1s.max(e);
                    }
                }
                let since = under_1deg_since.unwrap_or(f64::NAN);
                eprintln!("plane {i} figure8={figure8}: under 1 deg from {since:.3} s, worst after 1 s {worst_after_1s:.4} deg");
                assert!(worst_after_1s < 1.0, "plane {i} figure8={figure8}: {worst_after_1s} deg after 1 s");
            }
        }
    }

    /// At a slower, more typical wiping speed (circle of 0.1 m at 0.3 Hz, 0.19 m/s) the same
    /// 30 degree error takes seconds: the time to 1 degree matches the isotropic prediction
    /// gamma_n lambda (T - (1 - e^{-beta_n T}) / beta_n) = ln(tan 30 / tan 1) within 10 %.
    #[test]
    fn slow_motion_converges_in_the_predicted_time() {
        let n = Vector3::new(1.0, 0.0, 0.0);
        let (rho, f) = (0.1, 0.3);
        let s2 = (2.0 * std::f64::consts::PI * f * rho).powi(2);
        let rate = 60.0 * s2 / (2.0 * (1.0 + s2)); // gamma_n lambda, beta_n = 1
        let need = (30f64.to_radians().tan() / 1f64.to_radians().tan()).ln();
        let (mut lo, mut hi) = (0.0f64, 100.0f64);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if rate * (mid - (1.0 - (-mid).exp())) < need {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let predicted = hi;
        let (t1, _) = plane_axes(&n);
        let n_wrong = Rotation3::from_axis_angle(&Unit::new_normalize(t1), 30f64.to_radians()) * n;
        let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
        make_contact(&mut h, -PRESS * n_wrong, 0.0);
        let mut reached = None;
        for k in 0..10_000 {
            let v = circle_v(&n, rho, f, k as f64 * DT);
            tick(&mut h, v, -PRESS * n, 0.0);
            h.output();
            if reached.is_none() && deg(angle_between(&h.vec3("n_c"), &n)) < 1.0 {
                reached = Some((k + 1) as f64 * DT);
            }
        }
        let reached = reached.expect("never under 1 degree");
        eprintln!("slow circle: under 1 deg after {reached:.3} s, predicted {predicted:.3} s");
        assert!((reached - predicted).abs() < 0.1 * predicted, "{reached} vs {predicted}");
    }

    /// A plane turning at 2 deg/s about an in-plane axis through p_t (the point rides on it,
    /// normal velocity included). Steady lag predicted: w (1/beta_n + 1/(gamma_n lambda)) =
    /// 2 (1 + 1/14.1) = 2.14 degrees at the paper's beta_n = 1: the 1/beta_n memory of L_n alone
    /// costs 2 degrees, so "within 2 degrees" is out of reach with beta_n = 1; with beta_n = 2
    /// the prediction is 1.28 degrees.
    #[test]
    fn tracks_a_plane_turning_at_2_deg_per_s() {
        let rate = 2f64.to_radians();
        let n0 = Vector3::new(0.0, 0.0, -1.0);
        let axis = Vector3::x_axis();
        let p_t = Vector3::new(0.5, 0.0, 0.2);
        let centre = Vector3::new(0.55, 0.1, 0.2); // off the axis: the tool's normal velocity is not zero
        let (rho, f) = (0.1, 1.5);
        for (beta_n, bound) in [(1.0, 2.5), (2.0, 2.0)] {
            let w = 2.0 * std::f64::consts::PI * f;
            let s2 = (rho * w) * (rho * w);
            let lambda = s2 / (2.0 * (1.0 + s2) * beta_n);
            let predicted = deg(rate) * (1.0 / beta_n + 1.0 / (60.0 * lambda));
            let p = NormalEstimatorParams { beta_n, ..Default::default() };
            let mut h = Harness::with_params::<NormalEstimatorBlock>(p, DT);
            make_contact(&mut h, -PRESS * n0, 0.0);
            let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
            for k in 0..20_000 {
                let t = k as f64 * DT;
                let rot = Rotation3::from_axis_angle(&axis, rate * t);
                let local = centre - p_t + rho * Vector3::new((w * t).cos(), (w * t).sin(), 0.0);
                let local_v = rho * w * Vector3::new(-(w * t).sin(), (w * t).cos(), 0.0);
                let v = rot * local_v + (axis.into_inner() * rate).cross(&(rot * local));
                let n = rot * n0;
                tick(&mut h, v, -PRESS * n + friction(0.3, &v), 1.0);
                if t >= 5.0 {
                    h.output();
                    let n_next = Rotation3::from_axis_angle(&axis, rate * (t + DT)) * n0;
                    let e = deg(angle_between(&h.vec3("n_c"), &n_next));
                    worst = worst.max(e);
                    sum += e;
                    count += 1;
                }
            }
            let mean = sum / count as f64;
            eprintln!("beta_n={beta_n}: lag worst {worst:.3} mean {mean:.3} predicted {predicted:.3} deg");
            assert!(worst < bound, "beta_n={beta_n}: worst lag {worst} deg");
            assert!((mean - predicted).abs() < 0.1 * predicted, "beta_n={beta_n}: mean {mean}, predicted {predicted}");
            // With kappa = 1 n_0 stayed at the teaching normal: R_rel shows the 40 degree turn.
            h.output();
            let r_rel = h.mat3("R_rel");
            let turned = deg(angle_between(&(r_rel * n0), &n0));
            assert!((turned - 40.0).abs() < bound, "R_rel turned {turned} deg");
        }
    }

    /// Friction (a tangential force) after the initialisation changes nothing: the
    /// estimate with mu = 0.8 plus a wobbling tangential load equals the one without.
    #[test]
    fn tangential_force_after_initialisation_does_not_affect_it() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let (t1, _) = plane_axes(&n);
        let run = |disturb: bool| {
            let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
            make_contact(&mut h, -PRESS * n, 0.0);
            let mut trace = Vec::new();
            for k in 0..3000 {
                let t = k as f64 * DT;
                let v = circle_v(&n, 0.1, 0.5, t);
                let mut f = -PRESS * n;
                if disturb {
                    f += friction(0.8, &v) + 3.0 * (7.0 * t).sin() * t1;
                }
                tick(&mut h, v, f, 0.5);
                trace.push(h.vec3("n_c"));
            }
            trace
        };
        assert_eq!(run(false), run(true));
    }

    /// Lift-off (normal velocity, force vanishing) holds the estimate; a new contact
    /// re-initialises n_c from the force. With kappa = 1, n_0 stays and R_rel is the turn.
    #[test]
    fn contact_loss_holds_and_recontact_reinitialises() {
        let table = Vector3::new(0.0, 0.0, -1.0);
        let turn = Rotation3::from_axis_angle(&Vector3::x_axis(), 40f64.to_radians());
        let rotated = turn * table;
        for kappa in [1.0, 0.3] {
            let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
            make_contact(&mut h, -PRESS * table, 0.0);
            for k in 0..3000 {
                let v = circle_v(&table, 0.1, 1.0, k as f64 * DT);
                tick(&mut h, v, -PRESS * table, if k < 2000 { 0.0 } else { kappa });
            }
            h.output();
            let before = h.vec3("n_c");
            // Lift-off: the force falls to zero in 20 ms while the tool rises at 0.2 m/s.
            let mut lifted_at = None;
            for k in 0..1000 {
                let f = PRESS * (1.0 - k as f64 / 20.0).max(0.0);
                let v = Vector3::new(0.05, -0.03, 0.2);
                tick(&mut h, v, -f * table, kappa);
                h.output();
                if !h.bool("contact") && lifted_at.is_none() {
                    lifted_at = Some(h.vec3("n_c"));
                }
            }
            let lifted_at = lifted_at.expect("contact was not lost");
            assert_eq!(h.vec3("n_c"), lifted_at, "estimate moved while out of contact");
            let moved = deg(angle_between(&before, &lifted_at));
            eprintln!("lift-off moved the estimate by {moved:.2e} deg");
            assert!(moved < 0.01, "lift-off moved the estimate by {moved} deg");
            // Touch down on the surface turned by 40 degrees about x, pressing along its normal.
            make_contact(&mut h, -PRESS * rotated, kappa);
            tick(&mut h, circle_v(&rotated, 0.1, 1.0, 0.0), -PRESS * rotated, kappa);
            h.output();
            assert!(deg(angle_between(&h.vec3("n_c"), &rotated)) < 1e-3);
            let r_rel = h.mat3("R_rel");
            if kappa >= 1.0 {
                assert_eq!(h.vec3("n_0"), before, "n_0 must be frozen at kappa = 1");
                let expected = min_rotation(&before, &rotated);
                assert!((r_rel - expected).norm() < 1e-4);
                assert!((r_rel - turn.matrix()).norm() < 1e-3, "R_rel = {r_rel}");
            } else {
                assert_eq!(h.vec3("n_0"), h.vec3("n_c"));
                assert!((r_rel - Matrix3::identity()).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn recontact_resets_l_n() {
        let cfg = NormalEstimatorParams::default();
        let mut core = NormalEstimator::new(NormalEstimatorConfig {
            gamma_n: cfg.gamma_n,
            beta_n: cfg.beta_n,
            contact_on: cfg.contact_on,
            contact_off: cfg.contact_off,
            debounce: 0.0,
            force_tau: 0.0,
            n_init: Vector3::from(cfg.n_init),
            slip_speed: cfg.slip_speed,
        });
        let f = Vector3::new(0.0, 0.0, PRESS);
        for k in 0..2000 {
            core.step(&circle_v(&Vector3::new(0.0, 0.0, -1.0), 0.1, 1.0, k as f64 * DT), &f, 0.0, DT);
        }
        assert!(core.l_n().norm() > 0.1);
        core.step(&Vector3::zeros(), &Vector3::zeros(), 0.0, DT);
        assert!(!core.contact());
        let held = core.l_n();
        core.step(&Vector3::new(0.0, 0.0, 0.3), &Vector3::zeros(), 0.0, DT);
        assert_eq!(core.l_n(), held, "L_n must be held out of contact");
        core.step(&Vector3::zeros(), &Vector3::new(1.0, 0.0, 5.0), 0.0, DT);
        assert!(core.contact());
        assert_eq!(core.l_n(), Matrix3::zeros());
        assert!((core.n_c() + Vector3::new(1.0, 0.0, 5.0).normalize()).norm() < 1e-15);
    }

    /// The integrator against the closed form: with v = 0, L_n = lambda0 e^{-beta t} (I - n n^T)
    /// and tan(theta) = tan(theta0) exp(-gamma_n lambda0 (1 - e^{-beta t}) / beta).
    #[test]
    fn adapt_matches_the_closed_form() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let (t1, _) = plane_axes(&n);
        let theta0 = 30f64.to_radians();
        let lambda0 = 0.2;
        let p = NormalEstimatorParams::default();
        let cfg = NormalEstimatorConfig {
            gamma_n: p.gamma_n,
            beta_n: p.beta_n,
            contact_on: p.contact_on,
            contact_off: p.contact_off,
            debounce: p.debounce,
            force_tau: p.force_tau,
            n_init: n * theta0.cos() + t1 * theta0.sin(),
            slip_speed: p.slip_speed,
        };
        let mut core = NormalEstimator::new(cfg);
        core.l_n = (Matrix3::identity() - n * n.transpose()) * lambda0;
        for k in 1..=3000 {
            core.adapt(&Vector3::zeros(), DT);
            let t = k as f64 * DT;
            let exact = (theta0.tan() * (-p.gamma_n * lambda0 * (1.0 - (-p.beta_n * t).exp()) / p.beta_n).exp()).atan();
            let got = angle_between(&core.n_c(), &n);
            assert!((got - exact).abs() <= 1e-5 * exact, "t={t}: {got} vs {exact}");
            assert!((core.n_c().norm() - 1.0).abs() < 1e-15);
        }
    }

    /// Accuracy under motion: 1 kHz against 20 kHz on the same circle (the difference is
    /// the 1 kHz zero-order hold of v, not the integrator).
    #[test]
    fn one_khz_agrees_with_a_fine_step() {
        let n = Vector3::new(0.0, 0.0, -1.0);
        let n_start = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.5) * n;
        let run = |dt: f64| {
            let p = NormalEstimatorParams::default();
            let mut core = NormalEstimator::new(NormalEstimatorConfig {
                gamma_n: p.gamma_n,
                beta_n: p.beta_n,
                contact_on: p.contact_on,
                contact_off: p.contact_off,
                debounce: 0.0,
                force_tau: 0.0,
                n_init: n_start,
                slip_speed: p.slip_speed,
            });
            core.step(&Vector3::zeros(), &(-PRESS * n_start), 0.0, dt);
            let steps = (1.0 / dt).round() as usize;
            for k in 0..steps {
                // mid-step velocity: a second-order hold for both step sizes
                core.step(&circle_v(&n, 0.1, 1.0, (k as f64 + 0.5) * dt), &(-PRESS * n), 0.0, dt);
            }
            core.n_c()
        };
        let coarse = run(0.001);
        let fine = run(0.00005);
        assert!(angle_between(&coarse, &fine) < 1e-6, "{}", angle_between(&coarse, &fine));
        assert!(deg(angle_between(&fine, &n)) > 0.5, "not a trivial comparison");
    }

    #[test]
    fn contact_hysteresis_and_debounce() {
        let n = Vector3::new(0.0, 0.0, -1.0);
        let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
        // Between the thresholds: never on.
        for _ in 0..100 {
            tick(&mut h, Vector3::zeros(), -0.75 * n, 0.0);
        }
        h.output();
        assert!(!h.bool("contact"));
        // Above `contact_on` for 9 ms (< debounce): still off.
        for _ in 0..9 {
            tick(&mut h, Vector3::zeros(), -1.5 * n, 0.0);
        }
        tick(&mut h, Vector3::zeros(), -0.75 * n, 0.0);
        h.output();
        assert!(!h.bool("contact"));
        // 10 ticks (10 ms) above: on.
        assert_eq!(make_contact(&mut h, -1.5 * n, 0.0), 10);
        // Between thresholds: stays on; below `contact_off` for 5 ms: stays on.
        for _ in 0..50 {
            tick(&mut h, Vector3::zeros(), -0.75 * n, 0.0);
        }
        for _ in 0..5 {
            tick(&mut h, Vector3::zeros(), -0.25 * n, 0.0);
        }
        tick(&mut h, Vector3::zeros(), -0.75 * n, 0.0);
        h.output();
        assert!(h.bool("contact"));
        for _ in 0..10 {
            tick(&mut h, Vector3::zeros(), Vector3::zeros(), 0.0);
        }
        h.output();
        assert!(!h.bool("contact"));
    }

    #[test]
    fn initial_normal_is_the_mean_force_over_the_second_half_of_the_debounce_window() {
        let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
        let noise = [0.4, -0.7, 0.2, 0.9, -0.1, -0.3, 0.6, -0.5, 0.0, -0.5];
        let mut sum = Vector3::zeros();
        for (k, e) in noise.iter().enumerate() {
            let f = Vector3::new(*e, 0.5 * e, 4.0 + 0.1 * k as f64);
            // 10 ticks of 1 ms confirm the contact; the mean starts at the window's middle.
            if k >= 4 {
                sum += f;
            }
            tick(&mut h, Vector3::zeros(), f, 0.0);
        }
        h.output();
        assert!(h.bool("contact"));
        assert!((h.vec3("n_c") + sum.normalize()).norm() < 1e-12);
    }

    /// A tool that slides as it touches, with regularised Coulomb friction (mu = 0.6,
    /// v_eps = 1 cm/s, along -v): its force leans up to atan(0.6) = 31 degrees off the
    /// normal, yet n_c(0) is the normal (the force's component along v taken out), at a
    /// well-defined slide (2 cm/s) and at a slow creep (3 mm/s, w = 0.9 of it taken out).
    /// A tool at rest keeps the force as it is (initial_normal_is_the_mean_force_...).
    #[test]
    fn initial_normal_of_a_sliding_tool_is_the_force_without_its_friction() {
        let n = Vector3::new(0.0, 0.643, -0.766).normalize();
        let (t1, t2) = plane_axes(&n);
        let p = NormalEstimatorParams { debounce: 0.8, ..Default::default() };
        for (speed, dir, bound) in [(0.02, t1, 0.15), (0.003, (t1 - 2.0 * t2).normalize(), 1.2)] {
            let v: Vector3<f64> = speed * dir;
            let mu = 0.6 * speed / (speed * speed + 0.01f64 * 0.01).sqrt();
            let f = -PRESS * n - mu * PRESS * dir;
            let mut h = Harness::with_params::<NormalEstimatorBlock>(p.clone(), DT);
            let mut k = 0;
            while !h.bool("contact") {
                tick(&mut h, v, f, 1.0);
                h.output();
                k += 1;
                assert!(k < 2000, "no contact");
            }
            let raw = deg(angle_between(&(-f).normalize(), &n));
            let err = deg(angle_between(&h.vec3("n_c"), &n));
            eprintln!("sliding at {speed} m/s: the force {raw:.2} deg off the normal, n_c(0) {err:.3} deg");
            assert!(raw > 9.0, "{raw}");
            assert!(err < bound, "n_c(0) {err} deg off at {speed} m/s");
        }
    }

    #[test]
    fn without_friction_keeps_a_static_force_and_the_normal_of_a_sliding_one() {
        let f = Vector3::new(1.0, -2.0, 9.0);
        assert_eq!(without_friction(&f, &Vector3::zeros(), SLIP_SPEED), f);
        assert_eq!(without_friction(&f, &Vector3::new(f64::NAN, 0.0, 0.0), SLIP_SPEED), f);
        // Sliding along x at 100 v_s: 1e-4 of the x component left, the rest untouched.
        let g = without_friction(&f, &Vector3::new(0.1, 0.0, 0.0), SLIP_SPEED);
        assert!((g - Vector3::new(1e-4, -2.0, 9.0)).norm() < 1e-6, "{g}");
    }

    #[test]
    fn outputs_are_consistent() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let mut h = Harness::with_defaults::<NormalEstimatorBlock>(DT);
        h.output();
        assert_eq!(h.vec3("n_c"), Vector3::new(0.0, 0.0, -1.0));
        assert_eq!(h.mat3("R_rel"), Matrix3::identity());
        make_contact(&mut h, -PRESS * n, 0.0);
        let r = h.mat3("R");
        assert!((r.row(2).transpose() - h.vec3("n_c")).norm() < 1e-15);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(DT, ".");
        let bad = [
            ("gamma_n", NormalEstimatorParams { gamma_n: f64::NAN, ..Default::default() }),
            ("beta_n", NormalEstimatorParams { beta_n: 0.0, ..Default::default() }),
            ("contact_off", NormalEstimatorParams { contact_off: 3.0, ..Default::default() }),
            ("debounce", NormalEstimatorParams { debounce: -1.0, ..Default::default() }),
            ("n_init", NormalEstimatorParams { n_init: [0.0; 3], ..Default::default() }),
            ("slip_speed", NormalEstimatorParams { slip_speed: 0.0, ..Default::default() }),
        ];
        for (name, p) in bad {
            let e = NormalEstimatorBlock::build(p, &ctx).err().expect(name);
            assert_eq!(e.param.as_deref(), Some(name));
        }
    }
}

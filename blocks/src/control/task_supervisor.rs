//! `task_supervisor`: the paper's pause mode (Section III: "the task is manually paused by the
//! operator ... the current automation level and all learned information are not forgotten;
//! after contact with the rotated surface is detected, the task is automatically restarted").
//!
//! # State machine
//! - **run** (`mode` 0): `p_ref = p_d`, `v_ref = v_d`, `F_ref = F_d`, `hold = false`; with
//!   `learn_in_contact`, `hold = true` until the tool first touches the surface
//!   (`|F_c'| >= touch_force`, latched; not the debounced `contact`, which a weak demonstration
//!   may set late or, under its `contact_on`, never; `F_c'` is `F_c` low-passed with `touch_tau`, 0.05 s:
//!   the raw `|F_c| >= 1 N` was passed in the air by 0.5 N of F/T noise, 0.5 s into the
//!   approach, and learning started there): the person's
//!   approach to the surface is not part of the demonstration (not in the paper). Learned, a
//!   35 cm approach along y drags the oscillator of that axis to 0 rad/s, eq. (9) then picks it
//!   and the demonstration on a door facing y is never learned (README: deviations).
//! - **lift / paused** (`mode` 1), entered when `pause` is true in run mode: the estimated
//!   normal `n_c` and the tool position `p` of that tick are remembered (`n_h`, `p_0`). The
//!   reference lifts off along `-n_h` by `lift` with a quintic (minimum-jerk) profile
//!   `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`, `tau = (t - t_0) / T`, whose peak speed is `speed`
//!   (`T = 15 lift / (8 speed)`), then holds still:
//!   `p_ref = p_0 - n_h lift s`, `v_ref = -n_h lift s' / T`, `F_ref = 0`, `hold = true`.
//! - **re-approach** (`mode` 2), entered when `pause` turns false: from the reference point
//!   `p_1` at that tick, first move (minimum-jerk, peak speed `speed`, time `T_m`) to
//!   `p_a = p_d - n_h lift`, the point `lift` above the task's reference `p_d` along the held
//!   normal (`p_d` is frozen while `hold`, and already rotated to the surface's pose as far as
//!   it is known), then descend along `n_h` at constant `approach_speed`:
//!   `p_ref = p_a + n_h approach_speed (t - t_1 - T_m)`, `v_ref = n_h approach_speed`,
//!   `F_ref = F_d` (so the tool presses as it touches), `hold = true`, until `contact` is
//!   true. With `slide_speed > 0`, from the tick the tool touches (`|F_c'| >= touch_force`)
//!   the reference also slides along the unit `d = n_h x F_c' / |n_h x F_c'|` (signed toward
//!   `p_d`; the held plane's direction toward `p_d` if `F_c'` is along `n_h`): speed rising
//!   to `slide_speed` over `slide_ramp` (minimum-jerk), falling the same way once
//!   `slide_length` is covered. Pushed along `n_h`, the tool feels a force in the plane of
//!   `n_h` and the touched surface's normal, so `d` lies in both planes: the slide neither
//!   climbs nor descends the surface (no normal force from the held frame's position
//!   control), and the normal estimator's window sees the tool sliding at a well-defined
//!   velocity, its friction along it (which the estimator takes out; a tool at rest would
//!   feel a force anywhere in the friction cone; README: deviations). Then (still `mode`
//!   2, `hold = true`) the reference blends from the contact point onto `p_d` over
//!   `engage_time` (minimum-jerk): the new normal estimate has just rotated `p_d`, and a
//!   jump would read as a large tracking error; then back to run (`hold = false`).
//!   Descending onto `p_d` rather than where the tool was lifted puts the tool where the task
//!   resumes: after a rotation of the surface about `p_t`, `p_d` rotated lies on the new plane.
//!   If `pause` turns true again while re-approaching, a new lift starts from the current
//!   reference, along the same `n_h`.
//!
//! - **safe stop** (`mode` 3), latched until the run ends: the tool lifts off along the held
//!   normal by `lift` with the minimum-jerk profile of the pause and stays there,
//!   `F_ref = 0`, `hold = true` (kappa and learning frozen). Entered when
//!   - a re-approach finds no contact within `approach_timeout` of the resume (the surface is
//!     gone or out of reach: without it the tool pressed on downwards for ever), or
//!   - in run mode, after contact was made once, `contact` stays false for longer than
//!     `contact_timeout` (0: never), e.g. a dead F/T sensor or a vanished surface
//!     (issue #11); the normal then held is the last valid one seen in contact.
//!
//! Transitions take effect in the tick whose inputs trigger them (all inputs are
//! feedthrough); the state is committed in the update phase. A non-finite or zero `n_c` at the
//! pause is replaced by the last valid one seen in run mode (initially `(0, 0, -1)`).
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | meaning |
//! |---|---|---|---|---|---|
//! | `pause` | in | `bool` | | yes | the operator's pause request |
//! | `contact` | in | `bool` | | yes | contact detected (normal estimator) |
//! | `p` | in | `vec3` | m | yes | tool tip position |
//! | `n_c` | in | `vec3` | 1 | yes | estimated inward surface normal |
//! | `p_d` | in | `vec3` | m | yes | learned (rotated) reference position |
//! | `v_d` | in | `vec3` | m/s | yes | learned (rotated) reference velocity |
//! | `F_d` | in | `vec3` | N | yes | learned (rotated) desired force |
//! | `F_c` | in | `vec3` | N | yes | measured contact force (its low-pass' first touch ends the hold of `learn_in_contact`) |
//! | `p_ref` | out | `vec3` | m | | position reference for the controller |
//! | `v_ref` | out | `vec3` | m/s | | velocity reference |
//! | `F_ref` | out | `vec3` | N | | force reference |
//! | `hold` | out | `bool` | | | true while lifting, paused or re-approaching |
//! | `mode` | out | `f64` | | | 0 run, 1 lifting/paused, 2 re-approaching, 3 safe stop |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `lift` | 0.05 | m | lift-off distance along `-n_c` (> 0) |
//! | `speed` | 0.05 | m/s | peak lift speed (> 0) |
//! | `approach_speed` | 0.02 | m/s | re-approach speed along `n_c` (> 0) |
//! | `engage_time` | 1 | s | blend onto `p_d` after contact (> 0) |
//! | `approach_force` | 0 | N | least force along the normal while re-approaching (>= 0) |
//! | `approach_timeout` | 30 | s | a re-approach without contact for this long ends in the safe stop (> 0) |
//! | `contact_timeout` | 0 | s | contact lost in run mode for longer than this: safe stop (0: never) |
//! | `learn_in_contact` | false | | `hold` stays true in run mode until the first touch |
//! | `touch_force` | 1 | N | `|F_c'|` of the first touch |
//! | `touch_tau` | 0.05 | s | time constant of the low-pass `F_c'` (0: the raw `F_c`) |
//! | `slide_speed` | 0 | m/s | slide of a touching re-approach along the level line (0: none) |
//! | `slide_length` | 0.03 | m | longest slide |
//! | `slide_ramp` | 0.1 | s | rise and fall time of the slide's speed (> 0) |

use crate::math::lowpass;
use nalgebra::Vector3;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Mode of the supervisor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Running the learned task.
    Run,
    /// Lifting off (from `p0` at `t0`) and then paused.
    Lift {
        /// Start time (s).
        t0: f64,
        /// Start point (m).
        p0: Vector3<f64>,
    },
    /// Moving back along the held normal (from `p1` at `t1`).
    Approach {
        /// Start time (s).
        t1: f64,
        /// Start point (m).
        p1: Vector3<f64>,
        /// Since the first touch: its time (s) and the direction of the slide (unit, in the
        /// held plane).
        slide: Option<(f64, Vector3<f64>)>,
    },
    /// In contact again: blending (from `p2` at `t2`) onto the task's reference, which the
    /// new normal estimate has just rotated to the surface's pose.
    Engage {
        /// Start time (s).
        t2: f64,
        /// Start point (m).
        p2: Vector3<f64>,
    },
    /// Safe stop (latched): lifting off (from `p0` at `t0`) and then holding still.
    Safe {
        /// Start time (s).
        t0: f64,
        /// Start point (m).
        p0: Vector3<f64>,
    },
}

impl Mode {
    /// The `mode` output: 0 run, 1 lifting/paused, 2 re-approaching, 3 safe stop.
    pub fn code(&self) -> f64 {
        match self {
            Mode::Run => 0.0,
            Mode::Lift { .. } => 1.0,
            Mode::Approach { .. } | Mode::Engage { .. } => 2.0,
            Mode::Safe { .. } => 3.0,
        }
    }
}

/// Inputs of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorInputs {
    /// Operator's pause request.
    pub pause: bool,
    /// Contact detected.
    pub contact: bool,
    /// Tool tip (m).
    pub p: Vector3<f64>,
    /// Estimated inward normal.
    pub n_c: Vector3<f64>,
    /// Task references.
    pub p_d: Vector3<f64>,
    /// Task reference velocity (m/s).
    pub v_d: Vector3<f64>,
    /// Task desired force (N).
    pub f_d: Vector3<f64>,
    /// Measured contact force (N).
    pub f_c: Vector3<f64>,
}

/// Outputs of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct References {
    /// Position reference (m).
    pub p_ref: Vector3<f64>,
    /// Velocity reference (m/s).
    pub v_ref: Vector3<f64>,
    /// Force reference (N).
    pub f_ref: Vector3<f64>,
    /// Learning frozen.
    pub hold: bool,
    /// Mode after this tick's transition.
    pub mode: Mode,
}

/// The pure core: the pause state machine.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSupervisor {
    /// Lift distance (m).
    pub lift: f64,
    /// Peak lift speed (m/s).
    pub speed: f64,
    /// Re-approach speed (m/s).
    pub approach_speed: f64,
    /// Duration of the blend onto the task's reference after contact (s).
    pub engage_time: f64,
    /// Smallest force along the held normal while re-approaching (N; 0: the learned force).
    pub approach_force: f64,
    /// A re-approach without contact for this long ends in the safe stop (s).
    pub approach_timeout: f64,
    /// Contact lost in run mode for longer than this ends in the safe stop (s; 0: never).
    pub contact_timeout: f64,
    /// Learning and kappa held in run mode until the first touch.
    pub learn_in_contact: bool,
    /// `|F_c'|` of the first touch (N).
    pub touch_force: f64,
    /// Speed of the slide along the surface after a re-approach touches (m/s; 0: none).
    pub slide_speed: f64,
    /// Distance of that slide (m).
    pub slide_length: f64,
    /// Time the slide's speed takes to rise and to fall (s).
    pub slide_ramp: f64,
    /// Weight of this tick's `F_c` in the low-passed `F_c'` (`1 - exp(-dt / touch_tau)`; 1: raw).
    pub touch_alpha: f64,
    /// The low-passed contact force `F_c'` up to the previous tick (N).
    pub f_touch: Vector3<f64>,
    /// The tool has touched the surface once.
    pub touched: bool,
    /// Current mode.
    pub mode: Mode,
    /// Since when contact has been lost in run mode (s), after contact was made once.
    pub lost_since: Option<f64>,
    /// Contact was made in run mode (the contact watchdog is armed).
    pub armed: bool,
    /// Normal held since the pause (unit).
    pub n_held: Vector3<f64>,
    /// Last valid `n_c` seen.
    n_last: Vector3<f64>,
}

/// Minimum-jerk profile and its derivative on [0, 1].
fn quintic(tau: f64) -> (f64, f64) {
    let x = tau.clamp(0.0, 1.0);
    let s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    let ds = if (0.0..1.0).contains(&tau) { 30.0 * x * x * (1.0 - x) * (1.0 - x) } else { 0.0 };
    (s, ds)
}

impl TaskSupervisor {
    /// A supervisor in run mode.
    pub fn new(lift: f64, speed: f64, approach_speed: f64) -> Self {
        let n = Vector3::new(0.0, 0.0, -1.0);
        Self {
            lift,
            speed,
            approach_speed,
            engage_time: 1.0,
            approach_force: 0.0,
            approach_timeout: 30.0,
            contact_timeout: 0.0,
            learn_in_contact: false,
            touch_force: 1.0,
            slide_speed: 0.0,
            slide_length: 0.03,
            slide_ramp: 0.1,
            touch_alpha: 1.0,
            f_touch: Vector3::zeros(),
            touched: false,
            mode: Mode::Run,
            lost_since: None,
            armed: false,
            n_held: n,
            n_last: n,
        }
    }

    /// Duration of the lift (s).
    pub fn lift_time(&self) -> f64 {
        15.0 * self.lift / (8.0 * self.speed)
    }

    fn valid_normal(&self, n: &Vector3<f64>) -> Vector3<f64> {
        let norm = n.norm();
        if norm.is_finite() && norm > 1e-9 {
            n / norm
        } else {
            self.n_last
        }
    }

    /// Reference point and velocity of mode `m` at time `t` (not for run mode); `p_d` is the
    /// task's reference, onto which a re-approach descends.
    fn motion(&self, m: &Mode, n: &Vector3<f64>, t: f64, p_d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        match *m {
            Mode::Lift { t0, p0 } | Mode::Safe { t0, p0 } => {
                let big_t = self.lift_time();
                let (s, ds) = quintic((t - t0) / big_t);
                (p0 - n * (self.lift * s), -n * (self.lift * ds / big_t))
            }
            Mode::Approach { t1, p1, slide } => {
                let above = p_d - n * self.lift;
                let d = (above - p1).norm();
                let t_move = 15.0 * d / (8.0 * self.speed);
                let (p, v) = if t - t1 < t_move {
                    let (s, ds) = quintic((t - t1) / t_move);
                    (p1 + (above - p1) * s, (above - p1) * (ds / t_move))
                } else {
                    (above + n * (self.approach_speed * (t - t1 - t_move)), n * self.approach_speed)
                };
                match slide {
                    Some((ts, dir)) => {
                        let (x, dx) = self.slide_profile(t - ts);
                        (p + dir * x, v + dir * dx)
                    }
                    None => (p, v),
                }
            }
            Mode::Engage { t2, p2 } => {
                let (s, ds) = quintic((t - t2) / self.engage_time);
                (p2 + (p_d - p2) * s, (p_d - p2) * (ds / self.engage_time))
            }
            Mode::Run => (Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// The slide after the first touch of a re-approach, `tau` (s) after it: its distance
    /// (m) and speed (m/s). The speed rises to `slide_speed` over `slide_ramp` (minimum-jerk),
    /// holds, and falls back to 0 (the same ramp) once `slide_length` is covered.
    fn slide_profile(&self, tau: f64) -> (f64, f64) {
        if self.slide_speed <= 0.0 {
            return (0.0, 0.0);
        }
        let (v, tr) = (self.slide_speed, self.slide_ramp);
        // The ramp up: distance and speed of a speed rising as quintic(tau / tr).
        let up = |tau: f64| -> (f64, f64) {
            if tau <= 0.0 {
                return (0.0, 0.0);
            }
            let x = tau / tr;
            if x >= 1.0 {
                return (v * tr * (x - 0.5), v);
            }
            let (s, _) = quintic(x);
            (v * tr * x * x * x * x * (2.5 - 3.0 * x + x * x), v * s)
        };
        // Down again after the cruise: the same ramp, subtracted.
        let cruise = self.slide_length / v;
        let (a, da) = up(tau);
        let (b, db) = up(tau - cruise);
        (a - b, da - db)
    }

    /// The direction of the slide of a re-approach that touches with the force `f` (N): the
    /// surface's level line `n_h x f`, the direction in both the held plane and the touched
    /// one (the force lies in the plane of the two normals while the tool is pushed along
    /// `n_h`), so that sliding along it neither climbs nor descends the surface; signed
    /// toward `p_d`. A force along `n_h` (a surface not rotated) has no level line: then
    /// the held plane's direction toward `p_d`, or its first axis.
    fn slide_direction(
        &self,
        n: &Vector3<f64>,
        f: &Vector3<f64>,
        p: &Vector3<f64>,
        p_d: &Vector3<f64>,
    ) -> Vector3<f64> {
        let to_pd = p_d - p;
        let level = n.cross(f);
        let fm = f.norm();
        let mut dir = if fm > 0.0 && level.norm() > 0.02 * fm {
            level.normalize()
        } else {
            let flat = to_pd - n * n.dot(&to_pd);
            if flat.norm() > 1e-6 {
                flat.normalize()
            } else {
                let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
                (a - n * n.dot(&a)).normalize()
            }
        };
        if dir.dot(&to_pd) < 0.0 {
            dir = -dir;
        }
        dir
    }

    /// The transition triggered by this tick's inputs and the references after it, without
    /// changing the state; returns the new held normal too.
    pub fn evaluate(&self, t: f64, u: &SupervisorInputs) -> (References, Vector3<f64>) {
        let mut n = self.n_held;
        let mode = match self.mode {
            Mode::Run if u.pause => {
                n = self.valid_normal(&u.n_c);
                Mode::Lift { t0: t, p0: u.p }
            }
            Mode::Run if self.contact_lost_too_long(t, u.contact) => {
                n = self.n_last;
                Mode::Safe { t0: t, p0: u.p }
            }
            Mode::Approach { t1, .. } if !u.contact && t - t1 > self.approach_timeout => {
                Mode::Safe { t0: t, p0: self.motion(&self.mode, &n, t, &u.p_d).0 }
            }
            Mode::Lift { .. } if !u.pause => {
                Mode::Approach { t1: t, p1: self.motion(&self.mode, &n, t, &u.p_d).0, slide: None }
            }
            Mode::Approach { .. } if u.pause => Mode::Lift { t0: t, p0: self.motion(&self.mode, &n, t, &u.p_d).0 },
            Mode::Approach { .. } if u.contact => Mode::Engage { t2: t, p2: u.p },
            Mode::Approach { t1, p1, slide: None } if self.slide_speed > 0.0 && self.touches(u) => {
                let f = self.touch_force_filtered(u);
                Mode::Approach { t1, p1, slide: Some((t, self.slide_direction(&n, &f, &u.p, &u.p_d))) }
            }
            Mode::Engage { .. } if u.pause => Mode::Lift { t0: t, p0: u.p },
            Mode::Engage { t2, .. } if t - t2 >= self.engage_time => Mode::Run,
            m => m,
        };
        let refs = match mode {
            Mode::Run => {
                let hold = self.learn_in_contact && !self.touched && !self.touches(u);
                References { p_ref: u.p_d, v_ref: u.v_d, f_ref: u.f_d, hold, mode }
            }
            _ => {
                let (p_ref, v_ref) = self.motion(&mode, &n, t, &u.p_d);
                // Lifting: no force. Re-approaching and engaging: the learned force, so the
                // tool presses as soon as it touches instead of bouncing off.
                // Re-approaching, the force along the held normal is at least `approach_force`: a
                // learned force under the contact detector's threshold (a 2 N figure-8) never
                // made contact, and the tool pressed on for 36 s (issue #9, class 1).
                let f_ref = match mode {
                    Mode::Lift { .. } | Mode::Safe { .. } => Vector3::zeros(),
                    Mode::Approach { .. } => u.f_d + n * (self.approach_force - u.f_d.dot(&n)).max(0.0),
                    _ => u.f_d,
                };
                References { p_ref, v_ref, f_ref, hold: true, mode }
            }
        };
        (refs, n)
    }

    /// In run mode, after contact was made once: contact has been lost at `t` (it is off now)
    /// for longer than `contact_timeout` (never with `contact_timeout` 0).
    fn contact_lost_too_long(&self, t: f64, contact: bool) -> bool {
        self.contact_timeout > 0.0 && !contact && self.lost_since.is_some_and(|t0| t - t0 > self.contact_timeout)
    }

    /// `F_c'` with this tick's `F_c` (a first-order low-pass; a non-finite `F_c` is skipped).
    fn touch_force_filtered(&self, u: &SupervisorInputs) -> Vector3<f64> {
        if u.f_c.iter().all(|v| v.is_finite()) {
            lowpass::step(self.f_touch, u.f_c, self.touch_alpha)
        } else {
            self.f_touch
        }
    }

    /// The tool touches the surface: `|F_c'| >= touch_force`.
    fn touches(&self, u: &SupervisorInputs) -> bool {
        self.touch_force_filtered(u).norm() >= self.touch_force
    }

    /// Commits the transition of this tick.
    pub fn update(&mut self, t: f64, u: &SupervisorInputs) {
        self.touched |= self.touches(u);
        let (refs, n) = self.evaluate(t, u);
        self.f_touch = self.touch_force_filtered(u);
        self.mode = refs.mode;
        self.n_held = n;
        if self.mode == Mode::Run {
            if u.contact {
                self.armed = true;
                self.lost_since = None;
                self.n_last = self.valid_normal(&u.n_c);
            } else if self.armed && self.lost_since.is_none() {
                self.lost_since = Some(t);
            }
            if !self.armed {
                self.n_last = self.valid_normal(&u.n_c);
            }
        } else {
            self.lost_since = None;
        }
    }
}

params! {
    /// Parameters of [`TaskSupervisorBlock`].
    pub struct TaskSupervisorParams {
        /// Lift-off distance along -n_c when paused.
        lift: f64 = 0.05, "m";
        /// Peak speed of the (minimum-jerk) lift.
        speed: f64 = 0.05, "m/s";
        /// Speed of the re-approach along n_c after the pause.
        approach_speed: f64 = 0.02, "m/s";
        /// After contact, the reference blends onto the task's (rotated) reference over this
        /// time, with learning and kappa still held.
        engage_time: f64 = 1.0, "s";
        /// Smallest force along the normal while re-approaching (0: the learned force alone);
        /// above the normal estimator's `contact_on`, so a weak learned force still makes contact.
        approach_force: f64 = 0.0, "N";
        /// A re-approach that finds no contact for this long after the resume ends in the safe
        /// stop (mode 3: lifted off, still, no force) instead of pressing on for ever.
        approach_timeout: f64 = 30.0, "s";
        /// In run mode, after contact was made once, contact lost for longer than this ends in
        /// the safe stop (0: never).
        contact_timeout: f64 = 0.0, "s";
        /// Hold learning and kappa in run mode until contact is seen for the first time (the
        /// approach to the surface is not demonstrated).
        learn_in_contact: bool = false, "";
        /// `|F_c'|` at which the tool first touches the surface (ends the hold of `learn_in_contact`).
        touch_force: f64 = 1.0, "N";
        /// Time constant of the low-pass `F_c'` the first touch sees (0: the raw `F_c`): F/T noise
        /// of 0.5 N passed the raw `|F_c| >= 1 N` in the air.
        touch_tau: f64 = 0.05, "s";
        /// Once a re-approach touches (`|F_c'| >= touch_force`), the tool slides along the
        /// surface's level line at this speed until contact is confirmed (0: no slide), so
        /// that the normal estimator's window sees friction along a well-defined velocity.
        slide_speed: f64 = 0.0, "m/s";
        /// Longest slide (then it stops).
        slide_length: f64 = 0.03, "m";
        /// Rise and fall time of the slide's speed (minimum-jerk).
        slide_ramp: f64 = 0.1, "s";
    }
}

/// `task_supervisor` block (ports in the module docs).
pub struct TaskSupervisorBlock {
    core: TaskSupervisor,
}

impl BlockKind for TaskSupervisorBlock {
    const KIND: &'static str = "task_supervisor";
    const SUMMARY: &'static str =
        "pause mode: lift off along -n_c, hold, re-approach until contact; safe stop on timeouts";
    type Params = TaskSupervisorParams;

    fn build(p: TaskSupervisorParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("lift", p.lift)?;
        check::positive("speed", p.speed)?;
        check::positive("approach_speed", p.approach_speed)?;
        let mut core = TaskSupervisor::new(p.lift, p.speed, p.approach_speed);
        core.engage_time = check::positive("engage_time", p.engage_time)?;
        core.approach_force = check::non_negative("approach_force", p.approach_force)?;
        core.approach_timeout = check::positive("approach_timeout", p.approach_timeout)?;
        core.contact_timeout = check::non_negative("contact_timeout", p.contact_timeout)?;
        core.learn_in_contact = p.learn_in_contact;
        core.touch_force = check::non_negative("touch_force", p.touch_force)?;
        core.slide_speed = check::non_negative("slide_speed", p.slide_speed)?;
        core.slide_length = check::non_negative("slide_length", p.slide_length)?;
        core.slide_ramp = check::positive("slide_ramp", p.slide_ramp)?;
        let tau = check::non_negative("touch_tau", p.touch_tau)?;
        core.touch_alpha = if tau > 0.0 { lowpass::weight(_ctx.dt, tau) } else { 1.0 };
        Ok(Self { core })
    }
}

const PAUSE: usize = 0;
const CONTACT: usize = 1;
const P: usize = 2;
const N_C: usize = 3;
const P_D: usize = 4;
const V_D: usize = 5;
const F_D: usize = 6;
const F_C: usize = 7;

const P_REF: usize = 0;
const V_REF: usize = 1;
const F_REF: usize = 2;
const HOLD: usize = 3;
const MODE: usize = 4;

fn read(u: &Inputs) -> SupervisorInputs {
    SupervisorInputs {
        pause: u.bool(PAUSE),
        contact: u.bool(CONTACT),
        p: u.vec3(P),
        n_c: u.vec3(N_C),
        p_d: u.vec3(P_D),
        v_d: u.vec3(V_D),
        f_d: u.vec3(F_D),
        f_c: u.vec3(F_C),
    }
}

impl Block for TaskSupervisorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::feedthrough("pause", PortType::Bool, "", "operator's pause request"),
            InputPort::feedthrough("contact", PortType::Bool, "", "contact detected"),
            InputPort::feedthrough("p", PortType::Vec3, "m", "tool tip position"),
            InputPort::feedthrough("n_c", PortType::Vec3, "1", "estimated inward surface normal"),
            InputPort::feedthrough("p_d", PortType::Vec3, "m", "task reference position"),
            InputPort::feedthrough("v_d", PortType::Vec3, "m/s", "task reference velocity"),
            InputPort::feedthrough("F_d", PortType::Vec3, "N", "task desired force"),
            InputPort::feedthrough("F_c", PortType::Vec3, "N", "measured contact force"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("p_ref", PortType::Vec3, "m", "position reference"),
            OutputPort::new("v_ref", PortType::Vec3, "m/s", "velocity reference"),
            OutputPort::new("F_ref", PortType::Vec3, "N", "force reference"),
            OutputPort::new("hold", PortType::Bool, "", "learning and kappa frozen"),
            OutputPort::new("mode", PortType::F64, "", "0 run, 1 lifting/paused, 2 re-approaching, 3 safe stop"),
        ]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let (r, _) = self.core.evaluate(tick.t, &read(u));
        y.set_vec3(P_REF, &r.p_ref);
        y.set_vec3(V_REF, &r.v_ref);
        y.set_vec3(F_REF, &r.f_ref);
        y.set_bool(HOLD, r.hold);
        y.set_f64(MODE, r.mode.code());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.update(tick.t, &read(u));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    const DT: f64 = 0.001;

    fn harness() -> Harness {
        let mut h = Harness::with_defaults::<TaskSupervisorBlock>(DT);
        h.set_vec3("n_c", n())
            .set_vec3("p", Vector3::new(0.5, 0.0, 0.1))
            .set_vec3("p_d", Vector3::new(0.51, 0.02, 0.1))
            .set_vec3("v_d", Vector3::new(0.1, -0.2, 0.0))
            .set_vec3("F_d", Vector3::new(0.0, 0.0, -10.0))
            .set_bool("contact", true);
        h
    }

    /// A tilted inward normal.
    fn n() -> Vector3<f64> {
        Vector3::new(0.0, 0.6, -0.8)
    }

    #[test]
    fn run_mode_passes_the_task_through() {
        let mut h = harness();
        h.run(5);
        assert_eq!(h.vec3("p_ref"), Vector3::new(0.51, 0.02, 0.1));
        assert_eq!(h.vec3("v_ref"), Vector3::new(0.1, -0.2, 0.0));
        assert_eq!(h.vec3("F_ref"), Vector3::new(0.0, 0.0, -10.0));
        assert!(!h.bool("hold"));
        assert_eq!(h.f64("mode"), 0.0);
    }

    #[test]
    fn learn_in_contact_holds_until_the_first_contact_only() {
        let params = TaskSupervisorParams { learn_in_contact: true, ..TaskSupervisorParams::default() };
        let mut h = Harness::with_params::<TaskSupervisorBlock>(params, DT);
        h.set_vec3("n_c", n()).set_vec3("p_d", Vector3::new(0.5, 0.0, 0.1)).set_bool("contact", false);
        h.set_vec3("F_c", Vector3::new(0.0, 0.0, 0.9)).run(100);
        assert!(h.bool("hold"), "approaching: held");
        assert_eq!(h.f64("mode"), 0.0);
        assert_eq!(h.vec3("p_ref"), Vector3::new(0.5, 0.0, 0.1));
        // Sensor noise in the air (spikes of 1.5 N, above touch_force, around zero): still held.
        for k in 0..500 {
            let s = if (k * 7919) % 13 < 6 { 1.5 } else { -1.5 };
            h.set_vec3("F_c", Vector3::new(0.3 * s, -0.2 * s, s)).tick();
            assert!(h.bool("hold"), "noise released the hold at tick {k}");
        }
        h.set_vec3("F_c", Vector3::zeros()).run(200);
        assert!(h.bool("hold"));
        // A 2 N touch, before (and without) the debounced contact: released as soon as the
        // low-passed force reaches 1 N (tau ln 2 = 35 ms), long before the 0.8 s debounce.
        let mut released = None;
        for k in 0..200 {
            h.set_vec3("F_c", Vector3::new(0.0, 0.0, 2.0)).tick();
            if !h.bool("hold") {
                released = Some(k);
                break;
            }
        }
        let k = released.expect("a 2 N touch releases the hold");
        assert!((30..=40).contains(&k), "released {k} ticks after the touch");
        h.set_vec3("F_c", Vector3::zeros()).run(100);
        assert!(!h.bool("hold"), "a later loss of contact does not hold again");
        // Without the option, never held in run mode.
        let mut h = Harness::with_defaults::<TaskSupervisorBlock>(DT);
        h.set_vec3("n_c", n()).set_bool("contact", false).run(10);
        assert!(!h.bool("hold"));
    }

    #[test]
    fn pause_lifts_smoothly_along_minus_n_then_holds() {
        let mut h = harness();
        h.run(10);
        let p0 = Vector3::new(0.5, 0.0, 0.1);
        h.set_bool("pause", true).tick();
        // The pause acts in the same tick: lift starts at the tool position, at rest.
        assert_eq!(h.f64("mode"), 1.0);
        assert!(h.bool("hold"));
        assert_eq!(h.vec3("F_ref"), Vector3::zeros());
        assert!((h.vec3("p_ref") - p0).norm() < 1e-15);
        assert!(h.vec3("v_ref").norm() < 1e-12);
        // The estimated normal changes during the pause: the held one is used.
        h.set_vec3("n_c", Vector3::new(1.0, 0.0, 0.0)).set_bool("contact", false);
        let big_t = 15.0 * 0.05 / (8.0 * 0.05);
        let mut vmax: f64 = 0.0;
        let mut prev = p0;
        let steps = (big_t / DT).round() as usize;
        for k in 1..=steps + 500 {
            h.tick();
            let p_ref = h.vec3("p_ref");
            let v_ref = h.vec3("v_ref");
            // Along -n only.
            let d = p_ref - p0;
            assert!((d + n() * (-d.dot(&n()))).norm() < 1e-12, "off-axis at tick {k}");
            // Quintic profile, analytic.
            let tau = (k as f64 * DT / big_t).min(1.0);
            let s = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
            assert!((p_ref - (p0 - n() * 0.05 * s)).norm() < 1e-12);
            // Velocity consistent with the position (finite difference).
            let fd = (p_ref - prev) / DT;
            assert!((fd - v_ref).norm() < 1e-3, "tick {k}: {fd} vs {v_ref}");
            prev = p_ref;
            vmax = vmax.max(v_ref.norm());
            assert_eq!(h.f64("mode"), 1.0);
            assert!(h.bool("hold"));
        }
        assert!((vmax - 0.05).abs() < 1e-6, "peak speed {vmax}");
        // Held still at the lift point.
        assert!((h.vec3("p_ref") - (p0 - n() * 0.05)).norm() < 1e-12);
        assert_eq!(h.vec3("v_ref"), Vector3::zeros());
    }

    #[test]
    fn resume_reapproaches_along_held_normal_until_contact() {
        let mut h = harness();
        let p0 = Vector3::new(0.5, 0.0, 0.1);
        h.set_bool("pause", true).tick();
        h.set_bool("contact", false).set_vec3("n_c", Vector3::new(1.0, 0.0, 0.0));
        h.run(3000); // lift done (1.875 s) and held
        let lifted = p0 - n() * 0.05;
        h.set_bool("pause", false).tick();
        assert_eq!(h.f64("mode"), 2.0);
        assert!(h.bool("hold"));
        assert!((h.vec3("p_ref") - lifted).norm() < 1e-12);
        // First to the point `lift` above the task reference p_d, by a minimum-jerk move...
        let above = Vector3::new(0.51, 0.02, 0.1) - n() * 0.05;
        let t_move = 15.0 * (above - lifted).norm() / (8.0 * 0.05);
        let k_move = (t_move / DT).ceil() as usize;
        h.run(k_move - 1);
        let mid = h.vec3("p_ref");
        assert!((mid - above).norm() < 1e-6, "{mid} vs {above}");
        // ...then down along the held normal at approach_speed.
        h.run(1000);
        let elapsed = (k_move + 999) as f64 * DT - t_move;
        assert!((h.vec3("p_ref") - (above + n() * 0.02 * elapsed)).norm() < 1e-9);
        assert!((h.vec3("v_ref") - n() * 0.02).norm() < 1e-12);
        // Re-approaching, the tool is ready to press with the learned force.
        assert_eq!(h.vec3("F_ref"), Vector3::new(0.0, 0.0, -10.0));
        assert_eq!(h.f64("mode"), 2.0);
        // Contact: the reference starts from the contact point (the tip, p) and blends onto
        // p_d over engage_time (1 s), still holding; then run mode.
        let touch = Vector3::new(0.5, 0.0, 0.1);
        h.set_bool("contact", true).tick();
        assert_eq!((h.f64("mode"), h.bool("hold")), (2.0, true));
        assert!((h.vec3("p_ref") - touch).norm() < 1e-12);
        h.run(500);
        let halfway = touch + (Vector3::new(0.51, 0.02, 0.1) - touch) * 0.5; // s(1/2) = 1/2
        assert!((h.vec3("p_ref") - halfway).norm() < 1e-12, "{}", h.vec3("p_ref"));
        h.run(500);
        assert_eq!(h.f64("mode"), 0.0);
        assert!(!h.bool("hold"));
        assert_eq!(h.vec3("p_ref"), Vector3::new(0.51, 0.02, 0.1));
        assert_eq!(h.vec3("F_ref"), Vector3::new(0.0, 0.0, -10.0));
    }

    /// With `slide_speed`, a re-approach that touches slides along the surface's level line
    /// `n_h x F_c'` (in the held plane, across the force, toward p_d) at `slide_speed` after
    /// a `slide_ramp` rise, for `slide_length`; without a touch it descends as without.
    #[test]
    fn a_touching_reapproach_slides_along_the_level_line() {
        let params = TaskSupervisorParams { slide_speed: 0.02, ..TaskSupervisorParams::default() };
        let mut slid = Harness::with_params::<TaskSupervisorBlock>(params, DT);
        let mut plain = harness();
        let p_d = Vector3::new(0.51, 0.02, 0.1);
        for h in [&mut slid, &mut plain] {
            h.set_vec3("n_c", n())
                .set_vec3("p", Vector3::new(0.5, 0.0, 0.1))
                .set_vec3("p_d", p_d)
                .set_vec3("v_d", Vector3::new(0.1, -0.2, 0.0))
                .set_vec3("F_d", Vector3::new(0.0, 0.0, -10.0))
                .set_bool("contact", true);
            h.set_bool("pause", true).tick();
            h.set_bool("contact", false).run(3000);
            h.set_bool("pause", false).run(2000);
        }
        assert_eq!(slid.vec3("p_ref"), plain.vec3("p_ref"), "no touch, no slide");
        // The touch: the surface turned 40 degrees about an axis across n_h, so the force
        // leans away from n_h (and has no component along the level line).
        let axis = n().cross(&Vector3::x()).normalize();
        let turned = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.7) * n();
        let f = -8.0 * turned;
        let level = n().cross(&f).normalize();
        let sign = if level.dot(&(p_d - Vector3::new(0.5, 0.0, 0.1))) >= 0.0 { 1.0 } else { -1.0 };
        let offset = |a: &Harness, b: &Harness| a.vec3("p_ref") - b.vec3("p_ref");
        let mut touched_at = None;
        for k in 0..3000 {
            for h in [&mut slid, &mut plain] {
                h.set_vec3("F_c", f).tick();
            }
            let d = offset(&slid, &plain);
            if touched_at.is_none() && d.norm() > 0.0 {
                touched_at = Some(k);
            }
            assert_eq!(slid.f64("mode"), 2.0);
            // Along the level line only: in the held plane, across the force.
            assert!(d.dot(&n()).abs() < 1e-12 && d.dot(&f).abs() < 1e-12, "tick {k}: {d}");
            assert!(d.dot(&level) * sign >= 0.0, "toward p_d");
        }
        // The touch is the low-passed |F_c| reaching 1 N: tau ln(8 / 7) = 6.7 ms.
        let k0 = touched_at.expect("no slide");
        assert!((5..=9).contains(&k0), "touched after {k0} ticks");
        // Stopped after 0.03 m; at full speed in between.
        let d = offset(&slid, &plain);
        assert!((d.norm() - 0.03).abs() < 1e-12, "slid {} m", d.norm());
        assert!((slid.vec3("v_ref") - plain.vec3("v_ref")).norm() < 1e-12);
        // Contact: the engage starts from the tip, as without the slide.
        slid.set_bool("contact", true).set_vec3("p", Vector3::new(0.49, 0.01, 0.1)).tick();
        assert_eq!(slid.vec3("p_ref"), Vector3::new(0.49, 0.01, 0.1));
    }

    /// The slide's speed profile: a minimum-jerk rise over `slide_ramp` to `slide_speed`, a
    /// cruise and the same fall, covering `slide_length`; distance the integral of speed.
    #[test]
    fn slide_profile_rises_cruises_and_stops_at_its_length() {
        let mut core = TaskSupervisor::new(0.1, 0.05, 0.02);
        core.slide_speed = 0.02;
        let (mut x, mut prev_v) = (0.0, 0.0);
        for k in 0..3000 {
            let tau = k as f64 * DT;
            let (d, v) = core.slide_profile(tau + DT);
            x += 0.5 * (prev_v + v) * DT;
            prev_v = v;
            assert!((d - x).abs() < 1e-7, "tau {tau}: {d} vs {x}");
            assert!((0.0..=0.02 + 1e-15).contains(&v));
        }
        let (d, v) = core.slide_profile(0.5);
        assert!((d - 0.02 * (0.5 - 0.05)).abs() < 1e-15 && v == 0.02, "{d} {v}");
        let (d, v) = core.slide_profile(10.0);
        assert!((d - 0.03).abs() < 1e-15 && v == 0.0, "{d} {v}");
        assert_eq!(core.slide_profile(-1.0), (0.0, 0.0));
    }

    #[test]
    fn resume_during_lift_and_repause_during_approach() {
        let mut h = harness();
        let p0 = Vector3::new(0.5, 0.0, 0.1);
        h.set_bool("pause", true).tick();
        h.set_bool("contact", false);
        h.run(499);
        // Resume halfway through the lift (t - t0 = 0.5 s of 1.875 s): approach from there.
        let tau: f64 = 0.5 / 1.875;
        let s = 10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5);
        let here = p0 - n() * 0.05 * s;
        h.set_bool("pause", false).tick();
        assert_eq!(h.f64("mode"), 2.0);
        assert!((h.vec3("p_ref") - here).norm() < 1e-12);
        h.run(99);
        // 0.1 s into the minimum-jerk move toward the point above p_d.
        let above = Vector3::new(0.51, 0.02, 0.1) - n() * 0.05;
        let t_move = 15.0 * (above - here).norm() / (8.0 * 0.05);
        let x: f64 = 0.1 / t_move;
        let there = here + (above - here) * (10.0 * x.powi(3) - 15.0 * x.powi(4) + 6.0 * x.powi(5));
        // Pause again: a new lift from the current reference.
        h.set_bool("pause", true).tick();
        assert_eq!(h.f64("mode"), 1.0);
        assert!((h.vec3("p_ref") - there).norm() < 1e-12);
        h.run(2000);
        assert!((h.vec3("p_ref") - (there - n() * 0.05)).norm() < 1e-12);
    }

    /// A resume whose re-approach finds no surface: after `approach_timeout` the tool lifts
    /// off again by `lift` and stays there (mode 3, no force, learning held), whatever
    /// `pause` and `contact` do afterwards.
    #[test]
    fn a_reapproach_without_contact_times_out_into_the_safe_stop() {
        let mut h = Harness::with_params::<TaskSupervisorBlock>(
            TaskSupervisorParams { approach_timeout: 4.0, ..Default::default() },
            DT,
        );
        h.set_vec3("n_c", n()).set_vec3("p", Vector3::new(0.5, 0.0, 0.1));
        h.set_vec3("p_d", Vector3::new(0.5, 0.0, 0.1)).set_vec3("F_d", Vector3::new(0.0, 0.0, -10.0));
        h.set_bool("contact", true).run(10);
        h.set_bool("pause", true).set_bool("contact", false).run(3000);
        let t1 = h.time();
        h.set_bool("pause", false).run(3990);
        assert_eq!(h.f64("mode"), 2.0, "still re-approaching before 4 s");
        let mut below = h.vec3("p_ref");
        for _ in 0..20 {
            below = h.vec3("p_ref");
            h.tick();
            if h.f64("mode") == 3.0 {
                break;
            }
        }
        assert_eq!(h.f64("mode"), 3.0, "the safe stop after 4 s without contact");
        let waited = h.time() - DT - t1;
        assert!((4.0..4.0 + 2.0 * DT).contains(&waited), "after {waited} s");
        let start = h.vec3("p_ref");
        assert!((start - below).norm() < 0.02 * DT + 1e-12, "it starts where the approach was");
        assert_eq!(h.vec3("F_ref"), Vector3::zeros());
        assert!(h.bool("hold"));
        // Latched: contact and further pauses change nothing; lifted by `lift` along -n.
        h.set_bool("contact", true).run(1000);
        h.set_bool("pause", true).run(1000);
        h.set_bool("pause", false).run(1000);
        assert_eq!(h.f64("mode"), 3.0);
        assert!((h.vec3("p_ref") - (start - n() * 0.05)).norm() < 1e-12);
        assert_eq!(h.vec3("v_ref"), Vector3::zeros());
        assert_eq!(h.vec3("F_ref"), Vector3::zeros());
    }

    /// With `contact_timeout`, contact lost in run mode for longer than the bound lifts off
    /// into the safe stop along the normal last seen in contact; a shorter loss, and the time
    /// before the first contact, do not.
    #[test]
    fn contact_lost_too_long_in_run_mode_ends_in_the_safe_stop() {
        let mut h = Harness::with_params::<TaskSupervisorBlock>(
            TaskSupervisorParams { contact_timeout: 2.0, ..Default::default() },
            DT,
        );
        let p = Vector3::new(0.5, 0.0, 0.1);
        h.set_vec3("n_c", n()).set_vec3("p", p).set_vec3("p_d", p).set_vec3("F_d", Vector3::new(0.0, 0.0, -10.0));
        h.run(5000); // no contact yet (approach): not armed
        assert_eq!(h.f64("mode"), 0.0);
        h.set_bool("contact", true).run(100);
        h.set_bool("contact", false).run(1900);
        h.set_bool("contact", true).run(100);
        assert_eq!(h.f64("mode"), 0.0, "a loss shorter than the bound is no fault");
        // Lost for good; the estimate wanders off meanwhile (the held one is kept).
        h.set_bool("contact", false).set_vec3("n_c", Vector3::new(1.0, 0.0, 0.0)).run(2001);
        assert_eq!(h.f64("mode"), 0.0);
        h.tick();
        assert_eq!(h.f64("mode"), 3.0, "lost for more than 2 s");
        assert_eq!(h.vec3("F_ref"), Vector3::zeros());
        h.run(3000);
        assert!((h.vec3("p_ref") - (p - n() * 0.05)).norm() < 1e-12, "{}", h.vec3("p_ref"));
        h.set_bool("contact", true).run(10);
        assert_eq!(h.f64("mode"), 3.0, "latched");
    }

    #[test]
    fn rejects_bad_params() {
        let ctx = BuildCtx::new(DT, ".");
        let err = |p| TaskSupervisorBlock::build(p, &ctx).err().unwrap().param.unwrap();
        assert_eq!(err(TaskSupervisorParams { lift: -0.1, ..Default::default() }), "lift");
        assert_eq!(err(TaskSupervisorParams { speed: 0.0, ..Default::default() }), "speed");
        assert_eq!(err(TaskSupervisorParams { approach_speed: f64::NAN, ..Default::default() }), "approach_speed");
        assert_eq!(err(TaskSupervisorParams { approach_timeout: 0.0, ..Default::default() }), "approach_timeout");
        assert_eq!(err(TaskSupervisorParams { contact_timeout: -1.0, ..Default::default() }), "contact_timeout");
        assert_eq!(err(TaskSupervisorParams { slide_speed: -0.02, ..Default::default() }), "slide_speed");
        assert_eq!(err(TaskSupervisorParams { slide_length: f64::NAN, ..Default::default() }), "slide_length");
        assert_eq!(err(TaskSupervisorParams { slide_ramp: 0.0, ..Default::default() }), "slide_ramp");
    }
}

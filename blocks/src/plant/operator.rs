//! `operator`: a simulated person who holds the robot and follows a script (approach, demonstrate
//! a pattern while pressing, let go, grab again, pause, resume), as in the paper's experiments
//! (Section III, Fig. 4). The robot block applies the output `F_h` at its handle.
//!
//! # Hand model
//! In the steps where the hand holds the robot (`approach`, `demonstrate`, `grab`) the person
//! has an intended tip point `x*` with velocity `v*` (output `target`) and a normal force
//! `F*` to feel. With `n` the surface's inward unit normal (the `normal` input), `P = I - n n^T`:
//!
//! `F_h = P (K_h (x* - p) + D_h (v* - v)) + f_n n + f_push + f_tremor`
//!
//! - the tangential spring-damper (`K_h` = `hand_stiffness`, `D_h` = `hand_damping`) pulls the
//!   tool along the intended motion, so the person's force falls when the robot does the motion
//!   by itself;
//! - `f_n` is the pressing force. The person feels `f = -F_c . n` (the normal contact force),
//!   and *notices* contact and its size on `f_feel`, `f` low-passed over `feel_tau` (0.1 s, a
//!   person's sense of force integrates over tens of ms; below). While not in contact
//!   (`f_feel < contact_force`) the hand is a spring-damper in the normal
//!   direction too, aiming `F*/K_h` beyond the surface (`f_n = n . (K_h (x* - p) + D_h (v* - v))
//!   + r F*`, `r` ramping from 0 to 1 with the motion), so the tool is brought down gently and
//!   pressed with about `F*`. Once `f_feel >= contact_force` the person regulates the felt force:
//!   `f_n = clamp(k_P e + I, 0, max_press)`, `I' = k_I e`, `e = F* - f` (PI with conditional
//!   integration as anti-windup and `I` in `[0, max_press]`; the switch is bumpless). When the
//!   robot presses by itself, `e < 0` drives `f_n` to zero. Contact is considered lost when
//!   `f_feel < contact_force / 4` (back to the spring). The regulation itself acts on the raw `f`;
//! - `f_push` is the grab's push; `f_tremor` optional tremor, a first-order low-pass
//!   (Ornstein-Uhlenbeck) Gaussian process per axis with stationary standard deviation
//!   `tremor_std` and cut-off `tremor_hz`, from a seeded ChaCha8 generator.
//!
//! In `let_go`, `pause`, `resume` and after the script, `F_h = 0` exactly and `target = p`.
//! The pattern geometry, the plane frame rule and the patterns' equations are in
//! [`pattern`]; steps are validated by [`script`].
//!
//! # Script
//! `script` is a list of steps, each a mapping with `do:`. Times in s, lengths in m, forces in N.
//! - `approach`: move the target from the tip's position to the start point of the next
//!   `demonstrate` step's pattern along a straight minimum-jerk path (peak speed `speed`,
//!   default 0.05), then press. Ends when the move is done, the hand is in contact and the felt
//!   force `f_feel` has been near `force` (default: the next demonstrate's `force`) for 0.2 s,
//!   or after `duration` (default 10). "Near" has hysteresis: the 0.2 s start once `f_feel` is
//!   within `tol = max(0.5, 5% force)` of `force` and restart only if it leaves `2 tol`.
//!
//! # Why the person feels a filtered force
//! On the raw `f` the approach never ended under sensor noise or tremor (it ran to its 10 s
//! limit, the tool pressed still meanwhile): with `ft.noise_std` 0.5 N the raw felt force was
//! within 0.5 N of 10 N only 68 % of the ticks (so never for 200 in a row), with 1 N of tremor
//! 39 % (the tremor moves the true contact force by 0.95 N RMS); with 0.2 N of noise 97 %, and
//! the approach ended by chance at 8.6 s instead of 3.7 s. Low-passed over 0.1 s the noise is
//! 0.04 N RMS and the tremor 0.41 N (`tests.rs`: the approach ends within 0.3 s of the
//! noise-free one). The same filter decides contact (the raw force with 0.5 N of noise crossed
//! `contact_force` in the air).
//! - `demonstrate`: `pattern` (`circle`, `figure8`, `ellipse`), `size` (radius, or `[a, b]`
//!   half-axes), `period`, the centre as `offset: [u, w]` (in-plane, from the surface `point`
//!   along `e1`, `e2`; default `[0, 0]`) or `center: [x, y, z]` (base frame, projected on the
//!   plane), `force` (mean), `force_amplitude` (default 0): `F* = force + force_amplitude sin
//!   theta` with the pattern's phase `theta`. The phase clock starts at 0 when the step begins and
//!   runs continuously; the target blends from the tip's position at the start into the pattern
//!   over `blend` s (minimum-jerk weight; default half a period). `force - force_amplitude`
//!   (and an approach's `force`) must be at least `contact_force`. Ends when `kappa >=
//!   until_kappa` has held for `hold_time` (default 1), or after `max_duration` (at least one
//!   of `until_kappa`, `max_duration` is required).
//! - `let_go`: hands off for `duration`, or until the simulated time `until` (s; the step
//!   ends at once if that time has passed), whichever comes first when both are given.
//! - `grab`: hold the tip where it is (`x* = ` tip at the start, `v* = 0`) and push with a
//!   half-sine of peak `force` (default 30) over `duration` (default 0.3), along `direction`
//!   (base frame, projected on the plane; default: against the tool's tangential velocity, or
//!   `e1` if it is below 1 cm/s), while regulating the normal force `press` (default: the next
//!   demonstrate's `force`). After the push the hand holds the tip where the push left it, with
//!   the firm grip `K_g` = `grip_stiffness`, `D_g` = `grip_damping` in place of `K_h`, `D_h`,
//!   until the robot has yielded, `kappa <= until_kappa` (default 0.1, where the robot's
//!   stiffness `kappa k_T` is a third of the guiding hand's), or until `max_duration` (default
//!   3 s, at least `duration`); the step ends at the end of the push if the robot has yielded by
//!   then. The next `demonstrate` then blends from there.
//!
//! # Why the grab holds until the robot yields
//! The paper's person applies "high forces" that reduce the gains and "re-enable kinesthetic
//! guidance to allow a new demonstration" (Sec. II), and feels the robot's change (the
//! transition's haptic feedback). A person who let go of the hold after the push and guided the
//! new pattern while the robot was still stiffer than the hand was dragged along the old path:
//! on a 4 cm circle grabbed with 40 N, kappa was 0.41 after the 0.3 s push, the robot's
//! `0.41 k_T = 1000 N/m` against the hand's 800 N/m pulled the tool 1.4 cm off the person's path
//! toward the old `p_d` with 6-15 N on the hand, eq. (4)'s bracket was about 0 and kappa stayed at
//! 0.40 for 0.5 s (1.31 s to 0.1, bound 1). Held, the robot pulls against the still hand while
//! `p_d` runs on along the old pattern: error and force both grow and kappa keeps falling (0.97 s).
//! The hold needs the firm grip: with the guiding hand's 800 N/m the robot dragged the held tool
//! 2.7 cm (1.24 s). During the push the hand is the guiding one: a grip then would take back part
//! of the push (the 60 N grabs 0.24 -> 0.39 s). The grip holds where the push left the tip: held
//! where it was grabbed, it yanked the tool back 1 cm with 25 N and the wiggle gave eq. (9)'s
//! period estimate a bogus half swing (Experiment 1's Omega 11.4 rad/s for 0.4 s).
//! - `pause`: output `pause` true, hands off, for `duration`; must be followed by `resume`.
//! - `resume`: `pause` false, hands off, for `duration` (default 0: one tick).
//!
//! A step ends at the first tick boundary at or after its end time; the next one begins at the
//! following tick with the tip position then. After the last step the person stands idle.
//!
//! ```yaml
//! operator:
//!   kind: operator
//!   params:
//!     script:
//!       - do: approach
//!       - do: demonstrate
//!         pattern: circle
//!         size: 0.1
//!         period: 2.5
//!         force: 10
//!         force_amplitude: 2
//!         until_kappa: 0.99
//!         hold_time: 2
//!         max_duration: 60
//!       - {do: let_go, duration: 5}
//!       - {do: grab, force: 30}
//!       - {do: demonstrate, pattern: figure8, size: [0.12, 0.06], period: 3, force: 10, until_kappa: 0.99, max_duration: 60}
//!       - {do: pause, duration: 20}
//!       - do: resume
//!       - {do: let_go, duration: 30}
//! ```
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | meaning |
//! |---|---|---|---|---|---|
//! | `p` | in | `vec3` | m | yes | tool tip position |
//! | `v` | in | `vec3` | m/s | yes | tool tip velocity |
//! | `F_c` | in | `vec3` | N | yes | measured contact force on the tool (what the person feels) |
//! | `kappa` | in | `f64` | 1 | yes | automation level (the visual indicator); read in update only |
//! | `normal` | in | `vec3` | 1 | yes | surface inward normal (the person sees the surface) |
//! | `point` | in | `vec3` | m | yes | surface point `p_t` |
//! | `quat` | in | `quat` | 1 | yes | tool orientation |
//! | `w` | in | `vec3` | rad/s | yes | tool angular velocity |
//! | `F_h` | out | `vec3` | N | | force applied by the person at the handle, base frame |
//! | `target` | out | `vec3` | m | | intended tip point (the tip itself when hands off) |
//! | `phase` | out | `f64` | | | 0 approach or idle, 1 demonstrating (and grab), 2 let go, 3 paused |
//! | `pause` | out | `bool` | | | the pause request |
//! | `T_h` | out | `vec3` | N m | | torque of the hand on the tool: it keeps the pad flat ([`hand_torque`]) |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `hand_stiffness` | 800 | N/m | `K_h` |
//! | `hand_damping` | 40 | N s/m | `D_h` |
//! | `grip_stiffness` | 3000 | N/m | `K_g`, the grip holding the robot after a grab's push |
//! | `grip_damping` | 80 | N s/m | `D_g` |
//! | `force_kp` | 0.3 | 1 | `k_P` of the pressing regulation |
//! | `force_ki` | 15 | 1/s | `k_I` of the pressing regulation |
//! | `max_press` | 60 | N | largest pressing force |
//! | `contact_force` | 1 | N | felt force at which the person starts regulating |
//! | `tremor_std` | 0 | N | tremor standard deviation per axis (0: none) |
//! | `tremor_hz` | 8 | Hz | tremor cut-off frequency |
//! | `feel_tau` | 0.1 | s | time constant of the felt force `f_feel` (contact, the approach's end) |
//! | `seed` | 0 | 1 | tremor generator seed |
//! | `script` | [] | | the steps (above) |

pub mod hand_torque;
pub mod pattern;
pub mod script;

use self::pattern::PlaneFrame;
use self::script::{Center, Demonstrate, Step};
use super::ft_sensor::Gaussian;
use crate::math::lowpass;
use nalgebra::{UnitQuaternion, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The `script` parameter: a list of YAML steps (validated by [`script::parse`]).
pub type Script = Vec<serde_yaml::Value>;

/// Gains of the hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hand {
    /// Stiffness (N/m).
    pub k: f64,
    /// Damping (N s/m).
    pub d: f64,
    /// Stiffness of the grip that holds the robot during a grab (N/m).
    pub k_grip: f64,
    /// Damping of that grip (N s/m).
    pub d_grip: f64,
    /// Proportional gain of the pressing regulation (1).
    pub kp: f64,
    /// Integral gain of the pressing regulation (1/s).
    pub ki: f64,
    /// Largest pressing force (N).
    pub max_press: f64,
    /// Felt force at which the regulation engages (N).
    pub contact_force: f64,
    /// Stiffness with which the hand keeps the tool flat on the surface (N m/rad).
    pub k_rot: f64,
    /// Damping of the tool's tilt (N m s/rad).
    pub d_rot: f64,
    /// Largest torque of the hand's tilt spring (N m).
    pub max_rot_torque: f64,
    /// Time constant of the felt force the person notices contact on (s).
    pub feel_tau: f64,
}

/// What the person senses in one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Senses {
    /// Tool tip (m).
    pub p: Vector3<f64>,
    /// Tool tip velocity (m/s).
    pub v: Vector3<f64>,
    /// Contact force on the tool (N).
    pub f_c: Vector3<f64>,
    /// Automation level.
    pub kappa: f64,
    /// Surface inward normal.
    pub normal: Vector3<f64>,
    /// Surface point (m).
    pub point: Vector3<f64>,
    /// Tool orientation.
    pub quat: UnitQuaternion<f64>,
    /// Tool angular velocity (rad/s).
    pub w: Vector3<f64>,
}

/// What the person does in one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action {
    /// Force on the handle (N).
    pub f_h: Vector3<f64>,
    /// Torque on the tool (N m): the hand keeps the pad flat.
    pub t_h: Vector3<f64>,
    /// Intended tip point (m).
    pub target: Vector3<f64>,
    /// 0 approach or idle, 1 demonstrating, 2 let go, 3 paused.
    pub phase: f64,
    /// Pause request.
    pub pause: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct State {
    step: usize,
    t0: f64,
    p0: Vector3<f64>,
    dir: Vector3<f64>,
    t_move: f64,
    engaged: bool,
    integ: f64,
    kappa_time: f64,
    settle_time: f64,
    /// The approach's force has entered its tolerance (the settle time runs until it leaves twice it).
    settling: bool,
    /// The felt normal force low-passed over `feel_tau` (N).
    f_feel: f64,
    /// A grab's push is over: the grip holds the tip where the push left it (`p0`).
    held: bool,
}

struct Intent {
    x: Vector3<f64>,
    v: Vector3<f64>,
    f_target: f64,
    ramp: f64,
    push: Vector3<f64>,
    /// The hand grips (a grab): the grip's stiffness and damping instead of the guiding hand's.
    grip: bool,
}

struct Eval {
    action: Action,
    hands_on: bool,
    f_felt: f64,
    f_target: f64,
    f_n_spring: f64,
}

/// Minimum-jerk weight and its derivative (per unit of `x`) on [0, 1].
fn min_jerk(x: f64) -> (f64, f64) {
    if x >= 1.0 {
        (1.0, 0.0)
    } else if x <= 0.0 {
        (0.0, 0.0)
    } else {
        (x * x * x * (10.0 - 15.0 * x + 6.0 * x * x), 30.0 * x * x * (1.0 - x) * (1.0 - x))
    }
}

const EPS: f64 = 1e-9;
/// Time the approach force must stay in tolerance (s).
const SETTLE: f64 = 0.2;

/// The pure core: the person.
#[derive(Clone, Debug)]
pub struct Operator {
    hand: Hand,
    steps: Vec<Step>,
    st: State,
    started: bool,
    gauss: Gaussian,
    tremor: Vector3<f64>,
    tremor_std: f64,
    tremor_a: f64,
    /// Weight of one tick's felt force in `f_feel` ([`lowpass::weight`] of `feel_tau`).
    feel_a: f64,
}

fn center_point(d: &Demonstrate, f: &PlaneFrame) -> Vector3<f64> {
    match d.center {
        Center::Offset([u, w]) => f.origin + f.e1 * u + f.e2 * w,
        Center::Point(x) => f.project(&x),
    }
}

fn start_point(d: &Demonstrate, f: &PlaneFrame) -> Vector3<f64> {
    f.point(&center_point(d, f), &d.pattern.eval(0.0).0)
}

impl Operator {
    /// A person with the given hand, script, tremor (std N, cut-off Hz, seed) at tick period `dt`.
    pub fn new(hand: Hand, steps: Vec<Step>, tremor_std: f64, tremor_hz: f64, seed: u64, dt: f64) -> Self {
        let mut gauss = Gaussian::new(seed);
        let tremor = if tremor_std > 0.0 { gauss.vec3() * tremor_std } else { Vector3::zeros() };
        let st = State {
            step: 0,
            t0: 0.0,
            p0: Vector3::zeros(),
            dir: Vector3::x(),
            t_move: 0.0,
            engaged: false,
            integ: 0.0,
            kappa_time: 0.0,
            settle_time: 0.0,
            settling: false,
            f_feel: 0.0,
            held: false,
        };
        let tremor_a = (-std::f64::consts::TAU * tremor_hz * dt).exp();
        let feel_a = lowpass::weight(dt, hand.feel_tau);
        Self { hand, steps, st, started: false, gauss, tremor, tremor_std, tremor_a, feel_a }
    }

    /// Index of the current step (`steps.len()` after the script).
    pub fn step(&self) -> usize {
        self.st.step
    }

    /// The validated script.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// The state at the start of step `idx` at time `t0` with the tip at `p0`.
    fn begin(&self, prev: &State, idx: usize, t0: f64, p0: Vector3<f64>, s: &Senses) -> State {
        let frame = PlaneFrame::new(&s.normal, &s.point);
        let mut st = State {
            step: idx,
            t0,
            p0,
            kappa_time: 0.0,
            settle_time: 0.0,
            settling: false,
            t_move: 0.0,
            held: false,
            ..*prev
        };
        match self.steps.get(idx) {
            Some(Step::Approach { demo, speed, .. }) => {
                if let Some(Step::Demonstrate(d)) = self.steps.get(*demo) {
                    st.t_move = 15.0 * (start_point(d, &frame) - p0).norm() / (8.0 * speed);
                }
            }
            Some(Step::Grab { direction, .. }) => {
                let fallback = |v: Vector3<f64>| if v.norm() > 1e-6 { v.normalize() } else { frame.e1 };
                st.dir = match direction {
                    Some(d) => fallback(frame.tangential(d)),
                    None => {
                        let vt = frame.tangential(&s.v);
                        if vt.norm() > 0.01 {
                            -vt.normalize()
                        } else {
                            frame.e1
                        }
                    }
                };
            }
            _ => {}
        }
        if !self.steps.get(idx).is_some_and(|s| s.hands_on()) {
            st.engaged = false;
            st.integ = 0.0;
        }
        st
    }

    fn intent(&self, st: &State, t: f64, frame: &PlaneFrame) -> Option<Intent> {
        let tau = t - st.t0;
        match self.steps.get(st.step)? {
            Step::Approach { demo, force, .. } => {
                let Some(Step::Demonstrate(d)) = self.steps.get(*demo) else { return None };
                let xs = start_point(d, frame);
                let (s, ds) = if st.t_move > 0.0 { min_jerk(tau / st.t_move) } else { (1.0, 0.0) };
                let ds = if st.t_move > 0.0 { ds / st.t_move } else { 0.0 };
                Some(Intent {
                    x: st.p0 + (xs - st.p0) * s,
                    v: (xs - st.p0) * ds,
                    f_target: *force,
                    ramp: s,
                    push: Vector3::zeros(),
                    grip: false,
                })
            }
            Step::Demonstrate(d) => {
                let c = center_point(d, frame);
                let (uw, duw) = d.pattern.eval(tau);
                let (xp, vp) = (frame.point(&c, &uw), frame.vector(&duw));
                let (b, db) = if d.blend > 0.0 {
                    let (b, db) = min_jerk(tau / d.blend);
                    (b, db / d.blend)
                } else {
                    (1.0, 0.0)
                };
                Some(Intent {
                    x: st.p0 + (xp - st.p0) * b,
                    v: vp * b + (xp - st.p0) * db,
                    f_target: d.force + d.force_amplitude * d.pattern.phase(tau).sin(),
                    ramp: b,
                    push: Vector3::zeros(),
                    grip: false,
                })
            }
            Step::Grab { force, duration, press, .. } => {
                let push = if tau < *duration {
                    st.dir * (force * (std::f64::consts::PI * tau / duration).sin())
                } else {
                    Vector3::zeros()
                };
                // The grip holds after the push (during it the hand pushes, as guiding).
                Some(Intent { x: st.p0, v: Vector3::zeros(), f_target: *press, ramp: 0.0, push, grip: st.held })
            }
            _ => None,
        }
    }

    fn phase_and_pause(&self, st: &State) -> (f64, bool) {
        match self.steps.get(st.step) {
            Some(Step::Demonstrate(_)) | Some(Step::Grab { .. }) => (1.0, false),
            Some(Step::LetGo { .. }) => (2.0, false),
            Some(Step::Pause { .. }) => (3.0, true),
            _ => (0.0, false),
        }
    }

    fn eval(&self, st: &State, t: f64, s: &Senses) -> Eval {
        let frame = PlaneFrame::new(&s.normal, &s.point);
        let n = frame.n;
        let f_felt = -s.f_c.dot(&n);
        let (phase, pause) = self.phase_and_pause(st);
        let Some(it) = self.intent(st, t, &frame) else {
            return Eval {
                action: Action { f_h: Vector3::zeros(), t_h: Vector3::zeros(), target: s.p, phase, pause },
                hands_on: false,
                f_felt,
                f_target: 0.0,
                f_n_spring: 0.0,
            };
        };
        let h = &self.hand;
        let (k, d) = if it.grip { (h.k_grip, h.d_grip) } else { (h.k, h.d) };
        let spring = (it.x - s.p) * k + (it.v - s.v) * d;
        let f_n_spring = (n.dot(&spring) + it.ramp * it.f_target).clamp(-h.max_press, h.max_press);
        let f_n =
            if st.engaged { (h.kp * (it.f_target - f_felt) + st.integ).clamp(0.0, h.max_press) } else { f_n_spring };
        let f_h = frame.tangential(&spring) + n * f_n + it.push + self.tremor;
        let t_h = hand_torque::hand_torque(h.k_rot, h.d_rot, h.max_rot_torque, &s.quat, &s.w, &n);
        Eval {
            action: Action { f_h, t_h, target: it.x, phase, pause },
            hands_on: true,
            f_felt,
            f_target: it.f_target,
            f_n_spring,
        }
    }

    fn current(&self, t: f64, s: &Senses) -> State {
        if self.started {
            self.st
        } else {
            self.begin(&self.st, 0, t, s.p, s)
        }
    }

    /// What the person does at time `t` (no state change).
    pub fn act(&self, t: f64, s: &Senses) -> Action {
        self.eval(&self.current(t, s), t, s).action
    }

    /// Advances the person from `t` to `t + dt` (`dt` the tick period given to [`Operator::new`]:
    /// the felt force's weight is computed there).
    pub fn update(&mut self, t: f64, dt: f64, s: &Senses) {
        let mut st = self.current(t, s);
        self.started = true;
        let ev = self.eval(&st, t, s);
        let h = self.hand;
        // The felt force the person notices contact on (exact first-order step over dt).
        st.f_feel = lowpass::step(st.f_feel, ev.f_felt, self.feel_a);
        if ev.hands_on {
            let e = ev.f_target - ev.f_felt;
            if !st.engaged && st.f_feel >= h.contact_force {
                st.engaged = true;
                st.integ = (ev.f_n_spring - h.kp * e).clamp(0.0, h.max_press);
            } else if st.engaged && st.f_feel < 0.25 * h.contact_force {
                st.engaged = false;
                st.integ = 0.0;
            } else if st.engaged {
                let u = h.kp * e + st.integ;
                if !((u >= h.max_press && e > 0.0) || (u <= 0.0 && e < 0.0)) {
                    st.integ = (st.integ + h.ki * e * dt).clamp(0.0, h.max_press);
                }
            }
        }
        let tau_next = t + dt - st.t0;
        if let Some(Step::Grab { duration, .. }) = self.steps.get(st.step) {
            if !st.held && tau_next >= duration - EPS {
                // The push ends: the grip holds the tip where it is, not where it was grabbed.
                st.held = true;
                st.p0 = s.p + s.v * dt;
            }
        }
        let done = match self.steps.get(st.step) {
            None => false,
            Some(Step::Approach { force, duration, .. }) => {
                let tol = (0.05 * force).max(0.5);
                let off = (st.f_feel - force).abs();
                st.settling =
                    tau_next - dt >= st.t_move && st.engaged && (off <= tol || (st.settling && off <= 2.0 * tol));
                if st.settling {
                    st.settle_time += dt;
                } else {
                    st.settle_time = 0.0;
                }
                st.settle_time >= SETTLE - EPS || tau_next >= duration - EPS
            }
            Some(Step::Demonstrate(d)) => {
                let by_kappa = match d.until_kappa {
                    Some(k) => {
                        if s.kappa >= k {
                            st.kappa_time += dt;
                        } else {
                            st.kappa_time = 0.0;
                        }
                        s.kappa >= k && st.kappa_time >= d.hold_time - EPS
                    }
                    None => false,
                };
                by_kappa || d.max_duration.is_some_and(|m| tau_next >= m - EPS)
            }
            Some(Step::LetGo { duration, until }) => tau_next >= duration - EPS || t + dt >= until - EPS,
            Some(Step::Grab { duration, until_kappa, max_duration, .. }) => {
                // The push is over and the robot has yielded, or the person gives up waiting.
                (tau_next >= duration - EPS && s.kappa <= *until_kappa) || tau_next >= max_duration - EPS
            }
            Some(Step::Pause { duration }) | Some(Step::Resume { duration }) => tau_next >= duration - EPS,
        };
        if done {
            st = self.begin(&st, st.step + 1, t + dt, s.p + s.v * dt, s);
        }
        self.st = st;
        if self.tremor_std > 0.0 {
            let a = self.tremor_a;
            self.tremor = self.tremor * a + self.gauss.vec3() * (self.tremor_std * (1.0 - a * a).sqrt());
        }
    }
}

params! {
    /// Parameters of [`OperatorBlock`].
    pub struct OperatorParams {
        /// Hand stiffness K_h toward the intended motion.
        hand_stiffness: f64 = 800.0, "N/m";
        /// Hand damping D_h.
        hand_damping: f64 = 40.0, "N s/m";
        /// Stiffness of the grip with which the person holds the robot after a grab's push until
        /// it yields, stiffer than the guiding hand (module docs).
        grip_stiffness: f64 = 3000.0, "N/m";
        /// Damping of the grip.
        grip_damping: f64 = 80.0, "N s/m";
        /// Proportional gain of the person's pressing-force regulation.
        force_kp: f64 = 0.3, "1";
        /// Integral gain of the person's pressing-force regulation.
        force_ki: f64 = 15.0, "1/s";
        /// Largest pressing force of the person.
        max_press: f64 = 60.0, "N";
        /// Stiffness with which the hand keeps the tool's +z axis along the surface normal.
        hand_rot_stiffness: f64 = 30.0, "N m/rad";
        /// Damping of the tool's tilt by the hand.
        hand_rot_damping: f64 = 1.0, "N m s/rad";
        /// Largest torque of the hand's tilt spring: a wrist turns a tilted tool at a bounded
        /// rate (30 N m/rad on a 30-degree tilt at t = 0 saturated the arm for 0.1 s).
        hand_rot_max_torque: f64 = 1.5, "N m";
        /// Felt normal force at which the person starts regulating it.
        contact_force: f64 = 1.0, "N";
        /// Standard deviation of the tremor on each axis (0: no tremor).
        tremor_std: f64 = 0.0, "N";
        /// Cut-off frequency of the tremor (first-order low-pass noise).
        tremor_hz: f64 = 8.0, "Hz";
        /// Seed of the tremor generator.
        seed: u64 = 0, "1";
        /// Time constant of the felt force on which the person notices contact and judges the
        /// approach's force (a raw force under sensor noise or tremor never held still enough).
        feel_tau: f64 = 0.1, "s";
        /// The steps, each `{do: approach|demonstrate|let_go|grab|pause|resume, ...}` (grammar
        /// below, printed by `pa-graph blocks operator`).
        ///
        /// ```text
        /// script: a list of steps, each a mapping with `do:` (times s, lengths m, forces N):
        ///     - {do: approach, speed: 0.05, force: <N>, duration: 10}
        ///     - {do: demonstrate, pattern: circle|figure8|ellipse, size: <m>|[a, b], period: <s>,
        ///        offset: [u, w] | center: [x, y, z], force: <N>, force_amplitude: 0, blend: <s>,
        ///        until_kappa: <0..1>, hold_time: 1, max_duration: <s>}   (until_kappa or max_duration)
        ///     - {do: let_go, duration: <s>, until: <t s>}
        ///     - {do: grab, force: 30, duration: 0.3, direction: [x, y, z], press: <N>,
        ///        until_kappa: 0.1, max_duration: 3}
        ///     - {do: pause, duration: <s>}                                (followed by resume)
        ///     - {do: resume, duration: 0}
        /// ```
        script: Script = Vec::new(), "s, m, N";
    }
}

/// `operator` block (ports in the module docs).
pub struct OperatorBlock {
    core: Operator,
}

impl BlockKind for OperatorBlock {
    const KIND: &'static str = "operator";
    const SUMMARY: &'static str = "simulated person: hand spring-damper + force regulation following a script";
    type Params = OperatorParams;

    fn build(p: OperatorParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        let hand = Hand {
            k: check::positive("hand_stiffness", p.hand_stiffness)?,
            d: check::non_negative("hand_damping", p.hand_damping)?,
            k_grip: check::positive("grip_stiffness", p.grip_stiffness)?,
            d_grip: check::non_negative("grip_damping", p.grip_damping)?,
            kp: check::non_negative("force_kp", p.force_kp)?,
            ki: check::non_negative("force_ki", p.force_ki)?,
            max_press: check::positive("max_press", p.max_press)?,
            contact_force: check::positive("contact_force", p.contact_force)?,
            k_rot: check::non_negative("hand_rot_stiffness", p.hand_rot_stiffness)?,
            d_rot: check::non_negative("hand_rot_damping", p.hand_rot_damping)?,
            max_rot_torque: check::positive("hand_rot_max_torque", p.hand_rot_max_torque)?,
            feel_tau: check::positive("feel_tau", p.feel_tau)?,
        };
        check::non_negative("tremor_std", p.tremor_std)?;
        check::positive("tremor_hz", p.tremor_hz)?;
        let steps = script::parse(&p.script)?;
        // The person must feel the contact during every pressing step.
        for (i, step) in steps.iter().enumerate() {
            let (field, least) = match step {
                Step::Approach { force, .. } => ("force", *force),
                Step::Demonstrate(d) => ("force_amplitude", d.force - d.force_amplitude),
                _ => continue,
            };
            if least < hand.contact_force {
                return Err(ParamError::new(
                    &format!("script[{i}].{field}"),
                    format!(
                        "the pressing force must stay at or above `contact_force` ({} N); its minimum here is {least} N",
                        hand.contact_force
                    ),
                ));
            }
        }
        Ok(Self { core: Operator::new(hand, steps, p.tremor_std, p.tremor_hz, p.seed, ctx.dt) })
    }
}

const P: usize = 0;
const V: usize = 1;
const F_C: usize = 2;
const KAPPA: usize = 3;
const NORMAL: usize = 4;
const POINT: usize = 5;
const QUAT: usize = 6;
const W: usize = 7;

const F_H: usize = 0;
const TARGET: usize = 1;
const PHASE: usize = 2;
const PAUSE: usize = 3;
const T_H: usize = 4;

fn senses(u: &Inputs) -> Senses {
    Senses {
        p: u.vec3(P),
        v: u.vec3(V),
        f_c: u.vec3(F_C),
        kappa: u.f64(KAPPA),
        normal: u.vec3(NORMAL),
        point: u.vec3(POINT),
        quat: u.quat(QUAT),
        w: u.vec3(W),
    }
}

impl Block for OperatorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::feedthrough("p", PortType::Vec3, "m", "tool tip position"),
            InputPort::feedthrough("v", PortType::Vec3, "m/s", "tool tip velocity"),
            InputPort::feedthrough("F_c", PortType::Vec3, "N", "measured contact force on the tool"),
            InputPort::feedthrough("kappa", PortType::F64, "1", "automation level (visual indicator)"),
            InputPort::feedthrough("normal", PortType::Vec3, "1", "surface inward normal"),
            InputPort::feedthrough("point", PortType::Vec3, "m", "surface point p_t"),
            InputPort::feedthrough("quat", PortType::Quat, "1", "tool orientation"),
            InputPort::feedthrough("w", PortType::Vec3, "rad/s", "tool angular velocity"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("F_h", PortType::Vec3, "N", "force of the person at the handle"),
            OutputPort::new("target", PortType::Vec3, "m", "intended tip point"),
            OutputPort::new("phase", PortType::F64, "", "0 approach/idle, 1 demonstrating, 2 let go, 3 paused"),
            OutputPort::new("pause", PortType::Bool, "", "pause request"),
            OutputPort::new("T_h", PortType::Vec3, "N m", "torque of the person's hand on the tool"),
        ]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let a = self.core.act(tick.t, &senses(u));
        y.set_vec3(F_H, &a.f_h);
        y.set_vec3(TARGET, &a.target);
        y.set_f64(PHASE, a.phase);
        y.set_bool(PAUSE, a.pause);
        y.set_vec3(T_H, &a.t_h);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.update(tick.t, tick.dt, &senses(u));
    }
}

#[cfg(test)]
mod tests;

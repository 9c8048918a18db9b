//! `afo_bank`: one adaptive frequency oscillator per Cartesian axis, with the
//! adaptation weighted by `(1 - kappa)`, eqs. (5)-(8).
//!
//! # Equations (axis `i`, `e_i = p_i - p_hat_i`, `g = 1 - kappa`)
//! - eq. (5): `dphi_i/dt = omega_i - g a e_i sin(phi_i)` (the gate on the coupling only: see below)
//! - eq. (6): `domega_i/dt = -g a e_i sin(phi_i)`, with `omega_i >= 0` enforced
//! - `p_hat_i = sum_{c=0..M} (alpha_ic cos(c phi_i) + beta_ic sin(c phi_i))`
//! - eq. (7): `dalpha_ic/dt = g eta cos(c phi_i) e_i`
//! - eq. (8): `dbeta_ic/dt = g eta sin(c phi_i) e_i`
//!
//! The coupling the paper calls `a` in (5)-(6) is the `alpha = 50` of its Sec. III
//! (not the amplitudes `alpha_ic`); here it is the parameter `a`. Its unit is
//! rad/(m s): `a e_i` is a rate.
//!
//! # Where the gate sits in eq. (5)
//! The paper prints `dphi/dt = (1 - kappa)(omega - a e sin(phi))`: the phase itself slows
//! down as `kappa` rises. While the person still moves at the true frequency `w`, the
//! oscillator then only keeps up if `(1 - kappa) omega = w`, and eq. (6), still adapting
//! with gain `1 - kappa > 0`, drives `omega` to `w / (1 - kappa)`. In the closed loop of
//! `diagrams/wipe.yaml` this was measured: `Omega` rose from 2.09 to 2.5 rad/s as `kappa`
//! reached 0.17, the DMP ran ahead of the person, the tracking error grew and `kappa` fell
//! back to 0, again and again. So here the gate weights the adaptation (the coupling in
//! (5), and (6)-(8)), which is what the paper says it is for ("to smoothly stop the
//! learning"); the phase keeps running at `omega`. At `kappa = 1` (and while `hold`) the
//! whole state is frozen, bit for bit, as with the printed form.
//!
//! # Details the paper leaves open
//! - `beta_i0` multiplies `sin(0) = 0`: it is kept at 0 (it would otherwise integrate
//!   `sin(0) e = 0` anyway).
//! - `beta_i1` is kept at 0. With a free sine amplitude the first harmonic
//!   `alpha_i1 cos(phi) + beta_i1 sin(phi)` can represent any phase offset, so the
//!   oscillator's phase is not tied to the signal's: the error can vanish with the
//!   amplitudes rotating instead of the phase locking, and `phi` may drift. With
//!   `beta_i1 = 0` the phase is defined: it locks with `alpha_i1 > 0` equal to the
//!   first-harmonic amplitude (the phase absorbs the sine part). The sine amplitudes
//!   of the higher harmonics (`c >= 2`, `M > 1`) follow eq. (8).
//! - `omega_i >= omega_min` is enforced by clamping after every integration step (the
//!   paper's constraint is `omega_i >= 0`; `omega_min` = 2 pi / 12 s by default, 0 gives the
//!   printed form): an oscillator driven by a non-periodic motion (the approach to a window)
//!   collapsed to 0, where its phase stands still, and took 12 s to lock again.
//! - With `amplitude_ref > 0` (default 0.08 m, the paper's circle) the coupling is
//!   `a amplitude_ref / max(|alpha_1|, amplitude_ref / 4)` instead of `a`: the pull `a e` is
//!   proportional to the amplitude, so small patterns locked slowly and `kappa` froze
//!   `Omega` before it had settled (README: deviations, with the measurements).
//! - Initial state: `phi_i = 0`, `omega_i = omega0` (parameter, default
//!   `2 pi 0.3` rad/s), every amplitude 0 except the DC term `alpha_i0`, which is
//!   set to the first position sample taken while learning (`hold` false). Starting
//!   the DC term at 0 would feed the absolute position (e.g. 0.5 m) into the coupling
//!   `a e sin(phi)` as a 25 rad/s^2 kick on `omega`; starting it at the first sample
//!   makes an axis without motion exactly stationary (`e = 0`), so its `omega` stays at
//!   `omega0`, which is what `frequency_extractor` needs to discard it. Not at the very
//!   first sample: in `diagrams/fig2.yaml` learning is held until the tool touches the
//!   surface, and the position learned is the tip in the estimated surface frame; for a
//!   door facing y the tip starts 0.35 m from the door, so a DC term set at t = 0 was
//!   0.35 m off when learning began and the in-plane oscillator collapsed to `omega_min`
//!   (`Omega` 67 % off, never taken over). From the first learning sample: 5.8 periods,
//!   0.9 % (README: deviations).
//! - The phases are wrapped to [0, 2 pi) (output `phi` too), which keeps their
//!   precision over hours.
//! - Integration: classical Runge-Kutta 4 over each tick, with `p` held over the
//!   tick, in sub-steps no longer than `max_step` (1 ms by default, so one sub-step
//!   at 1 kHz).
//! - With `kappa = 1` (`g = 0`) or `hold` true the state is not touched at all:
//!   bit-identical. `kappa` is clamped to [0, 1]. A non-finite `p` is ignored.
//!
//! # Ports (inputs all read in the update phase)
//! | port | dir | type | unit | |
//! |---|---|---|---|---|
//! | `p` | in | vec3 | m | position to follow |
//! | `kappa` | in | f64 | 1 | automation level; adaptation weighted by `1 - kappa` |
//! | `hold` | in | bool | | freeze everything while true |
//! | `omega` | out | vec3 | rad/s | frequencies `omega_i >= 0` |
//! | `phi` | out | vec3 | rad | phases, in [0, 2 pi) |
//! | `p_hat` | out | vec3 | m | estimate `p_hat` |
//! | `alpha0` | out | vec3 | m | DC terms `alpha_i0`: the DMP anchor `g` |
//!
//! # Parameters
//! | name | default | unit | |
//! |---|---|---|---|
//! | `a` | 50 (paper's `alpha`) | rad/(m s) | coupling of (5)-(6) |
//! | `eta` | 1 (paper) | 1/s | learning constant of (7)-(8) |
//! | `m` | 1 (paper) | | Fourier components `M` |
//! | `omega0` | 2 pi 0.3 | rad/s | initial frequency |
//! | `max_step` | 0.001 | s | longest integration sub-step |
//! | `omega_min` | 2 pi / 12 | rad/s | floor of every `omega_i` (paper: 0) |
//! | `amplitude_ref` | 0.08 | m | amplitude at which the coupling is `a` (0: always `a`) |

use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::f64::consts::TAU;

const PHI: usize = 0;
const OMEGA: usize = 1;
const A0: usize = 2;

/// Configuration of an [`AfoBank`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AfoConfig {
    /// Coupling `a` of eqs. (5)-(6), rad/(m s).
    pub a: f64,
    /// Learning constant `eta` of eqs. (7)-(8), 1/s.
    pub eta: f64,
    /// Number of Fourier components `M` (>= 1).
    pub m: usize,
    /// Initial frequency, rad/s.
    pub omega0: f64,
    /// Longest integration sub-step, s.
    pub max_step: f64,
    /// Smallest frequency an oscillator may reach, rad/s (the paper: 0).
    pub omega_min: f64,
    /// Amplitude at which the coupling is the printed `a`, m (0: `a` at every amplitude).
    pub amplitude_ref: f64,
}

/// Three adaptive frequency oscillators, eqs. (5)-(8). See the module docs.
///
/// Per-axis state layout: `[phi, omega, alpha_0..=alpha_M, beta_0..=beta_M]`.
#[derive(Clone, Debug, PartialEq)]
pub struct AfoBank {
    cfg: AfoConfig,
    x: [Vec<f64>; 3],
    /// `sin_cos(phi_i)` of the current state, computed once per integration step: the
    /// estimate `p_hat_i` (output) and the next step's first RK4 stage share it.
    sc: [(f64, f64); 3],
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    initialised: bool,
}

/// Length of one axis' state with `M = 1` (the paper's): `[phi, omega, alpha_0, alpha_1,
/// beta_0, beta_1]`, integrated on fixed-size arrays.
const N1: usize = A0 + 4;

/// `p_hat` of one axis from its state, with `(s1, c1) = sin_cos(phi)` given.
fn estimate_at(m: usize, x: &[f64], s1: f64, c1: f64) -> f64 {
    let (mut c_prev, mut s_prev, mut c, mut s) = (1.0, 0.0, 1.0, 0.0);
    let mut p_hat = 0.0;
    for h in 0..=m {
        p_hat += x[A0 + h] * c + x[A0 + m + 1 + h] * s;
        // cos((h+1) phi), sin((h+1) phi) by the Chebyshev recurrence.
        let (cn, sn) = if h == 0 { (c1, s1) } else { (2.0 * c1 * c - c_prev, 2.0 * c1 * s - s_prev) };
        (c_prev, s_prev, c, s) = (c, s, cn, sn);
    }
    p_hat
}

/// The coupling `a` of eqs. (5)-(6) for one axis: the printed constant, or with
/// `amplitude_ref > 0` scaled by `amplitude_ref / max(|alpha_1|, amplitude_ref / 4)`.
fn coupling(cfg: &AfoConfig, x: &[f64]) -> f64 {
    if cfg.amplitude_ref > 0.0 {
        let amp = x[A0 + 1].abs().max(0.25 * cfg.amplitude_ref);
        cfg.a * cfg.amplitude_ref / amp
    } else {
        cfg.a
    }
}

/// Time derivative of one axis' state, eqs. (5)-(8), with gate `g = 1 - kappa`.
/// `(s1, c1) = sin_cos(phi)` of `x` given (one sin_cos for the estimate and the coupling).
fn deriv(cfg: &AfoConfig, x: &[f64], p: f64, g: f64, (s1, c1): (f64, f64), dx: &mut [f64]) {
    let m = cfg.m;
    let e = p - estimate_at(m, x, s1, c1);
    let a = coupling(cfg, x);
    dx[PHI] = x[OMEGA] - g * a * e * s1; // eq. (5), gate on the coupling (module docs)
    dx[OMEGA] = -g * a * e * s1; // eq. (6)
    let (mut c_prev, mut s_prev, mut c, mut s) = (1.0, 0.0, 1.0, 0.0);
    for h in 0..=m {
        dx[A0 + h] = g * cfg.eta * c * e; // eq. (7)
                                          // eq. (8); beta_0 (sin 0 = 0) and beta_1 (absorbed by the phase) stay 0.
        dx[A0 + m + 1 + h] = if h >= 2 { g * cfg.eta * s * e } else { 0.0 };
        let (cn, sn) = if h == 0 { (c1, s1) } else { (2.0 * c1 * c - c_prev, 2.0 * c1 * s - s_prev) };
        (c_prev, s_prev, c, s) = (c, s, cn, sn);
    }
}

/// [`deriv`] for `M = 1` on a fixed-size state: the same operations in the same order
/// (bit for bit its result), the loops over the harmonics unrolled.
#[inline(always)]
fn deriv1(cfg: &AfoConfig, x: &[f64; N1], p: f64, g: f64, (s1, c1): (f64, f64), dx: &mut [f64; N1]) {
    // estimate_at with m = 1: c = 1, s = 0 for h = 0, then c1, s1.
    let mut p_hat = 0.0;
    p_hat += x[A0] * 1.0 + x[A0 + 2] * 0.0;
    p_hat += x[A0 + 1] * c1 + x[A0 + 3] * s1;
    let e = p - p_hat;
    let a = coupling(cfg, x);
    dx[PHI] = x[OMEGA] - g * a * e * s1; // eq. (5), gate on the coupling (module docs)
    dx[OMEGA] = -g * a * e * s1; // eq. (6)
    dx[A0] = g * cfg.eta * 1.0 * e; // eq. (7), c = 0
    dx[A0 + 1] = g * cfg.eta * c1 * e; // eq. (7), c = 1
    dx[A0 + 2] = 0.0; // beta_0 (sin 0 = 0)
    dx[A0 + 3] = 0.0; // beta_1 (absorbed by the phase)
}

/// One classical RK4 step of one axis with `M = 1` (as [`AfoBank::rk4`], bit for bit);
/// `sc` is `sin_cos(x[PHI])` on entry and of the new phase on return.
#[inline(always)]
fn rk4_1(cfg: &AfoConfig, x: &mut [f64; N1], sc: &mut (f64, f64), p: f64, g: f64, h: f64) {
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; N1], [0.0; N1], [0.0; N1], [0.0; N1]);
    deriv1(cfg, x, p, g, *sc, &mut k1);
    let tmp: [f64; N1] = std::array::from_fn(|j| x[j] + 0.5 * h * k1[j]);
    deriv1(cfg, &tmp, p, g, tmp[PHI].sin_cos(), &mut k2);
    let tmp: [f64; N1] = std::array::from_fn(|j| x[j] + 0.5 * h * k2[j]);
    deriv1(cfg, &tmp, p, g, tmp[PHI].sin_cos(), &mut k3);
    let tmp: [f64; N1] = std::array::from_fn(|j| x[j] + h * k3[j]);
    deriv1(cfg, &tmp, p, g, tmp[PHI].sin_cos(), &mut k4);
    for j in 0..N1 {
        x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    x[OMEGA] = x[OMEGA].max(cfg.omega_min); // omega_i >= 0 (paper), here >= omega_min
    x[PHI] = x[PHI].rem_euclid(TAU);
    *sc = x[PHI].sin_cos();
}

impl AfoBank {
    /// A bank in its initial state (DC terms set by the first sample).
    pub fn new(cfg: AfoConfig) -> Self {
        let n = A0 + 2 * (cfg.m + 1);
        let mut x0 = vec![0.0; n];
        x0[OMEGA] = cfg.omega0;
        Self {
            cfg,
            x: [x0.clone(), x0.clone(), x0],
            sc: [0f64.sin_cos(); 3],
            k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            tmp: vec![0.0; n],
            initialised: false,
        }
    }

    /// Advances the bank by `dt` with position `p` held, automation level `kappa`
    /// and `hold`. See the module docs for what freezes the state.
    pub fn step(&mut self, dt: f64, p: &[f64], kappa: f64, hold: bool) {
        if !p.iter().all(|v| v.is_finite()) {
            return;
        }
        // The DC terms start at the first sample taken while learning (module docs).
        if !self.initialised && !hold {
            for (x, pi) in self.x.iter_mut().zip(p) {
                x[A0] = *pi;
            }
            self.initialised = true;
        }
        let g = 1.0 - kappa.clamp(0.0, 1.0);
        if hold || g == 0.0 || dt.is_nan() || dt <= 0.0 {
            return;
        }
        let n_sub = (dt / self.cfg.max_step).ceil().max(1.0) as usize;
        let h = dt / n_sub as f64;
        for (axis, pi) in p.iter().enumerate().take(3) {
            if self.cfg.m == 1 {
                let cfg = self.cfg;
                let x: &mut [f64; N1] = (&mut self.x[axis][..]).try_into().expect("M = 1 state");
                for _ in 0..n_sub {
                    rk4_1(&cfg, x, &mut self.sc[axis], *pi, g, h);
                }
            } else {
                for _ in 0..n_sub {
                    self.rk4(axis, *pi, g, h);
                }
            }
        }
    }

    fn rk4(&mut self, axis: usize, p: f64, g: f64, h: f64) {
        let cfg = self.cfg;
        let x = &mut self.x[axis];
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp;
        deriv(&cfg, x, p, g, self.sc[axis], k1);
        for ((t, xi), ki) in tmp.iter_mut().zip(x.iter()).zip(k1.iter()) {
            *t = xi + 0.5 * h * ki;
        }
        deriv(&cfg, tmp, p, g, tmp[PHI].sin_cos(), k2);
        for ((t, xi), ki) in tmp.iter_mut().zip(x.iter()).zip(k2.iter()) {
            *t = xi + 0.5 * h * ki;
        }
        deriv(&cfg, tmp, p, g, tmp[PHI].sin_cos(), k3);
        for ((t, xi), ki) in tmp.iter_mut().zip(x.iter()).zip(k3.iter()) {
            *t = xi + h * ki;
        }
        deriv(&cfg, tmp, p, g, tmp[PHI].sin_cos(), k4);
        for (j, xi) in x.iter_mut().enumerate() {
            *xi += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        x[OMEGA] = x[OMEGA].max(cfg.omega_min); // omega_i >= 0 (paper), here >= omega_min
        x[PHI] = x[PHI].rem_euclid(TAU);
        self.sc[axis] = x[PHI].sin_cos();
    }

    /// Frequency `omega_i` (rad/s).
    pub fn omega(&self, i: usize) -> f64 {
        self.x[i][OMEGA]
    }

    /// Phase `phi_i` in [0, 2 pi).
    pub fn phi(&self, i: usize) -> f64 {
        self.x[i][PHI]
    }

    /// Cosine amplitude `alpha_ic` (`c = 0` is the DC term).
    pub fn alpha(&self, i: usize, c: usize) -> f64 {
        self.x[i][A0 + c]
    }

    /// Sine amplitude `beta_ic`.
    pub fn beta(&self, i: usize, c: usize) -> f64 {
        self.x[i][A0 + self.cfg.m + 1 + c]
    }

    /// Estimate `p_hat_i` (m).
    pub fn p_hat(&self, i: usize) -> f64 {
        let (s1, c1) = self.sc[i];
        estimate_at(self.cfg.m, &self.x[i], s1, c1)
    }

    /// The whole state of axis `i`: `[phi, omega, alpha_0..=alpha_M, beta_0..=beta_M]`.
    pub fn state(&self, i: usize) -> &[f64] {
        &self.x[i]
    }
}

params! {
    /// Parameters of [`AfoBankBlock`].
    pub struct AfoBankParams {
        /// Coupling `a` of eqs. (5)-(6) (the paper's `alpha = 50`), rad/(m s).
        a: f64 = 50.0, "rad/(m s)";
        /// Learning constant `eta` of eqs. (7)-(8) (paper: 1).
        eta: f64 = 1.0, "1/s";
        /// Number of Fourier components `M` (paper: 1): the DC term and M harmonics.
        m: usize = 1, "1";
        /// Initial frequency of every oscillator.
        omega0: f64 = TAU * 0.3, "rad/s";
        /// Longest integration sub-step (RK4 sub-steps per tick = ceil(dt / max_step)).
        max_step: f64 = 0.001, "s";
        /// Smallest frequency of every oscillator (the paper: 0). An oscillator driven by a
        /// non-periodic motion (an approach, a grab) can collapse to 0, and from there its
        /// phase stands still and it takes 10 s to lock again (module docs). 2 pi / 12 s:
        /// task periods up to 12 s.
        omega_min: f64 = TAU / 12.0, "rad/s";
        /// The coupling is `a amplitude_ref / max(|alpha_1|, amplitude_ref / 4)`: eqs. (5)-(6)
        /// pull the phase and the frequency by `a e`, proportional to the pattern's amplitude,
        /// so a 3 cm circle locks 2.7 times slower than the paper's 8 cm one and kappa rises
        /// before Omega has settled. Scaled by the learned first-harmonic amplitude, the
        /// locking rate is the paper's at every size. 0: the printed constant `a`.
        amplitude_ref: f64 = 0.08, "m";
    }
}

/// `afo_bank` block: eqs. (5)-(8). See the module docs for ports and parameters.
pub struct AfoBankBlock {
    core: AfoBank,
}

const IN_P: usize = 0;
const IN_KAPPA: usize = 1;
const IN_HOLD: usize = 2;

impl BlockKind for AfoBankBlock {
    const KIND: &'static str = "afo_bank";
    const SUMMARY: &'static str =
        "adaptive frequency oscillators per axis, adaptation weighted by 1 - kappa (eqs. 5-8)";
    type Params = AfoBankParams;

    fn build(p: AfoBankParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("a", p.a)?;
        check::positive("eta", p.eta)?;
        check::at_least("m", p.m, 1)?;
        check::at_most("m", p.m, limits::MAX_KERNELS, "limits::MAX_KERNELS")?;
        check::non_negative("omega0", p.omega0)?;
        check::max_step("max_step", p.max_step, _ctx.dt)?;
        let omega_min = check::non_negative("omega_min", p.omega_min)?;
        let cfg = AfoConfig {
            a: p.a,
            eta: p.eta,
            m: p.m,
            omega0: p.omega0,
            max_step: p.max_step,
            omega_min,
            amplitude_ref: check::non_negative("amplitude_ref", p.amplitude_ref)?,
        };
        Ok(Self { core: AfoBank::new(cfg) })
    }
}

impl Block for AfoBankBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("p", PortType::Vec3, "m", "position to follow"),
            InputPort::state("kappa", PortType::F64, "1", "automation level; adaptation weighted by 1 - kappa"),
            InputPort::state("hold", PortType::Bool, "", "freeze everything while true"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("omega", PortType::Vec3, "rad/s", "oscillator frequencies (>= 0)"),
            OutputPort::new("phi", PortType::Vec3, "rad", "oscillator phases in [0, 2 pi)"),
            OutputPort::new("p_hat", PortType::Vec3, "m", "Fourier estimate of p"),
            OutputPort::new("alpha0", PortType::Vec3, "m", "DC terms alpha_i0: the DMP anchor g"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let c = &self.core;
        y.set_slice(0, &[c.omega(0), c.omega(1), c.omega(2)]);
        y.set_slice(1, &[c.phi(0), c.phi(1), c.phi(2)]);
        y.set_slice(2, &[c.p_hat(0), c.p_hat(1), c.p_hat(2)]);
        y.set_slice(3, &[c.alpha(0, 0), c.alpha(1, 0), c.alpha(2, 0)]);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.step(tick.dt, u.slice(IN_P), u.f64(IN_KAPPA), u.bool(IN_HOLD));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;

    const WX: f64 = TAU * 0.45;
    const WY: f64 = TAU * 0.2;

    /// x: 8 cm sine at 0.45 Hz; y: 0.4 m offset plus a 5 cm cosine at 0.2 Hz
    /// (so the first sample is off the offset); z: no motion.
    fn signal(t: f64) -> Vector3<f64> {
        Vector3::new(0.08 * (WX * t).sin(), 0.4 + 0.05 * (WY * t).cos(), 0.25)
    }

    fn default_core() -> AfoBank {
        let d = AfoBankParams::default();
        AfoBank::new(AfoConfig {
            a: d.a,
            eta: d.eta,
            m: d.m,
            omega0: d.omega0,
            max_step: d.max_step,
            omega_min: d.omega_min,
            amplitude_ref: d.amplitude_ref,
        })
    }

    #[test]
    fn learns_frequencies_and_offset_through_the_harness() {
        let mut h = Harness::with_defaults::<AfoBankBlock>(0.001);
        // The slowest mode is the coupling of the DC term with the frequency on the
        // axis with an offset (a decaying ~10 s oscillation of omega_y: 1.4 % off
        // after 40 s, 0.5 % after 60 s, 0.1 % after 90 s).
        for _ in 0..90_000 {
            let t = h.time();
            h.set_vec3("p", signal(t)).tick();
        }
        let w = h.vec3("omega");
        let g = h.vec3("alpha0");
        eprintln!(
            "AFO after 90 s: omega_x err {:.2e} rel, omega_y err {:.2e} rel, alpha_y0 err {:.2e} rel",
            (w.x - WX).abs() / WX,
            (w.y - WY).abs() / WY,
            (g.y - 0.4).abs() / 0.4
        );
        assert!((w.x - WX).abs() < 0.01 * WX, "omega_x {} vs {WX}", w.x);
        assert!((w.y - WY).abs() < 0.01 * WY, "omega_y {} vs {WY}", w.y);
        // The idle axis never moves from omega0.
        assert_eq!(w.z, TAU * 0.3);
        assert!((g.y - 0.4).abs() < 0.004, "alpha_y0 {}", g.y);
        assert!(g.x.abs() < 0.004 && g.z == 0.25, "{g}");
        // p_hat follows p (the estimate at the last tick's start).
        let err = (h.vec3("p_hat") - signal(h.time() - 0.001)).norm();
        assert!(err < 2e-3, "|p - p_hat| = {err}");
    }

    /// The general RK4 step of one axis on a `Vec` state, `sin_cos` of every stage's phase
    /// computed afresh (what `AfoBank::rk4` was before the `M = 1` path and the shared
    /// `sin_cos`).
    fn reference_rk4(cfg: &AfoConfig, x: &mut [f64], p: f64, g: f64, h: f64) {
        let n = x.len();
        let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        deriv(cfg, x, p, g, x[PHI].sin_cos(), &mut k1);
        let t: Vec<f64> = x.iter().zip(&k1).map(|(xi, ki)| xi + 0.5 * h * ki).collect();
        deriv(cfg, &t, p, g, t[PHI].sin_cos(), &mut k2);
        let t: Vec<f64> = x.iter().zip(&k2).map(|(xi, ki)| xi + 0.5 * h * ki).collect();
        deriv(cfg, &t, p, g, t[PHI].sin_cos(), &mut k3);
        let t: Vec<f64> = x.iter().zip(&k3).map(|(xi, ki)| xi + h * ki).collect();
        deriv(cfg, &t, p, g, t[PHI].sin_cos(), &mut k4);
        for (j, xi) in x.iter_mut().enumerate() {
            *xi += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        x[OMEGA] = x[OMEGA].max(cfg.omega_min);
        x[PHI] = x[PHI].rem_euclid(TAU);
    }

    #[test]
    fn the_fixed_size_paths_are_the_general_step_bit_for_bit() {
        for m in [1, 2] {
            let cfg = AfoConfig { m, ..default_core().cfg };
            let mut c = AfoBank::new(cfg);
            let mut x: Vec<Vec<f64>> = (0..3).map(|i| c.state(i).to_vec()).collect();
            let dt = 0.001;
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let p = signal(t) + Vector3::new(0.01 * (7.0 * t).sin(), 0.0, 0.0);
                let kappa = if k < 12_000 { 0.0 } else { 0.4 + 0.5 * (t - 12.0).sin().abs() };
                c.step(dt, p.as_slice(), kappa, false);
                for (i, xi) in x.iter_mut().enumerate() {
                    if k == 0 {
                        xi[A0] = p[i];
                    }
                    reference_rk4(&cfg, xi, p[i], 1.0 - kappa, dt);
                    let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(c.state(i)), bits(xi), "m {m}, axis {i}, tick {k}");
                    let (s1, c1) = xi[PHI].sin_cos();
                    assert_eq!(c.p_hat(i).to_bits(), estimate_at(m, xi, s1, c1).to_bits());
                }
            }
        }
    }

    #[test]
    fn kappa_one_freezes_bit_for_bit_and_learning_resumes() {
        let mut c = default_core();
        let dt = 0.001;
        for k in 0..10_000 {
            c.step(dt, signal(k as f64 * dt).as_slice(), 0.0, false);
        }
        let frozen = c.clone();
        for k in 10_000..15_000 {
            c.step(dt, (signal(k as f64 * dt) * 1.5).as_slice(), 1.0, false);
        }
        assert_eq!(c, frozen);
        // kappa above 1 is clamped: frozen too.
        c.step(dt, signal(0.3).as_slice(), 1.7, false);
        assert_eq!(c, frozen);
        // hold freezes whatever kappa.
        for k in 0..1000 {
            c.step(dt, signal(k as f64 * dt).as_slice(), 0.0, true);
        }
        assert_eq!(c, frozen);
        // Learning resumes as soon as kappa drops.
        c.step(dt, signal(15.0).as_slice(), 0.5, false);
        assert_ne!(c.state(0), frozen.state(0));
        assert_ne!(c.state(1), frozen.state(1));
    }

    #[test]
    fn kappa_one_freezes_the_block_outputs() {
        let mut h = Harness::with_defaults::<AfoBankBlock>(0.001);
        for _ in 0..5000 {
            let t = h.time();
            h.set_vec3("p", signal(t)).tick();
        }
        h.set_f64("kappa", 1.0).tick();
        let before: Vec<f64> = ["omega", "phi", "p_hat", "alpha0"].iter().flat_map(|n| h.get(n).to_vec()).collect();
        for _ in 0..3000 {
            let t = h.time();
            h.set_vec3("p", signal(t) * 2.0).tick();
        }
        let after: Vec<f64> = ["omega", "phi", "p_hat", "alpha0"].iter().flat_map(|n| h.get(n).to_vec()).collect();
        assert_eq!(before, after);
    }

    #[test]
    fn the_dc_terms_start_at_the_first_sample_taken_while_learning() {
        let mut c = default_core();
        // Held (the approach): nothing is learned, not even the DC terms.
        for _ in 0..100 {
            c.step(0.001, &[0.1, 0.35, 0.1], 0.0, true);
        }
        let held = default_core();
        assert_eq!(c.state(1), held.state(1));
        // The first sample while learning sets them.
        c.step(0.001, &[0.02, -0.01, 0.003], 0.0, false);
        assert_eq!((c.alpha(0, 0), c.alpha(1, 0), c.alpha(2, 0)), (0.02, -0.01, 0.003));
        // And only that one: a hold again and a new position do not reset them.
        c.step(0.001, &[0.5, 0.5, 0.5], 0.0, true);
        c.step(0.001, &[0.3, 0.3, 0.3], 0.0, false);
        assert!((c.alpha(1, 0) - -0.01).abs() < 1e-3, "{}", c.alpha(1, 0));
    }

    #[test]
    fn omega_never_below_its_floor() {
        // An abrupt 0.5 m step after a sine drives the coupling hard: the frequencies reach the
        // floor (the default 2 pi / 12 s, and the paper's 0) and never go below it.
        for floor in [AfoBankParams::default().omega_min, 0.0] {
            let mut c = AfoBank::new(AfoConfig { omega_min: floor, ..default_core().cfg });
            let dt = 0.001;
            let mut min = f64::INFINITY;
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let v = if t < 3.0 { 0.05 * (3.0 * t).sin() } else { 0.5 + 0.2 * (0.7 * t).sin().signum() };
                c.step(dt, &[v, -v, 0.0], 0.0, false);
                min = min.min(c.omega(0)).min(c.omega(1));
            }
            assert_eq!(min, floor);
            assert!(c.omega(0).is_finite() && c.omega(1).is_finite());
        }
    }

    #[test]
    fn coarse_ticks_use_substeps() {
        // At 100 Hz (10 RK4 sub-steps per tick) the frequencies still converge.
        let mut h = Harness::with_defaults::<AfoBankBlock>(0.01);
        for _ in 0..6000 {
            let t = h.time();
            h.set_vec3("p", signal(t)).tick();
        }
        let w = h.vec3("omega");
        assert!((w.x - WX).abs() < 0.01 * WX && (w.y - WY).abs() < 0.01 * WY, "{w}");
    }

    #[test]
    fn higher_harmonics_learn_a_two_tone_signal() {
        let cfg = AfoConfig { m: 3, ..default_core().cfg };
        let mut c = AfoBank::new(cfg);
        let dt = 0.001;
        let w = 2.0;
        let p = |t: f64| 0.1 * (w * t).cos() + 0.03 * (2.0 * w * t + 0.5).sin();
        for k in 0..80_000 {
            c.step(dt, &[p(k as f64 * dt), 0.0, 0.0], 0.0, false);
        }
        assert!((c.omega(0) - w).abs() < 0.01 * w, "{}", c.omega(0));
        let amp2 = c.alpha(0, 2).hypot(c.beta(0, 2));
        assert!((amp2 - 0.03).abs() < 0.003, "second harmonic {amp2}");
        assert_eq!(c.beta(0, 1), 0.0);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let e = AfoBankBlock::build(AfoBankParams { m: 0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("m"));
        let e = AfoBankBlock::build(AfoBankParams { a: -1.0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("a"));
    }
}

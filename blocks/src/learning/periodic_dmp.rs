//! `periodic_dmp`: a periodic dynamic movement primitive that learns the
//! demonstrated path online and reproduces it, eqs. (10)-(15).
//!
//! # Equations
//! - canonical system: `dPhi/dt = Omega`, `Phi(0) = 0` (one phase for all axes);
//! - eq. (10): `dz/dt = Omega (a_y (beta_y (g - p_d) - z) + sum_j w_j Psi_j(Phi) / sum_j Psi_j(Phi))`;
//! - eq. (11): `dp_d/dt = Omega z`;
//! - basis `Psi_j = exp(h (cos(Phi - c_j) - 1))`, `c_j = 2 pi (j - 1)/N` (see
//!   [`super::basis`] for `h`);
//! - eqs. (12)-(13): per-kernel RLS of the weights, forgetting factor `lambda` per tick at
//!   `omega_ref` and `lambda^(Omega / omega_ref)` per tick at any other `Omega` (below);
//! - eq. (14): error `e_j = (1 - kappa)(f_s - w_j)`;
//! - eq. (15): target `f_s = pdd/Omega^2 - a_y (beta_y (g - p) - pd/Omega)`.
//!
//! # Filters (demonstration velocity and acceleration)
//! `p`, `pd` and `pdd` in eq. (15) come from a degree-4 Savitzky-Golay fit over a
//! centred window of `filter_window` seconds (default 0.2 s, 201 samples at 1 kHz;
//! [`super::savgol`]). A centred filter has no phase lag: its estimate belongs to
//! the sample `m = filter_window / (2 dt)` ticks old, so the block keeps the phase
//! `Phi` and `Omega` of the last `2m + 1` ticks and learns each target at the phase
//! (and with the `Omega`) of its own sample. Learning therefore runs 0.1 s behind
//! the demonstration, without the lag or amplitude bias a causal low-pass filter
//! would bake into the learned path (a 10 Hz third-order low-pass would shift a
//! 0.4 Hz circle by 48 ms, about 1.2 cm at 0.25 m/s). The smoothed `p` (not the raw
//! sample) enters eq. (15) too, so all three terms are consistent. The anchor `g`
//! and `kappa` are the current ones.
//!
//! # Guards and details
//! - `Omega < omega_min` (default 0.1 rad/s, also 0 and non-finite): eq. (15)
//!   divides by `Omega`, so no target is formed and the RLS is not updated; the
//!   phase and the DMP still advance with `Omega` (clamped to >= 0).
//! - `kappa = 1`: the weights are not touched (bit-identical, [`super::basis`]);
//!   learning resumes as soon as `kappa < 1`. `kappa` is clamped to [0, 1].
//! - `hold` true: `Phi`, `z`, `p_d` and the weights are frozen; the filter history
//!   is discarded, so learning resumes `2m + 1` ticks after `hold` drops (never
//!   from a window that straddles the pause).
//! - Initial state: `Phi = 0`, `z = 0`, `p_d` = the first position sample, weights
//!   0 (so the first output, before any sample, is `p_d = 0`).
//! - `Phi` is wrapped to [0, 2 pi) (output `Phi` too).
//! - Integration of (10)-(11) and the phase: Runge-Kutta 4 with `Omega` and `g`
//!   held over the tick, sub-steps no longer than `max_step`.
//! - `v_d = Omega z` (eq. 11) uses the `Omega` of the last update.
//!
//! # The RLS memory in periods (a deviation from the printed eq. (13))
//! The paper's `lambda = 0.999` per 1 kHz tick is a memory of 1 s: a third of its 3 s
//! period, but a sixth of a 6 s one, where a kernel is refitted from its current visit
//! only (below). With `omega_ref` (default 2 pi / 3 rad/s) the forgetting per tick is
//! `lambda^(Omega / omega_ref)`: the paper's value at its 3 s period, and the same
//! fraction of a period at every other (2 s at a 6 s period). Measured on the envelope
//! sweep (README: deviations): a 6 s ellipse's Omega error 47 % -> 12 %, a 3 cm circle's
//! 35 % -> 16 % (both with eq. (4) seeing the in-plane force). `omega_ref = 0` is the
//! printed, per-tick form.
//!
//! # The anchor held (a deviation: the printed eqs. (10), (15) take `g` as it comes)
//! Eq. (15) learns a kernel relative to the anchor `g` of its learning instant and eq. (10)
//! reproduces it relative to `g` now, so while learning `p_d(t) ~ p(t - T) + g(t) - g(t - T)`:
//! every move of `g` goes straight into `p_d`. Fed the oscillators' DC terms
//! (`diagrams/fig2.yaml`: `centre.alpha0`), `g` moves whenever they are off their lock:
//! - after a grab the new pattern unlocks them and `g` swung by up to 4 cm for 1.5 periods
//!   (`wipe.yaml`: `g_x` 512-569 mm). With the exact new `Omega` fed to the DMP from the grab
//!   on, it tracked the figure-8 2.5 periods after the grab (kappa 0.99 after 3.98 periods); with
//!   `g` fixed, 1.5 periods after it (3.05; the 5 grabs of the envelope: 3.6-4.2 -> 2.7-3.5);
//! - with the tool still or slow (the approach with F/T noise, a person holding still) the DC
//!   terms follow `p`, `p_d` follows `g`, eq. (4)'s tracking error vanished without any pattern
//!   learned, and kappa reached 1 before the demonstration (the sweep's noise scenarios).
//!
//! With `latch_g` (the default) `g` is the demonstrated position `p` at the first step out of
//! `hold` (the tool where the demonstration starts, on the surface) and is then held: the
//! weights carry where the pattern is relative to it, and only a learned pattern brings `p_d`
//! onto `p`; the `g` input is not read. `latch_g = false` is the printed form (the input at
//! every tick). Why `p` and not the input's value then: in `diagrams/fig2.yaml` the
//! oscillators are held with the DMP until the first touch, so at the first step out of `hold`
//! their DC terms are still 0 (they start at their first learning sample, one tick later): a
//! `g` latched from the input was the base frame's origin, 0.6 m from the tool, `p_d` ran
//! towards it for the first second of every demonstration (the figure-4 path drew a line
//! towards (0, 0)) and the weights had to carry that offset.
//!
//! # Reproduction from completed visits (a deviation: the printed eq. (10) mixes the weights as they are)
//! While learning, eq. (13)'s memory of a third of a period refits each kernel from its current
//! visit, and the learning step (0.1 s behind the phase, the filter's half window) is still
//! inside the kernels just behind the reproduced phase: eq. (10) mixed their half-refitted weights
//! (a weighted mean of the first part of their visit only, a phase lag) and `p_d` deformed there
//! (the figure-8 below: 5.4 mm RMS while learning, 1.5 mm frozen). With `complete_visits` (the
//! default) eq. (10) mixes `shown`: each kernel's weights as its last completed visit left them,
//! copied from the RLS whenever the learning step's activation of the kernel is below
//! [`VISIT_EDGE`] (0.01, about 3 standard deviations past its centre). The RLS itself, eqs.
//! (12)-(14), is unchanged. Measured after the envelope's grabs (`periods2`: in eq. (4)'s bracket
//! the tracking error `e / lambda_1` while kappa rose from 0 fell from 0.2-0.35 to 0.03-0.1, and
//! the bracket rose from 0.7-0.8 to 0.9-0.96): `grab60_figure8_T3.0` 4.35 -> 3.73 periods to
//! kappa 0.99. `complete_visits = false` is the printed form.
//!
//! # Replay after a phase slip (a deviation: not in the paper)
//! The weights hold the demonstration along the phase `Phi`, which integrates `Omega`. When
//! `Omega` changes (after a grab eq. (9)'s or `reseeded_frequency`'s estimate moved 10-30 % within
//! a period and then settled), the last period was laid on the phase at the old rate, eq. (10)
//! replays it stretched, `|p_d - p|` stays at 2-6 lambda_1 and eq. (4)'s bracket negative for
//! another period after `Omega` is right (measured: `e` 25-30 mm, then 4-7, 0.75-1 period after
//! `Omega` settled). So each learning step keeps its smoothed `[p, pd, pdd]`, its phase and its
//! gate `1 - kappa` ([`super::dmp_history`], `replay_period_max` = 8 s of them, allocated at build).
//! If over the last period `T = 2 pi / Omega` of samples the phase advanced by more than
//! `replay` (0.01) periods more or less than `Omega T`, that period's samples are given the phases
//! the current `Omega` gives them back from the newest sample and learned again in order (eqs.
//! (12)-(15) with this `Omega`, their own gates), then every kernel is shown. A steady `Omega`,
//! right or wrong, never replays (the phase advanced exactly `Omega T`); a replay costs one period
//! of RLS steps in one tick (about 3000-6000, no allocation), and it happens only while learning
//! (`kappa < 1`) after a change of `Omega`. Nothing here makes `p_d` follow `p` with a wrong
//! `Omega`: the replay stretches the last period by the current `Omega`, so only a right `Omega`
//! makes `p_d(t) ~ p(t - T)` of the person's period `T`. Measured (envelope, with completed
//! visits): first demonstrations 5.47 -> 4.74 periods, grabs `grab60_ellipse_T3.5` 4.60 -> 3.44,
//! `wipe` 3.73 -> 3.33 (README: deviations). `replay = 0` is the printed form.
//!
//! # The RLS is not what is slow after a grab (measured)
//! Eq. (13) runs at `kappa = 1` too (only the error (14) is gated), so `P_j` stays at its
//! periodic steady state however long the task ran alone: just before a kernel's visit
//! `P_j` = 0.25 / 0.17 / 0.13 / 0.08 at 2 / 3 / 4 / 6 s periods (the memory in periods below), and
//! the visits before weigh 6-7 % of its information after the visit: each visit refits a kernel,
//! one period refits the DMP. A covariance reset at a grab would change nothing.
//!
//! # Behaviour worth knowing (measured, 1 kHz, printed per-tick `lambda`)
//! - `lambda` applies per RLS update, i.e. per tick: 0.999 at 1 kHz is a memory of
//!   about 1 s. For periods above ~3 s a kernel is fitted almost only from its
//!   current visit (the previous one weighs `lambda^(T/dt)`, 2 % at 0.25 Hz), so while
//!   learning the kernels just behind the phase are refitted mid-visit and `p_d`
//!   deforms there: a 0.15 x 0.075 m figure-8 at 0.25 Hz is tracked to 5.4 mm RMS
//!   while learning and 1.5 mm once frozen (1.1 mm while learning at 0.4 Hz, 1.2 mm
//!   with `lambda = 0.9999`). When `kappa` jumps to 1 the kernels then being visited
//!   keep that mid-visit fit, which is most of the frozen error near that phase (printed
//!   form; with `complete_visits` eq. (10) keeps showing their last completed visit).
//! - With `0 < kappa < 1` held, eq. (14) scales the gain while eq. (13) still
//!   accumulates information at the full rate, so each weight settles on a mean
//!   weighted toward the start of its kernel's visit (a phase lag). Ramping `kappa`
//!   from 0 to 1 over one period instead of jumping raised the reproduction error of
//!   a 0.1 m circle at 0.4 Hz from 1.07 to 1.56 mm (with `h = 150`).
//!
//! # Ports (inputs all read in the update phase)
//! | port | dir | type | unit | |
//! |---|---|---|---|---|
//! | `Omega` | in | f64 | rad/s | fundamental frequency (from `frequency_extractor`) |
//! | `p` | in | vec3 | m | demonstrated position |
//! | `g` | in | vec3 | m | anchor (from `afo_bank.alpha0`; not read with `latch_g`, whose anchor is `p` at the first step out of `hold`) |
//! | `kappa` | in | f64 | 1 | automation level; learning weighted by `1 - kappa` |
//! | `hold` | in | bool | | freeze phase, state and weights |
//! | `p_d` | out | vec3 | m | DMP position |
//! | `v_d` | out | vec3 | m/s | DMP velocity |
//! | `Phi` | out | f64 | rad | canonical phase in [0, 2 pi) (to `force_rbf.Phi`) |
//!
//! # Parameters
//! | name | default | unit | |
//! |---|---|---|---|
//! | `n` | 30 (paper) | | basis functions `N` |
//! | `h` | 300 (= 10 N) | 1 | kernel width (see [`super::basis`]) |
//! | `a_y` | 20 (paper) | 1 | |
//! | `beta_y` | 5 (paper) | 1 | |
//! | `lambda` | 0.999 (paper) | 1 | RLS forgetting factor, per tick at `omega_ref` |
//! | `omega_ref` | 2 pi / 3 | rad/s | `Omega` at which `lambda` is per tick (0: per tick always) |
//! | `rls_p0` | 1 | 1 | initial and maximal inverse covariance `P_j` |
//! | `filter_window` | 0.2 | s | Savitzky-Golay window |
//! | `omega_min` | 0.1 | rad/s | slowest `Omega` that is learned from |
//! | `max_step` | 0.001 | s | longest integration sub-step |
//! | `latch_g` | true | | the anchor `g` held from the first step out of `hold` (above) |
//! | `complete_visits` | true | | eq. (10) mixes each kernel's weights from its last completed visit (above) |
//! | `replay` | 0.01 | 1 | phase slip over a period, in periods, above which the period is learned again (0: never) |
//! | `replay_period_max` | 8 | s | longest period the replay keeps samples of |

use super::basis::{normalized_mix, normalized_mix_in, CachedBasis, KernelRls, PeriodicBasis};
use super::dmp_history::{LearnHistory, LearnSample};
use super::savgol::SavitzkyGolay;
use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::f64::consts::TAU;

/// Configuration of a [`PeriodicDmp`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DmpConfig {
    /// Number of basis functions `N`.
    pub n: usize,
    /// Kernel width `h`.
    pub h: f64,
    /// Gain `a_y` of eq. (10).
    pub a_y: f64,
    /// Gain `beta_y` of eq. (10).
    pub beta_y: f64,
    /// RLS forgetting factor `lambda`, eq. (13).
    pub lambda: f64,
    /// Initial and maximal `P_j`.
    pub rls_p0: f64,
    /// Savitzky-Golay half-width, samples (>= 3).
    pub half_width: usize,
    /// Sample period the filter is designed for, s.
    pub dt: f64,
    /// Slowest `Omega` learned from, rad/s.
    pub omega_min: f64,
    /// Longest integration sub-step, s.
    pub max_step: f64,
    /// Frequency at which `lambda` is the forgetting per tick, rad/s (0: per tick at any `Omega`).
    pub omega_ref: f64,
    /// The anchor `g` is `p` at the first step out of `hold`, then held (the input unread).
    pub latch_g: bool,
    /// Eq. (10) reproduces each kernel's weight from its last completed visit (module docs).
    pub complete_visits: bool,
    /// Phase slip over the last period, in periods, above which that period is replayed at
    /// the current `Omega` (0: never).
    pub replay: f64,
    /// Learning samples kept for the replay (ticks; the longest period replayed).
    pub history: usize,
}

/// A kernel's visit by the learning step is complete once its activation at the learning
/// phase is below this (about 3 standard deviations past its centre).
pub const VISIT_EDGE: f64 = 0.01;

/// The DMP state integrated by eqs. (10)-(11): `[Phi, z (3), p_d (3)]`.
type State = [f64; 7];

/// Pure core of the periodic DMP. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicDmp {
    cfg: DmpConfig,
    /// The basis at the integration's stages (the next tick's first stage is this
    /// tick's last phase: see [`Self::integrate`]).
    basis: CachedBasis,
    /// The same basis at the learning step's phase (its own cache, so the learning
    /// step does not evict the stages').
    learn_basis: CachedBasis,
    rls: KernelRls,
    /// The weights eq. (10) reproduces (axis-major, as the RLS's): with `complete_visits`,
    /// each kernel's RLS weights as its last completed visit left them; else unused.
    shown: Vec<f64>,
    /// The learning samples of the last `history` ticks (for the replay).
    hist: LearnHistory,
    /// Replays done (for inspection and tests).
    replays: u64,
    sg: SavitzkyGolay,
    x: State,
    omega: f64,
    ring_p: [Vec<f64>; 3],
    ring_phi: Vec<f64>,
    ring_omega: Vec<f64>,
    /// Next ring index to write (the oldest sample once full).
    head: usize,
    /// Consecutive samples in the ring since the last reset (saturates at the length).
    valid: usize,
    initialised: bool,
    /// The latched anchor (with `latch_g`, from the first step out of `hold`).
    anchor: Option<[f64; 3]>,
    /// The `Omega` the RLS's forgetting factor was last set for.
    lambda_omega: Option<f64>,
}

/// Derivative of the DMP state, eqs. (10)-(11) and the canonical system.
fn deriv(cfg: &DmpConfig, basis: &mut CachedBasis, w: &[f64], omega: f64, g: &[f64], x: &State) -> State {
    let (psi, win) = basis.activations(x[0]);
    let mut f = [0.0; 3];
    normalized_mix_in(psi, win, w, &mut f);
    let mut dx = [0.0; 7];
    dx[0] = omega;
    for i in 0..3 {
        let (z, p_d) = (x[1 + i], x[4 + i]);
        dx[1 + i] = omega * (cfg.a_y * (cfg.beta_y * (g[i] - p_d) - z) + f[i]); // eq. (10)
        dx[4 + i] = omega * z; // eq. (11)
    }
    dx
}

impl PeriodicDmp {
    /// A DMP in its initial state, or `None` if the filter cannot be designed
    /// (`half_width < 3` or a bad `dt`).
    pub fn new(cfg: DmpConfig) -> Option<Self> {
        let sg = SavitzkyGolay::new(cfg.half_width, cfg.dt)?;
        let len = sg.len();
        Some(Self {
            basis: CachedBasis::new(PeriodicBasis::new(cfg.n, cfg.h)),
            learn_basis: CachedBasis::new(PeriodicBasis::new(cfg.n, cfg.h)),
            rls: KernelRls::new(3, cfg.n, cfg.lambda, cfg.rls_p0),
            shown: vec![0.0; 3 * cfg.n],
            hist: LearnHistory::new(if cfg.replay > 0.0 { cfg.history } else { 1 }),
            replays: 0,
            sg,
            x: [0.0; 7],
            omega: 0.0,
            ring_p: [vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            ring_phi: vec![0.0; len],
            ring_omega: vec![0.0; len],
            head: 0,
            valid: 0,
            initialised: false,
            anchor: None,
            lambda_omega: None,
            cfg,
        })
    }

    /// Advances by `dt`: learns from the demonstration `p` (eqs. 12-15) and
    /// integrates eqs. (10)-(11) with frequency `omega`, anchor `g`, automation
    /// level `kappa`; `hold` freezes everything.
    pub fn step(&mut self, dt: f64, omega: f64, p: &[f64], g: &[f64], kappa: f64, hold: bool) {
        if !(p.iter().chain(g).all(|v| v.is_finite()) && dt > 0.0) {
            return;
        }
        if !self.initialised {
            self.x[4..7].copy_from_slice(&p[..3]);
            self.initialised = true;
        }
        if hold {
            self.valid = 0;
            self.hist.clear();
            return;
        }
        let omega = if omega > 0.0 && omega.is_finite() { omega } else { 0.0 };
        let g = if self.cfg.latch_g { *self.anchor.get_or_insert([p[0], p[1], p[2]]) } else { [g[0], g[1], g[2]] };
        self.learn(omega, p, &g, kappa);
        self.integrate(dt, omega, &g);
        self.omega = omega;
    }

    /// Stores the sample and, once the window is full, one RLS step on the
    /// window's centre sample, eqs. (12)-(15).
    fn learn(&mut self, omega: f64, p: &[f64], g: &[f64], kappa: f64) {
        let len = self.sg.len();
        for (ring, pi) in self.ring_p.iter_mut().zip(p) {
            ring[self.head] = *pi;
        }
        self.ring_phi[self.head] = self.x[0];
        self.ring_omega[self.head] = omega;
        self.head = (self.head + 1) % len;
        self.valid = (self.valid + 1).min(len);
        if self.valid < len {
            return;
        }
        let centre = (self.head + self.sg.half_width()) % len;
        let (phi_c, omega_c) = (self.ring_phi[centre], self.ring_omega[centre]);
        if omega_c < self.cfg.omega_min {
            self.hist.clear();
            return;
        }
        let gate = 1.0 - kappa.clamp(0.0, 1.0);
        let mut f_s = [0.0; 3];
        let mut pva = [[0.0; 3]; 3];
        if gate > 0.0 {
            // With gate 0 (kappa = 1) the update leaves the weights alone, so the
            // target (and its filter, 201 x 9 products) is not needed.
            let [rx, ry, rz] = &self.ring_p;
            pva = self.sg.apply3([rx, ry, rz], self.head);
            f_s = target(&self.cfg, &pva, g, omega_c);
        }
        if self.cfg.omega_ref > 0.0 && self.lambda_omega != Some(omega_c) {
            // The memory in periods, not in ticks: lambda^(Omega / omega_ref) per tick
            // (recomputed only when Omega changed: it is held at kappa = 1).
            self.rls.set_lambda(self.cfg.lambda.powf(omega_c / self.cfg.omega_ref));
            self.lambda_omega = Some(omega_c);
        }
        let mut replayed = false;
        if self.cfg.replay > 0.0 {
            let theta = match self.hist.is_empty() {
                true => phi_c,
                false => {
                    let last = self.hist.get(0).theta;
                    last + (phi_c - last.rem_euclid(TAU)).rem_euclid(TAU)
                }
            };
            self.hist.push(LearnSample { pva, theta, gate });
            if gate > 0.0 {
                replayed = self.replay_if_slipped(omega_c, g);
            }
        }
        let (psi, win) = self.learn_basis.activations(phi_c);
        self.rls.update_in(psi, win, &f_s, gate); // eqs. (12)-(14)
        if self.cfg.complete_visits && gate > 0.0 {
            // Publish the kernels the learning step is not visiting (module docs); after a
            // replay all of them (the old visits were learned at the slipped phase). Outside
            // the window every activation is 0, below the edge: those rows are copied whole.
            let (n, w) = (self.cfg.n, self.rls.weights());
            if replayed {
                self.shown.copy_from_slice(w);
            } else {
                for (shown, w) in self.shown.chunks_exact_mut(n).zip(w.chunks_exact(n)) {
                    for run in win.outside(n) {
                        shown[run.clone()].copy_from_slice(&w[run]);
                    }
                    for run in win.runs(n) {
                        for j in run {
                            if psi[j] < VISIT_EDGE {
                                shown[j] = w[j];
                            }
                        }
                    }
                }
            }
        }
    }

    /// The replay after a phase slip (module docs): if over the last period `2 pi / Omega`
    /// of learning samples the phase advanced by more than `replay` periods more or less than
    /// `Omega` does in that time, the samples of that period (but the newest, learned next)
    /// are given the phases `Omega` gives them back from the newest and learned again in
    /// order, their targets (15) formed with this `Omega`. True if it replayed.
    fn replay_if_slipped(&mut self, omega: f64, g: &[f64]) -> bool {
        let dt = self.cfg.dt;
        let ticks = (TAU / (omega * dt)).round();
        if !(ticks >= 1.0 && ticks < self.hist.len() as f64) {
            return false; // less than a period learned since the last gap
        }
        let ticks = ticks as usize;
        let newest = self.hist.get(0).theta;
        let slip = newest - self.hist.get(ticks).theta - omega * ticks as f64 * dt;
        if slip.abs() <= self.cfg.replay * TAU {
            return false;
        }
        for age in 1..self.hist.len() {
            self.hist.get_mut(age).theta = newest - omega * age as f64 * dt;
        }
        for age in (1..ticks).rev() {
            let s = *self.hist.get(age);
            let f_s = if s.gate > 0.0 { target(&self.cfg, &s.pva, g, omega) } else { [0.0; 3] };
            let (psi, win) = self.learn_basis.activations(s.theta.rem_euclid(TAU));
            self.rls.update_in(psi, win, &f_s, s.gate); // eqs. (12)-(14)
        }
        self.replays += 1;
        true
    }

    /// Replays done so far (a phase slip over a period above `replay`, module docs).
    pub fn replays(&self) -> u64 {
        self.replays
    }

    /// The weights eq. (10) reproduces: the completed visits' or the RLS's own.
    fn reproduced(&self) -> &[f64] {
        if self.cfg.complete_visits {
            &self.shown
        } else {
            self.rls.weights()
        }
    }

    /// RK4 of the phase and eqs. (10)-(11) over `dt`. The phase, whose derivative
    /// `Omega` is constant over the tick, is advanced to exactly the last stage's
    /// phase `Phi + h Omega` (RK4's weighted sum is the same number up to rounding):
    /// the next sub-step's or tick's first stage then finds its basis in the cache.
    fn integrate(&mut self, dt: f64, omega: f64, g: &[f64]) {
        if omega == 0.0 {
            return; // every derivative is zero
        }
        let n_sub = (dt / self.cfg.max_step).ceil().max(1.0) as usize;
        let h = dt / n_sub as f64;
        let w = if self.cfg.complete_visits { &self.shown[..] } else { self.rls.weights() };
        let (cfg, basis) = (&self.cfg, &mut self.basis);
        let mut x = self.x;
        for _ in 0..n_sub {
            let k1 = deriv(cfg, basis, w, omega, g, &x);
            let k2 = deriv(cfg, basis, w, omega, g, &add(&x, &k1, 0.5 * h));
            let k3 = deriv(cfg, basis, w, omega, g, &add(&x, &k2, 0.5 * h));
            let k4 = deriv(cfg, basis, w, omega, g, &add(&x, &k3, h));
            let phi_end = x[0] + h * k3[0]; // the last stage's phase
            for j in 1..7 {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            x[0] = phi_end.rem_euclid(TAU); // exact for a phase already in [0, 2 pi)
        }
        self.x = x;
    }

    /// Canonical phase `Phi` in [0, 2 pi).
    pub fn phi(&self) -> f64 {
        self.x[0]
    }

    /// DMP position `p_d` (m).
    pub fn p_d(&self) -> [f64; 3] {
        [self.x[4], self.x[5], self.x[6]]
    }

    /// DMP velocity `v_d = Omega z` (m/s), eq. (11), with the last `Omega`.
    pub fn v_d(&self) -> [f64; 3] {
        [self.omega * self.x[1], self.omega * self.x[2], self.omega * self.x[3]]
    }

    /// The learned forcing term at phase `phi` (the mixture of eq. 10). Allocates:
    /// for inspection and tests, not for the tick.
    pub fn forcing(&self, phi: f64) -> [f64; 3] {
        let mut psi = vec![0.0; self.cfg.n];
        self.basis.basis().eval(phi, &mut psi);
        let mut f = [0.0; 3];
        normalized_mix(&psi, self.reproduced(), &mut f);
        f
    }

    /// The weights `w` (axis-major, `w[i * N + j]`).
    pub fn weights(&self) -> &[f64] {
        self.rls.weights()
    }
}

/// Eq. (15)'s target `f_s = pdd / Omega^2 - a_y (beta_y (g - p) - pd / Omega)` from the smoothed
/// `[p, pd, pdd]` of each axis.
fn target(cfg: &DmpConfig, pva: &[[f64; 3]; 3], g: &[f64], omega: f64) -> [f64; 3] {
    let mut f_s = [0.0; 3];
    for (i, (f, [ps, vs, acc])) in f_s.iter_mut().zip(pva).enumerate() {
        *f = acc / (omega * omega) - cfg.a_y * (cfg.beta_y * (g[i] - ps) - vs / omega);
        // eq. (15)
    }
    f_s
}

fn add(x: &State, k: &State, h: f64) -> State {
    let mut y = *x;
    for j in 0..7 {
        y[j] += h * k[j];
    }
    y
}

params! {
    /// Parameters of [`PeriodicDmpBlock`].
    pub struct PeriodicDmpParams {
        /// Number of basis functions `N` (paper: 30).
        n: usize = 30, "1";
        /// Kernel width `h` of `Psi = exp(h (cos(Phi - c) - 1))`: 10 x N, 300 for N = 30 kernels
        /// (a factor times the number of kernels, not newtons). Each kernel is a Gaussian in the
        /// phase of standard deviation 1/sqrt(h) rad, 0.058 rad for 300, about a quarter of the
        /// 2 pi / N spacing; a larger h gives narrower kernels (see `basis` for the choice).
        h: f64 = 300.0, "1";
        /// Gain `a_y` of eq. (10) (paper: 20).
        a_y: f64 = 20.0, "1";
        /// Gain `beta_y` of eq. (10) (paper: 5).
        beta_y: f64 = 5.0, "1";
        /// RLS forgetting factor `lambda` of eq. (13), per tick (paper: 0.999).
        lambda: f64 = 0.999, "1";
        /// Initial (and maximal) inverse covariance `P_j` of the RLS.
        rls_p0: f64 = 1.0, "1";
        /// Length of the centred Savitzky-Golay window for the velocity and acceleration of eq. (15).
        filter_window: f64 = 0.2, "s";
        /// Below this `Omega` nothing is learned (eq. 15 divides by `Omega`).
        omega_min: f64 = 0.1, "rad/s";
        /// Longest integration sub-step (RK4 sub-steps per tick = ceil(dt / max_step)).
        max_step: f64 = 0.001, "s";
        /// `lambda` is the forgetting per tick at this `Omega` (the paper's 3 s period) and
        /// `lambda^(Omega / omega_ref)` per tick at any other: a memory of a fixed fraction of
        /// a period (a third at 0.999 and 1 kHz), not of a fixed time. 0: per tick (printed form).
        omega_ref: f64 = TAU / 3.0, "rad/s";
        /// The anchor `g` of eqs. (10), (15) is the demonstrated position `p` at the first step
        /// out of `hold` and is then held (module docs); false: the input `g` at every tick.
        latch_g: bool = true, "";
        /// Eq. (10) reproduces each kernel's weight as its last completed visit by the
        /// learning step left it, not mid-visit (module docs); false: the RLS's weights as
        /// they are (printed form).
        complete_visits: bool = true, "";
        /// The last period is learned again at the current `Omega` when the phase slipped by
        /// more than this many periods over it (module docs); 0: never (printed form).
        replay: f64 = 0.01, "1";
        /// Longest period the replay keeps the learning samples of.
        replay_period_max: f64 = 8.0, "s";
    }
}

/// `periodic_dmp` block: eqs. (10)-(15). See the module docs for ports and parameters.
pub struct PeriodicDmpBlock {
    core: PeriodicDmp,
}

const IN_OMEGA: usize = 0;
const IN_P: usize = 1;
const IN_G: usize = 2;
const IN_KAPPA: usize = 3;
const IN_HOLD: usize = 4;

impl BlockKind for PeriodicDmpBlock {
    const KIND: &'static str = "periodic_dmp";
    const SUMMARY: &'static str = "periodic DMP learning the demonstrated path online by RLS (eqs. 10-15)";
    type Params = PeriodicDmpParams;

    fn build(p: PeriodicDmpParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("n", p.n, 2)?;
        check::at_most("n", p.n, limits::MAX_KERNELS, "limits::MAX_KERNELS")?;
        check::positive("h", p.h)?;
        check::positive("a_y", p.a_y)?;
        check::positive("beta_y", p.beta_y)?;
        if !(p.lambda > 0.0 && p.lambda <= 1.0) {
            return Err(ParamError::new("lambda", format!("must lie in (0, 1], got {}", p.lambda)));
        }
        check::positive("rls_p0", p.rls_p0)?;
        check::positive("filter_window", p.filter_window)?;
        check::positive("omega_min", p.omega_min)?;
        check::max_step("max_step", p.max_step, ctx.dt)?;
        check::positive("dt", ctx.dt)?;
        let half_width = (p.filter_window / (2.0 * ctx.dt)).round();
        if !(3.0..=1e6).contains(&half_width) {
            return Err(ParamError::new(
                "filter_window",
                format!("must span 7 to 2e6 ticks of {} s, got {} s", ctx.dt, p.filter_window),
            ));
        }
        let cfg = DmpConfig {
            n: p.n,
            h: p.h,
            a_y: p.a_y,
            beta_y: p.beta_y,
            lambda: p.lambda,
            rls_p0: p.rls_p0,
            half_width: half_width as usize,
            dt: ctx.dt,
            omega_min: p.omega_min,
            max_step: p.max_step,
            omega_ref: check::non_negative("omega_ref", p.omega_ref)?,
            latch_g: p.latch_g,
            complete_visits: p.complete_visits,
            replay: check::non_negative("replay", p.replay)?,
            history: (check::in_range("replay_period_max", p.replay_period_max, ctx.dt, 120.0)? / ctx.dt).ceil()
                as usize
                + 1,
        };
        let core = PeriodicDmp::new(cfg).ok_or_else(|| ParamError::new("filter_window", "filter design failed"))?;
        Ok(Self { core })
    }
}

impl Block for PeriodicDmpBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("Omega", PortType::F64, "rad/s", "fundamental frequency"),
            InputPort::state("p", PortType::Vec3, "m", "demonstrated position"),
            InputPort::state("g", PortType::Vec3, "m", "anchor (oscillators' DC terms)"),
            InputPort::state("kappa", PortType::F64, "1", "automation level; learning weighted by 1 - kappa"),
            InputPort::state("hold", PortType::Bool, "", "freeze phase, state and weights while true"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("p_d", PortType::Vec3, "m", "DMP position"),
            OutputPort::new("v_d", PortType::Vec3, "m/s", "DMP velocity"),
            OutputPort::new("Phi", PortType::F64, "rad", "canonical phase in [0, 2 pi)"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_slice(0, &self.core.p_d());
        y.set_slice(1, &self.core.v_d());
        y.set_f64(2, self.core.phi());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.step(tick.dt, u.f64(IN_OMEGA), u.slice(IN_P), u.slice(IN_G), u.f64(IN_KAPPA), u.bool(IN_HOLD));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;

    const DT: f64 = 0.001;
    const W: f64 = TAU * 0.4; // 2.5 s period
    const G: [f64; 3] = [0.5, 0.0, 0.3];

    fn circle(t: f64) -> Vector3<f64> {
        Vector3::new(G[0] + 0.1 * (W * t).cos(), G[1] + 0.1 * (W * t).sin(), G[2])
    }

    fn eight(t: f64) -> Vector3<f64> {
        Vector3::new(G[0] + 0.15 * (W * t).sin(), G[1] + 0.075 * (2.0 * W * t).sin(), G[2])
    }

    /// Trains through the harness with kappa = 0 for `train` periods, then runs
    /// `check` periods with kappa = 1 and returns the RMS of |p_d - p| over them.
    fn train_and_reproduce(h: &mut Harness, demo: impl Fn(f64) -> Vector3<f64>, train: f64, check: f64) -> f64 {
        let period = TAU / W;
        let g = Vector3::from(G);
        h.set_f64("Omega", W).set_vec3("g", g).set_f64("kappa", 0.0);
        while h.time() < train * period {
            let t = h.time();
            h.set_vec3("p", demo(t)).tick();
        }
        h.set_f64("kappa", 1.0);
        let (mut sum, mut n) = (0.0, 0);
        let end = (train + check) * period;
        while h.time() < end {
            let t = h.time();
            h.set_vec3("p", demo(t)).tick();
            // Outputs read back after a tick are those at its start, time t.
            sum += (h.vec3("p_d") - demo(t)).norm_squared();
            n += 1;
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn reproduces_a_circle_under_a_millimetre() {
        let mut h = Harness::with_defaults::<PeriodicDmpBlock>(DT);
        let rms = train_and_reproduce(&mut h, circle, 5.0, 3.0);
        eprintln!("DMP circle: RMS |p_d - p| = {:.3} mm", rms * 1e3);
        assert!(rms < 1e-3, "circle RMS {rms}");
    }

    #[test]
    fn reproduces_a_figure_eight() {
        let mut h = Harness::with_defaults::<PeriodicDmpBlock>(DT);
        let rms = train_and_reproduce(&mut h, eight, 5.0, 3.0);
        eprintln!("DMP figure-8: RMS |p_d - p| = {:.3} mm", rms * 1e3);
        assert!(rms < 2.5e-3, "figure-8 RMS {rms}");
    }

    fn core() -> PeriodicDmp {
        let d = PeriodicDmpParams::default();
        let ctx = BuildCtx::new(DT, ".");
        PeriodicDmpBlock::build(d, &ctx).map(|b| b.core).unwrap()
    }

    fn run(
        c: &mut PeriodicDmp,
        t0: f64,
        t1: f64,
        omega: f64,
        demo: impl Fn(f64) -> Vector3<f64>,
        kappa: f64,
        hold: bool,
    ) {
        let mut k = (t0 / DT).round() as u64;
        while (k as f64) * DT < t1 {
            c.step(DT, omega, demo(k as f64 * DT).as_slice(), &G, kappa, hold);
            k += 1;
        }
    }

    #[test]
    fn weights_freeze_exactly_at_kappa_one_and_learning_resumes() {
        let mut c = core();
        run(&mut c, 0.0, 10.0, W, circle, 0.0, false);
        let w = c.weights().to_vec();
        // A different demonstration while kappa = 1 changes nothing.
        let bigger = |t: f64| circle(t) * 1.3;
        run(&mut c, 10.0, 15.0, W, bigger, 1.0, false);
        assert_eq!(c.weights(), &w[..]);
        // kappa < 1: learning resumes and converges to the new demonstration.
        let big = |t: f64| Vector3::from(G) + (circle(t) - Vector3::from(G)) * 1.5;
        run(&mut c, 15.0, 15.5, W, big, 0.3, false);
        assert_ne!(c.weights(), &w[..]);
        run(&mut c, 15.5, 30.0, W, big, 0.0, false);
        let mut sum = 0.0;
        let mut n = 0;
        let mut k = (30.0 / DT) as u64;
        while (k as f64) * DT < 35.0 {
            let t = k as f64 * DT;
            let e = Vector3::from(c.p_d()) - big(t);
            sum += e.norm_squared();
            n += 1;
            c.step(DT, W, big(t).as_slice(), &G, 1.0, false);
            k += 1;
        }
        let rms = (sum / n as f64).sqrt();
        eprintln!("DMP relearned 0.15 m circle: RMS {:.3} mm", rms * 1e3);
        assert!(rms < 1.5e-3, "relearned RMS {rms}");
    }

    /// RMS of |p_d - circle| over 3 periods at kappa = 1 after 5 learned ones, while the anchor
    /// input moves 5 cm along x from the end of the training on.
    fn reproduction_with_a_moving_anchor(latch_g: bool) -> f64 {
        let p = PeriodicDmpParams { latch_g, ..Default::default() };
        let mut c = PeriodicDmpBlock::build(p, &BuildCtx::new(DT, ".")).map(|b| b.core).unwrap();
        let period = TAU / W;
        run(&mut c, 0.0, 5.0 * period, W, circle, 0.0, false);
        let moved = [G[0] + 0.05, G[1], G[2]];
        let (mut sum, mut n) = (0.0, 0);
        let mut k = (5.0 * period / DT).round() as u64;
        while (k as f64) * DT < 8.0 * period {
            let t = k as f64 * DT;
            c.step(DT, W, circle(t).as_slice(), &moved, 1.0, false);
            if t > 6.0 * period {
                sum += (Vector3::from(c.p_d()) - circle(t + DT)).norm_squared();
                n += 1;
            }
            k += 1;
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn the_latched_anchor_ignores_later_moves_of_g() {
        let held = reproduction_with_a_moving_anchor(true);
        let printed = reproduction_with_a_moving_anchor(false);
        eprintln!("DMP with g moved by 5 cm: RMS {:.2} mm latched, {:.2} mm printed", held * 1e3, printed * 1e3);
        assert!(held < 1.5e-3, "latched anchor: RMS {held}");
        // The printed form shifts the learned circle with the anchor.
        assert!((printed - 0.05).abs() < 0.01, "printed anchor: RMS {printed}");
    }

    #[test]
    fn the_latched_anchor_is_where_the_demonstration_starts_not_an_unset_input() {
        // fig2.yaml's oscillators start one tick after the DMP leaves `hold`: their DC terms read
        // 0 then. The anchor latched from that input pulled p_d towards the origin; from `p` the
        // DMP stays at the tool (no pattern learned yet, nothing to move it).
        let mut c = core();
        let tool = [0.6, 0.05, 0.3];
        run_hold_then(&mut c, &tool);
        let still = (Vector3::from(c.p_d()) - Vector3::from(tool)).norm();
        let mut printed = PeriodicDmpBlock::build(
            PeriodicDmpParams { latch_g: false, ..Default::default() },
            &BuildCtx::new(DT, "."),
        )
        .map(|b| b.core)
        .unwrap();
        run_hold_then(&mut printed, &tool);
        let pulled = (Vector3::from(printed.p_d()) - Vector3::from(tool)).norm();
        eprintln!(
            "p_d 0.3 s after the touch: {:.2} mm from the tool latched, {:.0} mm printed",
            still * 1e3,
            pulled * 1e3
        );
        assert!(still < 1e-3, "latched anchor: p_d {still} m from the still tool");
        assert!(pulled > 0.1, "the case: an anchor at 0 pulls p_d away ({pulled} m)");
    }

    /// 0.1 s in `hold` at a still tool, then 0.3 s out of it, the anchor input at 0 throughout.
    fn run_hold_then(c: &mut PeriodicDmp, tool: &[f64; 3]) {
        for k in 0..400 {
            c.step(DT, W, tool, &[0.0; 3], 0.0, k < 100);
        }
    }

    #[test]
    fn hold_freezes_phase_state_and_weights() {
        let mut c = core();
        run(&mut c, 0.0, 6.0, W, circle, 0.0, false);
        let frozen = c.clone();
        run(&mut c, 6.0, 8.0, W, |t| circle(t) + Vector3::new(0.0, 0.0, 0.2), 0.0, true);
        assert_eq!(
            (c.phi(), c.p_d(), c.v_d(), c.weights()),
            (frozen.phi(), frozen.p_d(), frozen.v_d(), frozen.weights())
        );
        // After the hold, learning waits for a fresh filter window (2m + 1 = 201 ticks).
        run(&mut c, 8.0, 8.2, W, circle, 0.0, false);
        assert_eq!(c.weights(), frozen.weights());
        run(&mut c, 8.2, 8.25, W, circle, 0.0, false);
        assert_ne!(c.weights(), frozen.weights());
    }

    #[test]
    fn zero_and_tiny_omega_are_safe() {
        let mut c = core();
        run(&mut c, 0.0, 3.0, 0.0, circle, 0.0, false);
        assert_eq!(c.phi(), 0.0);
        assert!(c.weights().iter().all(|w| *w == 0.0));
        assert_eq!(c.p_d(), [circle(0.0).x, circle(0.0).y, circle(0.0).z]);
        run(&mut c, 3.0, 6.0, 1e-12, circle, 0.0, false);
        run(&mut c, 6.0, 7.0, f64::NAN, circle, 0.0, false);
        run(&mut c, 7.0, 8.0, -3.0, circle, 0.0, false);
        assert!(c.weights().iter().all(|w| *w == 0.0));
        assert!(c.p_d().iter().chain(&c.v_d()).all(|v| v.is_finite()) && c.phi().is_finite());
        // And it learns normally afterwards.
        run(&mut c, 8.0, 12.0, W, circle, 0.0, false);
        assert!(c.weights().iter().all(|w| w.is_finite()) && c.weights().iter().any(|w| *w != 0.0));
    }

    #[test]
    fn forcing_matches_eq_15_of_the_demonstration() {
        // For the circle, eq. (15) is f_s(Phi) = r (a_y beta_y - 1) cos Phi - r a_y sin Phi on x,
        // an amplitude of 10.1. Smooth kernels (h = 2.5 N) make the mixture close to it everywhere
        // (kernel smoothing bias ~1 %), except near the learning front where the weights froze.
        // The anchor is the circle's centre G (the input, `latch_g` off): eq. (15)'s forcing is
        // relative to it (latched at the circle's first point it has a constant a_y beta_y r more).
        let p = PeriodicDmpParams { h: 75.0, latch_g: false, ..Default::default() };
        let mut c = PeriodicDmpBlock::build(p, &BuildCtx::new(DT, ".")).map(|b| b.core).unwrap();
        // The learning front: learning runs 0.1 s (the filter's half window) behind the phase,
        // and the kernels within 0.5 rad of it (4 kernel widths at h = 75) were still being
        // refitted from their current visit when the training stopped. With the RLS memory a
        // third of a period (module docs), those are fitted from part of one visit only.
        run(&mut c, 0.0, 12.0, W, circle, 0.0, false);
        let front = c.phi() - 0.1 * W;
        let (r, a, b) = (0.1, 20.0, 5.0);
        let (mut sum, mut n, mut sum_front, mut n_front) = (0.0, 0, 0.0, 0);
        for k in 0..100 {
            let phi = TAU * k as f64 / 100.0;
            let f = c.forcing(phi);
            let fx = r * (a * b - 1.0) * phi.cos() - r * a * phi.sin();
            let d = (phi - front + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
            if d.abs() < 0.5 {
                sum_front += (f[0] - fx).powi(2);
                n_front += 1;
            } else {
                sum += (f[0] - fx).powi(2);
                n += 1;
            }
        }
        let rms = (sum / n as f64).sqrt();
        let rms_front = (sum_front / n_front as f64).sqrt();
        eprintln!("DMP forcing (h = 75) RMS error {rms:.4} away from the front, {rms_front:.4} at it");
        assert!(n >= 80, "{n} phases away from the front");
        assert!(rms < 0.15, "forcing RMS error {rms}");
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(DT, ".");
        let e = PeriodicDmpBlock::build(PeriodicDmpParams { lambda: 1.5, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("lambda"));
        let e = PeriodicDmpBlock::build(PeriodicDmpParams { filter_window: 0.004, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("filter_window"));
        let e = PeriodicDmpBlock::build(PeriodicDmpParams { n: 0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("n"));
    }

    /// RMS of |p_d - p| over the fifth period of a 4 s figure-8 learned at kappa = 0 throughout
    /// (h = 150 as fig2.yaml; no replay: Omega is right and steady).
    fn error_while_learning(complete_visits: bool) -> f64 {
        let p = PeriodicDmpParams { h: 150.0, complete_visits, replay: 0.0, ..Default::default() };
        let mut c = PeriodicDmpBlock::build(p, &BuildCtx::new(DT, ".")).map(|b| b.core).unwrap();
        let w = TAU / 4.0;
        let demo = |t: f64| Vector3::new(G[0] + 0.15 * (w * t).sin(), G[1] + 0.075 * (2.0 * w * t).sin(), G[2]);
        let (mut sum, mut n) = (0.0, 0);
        for k in 0..20_000u64 {
            let t = k as f64 * DT;
            c.step(DT, w, demo(t).as_slice(), &G, 0.0, false);
            if t >= 16.0 {
                sum += (Vector3::from(c.p_d()) - demo(t + DT)).norm_squared();
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    }

    #[test]
    fn completed_visits_keep_the_half_refitted_kernels_out_of_the_path() {
        let shown = error_while_learning(true);
        let printed = error_while_learning(false);
        eprintln!(
            "DMP figure-8 while learning: RMS {:.2} mm completed visits, {:.2} mm printed",
            shown * 1e3,
            printed * 1e3
        );
        assert!(shown < 0.5 * printed, "completed visits {shown} against printed {printed}");
    }

    /// Three periods of the circle learned with Omega 15 % low, then Omega right: the RMS of
    /// |p_d - p| over the period that follows, and the replays before and after the correction.
    fn after_an_omega_correction(replay: f64) -> (f64, u64, u64) {
        let p = PeriodicDmpParams { replay, ..Default::default() };
        let mut c = PeriodicDmpBlock::build(p, &BuildCtx::new(DT, ".")).map(|b| b.core).unwrap();
        let period = TAU / W;
        run(&mut c, 0.0, 3.0 * period, 0.85 * W, circle, 0.0, false);
        let before = c.replays();
        let (mut sum, mut n) = (0.0, 0);
        let mut k = (3.0 * period / DT).round() as u64;
        while (k as f64) * DT < 4.5 * period {
            let t = k as f64 * DT;
            c.step(DT, W, circle(t).as_slice(), &G, 0.0, false);
            if t >= 3.5 * period {
                sum += (Vector3::from(c.p_d()) - circle(t + DT)).norm_squared();
                n += 1;
            }
            k += 1;
        }
        ((sum / n as f64).sqrt(), before, c.replays() - before)
    }

    #[test]
    fn a_phase_slip_replays_the_last_period_once_and_a_steady_omega_never() {
        let (replayed, before, after) = after_an_omega_correction(0.01);
        let (printed, _, none) = after_an_omega_correction(0.0);
        eprintln!(
            "DMP after Omega corrected by 15 %: RMS {:.2} mm with {after} replay(s), {:.2} mm without",
            replayed * 1e3,
            printed * 1e3
        );
        assert_eq!(before, 0, "a steady (wrong) Omega replayed");
        assert!((1..=2).contains(&after), "{after} replays after one correction");
        assert_eq!(none, 0);
        assert!(replayed < 0.3 * printed, "replayed {replayed} against {printed}");
    }
}

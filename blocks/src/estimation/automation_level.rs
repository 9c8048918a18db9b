//! `automation_level`: the automation level `kappa` in [0, 1], eqs. (3)-(4).
//!
//! ```text
//! dkappa/dt = max(kappa_r, 0)  if kappa = 0
//!             kappa_r          if 0 < kappa < 1                      eq. (3)
//!             min(kappa_r, 0)  if kappa = 1,        kappa(0) = 0
//! kappa_r = (kappa / f_r + f_min) (1 - |R^T S R p~| / lambda_1 - |F_h|^3 / lambda_2)   eq. (4)
//! ```
//!
//! with the tracking error `p~ = p_d - p` projected on the surface plane by
//! `R^T S R`, `S = diag(1, 1, 0)` (an error along the normal is the force
//! direction's business and does not count), and `F_h` the operator's force.
//!
//! # Behaviour
//! - With no error and no operator force, `kappa` grows like
//!   `kappa(t) = (kappa0 + f_r f_min) e^{t / f_r} - f_r f_min`: from 0 it
//!   reaches 1 after `f_r ln((1 + f_r f_min) / (f_r f_min)) = ln(101) = 4.615 s`
//!   at the paper's values.
//! - A force of `|F_h|` above `lambda_2^(1/3) = 20 N` (or an in-plane error
//!   above `lambda_1 = 2 cm`) makes the bracket negative. A 30 N grab gives
//!   `1 - 27000 / 8000 = -2.375`: from 1, `kappa` halves in
//!   `ln(1.01 / 0.51) / 2.375 = 0.288 s` and reaches 0 after
//!   `ln(101) / 2.375 = 1.94 s` if the force is held.
//! - While `pause` is true `kappa` is held (not forgotten): the paper's pause
//!   (Sec. III), `hold` from the task supervisor.
//!
//! # lambda_1 relative to the pattern (a deviation from the printed eq. (4))
//! The paper's `lambda_1 = 2 cm` is half the radius of its 8 cm circle. A 3 cm circle
//! (radius 1.5 cm) then tolerates an error larger than the pattern and `kappa` rises
//! before the path is learned. Here `lambda_1` is at most `lambda_1_rel` (0.5) times the
//! pattern's RMS radius, the RMS distance of `p_d` from its running mean over `size_tau`
//! (5 s; frozen during `pause`), and at least 1 mm: 2 cm for the paper's circle and
//! figure-8, 0.75 cm for the 3 cm circle. `lambda_1_rel = 0` is the printed form.
//! `force_in_plane` (off by default) lets eq. (4) see only the operator force's in-plane
//! part, as the error (README: deviations, the 20 N demonstration).
//!
//! # A term on the learned frequency's change (a deviation: not in the printed eq. (4))
//! ```text
//! b       = 1 - |R^T S R p~| / lambda_1 - |F_h'|^3 / lambda_2                      (eq. (4)'s bracket)
//! kappa_r = (kappa / f_r + f_min) max(b - (rho / lambda_3)^3, 0)   if b > 0, else as printed
//! rho     = |mean_[t-T, t] Omega - mean_[t-2T, t-T] Omega| / mean_[t-T, t] Omega,   T = 2 pi / Omega(t)
//! ```
//! `rho` is the relative change of the fundamental frequency `Omega` (eq. (9)) from one of its
//! periods to the next: dimensionless, the same for a 2 s and a 6 s pattern, and blind to a
//! ripple of `Omega` within a period (its means over whole periods). The paper's kappa rises once the
//! tracking error is small; the DMP tracks the person within a period at any `Omega`, so on slow
//! patterns kappa rose (and froze eqs. (5)-(8)) while `Omega` still moved. The term only stops
//! the rise: `Omega` frozen at kappa = 1 still shows its last change for up to two periods, and
//! lowering kappa then (the person gone) let the robot learn its own motion (measured: a 6 s
//! circle's Omega collapsed to the oscillators' floor). It acts while the person teaches: from
//! kappa <= `rearm` (0.1: the start, a grab) until kappa reaches 1; a bump that dents kappa while
//! the robot wipes alone does not re-arm it, and kappa recovers as printed. `Omega` is sampled
//! every `omega_sample` into a ring of `period_max` (allocated at build); `lambda_3 = 0` (the
//! default) is the printed form.
//!
//! # No rise without a pattern to learn (a deviation: `activity_gate`)
//! ```text
//! kappa_r = (kappa / f_r + f_min) b max_i p_bar_i   if b > 0, else as printed
//! ```
//! `p_bar_i` are eq. (9)'s own variance weights (`frequency_extractor.p_bar`: 0.5 at a standard
//! deviation of 1 cm per axis over the last `N_v` samples, 1e-4 when still, about 1 for any
//! pattern of 3-12 cm: a 3 cm circle has 2.1 cm per axis, 4.5 times `p0` in variance). The
//! printed bracket is about 1 whenever the DMP tracks the tool and nobody pushes, which is also
//! the case when the tool is held still: with the tool pressed still on the surface (a person
//! holding it before demonstrating, or an approach that does not end) kappa rose to 1 with
//! nothing to learn (hold_still_6.0s: 0.99 during its 6 s hold; every noise scenario: 1 before
//! the demonstration began). Eq. (9) says which axes move; with none moving there is no pattern,
//! and kappa neither rises nor falls on that account (a negative bracket, an error or a force,
//! still lowers it as printed). The weights freeze with eq. (9)'s window (kappa >= 0.99, pause),
//! so a takeover, a pause and a bump that dents kappa see the pattern's weights.
//! `activity_gate = false` is the printed form.
//!
//! # The pressing force is the task (a deviation: `force_excess`)
//! `|F_h'|` is the operator force with its normal part counted only outside `[0, F_d . n]`, the
//! learned force `F_d` (eq. (13)) along the normal `n` (third row of `R`): a person pressing the
//! learned force, or any share of it, demonstrates; pressing harder than learned, pulling the tool
//! off, or pushing it along the plane corrects. Before `F_d` is learned (`F_d = 0`) it is the
//! printed `|F_h|`. Printed, a 20 N demonstration makes the bracket `1 - 20^3 / lambda_2 <= 0`
//! for ever.
//!
//! # A faster start after a takeover (a deviation: `f_min_retaught`)
//! Once kappa has been 1 and falls to `rearm` (a grab: the person teaches again), eq. (4) uses
//! `f_min_retaught` (0.05) for `f_min` until kappa is 1 again: from 0 at a full bracket kappa
//! reaches 1 after `ln(21) = 3.0 s` instead of `ln(101) = 4.6 s`. The bracket is unchanged: kappa
//! still rises only once the DMP tracks the new pattern (the tracking error term holds it until
//! then, 2.1-2.6 periods after the grabs of the envelope); measured, the printed rise from 0 after
//! that took 1.3-1.5 periods of a 3-3.5 s pattern even with a perfect bracket, so no change of
//! the bracket's terms brought those grabs under 4 periods (README: deviations). The first
//! demonstration keeps the printed `f_min`: its slow start is what lets eq. (9) settle before
//! eqs. (5)-(8) freeze; after a grab the frequency comes from `reseeded_frequency`'s period
//! estimate, in use before the DMP tracks. `f_min_retaught = 0` is the printed form.
//!
//! # The rise timed in periods (a deviation: `f_r_periods`)
//! While the bracket is positive, `f_r = f_r_periods 2 pi / Omega` (1/3: the paper's 1 s at its
//! 3 s circle), so a pattern is taken over in as many of its periods whatever its period (the
//! claims count periods); a negative bracket (a correction, a grab) keeps `f_r`. Measured: a grab
//! to a 2.21 s figure-8 took 4.22 of its periods with f_r = 1 s, 3.81 now (README: deviations).
//!
//! # Integration
//! Over a tick the inputs are held, so eq. (4) is linear in `kappa`:
//! with `a` the bracket, `kappa + f_r f_min` grows exactly like
//! `e^{a t / f_r}`. Its sign does not change within the tick, so eq. (3)'s
//! saturation is the clamp of that exact solution to [0, 1]: `kappa` reaches
//! exactly 0 and 1 and stays there while the rate pushes outwards.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `p_d` | in | `vec3` | m | no (desired position, rotated: `p'_d`) |
//! | `p` | in | `vec3` | m | no (tool tip position) |
//! | `F_h` | in | `vec3` | N | no (operator's force) |
//! | `R` | in | `mat3` | 1 | no (base to task rotation, third row `n_c^T`) |
//! | `pause` | in | `bool` | | no (hold `kappa`) |
//! | `Omega` | in | `f64` | rad/s | no (fundamental frequency, eq. (9); its change per period) |
//! | `F_d` | in | `vec3` | N | no (learned force on the environment, eq. (13)) |
//! | `p_bar` | in | `vec3` | 1 | no (eq. (9)'s variance weights: is there a pattern) |
//! | `kappa` | out | `f64` | 1 | automation level |
//! | `kappa_r` | out | `f64` | 1/s | eq. (4) at the output's `kappa` and the previous tick's inputs (zero inputs before the first update) |
//!
//! # Parameters
//! See [`AutomationLevelParams`]: `f_r = 1 s`, `f_min = 0.01 /s`,
//! `lambda_1 = 0.02 m`, `lambda_2 = 8000 N^3` (Sec. III), `kappa0 = 0`; the deviations'
//! `lambda_1_rel`, `lambda_3`, `force_excess`, `activity_gate`, `f_min_retaught`, `f_r_periods`.

use nalgebra::{Matrix3, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Constants of eq. (4) (validated by the block).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutomationLevelConfig {
    /// Scaling term `f_r` (s).
    pub f_r: f64,
    /// While kappa rises, `f_r = f_r_periods 2 pi / Omega` (0: `f_r` always).
    pub f_r_periods: f64,
    /// Minimum rate factor `f_min` (1/s).
    pub f_min: f64,
    /// Tracking-error threshold `lambda_1` (m).
    pub lambda_1: f64,
    /// Force threshold `lambda_2` (N^3).
    pub lambda_2: f64,
    /// `lambda_1` at most this fraction of the pattern's RMS radius (0: the absolute `lambda_1`).
    pub lambda_1_rel: f64,
    /// Time constant of the pattern's RMS radius estimate (s).
    pub size_tau: f64,
    /// Eq. (4) sees the operator force projected on the plane (`R^T S R F_h`), as the error.
    pub force_in_plane: bool,
    /// Threshold of `Omega`'s relative change over its last period (1; 0: no such term).
    pub lambda_3: f64,
    /// The normal part of `F_h` counts only outside `[0, F_d . n]`.
    pub force_excess: bool,
    /// Power of the frequency term, `(rho / lambda_3)^omega_power` (as eq. (4)'s 3 on the force).
    pub omega_power: f64,
    /// The frequency term acts from kappa <= `rearm` (a hand-over to a person) until kappa = 1.
    pub rearm: f64,
    /// A positive bracket is scaled by the largest of eq. (9)'s variance weights `p_bar`.
    pub activity_gate: bool,
    /// `f_min` while the person teaches again after a takeover (kappa was 1, fell to `rearm`),
    /// until kappa is 1 again (0: `f_min`).
    pub f_min_retaught: f64,
}

/// The relative change of `Omega` from one of its periods to the next: the means of `Omega` over
/// `[t - T, t]` and `[t - 2T, t - T]`, `T = 2 pi / Omega(t)`, from samples every `every` ticks kept
/// in a ring allocated once.
#[derive(Clone, Debug)]
pub struct OmegaChange {
    ring: Vec<f64>,
    /// Index of the newest sample.
    head: usize,
    /// Samples pushed (saturates at the ring's length).
    len: usize,
    /// Ticks per sample and ticks since the last one.
    every: u64,
    count: u64,
    /// Sample interval (s).
    sample: f64,
    rho: f64,
}

impl OmegaChange {
    /// A ring covering `period_max` (s) at one sample per `sample` (s), ticks of `dt` (s).
    pub fn new(period_max: f64, sample: f64, dt: f64) -> Self {
        let every = ((sample / dt).round() as u64).max(1);
        let sample = every as f64 * dt;
        let n = (2.0 * period_max / sample).ceil() as usize + 2;
        Self { ring: vec![0.0; n], head: 0, len: 0, every, count: 0, sample, rho: 0.0 }
    }

    /// Takes this tick's `Omega` (rad/s); returns `rho` (kept between samples).
    pub fn push(&mut self, omega: f64) -> f64 {
        if self.count.is_multiple_of(self.every) && omega.is_finite() {
            self.head = (self.head + 1) % self.ring.len();
            self.ring[self.head] = omega;
            self.len = (self.len + 1).min(self.ring.len());
            self.rho = self.change();
        }
        self.count += 1;
        self.rho
    }

    /// `rho` of the newest sample: the relative difference between the mean of `Omega` over
    /// the last period `T = 2 pi / Omega` and its mean over the period before (both means over
    /// the samples there are, at least one each; a period longer than half the ring is cut to
    /// half the ring); 0 until there are two samples or if `Omega <= 0`.
    fn change(&self) -> f64 {
        let now = self.ring[self.head];
        if self.len < 2 || now <= 0.0 {
            return 0.0;
        }
        let n = self.ring.len();
        let back = ((std::f64::consts::TAU / now / self.sample).round() as usize).clamp(1, self.len / 2);
        let at = |k: usize| self.ring[(self.head + n - k) % n];
        let recent: f64 = (0..back).map(at).sum::<f64>() / back as f64;
        let before: f64 = (back..2 * back).map(at).sum::<f64>() / back as f64;
        if recent <= 0.0 {
            return 0.0;
        }
        (recent - before).abs() / recent
    }

    /// `rho` of the last sample.
    pub fn rho(&self) -> f64 {
        self.rho
    }
}

/// The operator force eq. (4) sees with `force_excess`: the in-plane part of `f_h` and its normal
/// part's distance from `[0, f_d . n]` (`n` the third row of `r`), combined as a norm.
pub fn force_excess(r: &Matrix3<f64>, f_h: &Vector3<f64>, f_d: &Vector3<f64>) -> f64 {
    let n: Vector3<f64> = r.row(2).transpose();
    let (h, d) = (n.dot(f_h), n.dot(f_d));
    let excess = h - h.clamp(d.min(0.0), d.max(0.0));
    (plane_error(r, f_h).norm_squared() + excess * excess).sqrt()
}

/// The in-plane tracking error `R^T S R p~`, `S = diag(1, 1, 0)` (eq. (4)).
pub fn plane_error(r: &Matrix3<f64>, p_tilde: &Vector3<f64>) -> Vector3<f64> {
    let mut task = r * p_tilde;
    task.z = 0.0; // S
    r.transpose() * task
}

/// The pure core: `kappa` and eqs. (3)-(4).
#[derive(Clone, Debug)]
pub struct AutomationLevel {
    cfg: AutomationLevelConfig,
    kappa: f64,
    kappa_r: f64,
    /// Running mean and mean square distance of `p_d` (the pattern's size).
    mean: Vector3<f64>,
    msq: f64,
    started: bool,
    omega: OmegaChange,
    /// The frequency term acts (the person teaches): from kappa <= `rearm` until kappa = 1.
    armed: bool,
    /// Taught again after a takeover: kappa fell to `rearm` after it had been 1, and is not 1 yet.
    retaught: bool,
    /// `f_r` while kappa rises: `f_r_periods 2 pi / Omega` (or `f_r`), from the last `Omega`.
    f_r_rise: f64,
}

impl AutomationLevel {
    /// Starts at `kappa0` (clamped to [0, 1]); `kappa_r` is eq. (4) with zero error and force;
    /// `omega` tracks the frequency's change (see [`OmegaChange`]).
    pub fn new(cfg: AutomationLevelConfig, kappa0: f64, omega: OmegaChange) -> Self {
        let kappa = kappa0.clamp(0.0, 1.0);
        let kappa_r = Self::rate(&cfg, kappa, 1.0);
        let armed = kappa < 1.0;
        let f_r_rise = cfg.f_r;
        Self {
            cfg,
            kappa,
            kappa_r,
            mean: Vector3::zeros(),
            msq: 0.0,
            started: false,
            omega,
            armed,
            retaught: false,
            f_r_rise,
        }
    }

    /// Takes this tick's fundamental frequency `Omega` (rad/s) for the `lambda_3` term.
    pub fn observe_omega(&mut self, omega: f64) {
        self.omega.push(omega);
        if self.cfg.f_r_periods > 0.0 && omega.is_finite() && omega > 0.0 {
            self.f_r_rise = self.cfg.f_r_periods * std::f64::consts::TAU / omega;
        }
    }

    /// `Omega`'s relative change over its last period (1).
    pub fn omega_change(&self) -> f64 {
        self.omega.rho()
    }

    /// The bracket of eq. (4): `1 - |e| / lambda_1 - |F_h|^3 / lambda_2`, from the
    /// in-plane error norm `e` (m), the force norm `f_h` (N) and the threshold `lambda_1` (m).
    pub fn bracket(cfg: &AutomationLevelConfig, e: f64, f_h: f64, lambda_1: f64) -> f64 {
        1.0 - e / lambda_1 - f_h * f_h * f_h / cfg.lambda_2
    }

    /// The bracket `b` of eq. (4) less the frequency term `(rho / lambda_3)^omega_power`, but
    /// never below 0 on its account: a moving `Omega` stops kappa's rise, it does not undo it
    /// (a negative `b`, an error or a force, lowers kappa as printed). `lambda_3 = 0`: `b`.
    pub fn gated(cfg: &AutomationLevelConfig, b: f64, rho: f64) -> f64 {
        if cfg.lambda_3 > 0.0 && b > 0.0 {
            (b - (rho / cfg.lambda_3).powf(cfg.omega_power)).max(0.0)
        } else {
            b
        }
    }

    /// The bracket `b` scaled by `activity` (the largest of eq. (9)'s variance weights, in
    /// [0, 1]) where it is positive: no pattern, no rise; a negative `b` lowers kappa as printed.
    /// `activity_gate = false`: `b`.
    pub fn active(cfg: &AutomationLevelConfig, b: f64, activity: f64) -> f64 {
        if cfg.activity_gate && b > 0.0 {
            b * activity
        } else {
            b
        }
    }

    /// The largest of eq. (9)'s variance weights, clamped to [0, 1] (0 if none is a number).
    pub fn activity(p_bar: &Vector3<f64>) -> f64 {
        p_bar.iter().fold(0.0f64, |m, &w| m.max(w)).clamp(0.0, 1.0)
    }

    /// The RMS distance of the desired path `p_d` from its running mean (m): the pattern's
    /// size, `r` for a circle of radius `r` (exponential averages over `size_tau`).
    pub fn pattern_size(&self) -> f64 {
        self.msq.max(0.0).sqrt()
    }

    /// `lambda_1` of this tick: `min(lambda_1, lambda_1_rel * size)`, at least 1 mm.
    pub fn lambda_1(&self) -> f64 {
        if self.cfg.lambda_1_rel > 0.0 {
            self.cfg.lambda_1.min(self.cfg.lambda_1_rel * self.pattern_size()).max(1e-3)
        } else {
            self.cfg.lambda_1
        }
    }

    fn track_size(&mut self, p_d: &Vector3<f64>, dt: f64) {
        if !self.started {
            self.mean = *p_d;
            self.started = true;
        }
        let w = (dt / self.cfg.size_tau).min(1.0);
        self.mean += w * (p_d - self.mean);
        self.msq += w * ((p_d - self.mean).norm_squared() - self.msq);
    }

    /// `kappa_r` of eq. (4) for a level `kappa` and a bracket value `a`.
    pub fn rate(cfg: &AutomationLevelConfig, kappa: f64, a: f64) -> f64 {
        Self::rate_with(cfg.f_r, cfg.f_min, kappa, a)
    }

    /// `kappa_r` of eq. (4) with the time constant `f_r` and the minimum rate factor `f_min` given.
    fn rate_with(f_r: f64, f_min: f64, kappa: f64, a: f64) -> f64 {
        (kappa / f_r + f_min) * a
    }

    /// `f_r` for a bracket `a`: the rise's (tied to the period) while `a > 0`, else `f_r`.
    fn f_r(&self, a: f64) -> f64 {
        if a > 0.0 {
            self.f_r_rise
        } else {
            self.cfg.f_r
        }
    }

    /// `f_min` of this step: `f_min_retaught` while taught again after a takeover.
    fn f_min(&self) -> f64 {
        if self.retaught && self.cfg.f_min_retaught > 0.0 {
            self.cfg.f_min_retaught
        } else {
            self.cfg.f_min
        }
    }

    /// Advances by `dt` (s) with the tracking error `p_tilde = p_d - p` (m), the
    /// operator force `f_h` (N), the learned force `f_d` (N), the task frame `r` and the
    /// pattern's `activity` ([`Self::activity`]), held over the step; `kappa` is held while
    /// `pause`.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        p_tilde: &Vector3<f64>,
        f_h: &Vector3<f64>,
        f_d: &Vector3<f64>,
        r: &Matrix3<f64>,
        activity: f64,
        pause: bool,
        dt: f64,
    ) {
        let f_h = if self.cfg.force_in_plane {
            plane_error(r, f_h).norm()
        } else if self.cfg.force_excess {
            force_excess(r, f_h, f_d)
        } else {
            f_h.norm()
        };
        let b = Self::bracket(&self.cfg, plane_error(r, p_tilde).norm(), f_h, self.lambda_1()); // eq. (4)
        let b = Self::active(&self.cfg, b, activity);
        let a = if self.armed { Self::gated(&self.cfg, b, self.omega.rho()) } else { b };
        if !pause && !a.is_nan() {
            // eq. (4) is linear in kappa: kappa + f_r f_min grows like e^{a t / f_r}, exactly.
            let f_r = self.f_r(a);
            let offset = f_r * self.f_min();
            let next = (self.kappa + offset) * (a * dt / f_r).exp() - offset;
            self.kappa = next.clamp(0.0, 1.0); // eq. (3): saturation at 0 and 1
        }
        if self.kappa >= 1.0 {
            self.armed = false;
            self.retaught = false;
        } else if self.kappa <= self.cfg.rearm {
            self.retaught |= !self.armed;
            self.armed = true;
        }
        self.kappa_r = Self::rate_with(self.f_r(a), self.f_min(), self.kappa, a);
    }

    /// The automation level `kappa`.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// `kappa_r` (1/s) of the last step: eq. (4) at the current `kappa` and the step's inputs.
    pub fn kappa_r(&self) -> f64 {
        self.kappa_r
    }
}

params! {
    /// Parameters of [`AutomationLevelBlock`].
    pub struct AutomationLevelParams {
        /// Scaling term f_r of eq. (4) (paper Sec. III: 1).
        f_r: f64 = 1.0, "s";
        /// While kappa rises (a positive bracket) f_r is this many of the pattern's periods,
        /// f_r_periods 2 pi / Omega: 1/3 is the paper's 1 s at its 3 s circle, and a fast
        /// pattern's rise takes as many of its periods as a slow one's (README: deviations).
        /// The fall (a correction, a grab) keeps f_r. 0: f_r always (printed form).
        f_r_periods: f64 = 0.333_333_333_333_333_3, "1";
        /// Minimum rate factor f_min of eq. (4), > 0 so kappa can leave 0 (paper Sec. III: 0.01).
        f_min: f64 = 0.01, "1/s";
        /// In-plane tracking-error threshold lambda_1 of eq. (4) (paper Sec. III: 0.02 m).
        lambda_1: f64 = 0.02, "m";
        /// Operator-force threshold lambda_2 of eq. (4) (paper Sec. III: (20 N)^3).
        lambda_2: f64 = 8000.0, "N^3";
        /// Initial level kappa(0) (paper: 0; set it for tests or diagrams with a fixed level).
        kappa0: f64 = 0.0, "1";
        /// lambda_1 is at most this fraction of the pattern's RMS radius (the RMS distance of
        /// p_d from its mean): 0.5 keeps the paper's 2 cm for its 8 cm circle and scales it
        /// down for smaller patterns. 0: the absolute lambda_1 (printed form).
        lambda_1_rel: f64 = 0.5, "1";
        /// Time constant of the running pattern-size estimate.
        size_tau: f64 = 5.0, "s";
        /// Eq. (4)'s |F_h| is the operator force's in-plane part (as the error): the pressing
        /// force is the demonstrated F_d, not a disagreement (a person pressing 20 N makes the
        /// printed bracket <= 0 for ever). Off by default: measured on the envelope it lets
        /// kappa rise before Omega has settled (README: deviations). false: the printed |F_h|.
        force_in_plane: bool = false, "";
        /// Threshold of the learned frequency's relative change over its own last period,
        /// |Omega(t) - Omega(t - 2 pi / Omega)| / Omega: the term rho / lambda_3 in eq. (4)'s
        /// bracket keeps kappa from rising while eq. (9) still moves (README: deviations).
        /// 0.03 stops kappa's rise when Omega moves by the paper's own 3 % tolerance from one
        /// period to the next. Default 0: no such term (printed form), since eq. (9) on each
        /// omega_i's mean over a period (`frequency_extractor.mean_periods`) settles Omega on
        /// the slow patterns by itself, and 0.03 on top of it measured slower hand-overs after a
        /// grab (wipe's figure-8: 5.0 -> 6.3 periods; README: deviations).
        lambda_3: f64 = 0.0, "1";
        /// Eq. (4)'s |F_h| counts the operator force's normal part only outside [0, F_d . n]:
        /// pressing (up to) the learned force is the demonstration, not a correction (README:
        /// deviations, the 20 N demonstration). false: the printed |F_h|.
        force_excess: bool = true, "";
        /// Power of the frequency term, (rho / lambda_3)^omega_power: as eq. (4)'s 3 on the
        /// force, a change well under lambda_3 barely slows kappa, one of lambda_3 stops it.
        omega_power: f64 = 3.0, "1";
        /// The frequency term acts while the person teaches: from kappa <= rearm (the start, a
        /// grab) until kappa reaches 1. A disturbance that only dents kappa (a bump while the
        /// robot wipes alone) leaves it off: held there, the oscillators would learn the robot's
        /// own disturbed motion (tests/faults.rs' 30 N bump: Omega 2.08 -> 0.64 rad/s).
        rearm: f64 = 0.1, "1";
        /// Eq. (4)'s bracket, where positive, is scaled by the largest of eq. (9)'s variance
        /// weights (input `p_bar`): kappa does not rise while no axis moves, the tool held still
        /// with nothing to learn (README: deviations). false: the printed form.
        activity_gate: bool = true, "";
        /// f_min while the person teaches again after a takeover (kappa had reached 1 and fell
        /// to rearm: a grab), until kappa is 1 again: 0.05 rises from 0 to 1 in ln(21) = 3.0 s
        /// at a full bracket instead of ln(101) = 4.6 s (README: deviations). 0: f_min (printed form).
        f_min_retaught: f64 = 0.05, "1/s";
        /// Interval at which Omega is sampled for its change per period.
        omega_sample: f64 = 0.01, "s";
        /// Longest period the change of Omega is measured over (the ring's length).
        period_max: f64 = 12.0, "s";
    }
}

/// `automation_level` block: the thin wrapper of [`AutomationLevel`]; see the module doc.
pub struct AutomationLevelBlock {
    core: AutomationLevel,
}

const P_D: usize = 0;
const P: usize = 1;
const F_H: usize = 2;
const R: usize = 3;
const PAUSE: usize = 4;
const OMEGA: usize = 5;
const F_D: usize = 6;
const P_BAR: usize = 7;

const KAPPA: usize = 0;
const KAPPA_R: usize = 1;

impl BlockKind for AutomationLevelBlock {
    const KIND: &'static str = "automation_level";
    const SUMMARY: &'static str = "automation level kappa from tracking error and operator force, eqs. (3)-(4)";
    type Params = AutomationLevelParams;

    fn build(p: AutomationLevelParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        let cfg = AutomationLevelConfig {
            f_r: check::positive("f_r", p.f_r)?,
            f_r_periods: check::non_negative("f_r_periods", p.f_r_periods)?,
            f_min: check::positive("f_min", p.f_min)?,
            lambda_1: check::positive("lambda_1", p.lambda_1)?,
            lambda_2: check::positive("lambda_2", p.lambda_2)?,
            lambda_1_rel: check::non_negative("lambda_1_rel", p.lambda_1_rel)?,
            size_tau: check::positive("size_tau", p.size_tau)?,
            force_in_plane: p.force_in_plane,
            lambda_3: check::non_negative("lambda_3", p.lambda_3)?,
            force_excess: p.force_excess,
            omega_power: check::positive("omega_power", p.omega_power)?,
            rearm: check::in_range("rearm", p.rearm, 0.0, 1.0)?,
            activity_gate: p.activity_gate,
            f_min_retaught: check::non_negative("f_min_retaught", p.f_min_retaught)?,
        };
        let kappa0 = check::in_range("kappa0", p.kappa0, 0.0, 1.0)?;
        let sample = check::positive("omega_sample", p.omega_sample)?;
        let period_max = check::positive("period_max", p.period_max)?;
        let omega = OmegaChange::new(period_max, sample, ctx.dt);
        Ok(Self { core: AutomationLevel::new(cfg, kappa0, omega) })
    }
}

impl Block for AutomationLevelBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("p_d", PortType::Vec3, "m", "desired position (rotated, p'_d)"),
            InputPort::state("p", PortType::Vec3, "m", "tool tip position"),
            InputPort::state("F_h", PortType::Vec3, "N", "operator's force"),
            InputPort::state("R", PortType::Mat3, "1", "base to task rotation, third row n_c^T"),
            InputPort::state("pause", PortType::Bool, "", "hold kappa"),
            InputPort::state("Omega", PortType::F64, "rad/s", "fundamental frequency (its change per period)"),
            InputPort::state("F_d", PortType::Vec3, "N", "learned force on the environment"),
            InputPort::state("p_bar", PortType::Vec3, "1", "eq. (9)'s variance weights (is there a pattern)"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("kappa", PortType::F64, "1", "automation level in [0, 1]"),
            OutputPort::new("kappa_r", PortType::F64, "1/s", "rate of eq. (4)"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_f64(KAPPA, self.core.kappa());
        y.set_f64(KAPPA_R, self.core.kappa_r());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let p_tilde = u.vec3(P_D) - u.vec3(P);
        if !u.bool(PAUSE) {
            self.core.track_size(&u.vec3(P_D), tick.dt);
        }
        self.core.observe_omega(u.f64(OMEGA));
        let activity = AutomationLevel::activity(&u.vec3(P_BAR));
        self.core.step(&p_tilde, &u.vec3(F_H), &u.vec3(F_D), &u.mat3(R), activity, u.bool(PAUSE), tick.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::rotation::task_frame;
    use pa_graph_engine::Harness;
    use std::f64::consts::TAU;

    const DT: f64 = 0.001;
    /// Eq. (9)'s weights of a pattern in the plane (two axes moving, the normal still).
    const MOVING: Vector3<f64> = Vector3::new(1.0, 1.0, 4.54e-5);

    /// The printed eq. (4): absolute lambda_1, the whole |F_h|, no frequency term.
    fn printed() -> AutomationLevelParams {
        AutomationLevelParams {
            lambda_1_rel: 0.0,
            force_in_plane: false,
            lambda_3: 0.0,
            force_excess: false,
            activity_gate: false,
            f_min_retaught: 0.0,
            f_r_periods: 0.0,
            ..Default::default()
        }
    }

    fn harness(kappa0: f64) -> Harness {
        Harness::with_params::<AutomationLevelBlock>(AutomationLevelParams { kappa0, ..printed() }, DT)
    }

    /// With `force_in_plane` the pressing force (along n) does not count, the in-plane one
    /// does (by default, as printed, both count); with the default `lambda_1_rel` a 1.5 cm
    /// circle shrinks lambda_1 to 0.75 cm, so a 0.5 cm error gives a bracket of 1/3.
    #[test]
    fn pressing_does_not_count_and_lambda_1_follows_the_pattern_size() {
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        let p = AutomationLevelParams { kappa0: 0.5, force_in_plane: true, ..Default::default() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &table).set_vec3("F_h", Vector3::new(0.0, 0.0, 30.0)).set_vec3("p_bar", MOVING);
        let (r, w) = (0.015, TAU / 3.0);
        let mut t = 0.0;
        while t < 30.0 {
            let c = Vector3::new(0.5 + r * (w * t).cos(), r * (w * t).sin(), 0.3);
            h.set_vec3("p_d", c).set_vec3("p", c - Vector3::new(0.005, 0.0, 0.0)).tick();
            t += DT;
        }
        h.output();
        // kappa_r = (kappa + 0.01) (1 - 0.005 / 0.0075): positive although |F_h| = 30 N.
        let expected = (h.f64("kappa") + 0.01) * (1.0 - 0.005 / 0.0075);
        assert!((h.f64("kappa_r") - expected).abs() < 0.02 * expected, "{} vs {expected}", h.f64("kappa_r"));
        // 30 N in the plane makes it negative.
        h.set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0)).tick();
        assert!(h.output().f64("kappa_r") < 0.0);
        // The printed |F_h|: 30 N of pressing makes it negative too.
        let p = AutomationLevelParams { kappa0: 0.5, force_excess: false, ..Default::default() };
        let mut d = Harness::with_params::<AutomationLevelBlock>(p, DT);
        d.set_mat3("R", &table).set_vec3("F_h", Vector3::new(0.0, 0.0, 30.0)).tick();
        assert!(d.output().f64("kappa_r") < 0.0);
    }

    /// Analytic solution of eq. (4) with a constant bracket `a` before saturation.
    fn analytic(kappa0: f64, a: f64, f_r: f64, f_min: f64, t: f64) -> f64 {
        (kappa0 + f_r * f_min) * (a * t / f_r).exp() - f_r * f_min
    }

    /// Zero error and force: kappa(t) = 0.01 (e^t - 1) tick by tick, 1 exactly from
    /// t* = ln(101) = 4.6151 s on. An error along the normal does not count.
    #[test]
    fn rises_like_the_analytic_solution() {
        let t_star = 101f64.ln();
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        for normal_error in [0.0, 0.05] {
            let mut h = harness(0.0);
            h.set_mat3("R", &table).set_vec3("p_d", Vector3::new(0.4, 0.0, 0.1 - normal_error));
            h.set_vec3("p", Vector3::new(0.4, 0.0, 0.1));
            let mut first_one = None;
            for k in 0..6000 {
                h.tick();
                h.output();
                let t = (k + 1) as f64 * DT;
                let kappa = h.f64("kappa");
                if t < t_star {
                    let exact = analytic(0.0, 1.0, 1.0, 0.01, t);
                    assert!((kappa - exact).abs() < 1e-12, "t={t}: {kappa} vs {exact}");
                } else {
                    assert_eq!(kappa, 1.0, "t={t}");
                    first_one.get_or_insert(t);
                }
            }
            let first_one = first_one.unwrap_or(f64::NAN);
            eprintln!("kappa = 1 from t = {first_one:.3} s (t* = {t_star:.4} s)");
            assert!(first_one - t_star < DT + 1e-9);
            assert!((h.f64("kappa_r") - 1.01).abs() < 1e-12, "kappa_r = (1/f_r + f_min) at kappa = 1");
        }
    }

    /// `f_r_periods`: at Omega = 2 pi / 1.5 s the rise has f_r = 0.5 s (the analytic solution
    /// with it, 1 after 0.5 ln(101) s), and a negative bracket (a 30 N push) falls with f_r = 1 s.
    #[test]
    fn the_rise_is_tied_to_the_period_and_the_fall_is_not() {
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        let p = AutomationLevelParams { f_r_periods: 1.0 / 3.0, ..printed() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        let c = Vector3::new(0.4, 0.0, 0.1);
        h.set_mat3("R", &table).set_vec3("p_d", c).set_vec3("p", c).set_f64("Omega", TAU / 1.5);
        for k in 0..1000 {
            h.tick();
            let t = (k + 1) as f64 * DT;
            let exact = analytic(0.0, 1.0, 0.5, 0.01, t);
            let kappa = h.output().f64("kappa");
            assert!((kappa - exact).abs() < 1e-12, "t={t}: {kappa} vs {exact}");
        }
        let k0 = h.f64("kappa");
        h.set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0));
        let a = 1.0 - 30f64.powi(3) / 8000.0; // eq. (4)'s bracket at lambda_2 = 8000 N^3, no error
        for k in 0..100 {
            h.tick();
            let t = (k + 1) as f64 * DT;
            let kappa = h.output().f64("kappa");
            let exact = analytic(k0, a, 1.0, 0.01, t).max(0.0);
            assert!((kappa - exact).abs() < 1e-12, "t={t}: {kappa} vs {exact}");
        }
    }

    /// Other constants and a start above 0; an in-plane error halves the bracket.
    #[test]
    fn rise_follows_f_r_kappa0_and_the_in_plane_error() {
        let p = AutomationLevelParams { f_r: 2.0, f_min: 0.05, kappa0: 0.2, ..printed() };
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let r = task_frame(&n);
        let in_plane = r.row(0).transpose() * 0.01; // 1 cm: bracket 1 - 0.01/0.02 = 0.5
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &r).set_vec3("p_d", in_plane + 0.3 * n).set_vec3("p", Vector3::zeros());
        for k in 1..=3000 {
            h.tick();
            let t = k as f64 * DT;
            h.output();
            let exact = analytic(0.2, 0.5, 2.0, 0.05, t).min(1.0);
            assert!((h.f64("kappa") - exact).abs() < 1e-12, "t={t}");
        }
    }

    /// From kappa = 1, a 30 N grab (bracket 1 - 27000/8000 = -2.375): 0.5 after 0.288 s,
    /// 0 after 1.943 s if held; a 0.2 s spike leaves 1.01 e^{-0.475} - 0.01 = 0.618.
    #[test]
    fn drops_fast_on_a_30_n_force() {
        let a = 1.0 - 27_000.0 / 8000.0;
        let to_half = (1.01f64 / 0.51).ln() / -a;
        let to_zero = 101f64.ln() / -a;
        let force: Vector3<f64> = Vector3::new(12.0, -18.0, 20.78460969082653); // |F_h| = 30 N, oblique
        assert!((force.norm() - 30.0).abs() < 1e-12);
        let mut h = harness(1.0);
        h.set_vec3("F_h", force);
        let (mut half, mut zero) = (None, None);
        for k in 1..=2500 {
            h.tick();
            h.output();
            let t = k as f64 * DT;
            let kappa = h.f64("kappa");
            if t < to_zero {
                assert!((kappa - analytic(1.0, a, 1.0, 0.01, t)).abs() < 1e-12, "t={t}");
            } else {
                assert_eq!(kappa, 0.0);
            }
            if kappa <= 0.5 {
                half.get_or_insert(t);
            }
            if kappa == 0.0 {
                zero.get_or_insert(t);
            }
        }
        let (half, zero) = (half.unwrap_or(f64::NAN), zero.unwrap_or(f64::NAN));
        eprintln!("30 N: kappa 0.5 at {half:.3} s (analytic {to_half:.4}), 0 at {zero:.3} s (analytic {to_zero:.4})");
        assert!(half >= to_half && half - to_half < DT + 1e-9);
        assert!(zero >= to_zero && zero - to_zero < DT + 1e-9);
        // A 0.2 s spike.
        let mut h = harness(1.0);
        h.set_vec3("F_h", force).run(200);
        h.set_vec3("F_h", Vector3::zeros()).output();
        let exact = 1.01 * (-0.475f64).exp() - 0.01;
        eprintln!("0.2 s spike of 30 N: kappa {:.4} (analytic {exact:.4})", h.f64("kappa"));
        assert!((h.f64("kappa") - exact).abs() < 1e-12);
    }

    /// Random inputs: kappa never leaves [0, 1] and sits exactly on both ends.
    #[test]
    fn stays_in_the_unit_interval() {
        let mut h = harness(0.0);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut at_zero, mut at_one) = (0, 0);
        let (mut force, mut next_change) = (0.0, 0);
        for k in 0..200_000 {
            if k == next_change {
                force = if rnd() < 0.4 { 40.0 * rnd() } else { 0.0 };
                next_change += 1000 + (9000.0 * rnd()) as usize;
            }
            let err = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.01;
            h.set_vec3("p_d", err).set_vec3("F_h", Vector3::new(force, 0.0, 0.0)).tick();
            let kappa = h.f64("kappa");
            assert!((0.0..=1.0).contains(&kappa), "kappa = {kappa}");
            at_zero += (kappa == 0.0) as usize;
            at_one += (kappa == 1.0) as usize;
        }
        eprintln!("random inputs: kappa exactly 0 on {at_zero} ticks, exactly 1 on {at_one} ticks");
        assert!(at_zero > 1000 && at_one > 1000, "ends reached {at_zero} / {at_one} times");
    }

    /// While `pause` is true kappa is held, whatever the force; then it resumes.
    #[test]
    fn held_during_pause() {
        let mut h = harness(0.0);
        h.run(3000);
        h.output();
        let held = h.f64("kappa");
        assert!((held - analytic(0.0, 1.0, 1.0, 0.01, 3.0)).abs() < 1e-12);
        h.set_bool("pause", true).set_vec3("F_h", Vector3::new(0.0, 0.0, 50.0)).set_vec3("p_d", Vector3::x());
        for _ in 0..2000 {
            h.tick();
            assert_eq!(h.f64("kappa"), held);
        }
        h.output();
        assert_eq!(h.f64("kappa"), held);
        assert!(h.f64("kappa_r") < 0.0, "kappa_r still reports eq. (4)");
        h.set_bool("pause", false).set_vec3("F_h", Vector3::zeros()).set_vec3("p_d", Vector3::zeros()).run(1000);
        h.output();
        assert!((h.f64("kappa") - analytic(0.0, 1.0, 1.0, 0.01, 4.0)).abs() < 1e-12);
    }

    /// `force_excess`: pressing up to the learned force along n does not count; pressing 10 N
    /// beyond it, pulling off, or pushing along the plane does; with nothing learned it is |F_h|.
    #[test]
    fn pressing_the_learned_force_is_not_a_correction() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let r = task_frame(&n);
        let t: Vector3<f64> = r.row(0).transpose();
        let f_d = 20.0 * n + 4.0 * t; // 20 N into the surface, 4 N of friction
        assert!(force_excess(&r, &(20.0 * n), &f_d) < 1e-12);
        assert!(force_excess(&r, &(7.0 * n), &f_d) < 1e-12, "a share of the learned force");
        assert!((force_excess(&r, &(30.0 * n), &f_d) - 10.0).abs() < 1e-12);
        assert!((force_excess(&r, &(-5.0 * n), &f_d) - 5.0).abs() < 1e-12, "pulling the tool off");
        let grab = 20.0 * n + 30.0 * t;
        assert!((force_excess(&r, &grab, &f_d) - 30.0).abs() < 1e-12, "the in-plane part counts whole");
        let f_h = Vector3::new(3.0, -7.0, 12.0);
        assert!((force_excess(&r, &f_h, &Vector3::zeros()) - f_h.norm()).abs() < 1e-12, "nothing learned: |F_h|");
        // In the block: kappa rises while a person presses the learned 21 N (printed: it falls).
        for (excess, rises) in [(true, true), (false, false)] {
            let p = AutomationLevelParams { kappa0: 0.5, force_excess: excess, ..printed() };
            let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
            h.set_mat3("R", &r).set_vec3("F_h", 21.0 * n).set_vec3("F_d", 21.0 * n + 4.0 * t).run(1000);
            h.output();
            assert_eq!(h.f64("kappa") > 0.5, rises, "force_excess {excess}: kappa {}", h.f64("kappa"));
        }
    }

    /// `rho`: the change of Omega's mean from one of its periods to the next. A constant Omega
    /// (any ripple within a period) gives 0; a ramp of 1 % per period gives 0.01; a step of 10 %
    /// shows as 0.1 one period later and is gone after two.
    #[test]
    fn omega_change_is_per_period_and_relative() {
        let (omega, period) = (TAU / 4.0, 4.0);
        let run = |f: &dyn Fn(f64) -> f64, until: f64| {
            let mut c = OmegaChange::new(12.0, 0.01, DT);
            let mut t = 0.0;
            while t < until {
                c.push(f(t));
                t += DT;
            }
            c.rho()
        };
        let ripple = run(&|t| omega * (1.0 + 0.05 * (TAU * t / period).sin()), 30.0);
        assert!(ripple < 2e-3, "ripple at the period: rho {ripple}");
        // A ramp: Omega(t) = omega (1 + 0.01 t / period); at t = 30 s its period is T = 2 pi /
        // Omega(30) and the two means differ by omega 0.01 T / period.
        let ramp = run(&|t| omega * (1.0 + 0.01 * t / period), 30.0);
        let big_t = TAU / (omega * (1.0 + 0.01 * 30.0 / period));
        let expected = 0.01 * big_t / period / (1.0 + 0.01 * (30.0 - big_t / 2.0) / period);
        assert!((ramp - expected).abs() < 0.05 * expected, "ramp: rho {ramp}, expected {expected}");
        let step = |t: f64| if t < 10.0 { omega } else { 1.1 * omega };
        let one = run(&step, 10.0 + 0.95 * period / 1.1);
        assert!(one > 0.08, "a 10 % step one period on: rho {one}");
        let two = run(&step, 10.0 + 2.1 * period / 1.1);
        assert!(two < 1e-3, "two periods after the step: rho {two}");
    }

    /// The frequency term stops kappa's rise while Omega moves, never lowers it (kappa held at 1
    /// with Omega frozen after a change); with Omega steady kappa rises as printed; the printed
    /// form (lambda_3 = 0) ignores Omega.
    #[test]
    fn a_moving_omega_holds_kappa() {
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        let ramp = |t: f64| (TAU / 3.0) * (1.0 + 0.05 * t / 3.0); // 5 % per period
                                                                  // From 0, kappa rises until Omega's change shows (1 %/period of ramp takes a while to
                                                                  // show in the means), then is held: not a tick of rise from 6 s to 10 s.
        let p = AutomationLevelParams { lambda_3: 0.03, ..printed() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &table);
        let mut at_6 = f64::NAN;
        for k in 0..10_000 {
            h.set_f64("Omega", ramp(k as f64 * DT)).tick();
            if k == 6000 {
                at_6 = h.f64("kappa");
            }
        }
        h.output();
        let kappa = h.f64("kappa");
        eprintln!("Omega moving 5 %/period: kappa {at_6:.4} at 6 s, {kappa:.4} at 10 s");
        assert!(kappa > 0.0 && kappa < 0.5 && (kappa - at_6).abs() < 1e-12, "{at_6} -> {kappa}");
        assert_eq!(h.f64("kappa_r"), 0.0);
        // At kappa = 1 the moving Omega does not lower it; printed, kappa rises whatever Omega does.
        for (lambda_3, kappa0) in [(0.03, 1.0), (0.0, 0.0)] {
            let p = AutomationLevelParams { kappa0, lambda_3, ..printed() };
            let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
            h.set_mat3("R", &table);
            for k in 0..10_000 {
                h.set_f64("Omega", ramp(k as f64 * DT)).tick();
            }
            assert_eq!(h.f64("kappa"), 1.0, "lambda_3 {lambda_3}");
        }
        // Dented from 1 to about 0.6 by a force (not re-armed), kappa recovers as printed while
        // Omega moves; from 0.05 (re-armed) it is held.
        for (dent, recovers) in [(0.35, true), (2.2, false)] {
            let p = AutomationLevelParams { kappa0: 1.0, lambda_3: 0.03, ..printed() };
            let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
            h.set_mat3("R", &table).set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0));
            for k in 0..(dent * 1000.0) as usize {
                h.set_f64("Omega", ramp(k as f64 * DT)).tick();
            }
            h.set_vec3("F_h", Vector3::zeros());
            let dented = h.f64("kappa");
            for k in 0..5000 {
                h.set_f64("Omega", ramp(dent + k as f64 * DT)).tick();
            }
            let kappa = h.f64("kappa");
            eprintln!("dented to {dented:.3}: kappa {kappa:.3} 5 s later");
            assert!(dented < 0.7 && (kappa == 1.0) == recovers, "dented to {dented}: {kappa}");
        }
        // Omega steady: rises as printed after two periods of Omega samples.
        let p = AutomationLevelParams { kappa0: 0.3, lambda_3: 0.03, ..printed() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &table).set_f64("Omega", TAU / 3.0).run(1000);
        h.output();
        assert!((h.f64("kappa") - analytic(0.3, 1.0, 1.0, 0.01, 1.0)).abs() < 1e-12);
        // An error lowers kappa as printed whatever Omega does.
        let p = AutomationLevelParams { kappa0: 1.0, lambda_3: 0.03, ..printed() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &table).set_vec3("p_d", Vector3::new(0.04, 0.0, 0.0)); // bracket 1 - 2 = -1
        for k in 0..500 {
            h.set_f64("Omega", ramp(k as f64 * DT)).tick();
        }
        h.output();
        assert!((h.f64("kappa") - analytic(1.0, -1.0, 1.0, 0.01, 0.5)).abs() < 1e-12);
    }

    /// Eq. (9)'s weights (from a `frequency_extractor` fed the tip) gate the rise: a tool held
    /// still (0.2 mm of jitter), tracked perfectly and pushed by nobody, leaves kappa at 0
    /// (printed: 1 after 4.6 s); a 3 cm or a 12 cm circle in the plane takes kappa to 1 at
    /// most 0.8 s after the printed t* = ln(101) (measured 0.77 s and 0.14 s: the window's
    /// variance of a 3 cm circle passes p0 after about 0.55 s of it, a 12 cm one's after 0.14 s;
    /// in the closed loop the blend into the pattern fills the window first); a held tool does not lower a kappa already
    /// risen, and an error still lowers kappa as printed.
    #[test]
    fn no_rise_without_a_pattern() {
        use crate::learning::frequency_extractor::FrequencyExtractorBlock;
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        // kappa after `secs` of tip `p(t)` (= p_d), from `kappa0`, gate on or off.
        let run = |p: &dyn Fn(f64) -> Vector3<f64>, secs: f64, kappa0: f64, gate: bool| {
            let mut fx = Harness::with_defaults::<FrequencyExtractorBlock>(DT);
            fx.set_vec3("omega", Vector3::new(TAU / 3.0, TAU / 3.0, 1.0));
            let params = AutomationLevelParams { kappa0, activity_gate: gate, ..printed() };
            let mut h = Harness::with_params::<AutomationLevelBlock>(params, DT);
            h.set_mat3("R", &table);
            let mut first_one = None;
            for k in 0..(secs / DT) as usize {
                let x = p(k as f64 * DT);
                let p_bar = fx.set_vec3("p", x).tick().vec3("p_bar");
                h.set_vec3("p_d", x).set_vec3("p", x).set_vec3("p_bar", p_bar).tick();
                if h.f64("kappa") >= 1.0 {
                    first_one.get_or_insert(k as f64 * DT);
                }
            }
            (h.f64("kappa"), first_one)
        };
        let jitter = |t: f64| Vector3::new(0.5 + 2e-4 * (37.0 * t).sin(), 2e-4 * (23.0 * t).cos(), 0.1);
        let (still, _) = run(&jitter, 10.0, 0.0, true);
        let (printed_still, _) = run(&jitter, 10.0, 0.0, false);
        eprintln!("held still 10 s: kappa {still:.2e} (printed {printed_still})");
        assert!(still < 1e-3, "held still: kappa {still}");
        assert_eq!(printed_still, 1.0);
        let (kept, _) = run(&jitter, 5.0, 0.6, true);
        assert!((kept - 0.6).abs() < 1e-3, "held still from 0.6: {kept}");
        let t_star = 101f64.ln();
        for r in [0.03, 0.12] {
            let circle = |t: f64| Vector3::new(0.5 + r * (TAU * t / 3.0).cos(), r * (TAU * t / 3.0).sin(), 0.1);
            let (kappa, first_one) = run(&circle, 8.0, 0.0, true);
            let first_one = first_one.unwrap_or(f64::INFINITY);
            eprintln!("circle r = {r} m: kappa 1 at {first_one:.3} s (printed {t_star:.3} s)");
            assert!(kappa == 1.0 && first_one < t_star + 0.8, "r = {r}: {first_one}");
        }
        // A negative bracket lowers kappa whatever the weights.
        let p = AutomationLevelParams { kappa0: 1.0, ..printed() };
        let mut h =
            Harness::with_params::<AutomationLevelBlock>(AutomationLevelParams { activity_gate: true, ..p }, DT);
        h.set_mat3("R", &table).set_vec3("p_d", Vector3::new(0.04, 0.0, 0.0)).run(500); // bracket -1
        h.output();
        assert!((h.f64("kappa") - analytic(1.0, -1.0, 1.0, 0.01, 0.5)).abs() < 1e-12);
    }

    #[test]
    fn plane_error_drops_the_normal_component() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let e = Vector3::new(0.1, 0.2, -0.3);
        let expected = e - n * n.dot(&e);
        assert!((plane_error(&task_frame(&n), &e) - expected).norm() < 1e-15);
    }

    /// `f_min_retaught`: the first rise from 0 is the printed one (f_min); after kappa has been
    /// 1 and a force took it to 0 (a grab), it rises from 0 like the analytic solution with
    /// f_min_retaught, 1 after ln(21) s; a dent that stops above `rearm` recovers with f_min.
    #[test]
    fn a_grab_after_a_takeover_rises_with_f_min_retaught() {
        let p = AutomationLevelParams { f_min_retaught: 0.05, ..printed() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.run(3000).output();
        assert!((h.f64("kappa") - analytic(0.0, 1.0, 1.0, 0.01, 3.0)).abs() < 1e-12, "first rise: f_min");
        h.run(2000).output();
        assert_eq!(h.f64("kappa"), 1.0);
        h.set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0)).run(2500).output(); // the grab: kappa to 0
        assert_eq!(h.f64("kappa"), 0.0);
        h.set_vec3("F_h", Vector3::zeros());
        let mut first_one = None;
        for k in 1..=4000 {
            h.tick().output();
            let t = k as f64 * DT;
            let kappa = h.f64("kappa");
            if kappa < 1.0 {
                assert!((kappa - analytic(0.0, 1.0, 1.0, 0.05, t)).abs() < 1e-12, "t={t}: {kappa}");
            } else {
                first_one.get_or_insert(t);
            }
        }
        let first_one = first_one.unwrap_or(f64::NAN);
        eprintln!("after a grab: kappa 1 at {first_one:.3} s (ln 21 = {:.3} s)", 21f64.ln());
        assert!(first_one >= 21f64.ln() && first_one - 21f64.ln() < DT + 1e-9);
        // A dent to about 0.6 (above rearm) recovers as printed.
        h.set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0)).run(200).output();
        h.set_vec3("F_h", Vector3::zeros());
        let dented = h.f64("kappa");
        assert!(dented > 0.5 && dented < 0.7, "dented to {dented}");
        h.run(300).output();
        assert!((h.f64("kappa") - analytic(dented, 1.0, 1.0, 0.01, 0.3)).abs() < 1e-12, "dented to {dented}");
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(DT, ".");
        let bad = [
            ("f_r", AutomationLevelParams { f_r: 0.0, ..Default::default() }),
            ("f_min", AutomationLevelParams { f_min: -0.01, ..Default::default() }),
            ("lambda_1", AutomationLevelParams { lambda_1: f64::NAN, ..Default::default() }),
            ("lambda_2", AutomationLevelParams { lambda_2: f64::INFINITY, ..Default::default() }),
            ("kappa0", AutomationLevelParams { kappa0: 1.5, ..Default::default() }),
            ("lambda_3", AutomationLevelParams { lambda_3: -0.1, ..Default::default() }),
            ("omega_power", AutomationLevelParams { omega_power: 0.0, ..Default::default() }),
            ("omega_sample", AutomationLevelParams { omega_sample: 0.0, ..Default::default() }),
            ("period_max", AutomationLevelParams { period_max: f64::NAN, ..Default::default() }),
            ("rearm", AutomationLevelParams { rearm: 1.5, ..Default::default() }),
            ("f_min_retaught", AutomationLevelParams { f_min_retaught: -0.1, ..Default::default() }),
        ];
        for (name, p) in bad {
            let e = AutomationLevelBlock::build(p, &ctx).err().expect(name);
            assert_eq!(e.param.as_deref(), Some(name));
        }
    }
}

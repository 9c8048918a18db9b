//! `frequency_extractor`: the task's fundamental frequency `Omega` from the
//! oscillators' frequencies, discarding axes without motion, eq. (9).
//!
//! # Equations
//! - `p_v = VAR(p)`, per axis, over the last `N_v` samples (population variance,
//!   `O(1)` per tick and stable over hours: see [`super::sliding_variance`]).
//! - `p_bar_i = 1 / (1 + exp(-a_s (p_v_i - p0)))` (the logistic sigmoid of Sec. II-C).
//! - eq. (9): `Omega = min_i { omega_i / (p_bar_i / max_k p_bar_k) }`.
//!
//! # The paper's `a_s = 10` and the units of the variance
//! With SI variances the printed values do not discard anything. At zero variance
//! the sigmoid is `1/(1 + exp(a_s p0))`, close to 0 only if `a_s p0 >> 1`, and the
//! paper has `a_s p0 = 10 * 1e-4 = 1e-3`:
//!
//! | reading | `p_bar` idle (`p_v = 0`) | `p_bar` moving (`p_v = 1e-3 m^2`, 4.5 cm sine) | idle `omega` multiplied by |
//! |---|---|---|---|
//! | literal, `a_s = 10 m^-2` | 0.49975 | 0.50225 | 1.005 |
//! | `a_s = 10 / p0 = 1e5 m^-2` | 4.54e-5 | 1.0 | 22 000 |
//!
//! Read literally, an idle axis whose oscillator stayed at its initial 1.9 rad/s
//! would be picked as `Omega` for any task faster than 1.9 rad/s. No choice of
//! length unit helps (the idle value only depends on the product `a_s p0`). The
//! statement "if `p_v` is smaller than `p0` then `p_bar` is close to zero" holds
//! when the steepness is read relative to the threshold,
//! `p_bar = 1/(1 + exp(-10 (p_v - p0)/p0))`, i.e. `a_s = 10/p0 = 1e5 m^-2` in the
//! printed formula: `p_bar` is 0.01 at `p_v = 0.54 p0`, 0.5 at `p0 = 1e-4 m^2`
//! (a standard deviation of 1 cm) and 0.99 at `p_v = 1.46 p0`. That is this block's
//! default; `a_s` stays a parameter (unit 1/m^2).
//!
//! # When every axis is below the threshold
//! The ratios `p_bar_i / max_k p_bar_k` lie in (0, 1] and equal exactly 1 for the
//! axis of largest variance, whose quotient is its own `omega_i`; every other
//! quotient is `>= omega_i`. So `Omega` is always finite and at most the
//! frequency of the most-varying axis. With all axes idle and equal variances
//! (e.g. all zero: every `p_bar = 4.54e-5`) every ratio is 1 and `Omega = min_i
//! omega_i`, the plain minimum. The ratios are computed in the log domain
//! (`ln p_bar = -softplus(-x)`) so that a sigmoid underflowing to 0 never gives
//! `0/0`, and `omega_i = 0` gives a quotient of 0, not `0 * inf`.
//!
//! An idle axis is discarded only if its `omega_i` is not itself near zero: a
//! quotient `omega_i * 22 000` must exceed the task frequency. On a bench the
//! `afo_bank` leaves an idle axis at its initial frequency, but in contact the
//! idle axis still moves by fractions of a millimetre (the surface's compliance
//! under a varying force) and its oscillator can collapse to `omega_i = 0`,
//! which eq. (9) as printed would return as `Omega`. So every `omega_i` enters
//! eq. (9) as `max(omega_i, omega_floor)` (`omega_floor` = 0.1 rad/s, a period of
//! a minute): a frequency near zero is never the fundamental, as Sec. II-C intends.
//!
//! # The frequencies' mean over one period
//! With `mean_periods > 0` (default 1) each `omega_i` enters eq. (9) as its mean over the
//! last `mean_periods` of its own periods, `n_i = mean_periods 2 pi / (omega_bar_i dt)`
//! samples (`omega_bar_i` the mean so far; see [`super::period_mean`]). An oscillator
//! ripples at the frequency of its signal whenever the signal is not a pure sinusoid plus
//! offset (more harmonics than `M`, a distorted demonstration) or not yet locked; eq. (9)
//! takes the minimum of the rippling `omega_i`, which biases `Omega` low, and the automation
//! level freezes it at whatever phase of the ripple it reaches 0.99. Measured on a circle
//! demonstrated on a door facing y (`door_y_circle`, 4 s): both in-plane oscillators rippled
//! by +-4 % at 0.25 Hz for the whole demonstration, `Omega` sat 3 % low and froze 7.6 % low.
//! A mean over exactly one period has zeros at every multiple of that frequency: `Omega`
//! froze 0.9 % off (README: deviations). The samples are taken, and frozen, with the
//! variances' (below). 0 gives eq. (9) on the instantaneous `omega_i`, as printed.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | |
//! |---|---|---|---|---|---|
//! | `p` | in | vec3 | m | no (state) | position samples |
//! | `omega` | in | vec3 | rad/s | yes | oscillators' frequencies |
//! | `kappa` | in | f64 | 1 | no (state) | automation level: the window takes no samples once kappa >= `freeze_above` (0.99) |
//! | `hold` | in | bool | | no (state) | the window takes no samples while true (pause) |
//! | `Omega` | out | f64 | rad/s | | fundamental frequency, eq. (9) |
//! | `p_v` | out | vec3 | m^2 | | sliding variances |
//! | `p_bar` | out | vec3 | 1 | | sigmoid weights |
//! | `omega_used` | out | vec3 | rad/s | | the `omega_i` eq. (9) takes: their means over one period (`omega` itself with `mean_periods = 0` or before the first sample) |
//!
//! The variances in the outputs are those of the samples up to the previous tick
//! (`p` is a state input, read in the update phase).
//!
//! # Parameters
//! | name | default | unit | |
//! |---|---|---|---|
//! | `n_v` | 2000 (paper) | samples | window `N_v` |
//! | `a_s` | 1e5 (= the paper's 10, relative to `p0`) | 1/m^2 | sigmoid steepness |
//! | `p0` | 1e-4 (paper) | m^2 | variance threshold |
//! | `omega_floor` | 0.1 | rad/s | smallest `omega_i` taken into eq. (9) |
//! | `freeze_above` | 0.99 | 1 | no new samples from this `kappa` on |
//! | `mean_periods` | 1 (paper: 0) | periods | `omega_i` averaged over this many of its periods |
//! | `max_period` | 12 | s | longest period the mean covers (buffer length) |

use super::period_mean::PeriodMean;
use super::sliding_variance::SlidingVariance;
use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::f64::consts::TAU;

/// `ln(1/(1 + exp(-x)))`, the log of the logistic sigmoid, without overflow.
fn log_sigmoid(x: f64) -> f64 {
    // -softplus(-x) = -(max(-x, 0) + ln(1 + exp(-|x|)))
    -((-x).max(0.0) + (-x.abs()).exp().ln_1p())
}

/// The sigmoid weight `p_bar = 1/(1 + exp(-a_s (p_v - p0)))` of Sec. II-C.
pub fn sigmoid_weight(p_v: f64, a_s: f64, p0: f64) -> f64 {
    log_sigmoid(a_s * (p_v - p0)).exp()
}

/// Eq. (9): the fundamental frequency from the frequencies `omega` and the
/// variances `p_v` of each axis; writes the sigmoid weights into `p_bar`.
/// Finite for finite `omega` (see the module docs).
pub fn fundamental_frequency(
    omega: &[f64; 3],
    p_v: &[f64; 3],
    a_s: f64,
    p0: f64,
    omega_floor: f64,
    p_bar: &mut [f64; 3],
) -> f64 {
    let mut ln = [0.0; 3];
    for i in 0..3 {
        ln[i] = log_sigmoid(a_s * (p_v[i] - p0));
        p_bar[i] = ln[i].exp();
    }
    let ln_max = ln.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut omega_min = f64::INFINITY;
    for i in 0..3 {
        // omega_i / (p_bar_i / max p_bar) = omega_i * exp(ln max - ln p_bar_i)
        let w = omega[i].max(omega_floor);
        let q = if w == 0.0 { 0.0 } else { w * (ln_max - ln[i]).exp() };
        omega_min = omega_min.min(q);
    }
    omega_min
}

/// Pure core of the extractor: three sliding variances and eq. (9).
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyExtractor {
    windows: [SlidingVariance; 3],
    a_s: f64,
    p0: f64,
    omega_floor: f64,
}

impl FrequencyExtractor {
    /// A window of `n_v` samples, steepness `a_s` (1/m^2), threshold `p0` (m^2),
    /// smallest frequency taken into eq. (9) `omega_floor` (rad/s).
    pub fn new(n_v: usize, a_s: f64, p0: f64, omega_floor: f64) -> Self {
        let w = SlidingVariance::new(n_v);
        Self { windows: [w.clone(), w.clone(), w], a_s, p0, omega_floor }
    }

    /// Adds one position sample.
    pub fn push(&mut self, p: &[f64]) {
        for (w, x) in self.windows.iter_mut().zip(p) {
            w.push(*x);
        }
    }

    /// The current variances `p_v` (m^2).
    pub fn variances(&self) -> [f64; 3] {
        [self.windows[0].variance(), self.windows[1].variance(), self.windows[2].variance()]
    }

    /// `(Omega, p_bar)` for the frequencies `omega`, eq. (9).
    pub fn extract(&self, omega: &[f64; 3]) -> (f64, [f64; 3]) {
        let mut p_bar = [0.0; 3];
        let o = fundamental_frequency(omega, &self.variances(), self.a_s, self.p0, self.omega_floor, &mut p_bar);
        (o, p_bar)
    }
}

params! {
    /// Parameters of [`FrequencyExtractorBlock`].
    pub struct FrequencyExtractorParams {
        /// Window `N_v` of the sliding variance, in samples (paper: 2000).
        n_v: usize = 2000, "samples";
        /// Sigmoid steepness `a_s` (1/m^2). The paper's `a_s = 10` read relative to
        /// the threshold: `10 / p0 = 1e5` (see the module docs; the literal 10 does
        /// not discard idle axes).
        a_s: f64 = 1e5, "1/m^2";
        /// Variance threshold `p0` (paper: 1e-4 m^2, a standard deviation of 1 cm).
        p0: f64 = 1e-4, "m^2";
        /// Each `omega_i` enters eq. (9) as at least this: a near-zero frequency is never the
        /// fundamental (see the module docs).
        omega_floor: f64 = 0.1, "rad/s";
        /// The window takes no samples while `kappa >= freeze_above` (the task is learned) or
        /// `hold`. Below 1 so that the short dips of kappa when the tool touches a rotated
        /// surface after a pause do not feed the approach motion into it.
        freeze_above: f64 = 0.99, "1";
        /// Each `omega_i` enters eq. (9) as its mean over the last `mean_periods` of its own
        /// periods `2 pi / omega_i` (module docs); 0: the instantaneous `omega_i`, as printed.
        mean_periods: f64 = 1.0, "1";
        /// Longest period the mean covers (its buffer: `mean_periods max_period / dt` samples).
        max_period: f64 = 12.0, "s";
    }
}

/// `frequency_extractor` block: eq. (9). See the module docs for ports and parameters.
pub struct FrequencyExtractorBlock {
    core: FrequencyExtractor,
    freeze_above: f64,
    /// The means of the frequencies over their periods (`mean_periods > 0`).
    means: Option<[PeriodMean; 3]>,
    /// Samples per period at 1 rad/s times `mean_periods`: `mean_periods 2 pi / dt`.
    samples_per_rad: f64,
    /// The last output's eq. (9): evaluated again only when its inputs changed (never
    /// while the window is frozen, most of a run).
    last: Option<Eq9Memo>,
}

/// One evaluation of eq. (9): the bits of its `omega_i` and variances, its `Omega` and weights.
#[derive(Clone, Copy)]
struct Eq9Memo {
    key: ([u64; 3], [u64; 3]),
    omega: f64,
    p_bar: [f64; 3],
}

const IN_P: usize = 0;
const IN_OMEGA: usize = 1;
const IN_KAPPA: usize = 2;
const IN_HOLD: usize = 3;
const OUT_OMEGA: usize = 0;
const OUT_PV: usize = 1;
const OUT_PBAR: usize = 2;
const OUT_OMEGA_USED: usize = 3;

impl BlockKind for FrequencyExtractorBlock {
    const KIND: &'static str = "frequency_extractor";
    const SUMMARY: &'static str = "fundamental frequency Omega from the oscillators, discarding idle axes (eq. 9)";
    type Params = FrequencyExtractorParams;

    fn build(p: FrequencyExtractorParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("n_v", p.n_v, 2)?;
        check::at_most("n_v", p.n_v, limits::MAX_WINDOW, "limits::MAX_WINDOW")?;
        check::positive("a_s", p.a_s)?;
        check::non_negative("p0", p.p0)?;
        check::non_negative("omega_floor", p.omega_floor)?;
        let mean_periods = check::non_negative("mean_periods", p.mean_periods)?;
        let max_period = check::positive("max_period", p.max_period)?;
        let means = if mean_periods > 0.0 {
            let cap = (mean_periods * max_period / _ctx.dt).ceil();
            if cap > limits::MAX_WINDOW as f64 {
                return Err(ParamError::new("max_period", "mean_periods max_period / dt exceeds limits::MAX_WINDOW"));
            }
            let m = PeriodMean::new(cap as usize);
            Some([m.clone(), m.clone(), m])
        } else {
            None
        };
        Ok(Self {
            core: FrequencyExtractor::new(p.n_v, p.a_s, p.p0, p.omega_floor),
            freeze_above: check::in_range("freeze_above", p.freeze_above, 0.0, 1.0)?,
            means,
            samples_per_rad: mean_periods * TAU / _ctx.dt,
            last: None,
        })
    }
}

impl Block for FrequencyExtractorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("p", PortType::Vec3, "m", "position samples"),
            InputPort::feedthrough("omega", PortType::Vec3, "rad/s", "frequencies of the oscillators"),
            InputPort::state("kappa", PortType::F64, "1", "automation level: no new samples at kappa = 1"),
            InputPort::state("hold", PortType::Bool, "", "no new samples while true (pause)"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("Omega", PortType::F64, "rad/s", "fundamental frequency, eq. (9)"),
            OutputPort::new("p_v", PortType::Vec3, "m^2", "sliding variance of p over N_v samples"),
            OutputPort::new("p_bar", PortType::Vec3, "1", "sigmoid weights of the variances"),
            OutputPort::new(
                "omega_used",
                PortType::Vec3,
                "rad/s",
                "the omega_i eq. (9) takes: their means over one period",
            ),
        ]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let w = u.slice(IN_OMEGA);
        let mut omega = [w[0], w[1], w[2]];
        if let Some(means) = &self.means {
            for (o, m) in omega.iter_mut().zip(means) {
                *o = m.mean().unwrap_or(*o);
            }
        }
        let p_v = self.core.variances();
        let key = (omega.map(f64::to_bits), p_v.map(f64::to_bits));
        let (o, p_bar) = match self.last {
            Some(m) if m.key == key => (m.omega, m.p_bar),
            _ => {
                // FrequencyExtractor::extract on the variances just read.
                let c = &self.core;
                let mut p_bar = [0.0; 3];
                let o = fundamental_frequency(&omega, &p_v, c.a_s, c.p0, c.omega_floor, &mut p_bar);
                self.last = Some(Eq9Memo { key, omega: o, p_bar });
                (o, p_bar)
            }
        };
        y.set_f64(OUT_OMEGA, o);
        y.set_slice(OUT_PV, &p_v);
        y.set_slice(OUT_PBAR, &p_bar);
        y.set_slice(OUT_OMEGA_USED, &omega);
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        let p = u.slice(IN_P);
        // The variances are learned like the frequencies: frozen once the task is learned
        // (kappa >= freeze_above) and during a pause, whose lift-off would make the idle axis vary.
        if u.f64(IN_KAPPA) < self.freeze_above && !u.bool(IN_HOLD) && p.iter().all(|x| x.is_finite()) {
            self.core.push(p);
            if let Some(means) = &mut self.means {
                let w = u.slice(IN_OMEGA);
                for (m, &wi) in means.iter_mut().zip(w) {
                    if wi.is_finite() {
                        // One period of the frequency's own mean so far (the sample itself first).
                        let w_mean = m.mean().unwrap_or(wi).max(self.core.omega_floor).max(1e-9);
                        m.push(wi, (self.samples_per_rad / w_mean).round() as usize);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;
    use std::f64::consts::TAU;

    #[test]
    fn literal_paper_value_barely_moves_the_sigmoid() {
        // The numbers of the table in the module docs.
        let idle = sigmoid_weight(0.0, 10.0, 1e-4);
        let moving = sigmoid_weight(1e-3, 10.0, 1e-4);
        assert!((idle - 0.49975).abs() < 1e-5 && (moving - 0.50225).abs() < 1e-5);
        let idle = sigmoid_weight(0.0, 1e5, 1e-4);
        assert!((idle - 1.0 / (1.0 + 10f64.exp())).abs() < 1e-12);
        assert!((sigmoid_weight(1e-4, 1e5, 1e-4) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn all_idle_gives_the_plain_minimum() {
        let mut p_bar = [0.0; 3];
        let o = fundamental_frequency(&[3.0, 2.0, 5.0], &[0.0; 3], 1e5, 1e-4, 0.1, &mut p_bar);
        assert_eq!(o, 2.0);
        // Even with a steepness that underflows the sigmoid to exactly 0.
        let o = fundamental_frequency(&[3.0, 2.0, 5.0], &[0.0, 1e-9, 0.0], 1e12, 1e-4, 0.1, &mut p_bar);
        assert!(o.is_finite() && o > 0.0, "{o}");
        assert_eq!(p_bar, [0.0; 3]);
        // omega = 0 on the most-varying axis gives 0 without a floor, not NaN; the floor then.
        let o = fundamental_frequency(&[0.0, 2.0, 5.0], &[1e-2, 0.0, 0.0], 1e5, 1e-4, 0.0, &mut p_bar);
        assert_eq!(o, 0.0);
        let o = fundamental_frequency(&[0.0, 2.0, 5.0], &[1e-2, 0.0, 0.0], 1e5, 1e-4, 0.1, &mut p_bar);
        assert_eq!(o, 0.1);
    }

    #[test]
    fn an_idle_axis_whose_oscillator_collapsed_to_zero_is_discarded() {
        // The idle z oscillator has gone to 0 (contact micro-motion); x, y move at 2.1 rad/s.
        let mut p_bar = [0.0; 3];
        let o = fundamental_frequency(&[2.1, 2.1, 0.0], &[3e-3, 3e-3, 1e-9], 1e5, 1e-4, 0.1, &mut p_bar);
        assert_eq!(o, 2.1);
        // Eq. (9) as printed (no floor) would return the collapsed axis.
        let o = fundamental_frequency(&[2.1, 2.1, 0.0], &[3e-3, 3e-3, 1e-9], 1e5, 1e-4, 0.0, &mut p_bar);
        assert_eq!(o, 0.0);
    }

    #[test]
    fn the_window_takes_no_samples_at_kappa_one_or_on_hold() {
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(1e-3);
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            h.set_vec3("p", Vector3::new((2.0 * t).sin() * 0.1, 0.0, 0.0)).tick();
        }
        let before = h.output().vec3("p_v");
        h.set_f64("kappa", 1.0).set_vec3("p", Vector3::new(0.0, 0.0, 0.5)).run(500);
        assert_eq!(h.output().vec3("p_v"), before);
        h.set_f64("kappa", 0.0).set_bool("hold", true).run(500);
        assert_eq!(h.output().vec3("p_v"), before);
        h.set_bool("hold", false).run(10);
        assert!(h.output().vec3("p_v")[2] > 0.0, "samples again once learning resumes");
    }

    fn run(h: &mut Harness, omega: [f64; 3], p: impl Fn(f64) -> Vector3<f64>, n: usize) {
        for _ in 0..n {
            let t = h.time();
            h.set_vec3("p", p(t)).set_vec3("omega", Vector3::from(omega)).tick();
        }
    }

    #[test]
    fn idle_axis_is_discarded() {
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(0.001);
        let w = TAU * 0.5;
        // x and y move at w, z is idle but its oscillator sits at a lower frequency.
        let p = |t: f64| Vector3::new(0.5 + 0.1 * (w * t).cos(), 0.1 * (w * t).sin(), 0.3);
        run(&mut h, [w, w, 1.9], p, 3000);
        h.output();
        assert!((h.f64("Omega") - w).abs() < 1e-12, "{}", h.f64("Omega"));
        let pv = h.vec3("p_v");
        assert!(pv.z == 0.0 && (pv.x - 0.005).abs() < 1e-4, "{pv}");
        assert!(h.vec3("p_bar").z < 1e-4);
    }

    #[test]
    fn figure_eight_gives_the_lower_frequency() {
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(0.001);
        let w = TAU * 0.25;
        let p = |t: f64| Vector3::new(0.15 * (w * t).sin(), 0.6 + 0.075 * (2.0 * w * t).sin(), 0.2);
        run(&mut h, [w, 2.0 * w, 1.0], p, 4000);
        h.output();
        assert!((h.f64("Omega") - w).abs() < 1e-12, "{}", h.f64("Omega"));
    }

    #[test]
    fn all_axes_idle_stays_finite() {
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(0.001);
        run(&mut h, [2.0, 1.5, 3.0], |_| Vector3::new(0.4, -0.2, 0.3), 2500);
        h.output();
        assert_eq!(h.f64("Omega"), 1.5);
        // Before any sample, too.
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(0.001);
        h.set_vec3("omega", Vector3::new(2.0, 1.5, 3.0)).output();
        assert_eq!(h.f64("Omega"), 1.5);
    }

    /// The worst and the mean relative error of Omega over the last of 3 periods of a circle at
    /// `w` whose two oscillators ripple by 4 % at `w`, in quadrature (so that eq. (9)'s minimum
    /// is biased low), with `mean_periods`.
    fn rippling_circle(mean_periods: f64) -> (f64, f64) {
        let params = FrequencyExtractorParams { mean_periods, ..Default::default() };
        let mut h = Harness::with_params::<FrequencyExtractorBlock>(params, 0.001);
        let w = TAU / 4.0;
        let (mut worst, mut sum) = (0.0_f64, 0.0);
        for k in 0..12_000 {
            let t = h.time();
            let p = Vector3::new(0.08 * (w * t).cos(), 0.08 * (w * t).sin(), 0.0);
            let omega = Vector3::new(w * (1.0 + 0.04 * (w * t).sin()), w * (1.0 + 0.04 * (w * t).cos()), 0.5);
            h.set_vec3("p", p).set_vec3("omega", omega).tick();
            if k >= 8000 {
                let err = h.f64("Omega") / w - 1.0;
                worst = if err.abs() > worst.abs() { err } else { worst };
                sum += err;
            }
        }
        (worst, sum / 4000.0)
    }

    #[test]
    fn the_mean_over_one_period_cancels_a_ripple_at_the_signal_frequency() {
        // Eq. (9) on the instantaneous frequencies: the minimum of the two ripples, 4 % low at
        // worst and 1.8 % (0.04 * 2^(1/2) / pi) low on average. Over one period: exact up to the
        // window's one-sample rounding.
        let (worst, mean) = rippling_circle(0.0);
        eprintln!(
            "rippling circle as printed: Omega {:.2} % off at worst, {:.2} % on average",
            worst * 100.0,
            mean * 100.0
        );
        assert!(worst < -0.039 && mean < -0.017, "{worst} {mean}");
        let (worst, mean) = rippling_circle(1.0);
        eprintln!("with the mean: {:.4} % at worst, {:.4} % on average", worst * 100.0, mean * 100.0);
        assert!(worst.abs() < 1e-3 && mean.abs() < 1e-3, "{worst} {mean}");
    }

    #[test]
    fn the_mean_is_frozen_with_the_window() {
        let mut h = Harness::with_defaults::<FrequencyExtractorBlock>(0.001);
        let p = |t: f64| Vector3::new(0.1 * (2.0 * t).cos(), 0.1 * (2.0 * t).sin(), 0.0);
        run(&mut h, [2.0, 2.0, 0.5], p, 3000);
        h.output();
        assert!((h.f64("Omega") - 2.0).abs() < 1e-12, "{}", h.f64("Omega"));
        // Learned (kappa = 1) or paused: a new omega does not enter the mean.
        h.set_f64("kappa", 1.0);
        run(&mut h, [3.0, 3.0, 0.5], p, 500);
        h.set_f64("kappa", 0.0).set_bool("hold", true);
        run(&mut h, [3.0, 3.0, 0.5], p, 500);
        h.output();
        assert!((h.f64("Omega") - 2.0).abs() < 1e-12, "{}", h.f64("Omega"));
        // Learning again: it moves towards the new frequency.
        h.set_bool("hold", false);
        run(&mut h, [3.0, 3.0, 0.5], p, 500);
        h.output();
        // 0.5 s of 3 rad/s in a window of one period at 2 rad/s (3.14 s): 2.16.
        assert!(h.f64("Omega") > 2.1, "{}", h.f64("Omega"));
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let e =
            FrequencyExtractorBlock::build(FrequencyExtractorParams { max_period: 0.0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("max_period"));
        let e = FrequencyExtractorBlock::build(FrequencyExtractorParams { n_v: 1, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("n_v"));
        let e = FrequencyExtractorBlock::build(FrequencyExtractorParams { a_s: f64::NAN, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("a_s"));
    }
}

//! `reseeded_frequency`: eq. (9) (`frequency_extractor`, unchanged inside), whose `Omega` is
//! corrected after a pattern change by an estimate independent of the oscillators.
//!
//! # Why (a deviation from the paper; README: deviations)
//! After a grab the person demonstrates a new pattern and the oscillators (eqs. (5)-(8))
//! relock from wherever the old pattern and the grab left them, slowly and chaotically: on
//! the envelope's `grab60_ellipse_T3.5` the short axis' oscillator sat at its floor for four
//! periods and eq. (9)'s `Omega` was 30-60 % low from 1.5 to 4.5 periods after the grab;
//! kappa took the new pattern over 4.3-8.6 periods after the grab (issue #9 asks for 4, the
//! paper claims 2-3), against 2.7-3.5 periods with an exact `Omega` from the grab on.
//!
//! # Method
//! The same ports as `frequency_extractor` (a drop-in kind), and its output while nothing
//! below is active: bit for bit the paper's eq. (9) on the oscillators' frequencies.
//! - Each axis of `p` also feeds an [`ExtremaPeriod`] (its period from the times of its
//!   extrema, `period_estimate`), sampled when `frequency_extractor` samples (`kappa <
//!   freeze_above`, not `hold`).
//! - The first demonstration is a pattern change from nothing: the estimate may take over
//!   from the start (`first_pattern`, true). Measured on the envelope's slow, small patterns:
//!   a 4 x 3 cm figure-8 at 6 s and a 5 cm circle at 6 s pressed with 2 N were taken over
//!   (kappa 0.99 after 3.3-4.1 periods) with eq. (9)'s Omega 3.4-3.6 % off, the oscillators
//!   still settling from their 1.885 rad/s start (README: deviations).
//! - Armed again once kappa has reached `freeze_above` (a pattern was taken over). A pattern
//!   change is kappa falling to `rearm` (0.1) after that: the estimators are reset (the old
//!   pattern's extrema forgotten) and the estimate may take over.
//! - Once every axis that eq. (9) weighs (sigmoid weight at least half the largest) has a
//!   valid estimate, eq. (9) is evaluated on the estimates (`Omega_est`; the idle axis keeps
//!   the oscillator's). An axis without one yet takes another axis's strict estimate (its
//!   last two full and two half periods agree, `ExtremaPeriod::strict_omega`) times 1, 1/2
//!   or 2 when twice its own latest half period is that harmonic within `agree_half / 2`:
//!   a figure-8's long axis needs three clean extrema (~1.25 periods after the transient),
//!   its short axis validates its period half a fundamental period sooner, and one half
//!   swing of the long axis then confirms the harmonic (measured on the envelope's grabs:
//!   `grab40_figure8_T5.0` 4.23 -> 2.97 periods to kappa 0.99). While eq. (9)'s own `Omega` is more than `handback` off, the
//!   outputs `Omega` and `omega_used` are the estimate's, updated at every extremum.
//! - Handed back to (or left with) the paper's eq. (9) once it stays within `handback` of
//!   the estimate for one period `2 pi / Omega_est` (passing through it is not enough: the
//!   relocking oscillators sweep across it); if kappa takes the pattern over first, the estimate is
//!   kept (frozen with the learning, as eq. (9)'s own would be) until the next pattern change
//!   gives a new one.
//! - `reseed: false` is `frequency_extractor` exactly.
//!
//! # Ports
//! As `frequency_extractor`: inputs `p` (m), `omega` (rad/s), `kappa`, `hold`; outputs
//! `Omega`, `p_v`, `p_bar`, `omega_used`, and
//! | port | dir | type | unit | |
//! |---|---|---|---|---|
//! | `omega_est` | out | vec3 | rad/s | each axis's independent estimate (0: none yet since the last pattern change) |
//! | `reseeded` | out | bool | | `Omega` is the independent estimate's |
//!
//! # Parameters
//! `frequency_extractor`'s, with its defaults, and `reseed` (true), `rearm` (0.1),
//! `band_rel` (0.3), `band_floor` (0.003 m), `agree` (0.03), `agree_half` (0.1), `handback` (0.01).

use super::frequency_extractor::{fundamental_frequency, FrequencyExtractorBlock, FrequencyExtractorParams};
use super::period_estimate::ExtremaPeriod;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::f64::consts::TAU;

params! {
    /// Parameters of [`ReseededFrequencyBlock`].
    pub struct ReseededFrequencyParams {
        /// Window `N_v` of eq. (9)'s sliding variance (`frequency_extractor.n_v`).
        n_v: usize = FrequencyExtractorParams::default().n_v, "samples";
        /// Sigmoid steepness of eq. (9) (`frequency_extractor.a_s`).
        a_s: f64 = FrequencyExtractorParams::default().a_s, "1/m^2";
        /// Variance threshold of eq. (9) (`frequency_extractor.p0`).
        p0: f64 = FrequencyExtractorParams::default().p0, "m^2";
        /// Smallest omega_i taken into eq. (9) (`frequency_extractor.omega_floor`).
        omega_floor: f64 = FrequencyExtractorParams::default().omega_floor, "rad/s";
        /// No new samples from this kappa on (`frequency_extractor.freeze_above`); also what
        /// arms the correction (a pattern taken over).
        freeze_above: f64 = FrequencyExtractorParams::default().freeze_above, "1";
        /// `frequency_extractor.mean_periods`.
        mean_periods: f64 = FrequencyExtractorParams::default().mean_periods, "1";
        /// `frequency_extractor.max_period`.
        max_period: f64 = FrequencyExtractorParams::default().max_period, "s";
        /// Correct Omega by the independent estimate after a pattern change (false: eq. (9) as
        /// `frequency_extractor`, bit for bit).
        reseed: bool = true, "";
        /// kappa at or below this after a takeover is a pattern change (a grab).
        rearm: f64 = 0.1, "1";
        /// The first demonstration is a pattern change too: the estimate may correct Omega
        /// from the start (false: only after a takeover and a grab).
        first_pattern: bool = true, "";
        /// Hysteresis of the extrema, relative to the axis's last swing.
        band_rel: f64 = 0.3, "1";
        /// Smallest hysteresis of the extrema: an axis swinging less has no estimate.
        band_floor: f64 = 0.003, "m";
        /// Two successive periods of an axis validate its estimate within this.
        agree: f64 = 0.03, "1";
        /// Two successive half periods of an axis validate their sum within this (looser: the
        /// sum is a period whatever the swing's asymmetry; `period_estimate`).
        agree_half: f64 = 0.1, "1";
        /// Eq. (9) within this of the estimate is left (or handed back) as the output.
        handback: f64 = 0.01, "1";
    }
}

/// `reseeded_frequency` block; see the module docs.
pub struct ReseededFrequencyBlock {
    inner: FrequencyExtractorBlock,
    p: ReseededFrequencyParams,
    axes: [ExtremaPeriod; 3],
    /// A pattern was taken over (kappa reached `freeze_above`) and has not changed since.
    armed: bool,
    /// After a pattern change, until handed back or taken over.
    relock: bool,
    /// The outputs are the estimate's.
    using: bool,
    /// The per-axis frequencies of the estimate in use, and its eq. (9).
    mix: [f64; 3],
    omega_est: f64,
    /// Since when eq. (9) agrees with the estimate.
    agree_since: Option<f64>,
    /// Eq. (9)'s own outputs of this tick (the inner block's).
    own_omega: f64,
    own_used: [f64; 3],
    own_p_v: [f64; 3],
    own_p_bar: [f64; 3],
}

const IN_P: usize = 0;
const IN_KAPPA: usize = 2;
const IN_HOLD: usize = 3;
const OUT_OMEGA: usize = 0;
const OUT_PV: usize = 1;
const OUT_PBAR: usize = 2;
const OUT_USED: usize = 3;
const OUT_EST: usize = 4;
const OUT_RESEEDED: usize = 5;

impl BlockKind for ReseededFrequencyBlock {
    const KIND: &'static str = "reseeded_frequency";
    const SUMMARY: &'static str =
        "eq. (9)'s Omega, corrected after a pattern change by each axis's period from its extrema";
    type Params = ReseededFrequencyParams;

    fn build(p: ReseededFrequencyParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        let inner = FrequencyExtractorBlock::build(
            FrequencyExtractorParams {
                n_v: p.n_v,
                a_s: p.a_s,
                p0: p.p0,
                omega_floor: p.omega_floor,
                freeze_above: p.freeze_above,
                mean_periods: p.mean_periods,
                max_period: p.max_period,
            },
            ctx,
        )?;
        check::in_range("rearm", p.rearm, 0.0, 1.0)?;
        check::non_negative("band_rel", p.band_rel)?;
        check::positive("band_floor", p.band_floor)?;
        check::non_negative("agree", p.agree)?;
        check::non_negative("agree_half", p.agree_half)?;
        check::non_negative("handback", p.handback)?;
        let axis = ExtremaPeriod::new(p.band_rel, p.band_floor, p.agree, p.agree_half);
        let relock = p.first_pattern;
        Ok(Self {
            inner,
            axes: [axis.clone(), axis.clone(), axis],
            p,
            armed: false,
            relock,
            using: false,
            mix: [0.0; 3],
            omega_est: 0.0,
            agree_since: None,
            own_omega: 0.0,
            own_used: [0.0; 3],
            own_p_v: [0.0; 3],
            own_p_bar: [0.0; 3],
        })
    }
}

fn three(s: &[f64]) -> [f64; 3] {
    [s[0], s[1], s[2]]
}

impl ReseededFrequencyBlock {
    /// Axis `i`'s frequency from its latest half period alone, when twice it is a harmonic
    /// (1, 2 or 1/2 times) of another axis's strictly validated frequency within half of
    /// `agree_half`: that harmonic.
    fn cross(&self, i: usize) -> Option<f64> {
        let half = self.axes[i].last_half()?;
        let cand = TAU / (2.0 * half);
        let tol = 0.5 * self.p.agree_half;
        for (j, other) in self.axes.iter().enumerate() {
            let Some(w) = other.strict_omega() else { continue };
            if j == i {
                continue;
            }
            for k in [1.0, 0.5, 2.0] {
                if (cand - k * w).abs() <= tol * k * w {
                    return Some(k * w);
                }
            }
        }
        None
    }

    /// Eq. (9) on the estimates (the oscillator's frequency on an axis without one), once
    /// every axis eq. (9) weighs has an estimate.
    fn estimate(&self) -> Option<([f64; 3], f64)> {
        let w_max = self.own_p_bar.iter().copied().fold(0.0, f64::max);
        let mut mix = self.own_used;
        for (i, (m, axis)) in mix.iter_mut().zip(&self.axes).enumerate() {
            match axis.omega() {
                Some(w) => *m = w,
                None if self.own_p_bar[i] >= 0.5 * w_max => *m = self.cross(i)?,
                None => {}
            }
        }
        let mut p_bar = [0.0; 3];
        let o = fundamental_frequency(&mix, &self.own_p_v, self.p.a_s, self.p.p0, self.p.omega_floor, &mut p_bar);
        Some((mix, o))
    }
}

impl Block for ReseededFrequencyBlock {
    fn inputs(&self) -> Vec<InputPort> {
        self.inner.inputs()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        let mut o = self.inner.outputs();
        o.push(OutputPort::new(
            "omega_est",
            PortType::Vec3,
            "rad/s",
            "each axis's frequency from its extrema (0: none since the last pattern change)",
        ));
        o.push(OutputPort::new("reseeded", PortType::Bool, "", "Omega is the independent estimate's"));
        o
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        self.inner.output(tick, u, y);
        self.own_omega = y.slice(OUT_OMEGA)[0];
        self.own_p_v = three(y.slice(OUT_PV));
        self.own_p_bar = three(y.slice(OUT_PBAR));
        self.own_used = three(y.slice(OUT_USED));
        if self.using {
            y.set_f64(OUT_OMEGA, self.omega_est);
            y.set_slice(OUT_USED, &self.mix);
        }
        let est = [0, 1, 2].map(|i| self.axes[i].omega().unwrap_or(0.0));
        y.set_slice(OUT_EST, &est);
        y.set_bool(OUT_RESEEDED, self.using);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.inner.update(tick, u);
        if !self.p.reseed {
            return;
        }
        let (p, kappa, hold) = (u.slice(IN_P), u.f64(IN_KAPPA), u.bool(IN_HOLD));
        if kappa >= self.p.freeze_above {
            self.armed = true;
            self.relock = false; // taken over: the estimate in use (if any) is kept, frozen
        } else if self.armed && kappa <= self.p.rearm {
            // A pattern change (once per takeover): forget the old pattern's extrema.
            self.armed = false;
            self.relock = true;
            self.agree_since = None;
            self.axes.iter_mut().for_each(ExtremaPeriod::reset);
        }
        let learning = kappa < self.p.freeze_above && !hold && p.iter().all(|x| x.is_finite());
        if !learning {
            return;
        }
        for (a, x) in self.axes.iter_mut().zip(p) {
            a.push(tick.t, *x);
        }
        if !self.relock {
            return;
        }
        let Some((mix, o)) = self.estimate() else { return };
        if (self.own_omega - o).abs() <= self.p.handback * o {
            // Eq. (9) agrees: handed back (or left alone) once it has for a whole period.
            let since = *self.agree_since.get_or_insert(tick.t);
            if tick.t - since >= TAU / o {
                self.using = false;
                self.relock = false;
            }
        } else {
            self.agree_since = None;
            self.using = true;
        }
        self.mix = mix;
        self.omega_est = o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::afo_bank::{AfoBank, AfoBankParams, AfoConfig};
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;

    fn bank() -> AfoBank {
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

    /// A 3 s circle until `t_grab`, then (after a 0.3 s pull to the new start) a 3.5 s ellipse,
    /// 10 x 5 cm, about another centre; z idle.
    fn path(t: f64, t_grab: f64) -> Vector3<f64> {
        if t < t_grab {
            let w = TAU / 3.0;
            Vector3::new(0.08 * (w * t).cos(), 0.08 * (w * t).sin(), 0.0)
        } else {
            let w = TAU / 3.5;
            let s = t - t_grab;
            Vector3::new(0.02 + 0.10 * (w * s).cos(), -0.03 + 0.05 * (w * s).sin(), 0.0)
        }
    }

    /// Runs the oscillators and the block on `path`: kappa 0 for 20 s, 1 (taken over) until
    /// the grab at 26 s, 0 after it. Returns the periods after the grab from which `Omega`
    /// stays within 1 % of the ellipse's, and whether the estimate was ever in use.
    fn relock(reseed: bool) -> (f64, bool) {
        let dt = 0.001;
        let t_grab = 26.0;
        let w = TAU / 3.5;
        let mut afo = bank();
        let mut h = Harness::with_params::<ReseededFrequencyBlock>(
            ReseededFrequencyParams { reseed, ..Default::default() },
            dt,
        );
        let mut last_wrong = t_grab;
        let mut used = false;
        for k in 0..60_000 {
            let t = k as f64 * dt;
            let kappa = if t < 20.0 || t >= t_grab { 0.0 } else { 1.0 };
            let p = path(t, t_grab);
            let omega = Vector3::new(afo.omega(0), afo.omega(1), afo.omega(2));
            h.set_vec3("p", p).set_vec3("omega", omega).set_f64("kappa", kappa).set_bool("hold", false).tick();
            afo.step(dt, p.as_slice(), kappa, false);
            used |= h.bool("reseeded");
            if t > t_grab && (h.f64("Omega") - w).abs() > 0.01 * w {
                last_wrong = t;
            }
        }
        ((last_wrong - t_grab) / 3.5, used)
    }

    #[test]
    fn the_estimate_corrects_omega_after_a_pattern_change_sooner_than_the_oscillators() {
        let (with, used) = relock(true);
        let (without, never) = relock(false);
        eprintln!(
            "Omega within 1 % of the ellipse's from {with:.2} periods after the grab (eq. (9) alone: {without:.2})"
        );
        assert!(used && !never);
        assert!(with < 2.5, "{with}");
        assert!(with < without, "{with} vs {without}");
    }

    #[test]
    fn a_figure8_s_long_axis_takes_its_short_axis_harmonic_before_its_own_estimate() {
        // A 3 s circle, then from the grab at 26 s a 4 s figure-8 (x: 10 cm at the fundamental,
        // y: 8 cm at twice it). y's periods are validated (two full and two half periods) half a
        // fundamental period before x has three extrema: x's first half period, doubled, is
        // y's harmonic, and the estimate is used from then on.
        let dt = 0.001;
        let t_grab = 26.0;
        let w8 = TAU / 4.0;
        let figure8 = |t: f64| {
            if t < t_grab {
                let w = TAU / 3.0;
                Vector3::new(0.08 * (w * t).cos(), 0.08 * (w * t).sin(), 0.0)
            } else {
                let s = t - t_grab;
                Vector3::new(0.02 + 0.10 * (w8 * s).sin(), -0.03 + 0.08 * (2.0 * w8 * s).sin(), 0.0)
            }
        };
        let mut afo = bank();
        let mut h = Harness::with_defaults::<ReseededFrequencyBlock>(dt);
        let (mut early, mut first_used) = (false, None);
        for k in 0..40_000 {
            let t = k as f64 * dt;
            let kappa = if t < 20.0 || t >= t_grab { 0.0 } else { 1.0 };
            let p = figure8(t);
            let omega = Vector3::new(afo.omega(0), afo.omega(1), afo.omega(2));
            h.set_vec3("p", p).set_vec3("omega", omega).set_f64("kappa", kappa).set_bool("hold", false).tick();
            afo.step(dt, p.as_slice(), kappa, false);
            if t > t_grab && h.bool("reseeded") {
                let o = h.f64("Omega");
                assert!((o - w8).abs() < 0.01 * w8, "Omega {o} at {t} vs {w8}");
                first_used.get_or_insert(t);
                early |= h.get("omega_est")[0] == 0.0;
            }
        }
        let first = (first_used.expect("the estimate was used") - t_grab) / 4.0;
        eprintln!("figure-8: the estimate used from {first:.2} periods after the grab");
        assert!(early, "x's own estimate was valid before the harmonic was used");
        assert!(first < 1.2, "{first}");
    }

    #[test]
    fn off_is_the_frequency_extractor_bit_for_bit() {
        let dt = 0.001;
        let mut a = Harness::with_params::<ReseededFrequencyBlock>(
            ReseededFrequencyParams { reseed: false, ..Default::default() },
            dt,
        );
        let mut b = Harness::with_defaults::<FrequencyExtractorBlock>(dt);
        let mut afo = bank();
        for k in 0..40_000 {
            let t = k as f64 * dt;
            let kappa = if (20.0..26.0).contains(&t) { 1.0 } else { 0.0 };
            let p = path(t, 26.0);
            let omega = Vector3::new(afo.omega(0), afo.omega(1), afo.omega(2));
            for h in [&mut a, &mut b] {
                h.set_vec3("p", p).set_vec3("omega", omega).set_f64("kappa", kappa).set_bool("hold", false).tick();
            }
            afo.step(dt, p.as_slice(), kappa, false);
            for name in ["Omega", "p_v", "p_bar", "omega_used"] {
                assert_eq!(a.get(name), b.get(name), "{name} at {t}");
            }
        }
    }

    #[test]
    fn without_first_pattern_the_first_demonstration_is_eq_9() {
        // `first_pattern: false`: the first demonstration is the paper's method, never corrected.
        let dt = 0.001;
        let p = ReseededFrequencyParams { first_pattern: false, ..Default::default() };
        let mut a = Harness::with_params::<ReseededFrequencyBlock>(p, dt);
        let mut b = Harness::with_defaults::<FrequencyExtractorBlock>(dt);
        let mut afo = bank();
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let p = path(t, 1e9);
            let omega = Vector3::new(afo.omega(0), afo.omega(1), afo.omega(2));
            for h in [&mut a, &mut b] {
                h.set_vec3("p", p).set_vec3("omega", omega).set_f64("kappa", 0.0).set_bool("hold", false).tick();
            }
            afo.step(dt, p.as_slice(), 0.0, false);
            assert_eq!(a.f64("Omega"), b.f64("Omega"));
            assert!(!a.bool("reseeded"));
        }
    }

    /// The first demonstration of a slow, small pattern (a 5 cm circle at 6 s, the oscillators
    /// started at their 1.885 rad/s): from 2.5 periods on the corrected Omega is within 1 % of
    /// the pattern's, while eq. (9) on the oscillators alone is still further off at that time.
    #[test]
    fn the_first_pattern_is_corrected_from_its_extrema() {
        let dt = 0.001;
        let w = TAU / 6.0;
        let mut a = Harness::with_defaults::<ReseededFrequencyBlock>(dt);
        let mut b = Harness::with_defaults::<FrequencyExtractorBlock>(dt);
        let mut afo = bank();
        let (mut worst_a, mut own_at) = (0.0f64, 0.0);
        for k in 0..30_000 {
            let t = k as f64 * dt;
            let p = Vector3::new(0.025 * (w * t).cos(), 0.025 * (w * t).sin(), 0.0);
            let omega = Vector3::new(afo.omega(0), afo.omega(1), afo.omega(2));
            for h in [&mut a, &mut b] {
                h.set_vec3("p", p).set_vec3("omega", omega).set_f64("kappa", 0.0).set_bool("hold", false).tick();
            }
            afo.step(dt, p.as_slice(), 0.0, false);
            if t >= 2.5 * 6.0 {
                worst_a = worst_a.max((a.f64("Omega") - w).abs() / w);
                if k == 15_000 {
                    own_at = (b.f64("Omega") - w).abs() / w;
                }
            }
        }
        eprintln!("corrected worst {worst_a:.4}, eq. (9) alone at 2.5 periods {own_at:.4}");
        assert!(worst_a < 0.01, "{worst_a}");
        assert!(own_at > 0.01, "not a trivial comparison: {own_at}");
    }
}

//! An axis's period from the times of its extrema: an estimate independent of the
//! adaptive oscillators (eqs. (5)-(8)), for `reseeded_frequency`.
//!
//! # Method
//! The signal's maxima and minima are found with hysteresis and no mean: a running
//! maximum is confirmed once the signal has fallen `band` below it (then a minimum is
//! sought, and so on), `band = max(band_rel |x_max - x_min|, band_floor)` with the last
//! confirmed maximum and minimum, so a wiggle smaller than `band_rel` of the pattern's
//! own swing is never an extremum and an axis moving less than `band_floor` (the surface
//! normal, pressed by a varying force) has none. Each confirmed extremum gives a half
//! period (from the last extremum of the other kind) and a full period (from the last one
//! of the same kind). The estimate is valid from the first time either
//! - the last two full periods agree within `agree` (their mean), or
//! - the last two half periods agree within `agree_half` (their sum, the latest full
//!   period): a regular swing is validated after three extrema, half a period earlier than
//!   by two full periods. Looser than `agree`: the sum is a full period whatever the
//!   swing's asymmetry (the recorded figure-8s' long axis had half periods 7 % apart), the
//!   test only rejects an extremum of the grab's transient (measured: 14-40 % apart);
//!
//! and afterwards updated at every extremum where one of these holds. Where both hold at
//! once the estimate is also *strict* (`strict_omega`), a reference `reseeded_frequency`
//! lends the other axes (whose latest half period, `last_half`, must match it). Each axis has its
//! own frequency: a figure-8's short axis swings at twice the long axis' frequency and is
//! estimated there, as the oscillators lock (`frequency_extractor`'s eq. (9) then takes
//! the fundamental).
//!
//! Not a sliding mean's crossings (`zero_crossing_frequency`): after a pattern change its
//! window still holds the old pattern's mean and spread, and measured on the recorded grabs
//! of `diagrams/sweeps/envelope.yaml` its mean of two periods was right only 3-4.5 periods
//! after the grab.
//!
//! `O(1)` per sample, no allocation.

use std::f64::consts::TAU;

/// Extremum kinds, indices of [`ExtremaPeriod`]'s per-kind state.
/// The maximum's index; the minimum's is 1.
const MAX: usize = 0;

/// Period estimate of one axis from its extrema (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ExtremaPeriod {
    band_rel: f64,
    band_floor: f64,
    agree: f64,
    agree_half: f64,
    /// The kind of extremum sought now.
    seeking: usize,
    /// The running extremum: value, time; `None` before the first sample.
    cand: Option<(f64, f64)>,
    /// Last confirmed extremum of each kind: (time, value).
    last: [Option<(f64, f64)>; 2],
    /// The last two half periods and full periods (newest last), 0 = none yet.
    halves: [f64; 2],
    fulls: [f64; 2],
    omega: Option<f64>,
    /// The last estimate validated by both criteria at once (its two full periods and its two
    /// half periods agree): a reference for the other axes (`reseeded_frequency`).
    strict: Option<f64>,
}

impl ExtremaPeriod {
    /// An estimator with hysteresis `band_rel` of the last swing (1), at least `band_floor`
    /// (signal units), validating full periods that agree within `agree` and half periods
    /// within `agree_half` (relative).
    pub fn new(band_rel: f64, band_floor: f64, agree: f64, agree_half: f64) -> Self {
        Self {
            band_rel,
            band_floor,
            agree,
            agree_half,
            seeking: MAX,
            cand: None,
            last: [None; 2],
            halves: [0.0; 2],
            fulls: [0.0; 2],
            omega: None,
            strict: None,
        }
    }

    /// Forgets every extremum and the estimate (a new pattern begins).
    pub fn reset(&mut self) {
        *self = Self::new(self.band_rel, self.band_floor, self.agree, self.agree_half);
    }

    /// The estimated angular frequency `2 pi / T` (rad/s), once valid.
    pub fn omega(&self) -> Option<f64> {
        self.omega
    }

    /// The estimate validated by two full and two half periods at once (`TAU / T`), if any.
    pub fn strict_omega(&self) -> Option<f64> {
        self.strict
    }

    /// The latest half period (s), once one was measured.
    pub fn last_half(&self) -> Option<f64> {
        (self.halves[1] > 0.0).then_some(self.halves[1])
    }

    /// Adds the sample `x` taken at time `t` (s).
    pub fn push(&mut self, t: f64, x: f64) {
        let Some((cv, _)) = self.cand else {
            self.cand = Some((x, t));
            return;
        };
        let swing = match self.last {
            [Some((_, hi)), Some((_, lo))] => (hi - lo).abs(),
            _ => 0.0,
        };
        let band = (self.band_rel * swing).max(self.band_floor);
        let (beyond, back) = if self.seeking == MAX { (x > cv, x < cv - band) } else { (x < cv, x > cv + band) };
        if beyond {
            self.cand = Some((x, t));
        } else if back {
            self.confirm();
            self.cand = Some((x, t));
        }
    }

    fn confirm(&mut self) {
        let Some((v, t)) = self.cand else { return };
        let kind = self.seeking;
        let other = 1 - kind;
        if let Some((t_o, _)) = self.last[other] {
            self.halves = [self.halves[1], t - t_o];
        }
        if let Some((t_s, _)) = self.last[kind] {
            self.fulls = [self.fulls[1], t - t_s];
        }
        let agree = |a: f64, b: f64, tol: f64| a > 0.0 && b > 0.0 && (a - b).abs() <= tol * b;
        if agree(self.fulls[0], self.fulls[1], self.agree) && agree(self.halves[0], self.halves[1], self.agree_half) {
            self.strict = Some(TAU / (0.5 * (self.fulls[0] + self.fulls[1])));
        }
        let period = if agree(self.fulls[0], self.fulls[1], self.agree) {
            Some(0.5 * (self.fulls[0] + self.fulls[1]))
        } else if agree(self.halves[0], self.halves[1], self.agree_half) {
            Some(self.halves[0] + self.halves[1])
        } else {
            None
        };
        if let Some(p) = period {
            self.omega = Some(TAU / p);
        }
        self.last[kind] = Some((t, v));
        self.seeking = other;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est() -> ExtremaPeriod {
        ExtremaPeriod::new(0.3, 0.003, 0.03, 0.1)
    }

    /// An 8 cm circle of 3 s, then from `t_switch` a figure-8 of 4 s (x: 10 cm at the
    /// fundamental, y: 8 cm at twice it), about another centre; the estimator is reset at the
    /// switch as `reseeded_frequency` does when kappa rearms.
    fn circle_then_figure8(t: f64, t_switch: f64) -> (f64, f64) {
        if t < t_switch {
            let w = TAU / 3.0;
            (0.55 + 0.08 * (w * t).cos(), 0.08 * (w * t).sin())
        } else {
            let w = TAU / 4.0;
            let s = t - t_switch;
            (0.57 + 0.10 * (w * s).sin(), 0.01 + 0.08 * (2.0 * w * s).sin())
        }
    }

    #[test]
    fn a_circle_then_a_figure8_each_axis_at_its_own_frequency_within_two_periods() {
        let (dt, t_switch) = (0.001, 20.3);
        let mut axes = [est(), est()];
        let mut first_right: [Option<f64>; 2] = [None, None];
        let mut circle = [None, None];
        let w8 = TAU / 4.0;
        for k in 0..40_000 {
            let t = k as f64 * dt;
            if (t - t_switch).abs() < 0.5 * dt {
                circle = [axes[0].omega(), axes[1].omega()];
                axes.iter_mut().for_each(ExtremaPeriod::reset);
                assert_eq!(axes[0].omega(), None);
            }
            let (x, y) = circle_then_figure8(t, t_switch);
            axes[0].push(t, x);
            axes[1].push(t, y);
            if t > t_switch {
                for (i, target) in [w8, 2.0 * w8].into_iter().enumerate() {
                    if let Some(w) = axes[i].omega() {
                        // Once valid, always within 1 %: no wrong estimate on the way.
                        assert!((w - target).abs() < 0.01 * target, "axis {i} at {t}: {w} vs {target}");
                        first_right[i].get_or_insert(t);
                    }
                }
            }
        }
        for w in circle {
            let w = w.expect("the circle was estimated");
            assert!((w - TAU / 3.0).abs() < 0.005 * TAU / 3.0, "circle {w}");
        }
        let delay = first_right.map(|t| (t.expect("estimated") - t_switch) / 4.0);
        eprintln!("figure-8 after the circle: estimate valid after {:.2} (x), {:.2} (y) periods", delay[0], delay[1]);
        // x: extrema at 1/4, 3/4, 5/4 periods (and a band to confirm): valid by 1.5 periods.
        assert!(delay[0] < 1.5 && delay[1] < 1.0, "{delay:?}");
    }

    #[test]
    fn a_strict_estimate_needs_both_full_and_half_periods_to_agree() {
        // A 4 s sine whose half periods alternate 1.7 s / 2.3 s (an asymmetric swing): its
        // full periods agree, its half periods do not, so it is valid but never strict.
        let mut e = est();
        let mut pure = est();
        let (t_rise, t_fall) = (1.7, 2.3);
        for k in 0..30_000 {
            let t = k as f64 * 0.001;
            let s = t % 4.0;
            let phase = if s < t_rise { s / t_rise * 0.5 } else { 0.5 + (s - t_rise) / t_fall * 0.5 };
            e.push(t, 0.05 * (TAU * phase).cos());
            pure.push(t, 0.05 * (TAU * t / 4.0).cos());
        }
        let w = TAU / 4.0;
        assert!((e.omega().expect("valid") - w).abs() < 0.01 * w);
        assert_eq!(e.strict_omega(), None);
        assert!((pure.strict_omega().expect("strict") - w).abs() < 0.01 * w);
        let half = pure.last_half().expect("a half period");
        assert!((half - 2.0).abs() < 0.01, "{half}");
    }

    #[test]
    fn an_axis_that_only_trembles_has_no_estimate() {
        let mut e = est();
        for k in 0..20_000 {
            let t = k as f64 * 0.001;
            e.push(t, 0.3 + 0.0005 * (TAU * 1.3 * t).sin() + 0.0008 * (TAU * 0.4 * t).cos());
        }
        assert_eq!(e.omega(), None);
    }

    #[test]
    fn small_wiggles_on_a_swing_are_not_extrema() {
        // A 6 cm, 5 s sine with a 2 mm, 2.2 Hz ripple (a tremor): the ripple's slopes are
        // steeper than the sine's near its extrema, but it stays within the band.
        let mut e = est();
        let w = TAU / 5.0;
        for k in 0..30_000 {
            let t = k as f64 * 0.001;
            e.push(t, 0.03 * (w * t).sin() + 0.001 * (TAU * 2.2 * t).sin());
        }
        let got = e.omega().expect("estimated");
        assert!((got - w).abs() < 0.02 * w, "{got} vs {w}");
    }
}

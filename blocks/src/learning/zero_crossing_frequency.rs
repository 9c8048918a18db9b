//! `zero_crossing_frequency`: the fundamental frequency `Omega` from the
//! zero crossings of the demonstrated motion, not from adaptive oscillators;
//! the same ports as `frequency_extractor` (swap one `kind:` line).
//!
//! Each axis of `p` is centred on its sliding mean over `n_v` samples; an
//! upward crossing is counted when `p_i - mean_i` rises from below `-band` to
//! above `+band`, `band = hysteresis * std_i` (noise cannot chatter). The
//! axis's frequency is `omega_i = 2 pi / T_i`, `T_i` the mean of its last two
//! periods between upward crossings (a sliding mean lagging the motion makes
//! successive periods alternate about the true one; their mean cancels that).
//! `Omega` is then eq. (9) over these `omega_i`, with the sigmoid weights of
//! the variances, so idle axes are discarded exactly as in
//! `frequency_extractor`. The `omega` input (the oscillators') is declared for
//! the same wiring and ignored.
//!
//! Like `frequency_extractor`, no new samples are taken while
//! `kappa >= freeze_above` or `hold`: `Omega` is held.
//!
//! # Ports
//! As `frequency_extractor`: inputs `p` (m), `omega` (rad/s, unused),
//! `kappa`, `hold`; outputs `Omega` (rad/s), `p_v` (m^2), `p_bar`, `omega_used` (rad/s: the
//! crossing frequencies `omega_i` eq. (9) takes).
//!
//! # Parameters
//! `n_v = 4000` samples, `hysteresis = 0.25`, `omega_init = 2 pi 0.3 rad/s`
//! (the oscillators' `omega0`), and `a_s`, `p0`, `omega_floor`,
//! `freeze_above` as `frequency_extractor`.

use super::frequency_extractor::fundamental_frequency;
use super::sliding_variance::SlidingVariance;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::f64::consts::TAU;

/// Pure core for one axis: centred crossings with hysteresis, the mean of the last two periods.
#[derive(Clone, Debug)]
pub struct Crossings {
    window: SlidingVariance,
    hysteresis: f64,
    below: bool,
    last_up: Option<f64>,
    periods: [f64; 2],
    count: usize,
    omega: f64,
}

impl Crossings {
    /// A window of `n_v` samples; `omega_init` (rad/s) until two periods are seen.
    pub fn new(n_v: usize, hysteresis: f64, omega_init: f64) -> Self {
        Self {
            window: SlidingVariance::new(n_v),
            hysteresis,
            below: false,
            last_up: None,
            periods: [0.0; 2],
            count: 0,
            omega: omega_init,
        }
    }

    /// Adds the sample `x` taken at time `t` (s).
    pub fn push(&mut self, t: f64, x: f64) {
        self.window.push(x);
        let band = self.hysteresis * self.window.variance().max(0.0).sqrt();
        let d = x - self.window.mean();
        if band <= 0.0 {
            return;
        }
        if d < -band {
            self.below = true;
        } else if d > band && self.below {
            self.below = false;
            if let Some(t0) = self.last_up {
                self.periods[self.count % 2] = t - t0;
                self.count += 1;
                if self.count >= 2 {
                    let mean = 0.5 * (self.periods[0] + self.periods[1]);
                    if mean > 0.0 {
                        self.omega = TAU / mean;
                    }
                }
            }
            self.last_up = Some(t);
        }
    }

    /// The axis's frequency (rad/s).
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The variance of the window (m^2).
    pub fn variance(&self) -> f64 {
        self.window.variance()
    }
}

params! {
    /// Parameters of [`ZeroCrossingFrequencyBlock`].
    pub struct ZeroCrossingFrequencyParams {
        /// Window of the sliding mean and variance, in samples (4 s at 1 kHz: longer than a period).
        n_v: usize = 4000, "samples";
        /// Crossing band, in standard deviations of the axis.
        hysteresis: f64 = 0.25, "1";
        /// Each axis's frequency until two of its periods are seen (the oscillators' omega0).
        omega_init: f64 = TAU * 0.3, "rad/s";
        /// Sigmoid steepness a_s of eq. (9), as `frequency_extractor`.
        a_s: f64 = 1e5, "1/m^2";
        /// Variance threshold p0 of eq. (9), as `frequency_extractor`.
        p0: f64 = 1e-4, "m^2";
        /// Each omega_i enters eq. (9) as at least this.
        omega_floor: f64 = 0.1, "rad/s";
        /// No new samples while kappa >= freeze_above or hold.
        freeze_above: f64 = 0.99, "1";
    }
}

/// `zero_crossing_frequency` block; see the module doc.
pub struct ZeroCrossingFrequencyBlock {
    axes: [Crossings; 3],
    p: ZeroCrossingFrequencyParams,
}

impl BlockKind for ZeroCrossingFrequencyBlock {
    const KIND: &'static str = "zero_crossing_frequency";
    const SUMMARY: &'static str = "fundamental frequency Omega from the zero crossings of p (no oscillators)";
    type Params = ZeroCrossingFrequencyParams;

    fn build(p: ZeroCrossingFrequencyParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("n_v", p.n_v, 2)?;
        check::non_negative("hysteresis", p.hysteresis)?;
        check::positive("omega_init", p.omega_init)?;
        check::positive("a_s", p.a_s)?;
        check::non_negative("p0", p.p0)?;
        check::non_negative("omega_floor", p.omega_floor)?;
        check::in_range("freeze_above", p.freeze_above, 0.0, 1.0)?;
        let axis = Crossings::new(p.n_v, p.hysteresis, p.omega_init);
        Ok(Self { axes: [axis.clone(), axis.clone(), axis], p })
    }
}

impl Block for ZeroCrossingFrequencyBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("p", PortType::Vec3, "m", "position samples"),
            InputPort::state("omega", PortType::Vec3, "rad/s", "the oscillators' frequencies (unused: same wiring)"),
            InputPort::state("kappa", PortType::F64, "1", "automation level: no new samples at kappa >= freeze_above"),
            InputPort::state("hold", PortType::Bool, "", "no new samples while true (pause)"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new(
                "Omega",
                PortType::F64,
                "rad/s",
                "fundamental frequency, eq. (9) over the crossing frequencies",
            ),
            OutputPort::new("p_v", PortType::Vec3, "m^2", "sliding variance of p over N_v samples"),
            OutputPort::new("p_bar", PortType::Vec3, "1", "sigmoid weights of the variances"),
            OutputPort::new("omega_used", PortType::Vec3, "rad/s", "the crossing frequencies omega_i eq. (9) takes"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let omega = [self.axes[0].omega(), self.axes[1].omega(), self.axes[2].omega()];
        let p_v = [self.axes[0].variance(), self.axes[1].variance(), self.axes[2].variance()];
        let mut p_bar = [0.0; 3];
        let o = fundamental_frequency(&omega, &p_v, self.p.a_s, self.p.p0, self.p.omega_floor, &mut p_bar);
        y.set_f64(0, o);
        y.set_slice(1, &p_v);
        y.set_slice(2, &p_bar);
        y.set_slice(3, &omega);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let p = u.slice(0);
        if u.f64(2) < self.p.freeze_above && !u.bool(3) && p.iter().all(|x| x.is_finite()) {
            let t = tick.t;
            for (a, x) in self.axes.iter_mut().zip(p) {
                a.push(t, *x);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;

    fn run(p: impl Fn(f64) -> Vector3<f64>, seconds: f64) -> f64 {
        let mut h = Harness::with_defaults::<ZeroCrossingFrequencyBlock>(0.001);
        let n = (seconds / 0.001) as usize;
        for _ in 0..n {
            let t = h.time();
            h.set_vec3("p", p(t)).set_vec3("omega", Vector3::zeros()).set_f64("kappa", 0.0).set_bool("hold", false);
            h.tick();
        }
        h.output();
        h.f64("Omega")
    }

    #[test]
    fn a_circle_gives_its_frequency() {
        let w = TAU / 3.0;
        let o = run(|t| Vector3::new(0.55 + 0.08 * (w * t).cos(), 0.08 * (w * t).sin(), 0.3), 20.0);
        assert!((o - w).abs() / w < 0.01, "Omega {o} vs {w}");
    }

    #[test]
    fn a_figure_eight_gives_the_lower_frequency() {
        let w = TAU / 4.0;
        let o = run(|t| Vector3::new(0.10 * (w * t).sin(), 0.08 * (2.0 * w * t).sin(), 0.3), 30.0);
        assert!((o - w).abs() / w < 0.01, "Omega {o} vs {w}");
    }
}

//! `delay_ticks`: a transport delay of `n` ticks, `y[k] = u[k - n]` (`initial` before), as a
//! slow sensor or a network link adds. Its input is not feedthrough, so it also breaks loops.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | no (state) |
//! | `y` | out | `type` | |
//!
//! Parameters: `n` (ticks, 1 to `limits::MAX_WINDOW`, default 1), `initial` (output of the
//! first `n` ticks, one number or one per element, default 0), `type`/`width`, `intervals`
//! (optional `[[from, to], ...]` s: the delay is `n` ticks only while `from <= t < to`, a lag
//! spike of a network link; outside them `y[k] = u[k - 1]`, the one tick a state input
//! always takes; default: `n` ticks all the time).

use super::intervals::Intervals;
use crate::math::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::limits;
use pa_graph_engine::params::check;
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: a ring of `n` frames of `width` values, preallocated.
#[derive(Clone, Debug)]
pub struct Ring {
    buf: Vec<f64>,
    width: usize,
    head: usize,
}

impl Ring {
    /// `n` frames, each `initial`.
    pub fn new(n: usize, initial: &[f64]) -> Self {
        Self { buf: initial.repeat(n), width: initial.len(), head: 0 }
    }

    /// The oldest frame: the input of `n` ticks ago.
    pub fn oldest(&self) -> &[f64] {
        &self.buf[self.head * self.width..(self.head + 1) * self.width]
    }

    /// The newest frame: the input of one tick ago.
    pub fn newest(&self) -> &[f64] {
        let frames = (self.buf.len() / self.width.max(1)).max(1);
        let i = (self.head + frames - 1) % frames;
        &self.buf[i * self.width..(i + 1) * self.width]
    }

    /// Replaces the oldest frame by `u` (it becomes the newest).
    pub fn push(&mut self, u: &[f64]) {
        let w = self.width;
        self.buf[self.head * w..(self.head + 1) * w].copy_from_slice(u);
        self.head = (self.head + 1) % (self.buf.len() / w.max(1)).max(1);
    }
}

params! {
    /// Parameters of [`DelayTicks`].
    pub struct DelayTicksParams {
        /// Delay in ticks (at least 1).
        n: usize = 1, "ticks";
        /// Output of the first `n` ticks: one number, or one per element.
        initial: ScalarOrList = ScalarOrList::Scalar(0.0), "unit of u";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
        /// When the delay is `n` ticks (`[[from, to], ...]`); one tick outside. Unset: always `n`.
        intervals: Option<Vec<[f64; 2]>> = None, "s";
    }
}

/// `delay_ticks` block (see the module doc).
pub struct DelayTicks {
    ring: Ring,
    ty: PortType,
    intervals: Intervals,
}

impl BlockKind for DelayTicks {
    const KIND: &'static str = "delay_ticks";
    const SUMMARY: &'static str = "fault: y[k] = u[k - n], a delay of n ticks";
    type Params = DelayTicksParams;

    fn build(p: DelayTicksParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        check::at_least("n", p.n, 1)?;
        check::at_most("n", p.n, limits::MAX_WINDOW, "limits::MAX_WINDOW")?;
        let frames = limits::MAX_BLOCK_BYTES / 8 / ty.width();
        check::at_most("n", p.n, frames, "limits::MAX_BLOCK_BYTES of frames")?;
        let initial = p.initial.finite("initial", ty.width())?;
        let intervals = match &p.intervals {
            Some(pairs) => Intervals::new("intervals", pairs)?,
            None => Intervals::always(),
        };
        Ok(Self { ring: Ring::new(p.n, &initial), ty, intervals })
    }
}

impl Block for DelayTicks {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::state("u", self.ty, "", "signal, seen n ticks later")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "the input of n ticks ago")]
    }

    fn output(&mut self, tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let frame = if self.intervals.active(tick.t) { self.ring.oldest() } else { self.ring.newest() };
        y.slice_mut(0).copy_from_slice(frame);
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        self.ring.push(u.slice(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn outputs_the_input_of_n_ticks_ago() {
        let mut h = Harness::with_params::<DelayTicks>(yaml::<DelayTicks>("{n: 3, initial: -1}"), 0.001);
        let got: Vec<f64> = (0..7).map(|k| h.set_f64("u", k as f64).tick().f64("y")).collect();
        assert_eq!(got, [-1.0, -1.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
    }

    /// With intervals: n ticks late inside `[0.003, 0.006)` s, one tick late outside.
    #[test]
    fn delays_by_n_only_during_its_intervals() {
        let p = yaml::<DelayTicks>("{n: 3, initial: -1, intervals: [[0.003, 0.006]]}");
        let mut h = Harness::with_params::<DelayTicks>(p, 0.001);
        let got: Vec<f64> = (0..9).map(|k| h.set_f64("u", k as f64).tick().f64("y")).collect();
        assert_eq!(got, [-1.0, 0.0, 1.0, 0.0, 1.0, 2.0, 5.0, 6.0, 7.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<DelayTicks>(yaml::<DelayTicks>("{intervals: [[2, 1]]}")), "intervals");
        assert_eq!(blamed::<DelayTicks>(yaml::<DelayTicks>("{n: 0}")), "n");
        assert_eq!(blamed::<DelayTicks>(yaml::<DelayTicks>("{n: 2000000000}")), "n");
        assert_eq!(blamed::<DelayTicks>(yaml::<DelayTicks>("{n: 900000, type: vector, width: 100}")), "n");
    }
}

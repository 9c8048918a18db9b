//! `step`: a scalar that jumps from `before` to `after` at time `at`.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `y` | out | `f64` | |
//!
//! Parameters: `at` (s, default 1), `before` (default 0), `after` (default 1).
//!
//! Equation: `y(t) = before` for `t < at`, `after` for `t >= at`, where `t` is
//! the tick's time. A tick whose time is within 1e-9 tick periods of `at`
//! counts as reached, so that `at: 0.3` at 100 Hz switches at tick 30 whatever
//! the rounding of `30 * 0.01`.

use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: the step's value at time `t` (s) for tick period `dt` (s).
pub fn step(at: f64, before: f64, after: f64, t: f64, dt: f64) -> f64 {
    if t >= at - 1e-9 * dt {
        after
    } else {
        before
    }
}

params! {
    /// Parameters of [`Step`].
    pub struct StepParams {
        /// Time of the step.
        at: f64 = 1.0, "s";
        /// Value before `at`.
        before: f64 = 0.0, "";
        /// Value from `at` on.
        after: f64 = 1.0, "";
    }
}

/// `step` block (see the module doc).
pub struct Step {
    p: StepParams,
    dt: f64,
}

impl BlockKind for Step {
    const KIND: &'static str = "step";
    const SUMMARY: &'static str = "y = before for t < at, after for t >= at";
    type Params = StepParams;

    fn build(p: StepParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::finite("at", p.at)?;
        check::finite("before", p.before)?;
        check::finite("after", p.after)?;
        Ok(Self { p, dt: ctx.dt })
    }
}

impl Block for Step {
    fn inputs(&self) -> Vec<InputPort> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", PortType::F64, "", "before, then after")]
    }

    fn output(&mut self, tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_f64(0, step(self.p.at, self.p.before, self.p.after, tick.t, tick.dt));
    }

    fn lower(&self) -> Option<Lowered> {
        // `t >= at - 1e-9 dt` is `!(t < at - 1e-9 dt)`: t is never NaN.
        let mut c = Code::default();
        let (t, switch) = (c.time(), c.konst(self.p.at - 1e-9 * self.dt));
        let (before, after) = (c.konst(self.p.before), c.konst(self.p.after));
        let y = c.select_lt(t, switch, before, after);
        c.output(0, 0, y);
        Some(Lowered { output: c, ..Default::default() })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::blamed;
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn switches_at_the_first_tick_at_or_after_at() {
        for (at, dt, switch_tick) in [(0.3, 0.01, 30), (0.7, 0.1, 7), (0.0, 0.001, 0), (0.0305, 0.001, 31)] {
            let mut h = Harness::with_params::<Step>(StepParams { at, before: -2.0, after: 5.0 }, dt);
            for k in 0..switch_tick + 5 {
                let want = if k < switch_tick { -2.0 } else { 5.0 };
                assert_eq!(h.tick().f64("y"), want, "at {at}, dt {dt}, tick {k}");
            }
        }
    }

    #[test]
    fn rejects_nan() {
        assert_eq!(blamed::<Step>(StepParams { at: f64::NAN, ..Default::default() }), "at");
        assert_eq!(blamed::<Step>(StepParams { after: f64::INFINITY, ..Default::default() }), "after");
    }
}

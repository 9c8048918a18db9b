//! `stuck`: the signal freezes during intervals: `y` keeps the value it had when the interval
//! began (or a given `value`); outside, `y = u`.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `intervals` ([[from, to], ...] s), `value` (stuck at this instead, one number or
//! one per element; default: the input at the onset), `type`/`width`.

use super::intervals::Intervals;
use crate::math::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `stuck` holds the frozen value, `was_active` the previous tick's state.
pub fn stuck(active: bool, was_active: &mut bool, fixed: Option<&[f64]>, u: &[f64], frozen: &mut [f64], y: &mut [f64]) {
    if active && !*was_active {
        frozen.copy_from_slice(fixed.unwrap_or(u));
    }
    *was_active = active;
    y.copy_from_slice(if active { frozen } else { u });
}

params! {
    /// Parameters of [`Stuck`].
    pub struct StuckParams {
        /// When the signal is stuck: [[from, to], ...].
        intervals: Vec<[f64; 2]> = Vec::new(), "s";
        /// Stuck at this value (one number or one per element); default: the value at the onset.
        value: Option<ScalarOrList> = None, "unit of u";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `stuck` block (see the module doc).
pub struct Stuck {
    intervals: Intervals,
    fixed: Option<Vec<f64>>,
    frozen: Vec<f64>,
    was_active: bool,
    ty: PortType,
}

impl BlockKind for Stuck {
    const KIND: &'static str = "stuck";
    const SUMMARY: &'static str = "fault: the signal freezes during intervals";
    type Params = StuckParams;

    fn build(p: StuckParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let fixed = p.value.map(|v| v.finite("value", ty.width())).transpose()?;
        let intervals = Intervals::new("intervals", &p.intervals)?;
        Ok(Self { intervals, fixed, frozen: vec![0.0; ty.width()], was_active: false, ty })
    }
}

impl Block for Stuck {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "signal")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signal, frozen during its intervals")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let active = self.intervals.active(tick.t);
        stuck(active, &mut self.was_active, self.fixed.as_deref(), u.slice(0), &mut self.frozen, y.slice_mut(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    fn trace(params: &str) -> Vec<f64> {
        let mut h = Harness::with_params::<Stuck>(yaml::<Stuck>(params), 0.001);
        (0..6).map(|k| h.set_f64("u", 10.0 + k as f64).tick().f64("y")).collect()
    }

    #[test]
    fn freezes_at_the_onset_value_or_a_given_one() {
        assert_eq!(trace("{intervals: [[0.002, 0.0045]]}"), [10.0, 11.0, 12.0, 12.0, 12.0, 15.0]);
        assert_eq!(trace("{intervals: [[0.002, 0.0045]], value: -1}"), [10.0, 11.0, -1.0, -1.0, -1.0, 15.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<Stuck>(yaml::<Stuck>("{value: [1, 2]}")), "value");
    }
}

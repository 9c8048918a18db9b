//! `dropout`: the signal drops out during intervals: `y` holds the last value before the
//! dropout (`mode: hold`) or is zero (`mode: zero`); otherwise `y = u`.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `intervals` ([[from, to], ...] s), `mode` (`hold` or `zero`, default `hold`),
//! `type`/`width`.

use super::intervals::Intervals;
use crate::math::signal_type::{signal_type, Family};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: the output of one tick, `last` the last value passed through.
pub fn dropout(active: bool, hold: bool, u: &[f64], last: &mut [f64], y: &mut [f64]) {
    if !active {
        last.copy_from_slice(u);
        y.copy_from_slice(u);
    } else if hold {
        y.copy_from_slice(last);
    } else {
        y.fill(0.0);
    }
}

params! {
    /// Parameters of [`Dropout`].
    pub struct DropoutParams {
        /// When the signal is lost: [[from, to], ...].
        intervals: Vec<[f64; 2]> = Vec::new(), "s";
        /// `hold` (the last value before the dropout) or `zero`.
        mode: String = "hold".into(), "";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `dropout` block (see the module doc).
pub struct Dropout {
    intervals: Intervals,
    hold: bool,
    last: Vec<f64>,
    ty: PortType,
}

impl BlockKind for Dropout {
    const KIND: &'static str = "dropout";
    const SUMMARY: &'static str = "fault: the signal drops out (held or zero) during intervals";
    type Params = DropoutParams;

    fn build(p: DropoutParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let hold = match p.mode.as_str() {
            "hold" => true,
            "zero" => false,
            m => return Err(ParamError::new("mode", format!("must be `hold` or `zero`, got `{m}`"))),
        };
        Ok(Self { intervals: Intervals::new("intervals", &p.intervals)?, hold, last: vec![0.0; ty.width()], ty })
    }
}

impl Block for Dropout {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "signal")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signal, or held / zero during a dropout")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        dropout(self.intervals.active(tick.t), self.hold, u.slice(0), &mut self.last, y.slice_mut(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn holds_or_zeroes_during_the_interval_only() {
        for (mode, during) in [("hold", 1.0), ("zero", 0.0)] {
            let p = yaml::<Dropout>(&format!("{{intervals: [[0.002, 0.004]], mode: {mode}}}"));
            let mut h = Harness::with_params::<Dropout>(p, 0.001);
            let mut got = Vec::new();
            for k in 0..6 {
                h.set_f64("u", k as f64).tick();
                got.push(h.f64("y"));
            }
            assert_eq!(got, [0.0, 1.0, during, during, 4.0, 5.0], "{mode}");
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<Dropout>(yaml::<Dropout>("{mode: drop}")), "mode");
        assert_eq!(blamed::<Dropout>(yaml::<Dropout>("{intervals: [[2, 1]]}")), "intervals");
    }
}

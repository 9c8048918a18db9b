//! `bias_drift`: a sensor bias that appears at `at` and drifts: `y = u + b0 + rate (t - at)`
//! for `at <= t < until`, `y = u` otherwise.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `at` (s, default 0), `until` (s, default never), `b0` (bias at `at`), `rate`
//! (drift per second; both one number or one per element, default 0), `type`/`width`.

use crate::math::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::params::check;
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y = u + b0 + rate * elapsed`, `elapsed` the time since the onset (s), or
/// `y = u` if the bias is off (`elapsed` is `None`).
pub fn bias_drift(elapsed: Option<f64>, b0: &[f64], rate: &[f64], u: &[f64], y: &mut [f64]) {
    for (i, (yi, ui)) in y.iter_mut().zip(u).enumerate() {
        *yi = match elapsed {
            Some(s) => ui + b0[i] + rate[i] * s,
            None => *ui,
        };
    }
}

params! {
    /// Parameters of [`BiasDrift`].
    pub struct BiasDriftParams {
        /// Onset of the bias.
        at: f64 = 0.0, "s";
        /// End of the bias (default: never).
        until: Option<f64> = None, "s";
        /// Bias at the onset: one number, or one per element.
        b0: ScalarOrList = ScalarOrList::Scalar(0.0), "unit of u";
        /// Drift: one number, or one per element.
        rate: ScalarOrList = ScalarOrList::Scalar(0.0), "unit of u / s";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `bias_drift` block (see the module doc).
pub struct BiasDrift {
    at: f64,
    until: f64,
    b0: Vec<f64>,
    rate: Vec<f64>,
    ty: PortType,
}

impl BlockKind for BiasDrift {
    const KIND: &'static str = "bias_drift";
    const SUMMARY: &'static str = "fault: y = u + b0 + rate (t - at) from `at` (until `until`)";
    type Params = BiasDriftParams;

    fn build(p: BiasDriftParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let at = check::finite("at", p.at)?;
        let until = match p.until {
            Some(u) if !(u.is_finite() && u > at) => {
                return Err(ParamError::new("until", format!("must be a finite time after `at` ({at} s), got {u}")))
            }
            Some(u) => u,
            None => f64::INFINITY,
        };
        let (b0, rate) = (p.b0.finite("b0", ty.width())?, p.rate.finite("rate", ty.width())?);
        Ok(Self { at, until, b0, rate, ty })
    }
}

impl Block for BiasDrift {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "signal")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signal plus the drifting bias")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let elapsed = (tick.t >= self.at && tick.t < self.until).then_some(tick.t - self.at);
        bias_drift(elapsed, &self.b0, &self.rate, u.slice(0), y.slice_mut(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn the_bias_appears_and_drifts() {
        let p = yaml::<BiasDrift>("{at: 0.002, until: 0.004, b0: 1, rate: 1000}");
        let mut h = Harness::with_params::<BiasDrift>(p, 0.001);
        let got: Vec<f64> = (0..5).map(|_| h.set_f64("u", 10.0).tick().f64("y")).collect();
        assert_eq!(got, [10.0, 10.0, 11.0, 12.0, 10.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<BiasDrift>(yaml::<BiasDrift>("{at: 1, until: 0.5}")), "until");
        assert_eq!(blamed::<BiasDrift>(yaml::<BiasDrift>("{rate: .inf}")), "rate");
    }
}

//! `spike`: an additive spike during intervals: `y = u + amplitude` inside them, `y = u`
//! outside (a bump on a force sensor, an outlier burst).
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `intervals` ([[from, to], ...] s), `amplitude` (added, one number or one per
//! element, default 0), `type`/`width`.

use super::intervals::Intervals;
use crate::math::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y = u + a` if active, else `y = u`.
pub fn spike(active: bool, a: &[f64], u: &[f64], y: &mut [f64]) {
    for ((yi, ui), ai) in y.iter_mut().zip(u).zip(a) {
        *yi = if active { ui + ai } else { *ui };
    }
}

params! {
    /// Parameters of [`Spike`].
    pub struct SpikeParams {
        /// When the spike is on: [[from, to], ...].
        intervals: Vec<[f64; 2]> = Vec::new(), "s";
        /// Added to the signal during the spike: one number, or one per element.
        amplitude: ScalarOrList = ScalarOrList::Scalar(0.0), "unit of u";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `spike` block (see the module doc).
pub struct Spike {
    intervals: Intervals,
    amplitude: Vec<f64>,
    ty: PortType,
}

impl BlockKind for Spike {
    const KIND: &'static str = "spike";
    const SUMMARY: &'static str = "fault: y = u + amplitude during intervals";
    type Params = SpikeParams;

    fn build(p: SpikeParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let amplitude = p.amplitude.finite("amplitude", ty.width())?;
        Ok(Self { intervals: Intervals::new("intervals", &p.intervals)?, amplitude, ty })
    }
}

impl Block for Spike {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "signal")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signal, plus the spike during its intervals")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        spike(self.intervals.active(tick.t), &self.amplitude, u.slice(0), y.slice_mut(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn adds_the_amplitude_during_the_interval() {
        let p = yaml::<Spike>("{intervals: [[0.001, 0.002]], amplitude: [0, 0, 100], type: vec3}");
        let mut h = Harness::with_params::<Spike>(p, 0.001);
        let mut z = Vec::new();
        for _ in 0..3 {
            h.set("u", &[1.0, 2.0, 3.0]).tick();
            z.push(h.get("y").to_vec());
        }
        assert_eq!(z, [vec![1.0, 2.0, 3.0], vec![1.0, 2.0, 103.0], vec![1.0, 2.0, 3.0]]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<Spike>(yaml::<Spike>("{amplitude: [1, 2], type: vec3}")), "amplitude");
        assert_eq!(blamed::<Spike>(yaml::<Spike>("{amplitude: .inf}")), "amplitude");
    }
}

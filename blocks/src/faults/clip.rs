//! `clip`: the signal saturates at `[lo, hi]` during intervals (a sensor at the end of its
//! range), default the whole run; otherwise `y = u`.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `lo`, `hi` (bounds, one number or one per element; default -inf, inf),
//! `intervals` ([[from, to], ...] s; empty = always), `type`/`width`.

use super::intervals::Intervals;
use crate::math::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y = clamp(u, lo, hi)` if active, else `y = u`.
pub fn clip(active: bool, lo: &[f64], hi: &[f64], u: &[f64], y: &mut [f64]) {
    for (i, (yi, ui)) in y.iter_mut().zip(u).enumerate() {
        *yi = if active { ui.max(lo[i]).min(hi[i]) } else { *ui };
    }
}

params! {
    /// Parameters of [`Clip`].
    pub struct ClipParams {
        /// Lower bound: one number, or one per element.
        lo: ScalarOrList = ScalarOrList::Scalar(f64::NEG_INFINITY), "unit of u";
        /// Upper bound: one number, or one per element.
        hi: ScalarOrList = ScalarOrList::Scalar(f64::INFINITY), "unit of u";
        /// When the signal is clipped: [[from, to], ...]; empty: the whole run.
        intervals: Vec<[f64; 2]> = Vec::new(), "s";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `clip` block (see the module doc).
pub struct Clip {
    lo: Vec<f64>,
    hi: Vec<f64>,
    intervals: Intervals,
    ty: PortType,
}

impl BlockKind for Clip {
    const KIND: &'static str = "clip";
    const SUMMARY: &'static str = "fault: the signal saturates at [lo, hi] (during intervals)";
    type Params = ClipParams;

    fn build(p: ClipParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let (lo, hi) = (p.lo.expand("lo", ty.width())?, p.hi.expand("hi", ty.width())?);
        if let Some(i) = (0..lo.len()).find(|&i| lo[i] > hi[i]) {
            return Err(ParamError::new("hi", format!("must be >= lo, got hi {} < lo {} (element {i})", hi[i], lo[i])));
        }
        let intervals =
            if p.intervals.is_empty() { Intervals::always() } else { Intervals::new("intervals", &p.intervals)? };
        Ok(Self { lo, hi, intervals, ty })
    }
}

impl Block for Clip {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "signal")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signal, clipped to [lo, hi]")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        clip(self.intervals.active(tick.t), &self.lo, &self.hi, u.slice(0), y.slice_mut(0));
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn clips_each_element_during_the_interval() {
        let p = yaml::<Clip>("{lo: [-1, -2], hi: [1, 2], type: vector, width: 2, intervals: [[0.001, 0.002]]}");
        let mut h = Harness::with_params::<Clip>(p, 0.001);
        let mut got = Vec::new();
        for _ in 0..3 {
            h.set("u", &[5.0, -5.0]).tick();
            got.push(h.get("y").to_vec());
        }
        assert_eq!(got, [vec![5.0, -5.0], vec![1.0, -2.0], vec![5.0, -5.0]]);
        let mut always = Harness::with_params::<Clip>(yaml::<Clip>("{hi: 3}"), 0.001);
        assert_eq!(always.set_f64("u", 7.0).tick().f64("y"), 3.0);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<Clip>(yaml::<Clip>("{lo: 2, hi: 1}")), "hi");
        assert_eq!(blamed::<Clip>(yaml::<Clip>("{lo: .nan}")), "lo");
    }
}

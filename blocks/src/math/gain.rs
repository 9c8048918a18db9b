//! `gain`: y = k u, element-wise, on a signal of any width.
//!
//! This file is the model of a block: a pure core ([`gain`]), a parameter
//! struct, and a thin [`Block`] wrapper that declares ports and moves values.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `k` (1, default 1; a number or one per element), `type`/`width`
//! (the port type, default `f64`: see [`super::signal_type`]).
//!
//! Equation: `y_i = k_i u_i`.

use super::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y_i = k_i u_i`.
pub fn gain(k: &[f64], u: &[f64], y: &mut [f64]) {
    for ((yi, ki), ui) in y.iter_mut().zip(k).zip(u) {
        *yi = ki * ui;
    }
}

params! {
    /// Parameters of [`Gain`].
    pub struct GainParams {
        /// Multiplier: one number, or one per element.
        k: ScalarOrList = ScalarOrList::Scalar(1.0), "1";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `gain` block: `y = k u` element-wise (see the module doc).
pub struct Gain {
    k: Vec<f64>,
    ty: PortType,
}

impl BlockKind for Gain {
    const KIND: &'static str = "gain";
    const SUMMARY: &'static str = "y = k u (element-wise)";
    type Params = GainParams;

    fn build(p: GainParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        Ok(Self { k: p.k.finite("k", ty.width())?, ty })
    }
}

impl Block for Gain {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "input")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "k u")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        gain(&self.k, u.slice(0), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        Some(lowered_gain(&self.k))
    }
}

/// `y = k u` element-wise as compiled code (the fused path of `gain` and `unit_convert`).
pub(crate) fn lowered_gain(k: &[f64]) -> Lowered {
    let mut c = Code::default();
    for (e, k) in k.iter().enumerate() {
        let (k, u) = (c.konst(*k), c.input(0, e));
        let y = c.mul(k, u);
        c.output(0, e, y);
    }
    Lowered { output: c, ..Default::default() }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn scales_scalar() {
        let mut h = Harness::with_params::<Gain>(yaml::<Gain>("k: -2"), 0.001);
        h.set_f64("u", 3.0).tick();
        assert_eq!(h.f64("y"), -6.0);
    }

    #[test]
    fn scales_each_element_of_a_vector() {
        let mut h = Harness::with_params::<Gain>(yaml::<Gain>("{k: [1, -2, 0.5], type: vec3}"), 0.001);
        assert_eq!(h.output_ports()[0].ty, PortType::Vec3);
        h.set("u", &[2.0, 3.0, 4.0]).tick();
        assert_eq!(h.get("y"), [2.0, -6.0, 2.0]);
        let mut h = Harness::with_params::<Gain>(yaml::<Gain>("{k: 3, type: vector, width: 2}"), 0.001);
        h.set("u", &[1.0, -1.0]).tick();
        assert_eq!(h.get("y"), [3.0, -3.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<Gain>(GainParams { k: f64::NAN.into(), ..Default::default() }), "k");
        assert_eq!(blamed::<Gain>(yaml::<Gain>("{k: [1, 2], type: vec3}")), "k");
        assert_eq!(blamed::<Gain>(yaml::<Gain>("{type: quat}")), "type");
        assert_eq!(blamed::<Gain>(yaml::<Gain>("{width: 7}")), "width");
        assert!(serde_yaml::from_str::<GainParams>("{kk: 1}").is_err());
    }
}

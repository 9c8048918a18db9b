//! `norm`: the Euclidean norm of a vector.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `f64` | |
//!
//! Parameters: `type`/`width`: the input's type, default `vec3` (see
//! [`super::signal_type`]; `f64` gives `|u|`).
//!
//! Equation: `y = sqrt(sum_i u_i^2)`.

use super::signal_type::{signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `sqrt(sum_i u_i^2)`.
pub fn norm(u: &[f64]) -> f64 {
    u.iter().map(|x| x * x).sum::<f64>().sqrt()
}

params! {
    /// Parameters of [`Norm`].
    pub struct NormParams {
        /// Input type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "vec3".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `norm` block (see the module doc).
pub struct Norm {
    ty: PortType,
}

impl BlockKind for Norm {
    const KIND: &'static str = "norm";
    const SUMMARY: &'static str = "y = |u| (Euclidean norm)";
    type Params = NormParams;

    fn build(p: NormParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        Ok(Self { ty: signal_type(&p.r#type, p.width, Family::Real)? })
    }
}

impl Block for Norm {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "vector")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", PortType::F64, "", "Euclidean norm of u")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        y.set_f64(0, norm(u.slice(0)));
    }

    fn lower(&self) -> Option<Lowered> {
        // The core's sum starts from -0.0 (or 0.0): adding either to the first
        // square (never -0.0) changes nothing, so the code starts from it.
        let mut c = Code::default();
        let mut acc = None;
        for e in 0..self.ty.width() {
            let u = c.input(0, e);
            let sq = c.mul(u, u);
            acc = Some(match acc {
                None => sq,
                Some(a) => c.add(a, sq),
            });
        }
        let y = c.sqrt(acc?);
        c.output(0, 0, y);
        Some(Lowered { output: c, ..Default::default() })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn norm_of_vectors() {
        let mut h = Harness::with_defaults::<Norm>(0.001);
        assert_eq!(h.set("u", &[3.0, -4.0, 12.0]).tick().f64("y"), 13.0);
        let mut h = Harness::with_params::<Norm>(yaml::<Norm>("{type: vector, width: 4}"), 0.001);
        assert_eq!(h.set("u", &[1.0, 1.0, 1.0, 1.0]).tick().f64("y"), 2.0);
        let mut h = Harness::with_params::<Norm>(yaml::<Norm>("type: f64"), 0.001);
        assert_eq!(h.set_f64("u", -2.5).tick().f64("y"), 2.5);
    }

    #[test]
    fn rejects_bad_types() {
        assert_eq!(blamed::<Norm>(yaml::<Norm>("type: quat")), "type");
        assert_eq!(blamed::<Norm>(yaml::<Norm>("type: vector")), "width");
    }
}

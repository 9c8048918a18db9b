//! `saturation`: clamps a signal of any width between `lower` and `upper`.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `lower` (default -1), `upper` (default 1): each a number or one
//! per element, `lower <= upper`, `.inf`/`-.inf` for no bound; `type`/`width`:
//! port type, default `f64` (see [`super::signal_type`]).
//!
//! Equation: `y_i = min(max(u_i, lower_i), upper_i)` (a NaN input stays NaN).

use super::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y_i = clamp(u_i, lower_i, upper_i)`; needs `lower_i <= upper_i`.
pub fn saturate(lower: &[f64], upper: &[f64], u: &[f64], y: &mut [f64]) {
    for (i, yi) in y.iter_mut().enumerate() {
        *yi = u[i].clamp(lower[i], upper[i]);
    }
}

params! {
    /// Parameters of [`Saturation`].
    pub struct SaturationParams {
        /// Lower bound: one number, or one per element (`-.inf`: none).
        lower: ScalarOrList = ScalarOrList::Scalar(-1.0), "";
        /// Upper bound: one number, or one per element (`.inf`: none).
        upper: ScalarOrList = ScalarOrList::Scalar(1.0), "";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `saturation` block (see the module doc).
pub struct Saturation {
    lower: Vec<f64>,
    upper: Vec<f64>,
    ty: PortType,
}

impl BlockKind for Saturation {
    const KIND: &'static str = "saturation";
    const SUMMARY: &'static str = "y = clamp(u, lower, upper)";
    type Params = SaturationParams;

    fn build(p: SaturationParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let lower = p.lower.expand("lower", ty.width())?;
        let upper = p.upper.expand("upper", ty.width())?;
        if let Some(i) = (0..lower.len()).find(|&i| lower[i] > upper[i]) {
            return Err(ParamError::new(
                "upper",
                format!("must be >= lower: element {i} has {} < {}", upper[i], lower[i]),
            ));
        }
        Ok(Self { lower, upper, ty })
    }
}

impl Block for Saturation {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "input")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "u clamped to [lower, upper]")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        saturate(&self.lower, &self.upper, u.slice(0), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        // f64::clamp: `if u < lower { lower }`, then `if u > upper { upper }`.
        let mut c = Code::default();
        for (e, (lo, hi)) in self.lower.iter().zip(&self.upper).enumerate() {
            let (u, lo, hi) = (c.input(0, e), c.konst(*lo), c.konst(*hi));
            let above_lower = c.select_lt(u, lo, lo, u);
            let y = c.select_lt(hi, above_lower, hi, above_lower);
            c.output(0, e, y);
        }
        Some(Lowered { output: c, ..Default::default() })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn clamps_a_scalar() {
        let mut h = Harness::with_params::<Saturation>(yaml::<Saturation>("{lower: -0.5, upper: 2}"), 0.001);
        for (u, y) in [(-3.0, -0.5), (-0.5, -0.5), (0.25, 0.25), (2.0, 2.0), (7.0, 2.0)] {
            assert_eq!(h.set_f64("u", u).tick().f64("y"), y);
        }
    }

    #[test]
    fn clamps_each_element_with_its_own_bounds() {
        let mut h = Harness::with_params::<Saturation>(
            yaml::<Saturation>("{lower: [-1, -.inf, 0], upper: [1, 5, .inf], type: vec3}"),
            0.001,
        );
        h.set("u", &[3.0, -1e9, 1e9]).tick();
        assert_eq!(h.get("y"), [1.0, -1e9, 1e9]);
        h.set("u", &[-3.0, 6.0, -2.0]).tick();
        assert_eq!(h.get("y"), [-1.0, 5.0, 0.0]);
    }

    #[test]
    fn rejects_bad_bounds() {
        assert_eq!(blamed::<Saturation>(yaml::<Saturation>("{lower: 1, upper: 0}")), "upper");
        assert_eq!(blamed::<Saturation>(yaml::<Saturation>("lower: .nan")), "lower");
        assert_eq!(blamed::<Saturation>(yaml::<Saturation>("{upper: [1, 2], type: vec3}")), "upper");
    }
}

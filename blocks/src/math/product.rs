//! `product`: the element-wise product of n inputs of any width.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u0` .. `u{n-1}` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `n` (number of inputs, default 2, at least 1); `type`/`width`:
//! port type, default `f64` (see [`super::signal_type`]).
//!
//! Equation: `y_i = prod_j u_{j,i}` (a Hadamard product, not a dot or cross product).

use super::signal_type::{signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y_i = prod_j u_{j,i}` (`y` = 1 with no inputs).
pub fn product<'a>(inputs: impl Iterator<Item = &'a [f64]>, y: &mut [f64]) {
    for (j, u) in inputs.enumerate() {
        for (yi, ui) in y.iter_mut().zip(u) {
            *yi = if j == 0 { *ui } else { *yi * ui };
        }
    }
}

params! {
    /// Parameters of [`Product`].
    pub struct ProductParams {
        /// Number of inputs `u0, u1, ...`.
        n: usize = 2, "1";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `product` block (see the module doc).
pub struct Product {
    n: usize,
    ty: PortType,
}

impl BlockKind for Product {
    const KIND: &'static str = "product";
    const SUMMARY: &'static str = "y = u0 * u1 * ... (element-wise)";
    type Params = ProductParams;

    fn build(p: ProductParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("n", p.n, 1)?;
        check::at_most("n", p.n, limits::MAX_KERNELS, "limits::MAX_KERNELS")?;
        Ok(Self { n: p.n, ty: signal_type(&p.r#type, p.width, Family::Real)? })
    }
}

impl Block for Product {
    fn inputs(&self) -> Vec<InputPort> {
        (0..self.n).map(|j| InputPort::feedthrough(format!("u{j}"), self.ty, "", "factor")).collect()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "element-wise product")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        product((0..self.n).map(|j| u.slice(j)), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        let mut c = Code::default();
        for e in 0..self.ty.width() {
            let mut acc = c.input(0, e);
            for j in 1..self.n {
                let u = c.input(j, e);
                acc = c.mul(acc, u);
            }
            c.output(0, e, acc);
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
    fn multiplies_scalars() {
        let mut h = Harness::with_params::<Product>(yaml::<Product>("n: 3"), 0.001);
        h.set_f64("u0", 2.0).set_f64("u1", -3.0).set_f64("u2", 0.5).tick();
        assert_eq!(h.f64("y"), -3.0);
    }

    #[test]
    fn multiplies_vectors_element_wise() {
        let mut h = Harness::with_params::<Product>(yaml::<Product>("type: vec3"), 0.001);
        h.set("u0", &[1.0, 2.0, 3.0]).set("u1", &[4.0, 5.0, -6.0]).tick();
        assert_eq!(h.get("y"), [4.0, 10.0, -18.0]);
    }

    #[test]
    fn rejects_no_inputs() {
        assert_eq!(blamed::<Product>(yaml::<Product>("n: 0")), "n");
    }
}

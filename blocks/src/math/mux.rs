//! `mux`: n scalars into one vector.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u0` .. `u{n-1}` | in | `f64` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `type`/`width`: the output's type (see [`super::signal_type`]),
//! default `vector`, whose `width` is then required: `{type: vector, width: 4}`
//! takes 4 scalars, `{type: vec3}` takes 3 scalars and makes a `vec3`,
//! `{type: vec6}` 6. The number of inputs n is the output's width.
//!
//! Equation: `y_i = u_i`.

use super::signal_type::{signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y_i = u_i`.
pub fn mux(inputs: impl Iterator<Item = f64>, y: &mut [f64]) {
    for (yi, ui) in y.iter_mut().zip(inputs) {
        *yi = ui;
    }
}

params! {
    /// Parameters of [`Mux`].
    pub struct MuxParams {
        /// Output type: `vector` (with `width`), `vec3`, `vec6` (or `f64`: one input).
        r#type: String = "vector".into(), "";
        /// Number of inputs (and elements), required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `mux` block (see the module doc).
pub struct Mux {
    ty: PortType,
}

impl BlockKind for Mux {
    const KIND: &'static str = "mux";
    const SUMMARY: &'static str = "y = [u0, u1, ...] (scalars to a vector)";
    type Params = MuxParams;

    fn build(p: MuxParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        // one port per element
        check::block_bytes("width", ty.width() as f64, pa_graph_engine::limits::PORT_BYTES, "inputs")?;
        Ok(Self { ty })
    }
}

impl Block for Mux {
    fn inputs(&self) -> Vec<InputPort> {
        (0..self.ty.width()).map(|i| InputPort::feedthrough(format!("u{i}"), PortType::F64, "", "element")).collect()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "[u0, u1, ...]")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        mux((0..self.ty.width()).map(|i| u.f64(i)), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        let mut c = Code::default();
        for e in 0..self.ty.width() {
            let u = c.input(e, 0);
            c.output(0, e, u);
        }
        Some(Lowered { output: c, ..Default::default() })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;

    #[test]
    fn three_scalars_make_a_vec3() {
        let mut h = Harness::with_params::<Mux>(yaml::<Mux>("type: vec3"), 0.001);
        assert_eq!(h.output_ports()[0].ty, PortType::Vec3);
        h.set_f64("u0", 1.0).set_f64("u1", -2.0).set_f64("u2", 3.5).tick();
        assert_eq!(h.vec3("y"), Vector3::new(1.0, -2.0, 3.5));
    }

    #[test]
    fn n_scalars_make_a_vector() {
        let mut h = Harness::with_params::<Mux>(yaml::<Mux>("width: 5"), 0.001);
        assert_eq!(h.output_ports()[0].ty, PortType::Vector(5));
        assert_eq!(h.input_ports().len(), 5);
        for i in 0..5 {
            h.set_f64(&format!("u{i}"), 10.0 * i as f64);
        }
        assert_eq!(h.tick().get("y"), [0.0, 10.0, 20.0, 30.0, 40.0]);
    }

    #[test]
    fn needs_a_width() {
        assert_eq!(blamed::<Mux>(MuxParams::default()), "width");
        assert_eq!(blamed::<Mux>(yaml::<Mux>("type: quat")), "type");
    }
}

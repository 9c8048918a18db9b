//! `demux`: one vector into n scalars.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | yes |
//! | `y0` .. `y{n-1}` | out | `f64` | |
//!
//! Parameters: `type`/`width`: the input's type (see [`super::signal_type`]),
//! default `vector`, whose `width` is then required; `{type: vec3}` splits a
//! `vec3` into `y0, y1, y2`. The number of outputs n is the input's width.
//!
//! Equation: `y_i = u_i`.

use super::signal_type::{signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

params! {
    /// Parameters of [`Demux`].
    pub struct DemuxParams {
        /// Input type: `vector` (with `width`), `vec3`, `vec6` (or `f64`: one output).
        r#type: String = "vector".into(), "";
        /// Number of elements (and outputs), required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `demux` block (see the module doc). Its core is the identity on each element.
pub struct Demux {
    ty: PortType,
}

impl BlockKind for Demux {
    const KIND: &'static str = "demux";
    const SUMMARY: &'static str = "y_i = u_i (a vector to scalars)";
    type Params = DemuxParams;

    fn build(p: DemuxParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        // one port per element
        check::block_bytes("width", ty.width() as f64, pa_graph_engine::limits::PORT_BYTES, "outputs")?;
        Ok(Self { ty })
    }
}

impl Block for Demux {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, "", "vector")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        (0..self.ty.width()).map(|i| OutputPort::new(format!("y{i}"), PortType::F64, "", "element")).collect()
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        for (i, ui) in u.slice(0).iter().enumerate() {
            y.set_f64(i, *ui);
        }
    }

    fn lower(&self) -> Option<Lowered> {
        let mut c = Code::default();
        for e in 0..self.ty.width() {
            let u = c.input(0, e);
            c.output(e, 0, u);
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
    fn splits_a_vec3() {
        let mut h = Harness::with_params::<Demux>(yaml::<Demux>("type: vec3"), 0.001);
        h.set("u", &[1.0, -2.0, 3.5]).tick();
        assert_eq!([h.f64("y0"), h.f64("y1"), h.f64("y2")], [1.0, -2.0, 3.5]);
    }

    #[test]
    fn splits_a_vector() {
        let mut h = Harness::with_params::<Demux>(yaml::<Demux>("width: 7"), 0.001);
        assert_eq!(h.output_ports().len(), 7);
        let u: Vec<f64> = (0..7).map(|i| i as f64 * 1.5).collect();
        h.set("u", &u).tick();
        for (i, ui) in u.iter().enumerate() {
            assert_eq!(h.f64(&format!("y{i}")), *ui);
        }
    }

    #[test]
    fn needs_a_width() {
        assert_eq!(blamed::<Demux>(DemuxParams::default()), "width");
        assert_eq!(blamed::<Demux>(yaml::<Demux>("{type: vector, width: 0}")), "width");
    }
}

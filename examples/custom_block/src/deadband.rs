//! `deadband`: a scalar dead zone, `y = 0` for `|u| <= w`, else `u - w sign(u)`.
//!
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `u` | in | `f64` | any | yes |
//! | `y` | out | `f64` | as `u` | |
//!
//! Parameter: `width` (`w`, default 0.1, in the unit of `u`, at least 0).

use pa_graph_engine::{check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError};
use pa_graph_engine::{PortType, Tick};

/// The pure core: the dead zone of half-width `w`.
pub fn deadband(w: f64, u: f64) -> f64 {
    if u.abs() <= w {
        0.0
    } else {
        u - w * u.signum()
    }
}

params! {
    /// Parameters of [`Deadband`].
    pub struct DeadbandParams {
        /// Half-width `w` of the dead zone, in the unit of `u`.
        width: f64 = 0.1, "";
    }
}

/// `deadband` block (see the module documentation).
pub struct Deadband {
    w: f64,
}

impl BlockKind for Deadband {
    const KIND: &'static str = "deadband";
    const SUMMARY: &'static str = "dead zone: y = 0 for |u| <= width, else u - width sign(u)";
    type Params = DeadbandParams;

    fn build(p: DeadbandParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        Ok(Self { w: check::non_negative("width", p.width)? })
    }
}

impl Block for Deadband {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", PortType::F64, "", "input")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", PortType::F64, "", "u outside the dead zone, shifted by the width")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        y.set_f64(0, deadband(self.w, u.f64(0)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn zero_inside_shifted_outside() {
        assert_eq!(deadband(0.5, 0.3), 0.0);
        assert_eq!(deadband(0.5, -0.5), 0.0);
        assert_eq!(deadband(0.5, 2.0), 1.5);
        assert_eq!(deadband(0.5, -2.0), -1.5);
        let mut h = Harness::with_params::<Deadband>(DeadbandParams { width: 1.0 }, 0.001);
        h.set_f64("u", 3.0).tick();
        assert_eq!(h.f64("y"), 2.0);
    }
}

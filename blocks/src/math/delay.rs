//! `delay`: the unit delay z^-1, the loop breaker of a diagram.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | **no** (read in update) |
//! | `y` | out | `type` | |
//!
//! Because `u` is not direct feedthrough, a `delay` closes any feedback loop.
//!
//! Parameters: `initial`: `y` at tick 0, a number or one per slot (storage
//! order: quaternions `[x, y, z, w]`, matrices column-major); default the
//! type's initial value (zero, identity quaternion, identity matrix);
//! `type`/`width`: port type, default `f64`: any of `f64`, `bool`, `vec3`,
//! `vec6`, `quat`, `mat3`, `vector` (see [`super::signal_type`]).
//!
//! Equation: `y[0] = initial`, `y[k] = u[k-1]`.

use super::signal_type::{initial_value, signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: a one-tick memory.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitDelay {
    /// The stored value: the input of the previous tick.
    pub x: Vec<f64>,
}

impl UnitDelay {
    /// Writes the stored value to `y`.
    pub fn output(&self, y: &mut [f64]) {
        y.copy_from_slice(&self.x);
    }

    /// Stores `u` for the next tick.
    pub fn update(&mut self, u: &[f64]) {
        self.x.copy_from_slice(u);
    }
}

params! {
    /// Parameters of [`Delay`].
    pub struct DelayParams {
        /// Output at tick 0: one number or one per slot (unset: zero, or identity for quat/mat3).
        initial: Option<ScalarOrList> = None, "";
        /// Port type: `f64`, `bool`, `vec3`, `vec6`, `quat`, `mat3` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `delay` block (see the module doc).
pub struct Delay {
    core: UnitDelay,
    ty: PortType,
}

impl BlockKind for Delay {
    const KIND: &'static str = "delay";
    const SUMMARY: &'static str = "y[k] = u[k-1] (unit delay; breaks loops)";
    type Params = DelayParams;

    fn build(p: DelayParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Any)?;
        let x = initial_value("initial", ty, p.initial.as_ref())?;
        Ok(Self { core: UnitDelay { x }, ty })
    }
}

impl Block for Delay {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::state("u", self.ty, "", "input, seen at the next tick")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "input of the previous tick")]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        self.core.output(y.slice_mut(0));
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        self.core.update(u.slice(0));
    }

    fn lower(&self) -> Option<Lowered> {
        let (mut output, mut update) = (Code::default(), Code::default());
        for e in 0..self.core.x.len() {
            let x = output.state(e);
            output.output(0, e, x);
            let u = update.input(0, e);
            update.set_state(e, u);
        }
        Some(Lowered { state: self.core.x.clone(), output, update })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn shifts_by_exactly_one_tick() {
        let mut h = Harness::with_params::<Delay>(yaml::<Delay>("initial: -7"), 0.001);
        assert!(!h.input_ports()[0].feedthrough);
        let u: Vec<f64> = (0..50).map(|k| (k as f64 * 0.37).sin()).collect();
        for k in 0..50 {
            h.set_f64("u", u[k]).tick();
            let want = if k == 0 { -7.0 } else { u[k - 1] };
            assert_eq!(h.f64("y"), want, "tick {k}");
        }
    }

    #[test]
    fn output_does_not_read_the_input() {
        // The output phase must not see this tick's input (it is not feedthrough).
        let mut h = Harness::with_defaults::<Delay>(0.001);
        h.set_f64("u", 5.0).output();
        assert_eq!(h.f64("y"), 0.0);
    }

    #[test]
    fn delays_any_type_with_its_own_initial_value() {
        let mut h = Harness::with_params::<Delay>(yaml::<Delay>("type: quat"), 0.001);
        assert_eq!(h.tick().get("y"), [0.0, 0.0, 0.0, 1.0]);
        let mut h = Harness::with_params::<Delay>(yaml::<Delay>("type: mat3"), 0.001);
        assert_eq!(h.tick().mat3("y"), nalgebra::Matrix3::identity());
        let mut h = Harness::with_params::<Delay>(yaml::<Delay>("{type: vector, width: 3, initial: [1, 2, 3]}"), 0.001);
        assert_eq!(h.set("u", &[4.0, 5.0, 6.0]).tick().get("y"), [1.0, 2.0, 3.0]);
        assert_eq!(h.tick().get("y"), [4.0, 5.0, 6.0]);
        let mut h = Harness::with_params::<Delay>(yaml::<Delay>("{type: bool, initial: 1}"), 0.001);
        assert!(h.set_bool("u", false).tick().bool("y"));
        assert!(!h.tick().bool("y"));
    }

    #[test]
    fn rejects_bad_initial_values() {
        assert_eq!(blamed::<Delay>(yaml::<Delay>("{type: quat, initial: 0}")), "initial");
        assert_eq!(blamed::<Delay>(yaml::<Delay>("{type: vec3, initial: [1, 2]}")), "initial");
        assert_eq!(blamed::<Delay>(yaml::<Delay>("initial: .nan")), "initial");
        assert_eq!(blamed::<Delay>(yaml::<Delay>("{type: bool, initial: 0.5}")), "initial");
    }
}

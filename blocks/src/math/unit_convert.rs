//! `unit_convert`: `y = k u` from a signal in [`from`] to a signal in [`to`], the sanctioned
//! way to wire across units (issue #13: a wire between ports of different declared units is an
//! error, and the error's help names this block).
//!
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `u` | in | `type` | `from` | yes |
//! | `y` | out | `type` | `to` | |
//!
//! Parameters: `from`, `to` (the units, as the ports spell them: `N`, `m`, `rad/s`...),
//! `k` (the factor, `to` per `from`: a number or one per element; default 1, e.g. `0.001`
//! for `mm` to `m`, a compliance in m/N for `N` to `m`), `type`/`width` (the port type,
//! default `f64`: see [`super::signal_type`]).
//!
//! Equation: `y_i = k_i u_i`.

use super::gain::{gain, lowered_gain};
use super::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::Lowered;
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use std::collections::BTreeSet;
use std::sync::Mutex;

params! {
    /// Parameters of [`UnitConvert`].
    pub struct UnitConvertParams {
        /// Unit of the input `u`, as the wired output declares it (e.g. `N`).
        from: String = "1".into(), "";
        /// Unit of the output `y`, as the wired input declares it (e.g. `m`).
        to: String = "1".into(), "";
        /// Factor (`to` per `from`): one number, or one per element.
        k: ScalarOrList = ScalarOrList::Scalar(1.0), "1";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// The `'static` spelling of a unit read from a diagram (ports declare `&'static str`
/// units). Interned: each distinct unit is stored once per process, at build time only.
fn intern(unit: &str) -> &'static str {
    static UNITS: Mutex<BTreeSet<&'static str>> = Mutex::new(BTreeSet::new());
    let mut set = UNITS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(u) = set.get(unit) {
        return u;
    }
    let u: &'static str = Box::leak(unit.to_string().into_boxed_str());
    set.insert(u);
    u
}

/// A unit parameter: non-empty (an empty unit would make the ports generic, which is
/// what the block exists to avoid), without surrounding spaces.
fn unit(name: &str, value: &str) -> Result<&'static str, ParamError> {
    let v = value.trim();
    if v.is_empty() {
        return Err(ParamError::new(name, "must name a unit (e.g. `N`, `m`, `rad/s`, `1` for none)"));
    }
    Ok(intern(v))
}

/// `unit_convert` block (see the module doc).
pub struct UnitConvert {
    k: Vec<f64>,
    ty: PortType,
    from: &'static str,
    to: &'static str,
}

impl BlockKind for UnitConvert {
    const KIND: &'static str = "unit_convert";
    const SUMMARY: &'static str = "y = k u from unit `from` to unit `to`: the fix for a unit mismatch";
    type Params = UnitConvertParams;

    fn build(p: UnitConvertParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        Ok(Self { k: p.k.finite("k", ty.width())?, ty, from: unit("from", &p.from)?, to: unit("to", &p.to)? })
    }
}

impl Block for UnitConvert {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("u", self.ty, self.from, "input, in `from`")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, self.to, "k u, in `to`")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        gain(&self.k, u.slice(0), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        Some(lowered_gain(&self.k))
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn declares_its_units_and_scales() {
        let mut h =
            Harness::with_params::<UnitConvert>(yaml::<UnitConvert>("{from: mm, to: m, k: 0.001, type: vec3}"), 0.001);
        assert_eq!((h.input_ports()[0].unit, h.output_ports()[0].unit), ("mm", "m"));
        h.set("u", &[1000.0, -2.0, 0.0]).tick();
        assert_eq!(h.get("y"), [1.0, -0.002, 0.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<UnitConvert>(yaml::<UnitConvert>("{from: '', to: m}")), "from");
        assert_eq!(blamed::<UnitConvert>(yaml::<UnitConvert>("{from: N, to: ' '}")), "to");
        assert_eq!(blamed::<UnitConvert>(yaml::<UnitConvert>("{k: [1, 2], type: vec3}")), "k");
        assert_eq!(blamed::<UnitConvert>(UnitConvertParams { k: f64::NAN.into(), ..Default::default() }), "k");
    }
}

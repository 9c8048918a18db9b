//! `sum`: a signed sum of n inputs of any width.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u0` .. `u{n-1}` | in | `type` | yes |
//! | `y` | out | `type` | |
//!
//! Parameters: `signs` (default `"++"`): one `+` or `-` per input, so
//! `"+-"` gives `y = u0 - u1` and the number of inputs is the number of signs;
//! `type`/`width`: port type, default `f64` (see [`super::signal_type`]).
//!
//! Equation: `y = sum_j s_j u_j`, `s_j = +1` or `-1`.

use super::signal_type::{signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: `y = sum_j signs_j u_j`, element-wise.
/// The first term is taken as is (negated for `-`), then each next one is
/// added or subtracted, in input order.
pub fn signed_sum<'a>(signs: &[f64], inputs: impl Iterator<Item = &'a [f64]>, y: &mut [f64]) {
    for (j, (s, u)) in signs.iter().zip(inputs).enumerate() {
        for (yi, ui) in y.iter_mut().zip(u) {
            *yi = match (j == 0, *s > 0.0) {
                (true, true) => *ui,
                (true, false) => -ui,
                (false, true) => *yi + ui,
                (false, false) => *yi - ui,
            };
        }
    }
}

/// Parses a sign string (`"+-+"`) into `+1.0`/`-1.0`. Errors name `signs`.
pub fn parse_signs(signs: &str) -> Result<Vec<f64>, ParamError> {
    if signs.is_empty() {
        return Err(ParamError::new("signs", "must hold at least one `+` or `-`"));
    }
    signs
        .chars()
        .map(|c| match c {
            '+' => Ok(1.0),
            '-' => Ok(-1.0),
            _ => Err(ParamError::new("signs", format!("must hold only `+` and `-`, got `{c}` in \"{signs}\""))),
        })
        .collect()
}

params! {
    /// Parameters of [`Sum`].
    pub struct SumParams {
        /// One `+` or `-` per input `u0, u1, ...`.
        signs: String = "++".into(), "";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `sum` block (see the module doc).
pub struct Sum {
    signs: Vec<f64>,
    ty: PortType,
}

impl BlockKind for Sum {
    const KIND: &'static str = "sum";
    const SUMMARY: &'static str = "y = sum of +/- u_j (signs: \"+-\")";
    type Params = SumParams;

    fn build(p: SumParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        Ok(Self { signs: parse_signs(&p.signs)?, ty: signal_type(&p.r#type, p.width, Family::Real)? })
    }
}

impl Block for Sum {
    fn inputs(&self) -> Vec<InputPort> {
        (0..self.signs.len()).map(|j| InputPort::feedthrough(format!("u{j}"), self.ty, "", "term")).collect()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "signed sum")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        signed_sum(&self.signs, (0..self.signs.len()).map(|j| u.slice(j)), y.slice_mut(0));
    }

    fn lower(&self) -> Option<Lowered> {
        let mut c = Code::default();
        for e in 0..self.ty.width() {
            let mut acc = None;
            for (j, s) in self.signs.iter().enumerate() {
                let u = c.input(j, e);
                acc = Some(match (acc, *s > 0.0) {
                    (None, true) => u,
                    (None, false) => c.neg(u),
                    (Some(a), true) => c.add(a, u),
                    (Some(a), false) => c.sub(a, u),
                });
            }
            c.output(0, e, acc?);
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
    fn applies_the_signs() {
        let mut h = Harness::with_params::<Sum>(yaml::<Sum>("signs: \"+-+\""), 0.001);
        let names: Vec<_> = h.input_ports().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["u0", "u1", "u2"]);
        assert!(h.input_ports().iter().all(|p| p.feedthrough));
        h.set_f64("u0", 1.0).set_f64("u1", 10.0).set_f64("u2", 100.0).tick();
        assert_eq!(h.f64("y"), 91.0);
        let mut h = Harness::with_params::<Sum>(yaml::<Sum>("signs: \"-\""), 0.001);
        assert_eq!(h.set_f64("u0", 2.5).tick().f64("y"), -2.5);
    }

    #[test]
    fn sums_vectors_element_wise() {
        let mut h = Harness::with_params::<Sum>(yaml::<Sum>("{signs: \"+-\", type: vector, width: 4}"), 0.001);
        h.set("u0", &[1.0, 2.0, 3.0, 4.0]).set("u1", &[4.0, 3.0, 2.0, 1.0]).tick();
        assert_eq!(h.get("y"), [-3.0, -1.0, 1.0, 3.0]);
    }

    #[test]
    fn rejects_bad_signs() {
        assert_eq!(blamed::<Sum>(yaml::<Sum>("signs: \"\"")), "signs");
        assert_eq!(blamed::<Sum>(yaml::<Sum>("signs: \"+x\"")), "signs");
        assert_eq!(blamed::<Sum>(yaml::<Sum>("signs: \"+ -\"")), "signs");
        assert_eq!(blamed::<Sum>(yaml::<Sum>("{type: vec5}")), "type");
    }
}

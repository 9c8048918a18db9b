//! `constant`: a constant value of any port type.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `y` | out | from `value` and `type` | |
//!
//! Parameters:
//! - `value` (default `0.0`): a number, a boolean, a list of numbers, or a list
//!   of rows (a matrix, written row by row as it reads; stored column-major).
//! - `type` (default `auto`): `auto` infers the type from the value's shape:
//!   a boolean is `bool`, a number `f64`, a list of 3 `vec3`, of 6 `vec6`, any
//!   other list `vector[n]`, 3 rows of 3 `mat3`, other rows `matrix[rxc]`.
//!   Otherwise one of `f64`, `bool`, `vec3`, `vec6`, `quat`, `mat3`, `vector`
//!   (the width is the value's length): e.g. `{value: [0, 0, 0, 1], type: quat}`
//!   (`[x, y, z, w]`, norm 1) or `{value: [1, 2, 3], type: vector}`.
//!
//! Equation: `y = value`.

use super::signal_type::{check_value, signal_type, Family};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use serde::{Deserialize, Serialize};

/// A constant as written in a diagram.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ConstantValue {
    /// `true` / `false`.
    Bool(bool),
    /// A number.
    Scalar(f64),
    /// A list of numbers.
    List(Vec<f64>),
    /// A matrix as a list of rows.
    Rows(Vec<Vec<f64>>),
}

impl ConstantValue {
    /// The port type and storage slots of this value with `type: ty` (`auto`
    /// infers it). Errors name `value` or `type`.
    pub fn resolve(&self, ty: &str) -> Result<(PortType, Vec<f64>), ParamError> {
        let (natural, slots) = match self {
            ConstantValue::Bool(b) => (PortType::Bool, vec![if *b { 1.0 } else { 0.0 }]),
            ConstantValue::Scalar(x) => (PortType::F64, vec![*x]),
            ConstantValue::List(v) => match v.len() {
                0 => return Err(ParamError::new("value", "must not be an empty list")),
                3 => (PortType::Vec3, v.clone()),
                6 => (PortType::Vec6, v.clone()),
                n => (PortType::Vector(n), v.clone()),
            },
            ConstantValue::Rows(rows) => rows_to_matrix(rows)?,
        };
        let ty = if ty == "auto" {
            natural
        } else {
            let want = signal_type(ty, (ty == "vector").then_some(slots.len()), Family::Any)?;
            let fits = match want {
                PortType::F64 | PortType::Bool => matches!(self, ConstantValue::Bool(_) | ConstantValue::Scalar(_)),
                PortType::Mat3 | PortType::Matrix(..) => want == natural,
                _ => matches!(self, ConstantValue::List(_)) && want.width() == slots.len(),
            };
            if !fits {
                let m = format!("does not fit `type: {want}`: its shape is that of a {natural}");
                return Err(ParamError::new("value", m));
            }
            want
        };
        check_value("value", ty, &slots)?;
        Ok((ty, slots))
    }
}

fn rows_to_matrix(rows: &[Vec<f64>]) -> Result<(PortType, Vec<f64>), ParamError> {
    let r = rows.len();
    let c = rows.first().map_or(0, Vec::len);
    if r == 0 || c == 0 || rows.iter().any(|row| row.len() != c) {
        return Err(ParamError::new("value", "a matrix must be a non-empty list of rows of equal length"));
    }
    let slots = (0..r * c).map(|k| rows[k % r][k / r]).collect();
    let ty = if (r, c) == (3, 3) { PortType::Mat3 } else { PortType::Matrix(r, c) };
    Ok((ty, slots))
}

params! {
    /// Parameters of [`Constant`].
    pub struct ConstantParams {
        /// The value: a number, a boolean, a list, or a matrix as a list of rows.
        value: ConstantValue = ConstantValue::Scalar(0.0), "";
        /// Port type: `auto` (from the value's shape) or `f64`, `bool`, `vec3`,
        /// `vec6`, `quat`, `mat3`, `vector`.
        r#type: String = "auto".into(), "";
    }
}

/// `constant` block: `y = value` (see the module doc).
pub struct Constant {
    ty: PortType,
    value: Vec<f64>,
}

impl Constant {
    /// The output's type.
    pub fn port_type(&self) -> PortType {
        self.ty
    }
}

impl BlockKind for Constant {
    const KIND: &'static str = "constant";
    const SUMMARY: &'static str = "y = value (any type)";
    type Params = ConstantParams;

    fn build(p: ConstantParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let (ty, value) = p.value.resolve(&p.r#type)?;
        Ok(Self { ty, value })
    }
}

impl Block for Constant {
    fn inputs(&self) -> Vec<InputPort> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "the constant")]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_slice(0, &self.value);
    }

    fn lower(&self) -> Option<Lowered> {
        let mut c = Code::default();
        for (e, v) in self.value.iter().enumerate() {
            let k = c.konst(*v);
            c.output(0, e, k);
        }
        Some(Lowered { output: c, ..Default::default() })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use nalgebra::{Matrix3, UnitQuaternion, Vector3};
    use pa_graph_engine::Harness;

    fn harness(s: &str) -> Harness {
        Harness::with_params::<Constant>(yaml::<Constant>(s), 0.001)
    }

    fn ty(h: &Harness) -> PortType {
        h.output_ports()[0].ty
    }

    #[test]
    fn infers_the_type_from_the_shape() {
        let mut h = harness("value: 2.5");
        assert_eq!(ty(&h), PortType::F64);
        assert_eq!(h.run(3).f64("y"), 2.5);
        let mut h = harness("value: true");
        assert_eq!(ty(&h), PortType::Bool);
        assert!(h.tick().bool("y"));
        let mut h = harness("value: [1, 2, 3]");
        assert_eq!(ty(&h), PortType::Vec3);
        assert_eq!(h.tick().vec3("y"), Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(ty(&harness("value: [1, 2, 3, 4, 5, 6]")), PortType::Vec6);
        assert_eq!(ty(&harness("value: [1, 2, 3, 4, 5, 6, 7]")), PortType::Vector(7));
        assert_eq!(ty(&harness("value: [[1, 2], [3, 4], [5, 6]]")), PortType::Matrix(3, 2));
    }

    #[test]
    fn matrices_are_written_by_rows_and_stored_by_columns() {
        let mut h = harness("value: [[1, 2, 3], [4, 5, 6], [7, 8, 10]]");
        assert_eq!(ty(&h), PortType::Mat3);
        assert_eq!(h.tick().mat3("y"), Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0));
        let mut h = harness("value: [[1, 2], [3, 4], [5, 6]]");
        assert_eq!(h.tick().get("y"), [1.0, 3.0, 5.0, 2.0, 4.0, 6.0]);
    }

    #[test]
    fn explicit_types() {
        let q = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let c = q.as_ref().coords;
        let mut h = harness(&format!("{{value: [{}, {}, {}, {}], type: quat}}", c.x, c.y, c.z, c.w));
        assert_eq!(ty(&h), PortType::Quat);
        assert!(h.tick().quat("y").angle_to(&q) < 1e-12);
        assert_eq!(ty(&harness("{value: [1, 2, 3], type: vector}")), PortType::Vector(3));
        assert_eq!(ty(&harness("{value: 1, type: bool}")), PortType::Bool);
        assert_eq!(ty(&harness("{value: [4], type: vector}")), PortType::Vector(1));
        assert_eq!(ty(&harness("{value: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], type: mat3}")), PortType::Mat3);
    }

    #[test]
    fn rejects_values_that_do_not_fit() {
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: [1, 2, 3], type: vec6}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: [0, 0, 0, 2], type: quat}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: 0.5, type: bool}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: [1, 2], type: mat3}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: 1, type: vec3}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: 1, type: vector}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: [1, 2, 3], type: f64}")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("value: []")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("value: [[1, 2], [3]]")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("value: .nan")), "value");
        assert_eq!(blamed::<Constant>(yaml::<Constant>("{value: 1, type: vec4}")), "type");
        assert!(serde_yaml::from_str::<ConstantParams>("value: abc").is_err());
    }
}

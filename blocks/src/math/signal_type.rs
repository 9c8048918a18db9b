//! The one rule by which math blocks choose their port type, and the
//! scalar-or-list parameters of element-wise blocks.
//!
//! # Port type: `type` and `width`
//! A math block that works on a signal of any width takes two parameters:
//! - `type` (default `f64`; `vec3` for `norm`, `vector` for `mux`/`demux`): the port type, one of
//!   `f64`, `vec3`, `vec6`, `vector`; blocks that only move values without doing
//!   arithmetic on them (`constant`, `delay`) also take `bool`, `quat` and `mat3`.
//! - `width`: the number of elements of a `type: vector` signal (required there,
//!   at least 1). For every other type the width is implied; `width` may then be
//!   left out, or given equal to the implied width (`vec3` with `width: 3`).
//!
//! So `{type: vec3}` gives `vec3` ports, `{type: vector, width: 7}` gives
//! `vector[7]` ports, and `{width: 7}` alone is an error (it would silently be a
//! `vector[7]` that cannot be wired to a `vec3` or `f64` port). The spelling is
//! the one the engine prints (`vector[7]` is `type: vector, width: 7`).
//!
//! # Scalar-or-list parameters
//! A real parameter applied element by element (a gain, a bound, an initial
//! value, an amplitude...) is a [`ScalarOrList`]: a number, applied to every
//! element, or a list of exactly `width` numbers, one per element, in storage
//! order (`quat` is `[x, y, z, w]`, `mat3` column-major).

use pa_graph_engine::{ParamError, PortType};
use serde::{Deserialize, Serialize};

/// Which port types a block accepts in its `type` parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Real vectors on which element-wise arithmetic is meaningful:
    /// `f64`, `vec3`, `vec6`, `vector`.
    Real,
    /// Every real vector type plus `bool`, `quat` and `mat3`: for blocks that
    /// store or move values without doing arithmetic on them.
    Any,
}

impl Family {
    fn names(self) -> &'static str {
        match self {
            Family::Real => "`f64`, `vec3`, `vec6` or `vector`",
            Family::Any => "`f64`, `bool`, `vec3`, `vec6`, `quat`, `mat3` or `vector`",
        }
    }
}

/// Widest `type: vector` signal: as many `f64` as [`pa_graph_engine::limits::MAX_BLOCK_BYTES`] hold.
const MAX_WIDTH: usize = pa_graph_engine::limits::MAX_BLOCK_BYTES / 8;

/// The port type named by the parameters `type` (`ty`) and `width`, following
/// the rule of this module. Errors name `type` or `width`.
pub fn signal_type(ty: &str, width: Option<usize>, family: Family) -> Result<PortType, ParamError> {
    let fixed = match (ty, family) {
        ("f64", _) => Some(PortType::F64),
        ("vec3", _) => Some(PortType::Vec3),
        ("vec6", _) => Some(PortType::Vec6),
        ("vector", _) => None,
        ("bool", Family::Any) => Some(PortType::Bool),
        ("quat", Family::Any) => Some(PortType::Quat),
        ("mat3", Family::Any) => Some(PortType::Mat3),
        _ => return Err(ParamError::new("type", format!("must be {}, got `{ty}`", family.names()))),
    };
    match (fixed, width) {
        (None, Some(n)) if n > MAX_WIDTH => Err(ParamError::new(
            "width",
            format!(
                "must be at most {MAX_WIDTH}, got {n}: {n} values of 8 bytes are more than the {} bytes (256 MiB) \
                 a block may preallocate (limits::MAX_BLOCK_BYTES)",
                pa_graph_engine::limits::MAX_BLOCK_BYTES
            ),
        )),
        (None, Some(n)) if n >= 1 => Ok(PortType::Vector(n)),
        (None, Some(n)) => Err(ParamError::new("width", format!("must be at least 1, got {n}"))),
        (None, None) => Err(ParamError::new("width", "is required with `type: vector` (number of elements)")),
        (Some(t), None) => Ok(t),
        (Some(t), Some(n)) if n == t.width() => Ok(t),
        (Some(t), Some(n)) => Err(ParamError::new(
            "width",
            format!(
                "is {n} but `type: {t}` has {} element(s); for a {n}-element vector write `type: vector, width: {n}`",
                t.width()
            ),
        )),
    }
}

/// Checks that `v` is a valid value of type `ty`: finite numbers, booleans
/// `0`/`1`, unit quaternions (norm within 1e-6 of 1). Errors name `param`.
pub fn check_value(param: &str, ty: PortType, v: &[f64]) -> Result<(), ParamError> {
    if v.len() != ty.width() {
        return Err(ParamError::new(param, format!("needs {} value(s) for `{ty}`, got {}", ty.width(), v.len())));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(ParamError::new(param, format!("must hold finite numbers, got {x}")));
    }
    match ty {
        PortType::Bool if v[0] != 0.0 && v[0] != 1.0 => {
            Err(ParamError::new(param, format!("a `bool` is 0 or 1, got {}", v[0])))
        }
        PortType::Quat => {
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (n - 1.0).abs() <= 1e-6 {
                Ok(())
            } else {
                Err(ParamError::new(param, format!("a `quat` [x, y, z, w] must have norm 1, got {n}")))
            }
        }
        _ => Ok(()),
    }
}

/// A real parameter applied element-wise: one number for every element, or
/// one number per element.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ScalarOrList {
    /// The same value for every element.
    Scalar(f64),
    /// One value per element, in storage order.
    List(Vec<f64>),
}

impl ScalarOrList {
    /// The value for each of `width` elements. Errors (naming `param`) if a
    /// list does not have exactly `width` entries or a value is NaN. Infinite
    /// values pass (bounds may be `.inf`); use [`ScalarOrList::finite`] where
    /// they make no sense.
    pub fn expand(&self, param: &str, width: usize) -> Result<Vec<f64>, ParamError> {
        let v = match self {
            ScalarOrList::Scalar(x) => vec![*x; width],
            ScalarOrList::List(l) if l.len() == width => l.clone(),
            ScalarOrList::List(l) => {
                return Err(ParamError::new(
                    param,
                    format!("must be one number or a list of {width} (the signal's width), got a list of {}", l.len()),
                ))
            }
        };
        match v.iter().find(|x| x.is_nan()) {
            Some(_) => Err(ParamError::new(param, "must not be NaN")),
            None => Ok(v),
        }
    }

    /// Like [`ScalarOrList::expand`], but every value must also be finite.
    pub fn finite(&self, param: &str, width: usize) -> Result<Vec<f64>, ParamError> {
        let v = self.expand(param, width)?;
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(ParamError::new(param, format!("must hold finite numbers, got {x}"))),
            None => Ok(v),
        }
    }

    /// Like [`ScalarOrList::finite`], but every value must also be > 0.
    pub fn positive(&self, param: &str, width: usize) -> Result<Vec<f64>, ParamError> {
        let v = self.finite(param, width)?;
        match v.iter().find(|x| **x <= 0.0) {
            Some(x) => Err(ParamError::new(param, format!("must be > 0, got {x}"))),
            None => Ok(v),
        }
    }
}

impl From<f64> for ScalarOrList {
    fn from(x: f64) -> Self {
        ScalarOrList::Scalar(x)
    }
}

impl From<Vec<f64>> for ScalarOrList {
    fn from(v: Vec<f64>) -> Self {
        ScalarOrList::List(v)
    }
}

/// The initial value of a state of type `ty`: the type's own initial value
/// (zero, identity quaternion or matrix) when `v` is `None`, else `v` expanded
/// to the width and checked with [`check_value`]. Errors name `param`.
pub fn initial_value(param: &str, ty: PortType, v: Option<&ScalarOrList>) -> Result<Vec<f64>, ParamError> {
    let x = match v {
        Some(v) => v.expand(param, ty.width())?,
        None => {
            let mut x = vec![0.0; ty.width()];
            ty.fill_initial(&mut x);
            x
        }
    };
    check_value(param, ty, &x)?;
    Ok(x)
}

#[cfg(test)]
pub(crate) mod testing {
    //! Helpers shared by the math blocks' tests.
    use pa_graph_engine::{BlockKind, BuildCtx, ParamError};

    /// The build context of a test at tick period `dt`.
    pub fn ctx(dt: f64) -> BuildCtx {
        BuildCtx::new(dt, ".")
    }

    /// The parameter blamed by building `B` from `p` (panics if it builds).
    pub fn blamed<B: BlockKind>(p: B::Params) -> String {
        match B::build(p, &ctx(0.001)) {
            Ok(_) => panic!("{} built from invalid parameters", B::KIND),
            Err(ParamError { param, message }) => param.unwrap_or_else(|| format!("(general: {message})")),
        }
    }

    /// Parameters of `B` from YAML (panics on a syntax or field error).
    pub fn yaml<B: BlockKind>(s: &str) -> B::Params {
        match serde_yaml::from_str(s) {
            Ok(p) => p,
            Err(e) => panic!("{}: {e}", B::KIND),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_map_to_types() {
        assert_eq!(signal_type("f64", None, Family::Real), Ok(PortType::F64));
        assert_eq!(signal_type("vec3", None, Family::Real), Ok(PortType::Vec3));
        assert_eq!(signal_type("vec3", Some(3), Family::Real), Ok(PortType::Vec3));
        assert_eq!(signal_type("vec6", None, Family::Real), Ok(PortType::Vec6));
        assert_eq!(signal_type("vector", Some(7), Family::Real), Ok(PortType::Vector(7)));
        assert_eq!(signal_type("vector", Some(1), Family::Real), Ok(PortType::Vector(1)));
        assert_eq!(signal_type("quat", None, Family::Any), Ok(PortType::Quat));
        assert_eq!(signal_type("mat3", Some(9), Family::Any), Ok(PortType::Mat3));
        assert_eq!(signal_type("bool", None, Family::Any), Ok(PortType::Bool));
    }

    #[test]
    fn bad_names_and_widths_are_blamed() {
        let blame = |ty: &str, w: Option<usize>, f: Family| signal_type(ty, w, f).unwrap_err().param.unwrap();
        assert_eq!(blame("quat", None, Family::Real), "type");
        assert_eq!(blame("vector[7]", None, Family::Any), "type");
        assert_eq!(blame("vector", None, Family::Real), "width");
        assert_eq!(blame("vector", Some(0), Family::Real), "width");
        assert_eq!(blame("f64", Some(7), Family::Real), "width");
        assert_eq!(blame("vec3", Some(4), Family::Real), "width");
        let e = signal_type("f64", Some(7), Family::Real).unwrap_err();
        assert!(e.message.contains("type: vector, width: 7"), "{e}");
    }

    #[test]
    fn scalar_or_list_expands_or_is_blamed() {
        assert_eq!(ScalarOrList::Scalar(2.0).expand("k", 3), Ok(vec![2.0; 3]));
        assert_eq!(ScalarOrList::List(vec![1.0, 2.0]).expand("k", 2), Ok(vec![1.0, 2.0]));
        assert_eq!(ScalarOrList::List(vec![1.0, 2.0]).expand("k", 3).unwrap_err().param.as_deref(), Some("k"));
        assert!(ScalarOrList::Scalar(f64::NAN).expand("k", 1).is_err());
        assert!(ScalarOrList::Scalar(f64::INFINITY).expand("k", 1).is_ok());
        assert!(ScalarOrList::Scalar(f64::INFINITY).finite("k", 1).is_err());
        assert!(ScalarOrList::Scalar(0.0).positive("tau", 1).is_err());
        let p: ScalarOrList = serde_yaml::from_str("3").unwrap();
        assert_eq!(p, ScalarOrList::Scalar(3.0));
        let p: ScalarOrList = serde_yaml::from_str("[1, -.inf]").unwrap();
        assert_eq!(p, ScalarOrList::List(vec![1.0, f64::NEG_INFINITY]));
    }

    #[test]
    fn values_are_checked_against_their_type() {
        assert!(check_value("v", PortType::Quat, &[0.0, 0.0, 0.0, 1.0]).is_ok());
        assert!(check_value("v", PortType::Quat, &[0.0, 0.0, 0.0, 2.0]).is_err());
        assert!(check_value("v", PortType::Bool, &[0.5]).is_err());
        assert!(check_value("v", PortType::Vec3, &[0.0, f64::INFINITY, 0.0]).is_err());
        assert_eq!(initial_value("x0", PortType::Mat3, None).unwrap(), [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(initial_value("x0", PortType::Vec3, Some(&2.0.into())).unwrap(), [2.0; 3]);
    }
}

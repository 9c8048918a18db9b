//! Block parameters: typed structs deserialized from a diagram, with docs.
//!
//! Declare them with the [`params!`](crate::params!) macro, which derives
//! serde (unknown fields rejected), `Default` from the declared defaults, and
//! the documentation that `pa-graph blocks` prints.

use serde::de::DeserializeOwned;
use std::fmt;

/// Documentation of one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamDoc {
    /// Field name as written in the diagram.
    pub name: &'static str,
    /// Rust type, e.g. `f64`, `[f64; 3]`.
    pub ty: &'static str,
    /// Default value, as YAML.
    pub default: String,
    /// Unit, e.g. `"m"`, `"1"`.
    pub unit: &'static str,
    /// Description: the first paragraph of the field's doc comment, on one line.
    pub doc: String,
    /// The rest of the field's doc comment, after its first empty line, with its line breaks
    /// and indentation (e.g. the grammar of a structured parameter); empty if none.
    /// `pa-graph blocks` prints it after the parameters.
    pub details: String,
}

/// A doc comment's lines (as `///` gives them, with their leading space) split into its first
/// paragraph, on one line, and the rest with its line breaks ([`ParamDoc::doc`],
/// [`ParamDoc::details`]). Code fences (lines starting with three backticks, for rustdoc:
/// a grammar in a ```` ```text ```` block) are left out.
pub fn split_doc(lines: &[&str]) -> (String, String) {
    let lines: Vec<&str> =
        lines.iter().map(|l| l.strip_prefix(' ').unwrap_or(l)).filter(|l| !l.starts_with("```")).collect();
    let first = lines.iter().position(|l| l.trim().is_empty()).unwrap_or(lines.len());
    let doc = lines[..first].iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ");
    let rest = lines[first..].join("\n");
    (doc, rest.trim_matches('\n').to_string())
}

/// A parameter struct.
pub trait Params: DeserializeOwned + serde::Serialize + Default + Clone + fmt::Debug + Send + 'static {
    /// Documentation of every field, in declaration order.
    fn docs() -> Vec<ParamDoc>;
}

/// A parameter that failed validation.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The offending parameter, if one is to blame.
    pub param: Option<String>,
    /// What is wrong and how to fix it.
    pub message: String,
}

impl ParamError {
    /// An error blamed on parameter `param`.
    pub fn new(param: &str, message: impl Into<String>) -> Self {
        Self { param: Some(param.to_string()), message: message.into() }
    }

    /// An error not tied to one parameter.
    pub fn general(message: impl Into<String>) -> Self {
        Self { param: None, message: message.into() }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.param {
            Some(p) => write!(f, "parameter `{p}`: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

/// Validation helpers returning [`ParamError`] naming the parameter.
pub mod check {
    use super::ParamError;

    /// `v` must be finite.
    pub fn finite(name: &str, v: f64) -> Result<f64, ParamError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ParamError::new(name, format!("must be a finite number, got {v}")))
        }
    }

    /// Every element of `v` must be finite.
    pub fn all_finite(name: &str, v: &[f64]) -> Result<(), ParamError> {
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(ParamError::new(name, format!("must hold finite numbers, got {x}"))),
            None => Ok(()),
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(name: &str, v: f64) -> Result<f64, ParamError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(ParamError::new(name, format!("must be a finite number > 0, got {v}")))
        }
    }

    /// `v` must be finite and >= 0.
    pub fn non_negative(name: &str, v: f64) -> Result<f64, ParamError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(ParamError::new(name, format!("must be a finite number >= 0, got {v}")))
        }
    }

    /// `v` must lie in `[lo, hi]`.
    pub fn in_range(name: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ParamError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(ParamError::new(name, format!("must lie in [{lo}, {hi}], got {v}")))
        }
    }

    /// `count` items of `each` bytes that a block preallocates for its parameter `name` (a
    /// window, ports, a signal's width) must fit in
    /// [`MAX_BLOCK_BYTES`](crate::limits::MAX_BLOCK_BYTES); the message names the limit's value.
    /// `count` is a float so that a huge request (1e12 points) is refused, not wrapped.
    pub fn block_bytes(name: &str, count: f64, each: usize, what: &str) -> Result<usize, ParamError> {
        use crate::limits::MAX_BLOCK_BYTES;
        let bytes = count * each as f64;
        if count.is_finite() && count >= 0.0 && bytes <= MAX_BLOCK_BYTES as f64 {
            return Ok(count as usize);
        }
        Err(ParamError::new(
            name,
            format!(
                "asks for {count:e} {what} of {each} bytes ({bytes:e} bytes), more than the {MAX_BLOCK_BYTES} bytes \
                 (256 MiB) a block may preallocate (limits::MAX_BLOCK_BYTES): at most {} {what}",
                MAX_BLOCK_BYTES / each
            ),
        ))
    }

    /// `n` must be <= `max`, a limit of [`crate::limits`] (named in the message).
    pub fn at_most(name: &str, n: usize, max: usize, limit: &str) -> Result<usize, ParamError> {
        if n <= max {
            Ok(n)
        } else {
            Err(ParamError::new(name, format!("must be at most {max} ({limit}), got {n}")))
        }
    }

    /// A longest integration sub-step `max_step` (s) must be positive and give at most
    /// [`MAX_SUBSTEPS`](crate::limits::MAX_SUBSTEPS) sub-steps per tick of `dt` (s).
    pub fn max_step(name: &str, max_step: f64, dt: f64) -> Result<f64, ParamError> {
        use crate::limits::MAX_SUBSTEPS;
        positive(name, max_step)?;
        let n = (dt / max_step).ceil();
        if n <= MAX_SUBSTEPS as f64 {
            Ok(max_step)
        } else {
            Err(ParamError::new(
                name,
                format!(
                    "{max_step:?} s gives {n:e} sub-steps per tick of {dt:?} s, more than the limit of {MAX_SUBSTEPS} \
                     (limits::MAX_SUBSTEPS); use at least {:?} s",
                    dt / MAX_SUBSTEPS as f64
                ),
            ))
        }
    }

    /// `n` must be >= `min`.
    pub fn at_least(name: &str, n: usize, min: usize) -> Result<usize, ParamError> {
        if n >= min {
            Ok(n)
        } else {
            Err(ParamError::new(name, format!("must be at least {min}, got {n}")))
        }
    }
}

/// Declares a parameter struct with defaults, units and docs.
///
/// ```
/// pa_graph_engine::params! {
///     /// Parameters of a gain.
///     pub struct GainParams {
///         /// Multiplier applied to the input.
///         k: f64 = 1.0, "1";
///     }
/// }
/// let p: GainParams = serde_yaml::from_str("k: 2.5").unwrap();
/// assert_eq!(p.k, 2.5);
/// assert!(serde_yaml::from_str::<GainParams>("kk: 2.5").is_err());
/// ```
#[macro_export]
macro_rules! params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:expr])*
                $field:ident : $ty:ty = $default:expr , $unit:literal ;
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, $crate::serde::Deserialize, $crate::serde::Serialize)]
        #[serde(crate = "pa_graph_engine::serde", default, deny_unknown_fields)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::params::Params for $name {
            fn docs() -> Vec<$crate::params::ParamDoc> {
                let d = Self::default();
                let _ = &d;
                vec![$({
                    let (doc, details) = $crate::params::split_doc(&[$($doc),*]);
                    $crate::params::ParamDoc {
                        name: stringify!($field).trim_start_matches("r#"),
                        ty: stringify!($ty),
                        // JSON is YAML's flow style: `[0.0,0.0,-1.0]` reads on one line.
                        default: $crate::serde_json::to_string(&d.$field).unwrap_or_default(),
                        unit: $unit,
                        doc,
                        details,
                    }
                },)*]
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Params;

    crate::params! {
        /// Test params.
        pub struct P {
            /// Gain.
            k: f64 = 2.0, "1";
            /// A vector,
            /// over two lines.
            ///
            /// ```text
            /// Details:
            ///     kept as written
            /// ```
            v: [f64; 3] = [1.0, 2.0, 3.0], "m";
        }
    }

    #[test]
    fn defaults_and_docs() {
        let p: P = serde_yaml::from_str("k: 3").unwrap();
        assert_eq!(p, P { k: 3.0, v: [1.0, 2.0, 3.0] });
        let d = P::docs();
        assert_eq!(d[0].name, "k");
        assert_eq!(d[0].default, "2.0");
        assert_eq!(d[1].default, "[1.0,2.0,3.0]");
        assert_eq!(d[1].ty, "[f64; 3]");
        assert_eq!(d[0].doc, "Gain.");
        assert_eq!(d[0].details, "");
        assert_eq!(d[1].doc, "A vector, over two lines.");
        assert_eq!(d[1].details, "Details:\n    kept as written");
    }

    #[test]
    fn unknown_field_is_rejected_with_valid_names() {
        let e = serde_yaml::from_str::<P>("kk: 3").unwrap_err().to_string();
        assert!(e.contains("unknown field `kk`"), "{e}");
        assert!(e.contains("`k`"), "{e}");
    }
}

//! Plain-language names of parameter and port types, for errors, `pa-graph
//! blocks` and the schema: "a number or a list of numbers", not `ScalarOrList`.

use crate::port::PortType;

/// The plain name of a parameter's Rust type as written in [`params!`](crate::params!).
pub fn param_type(rust: &str) -> String {
    let t = rust.replace(' ', "");
    if let Some(inner) = t.strip_prefix("Option<").and_then(|s| s.strip_suffix('>')) {
        return format!("{} (or null: unset)", param_type(inner));
    }
    if let Some(inner) = t.strip_prefix("Vec<").and_then(|s| s.strip_suffix('>')) {
        return match inner {
            "f64" => "a list of numbers".into(),
            "ScheduleEntry" => "a list of changes ({at, ...} or {from, to, ...} with axis and angle_deg, translate, \
                 stiffness, damping, friction or v_eps)"
                .into(),
            other => format!("a list of {}", strip_article(&param_type(other))),
        };
    }
    if let Some(rest) = t.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
        if let Some((elem, n)) = rest.split_once(';') {
            return format!("a list of {n} {}", plural(&strip_article(&param_type(elem))));
        }
    }
    match t.as_str() {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" => "a whole number >= 0".into(),
        "i64" | "i32" => "a whole number".into(),
        "bool" => "true or false".into(),
        "String" => "text".into(),
        "ScalarOrList" => "a number or a list of numbers".into(),
        "ConstantValue" => "a number, true/false, a list of numbers or a list of rows".into(),
        "Script" => "an operator script (a list of steps)".into(),
        other => other.to_string(),
    }
}

fn strip_article(s: &str) -> String {
    s.strip_prefix("a ").or_else(|| s.strip_prefix("an ")).unwrap_or(s).to_string()
}

fn plural(s: &str) -> String {
    match s {
        "number" => "numbers".into(),
        "whole number >= 0" => "whole numbers >= 0".into(),
        other => other.to_string(),
    }
}

/// The plain name of a port type: `vec3` is "a 3-vector".
pub fn port_type(ty: PortType) -> String {
    match ty {
        PortType::F64 => "a number".into(),
        PortType::Bool => "a boolean (0 or 1)".into(),
        PortType::Vec3 => "a 3-vector".into(),
        PortType::Vec6 => "a 6-vector".into(),
        PortType::Quat => "a unit quaternion [x, y, z, w]".into(),
        PortType::Mat3 => "a 3x3 matrix".into(),
        PortType::Vector(n) => format!("a vector of {n}"),
        PortType::Matrix(r, c) => format!("a {r}x{c} matrix"),
    }
}

/// A serde message about a parameter of type `rust` in plain words: serde's
/// "data did not match any variant of untagged enum ScalarOrList" or
/// "invalid type: string \"x\", expected f64" becomes "must be a number ...,
/// got `x`". Other messages are returned unchanged.
pub fn serde_message(message: &str, rust: &str, value: Option<&serde_yaml::Value>) -> String {
    let serde_internal = message.contains("did not match any variant")
        || message.starts_with("invalid type")
        || message.starts_with("invalid length")
        || message.starts_with("invalid value");
    if !serde_internal {
        return message.to_string();
    }
    let got = match value {
        Some(v) => {
            let s = serde_yaml::to_string(v).unwrap_or_default();
            let s = s.trim();
            let s = if s.chars().count() > 60 {
                format!("{}...", s.chars().take(60).collect::<String>())
            } else {
                s.to_string()
            };
            format!(", got `{}`", s.replace('\n', " "))
        }
        None => String::new(),
    };
    format!("must be {}{got}", param_type(rust))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_types_read_as_words() {
        assert_eq!(param_type("ScalarOrList"), "a number or a list of numbers");
        assert_eq!(param_type("[f64; 3]"), "a list of 3 numbers");
        assert_eq!(param_type("Option<usize>"), "a whole number >= 0 (or null: unset)");
        assert_eq!(param_type("Vec<f64>"), "a list of numbers");
        assert_eq!(port_type(PortType::Vector(7)), "a vector of 7");
    }

    #[test]
    fn serde_internals_are_rewritten() {
        let v = serde_yaml::Value::from("fast");
        let m = serde_message("data did not match any variant of untagged enum ScalarOrList", "ScalarOrList", Some(&v));
        assert_eq!(m, "must be a number or a list of numbers, got `fast`");
        assert_eq!(serde_message("must be > 0", "f64", None), "must be > 0");
    }
}

//! The JSON side of the recording contract: one `jsonschema` schema per port type, and messages
//! that are exactly `{"value":V}`, V a number, a boolean or an array of numbers.
//!
//! Numbers use Rust's shortest round-trip formatting (`{:?}` of `f64`: `0.1`, `1e-7`, `-0.0`),
//! so parsing a message gives back the recorded `f64` bit for bit. The digits come from `ryu`
//! (the same shortest, closest digits, several times faster than `core::fmt`), laid out byte for
//! byte as `{:?}` lays them out ([`push_number`]).

use crate::port::PortType;

/// How a port type's value is written in JSON.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Shape {
    /// A JSON number (`f64` ports).
    Number,
    /// A JSON boolean (`bool` ports; any non-zero slot is `true`).
    Bool,
    /// A JSON array of this many numbers (every other port type).
    Array(usize),
}

impl Shape {
    /// The shape of a port type's values.
    pub(crate) fn of(ty: PortType) -> Self {
        match ty {
            PortType::F64 => Shape::Number,
            PortType::Bool => Shape::Bool,
            other => Shape::Array(other.width()),
        }
    }
}

/// Schema name of a port type: `pa_graph.f64`, `pa_graph.vec3`, `pa_graph.vector7`,
/// `pa_graph.matrix6x7`...
pub(crate) fn schema_name(ty: PortType) -> String {
    let base = match ty {
        PortType::Vector(n) => format!("vector{n}"),
        PortType::Matrix(r, c) => format!("matrix{r}x{c}"),
        other => other.to_string(),
    };
    format!("pa_graph.{base}")
}

/// What a value of the type means, for the schema's description.
fn layout(ty: PortType) -> String {
    match ty {
        PortType::F64 => "a real number".into(),
        PortType::Bool => "a boolean".into(),
        PortType::Vec3 => "a 3-vector [x, y, z]".into(),
        PortType::Vec6 => "a 6-vector (twist or wrench)".into(),
        PortType::Quat => "a unit quaternion [x, y, z, w]".into(),
        PortType::Mat3 => "a 3x3 matrix, column-major".into(),
        PortType::Vector(n) => format!("a vector of {n} numbers"),
        PortType::Matrix(r, c) => format!("a {r}x{c} matrix, column-major"),
    }
}

/// The `jsonschema` (draft 2020-12) of messages of a port type.
pub(crate) fn schema(ty: PortType) -> String {
    let value = match Shape::of(ty) {
        Shape::Number => r#"{"type":"number"}"#.to_string(),
        Shape::Bool => r#"{"type":"boolean"}"#.to_string(),
        Shape::Array(n) => format!(r#"{{"type":"array","items":{{"type":"number"}},"minItems":{n},"maxItems":{n}}}"#),
    };
    format!(
        concat!(
            r#"{{"$schema":"https://json-schema.org/draft/2020-12/schema","#,
            r#""title":"{name}","description":"pa-graph port of type {ty}: {layout}","#,
            r#""type":"object","properties":{{"value":{value}}},"#,
            r#""required":["value"],"additionalProperties":false}}"#
        ),
        name = schema_name(ty),
        ty = ty,
        layout = layout(ty),
        value = value,
    )
}

/// Writes `{"value":V}` for `values` (the port's `ty.width()` slots) into `out`, which is
/// cleared first. Returns false if a value was NaN or infinite (written as `null`).
pub(crate) fn write_message(out: &mut String, ty: PortType, values: &[f64]) -> bool {
    out.clear();
    out.push_str(r#"{"value":"#);
    let mut finite = true;
    let mut number = |out: &mut String, v: f64| {
        if v.is_finite() {
            push_number(out, v);
        } else {
            finite = false;
            out.push_str("null");
        }
    };
    match Shape::of(ty) {
        Shape::Number => number(out, values[0]),
        Shape::Bool => out.push_str(if values[0] != 0.0 { "true" } else { "false" }),
        Shape::Array(_) => {
            out.push('[');
            for (i, &v) in values.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                number(out, v);
            }
            out.push(']');
        }
    }
    out.push('}');
    finite
}

/// Appends the finite `v` exactly as `format!("{v:?}")` writes it: decimal (`0.0001`, `100.0`)
/// for `1e-4 <= |v| < 1e16` and zero, otherwise exponential (`1e-5`, `1.5e16`, `5e-324`). `ryu`
/// writes the same digits but switches to exponential notation at other magnitudes (below
/// `1e-6`, from `1e21`); in between, its decimal text is rewritten here.
///
/// The one case where the digits themselves may differ is a tie: `v` exactly halfway between
/// two shortest candidates (`1500000000000000.25`: `ryu` writes `.2`, `core` `.3`). Its exact
/// decimal expansion then has at most 18 significant digits, which needs a short binary fraction
/// (1 to 27 bits after the point) or `|v| >= 2^53`; those values ([`may_tie`]) go through
/// `core::fmt` itself.
pub(crate) fn push_number(out: &mut String, v: f64) {
    if may_tie(v) {
        use std::fmt::Write;
        // Writing to a String cannot fail.
        let _ = write!(out, "{v:?}");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(v);
    let a = v.abs();
    let exponential = a != 0.0 && !(1e-4..1e16).contains(&a);
    if !exponential || s.as_bytes().contains(&b'e') {
        out.push_str(s);
    } else {
        push_exponential(out, s);
    }
}

/// True if the finite `v` could be halfway between two shortest decimal candidates: its exact
/// value has 1 to 27 binary digits after the point, or `|v| >= 2^53` (see [`push_number`]).
fn may_tie(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1 << 52) - 1);
    let (m, e) = if biased == 0 { (fraction, -1074) } else { (fraction | (1 << 52), biased - 1075) };
    if m == 0 {
        return false;
    }
    let point = -(e + i64::from(m.trailing_zeros())); // binary digits after the point
    (1..=27).contains(&point) || v.abs() >= 9_007_199_254_740_992.0
}

/// Appends the decimal number `s` (`-0.0000123`, `12345678901234567000.0`) in exponential
/// notation as `{:?}` writes it (`-1.23e-5`, `1.2345678901234567e19`).
fn push_exponential(out: &mut String, s: &str) {
    let (negative, s) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s),
    };
    let point = s.find('.').unwrap_or(s.len());
    let digits = s.bytes().filter(|b| b.is_ascii_digit());
    let leading = digits.clone().take_while(|&b| b == b'0').count();
    let mut significant = [0u8; 40];
    let mut n = 0;
    for b in digits.skip(leading) {
        if n < significant.len() {
            significant[n] = b;
            n += 1;
        }
    }
    while n > 1 && significant[n - 1] == b'0' {
        n -= 1;
    }
    let exponent = point as i64 - leading as i64 - 1;
    if negative {
        out.push('-');
    }
    out.push(char::from(significant[0]));
    if n > 1 {
        out.push('.');
        // ASCII digits: valid UTF-8.
        out.push_str(std::str::from_utf8(&significant[1..n]).unwrap_or_default());
    }
    out.push('e');
    let mut itoa = itoa_buffer(exponent);
    out.push_str(itoa.as_str());
}

/// `i64` as decimal text without `core::fmt`.
struct Decimal {
    bytes: [u8; 24],
    start: usize,
}

impl Decimal {
    fn as_str(&mut self) -> &str {
        std::str::from_utf8(&self.bytes[self.start..]).unwrap_or_default()
    }
}

fn itoa_buffer(v: i64) -> Decimal {
    let mut d = Decimal { bytes: [0; 24], start: 24 };
    let mut m = v.unsigned_abs();
    loop {
        d.start -= 1;
        d.bytes[d.start] = b'0' + (m % 10) as u8;
        m /= 10;
        if m == 0 {
            break;
        }
    }
    if v < 0 {
        d.start -= 1;
        d.bytes[d.start] = b'-';
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ours(v: f64) -> String {
        let mut s = String::new();
        push_number(&mut s, v);
        s
    }

    #[test]
    fn numbers_are_byte_for_byte_rusts_debug_text() {
        let mut specials = vec![0.0, -0.0, 5e-324, -5e-324, f64::MIN_POSITIVE, f64::MAX, -f64::MAX, 0.1 + 0.2];
        for e in -330..=310 {
            let p = 10f64.powi(e);
            for v in [p, 1.5 * p, 9.999999999999999 * p, 1.2345678901234567 * p, 7.0 * p] {
                for w in [v, f64::from_bits(v.to_bits() + 1), f64::from_bits(v.to_bits().saturating_sub(1))] {
                    specials.extend([w, -w]);
                }
            }
        }
        for b in [1e-4, 1e16, 1e-6, 1e21] {
            let mut x = b;
            for _ in 0..200 {
                specials.extend([x, -x]);
                x = f64::from_bits(x.to_bits() - 1);
            }
        }
        // A reproducible stream of bit patterns (SplitMix64) and of values in the magnitudes
        // where the two layouts differ.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        for _ in 0..1_000_000 {
            let bits = next();
            specials.push(f64::from_bits(bits));
            let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
            specials.push(10f64.powf(-7.0 + 4.0 * unit));
            specials.push(-10f64.powf(15.0 + 7.0 * unit));
            specials.push((unit - 0.5) * 20.0);
            // short binary fractions: the ties
            specials.push(((bits >> 20) as f64) / 4.0);
        }
        for v in specials.into_iter().filter(|v| v.is_finite()) {
            assert_eq!(ours(v), format!("{v:?}"), "bits {:#x}", v.to_bits());
        }
    }

    fn msg(ty: PortType, values: &[f64]) -> (String, bool) {
        let mut s = String::from("stale");
        let ok = write_message(&mut s, ty, values);
        (s, ok)
    }

    #[test]
    fn messages_have_the_contract_shape() {
        assert_eq!(msg(PortType::F64, &[0.1]), (r#"{"value":0.1}"#.into(), true));
        assert_eq!(msg(PortType::F64, &[-0.0]), (r#"{"value":-0.0}"#.into(), true));
        assert_eq!(msg(PortType::F64, &[1e-7]), (r#"{"value":1e-7}"#.into(), true));
        assert_eq!(msg(PortType::Bool, &[1.0]), (r#"{"value":true}"#.into(), true));
        assert_eq!(msg(PortType::Bool, &[0.0]), (r#"{"value":false}"#.into(), true));
        assert_eq!(msg(PortType::Quat, &[0.0, 0.0, 0.0, 1.0]), (r#"{"value":[0.0,0.0,0.0,1.0]}"#.into(), true));
        assert_eq!(msg(PortType::Vector(0), &[]), (r#"{"value":[]}"#.into(), true));
        assert_eq!(msg(PortType::Vec3, &[1.0, f64::NAN, 2.0]), (r#"{"value":[1.0,null,2.0]}"#.into(), false));
    }

    #[test]
    fn every_number_parses_back_bit_for_bit() {
        let tricky = [0.1 + 0.2, -0.0, 5e-324, f64::MIN_POSITIVE, f64::MAX, -f64::MAX, 1e16, 1e21, 123456789.125];
        let mut s = String::new();
        for v in tricky {
            assert!(write_message(&mut s, PortType::F64, &[v]));
            let parsed: serde_json::Value = serde_json::from_str(&s).unwrap();
            let back = parsed["value"].as_f64().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{s}");
        }
    }

    #[test]
    fn schemas_are_json_and_describe_the_value() {
        for (ty, kind) in [
            (PortType::F64, "number"),
            (PortType::Bool, "boolean"),
            (PortType::Matrix(6, 7), "array"),
            (PortType::Vector(7), "array"),
        ] {
            let s: serde_json::Value = serde_json::from_str(&schema(ty)).unwrap();
            assert_eq!(s["properties"]["value"]["type"], kind);
            assert_eq!(s["required"][0], "value");
            assert!(s["description"].as_str().unwrap().contains(&ty.to_string()));
            if kind == "array" {
                assert_eq!(s["properties"]["value"]["minItems"], ty.width());
                assert_eq!(s["properties"]["value"]["maxItems"], ty.width());
            }
        }
        assert_eq!(schema_name(PortType::Matrix(6, 7)), "pa_graph.matrix6x7");
        assert_eq!(schema_name(PortType::Quat), "pa_graph.quat");
    }
}

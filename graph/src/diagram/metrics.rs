//! The `metrics:` and `checks:` sections of a diagram (or of criteria added
//! from outside it, [`super::Criteria`]): YAML to compiled [`Metric`]s, every
//! problem located at the file, line and column, inside the expression.
//!
//! ```yaml
//! metrics:
//!   t_kappa_99: {first_time: "kappa.kappa >= 0.99"}
//!   force_err:  {rms: "dot(rotation.F_d + ft.F_c, surface.normal)", when: "normal.contact", unit: N}
//!   takeover:   {time_between: {from: "operator.phase == 1", to: "kappa.kappa >= 0.99"}, occurrence: 2}
//!   err_late:   {max: "angle_deg(normal.n_c, surface.normal)", after: 60.0, before: 80.0}
//! checks:
//!   - {metric: force_err, max: 1.0}
//! ```

use super::build::Source;
use super::error::{suggest, DiagramError, ErrorKind};
use super::marks::Pos;
use super::BlockInstance;
use crate::metrics::expr::{self, ExprError, ExprErrorClass};
use crate::metrics::{Bound, Metric, MetricParts, Metrics, Program, Reducer, Window};
use serde_yaml::{Mapping, Value};

const OPTION_KEYS: [&str; 5] = ["when", "after", "before", "occurrence", "unit"];

fn join(prefix: &str, leaf: &str) -> String {
    if prefix.is_empty() {
        leaf.to_string()
    } else {
        format!("{prefix}/{leaf}")
    }
}

fn key_str(k: &Value) -> String {
    match k {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other).unwrap_or_default().trim().to_string(),
    }
}

/// Reads the `metrics:` and `checks:` of mapping `map` (at marks path `prefix`) into `into`.
pub(super) fn read(
    src: &Source,
    map: &Mapping,
    prefix: &str,
    blocks: &[BlockInstance],
    into: &mut Metrics,
) -> Result<(), DiagramError> {
    if let Some(section) = map.get("metrics") {
        let path = join(prefix, "metrics");
        let Some(metrics) = section.as_mapping() else {
            return Err(bad(src, &path, "`metrics` must map metric names to `{reducer: expression, ...}`")
                .help("metrics:\n    force_err: {rms: \"ft.F_c[2] + 10\", when: \"normal.contact\"}"));
        };
        for (k, spec) in metrics {
            let name = key_str(k);
            into.add(metric(src, &join(&path, &name), &name, spec, blocks)?);
        }
    }
    if let Some(section) = map.get("checks") {
        let path = join(prefix, "checks");
        let Some(list) = section.as_sequence() else {
            return Err(bad(src, &path, "`checks` must be a list of `{metric: name, min: x, max: y}`"));
        };
        for (i, item) in list.iter().enumerate() {
            check(src, &join(&path, &i.to_string()), item, into)?;
        }
    }
    Ok(())
}

fn bad(src: &Source, path: &str, msg: impl Into<String>) -> DiagramError {
    src.err_value(ErrorKind::BadMetric, path, msg)
}

fn metric(
    src: &Source,
    path: &str,
    name: &str,
    spec: &Value,
    blocks: &[BlockInstance],
) -> Result<Metric, DiagramError> {
    if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(src.err(
            ErrorKind::BadMetric,
            path,
            format!("metric name `{name}` must be letters, digits and `_`"),
        ));
    }
    let reducers = || Reducer::ALL.iter().map(|r| r.0);
    let Some(map) = spec.as_mapping() else {
        return Err(bad(src, path, format!("metric `{name}` must be a mapping `{{reducer: expression}}`")).help(
            format!("e.g. `{name}: {{rms: \"block.port\"}}`; reducers: {}", reducers().collect::<Vec<_>>().join(", ")),
        ));
    };
    let mut reducer = None;
    for k in map.keys() {
        let k = key_str(k);
        if let Some(r) = Reducer::ALL.iter().find(|r| r.0 == k) {
            if let Some((first, _)) = reducer {
                return Err(src
                    .err(
                        ErrorKind::BadMetric,
                        &format!("{path}/{k}"),
                        format!("metric `{name}` has two reducers, `{first}` and `{k}`"),
                    )
                    .help("declare one metric per reducer"));
            }
            reducer = Some((r.0, r.1));
        } else if !OPTION_KEYS.contains(&k.as_str()) {
            return Err(src
                .err(ErrorKind::BadMetric, &format!("{path}/{k}"), format!("unknown key `{k}` in metric `{name}`"))
                .help(suggest("keys", &k, reducers().chain(OPTION_KEYS))));
        }
    }
    let Some((key, reducer)) = reducer else {
        return Err(src
            .err(ErrorKind::BadMetric, path, format!("metric `{name}` has no reducer"))
            .help(format!("add one of: {}", reducers().collect::<Vec<_>>().join(", "))));
    };
    let rpath = format!("{path}/{key}");
    let (expr, to) = if reducer == Reducer::TimeBetween {
        let Some(m) = map.get(key).and_then(Value::as_mapping) else {
            return Err(bad(src, &rpath, "`time_between` takes `{from: condition, to: condition}`"));
        };
        for k in m.keys().map(key_str) {
            if k != "from" && k != "to" {
                return Err(src
                    .err(ErrorKind::BadMetric, &format!("{rpath}/{k}"), format!("unknown key `{k}` in `time_between`"))
                    .help(suggest("keys", &k, ["from", "to"])));
            }
        }
        let from = expression(src, &format!("{rpath}/from"), m.get("from"), blocks, true)?;
        let to = expression(src, &format!("{rpath}/to"), m.get("to"), blocks, true)?;
        (from, Some(to))
    } else {
        (expression(src, &rpath, map.get(key), blocks, reducer.takes_condition())?, None)
    };
    let when = match map.get("when") {
        None => None,
        Some(v) => Some(expression(src, &format!("{path}/when"), Some(v), blocks, true)?),
    };
    let window = Window { after: time(src, path, map, "after")?, before: time(src, path, map, "before")? };
    if let (Some(a), Some(b)) = (window.after, window.before) {
        if b <= a {
            return Err(bad(src, &format!("{path}/before"), format!("`before: {b}` is not later than `after: {a}`")));
        }
    }
    let occurrence = match map.get("occurrence") {
        None => 1,
        Some(v) => match v.as_u64() {
            Some(n) if n >= 1 && reducer.counts_occurrences() => n,
            Some(n) if n >= 1 => {
                return Err(bad(
                    src,
                    &format!("{path}/occurrence"),
                    format!("`occurrence` applies to `first_time` and `time_between`, not `{key}`"),
                ))
            }
            _ => return Err(bad(src, &format!("{path}/occurrence"), "`occurrence` must be a whole number >= 1")),
        },
    };
    let unit = match map.get("unit") {
        None => None,
        Some(Value::String(s)) => Some(s.clone()),
        Some(_) => return Err(bad(src, &format!("{path}/unit"), "`unit` must be text, e.g. `N` or `deg`")),
    };
    Ok(Metric::new(MetricParts {
        name: name.to_string(),
        reducer,
        expr,
        to,
        when,
        unit,
        window,
        occurrence,
        origin: src.origin(path),
    }))
}

fn time(src: &Source, path: &str, map: &Mapping, key: &str) -> Result<Option<f64>, DiagramError> {
    match map.get(key) {
        None => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(bad(src, &format!("{path}/{key}"), format!("`{key}` must be a time in s, got {}", key_str(v)))),
        },
    }
}

/// Parses and compiles the expression at `path`; a condition or a value must be a number.
fn expression(
    src: &Source,
    path: &str,
    v: Option<&Value>,
    blocks: &[BlockInstance],
    condition: bool,
) -> Result<(Program, String), DiagramError> {
    let text = match v {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Number(n)) => n.to_string(),
        Some(Value::Bool(b)) => if *b { "1" } else { "0" }.to_string(),
        None => return Err(bad(src, path, "missing expression")),
        Some(other) => {
            return Err(bad(src, path, format!("an expression is text, got {}", key_str(other)))
                .help("quote it: `\"block.port >= 1\"`"))
        }
    };
    let located = |e: ExprError| {
        let kind = match e.class {
            ExprErrorClass::Syntax => ErrorKind::BadMetric,
            ExprErrorClass::UnknownBlock => ErrorKind::UnknownBlock,
            ExprErrorClass::UnknownPort => ErrorKind::UnknownPort,
            ExprErrorClass::Width => ErrorKind::TypeMismatch,
        };
        let mut err =
            DiagramError::new(kind, src.file, format!("in `{text}`: {}", e.message)).at(src.inside(path, e.at));
        if let Some(h) = e.help {
            err = err.help(h);
        }
        err
    };
    let parsed = expr::parse(&text).map_err(located)?;
    let program = Program::compile(&parsed, blocks).map_err(located)?;
    if program.width() != 1 {
        let what = if condition { "a condition" } else { "a value to reduce" };
        return Err(DiagramError::new(
            ErrorKind::TypeMismatch,
            src.file,
            format!("`{text}` is a vector of {}, but {what} must be a number", program.width()),
        )
        .at(src.inside(path, 0))
        .help("pick an element with `[i]` or reduce the vector, e.g. `norm(...)` or `dot(..., ...)`"));
    }
    Ok((program, text))
}

fn check(src: &Source, path: &str, item: &Value, into: &mut Metrics) -> Result<(), DiagramError> {
    let Some(m) = item.as_mapping() else {
        return Err(bad(src, path, "a check is `{metric: name, min: x, max: y}`"));
    };
    for k in m.keys().map(key_str) {
        if !["metric", "min", "max"].contains(&k.as_str()) {
            return Err(src
                .err(ErrorKind::BadMetric, &format!("{path}/{k}"), format!("unknown key `{k}` in a check"))
                .help(suggest("keys", &k, ["metric", "min", "max"])));
        }
    }
    let Some(name) = m.get("metric").and_then(Value::as_str) else {
        return Err(bad(src, path, "a check needs `metric: <name>`"));
    };
    let bound = |key: &str| match m.get(key) {
        None => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if !x.is_nan() => Ok(Some(x)),
            _ => Err(bad(src, &format!("{path}/{key}"), format!("`{key}` must be a number, got {}", key_str(v)))),
        },
    };
    let b = Bound { min: bound("min")?, max: bound("max")? };
    if b.min.is_none() && b.max.is_none() {
        return Err(bad(src, path, format!("the check of `{name}` has no bound"))
            .help("add `max: <number>` and/or `min: <number>`"));
    }
    if into.add_check(name, b, src.origin(path)).is_none() {
        let names: Vec<&str> = into.list().iter().map(|m| m.name.as_str()).collect();
        return Err(src
            .err_value(ErrorKind::BadMetric, &format!("{path}/metric"), format!("no metric `{name}` to check"))
            .help(suggest("metrics", name, names.iter().copied())));
    }
    Ok(())
}

impl Source<'_> {
    /// Position of character `at` inside the scalar at `path` (after its opening quote).
    fn inside(&self, path: &str, at: usize) -> Pos {
        let pos = self.marks.value(path);
        let line = self.text.lines().nth(pos.line.saturating_sub(1)).unwrap_or("");
        let quoted = matches!(line.chars().nth(pos.col.saturating_sub(1)), Some('"' | '\''));
        Pos { line: pos.line, col: pos.col + usize::from(quoted) + at }
    }

    /// `file:line:col` of the key at `path`.
    fn origin(&self, path: &str) -> String {
        let p = self.marks.key(path);
        format!("{}:{}:{}", self.file, p.line, p.col)
    }
}

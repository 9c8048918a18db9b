//! The sweep file (`SWEEP.yaml`) and its expansion into scenarios.
//!
//! ```yaml
//! name: envelope                 # the table is <out>/<name>.csv and .jsonl
//! diagram: ../wipe.yaml          # default diagram, relative to this file
//! duration: 60.0                 # default simulated time (s)
//! vars: {demo: "until_kappa: 0.99, hold_time: 1.0, max_duration: 45.0"}   # text for {demo}
//! set: ["ft.seed=1"]             # overrides of every scenario (before the group's)
//! criteria:                      # named sets of checks on the probe's metrics
//!   first_demo:
//!     - {metric: periods_to_kappa99, max: 8}
//!     - {metric: omega_err_pct, max: 3}
//! groups:
//!   - class: period              # the table's class column
//!     name: "circle_T{T}"        # each scenario's name ({var} from the grid or case)
//!     grid: {T: [2.0, 4.0, 6.0]} # the product of the lists (or `cases:` a list of maps)
//!     period: "{T}"              # the first pattern's period (s), for the criteria
//!     criteria: [first_demo]
//!     set: ["operator.script=[{do: approach}, {do: demonstrate, pattern: circle, size: 0.08, period: {T}, force: 10, {demo}}, {do: let_go, duration: 100}]"]
//! ```
//! A group may also give `diagram`, `duration` and `period2` (the pattern demonstrated
//! after a grab). `{name}` in a string is replaced by the scenario's variable or the file's
//! `vars` entry, repeatedly (a var may hold other vars); an unknown `{name}` is an error.

use super::probe::METRICS;
use serde::Deserialize;
use serde_yaml::{Mapping, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One declared criterion: `min <= metric <= max` (a missing value fails).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// Metric name (see `probe::METRICS`).
    pub metric: String,
    /// Lower bound, inclusive.
    #[serde(default)]
    pub min: Option<f64>,
    /// Upper bound, inclusive.
    #[serde(default)]
    pub max: Option<f64>,
}

impl Check {
    /// Whether `value` meets the bounds.
    pub fn pass(&self, value: Option<f64>) -> bool {
        match value {
            Some(v) => self.min.is_none_or(|m| v >= m) && self.max.is_none_or(|m| v <= m),
            None => false,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    diagram: Option<String>,
    duration: Option<f64>,
    #[serde(default)]
    vars: BTreeMap<String, Value>,
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    criteria: BTreeMap<String, Vec<Check>>,
    groups: Vec<Group>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Group {
    class: String,
    name: String,
    diagram: Option<String>,
    duration: Option<Value>,
    period: Value,
    period2: Option<Value>,
    #[serde(default)]
    criteria: Vec<String>,
    #[serde(default)]
    grid: Mapping,
    #[serde(default)]
    cases: Vec<Mapping>,
    #[serde(default)]
    set: Vec<String>,
}

/// One scenario of the sweep.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Position in the expanded sweep (0-based): the table's row order.
    pub index: usize,
    /// Unique name.
    pub name: String,
    /// Class (the group's), for the per-class pass counts.
    pub class: String,
    /// The diagram file.
    pub diagram: PathBuf,
    /// `--set` overrides.
    pub set: Vec<String>,
    /// Simulated time (s).
    pub duration: f64,
    /// Period of the first pattern (s).
    pub period: f64,
    /// Period of the pattern demonstrated after a grab (s).
    pub period2: Option<f64>,
    /// The criteria.
    pub checks: Vec<Check>,
}

/// A loaded sweep.
pub struct Sweep {
    /// The sweep's name.
    pub name: String,
    /// Every scenario, in order.
    pub scenarios: Vec<Scenario>,
}

fn text(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Number(n) => Some(n.to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    }
}

/// Replaces every `{var}` of `s` from `vars` (repeatedly; `{{`/`}}` and YAML flow braces that
/// do not name a variable are left alone only if they contain `:`, `,` or a space).
fn substitute(s: &str, vars: &BTreeMap<String, String>, what: &str) -> Result<String, String> {
    let mut cur = s.to_string();
    for _ in 0..8 {
        let mut out = String::with_capacity(cur.len());
        let mut rest = cur.as_str();
        let mut changed = false;
        while let Some(i) = rest.find('{') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            match after.find('}') {
                Some(j) if is_var(&after[..j]) => {
                    let key = &after[..j];
                    let v = vars.get(key).ok_or_else(|| format!("{what}: unknown variable {{{key}}}"))?;
                    out.push_str(v);
                    rest = &after[j + 1..];
                    changed = true;
                }
                _ => {
                    out.push('{');
                    rest = after;
                }
            }
        }
        out.push_str(rest);
        cur = out;
        if !changed {
            return Ok(cur);
        }
    }
    Err(format!("{what}: variables nested too deep (a cycle?)"))
}

fn is_var(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn number(v: &Value, vars: &BTreeMap<String, String>, what: &str) -> Result<f64, String> {
    let s = text(v).ok_or_else(|| format!("{what} must be a number"))?;
    let s = substitute(&s, vars, what)?;
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or_else(|| format!("{what} must be a number > 0, got {s}"))
}

/// The variable bindings of a group: its grid's product, or its cases (one empty binding if neither).
fn bindings(g: &Group) -> Result<Vec<Vec<(String, String)>>, String> {
    let mut out: Vec<Vec<(String, String)>> = vec![vec![]];
    for (k, vals) in &g.grid {
        let key = text(k).ok_or_else(|| format!("group {}: grid keys must be names", g.name))?;
        let list = vals.as_sequence().ok_or_else(|| format!("group {}: grid.{key} must be a list", g.name))?;
        let vals: Vec<String> = list
            .iter()
            .map(|v| text(v).ok_or_else(|| format!("group {}: grid.{key} holds a non-scalar", g.name)))
            .collect::<Result<_, _>>()?;
        let mut next = Vec::with_capacity(out.len() * vals.len());
        for b in &out {
            for v in &vals {
                let mut b = b.clone();
                b.push((key.clone(), v.clone()));
                next.push(b);
            }
        }
        out = next;
    }
    if !g.cases.is_empty() {
        if !g.grid.is_empty() {
            return Err(format!("group {}: give `grid` or `cases`, not both", g.name));
        }
        out = g
            .cases
            .iter()
            .map(|c| {
                c.iter()
                    .map(|(k, v)| match (text(k), text(v)) {
                        (Some(k), Some(v)) => Ok((k, v)),
                        _ => Err(format!("group {}: cases hold scalar values by name", g.name)),
                    })
                    .collect()
            })
            .collect::<Result<_, _>>()?;
    }
    Ok(out)
}

/// Reads and expands `path`.
pub fn load(path: &Path) -> Result<Sweep, String> {
    let src = std::fs::read_to_string(path).map_err(|e| format!("error: cannot read {}: {e}", path.display()))?;
    let f: File = serde_yaml::from_str(&src).map_err(|e| format!("error: {}: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let file_vars: BTreeMap<String, String> =
        f.vars.iter().map(|(k, v)| (k.clone(), text(v).unwrap_or_default())).collect();
    for (set_name, checks) in &f.criteria {
        for c in checks {
            if !METRICS.iter().any(|(m, _)| *m == c.metric) {
                let known: Vec<&str> = METRICS.iter().map(|m| m.0).collect();
                return Err(format!(
                    "error: {}: criteria.{set_name}: unknown metric `{}`; known: {}",
                    path.display(),
                    c.metric,
                    known.join(", ")
                ));
            }
        }
    }
    let mut scenarios = Vec::new();
    for g in &f.groups {
        let mut checks = Vec::new();
        for c in &g.criteria {
            let set = f
                .criteria
                .get(c)
                .ok_or_else(|| format!("error: {}: group {}: no criteria set `{c}`", path.display(), g.name))?;
            checks.extend(set.iter().cloned());
        }
        for b in bindings(g).map_err(|e| format!("error: {}: {e}", path.display()))? {
            let mut vars = file_vars.clone();
            vars.extend(b);
            let name = substitute(&g.name, &vars, &format!("group {}", g.name))?;
            let what = format!("error: {}: scenario {name}", path.display());
            let diagram = g.diagram.as_ref().or(f.diagram.as_ref()).ok_or_else(|| format!("{what}: no diagram"))?;
            let duration = match &g.duration {
                Some(v) => number(v, &vars, &format!("{what}: duration"))?,
                None => f.duration.ok_or_else(|| format!("{what}: no duration"))?,
            };
            let set = f.set.iter().chain(&g.set).map(|s| substitute(s, &vars, &what)).collect::<Result<Vec<_>, _>>()?;
            scenarios.push(Scenario {
                index: scenarios.len(),
                class: g.class.clone(),
                diagram: base.join(substitute(diagram, &vars, &what)?),
                set,
                duration,
                period: number(&g.period, &vars, &format!("{what}: period"))?,
                period2: g.period2.as_ref().map(|v| number(v, &vars, &format!("{what}: period2"))).transpose()?,
                checks: checks.clone(),
                name,
            });
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    for s in &scenarios {
        if !seen.insert(&s.name) {
            return Err(format!("error: {}: two scenarios are named {}", path.display(), s.name));
        }
    }
    Ok(Sweep { name: f.name, scenarios })
}

/// `K/N` (1 <= K <= N): the shard number and count.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("error: --shard takes K/N with 1 <= K <= N (e.g. 2/4), got {s}");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n) = (k.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The scenarios of shard `k` of `n`: every n-th from the (k-1)-th, so each shard gets a mix of classes.
pub fn shard(scenarios: Vec<Scenario>, k: usize, n: usize) -> Vec<Scenario> {
    scenarios.into_iter().filter(|s| s.index % n == k - 1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitution_leaves_yaml_braces_and_fails_on_unknown_names() {
        let vars: BTreeMap<String, String> = [("T".into(), "3".into()), ("d".into(), "period: {T}".into())].into();
        assert_eq!(substitute("[{do: x, {d}}]", &vars, "t").unwrap(), "[{do: x, period: 3}]");
        assert!(substitute("{nope}", &vars, "t").unwrap_err().contains("{nope}"));
    }

    #[test]
    fn grid_is_a_product_and_shards_partition() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.yaml");
        std::fs::write(
            &p,
            "name: s\ndiagram: d.yaml\nduration: 1\ngroups:\n  - {class: a, name: \"x{A}_{B}\", period: \"{A}\", grid: {A: [1, 2], B: [p, q, r]}}\n  - {class: b, name: \"y{A}\", period: 1, cases: [{A: 5}]}\n",
        )
        .unwrap();
        let s = load(&p).unwrap();
        let names: Vec<_> = s.scenarios.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["x1_p", "x1_q", "x1_r", "x2_p", "x2_q", "x2_r", "y5"]);
        assert_eq!(s.scenarios[4].period, 2.0);
        let mut all: Vec<usize> = (1..=3).flat_map(|k| shard(s.scenarios.clone(), k, 3)).map(|s| s.index).collect();
        all.sort();
        assert_eq!(all, (0..7).collect::<Vec<_>>());
        assert!(parse_shard("0/2").is_err() && parse_shard("3/2").is_err() && parse_shard("2/2") == Ok((2, 2)));
    }
}

//! The sweep's table: one row per scenario (its metrics and the pass/fail of each declared
//! criterion), written as CSV and JSON lines, read back and merged from shards.

use super::probe::MetricValue;
use super::spec::{Check, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One criterion's outcome.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Outcome {
    /// The metric.
    pub metric: String,
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// The measured value (`None`: never happened).
    pub value: Option<f64>,
    /// Whether the bound holds.
    pub pass: bool,
}

/// One scenario's row.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// Position in the whole sweep.
    pub index: usize,
    /// Number of scenarios of the whole sweep (to check a merge is complete).
    pub of: usize,
    /// Scenario name.
    pub scenario: String,
    /// Class.
    pub class: String,
    /// Every criterion holds (and the run did not stop with an error).
    pub pass: bool,
    /// The run's error, if it stopped.
    pub error: Option<String>,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Every metric, in the probe's order.
    pub metrics: Vec<(String, Option<f64>)>,
    /// The declared criteria.
    pub checks: Vec<Outcome>,
}

impl Row {
    /// The row of `s` from its metrics (and error, if the run stopped).
    pub fn new(s: &Scenario, of: usize, metrics: &[MetricValue], error: Option<String>, sim_time: f64) -> Self {
        let value = |c: &Check| metrics.iter().find(|m| m.name == c.metric).and_then(|m| m.value);
        let checks: Vec<Outcome> = s
            .checks
            .iter()
            .map(|c| Outcome {
                metric: c.metric.clone(),
                min: c.min,
                max: c.max,
                value: value(c),
                pass: c.pass(value(c)),
            })
            .collect();
        Self {
            index: s.index,
            of,
            scenario: s.name.clone(),
            class: s.class.clone(),
            pass: error.is_none() && checks.iter().all(|c| c.pass),
            error,
            sim_time,
            metrics: metrics.iter().map(|m| (m.name.to_string(), m.value)).collect(),
            checks,
        }
    }

    /// Adds the diagram's own declared metrics (computed online by the engine) as
    /// `diagram.<name>` columns. The diagram's `checks:` are not criteria here: they are written
    /// for the shipped experiment's script and duration, which a scenario overrides (wipe.yaml's
    /// figure-8 checks fail every scenario without a figure-8); the sweep file's criteria judge.
    pub fn add_engine(&mut self, metrics: &[pa_graph_engine::MetricValue]) {
        self.metrics.extend(metrics.iter().map(|m| (format!("diagram.{}", m.name), m.value)));
    }

    /// The failed criteria as `metric = value (bound)`.
    pub fn failures(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .checks
            .iter()
            .filter(|c| !c.pass)
            .map(|c| {
                let bound = match (c.min, c.max) {
                    (Some(a), Some(b)) => format!("[{a}, {b}]"),
                    (Some(a), None) => format!(">= {a}"),
                    (None, Some(b)) => format!("<= {b}"),
                    (None, None) => "present".into(),
                };
                match c.value {
                    Some(x) => format!("{} = {x:.3} ({bound})", c.metric),
                    None => format!("{} never ({bound})", c.metric),
                }
            })
            .collect();
        if let Some(e) = &self.error {
            v.insert(0, format!("run stopped: {e}"));
        }
        v
    }
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// The rows as CSV: index, scenario, class, pass, failed criteria, then every metric.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from("index,scenario,class,pass,failed,sim_time");
    if let Some(r) = rows.first() {
        for (m, _) in &r.metrics {
            out += ",";
            out += m;
        }
    }
    out += "\n";
    for r in rows {
        let failed = r.failures().join("; ").replace('"', "'");
        let _ = write!(out, "{},{},{},{},\"{failed}\",{}", r.index, r.scenario, r.class, r.pass, r.sim_time);
        for (_, v) in &r.metrics {
            out += ",";
            out += &fmt_opt(*v);
        }
        out += "\n";
    }
    out
}

/// The rows as JSON lines.
pub fn jsonl(rows: &[Row]) -> String {
    rows.iter().map(|r| serde_json::to_string(r).unwrap_or_default() + "\n").collect()
}

/// Writes `<base>.csv` and `<base>.jsonl`.
pub fn write(base: &Path, rows: &[Row]) -> Result<(), String> {
    if let Some(dir) = base.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("error: cannot create {}: {e}", dir.display()))?;
    }
    for (ext, text) in [("csv", csv(rows)), ("jsonl", jsonl(rows))] {
        let mut p = base.as_os_str().to_owned();
        p.push(format!(".{ext}"));
        let p = std::path::PathBuf::from(p);
        std::fs::write(&p, text).map_err(|e| format!("error: cannot write {}: {e}", p.display()))?;
    }
    Ok(())
}

/// Reads a JSON-lines table.
pub fn read(path: &Path) -> Result<Vec<Row>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("error: cannot read {}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| format!("error: {}:{}: not a sweep row: {e}", path.display(), i + 1))
        })
        .collect()
}

/// Joins shards' rows into the whole sweep's table, in order; errors on a duplicate, a
/// missing scenario or shards of different sweeps.
pub fn merge(parts: Vec<Vec<Row>>) -> Result<Vec<Row>, String> {
    let mut rows: Vec<Row> = parts.into_iter().flatten().collect();
    rows.sort_by_key(|r| r.index);
    let of = rows.first().map(|r| r.of).ok_or("error: no rows to merge")?;
    for (i, r) in rows.iter().enumerate() {
        if r.of != of {
            return Err(format!("error: {} belongs to a sweep of {} scenarios, others to {of}", r.scenario, r.of));
        }
        if r.index != i {
            let what = if r.index < i { "twice" } else { "missing" };
            return Err(format!("error: scenario #{i} is {what} in the shards (at {})", r.scenario));
        }
    }
    if rows.len() != of {
        return Err(format!("error: the shards hold {} of {of} scenarios", rows.len()));
    }
    Ok(rows)
}

/// The printed report: each row's verdict and failures, then passes per class.
pub fn report(rows: &[Row]) -> String {
    let mut out = String::new();
    let width = rows.iter().map(|r| r.scenario.len()).max().unwrap_or(8);
    for r in rows {
        let verdict = if r.pass { "pass" } else { "FAIL" };
        let _ = writeln!(out, "{verdict}  {:<width$}  {}", r.scenario, r.failures().join("; "));
    }
    let mut classes: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    for r in rows {
        let e = classes.entry(&r.class).or_default();
        e.0 += r.pass as usize;
        e.1 += 1;
    }
    let _ = writeln!(out, "\n| class | pass |\n|---|---|");
    for (c, (p, n)) in &classes {
        let _ = writeln!(out, "| {c} | {p} / {n} |");
    }
    let total = rows.iter().filter(|r| r.pass).count();
    let _ = writeln!(out, "| **all** | **{total} / {}** |", rows.len());
    out
}

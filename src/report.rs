//! What `pa-graph run` prints: the run's figures and the diagram's declared metrics and checks
//! (`metrics:`, `checks:`), computed by the engine during the run (nothing is read back from
//! the recording).

use pa_graph_engine::metrics::format_number;
use pa_graph_engine::{CheckOutcome, MetricValue, Simulation};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The exit status of `pa-graph run` when the run finished but a check failed.
pub const CHECK_FAILED: u8 = 3;

/// The report of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The recording.
    pub file: PathBuf,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall-clock time of the run (s).
    pub wall_time: f64,
    /// Messages written.
    pub messages: u64,
    /// Ticks that waited on the recorder.
    pub stalls: u64,
    /// Every declared metric, in declaration order, with its description.
    pub metrics: Vec<(MetricValue, String)>,
    /// Every declared check.
    pub checks: Vec<CheckOutcome>,
}

impl Report {
    /// The report of `sim` after its run.
    pub fn new(sim: &Simulation, file: &Path, wall_time: f64, messages: u64, stalls: u64) -> Self {
        let described = sim.diagram().metrics.list().iter().map(|m| m.describe());
        Self {
            file: file.to_path_buf(),
            sim_time: sim.time(),
            wall_time,
            messages,
            stalls,
            metrics: sim.metrics().into_iter().zip(described).collect(),
            checks: sim.checks(),
        }
    }

    /// True if every check passed (or none is declared).
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }

    /// Human-readable lines.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let rtf = self.sim_time / self.wall_time.max(1e-9);
        let _ = writeln!(
            s,
            "ran {:.3} s of simulated time in {:.2} s ({rtf:.1}x real time)",
            self.sim_time, self.wall_time
        );
        let _ = writeln!(s, "recording: {} ({} messages)", self.file.display(), self.messages);
        if !self.metrics.is_empty() {
            let _ = writeln!(s, "metrics:");
            let w = self.metrics.iter().map(|(m, _)| m.name.len()).max().unwrap_or(0);
            let v = self.metrics.iter().map(|(m, _)| m.text().len()).max().unwrap_or(0);
            for (m, what) in &self.metrics {
                let _ = writeln!(s, "  {:<w$}  {:<v$}  {what}", m.name, m.text());
            }
        }
        if !self.checks.is_empty() {
            let failed = self.checks.iter().filter(|c| !c.pass).count();
            let _ = writeln!(s, "checks: {} of {} passed", self.checks.len() - failed, self.checks.len());
            for c in &self.checks {
                let metric = self.metrics.iter().find(|(m, _)| m.name == c.metric).map(|(m, _)| m);
                let value = metric.map_or_else(|| c.value.map_or("none".into(), format_number), MetricValue::text);
                let mark = if c.pass { "ok  " } else { "FAIL" };
                let _ = writeln!(s, "  {mark} {} = {value}, must be {}", c.metric, c.bound);
            }
        }
        s
    }

    /// One JSON object (for machines): `metrics` maps each name to its value (`null` when
    /// the event never happened or there was no sample), `checks` lists the outcomes.
    pub fn to_json(&self) -> String {
        let metrics: serde_json::Map<String, serde_json::Value> =
            self.metrics.iter().map(|(m, _)| (m.name.clone(), serde_json::json!(m.value))).collect();
        let units: serde_json::Map<String, serde_json::Value> = self
            .metrics
            .iter()
            .filter_map(|(m, _)| Some((m.name.clone(), serde_json::json!(m.unit.clone()?))))
            .collect();
        serde_json::json!({
            "file": self.file.display().to_string(),
            "sim_time_s": self.sim_time,
            "wall_time_s": self.wall_time,
            "messages": self.messages,
            "stalls": self.stalls,
            "metrics": metrics,
            "units": units,
            "checks": self.checks,
            "passed": self.passed(),
        })
        .to_string()
    }
}

//! Declared metrics and checks, computed online while a diagram runs.
//!
//! A diagram's `metrics:` section names numbers to compute from its signals,
//! each an [`expr`]ession over outputs (`block.port`, `block.port[i]`, `t`)
//! reduced by a [`Reducer`] (`rms`, `mean`, `max`, `min`, `final`,
//! `first_time`, `time_between`, `count`, `duration`), optionally gated by a
//! condition (`when:`) and a time window (`after:`, `before:`); its `checks:`
//! section bounds metrics (`{metric: name, max: 1.0}`). The expressions are
//! parsed and resolved against the diagram's outputs when it is built (an
//! unknown block or port, or a width mismatch, is a located diagram error),
//! and evaluated on the tick thread, after every block's output, into
//! preallocated accumulators: a metric allocates nothing per tick and never
//! reads the recording back. [`crate::Simulation::metrics`] and
//! [`crate::Simulation::checks`] give the values so far.

pub mod expr;
pub mod program;
pub mod reducer;

pub use program::Program;
pub use reducer::Reducer;

use program::Deferred;
use reducer::Acc;
use serde::Serialize;
use std::fmt;

/// A time window `[after, before)` of simulated time (s); `None` is unbounded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Window {
    /// Samples from this time on (s).
    pub after: Option<f64>,
    /// Samples before this time (s).
    pub before: Option<f64>,
}

impl Window {
    /// True if tick time `t` is inside; times are compared with half a tick `dt` of slack so
    /// `after: 60` takes the tick at 60 s whatever its rounding.
    #[inline]
    fn contains(&self, t: f64, dt: f64) -> bool {
        self.after.is_none_or(|a| t >= a - 0.5 * dt) && self.before.is_none_or(|b| t < b - 0.5 * dt)
    }
}

/// One declared metric: definition and running state.
#[derive(Clone, Debug)]
pub struct Metric {
    /// Its name in `metrics:`.
    pub name: String,
    /// The reducer.
    pub reducer: Reducer,
    /// The expression as written (for `time_between`, `from` then `to`).
    pub text: String,
    /// The `when:` condition as written, if any.
    pub when_text: Option<String>,
    /// Unit of the value, as declared (`unit:`) or fixed by the reducer (`s` for times).
    pub unit: Option<String>,
    /// Time window of the samples.
    pub window: Window,
    /// For `first_time` and `time_between`: which rising edge counts (from 1).
    pub occurrence: u64,
    /// Where it was defined (`file:line:col`), for messages.
    pub origin: String,
    expr: Program,
    to: Option<Program>,
    when: Option<Program>,
    /// For `final`: the expression evaluated only when the value is asked for, on the inputs
    /// of the last tick sampled (set by [`Metrics::link`]).
    deferred: Option<Deferred>,
    acc: Acc,
}

/// The compiled parts of a metric, as [`Metric::new`] takes them.
pub struct MetricParts {
    /// Its name.
    pub name: String,
    /// The reducer.
    pub reducer: Reducer,
    /// The expression (for `time_between`, the `from` condition) and its text.
    pub expr: (Program, String),
    /// The `to` condition of `time_between`.
    pub to: Option<(Program, String)>,
    /// The `when:` gate.
    pub when: Option<(Program, String)>,
    /// Declared unit.
    pub unit: Option<String>,
    /// Time window.
    pub window: Window,
    /// Which rising edge counts (from 1).
    pub occurrence: u64,
    /// `file:line:col` of the definition.
    pub origin: String,
}

impl Metric {
    /// A metric from its compiled parts (see `diagram::metrics` for the YAML side).
    pub fn new(p: MetricParts) -> Self {
        let text = match &p.to {
            Some((_, to)) => format!("from `{}` to `{to}`", p.expr.1),
            None => p.expr.1.clone(),
        };
        Self {
            name: p.name,
            reducer: p.reducer,
            text,
            when_text: p.when.as_ref().map(|w| w.1.clone()),
            unit: p.unit.or_else(|| p.reducer.unit().map(str::to_string)),
            window: p.window,
            occurrence: p.occurrence,
            origin: p.origin,
            expr: p.expr.0,
            to: p.to.map(|t| t.0),
            when: p.when.map(|w| w.0),
            deferred: None,
            acc: Acc::default(),
        }
    }

    fn programs(&mut self) -> impl Iterator<Item = &mut Program> {
        std::iter::once(&mut self.expr).chain(self.to.as_mut()).chain(self.when.as_mut())
    }

    /// Takes the tick at time `t` (period `dt`) from the signal buffer.
    #[inline]
    fn sample(&mut self, signals: &[f64], t: f64, dt: f64) {
        if self.acc.settled() {
            return;
        }
        let open = self.window.contains(t, dt) && self.when.as_mut().is_none_or(|w| w.eval(signals, t) > 0.5);
        if !self.reducer.takes_condition() {
            if let (true, Some(d)) = (open, self.deferred.as_mut()) {
                d.capture(signals, t);
                self.acc.value(self.reducer, 0.0); // counts the sample; the value is `d`'s
            } else if open {
                let x = self.expr.eval(signals, t);
                self.acc.value(self.reducer, x);
            }
            return;
        }
        let c = open && self.expr.eval(signals, t) > 0.5;
        let to = open && self.to.as_mut().is_some_and(|p| p.eval(signals, t) > 0.5);
        self.acc.condition(self.reducer, self.occurrence, c, to, t, dt);
    }

    /// The value so far (`None`: no sample, or the event never happened).
    pub fn value(&self) -> Option<f64> {
        let v = self.acc.result(self.reducer);
        match &self.deferred {
            Some(d) => v.map(|_| d.value()),
            None => v,
        }
    }

    /// A one-line description: `rms of dot(...) when ... from 60 s`.
    pub fn describe(&self) -> String {
        let mut s = match self.reducer {
            Reducer::FirstTime => format!("time `{}` first holds", self.text),
            Reducer::TimeBetween => format!("time {}", self.text),
            Reducer::Count => format!("times `{}` becomes true", self.text),
            Reducer::Duration => format!("time `{}` holds", self.text),
            r => format!("{} of `{}`", r.key(), self.text),
        };
        if self.occurrence > 1 {
            s += &format!(" (occurrence {})", self.occurrence);
        }
        if let Some(w) = &self.when_text {
            s += &format!(" when `{w}`");
        }
        if let Some(a) = self.window.after {
            s += &format!(" from {a} s");
        }
        if let Some(b) = self.window.before {
            s += &format!(" before {b} s");
        }
        s
    }
}

/// Bounds of a check; a missing side is unbounded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Bound {
    /// The value must be at least this.
    pub min: Option<f64>,
    /// The value must be at most this.
    pub max: Option<f64>,
}

impl Bound {
    /// True if `v` is a number within the bounds (a missing value or NaN fails).
    pub fn holds(&self, v: Option<f64>) -> bool {
        v.is_some_and(|v| self.min.is_none_or(|m| v >= m) && self.max.is_none_or(|m| v <= m))
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.min, self.max) {
            (Some(a), Some(b)) => write!(f, "in [{a}, {b}]"),
            (Some(a), None) => write!(f, ">= {a}"),
            (None, Some(b)) => write!(f, "<= {b}"),
            (None, None) => write!(f, "any value"),
        }
    }
}

/// A declared check: a metric (by index) against a bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// The metric's name.
    pub metric: String,
    /// Its index among the metrics.
    pub index: usize,
    /// The bound.
    pub bound: Bound,
    /// `file:line:col` of the definition.
    pub origin: String,
}

/// A metric's value, as [`crate::Simulation::metrics`] gives it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricValue {
    /// Its name.
    pub name: String,
    /// The value; `None` if the condition never held (times) or there was no sample.
    pub value: Option<f64>,
    /// Its unit, if known.
    pub unit: Option<String>,
    /// The reducer.
    pub reducer: Reducer,
}

/// A number in 5 significant digits (trailing zeros dropped), in plain or scientific notation.
pub fn format_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-3..1e5).contains(&a) {
        let decimals = if a == 0.0 { 0 } else { (4 - a.log10().floor() as i32).max(0) as usize };
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.4e}")
    }
}

impl MetricValue {
    /// The value in words: `12.345 s`, `never`, `no samples ...`.
    pub fn text(&self) -> String {
        match self.value {
            None => self.reducer.missing().to_string(),
            Some(v) => match self.unit.as_deref() {
                Some(u) if u != "1" && !u.is_empty() => format!("{} {u}", format_number(v)),
                _ => format_number(v),
            },
        }
    }
}

/// The outcome of a check, as [`crate::Simulation::checks`] gives it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckOutcome {
    /// The metric checked.
    pub metric: String,
    /// The bound.
    pub bound: Bound,
    /// The metric's value.
    pub value: Option<f64>,
    /// True if the value is within the bound.
    pub pass: bool,
}

/// Every metric and check of a diagram.
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    metrics: Vec<Metric>,
    checks: Vec<Check>,
}

impl Metrics {
    /// True if no metric is declared.
    pub fn is_empty(&self) -> bool {
        self.metrics.is_empty()
    }

    /// Adds a metric; one of the same name is replaced (its checks then bound the new one).
    pub fn add(&mut self, m: Metric) {
        match self.metrics.iter().position(|x| x.name == m.name) {
            Some(i) => self.metrics[i] = m,
            None => self.metrics.push(m),
        }
    }

    /// Adds a check of the metric named `metric`; `None` if there is none of that name.
    pub fn add_check(&mut self, metric: &str, bound: Bound, origin: String) -> Option<()> {
        let index = self.metrics.iter().position(|m| m.name == metric)?;
        self.checks.push(Check { metric: metric.to_string(), index, bound, origin });
        Some(())
    }

    /// The metrics, in declaration order.
    pub fn list(&self) -> &[Metric] {
        &self.metrics
    }

    /// The checks, in declaration order.
    pub fn check_list(&self) -> &[Check] {
        &self.checks
    }

    /// Sets the signal-buffer slots read: `slot(block, port)` is the output's first slot.
    pub fn link(&mut self, slot: impl Fn(usize, usize) -> usize + Copy) {
        for m in &mut self.metrics {
            m.programs().for_each(|p| p.link(slot));
            m.deferred = (m.reducer == Reducer::Final).then(|| m.expr.deferred());
        }
    }

    /// Takes the tick at time `t` (period `dt`) from the signal buffer. Allocates nothing.
    #[inline]
    pub fn sample(&mut self, signals: &[f64], t: f64, dt: f64) {
        for m in &mut self.metrics {
            m.sample(signals, t, dt);
        }
    }

    /// Forgets every sample (a run restarted from tick 0).
    pub fn reset(&mut self) {
        for m in &mut self.metrics {
            m.acc = Acc::default();
        }
    }

    /// Every metric's value so far.
    pub fn values(&self) -> Vec<MetricValue> {
        self.metrics
            .iter()
            .map(|m| MetricValue { name: m.name.clone(), value: m.value(), unit: m.unit.clone(), reducer: m.reducer })
            .collect()
    }

    /// Every check's outcome so far.
    pub fn outcomes(&self) -> Vec<CheckOutcome> {
        self.checks
            .iter()
            .map(|c| {
                let value = self.metrics[c.index].value();
                CheckOutcome { metric: c.metric.clone(), bound: c.bound, value, pass: c.bound.holds(value) }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests;

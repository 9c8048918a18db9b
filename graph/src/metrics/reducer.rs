//! Reducers: what a metric keeps of its samples, as a fixed-size accumulator
//! updated once per tick (nothing is stored per sample).

use serde::Serialize;

/// How a metric reduces its samples to one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reducer {
    /// Root mean square of a number over the ticks it is sampled.
    Rms,
    /// Mean of a number.
    Mean,
    /// Largest value.
    Max,
    /// Smallest value.
    Min,
    /// The value at the last tick sampled.
    Final,
    /// Time (s) at which a condition becomes true (its `occurrence`-th rising edge).
    FirstTime,
    /// Time (s) from the `occurrence`-th rising edge of condition `from` to the next
    /// rising edge of condition `to`.
    TimeBetween,
    /// Number of rising edges of a condition (how often it becomes true).
    Count,
    /// Total time (s) a condition holds.
    Duration,
}

impl Reducer {
    /// Every reducer with its YAML key and a one-line description.
    pub const ALL: [(&'static str, Reducer, &'static str); 9] = [
        ("rms", Reducer::Rms, "root mean square of a number"),
        ("mean", Reducer::Mean, "mean of a number"),
        ("max", Reducer::Max, "largest value of a number"),
        ("min", Reducer::Min, "smallest value of a number"),
        ("final", Reducer::Final, "value at the last tick sampled"),
        ("first_time", Reducer::FirstTime, "time (s) a condition first becomes true (see `occurrence`)"),
        ("time_between", Reducer::TimeBetween, "time (s) from condition `from` becoming true to `to` becoming true"),
        ("count", Reducer::Count, "how many times a condition becomes true"),
        ("duration", Reducer::Duration, "total time (s) a condition holds"),
    ];

    /// The YAML key, e.g. `first_time`.
    pub fn key(self) -> &'static str {
        Self::ALL.iter().find(|r| r.1 == self).map_or("", |r| r.0)
    }

    /// True if the reducer's expression is a condition (events), not a value.
    pub fn takes_condition(self) -> bool {
        matches!(self, Reducer::FirstTime | Reducer::TimeBetween | Reducer::Count | Reducer::Duration)
    }

    /// True if `occurrence:` applies.
    pub fn counts_occurrences(self) -> bool {
        matches!(self, Reducer::FirstTime | Reducer::TimeBetween)
    }

    /// The unit of the result, when the reducer fixes it.
    pub fn unit(self) -> Option<&'static str> {
        match self {
            Reducer::FirstTime | Reducer::TimeBetween | Reducer::Duration => Some("s"),
            Reducer::Count => Some("1"),
            _ => None,
        }
    }

    /// What a missing value means, in words ("never", "no samples").
    pub fn missing(self) -> &'static str {
        if self.takes_condition() {
            "never"
        } else {
            "no samples (the window or `when:` never held)"
        }
    }
}

/// The running state of one metric.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Acc {
    n: u64,
    sum: f64,
    sum_sq: f64,
    extreme: f64,
    last: f64,
    /// The conditions' values at the previous tick sampled (edge detection).
    prev: bool,
    prev_to: bool,
    events: u64,
    start: Option<f64>,
    hit: Option<f64>,
    total: f64,
}

impl Acc {
    /// True when the value can no longer change (the time was found).
    #[inline]
    pub fn settled(&self) -> bool {
        self.hit.is_some()
    }

    /// Adds the sample `x` of a value reducer.
    #[inline]
    pub fn value(&mut self, r: Reducer, x: f64) {
        if self.n == 0 {
            self.extreme = x;
        }
        self.n += 1;
        self.last = x;
        match r {
            Reducer::Rms => self.sum_sq += x * x,
            Reducer::Mean => self.sum += x,
            Reducer::Max => self.extreme = self.extreme.max(x),
            Reducer::Min => self.extreme = self.extreme.min(x),
            _ => {}
        }
    }

    /// Adds a tick of a condition reducer: `c` the condition (or `from`), `to` the
    /// second condition of `time_between`, at time `t` with tick period `dt`.
    #[inline]
    pub fn condition(&mut self, r: Reducer, occurrence: u64, c: bool, to: bool, t: f64, dt: f64) {
        let rising = c && !self.prev;
        let rising_to = to && !self.prev_to;
        self.prev = c;
        self.prev_to = to;
        match r {
            Reducer::FirstTime | Reducer::Count | Reducer::TimeBetween if rising => {
                self.events += 1;
                if self.events == occurrence {
                    match r {
                        Reducer::FirstTime => self.hit = Some(t),
                        Reducer::TimeBetween => self.start = Some(t),
                        _ => {}
                    }
                }
            }
            Reducer::Duration if c => self.total += dt,
            _ => {}
        }
        if r == Reducer::TimeBetween && rising_to {
            if let Some(s) = self.start {
                self.hit = Some(t - s);
            }
        }
    }

    /// The metric's value so far.
    pub fn result(&self, r: Reducer) -> Option<f64> {
        let n = self.n as f64;
        match r {
            Reducer::Rms => (self.n > 0).then(|| (self.sum_sq / n).sqrt()),
            Reducer::Mean => (self.n > 0).then(|| self.sum / n),
            Reducer::Max | Reducer::Min => (self.n > 0).then_some(self.extreme),
            Reducer::Final => (self.n > 0).then_some(self.last),
            Reducer::FirstTime | Reducer::TimeBetween => self.hit,
            Reducer::Count => Some(self.events as f64),
            Reducer::Duration => Some(self.total),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_reducers() {
        let xs = [3.0, -4.0, 1.0];
        let run = |r| {
            let mut a = Acc::default();
            xs.iter().for_each(|&x| a.value(r, x));
            a.result(r).unwrap()
        };
        assert_eq!(run(Reducer::Rms), (26.0f64 / 3.0).sqrt());
        assert_eq!(run(Reducer::Mean), 0.0);
        assert_eq!(run(Reducer::Max), 3.0);
        assert_eq!(run(Reducer::Min), -4.0);
        assert_eq!(run(Reducer::Final), 1.0);
        assert_eq!(Acc::default().result(Reducer::Rms), None);
    }

    #[test]
    fn edges_count_and_time() {
        // c: 0 1 1 0 1 0 at t = 0..5; `to`: 0 0 0 1 1 1
        let c = [false, true, true, false, true, false];
        let to = [false, false, false, true, true, true];
        let run = |r, occ| {
            let mut a = Acc::default();
            for k in 0..6 {
                a.condition(r, occ, c[k], to[k], k as f64, 1.0);
            }
            a.result(r)
        };
        assert_eq!(run(Reducer::FirstTime, 1), Some(1.0));
        assert_eq!(run(Reducer::FirstTime, 2), Some(4.0));
        assert_eq!(run(Reducer::FirstTime, 3), None);
        assert_eq!(run(Reducer::Count, 1), Some(2.0));
        assert_eq!(run(Reducer::Duration, 1), Some(3.0));
        assert_eq!(run(Reducer::TimeBetween, 1), Some(2.0));
        // `to` already true at the second `from` edge: no later rising edge
        assert_eq!(run(Reducer::TimeBetween, 2), None);
    }
}

//! [`Track`]: a topic's samples read into memory, resampled onto any time ([`Track::sample`])
//! by zero-order hold or linear interpolation, without allocating.

/// How a [`Track`] is resampled between its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// The latest sample at or before the time (zero-order hold).
    Hold,
    /// The straight line between the samples around the time; a sample's own time gives
    /// that sample exactly.
    Linear,
}

/// Samples of one signal: times (ns, increasing) and `width` values per sample, flat.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Time of each sample (ns from the file's first message).
    pub times: Vec<i64>,
    /// `width` values per sample, sample after sample.
    pub values: Vec<f64>,
    /// Values per sample.
    pub width: usize,
    cursor: usize,
}

impl Track {
    /// A track of `times` (sorted, at least one) and `values` (`width` per time).
    pub fn new(times: Vec<i64>, values: Vec<f64>, width: usize) -> Self {
        debug_assert_eq!(times.len() * width, values.len());
        Self { times, values, width, cursor: 0 }
    }

    /// Time of the first sample (ns).
    pub fn first(&self) -> i64 {
        self.times[0]
    }

    /// Time of the last sample (ns).
    pub fn last(&self) -> i64 {
        self.times[self.times.len() - 1]
    }

    /// The loop period (ns): the span plus one mean sample interval, so that the last sample
    /// is followed by the first one interval later (one sample: 1 ns).
    pub fn period(&self) -> i64 {
        let n = self.times.len() as i64;
        let span = self.last() - self.first();
        if n < 2 {
            1
        } else {
            span + (span as f64 / (n - 1) as f64).round() as i64
        }
    }

    fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// Writes the value at time `t` (ns) into `out` (`width` slots); false (and `out`
    /// untouched) if `t` is before the first sample or after the last one. Successive calls
    /// with increasing times walk forward; a time before the previous one searches again.
    pub fn sample(&mut self, t: i64, how: Interpolation, out: &mut [f64]) -> bool {
        if t < self.first() || t > self.last() {
            return false;
        }
        if self.times[self.cursor] > t {
            self.cursor = self.times.partition_point(|&s| s <= t) - 1;
        }
        while self.cursor + 1 < self.times.len() && self.times[self.cursor + 1] <= t {
            self.cursor += 1;
        }
        let i = self.cursor;
        let t0 = self.times[i];
        if how == Interpolation::Hold || t == t0 {
            out.copy_from_slice(self.row(i));
            return true;
        }
        let t1 = self.times[i + 1];
        let s = (t - t0) as f64 / (t1 - t0) as f64;
        for (k, o) in out.iter_mut().enumerate() {
            let (a, b) = (self.values[i * self.width + k], self.values[(i + 1) * self.width + k]);
            *o = a + (b - a) * s;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track() -> Track {
        Track::new(vec![0, 10, 30], vec![0.0, 1.0, 1.0, 2.0, 3.0, 4.0], 2)
    }

    #[test]
    fn hold_keeps_the_latest_sample_and_linear_draws_the_line() {
        let mut t = track();
        let mut out = [0.0; 2];
        for (at, hold, line) in [
            (0, [0.0, 1.0], [0.0, 1.0]),
            (5, [0.0, 1.0], [0.5, 1.5]),
            (10, [1.0, 2.0], [1.0, 2.0]),
            (20, [1.0, 2.0], [2.0, 3.0]),
            (30, [3.0, 4.0], [3.0, 4.0]),
        ] {
            assert!(t.sample(at, Interpolation::Hold, &mut out));
            assert_eq!(out, hold, "hold at {at}");
            assert!(t.sample(at, Interpolation::Linear, &mut out));
            assert_eq!(out, line, "linear at {at}");
        }
        // Back in time: found again.
        assert!(t.sample(3, Interpolation::Hold, &mut out));
        assert_eq!(out, [0.0, 1.0]);
    }

    #[test]
    fn outside_the_samples_is_refused() {
        let mut t = track();
        let mut out = [7.0; 2];
        assert!(!t.sample(-1, Interpolation::Hold, &mut out));
        assert!(!t.sample(31, Interpolation::Linear, &mut out));
        assert_eq!(out, [7.0; 2]);
        assert_eq!(t.period(), 45);
    }
}

//! Mean of a scalar signal over its last `n` samples, with `n` chosen per sample
//! (e.g. one period of the signal's own frequency). Pure math, used by
//! `frequency_extractor` (the oscillators' frequencies averaged over one period).
//!
//! # Method
//! The samples live in a preallocated ring buffer of capacity `cap`. The sum of the
//! current window is updated by adding the new sample and then adding or removing
//! samples at the window's old end until the window holds `min(n, stored)` samples:
//! `O(|n - n_prev| + 1)` per sample, allocation-free. The sum is rebuilt from the
//! buffer every `cap` samples, so rounding errors never come from more than a few
//! `cap` operations, whatever the run length.
//!
//! Before the first sample the mean is `None`.

/// Variable-length sliding mean. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodMean {
    buf: Vec<f64>,
    /// Index the next sample is written to.
    head: usize,
    /// Samples stored (`<= cap`).
    stored: usize,
    /// Samples in the current window (`<= stored`).
    n: usize,
    sum: f64,
    since_rebuild: usize,
}

impl PeriodMean {
    /// A buffer of `cap >= 1` samples: the longest window.
    pub fn new(cap: usize) -> Self {
        let cap = cap.max(1);
        Self { buf: vec![0.0; cap], head: 0, stored: 0, n: 0, sum: 0.0, since_rebuild: 0 }
    }

    /// Capacity: the longest window, in samples.
    pub fn capacity(&self) -> usize {
        self.buf.len()
    }

    /// Samples in the current window.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The sample `k` steps before the newest (`k < stored`).
    fn back(&self, k: usize) -> f64 {
        let cap = self.buf.len();
        self.buf[(self.head + cap - 1 - k) % cap]
    }

    /// Adds `x` and sets the window to the last `n` samples (clamped to `[1, cap]`).
    pub fn push(&mut self, x: f64, n: usize) {
        let cap = self.buf.len();
        if self.n == cap {
            // The oldest sample of a full window is about to be overwritten.
            self.sum -= self.buf[self.head];
            self.n -= 1;
        }
        self.buf[self.head] = x;
        self.head = (self.head + 1) % cap;
        self.stored = (self.stored + 1).min(cap);
        self.sum += x;
        self.n += 1;
        let target = n.clamp(1, cap).min(self.stored);
        while self.n > target {
            self.sum -= self.back(self.n - 1);
            self.n -= 1;
        }
        while self.n < target {
            self.sum += self.back(self.n);
            self.n += 1;
        }
        self.since_rebuild += 1;
        if self.since_rebuild >= cap {
            self.sum = (0..self.n).map(|k| self.back(k)).sum();
            self.since_rebuild = 0;
        }
    }

    /// The mean of the current window (`None` before the first sample).
    pub fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(xs: &[f64], n: usize) -> f64 {
        let w = &xs[xs.len().saturating_sub(n)..];
        w.iter().sum::<f64>() / w.len() as f64
    }

    #[test]
    fn equals_the_naive_mean_with_a_varying_window() {
        let mut m = PeriodMean::new(50);
        assert_eq!(m.mean(), None);
        let mut xs = Vec::new();
        for k in 0..2000 {
            let x = (0.37 * k as f64).sin() + 3.0;
            let n = 1 + (k * 7 + k / 3) % 60; // jumps up and down, sometimes beyond the capacity
            m.push(x, n);
            xs.push(x);
            let expect = naive(&xs, n.min(50));
            assert!((m.mean().unwrap() - expect).abs() < 1e-12, "k {k}: {} vs {expect}", m.mean().unwrap());
            assert_eq!(m.len(), n.min(50).min(xs.len()));
        }
    }

    #[test]
    fn one_period_cancels_a_ripple_at_the_period() {
        // A 4 % ripple at 0.25 Hz on 1.57 rad/s: over exactly one period (4000 samples
        // at 1 kHz) it averages out.
        let mut m = PeriodMean::new(12_000);
        for k in 0..20_000 {
            let t = k as f64 * 1e-3;
            m.push(1.57 * (1.0 + 0.04 * (std::f64::consts::TAU * 0.25 * t).sin()), 4000);
        }
        assert!((m.mean().unwrap() - 1.57).abs() < 1e-9, "{}", m.mean().unwrap());
    }

    #[test]
    fn stays_exact_over_long_runs() {
        let mut m = PeriodMean::new(100);
        for k in 0..1_000_000u64 {
            m.push(1e6 + (k % 13) as f64 * 0.1, 100);
        }
        // The last 100 samples: k = 999_900..1_000_000.
        let expect: f64 = (999_900..1_000_000u64).map(|k| 1e6 + (k % 13) as f64 * 0.1).sum::<f64>() / 100.0;
        assert!((m.mean().unwrap() - expect).abs() < 1e-8, "{} vs {expect}", m.mean().unwrap());
    }
}

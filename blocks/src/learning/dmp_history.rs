//! The periodic DMP's history of its learning samples, for replaying the last period of the
//! demonstration at a corrected `Omega` ([`super::periodic_dmp`], "Replay after a phase slip").
//!
//! One [`LearnSample`] per learning step (the filter window's centre sample): the smoothed
//! position, velocity and acceleration of eq. (15) (which does not depend on `Omega`), the
//! canonical phase it was learned at (unwrapped) and the gate `1 - kappa`. A fixed ring,
//! allocated once: pushing and reading never allocate.

/// One learning step's sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LearnSample {
    /// Smoothed position, velocity, acceleration (m, m/s, m/s^2) per axis.
    pub pva: [[f64; 3]; 3],
    /// Canonical phase of the sample, unwrapped (rad).
    pub theta: f64,
    /// Gate `1 - kappa` of eq. (14) at the step (0: only eq. (13) ran).
    pub gate: f64,
}

/// A ring of the last `capacity` [`LearnSample`]s, one per tick.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnHistory {
    ring: Vec<LearnSample>,
    /// Index of the newest sample.
    head: usize,
    /// Samples held (saturates at the capacity).
    len: usize,
}

impl LearnHistory {
    /// An empty history of `capacity` samples (at least 1).
    pub fn new(capacity: usize) -> Self {
        Self { ring: vec![LearnSample::default(); capacity.max(1)], head: 0, len: 0 }
    }

    /// Forgets every sample (a gap in the learning: `hold`, a too slow `Omega`).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends the newest sample (overwriting the oldest once full).
    pub fn push(&mut self, s: LearnSample) {
        self.head = (self.head + 1) % self.ring.len();
        self.ring[self.head] = s;
        self.len = (self.len + 1).min(self.ring.len());
    }

    fn index(&self, age: usize) -> usize {
        debug_assert!(age < self.len);
        (self.head + self.ring.len() - age) % self.ring.len()
    }

    /// The sample `age` steps old (0: the newest); `age < len()`.
    pub fn get(&self, age: usize) -> &LearnSample {
        &self.ring[self.index(age)]
    }

    /// The sample `age` steps old, mutable; `age < len()`.
    pub fn get_mut(&mut self, age: usize) -> &mut LearnSample {
        let i = self.index(age);
        &mut self.ring[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_newest_samples_in_order() {
        let mut h = LearnHistory::new(3);
        assert!(h.is_empty());
        for k in 0..5 {
            h.push(LearnSample { theta: k as f64, ..Default::default() });
        }
        assert_eq!(h.len(), 3);
        assert_eq!([h.get(0).theta, h.get(1).theta, h.get(2).theta], [4.0, 3.0, 2.0]);
        h.get_mut(1).theta = 9.0;
        assert_eq!(h.get(1).theta, 9.0);
        h.clear();
        assert!(h.is_empty());
    }
}

//! `pa-graph run --realtime`: ticks paced to the wall clock, and how late they started.

use std::time::{Duration, Instant};

/// Paces ticks to the wall clock: tick `k` starts no earlier than `k dt` after the first.
pub struct Pacer {
    start: Option<Instant>,
    dt: f64,
    /// Lateness of each tick's start (s), preallocated for the whole run.
    late: Vec<f64>,
}

impl Pacer {
    /// A pacer for `ticks` ticks of `dt` seconds.
    pub fn new(dt: f64, ticks: u64) -> Self {
        Self { start: None, dt, late: Vec::with_capacity(usize::try_from(ticks).unwrap_or(0)) }
    }

    /// Waits until tick `k`'s wall time, then notes how late it is.
    pub fn wait(&mut self, k: u64) {
        let start = *self.start.get_or_insert_with(Instant::now);
        let target = start + Duration::from_secs_f64(k as f64 * self.dt);
        let now = Instant::now();
        if target > now {
            std::thread::sleep(target - now);
        }
        let late = Instant::now().saturating_duration_since(target).as_secs_f64();
        if self.late.len() < self.late.capacity() {
            self.late.push(late);
        }
    }

    /// Lateness p50, p99 and max (s), `None` before any tick.
    pub fn lateness(&self) -> Option<(f64, f64, f64)> {
        if self.late.is_empty() {
            return None;
        }
        let mut v = self.late.clone();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Some((at(0.5), at(0.99), v[v.len() - 1]))
    }

    /// The report line printed at the end of a `--realtime` run.
    pub fn report(&self) -> String {
        match self.lateness() {
            Some((p50, p99, max)) => format!(
                "realtime: {} ticks at {} Hz, tick lateness p50 {:.1} us, p99 {:.1} us, max {:.1} us",
                self.late.len(),
                1.0 / self.dt,
                p50 * 1e6,
                p99 * 1e6,
                max * 1e6
            ),
            None => "realtime: no tick ran".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_wait_for_their_wall_time() {
        let mut p = Pacer::new(0.002, 20);
        let t0 = Instant::now();
        for k in 0..20 {
            p.wait(k);
        }
        assert!(t0.elapsed() >= Duration::from_millis(38), "{:?}", t0.elapsed());
        let (p50, p99, max) = p.lateness().unwrap();
        assert!(p50 <= p99 && p99 <= max && p50 >= 0.0);
    }
}

//! The arm's slowly varying dynamics along the integrated trajectory: the mass matrix
//! `M` (its lower triangle, what the Cholesky factor reads), the gravity torques `g` and
//! the velocity product `C q̇` at the last sub-step boundaries, extrapolated in time to a
//! sub-step's midpoint and end (the RK4 stages 2 to 4, see [`ArmSim`](super::integrate::ArmSim)).
//!
//! Each boundary's values are exact (the kinematics, mass matrix and bias at the end state
//! of a sub-step are computed anyway: the next sub-step's first stage). The extrapolation
//! is the quadratic through the newest three boundaries at their (possibly unequal)
//! times, so its error at `x` after the newest is `ω(x) y'''/6` with
//! `ω(x) = x (x - t_1) (x - t_2)` (`t_1`, `t_2 < 0` the older boundaries' times):
//! [`SlowHistory::error_scale`] gives `ω(h/2) / ω(h)`, with which the error at the sub-step's
//! end, measured against the exact values there, estimates the midpoint's.
//!
//! A ring of boundaries with room for a whole step's sub-steps beyond the three it needs,
//! so that a step redone from its start ([`SlowHistory::rollback`]) finds its start's
//! boundaries untouched. No allocation after [`SlowHistory::new`].

/// Boundaries kept: the three the extrapolation reads and one step's sub-steps.
const SLOTS: usize = 3 + super::step_size::MAX_SUBSTEPS;

/// The last sub-step boundaries' `M`, `g`, `C q̇ + g` and spacing.
#[derive(Clone, Debug)]
pub struct SlowHistory {
    n: usize,
    /// Per slot: `M` (n x n, column-major, the lower triangle kept), then `g` (n), then `C q̇` (n).
    data: Vec<f64>,
    /// Per slot: the time since the previous slot (s).
    gap: Vec<f64>,
    /// The newest slot.
    head: usize,
    /// Valid consecutive slots, newest first (at most `SLOTS`).
    len: usize,
    /// `head` and `len` at [`SlowHistory::mark`].
    marked: (usize, usize),
}

impl SlowHistory {
    /// An empty history for an `n`-joint arm.
    pub fn new(n: usize) -> Self {
        Self { n, data: vec![0.0; SLOTS * (n * n + 2 * n)], gap: vec![0.0; SLOTS], head: 0, len: 0, marked: (0, 0) }
    }

    fn width(&self) -> usize {
        self.n * self.n + 2 * self.n
    }

    /// Forgets every boundary (the trajectory is not smooth across what comes next).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Remembers the present boundaries (the start of a step).
    pub fn mark(&mut self) {
        self.marked = (self.head, self.len);
    }

    /// Back to the boundaries of the last [`SlowHistory::mark`] (a step redone from its start).
    pub fn rollback(&mut self) {
        (self.head, self.len) = self.marked;
    }

    /// A new boundary `gap` seconds after the newest (any `gap` if there is none): the mass
    /// matrix `m`, `g` and the bias `C q̇ + g` there.
    pub fn push(&mut self, gap: f64, m: &[f64], g: &[f64], bias: &[f64]) {
        let (n, w) = (self.n, self.width());
        self.head = (self.head + 1) % SLOTS;
        self.len = (self.len + 1).min(SLOTS);
        self.gap[self.head] = gap;
        let slot = &mut self.data[self.head * w..(self.head + 1) * w];
        slot[..n * n].copy_from_slice(&m[..n * n]);
        slot[n * n..n * n + n].copy_from_slice(&g[..n]);
        for (cv, (b, g)) in slot[n * n + n..].iter_mut().zip(bias.iter().zip(g)) {
            *cv = b - g;
        }
    }

    /// The newest three slots, newest first, and the two older ones' times (s, < 0).
    fn nodes(&self) -> Option<([usize; 3], f64, f64)> {
        if self.len < 3 {
            return None;
        }
        let s0 = self.head;
        let s1 = (s0 + SLOTS - 1) % SLOTS;
        let s2 = (s1 + SLOTS - 1) % SLOTS;
        let t1 = -self.gap[s0];
        let t2 = t1 - self.gap[s1];
        (t2 < t1 && t1 < 0.0).then_some(([s0, s1, s2], t1, t2))
    }

    /// True if there are three boundaries to extrapolate from.
    pub fn ready(&self) -> bool {
        self.nodes().is_some()
    }

    /// `ω(h/2) / ω(h)`: the extrapolation's error at the midpoint over its error at the
    /// end of a sub-step of `h` (for a constant third derivative); `None` if not [`ready`](Self::ready).
    pub fn error_scale(&self, h: f64) -> Option<f64> {
        let (_, t1, t2) = self.nodes()?;
        let omega = |x: f64| x * (x - t1) * (x - t2);
        Some(omega(0.5 * h) / omega(h))
    }

    /// The quadratic extrapolation to `x` seconds after the newest boundary of `M` (its
    /// lower triangle), `g` and `C q̇` into `m`, `g`, `cv`; false (nothing written) if not
    /// [`ready`](Self::ready).
    pub fn extrapolate(&self, x: f64, m: &mut [f64], g: &mut [f64], cv: &mut [f64]) -> bool {
        // The LWR's 7 joints at a compile-time size (the loops unrolled), the same body.
        match self.n {
            7 => self.extrapolate_n(x, m, g, cv, 7),
            n => self.extrapolate_n(x, m, g, cv, n),
        }
    }

    /// [`SlowHistory::extrapolate`] to the midpoint `h/2` into `mid` and to the end `h` into
    /// `end` (each `[m, g, cv]`) of a sub-step of `h`, in one pass.
    pub fn extrapolate_mid_end(&self, h: f64, mid: [&mut [f64]; 3], end: [&mut [f64]; 3]) -> bool {
        match self.n {
            7 => self.mid_end_n(h, mid, end, 7),
            n => self.mid_end_n(h, mid, end, n),
        }
    }

    #[inline(always)]
    fn mid_end_n(&self, h: f64, mid: [&mut [f64]; 3], end: [&mut [f64]; 3], n: usize) -> bool {
        let Some(([s0, s1, s2], t1, t2)) = self.nodes() else {
            return false;
        };
        let weights = |x: f64| {
            let w0 = (x - t1) * (x - t2) / (t1 * t2);
            let w1 = x * (x - t2) / (t1 * (t1 - t2));
            let w2 = x * (x - t1) / (t2 * (t2 - t1));
            (w0, w1, w2)
        };
        let ((a0, a1, a2), (b0, b1, b2)) = (weights(0.5 * h), weights(h));
        let w = n * n + 2 * n;
        let (a, b, c) = (&self.data[s0 * w..][..w], &self.data[s1 * w..][..w], &self.data[s2 * w..][..w]);
        let [mm, mg, mc] = mid;
        let [em, eg, ec] = end;
        let (mm, em) = (&mut mm[..n * n], &mut em[..n * n]);
        for j in 0..n {
            for i in j..n {
                let k = i + n * j;
                mm[k] = a0 * a[k] + a1 * b[k] + a2 * c[k];
                em[k] = b0 * a[k] + b1 * b[k] + b2 * c[k];
            }
        }
        for i in 0..n {
            let (kg, kc) = (n * n + i, n * n + n + i);
            mg[i] = a0 * a[kg] + a1 * b[kg] + a2 * c[kg];
            eg[i] = b0 * a[kg] + b1 * b[kg] + b2 * c[kg];
            mc[i] = a0 * a[kc] + a1 * b[kc] + a2 * c[kc];
            ec[i] = b0 * a[kc] + b1 * b[kc] + b2 * c[kc];
        }
        true
    }

    #[inline(always)]
    fn extrapolate_n(&self, x: f64, m: &mut [f64], g: &mut [f64], cv: &mut [f64], n: usize) -> bool {
        let Some(([s0, s1, s2], t1, t2)) = self.nodes() else {
            return false;
        };
        // Lagrange weights of the nodes 0, t1, t2 at x.
        let w0 = (x - t1) * (x - t2) / (t1 * t2);
        let w1 = x * (x - t2) / (t1 * (t1 - t2));
        let w2 = x * (x - t1) / (t2 * (t2 - t1));
        let w = n * n + 2 * n;
        let (a, b, c) = (&self.data[s0 * w..][..w], &self.data[s1 * w..][..w], &self.data[s2 * w..][..w]);
        let at = |k: usize| w0 * a[k] + w1 * b[k] + w2 * c[k];
        let m = &mut m[..n * n];
        for j in 0..n {
            for i in j..n {
                m[i + n * j] = at(i + n * j);
            }
        }
        for i in 0..n {
            g[i] = at(n * n + i);
            cv[i] = at(n * n + n + i);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic in time is extrapolated exactly from unequal gaps; a cubic's error
    /// at h/2 is `error_scale` times its error at h; a rollback restores the boundaries.
    #[test]
    fn quadratics_exact_cubics_scaled_rollback_restores() {
        let n = 1;
        let mut h = SlowHistory::new(n);
        let quad = |t: f64| 1.0 + 2.0 * t - 30.0 * t * t;
        let cubic = |t: f64| 5e4 * t * t * t;
        let (mut t, gaps) = (0.0, [1e-3, 1e-3, 5e-4]);
        h.push(0.0, &[quad(t)], &[cubic(t)], &[0.0]);
        assert!(!h.ready());
        for g in gaps {
            t += g;
            h.push(g, &[quad(t)], &[cubic(t)], &[0.0]);
        }
        assert!(h.ready());
        let (mut m, mut g, mut b) = ([0.0], [0.0], [0.0]);
        let step = 2.5e-4;
        assert!(h.extrapolate(0.5 * step, &mut m, &mut g, &mut b));
        assert!((m[0] - quad(t + 0.5 * step)).abs() < 1e-12);
        let err_mid = cubic(t + 0.5 * step) - g[0];
        h.extrapolate(step, &mut m, &mut g, &mut b);
        let err_end = cubic(t + step) - g[0];
        assert!(err_mid.abs() > 0.0 && (err_mid - h.error_scale(step).unwrap() * err_end).abs() < 1e-9 * err_mid.abs());
        h.mark();
        h.push(step, &[9.0], &[9.0], &[9.0]);
        h.rollback();
        h.extrapolate(0.5 * step, &mut m, &mut g, &mut b);
        assert!((m[0] - quad(t + 0.5 * step)).abs() < 1e-12);
        // Both at once: the same numbers as one at a time.
        let (mut m2, mut g2, mut b2, mut m3, mut g3, mut b3) = ([0.0], [0.0], [0.0], [0.0], [0.0], [0.0]);
        assert!(h.extrapolate_mid_end(step, [&mut m2, &mut g2, &mut b2], [&mut m3, &mut g3, &mut b3]));
        h.extrapolate(0.5 * step, &mut m, &mut g, &mut b);
        assert_eq!((m, g, b), (m2, g2, b2));
        h.extrapolate(step, &mut m, &mut g, &mut b);
        assert_eq!((m, g, b), (m3, g3, b3));
        h.clear();
        assert!(!h.ready() && !h.extrapolate(step, &mut m, &mut g, &mut b));
    }
}

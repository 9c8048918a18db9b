//! Periodic basis functions and the per-kernel recursive least squares of
//! eqs. (12)-(13), shared by `periodic_dmp` (eqs. 10-15) and `force_rbf`
//! (eqs. 16-17). Pure math, no engine types.
//!
//! # Basis (Sec. II-D)
//! `Psi_j(Phi) = exp(h (cos(Phi - c_j) - 1))`, `j = 1..N`, with the centres evenly
//! spaced over one period, `c_j = 2 pi (j - 1) / N`, and one width `h` for all
//! kernels. Near its centre a kernel is a Gaussian in the phase with standard
//! deviation `1/sqrt(h)` rad.
//!
//! The paper fixes `N = 30` and leaves `h` open; `h = 2.5 N` is the common choice
//! of the periodic-DMP literature. With the per-kernel regression below each weight
//! converges to the `Psi_j`-weighted mean of its target, so the reproduced
//! function is the target smoothed twice by the kernel: the bias grows as `h`
//! shrinks, while a large `h` leaves a ripple between the centres. Numbers
//! (computed offline from converged per-kernel means; RMS error per unit amplitude
//! on one axis):
//!
//! | `h` | DMP position, circle (1st harmonic) | DMP position, 2nd harmonic | RBF output, 1st harmonic |
//! |---|---|---|---|
//! | 75 (2.5 N) | 0.94 % | 3.7 % | 0.95 % |
//! | 150 (5 N) | 0.49 % | 1.9 % | 1.1 % |
//! | 300 (10 N) | 0.37 % | 1.2 % | 2.4 % |
//!
//! The DMP position passes the forcing through the second-order transformation
//! system (10)-(11), which smooths the ripple; the force RBF output (16) does not.
//! Online, with `lambda = 0.999` per tick at 1 kHz, the kernels visited when
//! `kappa` jumps to 1 freeze mid-visit (the previous visit weighs only
//! `lambda^(T/dt)`, 8 % at 0.4 Hz), which adds error near that phase. Simulated
//! `periodic_dmp`, 0.1 m circle, 5 periods at `kappa = 0` then `kappa = 1`, RMS of
//! `|p_d - p|` over the next 3 periods:
//!
//! | `h` | 0.25 Hz | 0.4 Hz | 0.8 Hz | figure-8 0.15 x 0.075 m, 0.4 Hz |
//! |---|---|---|---|---|
//! | 75 | | 1.9 mm | | 4.2 mm |
//! | 150 | 1.7 mm | 1.1 mm | 0.84 mm | 2.3 mm |
//! | 300 | 0.71 mm | 0.80 mm | 0.58 mm | 1.7 mm |
//! | 600 | 0.54 mm | 0.69 mm | 0.54 mm | 1.3 mm |
//!
//! Both `periodic_dmp` and `force_rbf` therefore default to `h = 10 N = 300` (the
//! same bases for both): the circle stays under 1 mm and a 3 N force variation is
//! reproduced to about 0.07 N. A smaller `h` for `force_rbf` alone (e.g. 100)
//! halves its ripple.
//!
//! # Per-kernel RLS (eqs. 12-13)
//! Every kernel `j` has its own scalar inverse covariance `P_j` and weight vector
//! `w_j` (one element per output axis `i`):
//! - eq. (13): `P_j <- (1/lambda) (P_j - P_j^2 / (lambda/Psi_j + P_j))`, computed
//!   in the algebraically equal, division-safe form `P_j <- P_j / (lambda + Psi_j P_j)`
//!   (no division by `Psi_j`, which underflows far from the centre);
//! - eq. (12): `w_ij <- w_ij + Psi_j P_j e_ij`, with `P_j` the value just updated;
//! - eqs. (14)/(17): `e_ij = (1 - kappa) (target_i - w_ij)`.
//!
//! The paper writes `P_j` as a 3-vector `P_{i,j}`; the recursion (13) does not
//! depend on `i`, so with equal initial values the three elements stay equal and
//! one scalar per kernel is stored.
//!
//! Far from its centre a kernel sees `Psi_j ~ 0` and (13) reduces to
//! `P_j <- P_j / lambda`: a kernel that is not visited (phase stopped, `Omega = 0`)
//! would let `P_j` grow without bound and overflow within hours. `P_j` is therefore
//! clamped to its initial value `p_max` (a standard covariance wind-up guard; it
//! never binds while the phase sweeps the period at a normal rate).
//!
//! With `kappa = 1` the error (14) is zero: the weights are not touched at all
//! (bit-identical), while `P_j` keeps following eq. (13), as in the paper.

use std::f64::consts::TAU;

/// A kernel whose exponent `h (cos(Phi - c_j) - 1)` lies more than this below the
/// largest kernel's is taken as exactly 0: it is below `exp(-50) = 2e-22` of the
/// largest, and the largest is at least `exp(-h (1 - cos(pi / N)))` (0.19 at the
/// defaults), so it changes neither sum of eqs. (10)/(16) nor an RLS step (12)-(13)
/// beyond rounding. At the defaults (`N = 30`, `h = 300`) 5 or 6 of the 30 kernels
/// are left to evaluate (the `exp` calls were 0.5 us of the wipe diagram's tick).
pub const NEGLIGIBLE: f64 = 50.0;

/// The periodic basis `Psi_j(Phi) = exp(h (cos(Phi - c_j) - 1))` with `N` evenly
/// spaced centres `c_j = 2 pi (j - 1) / N`.
///
/// `cos(Phi - c_j) = cos Phi cos c_j + sin Phi sin c_j` with the centres' cosines and
/// sines computed once: one `sin_cos` per evaluation instead of `N` cosines.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicBasis {
    centers: Vec<f64>,
    /// `(cos c_j, sin c_j)`.
    trig: Vec<(f64, f64)>,
    h: f64,
    /// Kernels on each side of the nearest centre that can lie within `NEGLIGIBLE` of
    /// the largest ([`Self::eval`] computes only these); `None`: all of them can.
    reach: Option<usize>,
}

impl PeriodicBasis {
    /// `n` kernels of width `h` (both must be positive; callers validate).
    pub fn new(n: usize, h: f64) -> Self {
        let centers: Vec<f64> = (0..n).map(|j| TAU * j as f64 / n as f64).collect();
        let trig = centers.iter().map(|c| (c.cos(), c.sin())).collect();
        Self { centers, trig, h, reach: reach(n, h) }
    }

    /// Number of kernels `N`.
    pub fn len(&self) -> usize {
        self.centers.len()
    }

    /// True if there is no kernel.
    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Kernel width `h`.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Kernel centres `c_j` (rad).
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// Writes `Psi_j(phi)` for every kernel into `psi` (length `N`). A kernel below
    /// `exp(-NEGLIGIBLE)` times the largest one is written as 0 without calling `exp`
    /// (see [`NEGLIGIBLE`]). Returns the [`Window`] of kernels outside which every
    /// `Psi_j` is exactly 0.
    ///
    /// Only the `2 reach + 1` kernels around the centre nearest `phi` are computed (see
    /// [`reach`]); the others are written as 0, which the full computation gives them too,
    /// so the result is the same bit for bit (the largest kernel is among the computed
    /// ones, and the same numbers are compared with the same threshold).
    pub fn eval(&self, phi: f64, psi: &mut [f64]) -> Window {
        let n = self.trig.len();
        let window = match self.reach {
            Some(r) if phi.abs() < PHI_WINDOWED => Some(r),
            _ => None,
        };
        let Some(r) = window else {
            self.eval_all(phi, psi);
            return Window::all(n);
        };
        let (sin, cos) = phi.sin_cos();
        psi.fill(0.0);
        let psi = &mut psi[..n];
        // The nearest centre, from an integer-valued float of magnitude below
        // `PHI_WINDOWED N / 2 pi` (exact as an integer); the window wraps around the period
        // in at most two contiguous runs of kernels.
        let nearest = ((phi * n as f64 / TAU).round() as i64).rem_euclid(n as i64) as usize;
        let start = if nearest >= r { nearest - r } else { nearest + n - r };
        let win = Window { start, len: 2 * r + 1 };
        let mut top = f64::NEG_INFINITY;
        for run in win.runs(n) {
            for (p, (cos_c, sin_c)) in psi[run.clone()].iter_mut().zip(&self.trig[run]) {
                let cos_diff = cos * cos_c + sin * sin_c; // cos(Phi - c_j)
                let e = self.h * (cos_diff - 1.0);
                *p = e;
                top = top.max(e);
            }
        }
        for run in win.runs(n) {
            for p in &mut psi[run] {
                *p = if *p >= top - NEGLIGIBLE { exp_out_of_line(*p) } else { 0.0 };
            }
        }
        win
    }

    /// [`Self::eval`] computing every kernel.
    fn eval_all(&self, phi: f64, psi: &mut [f64]) {
        let (sin, cos) = phi.sin_cos();
        let mut top = f64::NEG_INFINITY;
        for (p, (cos_c, sin_c)) in psi.iter_mut().zip(&self.trig) {
            let cos_diff = cos * cos_c + sin * sin_c; // cos(Phi - c_j)
            *p = self.h * (cos_diff - 1.0);
            top = top.max(*p);
        }
        for p in psi.iter_mut() {
            *p = if *p >= top - NEGLIGIBLE { p.exp() } else { 0.0 };
        }
    }
}

/// `e.exp()`, called out of line: inlined, the compiler evaluated `exp` on two kernels at once
/// and kept the results of those above the cut, i.e. it called `exp` for the kernels it
/// cuts too (`wipe.yaml`, `h = 150`: 8.6 calls per evaluation, 7.7 kept). The value is the
/// same call's.
#[inline(never)]
fn exp_out_of_line(e: f64) -> f64 {
    e.exp()
}

/// The kernels `start, start + 1, ...` (`len` of them, wrapping around the period) outside
/// which a [`PeriodicBasis::eval`] left every activation exactly 0: the sums of eqs. (10)/(16)
/// and the weight steps of eq. (12) need visit only these (the others add exactly nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    start: usize,
    len: usize,
}

impl Window {
    /// All `n` kernels.
    pub fn all(n: usize) -> Self {
        Self { start: 0, len: n }
    }

    /// The window's kernels of a basis of `n` as two runs of ascending indices, the first
    /// run's before the second's (so `j` ascends over both): `[start, start + len)` and an
    /// empty one, or, wrapped, `[0, start + len - n)` and `[start, n)`.
    pub fn runs(self, n: usize) -> [std::ops::Range<usize>; 2] {
        let end = self.start + self.len.min(n);
        if end <= n {
            [self.start..end, n..n]
        } else {
            [0..end - n, self.start..n]
        }
    }

    /// The kernels of a basis of `n` outside the window, as two runs of ascending indices
    /// (either may be empty).
    pub fn outside(self, n: usize) -> [std::ops::Range<usize>; 2] {
        let end = self.start + self.len.min(n);
        if end <= n {
            [0..self.start, end..n]
        } else {
            [end - n..self.start, n..n]
        }
    }

    /// True if kernel `j` lies in the window of a basis of `n`.
    pub fn contains(self, j: usize, n: usize) -> bool {
        (j + n - self.start) % n < self.len
    }
}

/// `|Phi|` below which [`PeriodicBasis::eval`] computes only the window of kernels
/// around the nearest centre (the nearest centre found from `Phi / (2 pi / N)` to far
/// better than [`WINDOW_SLACK`]); larger phases (not wrapped) take every kernel.
const PHI_WINDOWED: f64 = 1e3;

/// Angle (rad) by which the window's bound is widened: the nearest centre's distance
/// and the kernels' distances are taken this much worse than exact, which covers the
/// rounding of `Phi / (2 pi / N)` and of `cos(Phi - c_j)` (`h` times 1e-16) many times over.
const WINDOW_SLACK: f64 = 1e-6;

/// The kernels on each side of the centre nearest a phase that can lie within
/// `NEGLIGIBLE` of the largest kernel, `None` if the window would hold all `n`. With
/// spacing `s = 2 pi / n`, the largest kernel is at most `s/2` from the phase, and the
/// kernel `m` centres away from the nearest one at least `(m - 1/2) s`: its exponent is
/// at least `h (cos(s/2) - cos((m - 1/2) s))` below the largest. At `n = 30`: 4 per
/// side for `h = 150`, 3 for `h = 300` (9 and 7 of the 30 computed).
fn reach(n: usize, h: f64) -> Option<usize> {
    if n < 3 || !(h.is_finite() && h > 0.0) {
        return None;
    }
    let s = TAU / n as f64;
    let near = (0.5 * s + WINDOW_SLACK).cos();
    let mut r = 0;
    loop {
        let m = r + 1;
        let far = ((m as f64 - 0.5) * s - WINDOW_SLACK).clamp(0.0, std::f64::consts::PI).cos();
        if h * (near - far) > NEGLIGIBLE * (1.0 + 1e-9) {
            break;
        }
        r = m;
        if 2 * r + 1 >= n {
            return None;
        }
    }
    Some(r)
}

/// A [`PeriodicBasis`] with the activations at the last phase it was evaluated at:
/// asking again for the same phase (the two middle stages of an RK4 step, the output
/// and the learning step of one tick) returns them without recomputing
/// (bit-identical).
#[derive(Clone, Debug, PartialEq)]
pub struct CachedBasis {
    basis: PeriodicBasis,
    phi: Option<f64>,
    psi: Vec<f64>,
    /// The kernels outside which `psi` is 0.
    win: Window,
}

impl CachedBasis {
    /// Caches `basis`'s activations.
    pub fn new(basis: PeriodicBasis) -> Self {
        let n = basis.len();
        Self { basis, phi: None, psi: vec![0.0; n], win: Window::all(n) }
    }

    /// The basis.
    pub fn basis(&self) -> &PeriodicBasis {
        &self.basis
    }

    /// `Psi_j(phi)` for every kernel.
    pub fn eval(&mut self, phi: f64) -> &[f64] {
        self.activations(phi).0
    }

    /// `Psi_j(phi)` for every kernel and the [`Window`] outside which they are 0.
    pub fn activations(&mut self, phi: f64) -> (&[f64], Window) {
        if self.phi != Some(phi) {
            self.win = self.basis.eval(phi, &mut self.psi);
            self.phi = Some(phi);
        }
        (&self.psi, self.win)
    }
}

/// The three axes' sums of eqs. (10)/(16) over the kernels of `runs` (`j` ascending):
/// `(sum_j Psi_j, [sum_j w_ij Psi_j])`, the kernels with `Psi_j == 0` skipped. The rows of
/// the axis-major `w` are split once (no index arithmetic or bounds check per kernel).
fn mix3(psi: &[f64], w: &[f64], runs: [std::ops::Range<usize>; 2]) -> (f64, [f64; 3]) {
    let n = psi.len();
    let (w0, rest) = w.split_at(n);
    let (w1, w2) = rest.split_at(n);
    let mut sum = -0.0;
    let mut acc = [-0.0f64; 3];
    for run in runs {
        let ws = w0[run.clone()].iter().zip(&w1[run.clone()]).zip(&w2[run.clone()]);
        for (&p, ((a, b), c)) in psi[run].iter().zip(ws) {
            if p != 0.0 {
                sum += p;
                acc[0] += a * p;
                acc[1] += b * p;
                acc[2] += c * p;
            }
        }
    }
    (sum, acc)
}

/// [`normalized_mix`] visiting only the kernels of `win` (every `Psi_j` outside it is 0),
/// bit for bit its result: the same kernels added in the same order (`j` ascending over the
/// window's two runs).
pub fn normalized_mix_in(psi: &[f64], win: Window, w: &[f64], out: &mut [f64]) {
    let n = psi.len();
    if out.len() != 3 || w.len() < 3 * n {
        normalized_mix(psi, w, out);
        return;
    }
    let (sum, acc) = mix3(psi, w, win.runs(n));
    if sum > f64::MIN_POSITIVE {
        for (o, a) in out.iter_mut().zip(&acc) {
            *o = a / sum;
        }
    } else {
        normalized_mix(psi, w, out); // every kernel underflowed: its fallback
    }
}

/// The normalised mixture `sum_j w_ij Psi_j / sum_j Psi_j` of eqs. (10) and (16),
/// for every axis `i`. `w` is axis-major (`w[i * N + j]`), `out` has one element
/// per axis. If every `Psi_j` underflowed to zero (only possible with a very large
/// `h`), the weight of the largest kernel is returned instead of `0/0`.
///
/// Kernels with `Psi_j == 0` (those [`PeriodicBasis::eval`] cuts as negligible, 24 of
/// the 30 at the defaults) are skipped: they add exactly zero to every sum, and the
/// others are added in the same order (`j` ascending), so the result is the full
/// sums' bit for bit. Up to [`MIX_AXES`] axes are summed in one pass over the kernels
/// (independent sums: their additions overlap instead of queueing one after another).
pub fn normalized_mix(psi: &[f64], w: &[f64], out: &mut [f64]) {
    let n = psi.len();
    let dim = out.len();
    let mut sum = -0.0;
    if dim == 3 && w.len() >= 3 * n {
        // The DMP's and the force profile's three axes: the same additions in the same
        // order as the general branch below.
        let acc;
        (sum, acc) = mix3(psi, w, Window::all(n).runs(n));
        if sum > f64::MIN_POSITIVE {
            for (o, a) in out.iter_mut().zip(&acc) {
                *o = a / sum;
            }
            return;
        }
    } else if dim <= MIX_AXES {
        let mut acc = [-0.0f64; MIX_AXES];
        for (j, &p) in psi.iter().enumerate() {
            if p != 0.0 {
                sum += p;
                for (i, a) in acc[..dim].iter_mut().enumerate() {
                    *a += w[i * n + j] * p;
                }
            }
        }
        if sum > f64::MIN_POSITIVE {
            for (o, a) in out.iter_mut().zip(&acc) {
                *o = a / sum;
            }
            return;
        }
    } else {
        sum = psi.iter().sum();
        if sum > f64::MIN_POSITIVE {
            for (i, o) in out.iter_mut().enumerate() {
                let wi = &w[i * n..(i + 1) * n];
                *o = wi.iter().zip(psi).map(|(w, p)| w * p).sum::<f64>() / sum;
            }
            return;
        }
    }
    let mut best = 0;
    for (j, p) in psi.iter().enumerate() {
        if *p > psi[best] {
            best = j;
        }
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = w[i * n + best];
    }
}

/// Most axes [`normalized_mix`] sums in one pass (the DMP's and the force profile's 3).
pub const MIX_AXES: usize = 4;

/// Per-kernel recursive least squares with forgetting factor, eqs. (12)-(13),
/// learning `dim` outputs on `n` kernels. See the module documentation.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelRls {
    dim: usize,
    n: usize,
    /// Weights, axis-major: `w[i * n + j]` is `w_ij`.
    w: Vec<f64>,
    /// Inverse covariance `P_j`, one per kernel.
    p: Vec<f64>,
    lambda: f64,
    p_max: f64,
}

impl KernelRls {
    /// `dim` outputs on `n` kernels, forgetting factor `lambda` in (0, 1], initial
    /// (and maximal) inverse covariance `p0 > 0`, weights zero.
    pub fn new(dim: usize, n: usize, lambda: f64, p0: f64) -> Self {
        Self { dim, n, w: vec![0.0; dim * n], p: vec![p0; n], lambda, p_max: p0 }
    }

    /// Number of outputs.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Sets the forgetting factor of the next updates (in (0, 1]).
    pub fn set_lambda(&mut self, lambda: f64) {
        self.lambda = lambda;
    }

    /// One RLS step with basis activations `psi` (length `n`), target `target`
    /// (length `dim`) and gate `gate = 1 - kappa` in [0, 1]: eq. (13) for every
    /// `P_j`, then eq. (12) with the gated error (14)/(17). With `gate == 0` the
    /// weights are left untouched.
    pub fn update(&mut self, psi: &[f64], target: &[f64], gate: f64) {
        self.update_in(psi, Window::all(self.n), target, gate);
    }

    /// [`Self::update`] with every `Psi_j` outside `win` 0, bit for bit its result: eq. (13)
    /// for every kernel in one pass (no branch: a kernel's `P_j` and weights depend on no
    /// other kernel's), then eq. (12) for the window's kernels only (a kernel with
    /// `Psi_j == 0` adds exactly zero to its weights).
    pub fn update_in(&mut self, psi: &[f64], win: Window, target: &[f64], gate: f64) {
        let (n, lambda, p_max) = (self.n, self.lambda, self.p_max);
        let psi = &psi[..n];
        for (pj, &psi_j) in self.p.iter_mut().zip(psi) {
            // eq. (13), as P / (lambda + Psi P), clamped against wind-up: `min(p_max)` written
            // as the comparison it is for these (never NaN: p_max for a NaN too), which the
            // compiler turns into packed divisions and minima (several kernels at once).
            let q = *pj / (lambda + psi_j * *pj);
            *pj = if q < p_max { q } else { p_max };
        }
        if gate.is_nan() || gate <= 0.0 {
            return;
        }
        if let [t0, t1, t2] = *target {
            // The DMP's and the force profile's three axes: the rows split once (no index
            // arithmetic or bounds check per kernel), the same operations as below.
            let (w0, rest) = self.w.split_at_mut(n);
            let (w1, w2) = rest.split_at_mut(n);
            for run in win.runs(n) {
                let ws = w0[run.clone()].iter_mut().zip(&mut w1[run.clone()]).zip(&mut w2[run.clone()]);
                for ((&psi_j, &pj), ((a, b), c)) in psi[run.clone()].iter().zip(&self.p[run]).zip(ws) {
                    if psi_j != 0.0 {
                        let k = psi_j * pj * gate;
                        // eqs. (12), (14)/(17)
                        *a += k * (t0 - *a);
                        *b += k * (t1 - *b);
                        *c += k * (t2 - *c);
                    }
                }
            }
            return;
        }
        for run in win.runs(n) {
            for j in run {
                let psi_j = psi[j];
                if psi_j != 0.0 {
                    let k = psi_j * self.p[j] * gate;
                    for (i, t) in target.iter().enumerate() {
                        let w = &mut self.w[i * n + j];
                        // eqs. (12), (14)/(17)
                        *w += k * (t - *w);
                    }
                }
            }
        }
    }

    /// The learned function at activations `psi`: eq. (10)'s and eq. (16)'s
    /// normalised mixture of the weights, into `out` (length `dim`).
    pub fn predict(&self, psi: &[f64], out: &mut [f64]) {
        normalized_mix(psi, &self.w, out);
    }

    /// The weights, axis-major (`w[i * n + j]`).
    pub fn weights(&self) -> &[f64] {
        &self.w
    }

    /// The inverse covariances `P_j`.
    pub fn covariances(&self) -> &[f64] {
        &self.p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_peaks_at_centres_and_is_periodic() {
        let b = PeriodicBasis::new(30, 150.0);
        let mut psi = vec![0.0; 30];
        b.eval(b.centers()[7], &mut psi);
        assert!((psi[7] - 1.0).abs() < 1e-12, "{}", psi[7]);
        assert!(psi[6] < 0.05 && psi[8] < 0.05);
        let mut psi2 = vec![0.0; 30];
        b.eval(b.centers()[7] + TAU, &mut psi2);
        for (a, c) in psi.iter().zip(&psi2) {
            assert!((a - c).abs() < 1e-12);
        }
    }

    #[test]
    fn basis_matches_the_direct_formula_and_the_cache_is_exact() {
        let b = PeriodicBasis::new(30, 150.0);
        let mut psi = vec![0.0; 30];
        let mut cached = CachedBasis::new(b.clone());
        for k in 0..1000 {
            let phi = k as f64 * 0.0137 - 1.0;
            b.eval(phi, &mut psi);
            for (p, c) in psi.iter().zip(b.centers()) {
                let direct = (150.0 * ((phi - c).cos() - 1.0)).exp();
                if *p == 0.0 {
                    // Only a negligible kernel is cut (the largest one is at most 1).
                    assert!(direct <= (-NEGLIGIBLE).exp() * (1.0 + 1e-9), "{phi} {c}: {direct} cut");
                } else {
                    assert!((p - direct).abs() <= 1e-12 * direct, "{phi} {c}: {p} vs {direct}");
                }
            }
            assert_eq!(cached.eval(phi), &psi[..]);
            assert_eq!(cached.eval(phi), &psi[..]);
        }
    }

    #[test]
    fn the_windowed_basis_is_bit_identical_to_every_kernel_computed() {
        let mut windowed_somewhere = false;
        for (n, h) in [(30, 150.0), (30, 300.0), (30, 75.0), (30, 3000.0), (10, 25.0), (7, 400.0), (64, 1e4), (30, 5.0)]
        {
            let b = PeriodicBasis::new(n, h);
            windowed_somewhere |= b.reach.is_some();
            let (mut fast, mut all) = (vec![0.0; n], vec![0.0; n]);
            for k in 0..20_000 {
                // Phases over several periods, negative too, and exactly at and between centres.
                let phi = match k % 4 {
                    0 => k as f64 * 0.00173 - 7.0,
                    1 => b.centers()[k % n],
                    2 => b.centers()[k % n] + 0.5 * TAU / n as f64,
                    _ => (k as f64 * 0.91).rem_euclid(TAU),
                };
                b.eval(phi, &mut fast);
                b.eval_all(phi, &mut all);
                for (f, a) in fast.iter().zip(&all) {
                    assert_eq!(f.to_bits(), a.to_bits(), "n {n}, h {h}, phi {phi}");
                }
            }
        }
        assert_eq!(PeriodicBasis::new(30, 150.0).reach, Some(4));
        assert_eq!(PeriodicBasis::new(30, 300.0).reach, Some(3));
        assert!(windowed_somewhere);
    }

    #[test]
    fn three_axes_mix_as_each_axis_alone_bit_for_bit() {
        let b = PeriodicBasis::new(30, 150.0);
        let mut psi = vec![0.0; 30];
        let w: Vec<f64> = (0..90).map(|k| ((k * 37 % 91) as f64 * 0.173).sin() * 12.0).collect();
        for k in 0..2000 {
            b.eval(k as f64 * 0.0071, &mut psi);
            let mut all = [0.0; 3];
            normalized_mix(&psi, &w, &mut all);
            for (i, a) in all.iter().enumerate() {
                let mut one = [0.0];
                normalized_mix(&psi, &w[i * 30..(i + 1) * 30], &mut one);
                assert_eq!(a.to_bits(), one[0].to_bits(), "axis {i}, k {k}");
            }
        }
        // Every kernel underflowed: the largest one's weights, as on the general path.
        let mut all = [0.0; 3];
        normalized_mix(&[0.0; 30], &w, &mut all);
        assert_eq!(all, [w[0], w[30], w[60]]);
    }

    #[test]
    fn p_update_matches_the_papers_form() {
        // eq. (13) as printed, against the implemented P / (lambda + Psi P).
        let (lambda, psi, p) = (0.999, 0.37, 0.8);
        let printed = (p - p * p / (lambda / psi + p)) / lambda;
        let mut rls = KernelRls::new(1, 1, lambda, 1.0);
        rls.p[0] = p;
        rls.update(&[psi], &[0.0], 0.0);
        assert!((rls.covariances()[0] - printed).abs() < 1e-15);
    }

    #[test]
    fn learns_a_constant_and_freezes_at_zero_gate() {
        let b = PeriodicBasis::new(10, 25.0);
        let mut rls = KernelRls::new(2, 10, 0.999, 1.0);
        let mut psi = vec![0.0; 10];
        for k in 0..20_000 {
            b.eval(k as f64 * 0.002, &mut psi);
            rls.update(&psi, &[3.0, -1.5], 1.0);
        }
        let mut out = [0.0; 2];
        b.eval(1.234, &mut psi);
        rls.predict(&psi, &mut out);
        assert!((out[0] - 3.0).abs() < 1e-9 && (out[1] + 1.5).abs() < 1e-9, "{out:?}");
        let w = rls.weights().to_vec();
        for k in 0..1000 {
            b.eval(k as f64 * 0.01, &mut psi);
            rls.update(&psi, &[100.0, 100.0], 0.0);
        }
        assert_eq!(rls.weights(), &w[..]);
    }

    #[test]
    fn covariance_is_bounded_when_a_kernel_is_never_visited() {
        let b = PeriodicBasis::new(30, 150.0);
        let mut rls = KernelRls::new(1, 30, 0.999, 1.0);
        let mut psi = vec![0.0; 30];
        b.eval(0.0, &mut psi);
        for _ in 0..1_000_000 {
            rls.update(&psi, &[1.0], 1.0);
        }
        assert!(rls.covariances().iter().all(|p| p.is_finite() && *p <= 1.0));
    }

    /// The dense sums of eqs. (10)/(16), every kernel added (the code before the
    /// negligible kernels were skipped).
    fn dense_mix(psi: &[f64], w: &[f64], out: &mut [f64]) {
        let n = psi.len();
        let sum: f64 = psi.iter().sum();
        for (i, o) in out.iter_mut().enumerate() {
            *o = w[i * n..(i + 1) * n].iter().zip(psi).map(|(w, p)| w * p).sum::<f64>() / sum;
        }
    }

    #[test]
    fn mix_skipping_zero_kernels_is_bit_identical_to_the_dense_sums() {
        let b = PeriodicBasis::new(30, 300.0);
        let mut psi = vec![0.0; 30];
        for dim in [1, 3, MIX_AXES, MIX_AXES + 2] {
            let w: Vec<f64> = (0..dim * 30).map(|k| ((k * 7919) % 1000) as f64 * 0.01 - 4.0).collect();
            let (mut fast, mut dense) = (vec![0.0; dim], vec![0.0; dim]);
            for k in 0..2000 {
                b.eval(k as f64 * 0.00731, &mut psi);
                assert!(psi.iter().filter(|p| **p == 0.0).count() > 20);
                normalized_mix(&psi, &w, &mut fast);
                dense_mix(&psi, &w, &mut dense);
                for (f, d) in fast.iter().zip(&dense) {
                    assert_eq!(f.to_bits(), d.to_bits(), "dim {dim}, k {k}");
                }
            }
        }
    }

    /// The former [`KernelRls::update`]: eq. (13) and eq. (12) for each kernel in turn, every
    /// kernel visited.
    fn dense_update(rls: &mut KernelRls, psi: &[f64], target: &[f64], gate: f64) {
        let n = rls.n;
        for (j, (pj, &psi_j)) in rls.p.iter_mut().zip(psi).enumerate() {
            *pj = (*pj / (rls.lambda + psi_j * *pj)).min(rls.p_max);
            if gate > 0.0 && psi_j != 0.0 {
                let k = psi_j * *pj * gate;
                for (i, t) in target.iter().enumerate() {
                    let w = &mut rls.w[i * n + j];
                    *w += k * (t - *w);
                }
            }
        }
    }

    #[test]
    fn the_window_holds_every_nonzero_kernel_and_its_sums_and_steps_are_the_dense_ones() {
        for (n, h) in [(30, 300.0), (30, 150.0), (10, 25.0), (30, 5.0)] {
            let b = PeriodicBasis::new(n, h);
            let mut psi = vec![0.0; n];
            for dim in [3, 2] {
                let (mut fast, mut dense) = (KernelRls::new(dim, n, 0.999, 1.0), KernelRls::new(dim, n, 0.999, 1.0));
                for k in 0..5000 {
                    let phi = match k % 3 {
                        0 => k as f64 * 0.0173 - 3.0,
                        1 => b.centers()[k % n],
                        _ => TAU - 1e-12 * k as f64,
                    };
                    let win = b.eval(phi, &mut psi);
                    // Every kernel outside the window is exactly 0, the runs and the outside
                    // partition the kernels, each run ascending.
                    let mut seen = vec![0; n];
                    for run in win.runs(n).into_iter().chain(win.outside(n)) {
                        run.for_each(|j| seen[j] += 1);
                    }
                    assert!(seen.iter().all(|c| *c == 1), "n {n}, phi {phi}: {seen:?}");
                    for (j, p) in psi.iter().enumerate() {
                        assert!(win.contains(j, n) || *p == 0.0, "n {n}, phi {phi}, kernel {j}");
                    }
                    let target: Vec<f64> = (0..dim).map(|i| (k as f64 * 0.37 + i as f64).sin()).collect();
                    let gate = [1.0, 0.3, 0.0][k % 3];
                    fast.update_in(&psi, win, &target, gate);
                    dense_update(&mut dense, &psi, &target, gate);
                    assert_eq!(fast, dense, "n {n}, dim {dim}, k {k}");
                    let (mut a, mut d) = ([0.0; 3], [0.0; 3]);
                    normalized_mix_in(&psi, win, fast.weights(), &mut a[..dim]);
                    dense_mix(&psi, dense.weights(), &mut d[..dim]);
                    assert_eq!(a.map(f64::to_bits), d.map(f64::to_bits), "n {n}, dim {dim}, k {k}");
                }
            }
        }
    }

    #[test]
    fn mix_survives_underflow() {
        let w = [1.0, 2.0, 3.0];
        let mut out = [0.0];
        normalized_mix(&[0.0, 0.0, 0.0], &w, &mut out);
        assert_eq!(out[0], 1.0);
        normalized_mix(&[0.0, 1e-320, 0.0], &w, &mut out);
        assert!(out[0].is_finite());
    }
}

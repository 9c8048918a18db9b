//! The Cartesian (task-space) inertia `Λ = (J M^{-1} J^T)^{-1}` at the tool tip,
//! the critical damping of eq. (19) it gives with the stiffness, and solves with the
//! joint mass matrix `M`, all without allocating: the buffers are sized once for `n`
//! joints.
//!
//! `Λ` sets the critical damping of eq. (19) (see [`super::gains`]) and the
//! dynamically consistent null-space projector (see [`super::null_space`]).
//!
//! **One eigen-decomposition per tick.** The modal damping
//! `D_d = 2 ζ Λ^{1/2} (Λ^{-1/2} K_d Λ^{-1/2})^{1/2} Λ^{1/2}` of [`super::gains`] is
//! `2 ζ` times the matrix geometric mean `Λ # K_d`, which is symmetric in its two
//! arguments; with `K_d = κ K` (`K = K_max` diagonal, positive) and
//! `G = K^{1/2} A K^{1/2} = U diag(g) U^T`, `A = J M^{-1} J^T`:
//! `Λ = K^{1/2} U diag(1/g) U^T K^{1/2}` and
//! `D_d = 2 ζ sqrt(κ) K^{1/2} U diag(g^{-1/2}) U^T K^{1/2}`. So one symmetric
//! eigen-decomposition of `G` gives both, where the direct formula needs two (of `A`,
//! then of `Λ^{-1/2} K Λ^{-1/2}`). That decomposition is warm-started from the last
//! ticks' eigenvectors ([`warm_eigen`]: one Jacobi sweep and a check per tick along a
//! motion). A stiffness with a zero entry falls back to
//! the direct formula (nalgebra's `SymmetricEigen`, not warm-started).
//!
//! Near a singularity `A` (and `G`) loses rank: the eigenvalues are floored at
//! `EIG_FLOOR` times the largest, so `Λ` stays finite (large in the singular
//! direction, where `J^T` maps almost nothing to the joints anyway).

use super::gains::damping;
use crate::plant::dynamics::cholesky;
use nalgebra::{Matrix6, Vector6};

pub mod warm_eigen;

use warm_eigen::WarmEigen;

/// Relative floor of the eigenvalues of `J M^{-1} J^T` before inversion.
pub const EIG_FLOOR: f64 = 1e-8;

/// `Λ`, the unit critical damping and the factor of `M` for one configuration.
#[derive(Clone, Debug)]
pub struct TaskInertia {
    n: usize,
    /// Cholesky factor of `M` (lower triangle), column-major `n x n`.
    l: Vec<f64>,
    /// `W = L^{-1} J^T`, column-major `n x 6`.
    w: Vec<f64>,
    /// The Cartesian inertia `Λ` (kg, kg m, kg m^2 blocks).
    pub lambda: Matrix6<f64>,
    /// `Λ # K`: the critical damping [`Self::damping`] at `κ = 1`, `ζ = 1/2`.
    pub d_unit: Matrix6<f64>,
    /// False when `M` was not positive definite and its diagonal was used.
    pub m_ok: bool,
    /// The decomposition of `G`, kept as the next tick's warm start.
    eigen: WarmEigen,
}

impl TaskInertia {
    /// Buffers for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            w: vec![0.0; n * 6],
            lambda: Matrix6::zeros(),
            d_unit: Matrix6::zeros(),
            m_ok: true,
            eigen: WarmEigen::default(),
        }
    }

    /// Recomputes everything from the Jacobian `j` (`6 x n`), the mass matrix `m`
    /// (`n x n`), both column-major, and the diagonal `k` of the stiffness `K_max`
    /// (entries < 0 taken as 0). If `M` is not positive definite its diagonal
    /// (entries <= 0 replaced by 1) is used instead.
    pub fn update(&mut self, j: &[f64], m: &[f64], k: &Vector6<f64>) {
        // The project's arm sizes at a compile-time `n` (the loops unrolled), any other at
        // run time: the same operations in the same order (bit-identical).
        match self.n {
            7 => self.update_n(7, j, m, k),
            6 => self.update_n(6, j, m, k),
            n => self.update_n(n, j, m, k),
        }
    }

    /// [`Self::update`] for `n = self.n`, inlined into each caller with `n` known.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // a[r][c] and a[c][r] written together
    fn update_n(&mut self, n: usize, j: &[f64], m: &[f64], k: &Vector6<f64>) {
        let (j, m) = (&j[..6 * n], &m[..n * n]);
        self.l.copy_from_slice(m);
        self.m_ok = cholesky::factor(&mut self.l, n);
        if !self.m_ok {
            self.l.fill(0.0);
            for i in 0..n {
                let d = m[i + n * i];
                // The factor's diagonal holds 1 / L_ii (see `cholesky`).
                self.l[i + n * i] = if d > 0.0 && d.is_finite() { 1.0 / d.sqrt() } else { 1.0 };
            }
        }
        // A = J M^{-1} J^T = W^T W with W = L^{-1} J^T (M = L L^T): one forward
        // substitution per row of J instead of a full solve, and a product that is
        // symmetric by construction (21 dot products, not 36).
        for c in 0..6 {
            let col = &mut self.w[c * n..(c + 1) * n];
            for (kk, x) in col.iter_mut().enumerate() {
                *x = j[c + 6 * kk];
            }
            cholesky::forward(&self.l, n, col);
        }
        let mut a = [[0.0f64; 6]; 6]; // a[r][c], symmetric
        for r in 0..6 {
            let wr = &self.w[r * n..(r + 1) * n];
            for c in r..6 {
                let wc = &self.w[c * n..(c + 1) * n];
                let s = wr.iter().zip(wc).fold(0.0, |s, (x, y)| s + x * y);
                a[r][c] = s;
                a[c][r] = s;
            }
        }
        if !a.iter().flatten().all(|x| x.is_finite()) {
            self.clear();
            return;
        }
        let k: [f64; 6] = std::array::from_fn(|i| k[i].max(0.0));
        if k.iter().all(|x| *x > 0.0 && x.is_finite()) {
            // G = K^{1/2} A K^{1/2}: one decomposition for Λ and Λ # K.
            let ks = k.map(f64::sqrt);
            let g = Matrix6::from_fn(|r, c| ks[r] * a[r][c] * ks[c]);
            self.eigen.decompose(&g);
            let Some(inv) = floored_inverse(&self.eigen.values) else {
                self.eigen = WarmEigen::default();
                self.clear();
                return;
            };
            let v = &self.eigen.vectors;
            // K^{1/2} U by columns (modes k, rows r), and the modes' weights.
            let vs: [[f64; 6]; 6] = std::array::from_fn(|k| std::array::from_fn(|r| ks[r] * v[(r, k)]));
            let inv: [f64; 6] = std::array::from_fn(|k| inv[k]);
            let inv_sqrt = inv.map(f64::sqrt);
            // Λ = vs diag(inv) vs^T and Λ # K = vs diag(inv^½) vs^T: entry (r, c) is the sum
            // over the 6 modes, from 0 in the order of k, of (vs_rk vs_ck) inv_k. Computed for
            // all 36 entries column by column (an axpy over r per mode), which gives (r, c) and
            // (c, r) the same products, so both come out symmetric bit for bit.
            let (mut lam, mut dun) = ([[0.0f64; 6]; 6], [[0.0f64; 6]; 6]);
            for c in 0..6 {
                for k in 0..6 {
                    let (s, w, w_sqrt) = (vs[k][c], inv[k], inv_sqrt[k]);
                    for r in 0..6 {
                        let x = vs[k][r] * s;
                        lam[c][r] += x * w;
                        dun[c][r] += x * w_sqrt;
                    }
                }
            }
            self.lambda = Matrix6::from_column_slice(lam.as_flattened());
            self.d_unit = Matrix6::from_column_slice(dun.as_flattened());
            return;
        } else {
            let k = Vector6::from(k);
            let Some((inv, v)) = floored_inverse_eigen(&Matrix6::from_fn(|r, c| a[r][c])) else {
                self.clear();
                return;
            };
            self.lambda = v * Matrix6::from_diagonal(&inv) * v.transpose();
            let lambda_sqrt = v * Matrix6::from_diagonal(&inv.map(f64::sqrt)) * v.transpose();
            let lambda_isqrt = v * Matrix6::from_diagonal(&inv.map(|x| 1.0 / x.sqrt())) * v.transpose();
            self.d_unit = damping(&k, &lambda_sqrt, &lambda_isqrt, 0.5);
        }
        self.lambda = (self.lambda + self.lambda.transpose()) * 0.5;
        self.d_unit = (self.d_unit + self.d_unit.transpose()) * 0.5;
    }

    /// The critical damping `D_d(κ) = 2 ζ Λ # (κ K_max) = 2 ζ sqrt(κ) Λ # K_max` of
    /// [`super::gains::damping`] for the last [`Self::update`] (`κ < 0` taken as 0).
    pub fn damping(&self, kappa: f64, zeta: f64) -> Matrix6<f64> {
        self.d_unit * (2.0 * zeta * kappa.max(0.0).sqrt())
    }

    fn clear(&mut self) {
        self.lambda = Matrix6::zeros();
        self.d_unit = Matrix6::zeros();
    }

    /// Solves `M y = b` in place with the last factor.
    pub fn solve_m(&self, b: &mut [f64]) {
        cholesky::solve(&self.l, self.n, b);
    }
}

/// The inverses of the eigenvalues of the symmetric `a`, floored at `EIG_FLOOR` times
/// the largest, and its eigenvectors; `None` if `a` has no positive eigenvalue.
fn floored_inverse_eigen(a: &Matrix6<f64>) -> Option<(Vector6<f64>, Matrix6<f64>)> {
    let eig = a.symmetric_eigen();
    Some((floored_inverse(&eig.eigenvalues)?, eig.eigenvectors))
}

/// The inverses of the eigenvalues `values`, floored at `EIG_FLOOR` times the
/// largest; `None` if none is positive.
fn floored_inverse(values: &Vector6<f64>) -> Option<Vector6<f64>> {
    let a_max = values.max();
    if a_max.is_nan() || a_max <= 0.0 {
        return None; // J = 0: no task space, no inertia to damp.
    }
    let floor = a_max * EIG_FLOOR;
    Some(values.map(|x| 1.0 / x.max(floor)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn spd(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i == j { 0.5 } else { 0.0 });
        &a * a.transpose() + DMatrix::identity(n, n) * 0.2
    }

    #[test]
    fn cholesky_solve_matches_nalgebra() {
        let n = 7;
        let m = spd(n);
        let b = DVector::from_fn(n, |i, _| i as f64 - 2.5);
        let mut l = m.as_slice().to_vec();
        assert!(cholesky::factor(&mut l, n));
        let mut y = b.as_slice().to_vec();
        cholesky::solve(&l, n, &mut y);
        let reference = m.clone().lu().solve(&b).unwrap();
        assert!((DVector::from_vec(y) - reference).norm() < 1e-10);
    }

    /// Λ and D_d against the direct formulas: `A^{-1}` by nalgebra's inverse, `D_d` by
    /// [`damping`] with `Λ^{±1/2}` from nalgebra's eigen-decomposition of that inverse.
    fn check_against_the_direct_formulas(k: Vector6<f64>, tol: f64) {
        let n = 7;
        let m = spd(n);
        let j =
            DMatrix::from_fn(6, n, |r, c| ((r * 5 + c * 11) % 7) as f64 * 0.1 - 0.3 + if r == c { 1.0 } else { 0.0 });
        let mut ti = TaskInertia::new(n);
        ti.update(j.as_slice(), m.as_slice(), &k);
        assert!(ti.m_ok);
        let a = &j * m.clone().try_inverse().unwrap() * j.transpose();
        let lam = DMatrix::from_column_slice(6, 6, ti.lambda.as_slice());
        assert!((&lam * &a - DMatrix::identity(6, 6)).norm() < 1e-8);
        let lam_ref = Matrix6::from_column_slice(a.clone().try_inverse().unwrap().as_slice());
        let e = lam_ref.symmetric_eigen();
        let v = e.eigenvectors;
        let ls = v * Matrix6::from_diagonal(&e.eigenvalues.map(f64::sqrt)) * v.transpose();
        let li = v * Matrix6::from_diagonal(&e.eigenvalues.map(|x| 1.0 / x.sqrt())) * v.transpose();
        for (kappa, zeta) in [(1.0, 0.5), (0.81, 0.7), (0.0, 1.0)] {
            let d_ref = damping(&(k * kappa), &ls, &li, zeta);
            let d = ti.damping(kappa, zeta);
            assert!((d - d_ref).norm() <= tol * d_ref.norm().max(1.0), "kappa {kappa}: {d} vs {d_ref}");
        }
    }

    #[test]
    fn lambda_and_damping_match_the_direct_formulas() {
        check_against_the_direct_formulas(Vector6::new(2500.0, 2500.0, 2500.0, 100.0, 100.0, 100.0), 1e-9);
    }

    #[test]
    fn a_stiffness_with_a_zero_uses_the_direct_formula() {
        // The square root of the (numerically) zero eigenvalues of Λ^{-1/2} K Λ^{-1/2}
        // amplifies rounding to ~1e-7 of the result in both computations.
        check_against_the_direct_formulas(Vector6::new(2500.0, 2500.0, 2500.0, 0.0, 0.0, 0.0), 1e-6);
    }

    /// Side by side (thread CPU time is not needed: the two run interleaved): the warm
    /// decomposition against nalgebra's along an arm motion. Prints only; speed is a
    /// benchmark matter, `--ignored --nocapture` to see it.
    #[test]
    #[ignore = "timing print: run with --release --ignored --nocapture"]
    fn warm_eigen_timing_along_a_motion() {
        use crate::plant::dynamics::{crba::crba, spatial::SpatialInertia, Chain, Kinematics};
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/kuka_lwr4plus.urdf");
        let c = Chain::from_urdf_file(&path, "base_link", "tool_tip").unwrap();
        let mut kin = Kinematics::new(&c);
        let (mut m, mut jac) = (DMatrix::zeros(7, 7), DMatrix::zeros(6, 7));
        let mut comp = vec![SpatialInertia::zero(); 7];
        let k = Vector6::new(2000.0, 2000.0, 2000.0, 100.0, 100.0, 100.0);
        let mut ti = TaskInertia::new(7);
        let (mut t_warm, mut t_ref, mut sweeps, mut rotations, mut worst) = (0.0, 0.0, 0usize, 0usize, 0.0f64);
        let steps = 20_000;
        for s in 0..steps {
            let t = s as f64 * 1e-3;
            let q = DVector::from_fn(7, |i, _| {
                0.3 * (t * (0.5 + 0.1 * i as f64)).sin() + [0.0, -0.46, 0.0, 1.42, 0.0, -1.26, 0.0][i]
            });
            kin.update(&c, &q);
            crba(&kin, &mut comp, &mut m);
            kin.jacobian(&kin.tip(&c).pos, &mut jac);
            let t0 = std::time::Instant::now();
            ti.update(jac.as_slice(), m.as_slice(), &k);
            t_warm += t0.elapsed().as_secs_f64();
            sweeps += ti.eigen.sweeps;
            rotations += ti.eigen.rotations;
            let a = &jac * m.clone().try_inverse().unwrap() * jac.transpose();
            let ks = k.map(f64::sqrt);
            let g = Matrix6::from_fn(|r, c| ks[r] * a[(r, c)] * ks[c]);
            let t0 = std::time::Instant::now();
            let e = std::hint::black_box(g).symmetric_eigen();
            t_ref += t0.elapsed().as_secs_f64();
            let vs = Matrix6::from_fn(|r, c| ks[r] * e.eigenvectors[(r, c)]);
            let lam = vs * Matrix6::from_diagonal(&e.eigenvalues.map(|x| 1.0 / x)) * vs.transpose();
            worst = worst.max((lam - ti.lambda).amax() / lam.amax());
        }
        println!(
            "TaskInertia::update {:.0} ns (mean sweeps {:.2}, rotations {:.1}), nalgebra SymmetricEigen alone {:.0} ns; max rel. diff of Λ {worst:.1e}",
            t_warm / steps as f64 * 1e9,
            sweeps as f64 / steps as f64,
            rotations as f64 / steps as f64,
            t_ref / steps as f64 * 1e9
        );
        assert!(worst < 1e-10);
    }

    #[test]
    fn identity_jacobian_gives_the_mass() {
        let m = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 0.1, 0.1, 0.1));
        let k = Vector6::new(2500.0, 2500.0, 2500.0, 100.0, 100.0, 100.0);
        let mut ti = TaskInertia::new(6);
        ti.update(Matrix6::<f64>::identity().as_slice(), m.as_slice(), &k);
        assert!((ti.lambda - m).norm() < 1e-12);
        // Diagonal Λ and K: Λ # K = diag(sqrt(m_i k_i)).
        let expected = Matrix6::from_diagonal(&m.diagonal().component_mul(&k).map(f64::sqrt));
        assert!((ti.d_unit - expected).norm() < 1e-9);
    }

    #[test]
    fn bad_inputs_do_not_panic_or_give_nan() {
        let k = Vector6::repeat(100.0);
        let mut ti = TaskInertia::new(7);
        ti.update(&[0.0; 42], &[0.0; 49], &k);
        assert!(!ti.m_ok);
        assert_eq!(ti.lambda, Matrix6::zeros());
        assert_eq!(ti.damping(1.0, 1.0), Matrix6::zeros());
        ti.update(&[f64::NAN; 42], &[1.0; 49], &k);
        assert!(ti.lambda.iter().all(|x| x.is_finite()));
        assert!(ti.d_unit.iter().all(|x| x.is_finite()));
    }
}

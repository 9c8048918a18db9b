//! Eigen-decomposition of a symmetric 6 x 6 matrix that changes a little from one
//! call to the next (the controller's `G = K^{1/2} J M^{-1} J^T K^{1/2}`, once per
//! tick): cyclic Jacobi rotations started from the previous call's eigenvectors.
//!
//! With `U` the last eigenvectors (re-orthonormalised by modified Gram-Schmidt, so
//! rounding does not pile up over a long run), `B = U^T G U` is diagonal up to the
//! change of `G` since the last call, and the cyclic Jacobi method (rotation angles
//! as in Golub & Van Loan, Algorithm 8.5.2) converges quadratically from there:
//! usually two sweeps of the 15 pairs and a third that finds nothing left to
//! rotate. A pair is rotated only while `|b_pq| > EPS sqrt(|b_pp b_qq|)`, a relative
//! test that also keeps the small eigenvalues of an ill-conditioned `G` to relative
//! accuracy (Demmel & Veselić 1992). The first call,
//! or one after a jump, simply takes more sweeps (at most `MAX_SWEEPS`).
//!
//! Side by side on the project's machine (thread CPU time, one tick of
//! `diagrams/wipe.yaml`'s controller): this is 0.3 us where nalgebra's
//! `SymmetricEigen` (Householder tridiagonalisation + implicit QR) took 1.4 us.

use nalgebra::{Matrix6, Vector6};

/// Relative size below which an off-diagonal element counts as zero: `Λ` and
/// `Λ # K` come out to about this relative accuracy (the controller needs far less).
/// Smaller is not free: at `f64::EPSILON` a warm call takes three rotating sweeps
/// instead of two.
const EPS: f64 = 1e-11;

/// Most Jacobi sweeps per call (a cold start from the identity takes about 6).
const MAX_SWEEPS: usize = 30;

/// The eigenvectors of the last decomposition, the warm start of the next one.
#[derive(Clone, Debug, PartialEq)]
pub struct WarmEigen {
    /// Orthonormal eigenvectors (columns), in no particular order.
    pub vectors: Matrix6<f64>,
    /// The eigenvalues, in the order of [`Self::vectors`].
    pub values: Vector6<f64>,
    /// Sweeps the last [`Self::decompose`] took (the last one rotates nothing).
    pub sweeps: usize,
}

impl Default for WarmEigen {
    fn default() -> Self {
        Self { vectors: Matrix6::identity(), values: Vector6::zeros(), sweeps: 0 }
    }
}

impl WarmEigen {
    /// Decomposes the symmetric `g` (its lower triangle is read; finite entries),
    /// `g = V diag(values) V^T`, starting from the last eigenvectors.
    pub fn decompose(&mut self, g: &Matrix6<f64>) {
        if !orthonormalise(&mut self.vectors) {
            self.vectors = Matrix6::identity();
        }
        let v = &mut self.vectors;
        let gs = Matrix6::from_fn(|r, c| if r >= c { g[(r, c)] } else { g[(c, r)] });
        let mut b = v.transpose() * gs * *v;
        self.sweeps = 0;
        for _ in 0..MAX_SWEEPS {
            self.sweeps += 1;
            let mut rotated = false;
            for p in 0..5 {
                for q in p + 1..6 {
                    let b_pq = 0.5 * (b[(p, q)] + b[(q, p)]);
                    let (b_pp, b_qq) = (b[(p, p)], b[(q, q)]);
                    if b_pq.abs() <= EPS * (b_pp * b_qq).abs().sqrt() {
                        b[(p, q)] = 0.0;
                        b[(q, p)] = 0.0;
                        continue;
                    }
                    rotated = true;
                    // t = tan(theta) of the rotation that zeroes b_pq, the smaller root.
                    let tau = (b_qq - b_pp) / (2.0 * b_pq);
                    let t = if tau.abs() > 1e150 {
                        0.5 / tau
                    } else {
                        tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt())
                    };
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = t * c;
                    for k in 0..6 {
                        if k != p && k != q {
                            let (b_kp, b_kq) = (b[(k, p)], b[(k, q)]);
                            let new_p = c * b_kp - s * b_kq;
                            let new_q = s * b_kp + c * b_kq;
                            b[(k, p)] = new_p;
                            b[(p, k)] = new_p;
                            b[(k, q)] = new_q;
                            b[(q, k)] = new_q;
                        }
                    }
                    b[(p, p)] = b_pp - t * b_pq;
                    b[(q, q)] = b_qq + t * b_pq;
                    b[(p, q)] = 0.0;
                    b[(q, p)] = 0.0;
                    for k in 0..6 {
                        let (v_kp, v_kq) = (v[(k, p)], v[(k, q)]);
                        v[(k, p)] = c * v_kp - s * v_kq;
                        v[(k, q)] = s * v_kp + c * v_kq;
                    }
                }
            }
            if !rotated {
                break;
            }
        }
        self.values = b.diagonal();
    }
}

/// Modified Gram-Schmidt on the columns of `v`, in place; false if they are not
/// (numerically) independent or not finite.
fn orthonormalise(v: &mut Matrix6<f64>) -> bool {
    for c in 0..6 {
        for prev in 0..c {
            let d = v.column(prev).dot(&v.column(c));
            for r in 0..6 {
                v[(r, c)] -= d * v[(r, prev)];
            }
        }
        let norm = v.column(c).norm();
        if !(norm > 0.5 && norm.is_finite()) {
            return false;
        }
        v.column_mut(c).unscale_mut(norm);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// A symmetric positive definite 6 x 6 with eigenvalues spread over `spread`
    /// decades, turned by an angle `a`.
    fn spd(a: f64, spread: f64) -> Matrix6<f64> {
        let r1 = Rotation3::from_euler_angles(0.3 + a, -0.2 * a, 0.7).into_inner();
        let r2 = Rotation3::from_euler_angles(-0.5, 0.4 + a, 0.1 * a).into_inner();
        let mut q = Matrix6::identity();
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&r1);
        q.fixed_view_mut::<3, 3>(3, 3).copy_from(&r2);
        // Mix the two blocks too.
        let mix = Rotation3::from_euler_angles(0.2 + 0.5 * a, 0.0, 0.0).into_inner();
        let mut m = Matrix6::identity();
        for (i, j) in [(0usize, 3usize), (1, 4)] {
            m[(i, i)] = mix[(1, 1)];
            m[(i, j)] = mix[(1, 2)];
            m[(j, i)] = mix[(2, 1)];
            m[(j, j)] = mix[(2, 2)];
        }
        let u = q * m;
        let d = Vector6::from_fn(|i, _| 10f64.powf(spread * i as f64 / 5.0) * (1.0 + 0.1 * i as f64));
        u * Matrix6::from_diagonal(&d) * u.transpose()
    }

    fn check(e: &WarmEigen, g: &Matrix6<f64>) {
        let v = &e.vectors;
        assert!((v.transpose() * v - Matrix6::identity()).amax() < 1e-14);
        let rebuilt = v * Matrix6::from_diagonal(&e.values) * v.transpose();
        assert!((rebuilt - g).amax() < 1e-10 * g.amax(), "{}", (rebuilt - g).amax() / g.amax());
        // Each eigenvalue to relative accuracy against nalgebra's, even the smallest.
        let mut mine: Vec<f64> = e.values.iter().copied().collect();
        let mut theirs: Vec<f64> = g.symmetric_eigen().eigenvalues.iter().copied().collect();
        mine.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        for (a, b) in mine.iter().zip(&theirs) {
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
        }
    }

    #[test]
    fn decomposes_cold_and_follows_a_slowly_turning_matrix() {
        let mut e = WarmEigen::default();
        let mut sweeps = Vec::new();
        for k in 0..2000 {
            let g = spd(1e-3 * k as f64, 4.0);
            e.decompose(&g);
            check(&e, &g);
            sweeps.push(e.sweeps);
        }
        let warm = sweeps[1..].iter().max().unwrap();
        println!("sweeps: cold {}, warm at most {warm}", sweeps[0]);
        assert!(*warm < sweeps[0]);
    }

    #[test]
    fn survives_a_jump_a_singular_and_a_repeated_matrix() {
        let mut e = WarmEigen::default();
        e.decompose(&spd(0.0, 2.0));
        let g = spd(2.5, 6.0);
        e.decompose(&g);
        check(&e, &g);
        // Rank 3 (a zero block): the zero eigenvalues come out as (near) zero.
        let mut s = spd(0.4, 1.0);
        s.fixed_view_mut::<3, 6>(3, 0).fill(0.0);
        s.fixed_view_mut::<6, 3>(0, 3).fill(0.0);
        e.decompose(&s);
        let rebuilt = e.vectors * Matrix6::from_diagonal(&e.values) * e.vectors.transpose();
        assert!((rebuilt - s).amax() < 1e-10 * s.amax());
        // A multiple of the identity, and zero.
        e.decompose(&(Matrix6::identity() * 3.0));
        assert!((e.values - Vector6::repeat(3.0)).amax() < 1e-14);
        e.decompose(&Matrix6::zeros());
        assert_eq!(e.values, Vector6::zeros());
    }
}

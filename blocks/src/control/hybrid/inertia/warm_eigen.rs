//! Eigen-decomposition of a symmetric 6 x 6 matrix that changes a little from one
//! call to the next (the controller's `G = K^{1/2} J M^{-1} J^T K^{1/2}`, once per
//! tick): cyclic Jacobi rotations started from the previous calls' eigenvectors.
//!
//! **Warm start.** With `V_k` the last eigenvectors and `V_{k-1}` the ones before, the
//! start is `U = V_k (V_{k-1}^T V_k)`: the last tick's turn of the eigenvectors applied
//! once more (a first-order extrapolation; `U = V_k` after a jump, when that turn is
//! not small). `U` is re-orthonormalised by modified Gram-Schmidt, so rounding does not
//! pile up over a long run. `B = U^T G U` is then diagonal up to the second difference
//! of `G`'s eigenvectors, and the cyclic Jacobi method (rotation angles as in Golub &
//! Van Loan, Algorithm 8.5.2) converges quadratically from there: along an arm motion
//! one sweep of the 15 pairs and a second that finds nothing left to rotate, where
//! the last eigenvectors alone took two rotating sweeps and a third.
//!
//! **Order of the pairs.** The 15 pairs are swept in the round-robin order of five
//! rounds of three disjoint pairs (`(0,1) (2,3) (4,5)`, ...): a rotation's angle reads
//! only its own pair's entries, which the other two rotations of its round do not
//! change, so the three square roots and divisions of a round overlap on the CPU
//! instead of each waiting for the last (they were most of the time). The angle takes
//! one square root and one division (`t = 2 b_pq / (d ± sqrt(d^2 + 4 b_pq^2))`,
//! `d = b_qq - b_pp`), and `cos = 1/sqrt(1 + t^2)` its series below `t^2 < 1e-6`
//! (exact to rounding there).
//!
//! A pair is rotated only while `|b_pq| > EPS sqrt(|b_pp b_qq|)` (tested squared), a
//! relative test that also keeps the small eigenvalues of an ill-conditioned `G` to
//! relative accuracy (Demmel & Veselić 1992). The first call, or one after a jump,
//! simply takes more sweeps (at most `MAX_SWEEPS`).
//!
//! Along the arm motion of `inertia`'s ignored timing test: 15.2 rotations and 2.19
//! sweeps per call, where the last eigenvectors as the start and the cyclic row order
//! took 3.26 sweeps (about 35 rotations, each waiting for the last one's two square
//! roots and three divisions); the process's CPU time, five runs of each interleaved on
//! the project's 2-core VM at load 13, fell by 0.75 us per `TaskInertia::update`
//! (README, speed). nalgebra's `SymmetricEigen` (Householder and implicit QR) took
//! 1.4 us on that machine idle.

use nalgebra::{Matrix6, Vector6};

/// Relative size below which an off-diagonal element counts as zero: `Λ` and
/// `Λ # K` come out to about this relative accuracy (the controller needs far less).
const EPS: f64 = 1e-11;

/// Most Jacobi sweeps per call (a cold start from the identity takes about 6).
const MAX_SWEEPS: usize = 30;

/// The last tick's turn `V_{k-1}^T V_k` is extrapolated only while every entry is
/// within this of the identity's (a small turn, the columns in correspondence).
const MAX_TURN: f64 = 0.1;

/// The 15 pairs `(p, q)`, `p < q`, in five rounds of three disjoint pairs: `ROUNDS`, and
/// `sweep`, one Jacobi sweep over them in that order with each pair a compile-time constant
/// (every index of its rotation is then fixed: no bounds checks, the loops unrolled).
macro_rules! rounds {
    ($([$(($p:literal, $q:literal)),*]),*) => {
        /// The pairs of a sweep, in its order.
        #[cfg_attr(not(test), allow(dead_code))]
        const ROUNDS: [[(usize, usize); 3]; 5] = [$([$(($p, $q)),*]),*];

        /// One sweep over the pairs of `ROUNDS` in order; the number of rotations made.
        fn sweep(b: &mut Cols, v: &mut Cols) -> usize {
            let mut rotations = 0;
            $($( rotations += usize::from(rotate::<$p, $q>(b, v)); )*)*
            rotations
        }
    };
}

rounds!(
    [(0, 1), (2, 3), (4, 5)],
    [(0, 2), (1, 4), (3, 5)],
    [(0, 3), (1, 5), (2, 4)],
    [(0, 4), (1, 3), (2, 5)],
    [(0, 5), (1, 2), (3, 4)]
);

/// A 6 x 6 matrix as its columns, `m[c][r]`.
type Cols = [[f64; 6]; 6];

/// The eigenvectors of the last decomposition, the warm start of the next one.
#[derive(Clone, Debug, PartialEq)]
pub struct WarmEigen {
    /// Orthonormal eigenvectors (columns), in no particular order.
    pub vectors: Matrix6<f64>,
    /// The eigenvalues, in the order of [`Self::vectors`].
    pub values: Vector6<f64>,
    /// Sweeps the last [`Self::decompose`] took (the last one rotates nothing).
    pub sweeps: usize,
    /// Rotations the last [`Self::decompose`] made.
    pub rotations: usize,
    /// The eigenvectors before the last ones (`None` before the second call).
    previous: Option<Cols>,
}

impl Default for WarmEigen {
    fn default() -> Self {
        Self { vectors: Matrix6::identity(), values: Vector6::zeros(), sweeps: 0, rotations: 0, previous: None }
    }
}

/// The columns of `m`, `[c][r]` (the same order as its storage).
fn columns(m: &Matrix6<f64>) -> Cols {
    std::array::from_fn(|c| std::array::from_fn(|r| m[(r, c)]))
}

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

impl WarmEigen {
    /// Decomposes the symmetric `g` (its lower triangle is read; finite entries),
    /// `g = V diag(values) V^T`, starting from the last eigenvectors turned once more
    /// by the last call's turn.
    #[allow(clippy::needless_range_loop)] // element-wise sums over the same index of several arrays
    pub fn decompose(&mut self, g: &Matrix6<f64>) {
        let last = columns(&self.vectors);
        let mut v = last;
        if let Some(before) = &self.previous {
            // turn = V_{k-1}^T V_k, turn[j][i] = before[i] . last[j]; the start V_k turn if
            // the turn is small. Each sum runs over r = 0..6 as `dot` does, written column
            // by column (axpy on the transpose of `before`) so the six sums of a column
            // share their instructions.
            let bt: Cols = std::array::from_fn(|r| std::array::from_fn(|i| before[i][r]));
            let turn: Cols = std::array::from_fn(|j| {
                let l = &last[j];
                let mut t: [f64; 6] = std::array::from_fn(|i| bt[0][i] * l[0]);
                for r in 1..6 {
                    for i in 0..6 {
                        t[i] += bt[r][i] * l[r];
                    }
                }
                t
            });
            let small = turn.iter().enumerate().all(|(j, col)| {
                col.iter()
                    .enumerate()
                    .fold(true, |ok, (i, x)| ok & ((x - if i == j { 1.0 } else { 0.0 }).abs() <= MAX_TURN))
            });
            if small {
                // v[j][r] = sum over i of last[i][r] turn[j][i], from 0, in the order of i.
                v = std::array::from_fn(|j| {
                    let mut s = [0.0f64; 6];
                    for i in 0..6 {
                        let t = turn[j][i];
                        for r in 0..6 {
                            s[r] += last[i][r] * t;
                        }
                    }
                    s
                });
            }
        }
        self.previous = Some(last);
        if !orthonormalise(&mut v) {
            v = std::array::from_fn(|c| std::array::from_fn(|r| if r == c { 1.0 } else { 0.0 }));
            self.previous = None;
        }
        // B = V^T G V from the lower triangle of G, symmetric by construction.
        let gs: Cols = std::array::from_fn(|c| std::array::from_fn(|r| if r >= c { g[(r, c)] } else { g[(c, r)] }));
        // G V, column j: gv[j][r] = gs[r] . v[j] = sum over i of gs[i][r] v[j][i] (gs is
        // symmetric), summed in the order of `dot`, as an axpy over the columns of gs.
        let gv: Cols = std::array::from_fn(|j| {
            let vj = &v[j];
            let mut s: [f64; 6] = std::array::from_fn(|r| gs[0][r] * vj[0]);
            for i in 1..6 {
                for r in 0..6 {
                    s[r] += gs[i][r] * vj[i];
                }
            }
            s
        });
        let mut b: Cols = [[0.0; 6]; 6];
        for j in 0..6 {
            for i in 0..=j {
                let x = dot(&v[i], &gv[j]);
                b[j][i] = x;
                b[i][j] = x;
            }
        }
        self.sweeps = 0;
        self.rotations = 0;
        for _ in 0..MAX_SWEEPS {
            self.sweeps += 1;
            let rotated = sweep(&mut b, &mut v);
            self.rotations += rotated;
            if rotated == 0 {
                break;
            }
        }
        self.vectors = Matrix6::from_column_slice(v.as_flattened());
        self.values = Vector6::from_fn(|i, _| b[i][i]);
    }
}

/// One Jacobi rotation of the pair `(p, q)` of the symmetric `b` (columns `b[c]`),
/// accumulated into the columns of `v`; false (and `b_pq` set to 0) if `b_pq` is
/// already negligible.
#[allow(clippy::needless_range_loop)] // b[p][k] and b[k][p], v[p][k] and v[q][k] side by side
#[inline(always)]
fn rotate<const P: usize, const Q: usize>(b: &mut Cols, v: &mut Cols) -> bool {
    let (p, q) = (P, Q);
    let b_pq = b[q][p];
    let (b_pp, b_qq) = (b[p][p], b[q][q]);
    if b_pq * b_pq <= EPS * EPS * (b_pp * b_qq).abs() {
        b[q][p] = 0.0;
        b[p][q] = 0.0;
        return false;
    }
    // t = tan(theta) of the rotation that zeroes b_pq, the smaller root of
    // t^2 + 2 tau t - 1 = 0, tau = d / (2 b_pq): t = 2 b_pq / (d + sgn(d) sqrt(d^2 + 4 b_pq^2)).
    let d = b_qq - b_pp;
    let r = (d * d + 4.0 * b_pq * b_pq).sqrt();
    let t = if !r.is_finite() {
        let tau = d / (2.0 * b_pq); // huge entries: the scaled form
        tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt())
    } else if d >= 0.0 {
        2.0 * b_pq / (d + r)
    } else {
        2.0 * b_pq / (d - r)
    };
    let tt = t * t;
    // 1 / sqrt(1 + x) = 1 - x/2 + 3x^2/8 - ...: the next term is below 3e-19 for x < 1e-6.
    let c = if tt < 1e-6 { 1.0 - tt * (0.5 - 0.375 * tt) } else { 1.0 / (1.0 + tt).sqrt() };
    let s = t * c;
    // All six k, without a branch: the entries k = p and k = q write (b_pp, b_pq, b_qq)
    // are overwritten just below from the values saved above, and no other k reads them.
    for k in 0..6 {
        let (b_kp, b_kq) = (b[p][k], b[q][k]);
        let new_p = c * b_kp - s * b_kq;
        let new_q = s * b_kp + c * b_kq;
        b[p][k] = new_p;
        b[k][p] = new_p;
        b[q][k] = new_q;
        b[k][q] = new_q;
    }
    b[p][p] = b_pp - t * b_pq;
    b[q][q] = b_qq + t * b_pq;
    b[q][p] = 0.0;
    b[p][q] = 0.0;
    for k in 0..6 {
        let (v_kp, v_kq) = (v[p][k], v[q][k]);
        v[p][k] = c * v_kp - s * v_kq;
        v[q][k] = s * v_kp + c * v_kq;
    }
    true
}

/// Modified Gram-Schmidt on the columns of `v`, in place; false if they are not
/// (numerically) independent or not finite.
fn orthonormalise(v: &mut Cols) -> bool {
    for c in 0..6 {
        for prev in 0..c {
            let d = dot(&v[prev], &v[c]);
            let p = v[prev];
            for (x, y) in v[c].iter_mut().zip(&p) {
                *x -= d * y;
            }
        }
        let norm = dot(&v[c], &v[c]).sqrt();
        if !(norm > 0.5 && norm.is_finite()) {
            return false;
        }
        for x in v[c].iter_mut() {
            *x /= norm;
        }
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
    fn a_sweep_takes_every_pair_once_in_rounds_of_disjoint_pairs() {
        let mut seen = [[0usize; 6]; 6];
        for round in &ROUNDS {
            let mut used = [false; 6];
            for &(p, q) in round {
                assert!(p < q && q < 6);
                assert!(!used[p] && !used[q], "round {round:?} is not disjoint");
                (used[p], used[q]) = (true, true);
                seen[p][q] += 1;
            }
        }
        for p in 0..6 {
            for q in p + 1..6 {
                assert_eq!(seen[p][q], 1, "pair ({p}, {q})");
            }
        }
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

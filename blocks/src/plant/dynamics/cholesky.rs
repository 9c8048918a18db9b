//! Cholesky factor and solves of a symmetric positive definite matrix `M = L L^T`
//! (the joint-space mass matrix here and in the controller's task inertia), in place
//! on column-major slices, without allocating.
//!
//! One body per operation, taking the size at run time and inlined into a
//! const-generic instance per fixed size ([`fixed`]): the public functions dispatch
//! the sizes of the project's arms (6 and 7 joints) to it, where the compiler unrolls
//! the loops as it would a fixed-size matrix (121 ns instead of 197 ns for nalgebra's
//! dynamic `Cholesky` + solve at 7 joints on the project's machine;
//! `benches/dynamics.rs`), and any other size to the same body with the size as a
//! variable. Every size computes the same operations in the same order (bit-identical).
//!
//! **The factor's diagonal holds `1 / L_ii`**, not `L_ii`: the solves multiply by it
//! instead of dividing, which takes the division's latency (13 cycles against 3 on
//! this machine's cores) out of their dependency chains. [`diagonal`] gives `L_ii`.

/// Factors the symmetric `n x n` matrix `m` (lower triangle read) into its lower
/// triangle, `m = L L^T`, the diagonal as `1 / L_ii`. Returns false if `m` is not
/// numerically positive definite.
///
/// Column `j` below the diagonal is `(m_ij - Σ_{k<j} L_ik L_jk) / L_jj`, the sum taken
/// as a column update per `k` (`k` ascending): every entry sees the same subtractions
/// in the same order as a dot product per entry would, while the loop runs down
/// contiguous columns (column-major), which the compiler vectorises.
#[inline(always)]
fn factor_n(m: &mut [f64], n: usize) -> bool {
    let m = &mut m[..n * n]; // one bounds check here, none in the loops at a fixed n
    for j in 0..n {
        let mut d = m[j + n * j];
        for k in 0..j {
            d -= m[j + n * k] * m[j + n * k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        m[j + n * j] = inv;
        let (done, rest) = m.split_at_mut(n * j);
        let col = &mut rest[j + 1..n];
        for k in 0..j {
            let l_jk = done[j + n * k];
            let l_k = &done[n * k + j + 1..n * k + n];
            for (c, l_ik) in col.iter_mut().zip(l_k) {
                *c -= l_ik * l_jk;
            }
        }
        for c in col.iter_mut() {
            *c *= inv;
        }
    }
    true
}

/// Solves `L y = b` in place (`L` in the lower triangle of `l`): `y_k` is final once
/// the columns before it have been subtracted, then column `k` is subtracted from the
/// entries below (each entry sees the subtractions in ascending `k`, as the row sums).
#[inline(always)]
fn forward_n(l: &[f64], n: usize, b: &mut [f64]) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    for k in 0..n {
        let y_k = b[k] * l[k + n * k];
        b[k] = y_k;
        for (b_i, l_ik) in b[k + 1..].iter_mut().zip(&l[n * k + k + 1..n * k + n]) {
            *b_i -= l_ik * y_k;
        }
    }
}

/// Solves `L^T y = b` in place.
#[inline(always)]
fn backward_n(l: &[f64], n: usize, b: &mut [f64]) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k + n * i] * b[k];
        }
        b[i] = s * l[i + n * i];
    }
}

/// The operations at the compile-time size `N` (unrolled by the compiler).
pub mod fixed {
    use super::{backward_n, factor_n, forward_n};

    /// [`super::factor`] for `N x N`.
    pub fn factor<const N: usize>(m: &mut [f64]) -> bool {
        factor_n(m, N)
    }

    /// [`super::forward`] for `N x N`.
    pub fn forward<const N: usize>(l: &[f64], b: &mut [f64]) {
        forward_n(l, N, b)
    }

    /// [`super::solve`] for `N x N`.
    pub fn solve<const N: usize>(l: &[f64], b: &mut [f64]) {
        forward_n(l, N, b);
        backward_n(l, N, b);
    }

    /// [`super::factor_solve`] for `N x N`.
    pub fn factor_solve<const N: usize>(m: &mut [f64], b: &mut [f64]) -> bool {
        if !factor_n(m, N) {
            return false;
        }
        forward_n(m, N, b);
        backward_n(m, N, b);
        true
    }
}

/// Factors the symmetric `n x n` matrix `m` (column-major, lower triangle read) into
/// its lower triangle, `m = L L^T`, the diagonal as `1 / L_ii` (the upper triangle is
/// left as it was). Returns
/// false (and leaves `m` partly factored) if `m` is not numerically positive definite.
pub fn factor(m: &mut [f64], n: usize) -> bool {
    match n {
        6 => fixed::factor::<6>(m),
        7 => fixed::factor::<7>(m),
        _ => factor_n(m, n),
    }
}

/// Solves `L y = b` in place with a factor from [`factor`] or [`factor_solve`].
pub fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    match n {
        6 => fixed::forward::<6>(l, b),
        7 => fixed::forward::<7>(l, b),
        _ => forward_n(l, n, b),
    }
}

/// Solves `L L^T x = b` in place with a factor from [`factor`] or [`factor_solve`].
pub fn solve(l: &[f64], n: usize, b: &mut [f64]) {
    match n {
        6 => fixed::solve::<6>(l, b),
        7 => fixed::solve::<7>(l, b),
        _ => {
            forward_n(l, n, b);
            backward_n(l, n, b);
        }
    }
}

/// Factors `m` (`n x n`, column-major, overwritten by `L` in its lower triangle, the
/// diagonal as `1 / L_ii`) and
/// solves `M x = b` in place. Returns false (and leaves `b` partly solved) if `m` is
/// not numerically positive definite.
pub fn factor_solve(m: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    match n {
        6 => fixed::factor_solve::<6>(m, b),
        7 => fixed::factor_solve::<7>(m, b),
        _ => {
            factor_n(m, n) && {
                forward_n(m, n, b);
                backward_n(m, n, b);
                true
            }
        }
    }
}

/// `L_ii` of a factor from [`factor`] or [`factor_solve`] (its diagonal holds `1 / L_ii`).
pub fn diagonal(l: &[f64], n: usize, i: usize) -> f64 {
    1.0 / l[i + n * i]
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
    fn solves_like_nalgebra_for_7_and_other_sizes() {
        for n in [1, 3, 6, 7, 9] {
            let m = spd(n);
            let b = DVector::from_fn(n, |i, _| i as f64 - 2.5);
            let reference = m.clone().cholesky().unwrap().solve(&b);
            let (mut f, mut x) = (m.clone(), b.clone());
            assert!(factor_solve(f.as_mut_slice(), n, x.as_mut_slice()));
            assert!((&x - &reference).norm() < 1e-12 * reference.norm(), "n = {n}");
            // The factor: L L^T = M, and forward() solves with L.
            let mut l = f.lower_triangle();
            for i in 0..n {
                l[(i, i)] = diagonal(f.as_slice(), n, i);
            }
            assert!((&l * l.transpose() - &m).norm() < 1e-12 * m.norm());
            let mut y = b.clone();
            forward(f.as_slice(), n, y.as_mut_slice());
            assert!((&l * &y - &b).norm() < 1e-12 * b.norm());
            // factor() then solve() is factor_solve(), bit for bit.
            let (mut g, mut z) = (m.clone(), b.clone());
            assert!(factor(g.as_mut_slice(), n));
            solve(g.as_slice(), n, z.as_mut_slice());
            assert_eq!((g, z), (f, x));
        }
    }

    #[test]
    fn fixed_sizes_are_bit_identical_to_the_run_time_size() {
        for n in [6, 7] {
            let m = spd(n);
            let b = DVector::from_fn(n, |i, _| 1.0 / (i as f64 + 0.7));
            let (mut f, mut x) = (m.clone(), b.clone());
            assert!(factor_solve(f.as_mut_slice(), n, x.as_mut_slice()));
            let (mut g, mut y) = (m.clone(), b.clone());
            let n_var = std::hint::black_box(n);
            assert!(factor_n(g.as_mut_slice(), n_var));
            forward_n(g.as_slice(), n_var, y.as_mut_slice());
            backward_n(g.as_slice(), n_var, y.as_mut_slice());
            assert_eq!((f, x), (g, y), "n = {n}");
        }
    }

    #[test]
    fn rejects_a_matrix_that_is_not_positive_definite() {
        let mut m = DMatrix::<f64>::identity(7, 7);
        m[(4, 4)] = -1.0;
        assert!(!factor_solve(m.as_mut_slice(), 7, &mut [1.0; 7]));
        let mut m = DMatrix::<f64>::identity(7, 7);
        m[(2, 2)] = f64::NAN;
        assert!(!factor_solve(m.as_mut_slice(), 7, &mut [1.0; 7]));
    }
}

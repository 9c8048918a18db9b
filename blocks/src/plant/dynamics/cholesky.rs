//! Cholesky factor and solves of a symmetric positive definite matrix `M = L L^T`
//! (the joint-space mass matrix here and in the controller's task inertia), in place
//! on column-major slices, without allocating.
//!
//! One body per column (row) of each operation, looped over at a run-time size, and for
//! the sizes of the project's arms (6 and 7 joints) called once per column with the
//! index and size constants ([`fixed`]), so that every loop bound is a constant and the
//! compiler unrolls the whole factor and solve (the run-time loop
//! inlined at `n = 7` was not unrolled: 750 instructions per factor under callgrind
//! against the unrolled one's, see the README's speed section). The public functions
//! dispatch 6 and 7 there and any other size to the run-time body. Every size computes
//! the same operations in the same order (bit-identical).
//!
//! **The factor's diagonal holds `1 / L_ii`**, not `L_ii`: the solves multiply by it
//! instead of dividing, which takes the division's latency (13 cycles against 3 on
//! this machine's cores) out of their dependency chains. [`diagonal`] gives `L_ii`.

/// Factors `m` in place at a run-time size `n` (see [`factor`]); false if it is not
/// numerically positive definite.
#[inline(always)]
fn factor_n(m: &mut [f64], n: usize) -> bool {
    (0..n).all(|j| factor_column(m, j, n))
}

/// Column `j` of the factor of the `n x n` matrix `m`, the earlier columns done. Inlined
/// with constant `j` and `n` (the fixed sizes below) its loops are unrolled completely.
#[inline(always)]
fn factor_column(m: &mut [f64], j: usize, n: usize) -> bool {
    let m = &mut m[..n * n]; // one bounds check here, none in the loops at a fixed n
    let mut d = m[j + n * j];
    for k in 0..j {
        d -= m[j + n * k] * m[j + n * k];
    }
    if !(d > 0.0 && d.is_finite()) {
        return false;
    }
    let inv = 1.0 / d.sqrt();
    m[j + n * j] = inv;
    for i in j + 1..n {
        let mut s = m[i + n * j];
        for k in 0..j {
            s -= m[i + n * k] * m[j + n * k];
        }
        m[i + n * j] = s * inv;
    }
    true
}

/// Solves `L y = b` in place (`L` in the lower triangle of `l`).
#[inline(always)]
fn forward_n(l: &[f64], n: usize, b: &mut [f64]) {
    (0..n).for_each(|i| forward_row(l, b, i, n));
}

/// Row `i` of [`forward_n`] (unrolled when inlined with constant `i` and `n`).
#[inline(always)]
fn forward_row(l: &[f64], b: &mut [f64], i: usize, n: usize) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    let mut s = b[i];
    for k in 0..i {
        s -= l[i + n * k] * b[k];
    }
    b[i] = s * l[i + n * i];
}

/// Solves `L^T y = b` in place.
#[inline(always)]
fn backward_n(l: &[f64], n: usize, b: &mut [f64]) {
    (0..n).rev().for_each(|i| backward_row(l, b, i, n));
}

/// Row `i` of [`backward_n`] (unrolled when inlined with constant `i` and `n`).
#[inline(always)]
fn backward_row(l: &[f64], b: &mut [f64], i: usize, n: usize) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    let mut s = b[i];
    for k in i + 1..n {
        s -= l[k + n * i] * b[k];
    }
    b[i] = s * l[i + n * i];
}

/// The columns (rows) of a fixed size, one call per constant index: the factor stops
/// at the first column that is not positive definite, like `factor_n`.
macro_rules! fixed_size {
    ($factor:ident, $forward:ident, $backward:ident, $n:literal, [$($j:literal),*], [$($r:literal),*]) => {
        #[inline(always)]
        fn $factor(m: &mut [f64]) -> bool {
            let m = &mut m[..$n * $n];
            $(factor_column(m, $j, $n))&&*
        }
        #[inline(always)]
        fn $forward(l: &[f64], b: &mut [f64]) {
            let (l, b) = (&l[..$n * $n], &mut b[..$n]);
            $(forward_row(l, b, $j, $n);)*
        }
        #[inline(always)]
        fn $backward(l: &[f64], b: &mut [f64]) {
            let (l, b) = (&l[..$n * $n], &mut b[..$n]);
            $(backward_row(l, b, $r, $n);)*
        }
    };
}

fixed_size!(factor_6, forward_6, backward_6, 6, [0, 1, 2, 3, 4, 5], [5, 4, 3, 2, 1, 0]);
fixed_size!(factor_7, forward_7, backward_7, 7, [0, 1, 2, 3, 4, 5, 6], [6, 5, 4, 3, 2, 1, 0]);

/// The operations at a compile-time size `N`: fully unrolled for 6 and 7 (one
/// function per column or row, the loops' bounds constants), the run-time-size body
/// otherwise; the same operations in the same order at every size.
pub mod fixed {
    use super::{backward_6, backward_7, backward_n, factor_6, factor_7, factor_n, forward_6, forward_7, forward_n};

    /// [`super::factor`] for `N x N`.
    pub fn factor<const N: usize>(m: &mut [f64]) -> bool {
        match N {
            6 => factor_6(m),
            7 => factor_7(m),
            _ => factor_n(m, N),
        }
    }

    /// [`super::forward`] for `N x N`.
    pub fn forward<const N: usize>(l: &[f64], b: &mut [f64]) {
        match N {
            6 => forward_6(l, b),
            7 => forward_7(l, b),
            _ => forward_n(l, N, b),
        }
    }

    /// `L^T y = b` for `N x N`.
    fn backward<const N: usize>(l: &[f64], b: &mut [f64]) {
        match N {
            6 => backward_6(l, b),
            7 => backward_7(l, b),
            _ => backward_n(l, N, b),
        }
    }

    /// [`super::solve`] for `N x N`.
    pub fn solve<const N: usize>(l: &[f64], b: &mut [f64]) {
        forward::<N>(l, b);
        backward::<N>(l, b);
    }

    /// [`super::factor_solve`] for `N x N`.
    pub fn factor_solve<const N: usize>(m: &mut [f64], b: &mut [f64]) -> bool {
        if !factor::<N>(m) {
            return false;
        }
        forward::<N>(m, b);
        backward::<N>(m, b);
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

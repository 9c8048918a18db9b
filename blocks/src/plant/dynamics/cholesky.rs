//! Cholesky factor and solves of the joint-space mass matrix `M = L L^T`, in place
//! on column-major slices, without allocating.
//!
//! The loops take the size at run time but are inlined into [`factor_solve`], which
//! calls them with the literal 7 for a 7-joint arm: the compiler then unrolls them as
//! it would a fixed-size matrix (121 ns instead of 197 ns for nalgebra's dynamic
//! `Cholesky` + solve on the project's machine; `benches/dynamics.rs`).

/// Factors the symmetric `n x n` matrix `m` (lower triangle read) into its lower
/// triangle, `m = L L^T`. Returns false if `m` is not numerically positive definite.
#[inline(always)]
fn factor_n(m: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = m[j + n * j];
        for k in 0..j {
            d -= m[j + n * k] * m[j + n * k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let djj = d.sqrt();
        m[j + n * j] = djj;
        for i in j + 1..n {
            let mut s = m[i + n * j];
            for k in 0..j {
                s -= m[i + n * k] * m[j + n * k];
            }
            m[i + n * j] = s / djj;
        }
    }
    true
}

/// Solves `L y = b` in place (`L` in the lower triangle of `l`).
#[inline(always)]
fn forward_n(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i + n * k] * b[k];
        }
        b[i] = s / l[i + n * i];
    }
}

/// Solves `L^T y = b` in place.
#[inline(always)]
fn backward_n(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k + n * i] * b[k];
        }
        b[i] = s / l[i + n * i];
    }
}

#[inline(always)]
fn factor_solve_n(m: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    if !factor_n(m, n) {
        return false;
    }
    forward_n(m, n, b);
    backward_n(m, n, b);
    true
}

/// Factors `m` (`n x n`, column-major, overwritten by `L` in its lower triangle) and
/// solves `M x = b` in place. Returns false (and leaves `b` partly solved) if `m` is
/// not numerically positive definite.
pub fn factor_solve(m: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    if n == 7 {
        factor_solve_n(m, 7, b)
    } else {
        factor_solve_n(m, n, b)
    }
}

/// Solves `L y = b` in place with the factor left by [`factor_solve`].
pub fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    if n == 7 {
        forward_n(l, 7, b)
    } else {
        forward_n(l, n, b)
    }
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
        for n in [1, 3, 7, 9] {
            let m = spd(n);
            let b = DVector::from_fn(n, |i, _| i as f64 - 2.5);
            let reference = m.clone().cholesky().unwrap().solve(&b);
            let (mut f, mut x) = (m.clone(), b.clone());
            assert!(factor_solve(f.as_mut_slice(), n, x.as_mut_slice()));
            assert!((&x - &reference).norm() < 1e-12 * reference.norm(), "n = {n}");
            // The factor: L L^T = M, and forward() solves with L.
            let l = f.lower_triangle();
            assert!((&l * l.transpose() - &m).norm() < 1e-12 * m.norm());
            let mut y = b.clone();
            forward(f.as_slice(), n, y.as_mut_slice());
            assert!((&l * &y - &b).norm() < 1e-12 * b.norm());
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

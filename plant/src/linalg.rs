//! Small dense linear-algebra helpers: in-place Cholesky for the Schur complement, null space.

use nalgebra::DMatrix;

/// Solve `A x = b` for a symmetric positive definite `A` (row-major `m × m` in `a`, destroyed)
/// by Cholesky factorisation in place; `b` is overwritten by `x`. Returns false if `A` is not
/// positive definite.
pub fn cholesky_solve_in_place(a: &mut [f64], m: usize, b: &mut [f64]) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * m + k] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k * m + i] * b[k];
        }
        b[i] = s / a[i * m + i];
    }
    true
}

/// Orthonormal basis (columns) of the null space of `g` (rows × n): eigenvectors of GᵀG whose
/// eigenvalue (a squared singular value) is below `rel_tol · σ_max²`.
pub fn null_space(g: &DMatrix<f64>, rel_tol: f64) -> DMatrix<f64> {
    let n = g.ncols();
    if g.nrows() == 0 {
        return DMatrix::identity(n, n);
    }
    // Null space of G = eigenvectors of GᵀG with zero eigenvalue.
    let gtg = g.transpose() * g;
    let eig = gtg.symmetric_eigen();
    let smax = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    let cols: Vec<usize> = (0..n)
        .filter(|&i| eig.eigenvalues[i] <= rel_tol * smax)
        .collect();
    DMatrix::from_fn(n, cols.len(), |i, j| eig.eigenvectors[(i, cols[j])])
}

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

/// Basis (columns) of the null space of `g` (rows × n) by Gauss-Jordan elimination with
/// complete pivoting: `g` is brought to reduced row-echelon form with pivot columns P and free
/// columns F, and each free column f gives the vector x_f = 1, x_P = −(RREF)[:, f]. Pivots
/// below `rel_tol · max |g|` end the elimination (rank deficiency). The basis is not
/// orthonormal, which the reduced problems TᵀKT, TᵀMT do not need; it avoids an eigen- or
/// singular-value decomposition of the mostly-zero GᵀG.
pub fn null_space(g: &DMatrix<f64>, rel_tol: f64) -> DMatrix<f64> {
    let (m, n) = (g.nrows(), g.ncols());
    let mut a = g.clone();
    let scale = a.amax();
    let mut pivot_col = Vec::new();
    let mut is_pivot = vec![false; n];
    for r in 0..m {
        let mut best = (0.0, r, 0);
        for i in r..m {
            for j in (0..n).filter(|&j| !is_pivot[j]) {
                if a[(i, j)].abs() > best.0 {
                    best = (a[(i, j)].abs(), i, j);
                }
            }
        }
        let (val, pi, pj) = best;
        if val <= rel_tol * scale || val == 0.0 {
            break;
        }
        a.swap_rows(r, pi);
        let p = a[(r, pj)];
        for j in 0..n {
            a[(r, j)] /= p;
        }
        for i in (0..m).filter(|&i| i != r) {
            let f = a[(i, pj)];
            if f != 0.0 {
                for j in 0..n {
                    a[(i, j)] -= f * a[(r, j)];
                }
            }
        }
        is_pivot[pj] = true;
        pivot_col.push(pj);
    }
    let free: Vec<usize> = (0..n).filter(|&j| !is_pivot[j]).collect();
    let mut t = DMatrix::zeros(n, free.len());
    for (c, &f) in free.iter().enumerate() {
        t[(f, c)] = 1.0;
        for (r, &pc) in pivot_col.iter().enumerate() {
            t[(pc, c)] = -a[(r, f)];
        }
    }
    t
}

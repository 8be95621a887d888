//! Small dense linear-algebra helpers: in-place Cholesky for the Schur complement, null space.

use nalgebra::{DMatrix, DVector};

/// Solve `A x = b` for a symmetric positive definite `A` (row-major `m × m` in `a`, destroyed)
/// by Cholesky factorisation in place; `b` is overwritten by `x`. Only the lower triangle of
/// `a` is read. Returns false if `A` is not positive definite.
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

/// A square matrix stored as independent dense diagonal blocks over index sets (the connected
/// components of its nonzero pattern). The mechanism's M, C, K and S have no coupling between
/// beams or with the head (only the constraints couple them), so products cost Σ bᵢ² instead
/// of n².
#[derive(Debug, Clone)]
pub struct BlockDiagonal {
    n: usize,
    blocks: Vec<(Vec<usize>, DMatrix<f64>)>,
    /// For each index: (block, position within the block).
    place: Vec<(usize, usize)>,
}

impl BlockDiagonal {
    /// Blocks from the union of the nonzero patterns of `patterns` (all n × n), with the
    /// values of `a` (which must not couple different blocks).
    pub fn from_patterns(a: &DMatrix<f64>, patterns: &[&DMatrix<f64>]) -> Self {
        let n = a.nrows();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for m in patterns.iter().copied().chain(std::iter::once(a)) {
            for j in 0..n {
                for i in 0..n {
                    if m[(i, j)] != 0.0 {
                        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                        if ri != rj {
                            parent[ri] = rj;
                        }
                    }
                }
            }
        }
        let mut root_block = vec![usize::MAX; n];
        let mut sets: Vec<Vec<usize>> = Vec::new();
        for i in 0..n {
            let r = find(&mut parent, i);
            if root_block[r] == usize::MAX {
                root_block[r] = sets.len();
                sets.push(Vec::new());
            }
            sets[root_block[r]].push(i);
        }
        let mut place = vec![(0, 0); n];
        let blocks = sets
            .into_iter()
            .enumerate()
            .map(|(b, idx)| {
                for (p, &i) in idx.iter().enumerate() {
                    place[i] = (b, p);
                }
                let m = DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
                (idx, m)
            })
            .collect();
        BlockDiagonal { n, blocks, place }
    }

    /// The same block structure with the values of `a`.
    pub fn with_values(&self, a: &DMatrix<f64>) -> Self {
        let blocks = self
            .blocks
            .iter()
            .map(|(idx, _)| {
                let m = DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
                (idx.clone(), m)
            })
            .collect();
        BlockDiagonal {
            n: self.n,
            blocks,
            place: self.place.clone(),
        }
    }

    /// Inverse, block by block, by Cholesky; `None` if a block is not positive definite.
    pub fn inverse_spd(&self) -> Option<Self> {
        let blocks = self
            .blocks
            .iter()
            .map(|(idx, m)| Some((idx.clone(), m.clone().cholesky()?.inverse())))
            .collect::<Option<Vec<_>>>()?;
        Some(BlockDiagonal {
            n: self.n,
            blocks,
            place: self.place.clone(),
        })
    }

    /// y = A x.
    pub fn mul_to(&self, x: &DVector<f64>, y: &mut DVector<f64>) {
        debug_assert_eq!(x.len(), self.n);
        for (idx, m) in &self.blocks {
            for (r, &i) in idx.iter().enumerate() {
                let mut s = 0.0;
                for (c, &j) in idx.iter().enumerate() {
                    s += m[(r, c)] * x[j];
                }
                y[i] = s;
            }
        }
    }

    /// y += A x.
    pub fn mul_add_to(&self, x: &DVector<f64>, y: &mut DVector<f64>) {
        for (idx, m) in &self.blocks {
            for (r, &i) in idx.iter().enumerate() {
                let mut s = 0.0;
                for (c, &j) in idx.iter().enumerate() {
                    s += m[(r, c)] * x[j];
                }
                y[i] += s;
            }
        }
    }

    /// ½ xᵀ A x.
    pub fn half_quadratic(&self, x: &DVector<f64>) -> f64 {
        let mut e = 0.0;
        for (idx, m) in &self.blocks {
            for (r, &i) in idx.iter().enumerate() {
                let mut s = 0.0;
                for (c, &j) in idx.iter().enumerate() {
                    s += m[(r, c)] * x[j];
                }
                e += x[i] * s;
            }
        }
        0.5 * e
    }

    /// y += alpha · (column `col` of A).
    pub fn add_column_to(&self, col: usize, alpha: f64, y: &mut [f64]) {
        let (b, p) = self.place[col];
        let (idx, m) = &self.blocks[b];
        for (r, &i) in idx.iter().enumerate() {
            y[i] += alpha * m[(r, p)];
        }
    }
}

//! Implicit integrator for the index-3 constrained linear system with moving constraints.
//!
//! Solves `M ü + C u̇ + K u + G(t)ᵀλ = f(t)`, `G(t) u = 0` with the generalised-α method in
//! the form of Arnold & Brüls (2007, "Convergence of the generalized-α scheme for constrained
//! mechanical systems", Multibody Syst. Dyn. 18): Newmark's (1959) update with an auxiliary
//! acceleration `a`,
//!
//! ```text
//! u₁ = u₀ + h v₀ + h²(½ − β) a₀ + h² β a₁          v₁ = v₀ + h (1 − γ) a₀ + h γ a₁
//! (1 − α_m) a₁ + α_m a₀ = (1 − α_f) ü₁ + α_f ü₀
//! ```
//! and the equations of motion and the constraints enforced exactly at t₁ (position level,
//! index 3). Chung & Hulbert (1993) give α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1),
//! γ = ½ + α_f − α_m, β = ¼(γ + ½)²: second order, unconditionally stable, with high-frequency
//! dissipation set by ρ∞. Newmark's average acceleration is α_m = α_f = 0, β = ¼, γ = ½
//! (exactly energy-conserving for a linear undamped system with fixed constraints); HHT-α
//! (Hilber, Hughes & Taylor 1977) is α_m = 0, α_f = −α with α ∈ [−⅓, 0].
//!
//! With u₁ as unknown, a₁ = (u₁ − û)/(βh²) where û is the predictor, and the step is the
//! saddle-point system `[S Gᵀ; G 0] [u₁; λ₁] = [r; 0]` with the constant effective matrix
//!
//! ```text
//! S = (1 − α_m)/((1 − α_f) β h²) M + γ/(β h) C + K.
//! ```
//! S is inverted once; per step only G changes (a few sparse rows), so the step solves the
//! small Schur complement `(G S⁻¹ Gᵀ) λ = G S⁻¹ r` and sets `u₁ = S⁻¹ (r − Gᵀλ)`.

use nalgebra::{DMatrix, DVector};

use crate::linalg::{cholesky_solve_in_place, BlockDiagonal};

/// Time-integration scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// Newmark average acceleration (trapezoidal rule): β = ¼, γ = ½, no numerical damping.
    NewmarkAverageAcceleration,
    /// HHT-α with α ∈ [−⅓, 0].
    Hht {
        /// The HHT parameter α (≤ 0).
        alpha: f64,
    },
    /// Generalised-α with spectral radius at infinity ρ∞ ∈ [0, 1].
    GeneralizedAlpha {
        /// Spectral radius at infinite frequency.
        rho_inf: f64,
    },
}

impl Default for Scheme {
    /// Generalised-α with ρ∞ = 0.8: mild damping of the constraint-induced spurious
    /// high-frequency content of the index-3 formulation, second order.
    fn default() -> Self {
        Scheme::GeneralizedAlpha { rho_inf: 0.8 }
    }
}

/// The four parameters (α_m, α_f, β, γ) of a scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeParams {
    /// α_m.
    pub alpha_m: f64,
    /// α_f.
    pub alpha_f: f64,
    /// Newmark β.
    pub beta: f64,
    /// Newmark γ.
    pub gamma: f64,
}

impl Scheme {
    /// The parameters of the scheme.
    pub fn params(self) -> SchemeParams {
        match self {
            Scheme::NewmarkAverageAcceleration => SchemeParams {
                alpha_m: 0.0,
                alpha_f: 0.0,
                beta: 0.25,
                gamma: 0.5,
            },
            Scheme::Hht { alpha } => SchemeParams {
                alpha_m: 0.0,
                alpha_f: -alpha,
                beta: 0.25 * (1.0 - alpha) * (1.0 - alpha),
                gamma: 0.5 - alpha,
            },
            Scheme::GeneralizedAlpha { rho_inf } => {
                let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
                let alpha_f = rho_inf / (rho_inf + 1.0);
                let gamma = 0.5 + alpha_f - alpha_m;
                SchemeParams {
                    alpha_m,
                    alpha_f,
                    beta: 0.25 * (gamma + 0.5) * (gamma + 0.5),
                    gamma,
                }
            }
        }
    }

    /// True if the parameters are in the scheme's stable range.
    pub fn is_valid(self) -> bool {
        match self {
            Scheme::NewmarkAverageAcceleration => true,
            Scheme::Hht { alpha } => (-1.0 / 3.0..=0.0).contains(&alpha),
            Scheme::GeneralizedAlpha { rho_inf } => (0.0..=1.0).contains(&rho_inf),
        }
    }
}

/// Why a step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepFailure {
    /// The Schur complement G S⁻¹ Gᵀ is singular.
    SingularConstraints,
}

/// State and factorisation of the constrained generalised-α integrator.
#[derive(Debug, Clone)]
pub struct ConstrainedAlpha {
    h: f64,
    p: SchemeParams,
    m: BlockDiagonal,
    c: BlockDiagonal,
    k: BlockDiagonal,
    s_inv: BlockDiagonal,
    /// Deformation u.
    pub u: DVector<f64>,
    /// Deformation rate u̇.
    pub v: DVector<f64>,
    /// Auxiliary acceleration a of Arnold & Brüls.
    pub a: DVector<f64>,
    /// True acceleration ü.
    pub udd: DVector<f64>,
    /// Lagrange multipliers λ at the current time.
    pub lambda: Vec<f64>,
    u_pred: DVector<f64>,
    v_pred: DVector<f64>,
    w1: DVector<f64>,
    w2: DVector<f64>,
    rhs: DVector<f64>,
    x: DVector<f64>,
    z: Vec<f64>,
    schur: Vec<f64>,
}

impl ConstrainedAlpha {
    /// Build the integrator for the matrices (M, C, K) and step `h_s`; factorises S once.
    /// The matrices are stored as the diagonal blocks of their common nonzero pattern (for the
    /// mechanism: one block per beam, one per head DOF). Returns `None` if S is not positive
    /// definite.
    pub fn new(
        m: &DMatrix<f64>,
        c: &DMatrix<f64>,
        k: &DMatrix<f64>,
        h_s: f64,
        scheme: Scheme,
    ) -> Option<Self> {
        let n = m.nrows();
        let p = scheme.params();
        let c1 = (1.0 - p.alpha_m) / ((1.0 - p.alpha_f) * p.beta * h_s * h_s);
        let c2 = p.gamma / (p.beta * h_s);
        let s = m * c1 + c * c2 + k;
        let s_block = BlockDiagonal::from_patterns(&s, &[m, c, k]);
        let s_inv = s_block.inverse_spd()?;
        Some(ConstrainedAlpha {
            h: h_s,
            p,
            m: s_block.with_values(m),
            c: s_block.with_values(c),
            k: s_block.with_values(k),
            s_inv,
            u: DVector::zeros(n),
            v: DVector::zeros(n),
            a: DVector::zeros(n),
            udd: DVector::zeros(n),
            lambda: Vec::new(),
            u_pred: DVector::zeros(n),
            v_pred: DVector::zeros(n),
            w1: DVector::zeros(n),
            w2: DVector::zeros(n),
            rhs: DVector::zeros(n),
            x: DVector::zeros(n),
            z: Vec::new(),
            schur: Vec::new(),
        })
    }

    /// Time step, s.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Set the state (u, u̇) and compute the consistent acceleration and multipliers from
    /// `M ü + Gᵀλ = f − C u̇ − K u`, `G ü = 0` (the constraint's time derivatives are neglected
    /// in the acceleration condition; exact for a start from rest).
    pub fn initialize(
        &mut self,
        u: &DVector<f64>,
        v: &DVector<f64>,
        f: &DVector<f64>,
        rows: &[Vec<(usize, f64)>],
    ) -> Result<(), StepFailure> {
        self.u.copy_from(u);
        self.v.copy_from(v);
        let mut r = -f.clone();
        self.c.mul_add_to(v, &mut r);
        self.k.mul_add_to(u, &mut r);
        let r = -r;
        let minv = self
            .m
            .inverse_spd()
            .ok_or(StepFailure::SingularConstraints)?;
        let mut work = Work {
            z: &mut self.z,
            schur: &mut self.schur,
            x: &mut self.x,
            lambda: &mut self.lambda,
        };
        schur_solve(&minv, &r, rows, &mut work)?;
        self.udd.copy_from(&self.x);
        self.a.copy_from(&self.x);
        Ok(())
    }

    /// Advance one step to t₁ with load `f1` and constraint rows `rows` at t₁.
    pub fn step(
        &mut self,
        f1: &DVector<f64>,
        rows: &[Vec<(usize, f64)>],
    ) -> Result<(), StepFailure> {
        let SchemeParams {
            alpha_m,
            alpha_f,
            beta,
            gamma,
        } = self.p;
        let h = self.h;
        let c1 = (1.0 - alpha_m) / ((1.0 - alpha_f) * beta * h * h);
        let c2 = gamma / (beta * h);
        let n = self.u.len();
        for i in 0..n {
            self.u_pred[i] = self.u[i] + h * self.v[i] + h * h * (0.5 - beta) * self.a[i];
            self.v_pred[i] = self.v[i] + h * (1.0 - gamma) * self.a[i];
            // w1 multiplies M, w2 multiplies C in the right-hand side.
            self.w1[i] = c1 * self.u_pred[i]
                - (alpha_m * self.a[i] - alpha_f * self.udd[i]) / (1.0 - alpha_f);
            self.w2[i] = c2 * self.u_pred[i] - self.v_pred[i];
        }
        self.rhs.copy_from(f1);
        self.m.mul_add_to(&self.w1, &mut self.rhs);
        self.c.mul_add_to(&self.w2, &mut self.rhs);
        let mut work = Work {
            z: &mut self.z,
            schur: &mut self.schur,
            x: &mut self.x,
            lambda: &mut self.lambda,
        };
        schur_solve(&self.s_inv, &self.rhs, rows, &mut work)?;
        let u1 = &self.x;
        for i in 0..n {
            let a1 = (u1[i] - self.u_pred[i]) / (beta * h * h);
            let udd1 = ((1.0 - alpha_m) * a1 + alpha_m * self.a[i] - alpha_f * self.udd[i])
                / (1.0 - alpha_f);
            self.u[i] = u1[i];
            self.v[i] = self.v_pred[i] + gamma * h * a1;
            self.a[i] = a1;
            self.udd[i] = udd1;
        }
        Ok(())
    }

    /// ½ uᵀ K u.
    pub fn strain_energy(&self) -> f64 {
        self.k.half_quadratic(&self.u)
    }

    /// ½ u̇ᵀ M u̇ (kinetic energy of the deformation rate alone).
    pub fn deformation_kinetic_energy(&self) -> f64 {
        self.m.half_quadratic(&self.v)
    }
}

/// Work buffers of the Schur-complement solve, reused from step to step.
struct Work<'a> {
    z: &'a mut Vec<f64>,
    schur: &'a mut Vec<f64>,
    x: &'a mut DVector<f64>,
    lambda: &'a mut Vec<f64>,
}

/// Solve the saddle point `[A Gᵀ; G 0] [x; λ] = [r; 0]` given `a_inv = A⁻¹`, through the
/// Schur complement: `(G A⁻¹ Gᵀ) λ = G A⁻¹ r`, `x = A⁻¹ r − (A⁻¹ Gᵀ) λ`. Results in
/// `work.x`, `work.lambda`; no allocation once the buffers have their size.
fn schur_solve(
    a_inv: &BlockDiagonal,
    r: &DVector<f64>,
    rows: &[Vec<(usize, f64)>],
    work: &mut Work<'_>,
) -> Result<(), StepFailure> {
    let n = r.len();
    let m = rows.len();
    let x = &mut *work.x;
    a_inv.mul_to(r, x);
    work.lambda.clear();
    if m == 0 {
        return Ok(());
    }
    // Z = A⁻¹ Gᵀ, column-major n × m; each row of G has a few entries, each picking one
    // (block-sparse) column of A⁻¹.
    let z = &mut *work.z;
    z.clear();
    z.resize(n * m, 0.0);
    for (j, row) in rows.iter().enumerate() {
        let zj = &mut z[j * n..(j + 1) * n];
        for &(col, coeff) in row {
            a_inv.add_column_to(col, coeff, zj);
        }
    }
    let schur = &mut *work.schur;
    schur.clear();
    schur.resize(m * m, 0.0);
    let lambda = &mut *work.lambda;
    lambda.resize(m, 0.0);
    // G A⁻¹ Gᵀ is symmetric and the Cholesky factorisation reads its lower triangle only.
    for (i, row) in rows.iter().enumerate() {
        for j in 0..=i {
            schur[i * m + j] = row.iter().map(|&(c, g)| g * z[j * n + c]).sum();
        }
        lambda[i] = row.iter().map(|&(c, g)| g * x[c]).sum();
    }
    if !cholesky_solve_in_place(schur, m, lambda) {
        return Err(StepFailure::SingularConstraints);
    }
    for (j, &l) in lambda.iter().enumerate() {
        for (xi, zi) in x.iter_mut().zip(&z[j * n..(j + 1) * n]) {
            *xi -= l * zi;
        }
    }
    Ok(())
}

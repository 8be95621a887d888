//! Modal analysis of the constrained mechanism at a given (x_i, y_i).
//!
//! The constraints G u = 0 hold the contact points; with a basis T of the null
//! space of G (u = T z), the undamped modes solve the symmetric generalised eigenproblem
//! `(TᵀKT) z = ω² (TᵀMT) z`, reduced to standard form by the Cholesky factor of TᵀMT.

use nalgebra::{DMatrix, DVector};

use crate::{
    assembly::Mechanism, constraints::Constraints, error::PlantError, linalg::null_space,
    spec::MechanismSpec,
};

/// Natural frequencies and mode shapes, ascending.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Undamped natural frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalised mode shapes in model coordinates (φᵀMφ = 1).
    pub shapes: Vec<DVector<f64>>,
    /// Modal damping ratios φᵀCφ / (2ω) (C is not exactly proportional with supports; this is
    /// the diagonal approximation).
    pub damping_ratios: Vec<f64>,
}

/// Solve `K φ = ω² M φ` for symmetric K and symmetric positive definite M: returns
/// (ω², M-orthonormal eigenvectors as columns), ascending.
pub fn generalized_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), PlantError> {
    let chol = m
        .clone()
        .cholesky()
        .ok_or(PlantError::NotPositiveDefinite { what: "mass" })?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or(PlantError::NotPositiveDefinite { what: "mass" })?;
    let mut a = &linv * k * linv.transpose();
    a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let vals = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vecs = linv.transpose()
        * DMatrix::from_fn(eig.eigenvectors.nrows(), order.len(), |r, c| {
            eig.eigenvectors[(r, order[c])]
        });
    Ok((vals, vecs))
}

/// Modes of the mechanism `spec` with the head at `x_m` and the central beam at `y_m`.
pub fn modal(spec: &MechanismSpec, x_m: f64, y_m: f64) -> Result<Modes, PlantError> {
    let mech = Mechanism::new(spec)?;
    modal_of(&mech, x_m, y_m)
}

/// Modes of an assembled mechanism at (x_m, y_m).
pub fn modal_of(mech: &Mechanism, x_m: f64, y_m: f64) -> Result<Modes, PlantError> {
    let mut cons = Constraints::new(mech);
    cons.update(mech, x_m, y_m);
    let g = cons.to_dense(mech.n_dofs());
    let t = null_space(&g, 1e-10);
    let mr = t.transpose() * mech.mass() * &t;
    let kr = t.transpose() * mech.stiffness() * &t;
    let (w2, z) = generalized_eigen(&kr, &mr)?;
    let mut modes = Modes {
        frequencies_hz: Vec::new(),
        shapes: Vec::new(),
        damping_ratios: Vec::new(),
    };
    for (i, &l) in w2.iter().enumerate() {
        let w = l.max(0.0).sqrt();
        let phi = &t * z.column(i);
        let zeta = if w > 0.0 {
            phi.dot(&(mech.damping() * &phi)) / (2.0 * w)
        } else {
            f64::INFINITY
        };
        modes.frequencies_hz.push(w / (2.0 * std::f64::consts::PI));
        modes.shapes.push(phi);
        modes.damping_ratios.push(zeta);
    }
    Ok(modes)
}

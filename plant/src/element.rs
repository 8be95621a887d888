//! Euler-Bernoulli 2-D frame element: axial bar + Hermite bending, consistent mass (eqs. 6, 8).
//!
//! Local degrees of freedom, three per node, in the order `[u1, v1, θ1, u2, v2, θ2]`: axial
//! displacement u, transverse displacement v and slope θ = dv/ds, where s runs from node 1 to
//! node 2. The matrices are the closed forms of the integrals of eqs. 6 and 8 of the paper
//! (Przemieniecki 1968; Craig 1981, ch. 14):
//!
//! ```text
//! axial:    M = ρAl/6 [2 1; 1 2]          K = EA/l [1 -1; -1 1]
//! bending:  M = ρAl/420 [156 22l 54 -13l; 22l 4l² 13l -3l²; 54 13l 156 -22l; -13l -3l² -22l 4l²]
//!           K = EI/l³ [12 6l -12 6l; 6l 4l² -6l 2l²; -12 -6l 12 -6l; 6l 2l² -6l 4l²]
//! ```
//! Axial and bending motions are uncoupled in a straight element (small deformations).

use nalgebra::{DMatrix, SMatrix};

use crate::{material::Material, section::Section};

/// 6×6 element matrix in the local order `[u1, v1, θ1, u2, v2, θ2]`.
pub type ElementMatrix = SMatrix<f64, 6, 6>;

/// Positions of the axial DOFs `[u1, u2]` in the local element order.
pub const AXIAL_DOFS: [usize; 2] = [0, 3];
/// Positions of the bending DOFs `[v1, θ1, v2, θ2]` in the local element order.
pub const BENDING_DOFS: [usize; 4] = [1, 2, 4, 5];

/// A straight Euler-Bernoulli frame element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameElement {
    /// Element length l, m.
    pub length_m: f64,
    /// Cross-section.
    pub section: Section,
    /// Material.
    pub material: Material,
}

impl FrameElement {
    /// An element of length `length_m`.
    pub fn new(length_m: f64, section: Section, material: Material) -> Self {
        FrameElement {
            length_m,
            section,
            material,
        }
    }

    /// Axial consistent mass ρAl/6·[2 1; 1 2] (eq. 6 with φ of eq. 7).
    pub fn axial_mass(&self) -> [[f64; 2]; 2] {
        let c = self.material.density_kg_m3 * self.section.area_m2 * self.length_m / 6.0;
        [[2.0 * c, c], [c, 2.0 * c]]
    }

    /// Axial stiffness EA/l·[1 −1; −1 1] (eq. 6).
    pub fn axial_stiffness(&self) -> [[f64; 2]; 2] {
        let c = self.material.youngs_modulus_pa * self.section.area_m2 / self.length_m;
        [[c, -c], [-c, c]]
    }

    /// Bending consistent mass ρAl/420·[...] on `[v1, θ1, v2, θ2]` (eq. 8 with ψ of eq. 9).
    pub fn bending_mass(&self) -> [[f64; 4]; 4] {
        let l = self.length_m;
        let c = self.material.density_kg_m3 * self.section.area_m2 * l / 420.0;
        let m = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        m.map(|row| row.map(|x| c * x))
    }

    /// Bending stiffness EI/l³·[...] on `[v1, θ1, v2, θ2]` (eq. 8).
    pub fn bending_stiffness(&self) -> [[f64; 4]; 4] {
        let l = self.length_m;
        let c = self.material.youngs_modulus_pa * self.section.second_moment_m4 / l.powi(3);
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        k.map(|row| row.map(|x| c * x))
    }

    /// Full 6×6 consistent mass matrix.
    pub fn mass(&self) -> ElementMatrix {
        combine(self.axial_mass(), self.bending_mass())
    }

    /// Full 6×6 stiffness matrix.
    pub fn stiffness(&self) -> ElementMatrix {
        combine(self.axial_stiffness(), self.bending_stiffness())
    }
}

fn combine(axial: [[f64; 2]; 2], bending: [[f64; 4]; 4]) -> ElementMatrix {
    let mut m = ElementMatrix::zeros();
    for (i, &gi) in AXIAL_DOFS.iter().enumerate() {
        for (j, &gj) in AXIAL_DOFS.iter().enumerate() {
            m[(gi, gj)] = axial[i][j];
        }
    }
    for (i, &gi) in BENDING_DOFS.iter().enumerate() {
        for (j, &gj) in BENDING_DOFS.iter().enumerate() {
            m[(gi, gj)] = bending[i][j];
        }
    }
    m
}

/// Mass and stiffness of a straight beam of `n_elements` equal elements, assembled over its
/// `n_elements + 1` nodes (node-major, three DOFs per node `[u, v, θ]`), free of supports.
pub fn beam_matrices(
    n_elements: usize,
    length_m: f64,
    section: Section,
    material: Material,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = 3 * (n_elements + 1);
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let el = FrameElement::new(length_m / n_elements as f64, section, material);
    let (me, ke) = (el.mass(), el.stiffness());
    for e in 0..n_elements {
        let o = 3 * e;
        for i in 0..6 {
            for j in 0..6 {
                m[(o + i, o + j)] += me[(i, j)];
                k[(o + i, o + j)] += ke[(i, j)];
            }
        }
    }
    (m, k)
}

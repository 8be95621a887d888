//! Moving constraints of eqs. 11 and 13 in deformation coordinates: G(x_i, y_i) u = 0.
//!
//! The contact points move with the leadscrews; each row interpolates the beam that holds the
//! contact point with the shape functions (eq. 9) of the element containing it, so the rows
//! switch elements as the point moves (continuous in value and slope: Hermite C¹). Rows, in
//! this order, each written "interpolated − dependent = 0":
//!
//! 1. end 1 (x = 0): central axial u_c(0) = lateral 1 transverse w₁(y_i)          (g1)
//! 2. end 1 slope: central rotation θ_c(0) = −w₁'(y_i)                             (g2)
//! 3. end 2 (x = L): u_c(L) = w₂(y_i)                                               (g3)
//! 4. end 2 slope: θ_c(L) = −w₂'(y_i)                                               (g4)
//! 5. Y leadscrew 1: central transverse v_c(0) = lateral 1 axial at its node 1      (g5, flexible)
//! 6. Y leadscrew 2: v_c(L) = lateral 2 axial at its node 1                         (g6, flexible)
//! 7. head X = u_c(0) (the X leadscrew is mounted at end 1)                         (rigid g5 / flexible g9)
//! 8. head Y = v_c(x_i)                                                             (rigid g6 / flexible g7)
//! 9. head rotation = v_c'(x_i)                                                     (rigid g7 / flexible g8)
//!
//! Rows 5 and 6 disappear with rigid supports (both sides fixed). The minus sign on the slopes:
//! a lateral beam runs along +Y and deflects along +X, so its counter-clockwise rotation is
//! −dw/dy, while the central beam's is +dv/dx; the rigid joint equates the rotations (eq. 11
//! g2 writes q5 + ψ2'q1 + ψ4'q2 = 0, the same row). Sign slips of the paper corrected here:
//! eq. 11 g6 and g7 print +q10 and +q11 where the head coordinates must enter with the
//! opposite sign of the beam interpolation (q10 = ψ2 q5 + ψ4 q7, q11 = ψ2' q5 + ψ4' q7), and the
//! `+ y_i`, `+ x_i` of eqs. 11/13 drop out in deformation coordinates.

use crate::{
    assembly::{node_dof, Beam, Dof, Mechanism, NodeDof},
    shape,
};

/// What a constraint row ties together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// Central beam axial at end `0` or `1` follows the lateral beam's transverse deflection.
    EndDeflection(usize),
    /// Central beam rotation at an end follows the lateral beam's rotation.
    EndSlope(usize),
    /// Central beam transverse at an end follows the lateral beam's node-1 axial displacement
    /// (the Y leadscrew).
    YLeadscrew(usize),
    /// Head X follows the central beam's end 1 axial displacement (the X leadscrew).
    HeadX,
    /// Head Y follows the central beam's deflection at x_i.
    HeadY,
    /// Head rotation follows the central beam's slope at x_i.
    HeadRotation,
}

/// The constraint rows at the current contact points, sparse, in model coordinates.
#[derive(Debug, Clone)]
pub struct Constraints {
    kinds: Vec<ConstraintKind>,
    rows: Vec<Vec<(usize, f64)>>,
}

/// Element holding position `pos_m` on a beam of `length_m` with `n_el` equal elements:
/// `(element, local coordinate, element length)`.
pub fn locate(pos_m: f64, length_m: f64, n_el: usize) -> (usize, f64, f64) {
    let h = length_m / n_el as f64;
    let e = ((pos_m / h).floor().max(0.0) as usize).min(n_el - 1);
    (e, pos_m - e as f64 * h, h)
}

impl Constraints {
    /// The rows of `mech` (coefficients set by [`Constraints::update`]).
    pub fn new(mech: &Mechanism) -> Self {
        let mut kinds = Vec::new();
        for end in 0..2 {
            kinds.push(ConstraintKind::EndDeflection(end));
            kinds.push(ConstraintKind::EndSlope(end));
        }
        let n = mech.spec().elements_per_beam;
        for (end, lat) in [(0, Beam::Lateral1), (1, Beam::Lateral2)] {
            let base = Dof::Node(NodeDof {
                beam: lat,
                node: 0,
                dof: node_dof::AXIAL,
            });
            let tip = Dof::Node(NodeDof {
                beam: Beam::Central,
                node: end * n,
                dof: node_dof::TRANSVERSE,
            });
            if mech.index(base).is_some() || mech.index(tip).is_some() {
                kinds.push(ConstraintKind::YLeadscrew(end));
            }
        }
        kinds.extend([
            ConstraintKind::HeadX,
            ConstraintKind::HeadY,
            ConstraintKind::HeadRotation,
        ]);
        let rows = vec![Vec::with_capacity(8); kinds.len()];
        let mut c = Constraints { kinds, rows };
        c.update(mech, 0.5 * mech.spec().central.length_m, 0.0);
        c
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// What each row ties together.
    pub fn kinds(&self) -> &[ConstraintKind] {
        &self.kinds
    }

    /// Sparse rows `(model coordinate, coefficient)`.
    pub fn rows(&self) -> &[Vec<(usize, f64)>] {
        &self.rows
    }

    /// Recompute the rows for the head at `x_m` on the central beam and the central beam at
    /// `y_m` on the lateral beams (positions must lie on the beams; the caller checks).
    pub fn update(&mut self, mech: &Mechanism, x_m: f64, y_m: f64) {
        let spec = mech.spec();
        let n = spec.elements_per_beam;
        let node = |beam, node, dof| Dof::Node(NodeDof { beam, node, dof });
        for (row, kind) in self.rows.iter_mut().zip(&self.kinds) {
            row.clear();
            let mut push = |dof: Dof, coeff: f64| {
                if let Some(i) = mech.index(dof) {
                    if coeff != 0.0 {
                        row.push((i, coeff));
                    }
                }
            };
            match *kind {
                ConstraintKind::EndDeflection(end) | ConstraintKind::EndSlope(end) => {
                    let (lat, beam) = if end == 0 {
                        (Beam::Lateral1, spec.lateral_1)
                    } else {
                        (Beam::Lateral2, spec.lateral_2)
                    };
                    let (e, s, h) = locate(y_m, beam.length_m, n);
                    let slope = matches!(kind, ConstraintKind::EndSlope(_));
                    let (psi, sign, dep) = if slope {
                        (shape::hermite_d1(s, h), -1.0, node_dof::SLOPE)
                    } else {
                        (shape::hermite(s, h), 1.0, node_dof::AXIAL)
                    };
                    push(node(lat, e, node_dof::TRANSVERSE), sign * psi[0]);
                    push(node(lat, e, node_dof::SLOPE), sign * psi[1]);
                    push(node(lat, e + 1, node_dof::TRANSVERSE), sign * psi[2]);
                    push(node(lat, e + 1, node_dof::SLOPE), sign * psi[3]);
                    push(node(Beam::Central, end * n, dep), -1.0);
                }
                ConstraintKind::YLeadscrew(end) => {
                    let lat = if end == 0 {
                        Beam::Lateral1
                    } else {
                        Beam::Lateral2
                    };
                    push(node(lat, 0, node_dof::AXIAL), 1.0);
                    push(node(Beam::Central, end * n, node_dof::TRANSVERSE), -1.0);
                }
                ConstraintKind::HeadX => {
                    push(node(Beam::Central, 0, node_dof::AXIAL), 1.0);
                    push(Dof::HeadX, -1.0);
                }
                ConstraintKind::HeadY | ConstraintKind::HeadRotation => {
                    let (e, s, h) = locate(x_m, spec.central.length_m, n);
                    let (psi, dep) = if matches!(kind, ConstraintKind::HeadY) {
                        (shape::hermite(s, h), Dof::HeadY)
                    } else {
                        (shape::hermite_d1(s, h), Dof::HeadRotation)
                    };
                    push(node(Beam::Central, e, node_dof::TRANSVERSE), psi[0]);
                    push(node(Beam::Central, e, node_dof::SLOPE), psi[1]);
                    push(node(Beam::Central, e + 1, node_dof::TRANSVERSE), psi[2]);
                    push(node(Beam::Central, e + 1, node_dof::SLOPE), psi[3]);
                    push(dep, -1.0);
                }
            }
        }
    }

    /// Dense copy of G (rows × model coordinates).
    pub fn to_dense(&self, n_dofs: usize) -> nalgebra::DMatrix<f64> {
        let mut g = nalgebra::DMatrix::zeros(self.rows.len(), n_dofs);
        for (r, row) in self.rows.iter().enumerate() {
            for &(j, c) in row {
                g[(r, j)] += c;
            }
        }
        g
    }
}

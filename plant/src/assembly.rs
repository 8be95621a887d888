//! Assembly of the mechanism from its description: global M, C, K in deformation
//! coordinates, supports, and the inertia loads of the nominal (leadscrew) motion.
//!
//! Coordinates. Every beam has `N + 1` nodes with three DOFs each, `[axial, transverse,
//! slope]` in the beam's own axes: lateral beams run along Y (axial = Y, transverse = X, slope
//! = dX/dY), the central beam along X (axial = X, transverse = Y, slope = dY/dX, i.e. its
//! counter-clockwise rotation). The head has `[X, Y, rotation]`. The full vector is lateral 1,
//! lateral 2, central (node-major), head; DOFs fixed by the supports are removed to give the
//! model's coordinates `u`.
//!
//! Deformation coordinates (plant-model.md): every absolute coordinate is its nominal rigid
//! motion plus a deformation, `q = u + e_X x_i(t) + e_Y y_i(t)`, where `e_X` marks the head's X
//! and `e_Y` the head's Y and every transverse DOF of the central beam. The nominal motion
//! satisfies every constraint and stores no strain energy (`K e = 0`), so
//!
//! ```text
//! M ü + C u̇ + K u + Gᵀλ = f(t),   f = −M e_X ẍ_i − C e_X ẋ_i − M e_Y ÿ_i − C e_Y ẏ_i
//! ```
//! (`C e` vanishes unless α ≠ 0, when eq. 5's mass-proportional damping acts on the absolute
//! velocity as the paper writes it). The head's deviation is then its deformation coordinates,
//! well-conditioned next to 150 mm positions. Rigid supports fix the lateral end translations;
//! the central beam's end transverse DOFs then equal the fixed axial DOF of the lateral beams'
//! node 1 (eq. 13 g5, g6 reduce to "fixed"), so they are removed as well and the central beam
//! keeps only the inertia coupling of its prescribed motion, as in the paper's eq. 11 model.

use nalgebra::{DMatrix, DVector};

use crate::{
    element::beam_matrices,
    error::PlantError,
    spec::{MechanismSpec, SupportKind},
};

/// The three beams.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Beam {
    /// Lateral beam 1, at X = 0, along Y.
    Lateral1,
    /// Lateral beam 2, at X = L, along Y.
    Lateral2,
    /// Central beam, along X.
    Central,
}

impl Beam {
    fn ordinal(self) -> usize {
        match self {
            Beam::Lateral1 => 0,
            Beam::Lateral2 => 1,
            Beam::Central => 2,
        }
    }
}

/// Local DOF numbers within a node.
pub mod node_dof {
    /// Axial displacement.
    pub const AXIAL: usize = 0;
    /// Transverse displacement.
    pub const TRANSVERSE: usize = 1;
    /// Slope (derivative of the transverse displacement along the beam).
    pub const SLOPE: usize = 2;
}

/// One nodal DOF of a beam.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeDof {
    /// Which beam.
    pub beam: Beam,
    /// Node number, 0 at the beam's start (y = 0 or x = 0), `N` at its end.
    pub node: usize,
    /// [`node_dof::AXIAL`], [`node_dof::TRANSVERSE`] or [`node_dof::SLOPE`].
    pub dof: usize,
}

/// A DOF of the full model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// A beam node DOF.
    Node(NodeDof),
    /// Head X deformation.
    HeadX,
    /// Head Y deformation.
    HeadY,
    /// Head rotation.
    HeadRotation,
}

/// The assembled mechanism: matrices in the model's coordinates and the DOF map.
#[derive(Debug, Clone)]
pub struct Mechanism {
    spec: MechanismSpec,
    n_full: usize,
    reduced_of_full: Vec<Option<usize>>,
    free: Vec<usize>,
    m_full: DMatrix<f64>,
    c_full: DMatrix<f64>,
    k_full: DMatrix<f64>,
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    e_x_full: DVector<f64>,
    e_y_full: DVector<f64>,
    load_x: [DVector<f64>; 2],
    load_y: [DVector<f64>; 2],
}

fn check(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<(), PlantError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(PlantError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}

impl Mechanism {
    /// Assemble the mechanism described by `spec`.
    pub fn new(spec: &MechanismSpec) -> Result<Self, PlantError> {
        let n_el = spec.elements_per_beam;
        check(
            "elements_per_beam",
            n_el as f64,
            (1..=256).contains(&n_el),
            "must be 1..=256",
        )?;
        for b in spec.beams() {
            check("length_m", b.length_m, b.length_m > 0.0, "must be > 0")?;
            check(
                "area_m2",
                b.section.area_m2,
                b.section.area_m2 > 0.0,
                "must be > 0",
            )?;
            let i = b.section.second_moment_m4;
            check("second_moment_m4", i, i > 0.0, "must be > 0")?;
            let e = b.material.youngs_modulus_pa;
            check("youngs_modulus_pa", e, e > 0.0, "must be > 0")?;
            let r = b.material.density_kg_m3;
            check("density_kg_m3", r, r > 0.0, "must be > 0")?;
        }
        let h = spec.head;
        check("head.mass_kg", h.mass_kg, h.mass_kg > 0.0, "must be > 0")?;
        let j = h.inertia_kg_m2;
        check("head.inertia_kg_m2", j, j > 0.0, "must be > 0")?;
        let (a, bt) = (spec.rayleigh_alpha_per_s, spec.rayleigh_beta_s);
        check("rayleigh_alpha_per_s", a, a >= 0.0, "must be >= 0")?;
        check("rayleigh_beta_s", bt, bt >= 0.0, "must be >= 0")?;

        let per_beam = 3 * (n_el + 1);
        let n_full = 3 * per_beam + 3;
        let mut m_full = DMatrix::zeros(n_full, n_full);
        let mut k_full = DMatrix::zeros(n_full, n_full);
        let mut c_full = DMatrix::zeros(n_full, n_full);
        for (bi, b) in spec.beams().iter().enumerate() {
            let (mb, kb) = beam_matrices(n_el, b.length_m, b.section, b.material);
            let o = bi * per_beam;
            let cb = &mb * a + &kb * bt;
            m_full.view_mut((o, o), (per_beam, per_beam)).copy_from(&mb);
            k_full.view_mut((o, o), (per_beam, per_beam)).copy_from(&kb);
            c_full.view_mut((o, o), (per_beam, per_beam)).copy_from(&cb);
        }
        let hx = 3 * per_beam;
        m_full[(hx, hx)] = h.mass_kg;
        m_full[(hx + 1, hx + 1)] = h.mass_kg;
        m_full[(hx + 2, hx + 2)] = h.inertia_kg_m2;

        let mut fixed = vec![false; n_full];
        let full = |beam: Beam, node: usize, dof: usize| beam.ordinal() * per_beam + 3 * node + dof;
        for beam in [Beam::Lateral1, Beam::Lateral2] {
            for node in [0, n_el] {
                let (ia, it, is) = (
                    full(beam, node, node_dof::AXIAL),
                    full(beam, node, node_dof::TRANSVERSE),
                    full(beam, node, node_dof::SLOPE),
                );
                match spec.support.kind {
                    SupportKind::Rigid => {
                        fixed[ia] = true;
                        fixed[it] = true;
                    }
                    SupportKind::Spring {
                        k_x_n_per_m,
                        k_y_n_per_m,
                        beta_s_s,
                    } => {
                        check("k_x_n_per_m", k_x_n_per_m, k_x_n_per_m > 0.0, "must be > 0")?;
                        check("k_y_n_per_m", k_y_n_per_m, k_y_n_per_m > 0.0, "must be > 0")?;
                        check("beta_s_s", beta_s_s, beta_s_s >= 0.0, "must be >= 0")?;
                        // Eq. 12: K_s and β_s·K_s, direct terms only.
                        k_full[(it, it)] += k_x_n_per_m;
                        k_full[(ia, ia)] += k_y_n_per_m;
                        c_full[(it, it)] += beta_s_s * k_x_n_per_m;
                        c_full[(ia, ia)] += beta_s_s * k_y_n_per_m;
                    }
                }
                if spec.support.clamped {
                    fixed[is] = true;
                }
            }
        }
        // Y leadscrews: central end transverse = axial displacement of the lateral beam's
        // node 1 (eq. 13 g5, g6). If that node is fixed, so is the central end.
        for (lat, end) in [(Beam::Lateral1, 0), (Beam::Lateral2, n_el)] {
            if fixed[full(lat, 0, node_dof::AXIAL)] {
                fixed[full(Beam::Central, end, node_dof::TRANSVERSE)] = true;
            }
        }

        let mut e_x_full = DVector::zeros(n_full);
        let mut e_y_full = DVector::zeros(n_full);
        e_x_full[hx] = 1.0;
        e_y_full[hx + 1] = 1.0;
        for node in 0..=n_el {
            e_y_full[full(Beam::Central, node, node_dof::TRANSVERSE)] = 1.0;
        }

        let free: Vec<usize> = (0..n_full).filter(|&i| !fixed[i]).collect();
        let mut reduced_of_full = vec![None; n_full];
        for (r, &f) in free.iter().enumerate() {
            reduced_of_full[f] = Some(r);
        }
        let nr = free.len();
        let reduce = |a: &DMatrix<f64>| DMatrix::from_fn(nr, nr, |i, j| a[(free[i], free[j])]);
        let reduce_v = |v: &DVector<f64>| DVector::from_fn(nr, |i, _| v[free[i]]);
        let (m, c, k) = (reduce(&m_full), reduce(&c_full), reduce(&k_full));
        let load_x = [
            reduce_v(&(&m_full * &e_x_full)),
            reduce_v(&(&c_full * &e_x_full)),
        ];
        let load_y = [
            reduce_v(&(&m_full * &e_y_full)),
            reduce_v(&(&c_full * &e_y_full)),
        ];
        debug_assert!((&k_full * &e_y_full).amax() <= 1e-9 * k_full.amax());
        Ok(Mechanism {
            spec: *spec,
            n_full,
            reduced_of_full,
            free,
            m_full,
            c_full,
            k_full,
            m,
            c,
            k,
            e_x_full,
            e_y_full,
            load_x,
            load_y,
        })
    }

    /// The description this mechanism was built from.
    pub fn spec(&self) -> &MechanismSpec {
        &self.spec
    }

    /// Number of model coordinates (11 for the paper's rigid model, 21 for the flexible one).
    pub fn n_dofs(&self) -> usize {
        self.free.len()
    }

    /// Number of DOFs before the supports remove any.
    pub fn n_full_dofs(&self) -> usize {
        self.n_full
    }

    /// Index of a DOF in the full vector.
    pub fn full_index(&self, dof: Dof) -> usize {
        let per_beam = 3 * (self.spec.elements_per_beam + 1);
        match dof {
            Dof::Node(NodeDof { beam, node, dof }) => beam.ordinal() * per_beam + 3 * node + dof,
            Dof::HeadX => 3 * per_beam,
            Dof::HeadY => 3 * per_beam + 1,
            Dof::HeadRotation => 3 * per_beam + 2,
        }
    }

    /// Index of a DOF in the model's coordinates, `None` if a support fixes it.
    pub fn index(&self, dof: Dof) -> Option<usize> {
        self.reduced_of_full[self.full_index(dof)]
    }

    /// Full-vector index of each model coordinate.
    pub fn free_dofs(&self) -> &[usize] {
        &self.free
    }

    /// Mass matrix M in model coordinates, kg (kg·m, kg·m² on rotations).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.m
    }

    /// Damping matrix C = αM + βK on the beams plus β_s·K_s on the supports.
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// Stiffness matrix K (beams plus support springs).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.k
    }

    /// Full matrices (M, C, K) before the supports remove DOFs.
    pub fn full_matrices(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        (&self.m_full, &self.c_full, &self.k_full)
    }

    /// Nominal-motion vectors `(e_X, e_Y)` over the full DOFs.
    pub fn nominal_motion_full(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.e_x_full, &self.e_y_full)
    }

    /// `(M e_X, C e_X)` restricted to the model coordinates: f = −M e_X ẍ − C e_X ẋ − ...
    pub fn load_x(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.load_x[0], &self.load_x[1])
    }

    /// `(M e_Y, C e_Y)` restricted to the model coordinates.
    pub fn load_y(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.load_y[0], &self.load_y[1])
    }

    /// The load vector f(t) of the nominal motion, written into `f`.
    pub fn inertia_load(&self, ax: f64, vx: f64, ay: f64, vy: f64, f: &mut DVector<f64>) {
        for i in 0..f.len() {
            f[i] = -(self.load_x[0][i] * ax
                + self.load_x[1][i] * vx
                + self.load_y[0][i] * ay
                + self.load_y[1][i] * vy);
        }
    }

    /// Scatter model coordinates into a full vector (fixed DOFs zero).
    pub fn expand(&self, u: &DVector<f64>) -> DVector<f64> {
        let mut full = DVector::zeros(self.n_full);
        for (r, &f) in self.free.iter().enumerate() {
            full[f] = u[r];
        }
        full
    }
}

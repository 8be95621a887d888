//! The paper's two models as named presets of the general assembly (one element per beam),
//! and the map from the paper's coordinates q1..q11 / q1..q21 to the model's coordinates.

use crate::{
    assembly::{Beam, Dof, Mechanism, NodeDof},
    spec::{BeamSpec, HeadSpec, MechanismSpec, SupportKind, SupportSpec},
};

/// Length of every beam of the Fab@home Model 1, m.
pub const FABATHOME_BEAM_LENGTH_M: f64 = 0.300;
/// Head of the Fab@home Model 1 (paper section 3).
pub const FABATHOME_HEAD: HeadSpec = HeadSpec {
    mass_kg: 0.2,
    inertia_kg_m2: 0.01,
};
/// Direct stiffness of the paper's acrylic L-beam supports, N/m.
pub const PAPER_SUPPORT_STIFFNESS_N_PER_M: f64 = 297.0e3;
/// Support damping coefficient β_s of the paper, s.
pub const PAPER_SUPPORT_BETA_S: f64 = 0.1;
/// Beam damping coefficient β of the paper, s.
pub const PAPER_BEAM_BETA_S: f64 = 0.1;

impl MechanismSpec {
    /// The paper's rigid-support model (Fig. 2, eqs. 5, 10, 11; 11 coordinates): steel round
    /// bars of diameter `d_m`, 300 mm long, one element per beam, β = 0.1 s, α = 0.
    pub fn paper_rigid(d_m: f64) -> Self {
        let beam = BeamSpec::steel_round(d_m, FABATHOME_BEAM_LENGTH_M);
        MechanismSpec {
            lateral_1: beam,
            lateral_2: beam,
            central: beam,
            head: FABATHOME_HEAD,
            support: SupportSpec::RIGID,
            elements_per_beam: 1,
            rayleigh_alpha_per_s: 0.0,
            rayleigh_beta_s: PAPER_BEAM_BETA_S,
        }
    }

    /// The paper's flexible-support model (Fig. 3, eqs. 12, 13; 21 coordinates) with direct
    /// support stiffness `k_n_per_m` (paper: 297 kN/m; Fig. 8 also 29.7 and 2970 kN/m) and
    /// β_s = 0.1 s.
    pub fn paper_flexible(d_m: f64, k_n_per_m: f64) -> Self {
        MechanismSpec {
            support: SupportSpec::spring(k_n_per_m, PAPER_SUPPORT_BETA_S),
            ..MechanismSpec::paper_rigid(d_m)
        }
    }

    /// True if this description is one of the paper's two models (one element per beam,
    /// isotropic springs or rigid translations, free end rotations).
    pub fn is_paper_model(&self) -> bool {
        let isotropic = match self.support.kind {
            SupportKind::Rigid => true,
            SupportKind::Spring {
                k_x_n_per_m,
                k_y_n_per_m,
                ..
            } => k_x_n_per_m == k_y_n_per_m,
        };
        self.elements_per_beam == 1 && isotropic && !self.support.clamped
    }
}

/// One of the paper's coordinates expressed in the model: `q = sign · u[index]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCoordinate {
    /// Index in the model's (reduced) coordinate vector.
    pub index: usize,
    /// +1 or −1 (the flexible model measures the central beam's rotations clockwise).
    pub sign: f64,
}

/// The paper's coordinates q1..qn (returned 0-based: element k is q_{k+1}) in the model's
/// coordinates, or `None` if the mechanism is not one of the paper's two models.
///
/// Rigid model (Fig. 2): q1, q2 slopes of lateral 1 at y = 0, L; q3, q4 lateral 2; q5, q7
/// central end slopes; q6, q8 central end axial displacements; q9 head X, q10 head Y, q11 head
/// rotation. Flexible model (Fig. 3): lateral 1 q1 axial, q2 transverse, q3 slope at node 1,
/// q4..q6 at node 2; lateral 2 q7..q12; central q13 transverse, q14 axial, q15 rotation at
/// node 1, q16..q18 at node 2; head q19 Y, q20 X, q21 rotation. Eq. 13's g7 and g8 carry −ψ2
/// and −ψ4 on q15 and q18: the paper measures the central rotations clockwise, so q15 = −θ1 and
/// q18 = −θ2 with the model's counter-clockwise θ = dv/dx (a sign, not a different physics).
pub fn paper_coordinates(mech: &Mechanism) -> Option<Vec<PaperCoordinate>> {
    let spec = mech.spec();
    if !spec.is_paper_model() {
        return None;
    }
    let node = |beam, node, dof| Dof::Node(NodeDof { beam, node, dof });
    let list: Vec<(Dof, f64)> = match spec.support.kind {
        SupportKind::Rigid => vec![
            (node(Beam::Lateral1, 0, 2), 1.0),
            (node(Beam::Lateral1, 1, 2), 1.0),
            (node(Beam::Lateral2, 0, 2), 1.0),
            (node(Beam::Lateral2, 1, 2), 1.0),
            (node(Beam::Central, 0, 2), 1.0),
            (node(Beam::Central, 0, 0), 1.0),
            (node(Beam::Central, 1, 2), 1.0),
            (node(Beam::Central, 1, 0), 1.0),
            (Dof::HeadX, 1.0),
            (Dof::HeadY, 1.0),
            (Dof::HeadRotation, 1.0),
        ],
        SupportKind::Spring { .. } => {
            let mut v = Vec::new();
            for beam in [Beam::Lateral1, Beam::Lateral2] {
                for n in 0..2 {
                    for d in 0..3 {
                        v.push((node(beam, n, d), 1.0));
                    }
                }
            }
            for n in 0..2 {
                v.push((node(Beam::Central, n, 1), 1.0));
                v.push((node(Beam::Central, n, 0), 1.0));
                v.push((node(Beam::Central, n, 2), -1.0));
            }
            v.push((Dof::HeadY, 1.0));
            v.push((Dof::HeadX, 1.0));
            v.push((Dof::HeadRotation, 1.0));
            v
        }
    };
    list.into_iter()
        .map(|(dof, sign)| mech.index(dof).map(|index| PaperCoordinate { index, sign }))
        .collect()
}

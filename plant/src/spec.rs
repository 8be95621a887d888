//! Plain description of the mechanism: beams, supports, head, damping, mesh density.
//!
//! Geometry (paper Figs. 2 and 3): lateral beams 1 and 2 lie along Y at X = 0 and X = L, the
//! central beam lies along X between them and is carried along Y by the Y leadscrews at y_i;
//! the head rides on the central beam at x_i. x_i is measured from lateral beam 1 along the
//! central beam, y_i from node 1 (y = 0) of the lateral beams.

use crate::{material::Material, section::Section};

/// One beam: length, cross-section and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSpec {
    /// Length, m.
    pub length_m: f64,
    /// Cross-section.
    pub section: Section,
    /// Material.
    pub material: Material,
}

impl BeamSpec {
    /// Steel round bar of diameter `diameter_m` and length `length_m`.
    pub fn steel_round(diameter_m: f64, length_m: f64) -> Self {
        BeamSpec {
            length_m,
            section: Section::round_bar(diameter_m),
            material: Material::STEEL,
        }
    }

    /// Mass per unit length ρA, kg/m.
    pub fn mass_per_length_kg_m(&self) -> f64 {
        self.material.density_kg_m3 * self.section.area_m2
    }
}

/// How the four end nodes of the lateral beams are held by the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SupportKind {
    /// Translations fixed (paper Fig. 2).
    Rigid,
    /// Spring K and damper β_s·K on each end-node translation, direct terms only (paper
    /// Fig. 3, eq. 12). `k_x` acts along X (lateral beams' transverse direction), `k_y` along Y
    /// (their axial direction); equal values give the paper's isotropic support.
    Spring {
        /// Direct stiffness along X, N/m.
        k_x_n_per_m: f64,
        /// Direct stiffness along Y, N/m.
        k_y_n_per_m: f64,
        /// Stiffness-proportional damping of the support, s (damper = β_s·K).
        beta_s_s: f64,
    },
}

/// Support of the lateral beams' end nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportSpec {
    /// Translational support.
    pub kind: SupportKind,
    /// If true the end rotations are fixed too (clamped ends); the paper leaves them free.
    pub clamped: bool,
}

impl SupportSpec {
    /// Rigid translations, free rotations (paper Fig. 2).
    pub const RIGID: SupportSpec = SupportSpec {
        kind: SupportKind::Rigid,
        clamped: false,
    };

    /// Isotropic spring support K with damping β_s·K, free rotations (paper Fig. 3).
    pub fn spring(k_n_per_m: f64, beta_s_s: f64) -> Self {
        SupportSpec {
            kind: SupportKind::Spring {
                k_x_n_per_m: k_n_per_m,
                k_y_n_per_m: k_n_per_m,
                beta_s_s,
            },
            clamped: false,
        }
    }
}

/// The rigid deposition head.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadSpec {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Moment of inertia about Z, kg·m².
    pub inertia_kg_m2: f64,
}

/// Complete description of the mechanism.
///
/// `Default` is the Fab@home Model 1 of the paper with rigid supports and one element per
/// beam (the paper's 11-coordinate model): steel Ø10 mm bars 300 mm long, head 0.2 kg and
/// 0.01 kg·m², β = 0.1 s, α = 0. Refine it with [`MechanismSpec::with_elements_per_beam`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanismSpec {
    /// Lateral beam 1 (at X = 0).
    pub lateral_1: BeamSpec,
    /// Lateral beam 2 (at X = L of the central beam).
    pub lateral_2: BeamSpec,
    /// Central beam.
    pub central: BeamSpec,
    /// Head.
    pub head: HeadSpec,
    /// Support of the lateral beams' ends.
    pub support: SupportSpec,
    /// Number of equal elements in each beam (1 = the paper's models).
    pub elements_per_beam: usize,
    /// Mass-proportional Rayleigh damping α on the beams, 1/s (the paper's α, not given: 0).
    pub rayleigh_alpha_per_s: f64,
    /// Stiffness-proportional Rayleigh damping β on the beams, s (paper: 0.1).
    pub rayleigh_beta_s: f64,
}

impl Default for MechanismSpec {
    fn default() -> Self {
        MechanismSpec::paper_rigid(0.010)
    }
}

impl MechanismSpec {
    /// The same description with `n` elements per beam.
    pub fn with_elements_per_beam(mut self, n: usize) -> Self {
        self.elements_per_beam = n;
        self
    }

    /// The same description with all three beams steel round bars of diameter `d_m`.
    pub fn with_beam_diameter(mut self, d_m: f64) -> Self {
        for b in [&mut self.lateral_1, &mut self.lateral_2, &mut self.central] {
            b.section = Section::round_bar(d_m);
        }
        self
    }

    /// The same description with another support.
    pub fn with_support(mut self, support: SupportSpec) -> Self {
        self.support = support;
        self
    }

    /// The three beams in the model's order: lateral 1, lateral 2, central.
    pub fn beams(&self) -> [BeamSpec; 3] {
        [self.lateral_1, self.lateral_2, self.central]
    }
}

//! Isotropic linear-elastic materials (Young's modulus and density).

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
}

impl Material {
    /// Structural steel as in the paper: E = 210 GPa, ρ = 7850 kg/m³.
    pub const STEEL: Material = Material {
        youngs_modulus_pa: 210.0e9,
        density_kg_m3: 7850.0,
    };
    /// Acrylic (PMMA) as in the paper's support L-beams: E = 3.2 GPa, ρ = 1200 kg/m³.
    pub const ACRYLIC: Material = Material {
        youngs_modulus_pa: 3.2e9,
        density_kg_m3: 1200.0,
    };
}

impl Default for Material {
    fn default() -> Self {
        Material::STEEL
    }
}

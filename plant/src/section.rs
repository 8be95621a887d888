//! Cross-section properties of a beam: area A and second moment of area I.

use std::f64::consts::PI;

/// Cross-section of a beam bending in the plane of the mechanism.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Area A, m².
    pub area_m2: f64,
    /// Second moment of area I about the bending axis, m⁴.
    pub second_moment_m4: f64,
}

impl Section {
    /// A section with a given area and second moment of area.
    pub fn new(area_m2: f64, second_moment_m4: f64) -> Self {
        Section {
            area_m2,
            second_moment_m4,
        }
    }

    /// Solid round bar of diameter d: A = πd²/4, I = πd⁴/64.
    pub fn round_bar(diameter_m: f64) -> Self {
        Section {
            area_m2: PI * diameter_m * diameter_m / 4.0,
            second_moment_m4: PI * diameter_m.powi(4) / 64.0,
        }
    }
}

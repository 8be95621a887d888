//! Shape functions of the frame element: linear axial φ1, φ2 (paper eq. 7) and Hermite
//! cubics ψ1..ψ4 (paper eq. 9), with their derivatives, on an element of length `l`.

/// Axial shape functions [φ1, φ2] at local coordinate `s` ∈ [0, l] (eq. 7).
pub fn axial(s: f64, l: f64) -> [f64; 2] {
    let r = s / l;
    [1.0 - r, r]
}

/// Derivatives d/ds of the axial shape functions.
pub fn axial_d1(_s: f64, l: f64) -> [f64; 2] {
    [-1.0 / l, 1.0 / l]
}

/// Hermite cubics [ψ1, ψ2, ψ3, ψ4] at `s` ∈ [0, l] (eq. 9): ψ1, ψ3 go with the transverse
/// displacements of nodes 1 and 2, ψ2, ψ4 with the slopes dv/ds at nodes 1 and 2.
pub fn hermite(s: f64, l: f64) -> [f64; 4] {
    let r = s / l;
    let r2 = r * r;
    let r3 = r2 * r;
    [
        1.0 - 3.0 * r2 + 2.0 * r3,
        l * (r - 2.0 * r2 + r3),
        3.0 * r2 - 2.0 * r3,
        l * (-r2 + r3),
    ]
}

/// First derivatives d/ds of the Hermite cubics.
pub fn hermite_d1(s: f64, l: f64) -> [f64; 4] {
    let r = s / l;
    let r2 = r * r;
    [
        (-6.0 * r + 6.0 * r2) / l,
        1.0 - 4.0 * r + 3.0 * r2,
        (6.0 * r - 6.0 * r2) / l,
        -2.0 * r + 3.0 * r2,
    ]
}

/// Second derivatives d²/ds² of the Hermite cubics.
pub fn hermite_d2(s: f64, l: f64) -> [f64; 4] {
    let r = s / l;
    [
        (-6.0 + 12.0 * r) / (l * l),
        (-4.0 + 6.0 * r) / l,
        (6.0 - 12.0 * r) / (l * l),
        (-2.0 + 6.0 * r) / l,
    ]
}

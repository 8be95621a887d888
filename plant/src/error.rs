//! Typed errors of the plant: invalid descriptions, contact points off a beam, divergence.

use thiserror::Error;

/// What can go wrong when building or integrating the mechanism.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlantError {
    /// A parameter of the description is out of its physical range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (with its unit).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A leadscrew position puts a contact point off its beam.
    #[error("contact point {axis} = {position_m} m at t = {time_s} s is outside the beam [0, {length_m}] m")]
    ContactOutOfRange {
        /// `"x"` (head on the central beam) or `"y"` (central beam on the lateral beams).
        axis: &'static str,
        /// The offending position, m.
        position_m: f64,
        /// Length of the beam, m.
        length_m: f64,
        /// Simulated time, s.
        time_s: f64,
    },
    /// The constraint equations are singular (redundant or contradictory rows).
    #[error("singular constraint system at t = {time_s} s")]
    SingularConstraints {
        /// Simulated time, s.
        time_s: f64,
    },
    /// The integration produced a non-finite or absurdly large state.
    #[error("integration diverged at t = {time_s} s (max |deformation| = {max_abs_deformation_m} m, max |rate| = {max_abs_rate_m_s} m/s)")]
    Diverged {
        /// Simulated time of the first bad step, s.
        time_s: f64,
        /// Largest deformation magnitude in the state (NaN if non-finite).
        max_abs_deformation_m: f64,
        /// Largest deformation rate magnitude in the state.
        max_abs_rate_m_s: f64,
        /// The offending deformation state (model coordinates).
        state: Vec<f64>,
    },
    /// A matrix that must be positive definite is not (bad masses or supports).
    #[error("the {what} matrix is not positive definite: a mass, stiffness or damping value is out of scale (machine profile keys beams.*, support.k_n_per_m, support.beta_s, head.mass_kg, head.izz_kg_m2, damping.*)")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
}

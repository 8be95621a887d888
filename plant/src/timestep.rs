//! Time-step suggestion from the mechanism's time scales and the input bandwidth.
//!
//! The step must resolve (1) the input: 40 steps per period of its highest frequency keep
//! the generalised-α phase error ((ωh)²/12 ≈ 0.2 %) well under 1 %; (2) the slow real roots of
//! the overdamped modes, λ ≈ −1/β (beams) and −1/β_s (supports), with 10 steps per time
//! constant; (3) every under-damped mode below 20× the input bandwidth (higher ones follow
//! the load quasi-statically), with 20 steps per period. Overdamped fast roots (−βω²) need no
//! resolution: the scheme is unconditionally stable.

use crate::{error::PlantError, modal::modal, spec::MechanismSpec, spec::SupportKind};

/// Largest step ever suggested, s.
pub const MAX_SUGGESTED_STEP_S: f64 = 0.025;

/// Suggested fixed time step for `spec` driven by inputs of bandwidth `input_bandwidth_hz`.
pub fn suggest_time_step(spec: &MechanismSpec, input_bandwidth_hz: f64) -> Result<f64, PlantError> {
    if !(input_bandwidth_hz > 0.0 && input_bandwidth_hz.is_finite()) {
        return Err(PlantError::InvalidParameter {
            name: "input_bandwidth_hz",
            value: input_bandwidth_hz,
            reason: "must be > 0",
        });
    }
    let mut h = MAX_SUGGESTED_STEP_S.min(1.0 / (40.0 * input_bandwidth_hz));
    if spec.rayleigh_beta_s > 0.0 {
        h = h.min(spec.rayleigh_beta_s / 4.0);
    }
    if let SupportKind::Spring { beta_s_s, .. } = spec.support.kind {
        if beta_s_s > 0.0 {
            h = h.min(beta_s_s / 4.0);
        }
    }
    let x = 0.5 * spec.central.length_m;
    let y = 0.5 * spec.lateral_1.length_m.min(spec.lateral_2.length_m);
    let modes = modal(spec, x, y)?;
    for (f, z) in modes.frequencies_hz.iter().zip(&modes.damping_ratios) {
        if *z < 1.0 && *f > 0.0 && *f < 20.0 * input_bandwidth_hz {
            h = h.min(1.0 / (20.0 * f));
        }
    }
    Ok(h)
}

//! The plant's fixed time step, chosen from the actuator dynamics and the step rate.
//!
//! The nut rings at the actuator's natural frequency after every step; the structure sees that
//! ringing as its input, so the step must resolve it: 20 samples per period of the actuator's
//! natural frequency. In `--ideal` mode the input is the planned trajectory, smooth within each
//! block, and the structure's heavily damped response needs no more than a 1 ms step.
//!
//! Either way the acceleration handed to the structure over a step is the mean one,
//! (v_k − v_{k−1})/dt, so that a speed change at a block junction (an impulse when blocks run
//! at constant speed) transfers exactly its momentum to the structure.

use super::NutModel;

/// Samples per period of the fastest input dynamics.
pub const SAMPLES_PER_PERIOD: f64 = 20.0;

/// The default time step, s, and a sentence saying why.
pub fn choose_dt_s(nut_model: NutModel, actuator_hz: f64) -> (f64, &'static str) {
    match nut_model {
        NutModel::Stepped => (
            round_down_nice(1.0 / (SAMPLES_PER_PERIOD * actuator_hz)),
            "20 samples per period of the actuator's natural frequency",
        ),
        NutModel::Ideal => (
            1e-3,
            "1 ms: the planned trajectory is smooth between blocks",
        ),
    }
}

/// Round down to 1, 2 or 5 × 10ⁿ so that sample instants are easy to read.
fn round_down_nice(dt_s: f64) -> f64 {
    let decade = 10f64.powf(dt_s.log10().floor());
    let mantissa = dt_s / decade;
    let nice = if mantissa >= 5.0 {
        5.0
    } else if mantissa >= 2.0 {
        2.0
    } else {
        1.0
    };
    nice * decade
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stepped_default_resolves_230_hz_ringing() {
        let (dt, _) = choose_dt_s(NutModel::Stepped, 230.0);
        assert!(dt <= 1.0 / (20.0 * 230.0));
        assert!((dt - 2e-4).abs() < 1e-15);
    }

    #[test]
    fn nice_rounding() {
        assert_eq!(round_down_nice(0.000217), 0.0002);
        assert_eq!(round_down_nice(0.0007), 0.0005);
        assert!((round_down_nice(0.0013) - 0.001).abs() < 1e-18);
    }
}

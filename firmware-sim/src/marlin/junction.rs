//! Marlin's corner speeds: classic jerk and junction deviation, as `Planner::_populate_block`
//! (Marlin 2.1.x `planner.cpp`) computes them.
//!
//! **Classic jerk** (`CLASSIC_JERK`, Marlin 2.1.2's algorithm, adapted by Marlin from Prusa's
//! firmware). With `c` the new block's per-axis speeds at its nominal speed `vₙ` and `p` the
//! previous block's at its nominal `vₚ`: the block's *safe speed* `s` is `vₙ` scaled so every
//! `|cᵢ| ≤ jerkᵢ` (the speed it may start from rest with). From rest (empty queue) the
//! junction speed is `s`. Otherwise it starts at `v = min(vₙ, vₚ)`; per axis, with
//! `v_exit = pᵢ·v/vₚ` and `v_entry = cᵢ` (both scaled by the factor found so far), the jerk is
//! `|v_exit − v_entry|` when the axis keeps its direction and `max(|v_exit|, |v_entry|)` when
//! it reverses; a jerk above `jerkᵢ` multiplies the factor by `jerkᵢ / jerk`. The junction is
//! `v·factor`, unless both the previous and this block's safe speeds exceed 99 % of it: then
//! the block just starts at its safe speed.
//!
//! **Junction deviation** (the default). With unit vectors `u₀` (previous) and `u₁` and
//! `cos θ = −u₀·u₁`: a near-reversal (`cos θ > 0.999999`) gets the minimum planner speed;
//! otherwise `v² = a_j·δ·sin(θ/2) / (1 − sin(θ/2))`, `sin(θ/2) = √((1 − cos θ)/2)`, with
//! `a_j` the block acceleration limited by every axis' maximum along `u₁ − u₀`. With
//! `JD_HANDLE_SMALL_SEGMENTS`, a block under 1 mm turning by more than 135° is also limited to
//! `v² ≤ d·a_j / φ`, φ the turning angle from Marlin's polynomial `acos` (±0.033 rad). The result is capped by
//! both nominal speeds squared.
//!
//! Both models then raise the result to at least the minimum planner speed squared
//! (`½·a / steps_per_mm`, from the block's acceleration and step density).

use crate::kinematics::{PerAxis, AXIS_COUNT};
use crate::math::sqrt;

/// Classic-jerk junction speed, mm/s, and this block's safe speed (to pass back as
/// `previous_safe_mm_s` for the next block). `previous` is the previous block's per-axis
/// speeds, nominal speed and safe speed; `None` from rest (empty queue).
pub fn classic_jerk_mm_s(
    previous: Option<(&PerAxis<f64>, f64, f64)>,
    current_speed_mm_s: &PerAxis<f64>,
    nominal_mm_s: f64,
    jerk_mm_s: &PerAxis<f64>,
) -> (f64, f64) {
    // Safe speed: the speed this block could start from (or stop to) rest.
    let mut safe = nominal_mm_s;
    let mut limited = false;
    for i in 0..AXIS_COUNT {
        let jerk = current_speed_mm_s[i].abs();
        let maxj = jerk_mm_s[i];
        if jerk > maxj {
            if limited {
                let mjerk = nominal_mm_s * maxj;
                if jerk * safe > mjerk {
                    safe = mjerk / jerk;
                }
            } else {
                safe *= maxj / jerk;
                limited = true;
            }
        }
    }
    let Some((prev_speed, prev_nominal, prev_safe)) = previous.filter(|p| p.1 > 1e-9) else {
        return (safe, safe);
    };
    let mut v = nominal_mm_s.min(prev_nominal);
    let smaller = v / prev_nominal;
    let mut factor = 1.0;
    let mut limited = false;
    for i in 0..AXIS_COUNT {
        let mut v_exit = prev_speed[i] * smaller;
        let mut v_entry = current_speed_mm_s[i];
        if limited {
            v_exit *= factor;
            v_entry *= factor;
        }
        // Coasting in one direction: the difference; an axis reversal: the larger magnitude.
        let jerk = if v_exit > v_entry {
            if v_entry > 0.0 || v_exit < 0.0 {
                v_exit - v_entry
            } else {
                v_exit.max(-v_entry)
            }
        } else if v_entry < 0.0 || v_exit > 0.0 {
            v_entry - v_exit
        } else {
            (-v_exit).max(v_entry)
        };
        if jerk > jerk_mm_s[i] {
            factor *= jerk_mm_s[i] / jerk;
            limited = true;
        }
    }
    if limited {
        v *= factor;
    }
    // Both blocks can start/stop from their safe speeds anyway: not coasting, use that.
    let threshold = v * 0.99;
    if prev_safe > threshold && safe > threshold {
        v = safe;
    }
    (v, safe)
}

/// Marlin's approximation of the turning angle `acos(−cos θ)` for `JD_HANDLE_SMALL_SEGMENTS`
/// (θ as in the module doc, so a straight junction has `cos θ = −1` and turns by 0), rad;
/// error within ±0.033 rad, bottoming out at 0.033.
pub fn junction_theta_rad(cos_theta: f64) -> f64 {
    let neg = if cos_theta < 0.0 { -1.0 } else { 1.0 };
    let t = neg * cos_theta;
    // MinMax polynomial for asin (W. R. Franklin), as Marlin evaluates it.
    let asinx = 0.032843707
        + t * (-1.451838349
            + t * (29.66153956
                + t * (-131.1123477 + t * (262.8130562 + t * (-242.7199627 + t * 84.31466202)))));
    core::f64::consts::FRAC_PI_2 + neg * asinx
}

/// The settings a junction-deviation corner speed depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JunctionDeviation {
    /// Junction deviation δ, mm.
    pub deviation_mm: f64,
    /// Every axis' maximum acceleration, mm/s².
    pub max_accel_mm_s2: PerAxis<f64>,
    /// `JD_HANDLE_SMALL_SEGMENTS`.
    pub handle_small_segments: bool,
    /// Speed squared of a reversal, mm²/s².
    pub min_v2: f64,
}

/// Junction-deviation speed squared at the junction of `prev_unit` → `unit` for a block of
/// `block_mm` at `accel_mm_s2` (`f64::INFINITY`: the axes' limits only, as grbl), mm²/s²,
/// before the caps by both nominal speeds and the minimum planner speed.
pub fn junction_deviation_v2(
    prev_unit: &PerAxis<f64>,
    unit: &PerAxis<f64>,
    accel_mm_s2: f64,
    block_mm: f64,
    jd: &JunctionDeviation,
) -> f64 {
    let JunctionDeviation {
        deviation_mm,
        max_accel_mm_s2,
        handle_small_segments,
        min_v2,
    } = *jd;
    let mut cos_theta = 0.0;
    for i in 0..AXIS_COUNT {
        cos_theta -= prev_unit[i] * unit[i];
    }
    if cos_theta > 0.999_999 {
        return min_v2;
    }
    let mut ju = [0.0; AXIS_COUNT];
    let mut norm2 = 0.0;
    for i in 0..AXIS_COUNT {
        ju[i] = unit[i] - prev_unit[i];
        norm2 += ju[i] * ju[i];
    }
    let mut accel = accel_mm_s2;
    if norm2 > 0.0 {
        let inv = 1.0 / sqrt(norm2);
        for i in 0..AXIS_COUNT {
            let c = (ju[i] * inv).abs();
            if c > 0.0 && c * accel > max_accel_mm_s2[i] {
                accel = max_accel_mm_s2[i] / c;
            }
        }
    }
    let cos_theta = cos_theta.max(-0.999_999);
    let sin_half = sqrt(0.5 * (1.0 - cos_theta));
    let mut v2 = accel * deviation_mm * sin_half / (1.0 - sin_half);
    if handle_small_segments && block_mm < 1.0 && cos_theta < -core::f64::consts::FRAC_1_SQRT_2 {
        let limit = block_mm * accel / junction_theta_rad(cos_theta);
        if limit < v2 {
            v2 = limit;
        }
    }
    v2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jerk_from_rest_scales_to_the_tightest_axis() {
        // 100 mm/s at 45° in XY: 70.7 mm/s per axis, jerk 10 → factor 0.1414, v = 14.14.
        let c = [70.710678, 70.710678, 0.0, 0.0];
        let (v, safe) = classic_jerk_mm_s(None, &c, 100.0, &[10.0, 10.0, 0.4, 5.0]);
        assert!((v - 100.0 * 10.0 / 70.710678).abs() < 1e-9);
        assert_eq!(v, safe);
    }

    #[test]
    fn jerk_straight_on_is_the_smaller_nominal() {
        let jerk = [8.0, 8.0, 0.4, 5.0];
        let prev = [50.0, 0.0, 0.0, 0.0];
        let (v, _) = classic_jerk_mm_s(
            Some((&prev, 50.0, 8.0)),
            &[30.0, 0.0, 0.0, 0.0],
            30.0,
            &jerk,
        );
        assert!((v - 30.0).abs() < 1e-12);
    }

    #[test]
    fn jerk_at_a_right_angle_is_limited_by_both_axes() {
        // 40 mm/s along X, then 40 mm/s along Y, jerk 8: X stops (jerk 40·f), Y starts (40·f):
        // f = 8/40 on X, then Y's scaled jerk 40·0.2 = 8 is within limits: v = 8. Both safe
        // speeds are 8 ≥ 0.99·8, so the junction is the safe speed, 8.
        let jerk = [8.0, 8.0, 0.4, 5.0];
        let (v, safe) = classic_jerk_mm_s(
            Some((&[40.0, 0.0, 0.0, 0.0], 40.0, 8.0)),
            &[0.0, 40.0, 0.0, 0.0],
            40.0,
            &jerk,
        );
        assert!((v - 8.0).abs() < 1e-12);
        assert!((safe - 8.0).abs() < 1e-12);
    }

    #[test]
    fn jerk_reversal_counts_the_larger_speed() {
        // +20 then −20 mm/s on X, jerk 8: reversal jerk max(20, 20) = 20 → v = 20·8/20 = 8.
        let jerk = [8.0, 8.0, 0.4, 5.0];
        let (v, _) = classic_jerk_mm_s(
            Some((&[20.0, 0.0, 0.0, 0.0], 20.0, 8.0)),
            &[-20.0, 0.0, 0.0, 0.0],
            20.0,
            &jerk,
        );
        assert!((v - 8.0).abs() < 1e-12);
    }

    #[test]
    fn theta_approximation_is_within_its_stated_error() {
        for i in 0..=100 {
            let c = -1.0 + 2.0 * i as f64 / 100.0;
            let err = junction_theta_rad(c) - (-c).acos();
            assert!(err.abs() < 0.034, "cos {c}: {err}");
        }
    }
}

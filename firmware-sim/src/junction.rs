//! Junction speed between two blocks by junction deviation (grbl / Marlin).
//!
//! Method: Sonny Jeon's derivation for grbl (`planner.c`, "junction deviation", 2011), used by
//! Marlin as `JUNCTION_DEVIATION`. The corner between two straight blocks is replaced, for the
//! purpose of choosing a speed only, by a circular arc tangent to both blocks whose closest
//! point lies `δ` (the junction deviation, mm) from the corner. With `θ` the angle between the
//! two directions of travel (`cos θ = −u₁·u₂`, θ = π for a straight continuation) the arc
//! radius is `R = δ·sin(θ/2) / (1 − sin(θ/2))`, and the speed whose centripetal acceleration
//! equals the block acceleration is `v² = a·R`. The half-angle sine comes from the dot
//! product without trigonometry: `sin(θ/2) = sqrt((1 − cos θ) / 2)`.
//!
//! Klipper's square corner velocity `v₉₀` maps onto the same formula: a 90° corner gives
//! `v₉₀² = a·δ·(√2/2)/(1 − √2/2)`, hence `δ = v₉₀²·(√2 − 1)/a`.

use crate::kinematics::PerAxis;
use crate::math::sqrt;

/// Junction deviation equivalent to Klipper's square corner velocity at acceleration `a`, mm.
pub fn deviation_from_square_corner_mm(velocity_mm_s: f64, accel_mm_s2: f64) -> f64 {
    velocity_mm_s * velocity_mm_s * (core::f64::consts::SQRT_2 - 1.0) / accel_mm_s2
}

/// Direction of travel used for the corner angle: the X/Y/Z unit vector, or the E direction
/// for an extruder-only block (so retract → travel is a 90° corner and the small E share of an
/// extruding move does not bend its corners).
fn direction(unit: &PerAxis<f64>) -> PerAxis<f64> {
    let xyz2 = unit[0] * unit[0] + unit[1] * unit[1] + unit[2] * unit[2];
    if xyz2 > 0.0 {
        let inv = 1.0 / sqrt(xyz2);
        [unit[0] * inv, unit[1] * inv, unit[2] * inv, 0.0]
    } else {
        [0.0, 0.0, 0.0, if unit[3] < 0.0 { -1.0 } else { 1.0 }]
    }
}

/// Square of the largest speed at the junction from unit direction `prev` into `next`,
/// mm²/s², at acceleration `accel_mm_s2` with junction deviation `deviation_mm`. Returns
/// `f64::INFINITY` for a straight continuation and 0 for a full reversal.
pub fn junction_speed2(
    prev: &PerAxis<f64>,
    next: &PerAxis<f64>,
    accel_mm_s2: f64,
    deviation_mm: f64,
) -> f64 {
    let (p, n) = (direction(prev), direction(next));
    let dot: f64 = p.iter().zip(n.iter()).map(|(a, b)| a * b).sum();
    let cos_theta = -dot;
    if cos_theta > 0.999_999 {
        return 0.0; // reversal
    }
    if cos_theta < -0.999_999 {
        return f64::INFINITY; // straight on
    }
    let sin_half = sqrt(0.5 * (1.0 - cos_theta));
    accel_mm_s2 * deviation_mm * sin_half / (1.0 - sin_half)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_corner_matches_hand_calculation() {
        // 90°: sin(45°) = 0.70711, v² = 500·0.01·0.70711/0.29289 = 12.0711.
        let v2 = junction_speed2(&[1.0, 0.0, 0.0, 0.0], &[0.0, 1.0, 0.0, 0.0], 500.0, 0.01);
        assert!((v2 - 12.071_067_8).abs() < 1e-6, "{v2}");
        // Klipper mapping: 5 mm/s at 3000 mm/s² is δ = 0.0034518 mm and gives back 5 mm/s.
        let d = deviation_from_square_corner_mm(5.0, 3000.0);
        assert!((d - 0.003_451_8).abs() < 1e-7);
        let v2 = junction_speed2(&[1.0, 0.0, 0.0, 0.0], &[0.0, -1.0, 0.0, 0.0], 3000.0, d);
        assert!((v2 - 25.0).abs() < 1e-9);
        assert_eq!(
            junction_speed2(&[1.0, 0.0, 0.0, 0.0], &[-1.0, 0.0, 0.0, 0.0], 1.0, 1.0),
            0.0
        );
    }
}

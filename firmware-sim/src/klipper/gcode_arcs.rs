//! Arcs cut into straight moves the way Klipper's `gcode_arcs.py` cuts them.
//!
//! The swept angle comes from the start and end radius vectors (atan2 of their cross and dot
//! products), taken counter-clockwise in [0, 2π) and made clockwise by subtracting 2π for G2;
//! a zero angle with the end on the start is a full circle. The arc's length L is the
//! helical length hypot(r·angle, ΔZ); it becomes max(1, floor(L / resolution)) moves of equal
//! angle and equal Z and E share, the last one ending exactly on the programmed end point.

use crate::math::{atan2, cos, floor, sin, sqrt};

/// One arc, ready to give its segment end points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KlipperArc {
    center: [f64; 2],
    /// Start minus centre.
    radius_vector: [f64; 2],
    start_z_mm: f64,
    end: [f64; 3],
    theta_per_segment: f64,
    z_per_segment: f64,
    pub segments: u32,
}

impl KlipperArc {
    /// The arc from `start` to `end` (X, Y, Z, mm, the G-code's own coordinates) with centre
    /// offset `offset` = (I, J) from the start, clockwise for G2.
    ///
    /// The arithmetic is Klipper's, operation for operation, because it decides full circles:
    /// the end's radius vector is `end − (start + I)`, which for an end equal to the start
    /// differs from −I by rounding, so a zero swept angle (a full circle) comes out only when
    /// the rounding cancels; otherwise the arc is a near-zero one (a single straight move) or
    /// a near-full circle, as in Klipper (OrcaSlicer's spiral lifts, `G3 Z.. I.. J.. P1`, go
    /// either way).
    pub fn new(
        start: [f64; 3],
        end: [f64; 3],
        offset: [f64; 2],
        clockwise: bool,
        resolution_mm: f64,
    ) -> KlipperArc {
        let r_p = -offset[0];
        let r_q = -offset[1];
        let center = [start[0] - r_p, start[1] - r_q];
        let rt_a = end[0] - center[0];
        let rt_b = end[1] - center[1];
        let mut angular_travel = atan2(r_p * rt_b - r_q * rt_a, r_p * rt_a + r_q * rt_b);
        if angular_travel < 0.0 {
            angular_travel += 2.0 * core::f64::consts::PI;
        }
        if clockwise {
            angular_travel -= 2.0 * core::f64::consts::PI;
        }
        if angular_travel == 0.0 && start[0] == end[0] && start[1] == end[1] {
            angular_travel = 2.0 * core::f64::consts::PI;
        }
        let linear_travel = end[2] - start[2];
        let radius = sqrt(r_p * r_p + r_q * r_q);
        let flat_mm = radius * angular_travel;
        let mm_of_travel = if linear_travel != 0.0 {
            sqrt(flat_mm * flat_mm + linear_travel * linear_travel)
        } else {
            flat_mm.abs()
        };
        let segments = floor(mm_of_travel / resolution_mm).max(1.0);
        KlipperArc {
            center,
            radius_vector: [r_p, r_q],
            start_z_mm: start[2],
            end,
            theta_per_segment: angular_travel / segments,
            z_per_segment: linear_travel / segments,
            segments: segments as u32,
        }
    }

    /// The I/J words as written, from the interpreter's absolute centre: `centre − start`
    /// rounded to 1e-9 mm, which gives back the parsed decimal (G-code writes at most a few
    /// decimals) exactly.
    pub fn offset_from_center(start: [f64; 2], center: [f64; 2]) -> [f64; 2] {
        let q = |d: f64| crate::math::round_half_up(d * 1e9) / 1e9;
        [q(center[0] - start[0]), q(center[1] - start[1])]
    }

    /// End point of segment `i` (1-based; the last is the programmed end), X, Y, Z mm.
    pub fn point(&self, i: u32) -> [f64; 3] {
        if i >= self.segments {
            return self.end;
        }
        let theta = i as f64 * self.theta_per_segment;
        let (c, s) = (cos(theta), sin(theta));
        let [rp, rq] = self.radius_vector;
        [
            self.center[0] + rp * c - rq * s,
            self.center[1] + rp * s + rq * c,
            self.start_z_mm + i as f64 * self.z_per_segment,
        ]
    }
}

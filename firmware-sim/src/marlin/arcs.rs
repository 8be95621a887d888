//! Marlin's arc segmentation (`plan_arc` in Marlin 2.1.x `G2_G3.cpp`).
//!
//! The arc keeps the start radius `r` around the centre and sweeps `θ`; its length is
//! `L = hypot(r·θ, Δz)`. Arcs under 0.001 mm are dropped. The segment count is
//! `max(floor(L / MAX_ARC_SEGMENT_MM), ceil(MIN_CIRCLE_SEGMENTS · |θ| / 2π), 1)`. Points
//! `1 … n−1` come from rotating the radius vector by `θ/n` with the small-angle rotation
//! (`sin ≈ φ − φ³/6`, `cos ≈ 1 − φ²/2`), replaced by the exact `sin(iφ)`, `cos(iφ)` every
//! `N_ARC_CORRECTION` segments; Z and E advance by equal steps; the last segment ends exactly
//! at the programmed target. So an arc whose end radius differs from its start radius is
//! accepted: the last segment absorbs the difference (Marlin checks nothing).

use crate::kinematics::PerAxis;
use crate::math::{ceil, cos, floor, sin, sqrt};

/// The segment end points of one arc, in order, the last being the target.
#[derive(Debug, Clone)]
pub struct MarlinArc {
    center: [f64; 2],
    /// Radius vector at the start (−offset).
    r0: [f64; 2],
    rvec: [f64; 2],
    target: PerAxis<f64>,
    start: PerAxis<f64>,
    segments: u32,
    next: u32,
    theta_per_segment: f64,
    sin_t: f64,
    cos_t: f64,
    n_arc_correction: u32,
    recalc_count: u32,
}

impl MarlinArc {
    /// The segments of an arc from `start` to `target` (machine mm) around `center` sweeping
    /// `sweep_rad` (positive counter-clockwise).
    pub fn new(
        start: PerAxis<f64>,
        target: PerAxis<f64>,
        center: [f64; 2],
        sweep_rad: f64,
        max_arc_segment_mm: f64,
        min_circle_segments: u32,
        n_arc_correction: u32,
    ) -> MarlinArc {
        let r0 = [start[0] - center[0], start[1] - center[1]];
        let radius = sqrt(r0[0] * r0[0] + r0[1] * r0[1]);
        let flat_mm = radius * sweep_rad;
        let dz = target[2] - start[2];
        let length_mm = sqrt(flat_mm * flat_mm + dz * dz);
        let turn = sweep_rad.abs() / core::f64::consts::TAU;
        let min_segments = (ceil(f64::from(min_circle_segments) * turn) as u32).max(1);
        let segments = if length_mm < 0.001 {
            0
        } else {
            (floor(length_mm / max_arc_segment_mm) as u32).max(min_segments)
        };
        let theta = if segments > 0 {
            sweep_rad / f64::from(segments)
        } else {
            0.0
        };
        MarlinArc {
            center,
            r0,
            rvec: r0,
            target,
            start,
            segments,
            next: 1,
            theta_per_segment: theta,
            sin_t: theta - theta * theta * theta / 6.0,
            cos_t: 1.0 - 0.5 * theta * theta,
            n_arc_correction: n_arc_correction.max(1),
            recalc_count: n_arc_correction.max(1),
        }
    }

    /// Number of segments (0 for an arc too short to move).
    pub fn segment_count(&self) -> u32 {
        self.segments
    }
}

impl Iterator for MarlinArc {
    type Item = PerAxis<f64>;

    fn next(&mut self) -> Option<PerAxis<f64>> {
        if self.next > self.segments {
            return None;
        }
        let i = self.next;
        self.next += 1;
        if i == self.segments {
            return Some(self.target);
        }
        self.recalc_count -= 1;
        if self.n_arc_correction > 1 && self.recalc_count > 0 {
            let [a, b] = self.rvec;
            self.rvec = [
                a * self.cos_t - b * self.sin_t,
                a * self.sin_t + b * self.cos_t,
            ];
        } else {
            self.recalc_count = self.n_arc_correction;
            let phi = f64::from(i) * self.theta_per_segment;
            let (s, c) = (sin(phi), cos(phi));
            let [a, b] = self.r0;
            self.rvec = [a * c - b * s, a * s + b * c];
        }
        let f = f64::from(i) / f64::from(self.segments);
        Some([
            self.center[0] + self.rvec[0],
            self.center[1] + self.rvec[1],
            self.start[2] + (self.target[2] - self.start[2]) * f,
            self.start[3] + (self.target[3] - self.start[3]) * f,
        ])
    }
}

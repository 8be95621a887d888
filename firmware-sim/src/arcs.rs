//! Arcs (G2/G3) cut into chords within a sagitta tolerance, the last chord ending exactly at
//! the programmed endpoint; Z and E (helical arcs, extrusion) spread linearly over the chords.
//!
//! A chord spanning angle `φ` on radius `r` leaves the arc by its sagitta `h = r·(1 − cos(φ/2))`.
//! Since `1 − cos x ≤ x²/2`, the angle `φ = 2·sqrt(2·h/r)` keeps the sagitta within `h`
//! (and is within 0.01 % of the exact `2·acos(1 − h/r)` at printer tolerances); an arc of sweep
//! `Σ` gets `n = ceil(|Σ| / φ)` equal chords. Intermediate points rotate the start radius
//! vector by `Σ/n` per chord (one `sin`/`cos` per arc), the radius blending linearly from the
//! start radius to the end radius when a slicer's rounded endpoint is a little off the circle.

use crate::kinematics::PerAxis;
use crate::math::{ceil, cos, sin, sqrt};

/// Upper bound on chords per arc, whatever the tolerance (a 1 m radius full circle at 0.002 mm
/// needs about 70 000).
pub const MAX_CHORDS_PER_ARC: u32 = 1_000_000;

/// Iterator over the chord endpoints of one arc, machine mm.
#[derive(Debug, Clone)]
pub struct ArcChords {
    start: PerAxis<f64>,
    end: PerAxis<f64>,
    center: [f64; 2],
    /// Unit vector from the centre to the current point.
    dir: [f64; 2],
    cos_step: f64,
    sin_step: f64,
    r0: f64,
    r1: f64,
    count: u32,
    next: u32,
}

impl ArcChords {
    /// Chords from `start` to `end` around `center_xy` sweeping `sweep_rad` (positive
    /// counter-clockwise), each within `tolerance_mm` of the arc.
    pub fn new(
        start: PerAxis<f64>,
        end: PerAxis<f64>,
        center_xy: [f64; 2],
        sweep_rad: f64,
        tolerance_mm: f64,
    ) -> ArcChords {
        let (dx, dy) = (start[0] - center_xy[0], start[1] - center_xy[1]);
        let r0 = sqrt(dx * dx + dy * dy);
        let (ex, ey) = (end[0] - center_xy[0], end[1] - center_xy[1]);
        let r1 = sqrt(ex * ex + ey * ey);
        let r = r0.max(r1);
        let count = if r <= 1e-9 || !sweep_rad.is_finite() || sweep_rad == 0.0 {
            1
        } else {
            let phi =
                (2.0 * sqrt(2.0 * tolerance_mm.max(1e-9) / r)).min(core::f64::consts::FRAC_PI_2);
            (ceil(sweep_rad.abs() / phi) as u32).clamp(1, MAX_CHORDS_PER_ARC)
        };
        let step = sweep_rad / count as f64;
        let dir = if r0 > 1e-12 {
            [dx / r0, dy / r0]
        } else {
            [1.0, 0.0]
        };
        ArcChords {
            start,
            end,
            center: center_xy,
            dir,
            cos_step: cos(step),
            sin_step: sin(step),
            r0,
            r1,
            count,
            next: 1,
        }
    }

    /// Number of chords the arc is cut into.
    pub fn chord_count(&self) -> u32 {
        self.count
    }
}

impl Iterator for ArcChords {
    type Item = PerAxis<f64>;

    fn next(&mut self) -> Option<PerAxis<f64>> {
        if self.next > self.count {
            return None;
        }
        let k = self.next;
        self.next += 1;
        if k == self.count {
            return Some(self.end);
        }
        let [c, s] = [self.cos_step, self.sin_step];
        let [ux, uy] = self.dir;
        self.dir = [ux * c - uy * s, ux * s + uy * c];
        let f = k as f64 / self.count as f64;
        let r = self.r0 + (self.r1 - self.r0) * f;
        Some([
            self.center[0] + r * self.dir[0],
            self.center[1] + r * self.dir[1],
            self.start[2] + (self.end[2] - self.start[2]) * f,
            self.start[3] + (self.end[3] - self.start[3]) * f,
        ])
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.count + 1 - self.next) as usize;
        (left, Some(left))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_circle_chords_within_tolerance_and_exact_end() {
        let start = [160.0, 150.0, 0.0, 0.0];
        let chords = ArcChords::new(
            start,
            start,
            [150.0, 150.0],
            -2.0 * core::f64::consts::PI,
            0.002,
        );
        // φ = 2·sqrt(2·0.002/10) = 0.04 rad → ceil(2π/0.04) = 158 chords.
        assert_eq!(chords.chord_count(), 158);
        let pts: Vec<_> = chords.collect();
        assert_eq!(pts.len(), 158);
        assert_eq!(*pts.last().unwrap(), start);
        let mut prev = start;
        for p in &pts {
            // Sagitta: distance from the centre to the chord midpoint.
            let (mx, my) = (
                (prev[0] + p[0]) / 2.0 - 150.0,
                (prev[1] + p[1]) / 2.0 - 150.0,
            );
            let sag = 10.0 - (mx * mx + my * my).sqrt();
            assert!(sag <= 0.002 + 1e-12, "{sag}");
            let (px, py) = (p[0] - 150.0, p[1] - 150.0);
            assert!(((px * px + py * py).sqrt() - 10.0).abs() < 1e-9);
            prev = *p;
        }
        // Clockwise: the first point is below the start (y decreases).
        assert!(pts[0][1] < 150.0);
    }

    #[test]
    fn helical_arc_spreads_z() {
        let start = [10.0, 0.0, 1.0, 0.0];
        let end = [-10.0, 0.0, 2.0, 0.5];
        let pts: Vec<_> =
            ArcChords::new(start, end, [0.0, 0.0], core::f64::consts::PI, 0.01).collect();
        let n = pts.len() as f64;
        for (k, p) in pts.iter().enumerate() {
            let f = (k + 1) as f64 / n;
            assert!((p[2] - (1.0 + f)).abs() < 1e-12);
            assert!((p[3] - 0.5 * f).abs() < 1e-12);
        }
        assert_eq!(*pts.last().unwrap(), end);
    }
}

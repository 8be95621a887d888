//! Trapezoid velocity profile of one block: accelerate, cruise, decelerate.
//!
//! ```text
//!  speed
//!    ^       cruise_mm_s
//!    |      +-----------+
//!    |     /             \
//!    |    /               \   exit_mm_s
//!    |   /                 +
//!    +--+ entry_mm_s
//!    |
//!    +--|-----|-----------|---|----> time
//!       0  accel_s  cruise_s  decel_s
//! ```
//! The acceleration `a` is the same on both ramps. When the block is too short to reach the
//! requested cruise speed the cruise part vanishes (a triangle) and the peak speed is
//! `sqrt((2·a·d + v0² + v1²) / 2)`. With `a = 0` (constant-speed mode) the profile is a single
//! cruise at `cruise_mm_s`. Distance and time are inverse functions of each other on the block;
//! [`Trapezoid::time_at_distance_s`] is what the step generator solves for every step.

use crate::math::sqrt;

/// The speed profile of one block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    pub entry_mm_s: f64,
    pub cruise_mm_s: f64,
    pub exit_mm_s: f64,
    /// Ramp acceleration, mm/s² (0 in constant-speed mode).
    pub accel_mm_s2: f64,
    /// Length of the acceleration ramp, mm.
    pub accel_mm: f64,
    /// Length of the cruise, mm.
    pub cruise_mm: f64,
    /// Length of the deceleration ramp, mm.
    pub decel_mm: f64,
    /// Duration of the acceleration ramp, s.
    pub accel_s: f64,
    /// Duration of the cruise, s.
    pub cruise_s: f64,
    /// Duration of the deceleration ramp, s.
    pub decel_s: f64,
}

impl Trapezoid {
    /// A block of `distance_mm` run at `speed_mm_s` throughout.
    pub fn constant(distance_mm: f64, speed_mm_s: f64) -> Trapezoid {
        Trapezoid {
            entry_mm_s: speed_mm_s,
            cruise_mm_s: speed_mm_s,
            exit_mm_s: speed_mm_s,
            accel_mm_s2: 0.0,
            accel_mm: 0.0,
            cruise_mm: distance_mm,
            decel_mm: 0.0,
            accel_s: 0.0,
            cruise_s: distance_mm / speed_mm_s,
            decel_s: 0.0,
        }
    }

    /// The fastest profile over `distance_mm` from `entry` to `exit` not above `cruise_limit`
    /// with ramps at `accel_mm_s2 > 0`. The planner guarantees `|exit² − entry²| ≤ 2·a·d`;
    /// rounding excess is absorbed by shortening a ramp.
    pub fn new(
        distance_mm: f64,
        entry_mm_s: f64,
        cruise_limit_mm_s: f64,
        exit_mm_s: f64,
        accel_mm_s2: f64,
    ) -> Trapezoid {
        let d = distance_mm;
        let a = accel_mm_s2;
        let v0 = entry_mm_s.min(cruise_limit_mm_s);
        let v1 = exit_mm_s.min(cruise_limit_mm_s);
        let two_a = 2.0 * a;
        let mut vc = cruise_limit_mm_s;
        let mut accel_mm = (vc * vc - v0 * v0) / two_a;
        let mut decel_mm = (vc * vc - v1 * v1) / two_a;
        if accel_mm + decel_mm > d {
            // Triangle: the ramps meet at the peak speed.
            let peak2 = (two_a * d + v0 * v0 + v1 * v1) * 0.5;
            vc = sqrt(peak2).max(v0).max(v1);
            accel_mm = ((vc * vc - v0 * v0) / two_a).clamp(0.0, d);
            decel_mm = d - accel_mm;
        }
        let cruise_mm = (d - accel_mm - decel_mm).max(0.0);
        let accel_s = if accel_mm > 0.0 {
            2.0 * accel_mm / (v0 + vc)
        } else {
            0.0
        };
        let decel_s = if decel_mm > 0.0 {
            2.0 * decel_mm / (vc + v1)
        } else {
            0.0
        };
        let cruise_s = if cruise_mm > 0.0 { cruise_mm / vc } else { 0.0 };
        Trapezoid {
            entry_mm_s: v0,
            cruise_mm_s: vc,
            exit_mm_s: v1,
            accel_mm_s2: a,
            accel_mm,
            cruise_mm,
            decel_mm,
            accel_s,
            cruise_s,
            decel_s,
        }
    }

    /// Total length, mm.
    pub fn distance_mm(&self) -> f64 {
        self.accel_mm + self.cruise_mm + self.decel_mm
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.accel_s + self.cruise_s + self.decel_s
    }

    /// Distance covered `t_s` seconds after the block start (clamped to the block).
    pub fn distance_at_s(&self, t_s: f64) -> f64 {
        if t_s <= 0.0 {
            return 0.0;
        }
        if t_s < self.accel_s {
            let a = (self.cruise_mm_s - self.entry_mm_s) / self.accel_s;
            return self.entry_mm_s * t_s + 0.5 * a * t_s * t_s;
        }
        let t = t_s - self.accel_s;
        if t < self.cruise_s {
            return self.accel_mm + self.cruise_mm_s * t;
        }
        let t = t - self.cruise_s;
        if t < self.decel_s {
            let a = (self.cruise_mm_s - self.exit_mm_s) / self.decel_s;
            return self.accel_mm + self.cruise_mm + self.cruise_mm_s * t - 0.5 * a * t * t;
        }
        self.distance_mm()
    }

    /// Speed `t_s` seconds after the block start, mm/s.
    pub fn speed_at_s(&self, t_s: f64) -> f64 {
        if t_s < self.accel_s {
            let f = (t_s / self.accel_s).max(0.0);
            return self.entry_mm_s + (self.cruise_mm_s - self.entry_mm_s) * f;
        }
        let t = t_s - self.accel_s - self.cruise_s;
        if t <= 0.0 {
            return self.cruise_mm_s;
        }
        if t < self.decel_s {
            return self.cruise_mm_s - (self.cruise_mm_s - self.exit_mm_s) * (t / self.decel_s);
        }
        self.exit_mm_s
    }

    /// The time at which the block has covered `s_mm`, s: the inverse of
    /// [`Trapezoid::distance_at_s`], solving `s = v0·t + ½·a·t²` on the ramps in the
    /// cancellation-free form `t = 2s / (v0 + sqrt(v0² + 2·a·s))`.
    #[inline(always)]
    pub fn time_at_distance_s(&self, s_mm: f64) -> f64 {
        if s_mm <= 0.0 {
            return 0.0;
        }
        if s_mm < self.accel_mm {
            let a = (self.cruise_mm_s - self.entry_mm_s) / self.accel_s;
            let v0 = self.entry_mm_s;
            return 2.0 * s_mm / (v0 + sqrt(v0 * v0 + 2.0 * a * s_mm));
        }
        let s = s_mm - self.accel_mm;
        if s < self.cruise_mm {
            return self.accel_s + s / self.cruise_mm_s;
        }
        let s = (s - self.cruise_mm).min(self.decel_mm);
        if self.decel_mm <= 0.0 {
            return self.duration_s();
        }
        let a = (self.cruise_mm_s - self.exit_mm_s) / self.decel_s;
        let vc = self.cruise_mm_s;
        let root = sqrt((vc * vc - 2.0 * a * s).max(0.0));
        self.accel_s + self.cruise_s + 2.0 * s / (vc + root)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_reaches_cruise_and_inverts() {
        // 40 mm, 3 → 10 → 2 mm/s at 500 mm/s²: ramps (100−9)/1000 and (100−4)/1000 mm.
        let t = Trapezoid::new(40.0, 3.0, 10.0, 2.0, 500.0);
        assert!((t.accel_mm - 0.091).abs() < 1e-12);
        assert!((t.decel_mm - 0.096).abs() < 1e-12);
        assert!((t.accel_s - 7.0 / 500.0).abs() < 1e-12);
        assert!((t.decel_s - 8.0 / 500.0).abs() < 1e-12);
        assert!((t.cruise_s - (40.0 - 0.187) / 10.0).abs() < 1e-12);
        for i in 0..=1000 {
            let s = 40.0 * i as f64 / 1000.0;
            let time = t.time_at_distance_s(s);
            assert!((t.distance_at_s(time) - s).abs() < 1e-9, "s {s}");
        }
    }

    #[test]
    fn short_block_is_a_triangle() {
        let t = Trapezoid::new(0.1, 0.0, 100.0, 0.0, 1000.0);
        // peak = sqrt(a·d) = 10 mm/s, each ramp 0.01 s.
        assert!((t.cruise_mm_s - 10.0).abs() < 1e-12);
        assert!((t.duration_s() - 0.02).abs() < 1e-12);
        assert_eq!(t.cruise_mm, 0.0);
        assert!((t.time_at_distance_s(0.05) - 0.01).abs() < 1e-12);
    }
}

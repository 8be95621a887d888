//! Leadscrew inputs: the nut positions x_i, y_i with their rates, from analytic paths
//! (the paper's circle; straight segments with a trapezoid speed profile) or pushed samples.

use std::f64::consts::PI;

/// Positions, velocities and accelerations of the X and Y leadscrew nuts at one instant.
/// x is measured from lateral beam 1 along the central beam, y from node 1 of the lateral beams.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeadscrewState {
    /// x_i, m.
    pub x_m: f64,
    /// dx_i/dt, m/s.
    pub vx_m_s: f64,
    /// d²x_i/dt², m/s².
    pub ax_m_s2: f64,
    /// y_i, m.
    pub y_m: f64,
    /// dy_i/dt, m/s.
    pub vy_m_s: f64,
    /// d²y_i/dt², m/s².
    pub ay_m_s2: f64,
}

impl LeadscrewState {
    /// At rest at (x, y).
    pub fn at_rest(x_m: f64, y_m: f64) -> Self {
        LeadscrewState {
            x_m,
            y_m,
            ..Default::default()
        }
    }
}

/// An analytic leadscrew trajectory.
pub trait Path {
    /// The leadscrew state at time `t_s`.
    fn state(&self, t_s: f64) -> LeadscrewState;
    /// Duration of the path, s.
    fn duration_s(&self) -> f64;
    /// Highest frequency of interest in the input, Hz (for the time-step suggestion).
    fn bandwidth_hz(&self) -> f64;
}

/// How the circle starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StartUp {
    /// Full speed from t = 0 (zero deformation and deformation rate at t = 0).
    #[default]
    Abrupt,
    /// Angular speed rises from 0 to v/R by the smooth step 10τ³ − 15τ⁴ + 6τ⁵ over half a
    /// revolution period (τ = t / (πR/v)), then stays constant.
    Ramp,
}

/// The paper's circle: starts at (x0 + R, y0), counter-clockwise, at speed v.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CirclePath {
    /// Centre x0, m.
    pub center_x_m: f64,
    /// Centre y0, m.
    pub center_y_m: f64,
    /// Radius R, m.
    pub radius_m: f64,
    /// Path speed v, m/s.
    pub speed_m_s: f64,
    /// Start-up.
    pub start_up: StartUp,
    /// Full turns after the start-up.
    pub turns: f64,
}

impl CirclePath {
    /// Period of one turn at full speed 2πR/v, s.
    pub fn period_s(&self) -> f64 {
        2.0 * PI * self.radius_m / self.speed_m_s
    }

    /// Duration of the start-up ramp (0 for an abrupt start), s.
    pub fn ramp_s(&self) -> f64 {
        match self.start_up {
            StartUp::Abrupt => 0.0,
            StartUp::Ramp => 0.5 * self.period_s(),
        }
    }

    /// Angle θ, dθ/dt, d²θ/dt² at `t_s`.
    pub fn angle(&self, t_s: f64) -> (f64, f64, f64) {
        let w = self.speed_m_s / self.radius_m;
        let tr = self.ramp_s();
        if t_s >= tr {
            // ∫₀¹ s(τ) dτ = ½: the ramp covers ω·tr/2.
            (w * (0.5 * tr + (t_s - tr)), w, 0.0)
        } else {
            let tau = t_s.max(0.0) / tr;
            let (t2, t3) = (tau * tau, tau * tau * tau);
            let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
            let ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2);
            let int_s = t2 * t2 * (2.5 - 3.0 * tau + t2);
            (w * tr * int_s, w * s, w * ds / tr)
        }
    }

    /// Offset of the nominal position from the centre, (R cos θ, R sin θ), m.
    pub fn offset(&self, t_s: f64) -> (f64, f64) {
        let (th, _, _) = self.angle(t_s);
        (self.radius_m * th.cos(), self.radius_m * th.sin())
    }
}

impl Path for CirclePath {
    fn state(&self, t_s: f64) -> LeadscrewState {
        let (th, w, dw) = self.angle(t_s);
        let (c, s) = (th.cos(), th.sin());
        let r = self.radius_m;
        LeadscrewState {
            x_m: self.center_x_m + r * c,
            vx_m_s: -r * s * w,
            ax_m_s2: -r * c * w * w - r * s * dw,
            y_m: self.center_y_m + r * s,
            vy_m_s: r * c * w,
            ay_m_s2: -r * s * w * w + r * c * dw,
        }
    }

    fn duration_s(&self) -> f64 {
        self.ramp_s() + self.turns * self.period_s()
    }

    fn bandwidth_hz(&self) -> f64 {
        // Inertia loads vary at twice the turn frequency (radial deviation: two peaks per turn).
        2.0 / self.period_s()
    }
}

/// One straight segment with a trapezoid speed profile, from rest to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0_s: f64,
    from: (f64, f64),
    dir: (f64, f64),
    length_m: f64,
    peak_m_s: f64,
    accel_m_s2: f64,
    t_acc_s: f64,
    t_cruise_s: f64,
}

impl Segment {
    fn duration_s(&self) -> f64 {
        2.0 * self.t_acc_s + self.t_cruise_s
    }

    /// Distance, speed and acceleration along the segment at local time `t`.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        let (a, vp, ta, tc) = (
            self.accel_m_s2,
            self.peak_m_s,
            self.t_acc_s,
            self.t_cruise_s,
        );
        if self.length_m == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if t < ta {
            (0.5 * a * t * t, a * t, a)
        } else if t < ta + tc {
            (0.5 * vp * ta + vp * (t - ta), vp, 0.0)
        } else if t < 2.0 * ta + tc {
            let r = 2.0 * ta + tc - t;
            (self.length_m - 0.5 * a * r * r, a * r, -a)
        } else {
            (self.length_m, 0.0, 0.0)
        }
    }
}

/// Polyline through points, each segment from rest to rest with a trapezoid speed profile.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentPath {
    segments: Vec<Segment>,
    end: (f64, f64),
}

impl SegmentPath {
    /// Straight segments through `points_m` at cruise speed `speed_m_s` and acceleration
    /// `accel_m_s2` (triangular profile where a segment is too short to reach the speed).
    pub fn new(points_m: &[(f64, f64)], speed_m_s: f64, accel_m_s2: f64) -> Self {
        let mut segments = Vec::new();
        let mut t0 = 0.0;
        for w in points_m.windows(2) {
            let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let d = dx.hypot(dy);
            let vp = speed_m_s.min((accel_m_s2 * d).sqrt());
            let ta = if vp > 0.0 { vp / accel_m_s2 } else { 0.0 };
            let tc = if vp > 0.0 { (d - vp * ta) / vp } else { 0.0 };
            let dir = if d > 0.0 {
                (dx / d, dy / d)
            } else {
                (0.0, 0.0)
            };
            let seg = Segment {
                t0_s: t0,
                from: w[0],
                dir,
                length_m: d,
                peak_m_s: vp,
                accel_m_s2,
                t_acc_s: ta,
                t_cruise_s: tc.max(0.0),
            };
            t0 += seg.duration_s();
            segments.push(seg);
        }
        let end = points_m.last().copied().unwrap_or((0.0, 0.0));
        SegmentPath { segments, end }
    }
}

impl Path for SegmentPath {
    fn state(&self, t_s: f64) -> LeadscrewState {
        for seg in &self.segments {
            if t_s < seg.t0_s + seg.duration_s() {
                let (s, v, a) = seg.profile(t_s - seg.t0_s);
                return LeadscrewState {
                    x_m: seg.from.0 + seg.dir.0 * s,
                    vx_m_s: seg.dir.0 * v,
                    ax_m_s2: seg.dir.0 * a,
                    y_m: seg.from.1 + seg.dir.1 * s,
                    vy_m_s: seg.dir.1 * v,
                    ay_m_s2: seg.dir.1 * a,
                };
            }
        }
        LeadscrewState::at_rest(self.end.0, self.end.1)
    }

    fn duration_s(&self) -> f64 {
        self.segments
            .last()
            .map_or(0.0, |s| s.t0_s + s.duration_s())
    }

    fn bandwidth_hz(&self) -> f64 {
        // Acceleration steps: resolve the shortest acceleration phase with ~10 steps.
        let shortest = self
            .segments
            .iter()
            .filter(|s| s.t_acc_s > 0.0)
            .map(|s| s.t_acc_s)
            .fold(f64::INFINITY, f64::min);
        if shortest.is_finite() {
            1.0 / shortest
        } else {
            1.0
        }
    }
}

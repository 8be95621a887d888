//! The planned trajectory as the plant thread sees it: the block running at a given instant.

use std::collections::VecDeque;

use firmware_sim::PlannedBlock;

/// Machine position (X, Y), velocity and acceleration of the plan at one instant, mm and s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlannedState {
    pub x_mm: f64,
    pub y_mm: f64,
    pub vx_mm_s: f64,
    pub vy_mm_s: f64,
    pub ax_mm_s2: f64,
    pub ay_mm_s2: f64,
}

/// Blocks received and not yet passed. Queries must come in non-decreasing time.
#[derive(Debug)]
pub struct PlannedTrajectory {
    blocks: VecDeque<PlannedBlock>,
    rest_x_mm: f64,
    rest_y_mm: f64,
}

impl PlannedTrajectory {
    pub fn new(start_x_mm: f64, start_y_mm: f64) -> Self {
        Self {
            blocks: VecDeque::new(),
            rest_x_mm: start_x_mm,
            rest_y_mm: start_y_mm,
        }
    }

    pub fn push(&mut self, block: PlannedBlock) {
        self.blocks.push_back(block);
    }

    /// The block running at `t_s` (the last one started, even if it has ended: the machine
    /// rests at its end until the next starts), dropping blocks that are over.
    pub fn current(&mut self, t_s: f64) -> Option<&PlannedBlock> {
        while self.blocks.len() >= 2 && self.blocks[1].start_s <= t_s {
            let done = self.blocks.pop_front().expect("two blocks present");
            self.rest_x_mm = done.end_mm[0];
            self.rest_y_mm = done.end_mm[1];
        }
        match self.blocks.front() {
            Some(b) if b.start_s <= t_s => Some(b),
            _ => None,
        }
    }

    /// Planned XY state at `t_s`.
    pub fn state_at(&mut self, t_s: f64) -> PlannedState {
        let (rest_x, rest_y) = (self.rest_x_mm, self.rest_y_mm);
        let Some(b) = self.current(t_s) else {
            return PlannedState {
                x_mm: rest_x,
                y_mm: rest_y,
                ..Default::default()
            };
        };
        let p = b.position_at_s(t_s);
        let local_s = t_s - b.start_s;
        let prof = &b.profile;
        let (speed, accel) = if local_s >= prof.duration_s() {
            (0.0, 0.0)
        } else {
            (prof.speed_at_s(local_s), path_accel_mm_s2(b, local_s))
        };
        PlannedState {
            x_mm: p[0],
            y_mm: p[1],
            vx_mm_s: b.unit[0] * speed,
            vy_mm_s: b.unit[1] * speed,
            ax_mm_s2: b.unit[0] * accel,
            ay_mm_s2: b.unit[1] * accel,
        }
    }
}

/// Path acceleration of a trapezoid at local time `t_s`: +a while accelerating, 0 cruising,
/// −a decelerating.
fn path_accel_mm_s2(b: &PlannedBlock, t_s: f64) -> f64 {
    let p = &b.profile;
    if t_s < p.accel_s {
        (p.cruise_mm_s - p.entry_mm_s) / p.accel_s
    } else if t_s < p.accel_s + p.cruise_s {
        0.0
    } else if p.decel_s > 0.0 {
        -(p.cruise_mm_s - p.exit_mm_s) / p.decel_s
    } else {
        0.0
    }
}

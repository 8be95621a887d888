//! Klipper's look-ahead (`toolhead.py`: `Move`, `calc_junction`, `set_junction`,
//! `LookAheadQueue.flush`), on a fixed-capacity queue.
//!
//! Speeds are handled squared (`_v2`, mm²/s²). Each move knows the largest start speed its
//! junction with the previous move allows (`max_start_v2`: square-corner-velocity junction
//! deviation, the centripetal limit of half of either move, the extruder's instantaneous
//! corner velocity, the neighbours' cruise speeds, what the previous move can reach) and how
//! much v² it can change over its length (`delta_v2 = 2·d·a`).
//!
//! `flush` walks the queue backwards from a stop after the last move: each move's start speed
//! is the smaller of its junction limit and what it can reach from the next move's start.
//! In parallel it runs the same recursion with the *pseudo* acceleration
//! `max_accel · (1 − minimum_cruise_ratio)` (`mcr_*`); where a move could accelerate under that
//! pseudo-acceleration, the peak it can reach (halfway between start and reachable v²) caps the
//! cruise speed of that move and of the moves that only decelerate after it — so short moves
//! between corners cruise for a share of their length instead of spiking. A forward pass then
//! hands the cruise cap on to moves that could not accelerate and fixes each move's phases.
//!
//! A *lazy* flush (taken when the queued moves add up to the flush time) only releases the
//! moves before the last point where the plan can no longer change; the rest stay queued.
//!
//! Capacity: `N` moves. Klipper's list is unbounded; when this queue is full the caller runs
//! a lazy flush, and if that releases nothing, a full one (a stop Klipper would not make; it
//! is counted in [`crate::klipper::KlipperStats::lookahead_overflows`]).

use crate::math::sqrt;
use gcode::MoveKind;

/// Toolhead limits in force when a move is queued.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveLimits {
    pub max_velocity_mm_s: f64,
    pub max_accel_mm_s2: f64,
    /// scv² · (√2 − 1) / max_accel, mm.
    pub junction_deviation_mm: f64,
    /// max_accel · (1 − minimum_cruise_ratio), mm/s².
    pub mcr_pseudo_accel_mm_s2: f64,
}

/// One queued move (`toolhead.py` `Move`). Positions are toolhead coordinates X, Y, Z, E, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    pub line: u32,
    pub kind: MoveKind,
    /// Machine minus logical coordinates while this move ran, mm.
    pub offset_mm: [f64; 4],
    pub start_mm: [f64; 4],
    pub end_mm: [f64; 4],
    pub axes_d_mm: [f64; 4],
    /// Axis displacement per mm of `move_d_mm`.
    pub axes_r: [f64; 4],
    /// X/Y/Z length, or |E| for an extrude-only move, mm.
    pub move_d_mm: f64,
    pub is_kinematic: bool,
    pub accel_mm_s2: f64,
    pub junction_deviation_mm: f64,
    pub min_move_t_s: f64,
    pub max_start_v2: f64,
    pub max_cruise_v2: f64,
    pub delta_v2: f64,
    pub next_junction_v2: f64,
    pub max_mcr_start_v2: f64,
    pub mcr_delta_v2: f64,
    /// Set by the flush: speeds (mm/s) and phase durations (s).
    pub start_v: f64,
    pub cruise_v: f64,
    pub end_v: f64,
    pub accel_t_s: f64,
    pub cruise_t_s: f64,
    pub decel_t_s: f64,
    // Flush scratch: start v², cruise v² (NaN = not yet known), next move's start v².
    j_start_v2: f64,
    j_cruise_v2: f64,
    j_next_start_v2: f64,
}

impl Move {
    /// A move from `start_mm` to `end_mm` at the requested `speed_mm_s`, or `None` when it has
    /// no length on any axis (Klipper drops it). An extrude-only move gets Klipper's
    /// "unlimited" toolhead acceleration and no velocity cap; the extruder limits it later.
    pub fn new(
        start_mm: [f64; 4],
        end_mm: [f64; 4],
        speed_mm_s: f64,
        limits: &MoveLimits,
    ) -> Option<Move> {
        let mut axes_d = [0.0; 4];
        for i in 0..4 {
            axes_d[i] = end_mm[i] - start_mm[i];
        }
        let mut end = end_mm;
        let mut move_d =
            sqrt(axes_d[0] * axes_d[0] + axes_d[1] * axes_d[1] + axes_d[2] * axes_d[2]);
        let mut accel = limits.max_accel_mm_s2;
        let mut velocity = speed_mm_s.min(limits.max_velocity_mm_s);
        let mut is_kinematic = true;
        if move_d < 0.000000001 {
            // Extrude-only move: the toolhead stays where it is.
            end[0] = start_mm[0];
            end[1] = start_mm[1];
            end[2] = start_mm[2];
            axes_d[0] = 0.0;
            axes_d[1] = 0.0;
            axes_d[2] = 0.0;
            move_d = axes_d[3].abs();
            accel = 99999999.9;
            velocity = speed_mm_s;
            is_kinematic = false;
        }
        if move_d == 0.0 {
            return None;
        }
        let inv = 1.0 / move_d;
        let axes_r = [
            axes_d[0] * inv,
            axes_d[1] * inv,
            axes_d[2] * inv,
            axes_d[3] * inv,
        ];
        Some(Move {
            line: 0,
            kind: MoveKind::Travel,
            offset_mm: [0.0; 4],
            start_mm,
            end_mm: end,
            axes_d_mm: axes_d,
            axes_r,
            move_d_mm: move_d,
            is_kinematic,
            accel_mm_s2: accel,
            junction_deviation_mm: limits.junction_deviation_mm,
            min_move_t_s: move_d / velocity,
            max_start_v2: 0.0,
            max_cruise_v2: velocity * velocity,
            delta_v2: 2.0 * move_d * accel,
            next_junction_v2: 999999999.9,
            max_mcr_start_v2: 0.0,
            mcr_delta_v2: 2.0 * move_d * limits.mcr_pseudo_accel_mm_s2,
            start_v: 0.0,
            cruise_v: 0.0,
            end_v: 0.0,
            accel_t_s: 0.0,
            cruise_t_s: 0.0,
            decel_t_s: 0.0,
            j_start_v2: 0.0,
            j_cruise_v2: f64::NAN,
            j_next_start_v2: 0.0,
        })
    }

    /// Lower the cruise speed and acceleration (`limit_speed`): Z and extruder limits.
    pub fn limit_speed(&mut self, speed_mm_s: f64, accel_mm_s2: f64) {
        let speed2 = speed_mm_s * speed_mm_s;
        if speed2 < self.max_cruise_v2 {
            self.max_cruise_v2 = speed2;
            self.min_move_t_s = self.move_d_mm / speed_mm_s;
        }
        self.accel_mm_s2 = self.accel_mm_s2.min(accel_mm_s2);
        self.delta_v2 = 2.0 * self.move_d_mm * self.accel_mm_s2;
        self.mcr_delta_v2 = self.mcr_delta_v2.min(self.delta_v2);
    }

    /// The junction limit with `prev` (`calc_junction`); `extruder_v2` is the extruder's own
    /// limit for this junction (`extruder.calc_junction`). Non-kinematic moves on either side
    /// keep `max_start_v2` = 0 (a stop).
    pub fn calc_junction(&mut self, prev: &Move, extruder_v2: f64) {
        if !self.is_kinematic || !prev.is_kinematic {
            return;
        }
        let mut max_start_v2 = extruder_v2
            .min(self.max_cruise_v2)
            .min(prev.max_cruise_v2)
            .min(prev.next_junction_v2)
            .min(prev.max_start_v2 + prev.delta_v2);
        // Approximated centripetal velocity: a circle of the junction deviation's size tangent
        // to both moves, its contact points no further than each move's midpoint.
        let r = &self.axes_r;
        let p = &prev.axes_r;
        let junction_cos_theta = -(r[0] * p[0] + r[1] * p[1] + r[2] * p[2]);
        let sin_theta_d2 = sqrt((0.5 * (1.0 - junction_cos_theta)).max(0.0));
        let cos_theta_d2 = sqrt((0.5 * (1.0 + junction_cos_theta)).max(0.0));
        let one_minus_sin_theta_d2 = 1.0 - sin_theta_d2;
        if one_minus_sin_theta_d2 > 0.0 && cos_theta_d2 > 0.0 {
            let r_jd = sin_theta_d2 / one_minus_sin_theta_d2;
            let move_jd_v2 = r_jd * self.junction_deviation_mm * self.accel_mm_s2;
            let pmove_jd_v2 = r_jd * prev.junction_deviation_mm * prev.accel_mm_s2;
            let quarter_tan_theta_d2 = 0.25 * sin_theta_d2 / cos_theta_d2;
            let move_centripetal_v2 = self.delta_v2 * quarter_tan_theta_d2;
            let pmove_centripetal_v2 = prev.delta_v2 * quarter_tan_theta_d2;
            max_start_v2 = max_start_v2
                .min(move_jd_v2)
                .min(pmove_jd_v2)
                .min(move_centripetal_v2)
                .min(pmove_centripetal_v2);
        }
        self.max_start_v2 = max_start_v2;
        self.max_mcr_start_v2 = max_start_v2.min(prev.max_mcr_start_v2 + prev.mcr_delta_v2);
    }

    /// Fix the accelerate / cruise / decelerate phases (`set_junction`).
    pub fn set_junction(&mut self, start_v2: f64, cruise_v2: f64, end_v2: f64) {
        let half_inv_accel = 0.5 / self.accel_mm_s2;
        let accel_d = (cruise_v2 - start_v2) * half_inv_accel;
        let decel_d = (cruise_v2 - end_v2) * half_inv_accel;
        let cruise_d = self.move_d_mm - accel_d - decel_d;
        self.start_v = sqrt(start_v2);
        self.cruise_v = sqrt(cruise_v2);
        self.end_v = sqrt(end_v2);
        self.accel_t_s = accel_d / ((self.start_v + self.cruise_v) * 0.5);
        self.cruise_t_s = cruise_d / self.cruise_v;
        self.decel_t_s = decel_d / ((self.end_v + self.cruise_v) * 0.5);
    }

    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.accel_t_s + self.cruise_t_s + self.decel_t_s
    }
}

/// Klipper's `LOOKAHEAD_FLUSH_TIME`: queued move time that triggers a lazy flush, s.
pub const LOOKAHEAD_FLUSH_TIME_S: f64 = 0.150;

/// The look-ahead queue: a ring of `N` moves.
#[derive(Debug)]
pub struct LookAheadQueue<const N: usize> {
    moves: [Move; N],
    head: usize,
    len: usize,
    /// Remaining queued time before a lazy flush is due, s.
    pub junction_flush_s: f64,
}

impl<const N: usize> LookAheadQueue<N> {
    pub fn new(filler: Move) -> Self {
        LookAheadQueue {
            moves: [filler; N],
            head: 0,
            len: 0,
            junction_flush_s: LOOKAHEAD_FLUSH_TIME_S,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn is_full(&self) -> bool {
        self.len == N
    }

    #[inline(always)]
    fn slot(&self, i: usize) -> usize {
        let s = self.head + i;
        if s >= N {
            s - N
        } else {
            s
        }
    }

    /// The i-th queued move (0 = oldest).
    pub fn get(&self, i: usize) -> &Move {
        &self.moves[self.slot(i)]
    }

    /// The newest move.
    pub fn last(&self) -> Option<&Move> {
        (self.len > 0).then(|| self.get(self.len - 1))
    }

    /// Queue a move (its junction with the previous one computed by `junction`); returns
    /// whether a lazy flush is due. The caller makes room first (`is_full`).
    pub fn add_move(&mut self, mut m: Move, junction: impl FnOnce(&mut Move, &Move)) -> bool {
        debug_assert!(self.len < N);
        if let Some(prev) = self.last() {
            let prev = *prev;
            junction(&mut m, &prev);
            self.junction_flush_s -= m.min_move_t_s;
        }
        let slot = self.slot(self.len);
        self.moves[slot] = m;
        self.len += 1;
        self.len > 1 && self.junction_flush_s <= 0.0
    }

    /// Plan the queue (see the module text) and return how many of the oldest moves are final;
    /// those have their phases set and are removed by [`LookAheadQueue::pop_front`].
    pub fn flush(&mut self, lazy: bool) -> usize {
        self.junction_flush_s = LOOKAHEAD_FLUSH_TIME_S;
        let mut update_flush_count = lazy;
        let mut flush_count = self.len;
        let mut next_start_v2 = 0.0;
        let mut next_mcr_start_v2 = 0.0;
        let mut peak_cruise_v2 = 0.0;
        let mut pending_cv2_assign = 0usize;
        for i in (0..flush_count).rev() {
            let slot = self.slot(i);
            let m = &mut self.moves[slot];
            let reachable_start_v2 = next_start_v2 + m.delta_v2;
            let start_v2 = m.max_start_v2.min(reachable_start_v2);
            let mut cruise_v2 = f64::NAN;
            pending_cv2_assign += 1;
            let reach_mcr_start_v2 = next_mcr_start_v2 + m.mcr_delta_v2;
            let mcr_start_v2 = m.max_mcr_start_v2.min(reach_mcr_start_v2);
            if mcr_start_v2 < reach_mcr_start_v2 {
                // This move can accelerate.
                if mcr_start_v2 + m.mcr_delta_v2 > next_mcr_start_v2 || pending_cv2_assign > 1 {
                    // It can both accelerate and decelerate, or it is a full acceleration
                    // followed by a full deceleration: a peak.
                    if update_flush_count && peak_cruise_v2 != 0.0 {
                        flush_count = i + pending_cv2_assign;
                        update_flush_count = false;
                    }
                    peak_cruise_v2 = (mcr_start_v2 + reach_mcr_start_v2) * 0.5;
                }
                cruise_v2 = ((start_v2 + reachable_start_v2) * 0.5)
                    .min(m.max_cruise_v2)
                    .min(peak_cruise_v2);
                pending_cv2_assign = 0;
            }
            m.j_start_v2 = start_v2;
            m.j_cruise_v2 = cruise_v2;
            m.j_next_start_v2 = next_start_v2;
            next_start_v2 = start_v2;
            next_mcr_start_v2 = mcr_start_v2;
        }
        if update_flush_count || flush_count == 0 {
            return 0;
        }
        // Forward: moves that cannot accelerate take the cruise speed of the one before.
        let mut prev_cruise_v2: f64 = 0.0;
        for i in 0..flush_count {
            let slot = self.slot(i);
            let m = &mut self.moves[slot];
            let mut cruise_v2 = m.j_cruise_v2;
            if cruise_v2.is_nan() {
                cruise_v2 = prev_cruise_v2.min(m.j_start_v2);
            }
            let (s, n) = (m.j_start_v2, m.j_next_start_v2);
            m.set_junction(s.min(cruise_v2), cruise_v2, n.min(cruise_v2));
            prev_cruise_v2 = cruise_v2;
        }
        flush_count
    }

    /// Remove and return the oldest move.
    pub fn pop_front(&mut self) -> Option<Move> {
        if self.len == 0 {
            return None;
        }
        let m = self.moves[self.head];
        self.head = self.slot(1);
        self.len -= 1;
        Some(m)
    }
}

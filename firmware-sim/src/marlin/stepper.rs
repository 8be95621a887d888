//! Step timing as Marlin's stepper ISR produces it (Marlin 2.1.x `stepper.cpp`).
//!
//! A block has integer steps per axis; the axis with the most (`step_event_count`, `N`) is
//! timed by the ISR and every other axis steps by Bresenham on it: each axis keeps an error
//! `eᵢ`, starting at `−N`; on every ISR step `eᵢ += 2·stepsᵢ`, and when `eᵢ ≥ 0` the axis
//! steps and `eᵢ −= 2·N`. So a minor axis steps only at major-axis step instants and carries up
//! to one major step interval of timing error (the quantisation term of the error budget); a
//! 3:1 diagonal steps its minor axis on major steps 2, 5, 8, ….
//!
//! The ISR steps at its entry, then waits the interval of the current step rate; step `k`
//! (0-based) of a block fires when the block's speed profile has covered `k·d/N`, truncated to
//! the timer tick. Above [`MarlinConfig::max_isr_rate_1x_hz`](super::MarlinConfig) the ISR
//! multi-steps: it emits `m` = 2, 4, … 128 steps per interrupt (the smallest power of two that
//! brings the ISR rate under the limit), the `m` steps back to back one pulse period apart
//! (`2 × MINIMUM_STEPPER_PULSE`), and the next interrupt comes `m` intervals later. A block whose
//! direction bits change waits the DIR set-up time (`MINIMUM_STEPPER_POST_DIR_DELAY`) before
//! its first step.

use crate::config::MachineConfig;
use crate::events::{Direction, EventSink, PlannedBlock, StepEvent};
use crate::kinematics::{Axis, PerAxis, AXIS_COUNT};
use crate::math::floor;
use crate::ticks::Ticks;

use super::planner::MarlinBlock;

/// The ISR model: Bresenham state, positions, counters.
#[derive(Debug, Clone)]
pub struct MarlinStepper {
    timer_hz: f64,
    max_isr_rate_hz: f64,
    pulse_period_ticks: u64,
    dir_setup_ticks: u64,
    negative: PerAxis<bool>,
    position_steps: PerAxis<i64>,
    steps_total: PerAxis<u64>,
    last_tick: u64,
    multi_stepped_isrs: u64,
}

impl MarlinStepper {
    pub fn new(machine: &MachineConfig, max_isr_rate_1x_hz: f64) -> MarlinStepper {
        let hz = f64::from(machine.timer_hz);
        let ns_to_ticks = |ns: u32| crate::math::ceil(f64::from(ns) * hz * 1e-9) as u64;
        let pulse = machine
            .axes
            .iter()
            .map(|a| a.min_pulse_ns)
            .max()
            .unwrap_or(0);
        let dir = machine
            .axes
            .iter()
            .map(|a| a.dir_setup_ns)
            .max()
            .unwrap_or(0);
        MarlinStepper {
            timer_hz: hz,
            max_isr_rate_hz: max_isr_rate_1x_hz,
            pulse_period_ticks: (2 * ns_to_ticks(pulse)).max(1),
            dir_setup_ticks: ns_to_ticks(dir),
            negative: [false; AXIS_COUNT],
            position_steps: [0; AXIS_COUNT],
            steps_total: [0; AXIS_COUNT],
            last_tick: 0,
            multi_stepped_isrs: 0,
        }
    }

    pub fn position_steps(&self) -> PerAxis<i64> {
        self.position_steps
    }

    pub fn steps_total(&self) -> PerAxis<u64> {
        self.steps_total
    }

    /// Interrupts that emitted more than one step.
    pub fn multi_stepped_isrs(&self) -> u64 {
        self.multi_stepped_isrs
    }

    /// Set an axis' motor position (homing, M92), steps.
    pub fn set_position_steps(&mut self, axis: Axis, steps: i64) {
        self.position_steps[axis.index()] = steps;
    }

    /// Step one block whose profile `planned` gives; `start_tick` is its start, ticks (exact).
    pub fn run_block<S: EventSink>(
        &mut self,
        block: &MarlinBlock,
        planned: &PlannedBlock,
        start_tick: f64,
        sink: &mut S,
    ) {
        let n = block.step_event_count;
        if n == 0 {
            return;
        }
        let mut earliest = self.last_tick;
        let mut dir_changed = false;
        for i in 0..AXIS_COUNT {
            if block.steps[i] > 0 && block.negative[i] != self.negative[i] {
                self.negative[i] = block.negative[i];
                dir_changed = true;
            }
        }
        if dir_changed {
            earliest = earliest.max(floor(start_tick) as u64 + self.dir_setup_ticks);
        }
        let mut error: PerAxis<i64> = [-i64::from(n); AXIS_COUNT];
        let dividend: PerAxis<i64> = block.steps.map(|s| 2 * i64::from(s));
        let divisor = 2 * i64::from(n);
        let step_mm = block.distance_mm / f64::from(n);
        let profile = &planned.profile;
        let templates: PerAxis<StepEvent> = core::array::from_fn(|i| StepEvent {
            tick: Ticks(0),
            axis: Axis::ALL[i],
            direction: if block.negative[i] {
                Direction::Negative
            } else {
                Direction::Positive
            },
            line: block.line,
        });
        let mut k = 0u32;
        while k < n {
            let t_s = profile.time_at_distance_s(f64::from(k) * step_mm);
            let mut tick = (floor(start_tick + t_s * self.timer_hz) as u64).max(earliest);
            // Step rate of the major axis now, and the ISR's multi-stepping factor.
            let rate_hz = profile.speed_at_s(t_s) / step_mm;
            let mut m = 1u32;
            while m < 128 && rate_hz > self.max_isr_rate_hz * f64::from(m) {
                m *= 2;
            }
            if m > 1 {
                self.multi_stepped_isrs += 1;
            }
            for _ in 0..m.min(n - k) {
                for i in 0..AXIS_COUNT {
                    error[i] += dividend[i];
                    if error[i] >= 0 {
                        error[i] -= divisor;
                        sink.step(StepEvent {
                            tick: Ticks(tick),
                            ..templates[i]
                        });
                        self.steps_total[i] += 1;
                        self.position_steps[i] += if block.negative[i] { -1 } else { 1 };
                    }
                }
                self.last_tick = tick;
                tick += self.pulse_period_ticks;
                k += 1;
            }
            earliest = self.last_tick;
        }
    }
}

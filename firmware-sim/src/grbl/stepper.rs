//! Step timing as grbl 1.1's step generator produces it (`stepper.c`: `st_prep_buffer` and the
//! stepper ISR with AMASS).
//!
//! **Segment buffer.** Each block's speed profile is cut into segments of
//! `1 / ACCELERATION_TICKS_PER_SECOND` s (10 ms; a segment is extended until it holds at least
//! one step). A segment runs at one constant step rate: with `N₀` the whole steps left at its
//! start and `r₁` the (fractional) steps left at its end on the profile, its `n = N₀ − ⌈r₁⌉`
//! steps run at `(dt + dt_rem) / (N₀ − r₁)` per step, rounded up to whole `F_CPU` cycles, where
//! `dt_rem = (⌈r₁⌉ − r₁)·per_step` of the previous segment is the time of the partial step it
//! left over. So within a segment the speed is the segment's average: the ramps become
//! staircases of 10 ms steps, and the step output keeps the planned duration.
//!
//! **AMASS.** A step period of `c` cycles at or above `F_CPU/8000` (step rates under 8 kHz)
//! runs the ISR at 2^L times the step rate (L = 1, 2, 3 at `F_CPU/8000`, `/4000`, `/2000`) with
//! period `c >> L`; every axis, the fastest included, steps by Bresenham on the ISR ticks
//! (counter from half the event count, `+ stepsᵢ << (3 − L)` per ISR, a step when it exceeds
//! `N << 3`). The minor axes thus step on a grid 2^L times finer than the major axis' steps.
//! A step decided in one interrupt is output at the start of the next (grbl sets the step bits
//! for the following ISR).
//!
//! Each block's steps start at the block's planned start; the cycle rounding within a block
//! (at most one cycle per period) is kept.

use crate::events::{Direction, EventSink, PlannedBlock, StepEvent};
use crate::kinematics::{Axis, PerAxis, AXIS_COUNT};
use crate::marlin::planner::MarlinBlock;
use crate::math::{ceil, floor};
use crate::ticks::Ticks;

use super::config::GrblConfig;

const MAX_AMASS_LEVEL: u32 = 3;

/// The step generator state.
#[derive(Debug, Clone)]
pub struct GrblStepper {
    timer_hz: f64,
    f_cpu_hz: f64,
    segment_s: f64,
    amass: bool,
    steps_total: PerAxis<u64>,
    position_steps: PerAxis<i64>,
    last_tick: u64,
    segments: u64,
}

impl GrblStepper {
    pub fn new(config: &GrblConfig) -> GrblStepper {
        GrblStepper {
            timer_hz: f64::from(config.machine.timer_hz),
            f_cpu_hz: config.f_cpu_hz,
            segment_s: 1.0 / config.acceleration_ticks_per_second,
            amass: config.amass,
            steps_total: [0; AXIS_COUNT],
            position_steps: [0; AXIS_COUNT],
            last_tick: 0,
            segments: 0,
        }
    }

    pub fn steps_total(&self) -> PerAxis<u64> {
        self.steps_total
    }

    pub fn position_steps(&self) -> PerAxis<i64> {
        self.position_steps
    }

    /// Segments prepared so far.
    pub fn segments(&self) -> u64 {
        self.segments
    }

    pub fn set_position_steps(&mut self, axis: Axis, steps: i64) {
        self.position_steps[axis.index()] = steps;
    }

    /// AMASS level for a step period of `cycles`.
    pub fn amass_level(&self, cycles: u64) -> u32 {
        let f = self.f_cpu_hz;
        let c = cycles as f64;
        if !self.amass || c < f / 8000.0 {
            0
        } else if c < f / 4000.0 {
            1
        } else if c < f / 2000.0 {
            2
        } else {
            3
        }
    }

    /// Step one block (its profile from `planned`).
    pub fn run_block<S: EventSink>(
        &mut self,
        block: &MarlinBlock,
        planned: &PlannedBlock,
        sink: &mut S,
    ) {
        let n_total = block.step_event_count;
        if n_total == 0 {
            return;
        }
        let profile = &planned.profile;
        let duration_s = profile.duration_s();
        let d = block.distance_mm;
        let n_f = f64::from(n_total);
        let event_count = u64::from(n_total) << MAX_AMASS_LEVEL;
        let mut counter = [event_count >> 1; AXIS_COUNT];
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
        let mut remaining = n_f;
        let mut dt_remainder = 0.0;
        let mut t_plan = 0.0;
        let mut t_real = planned.start_s;
        let mut done = 0u32;
        while done < n_total {
            // Extend the segment until it holds a step (or the block ends).
            let mut t1 = t_plan;
            let (after, n_step) = loop {
                t1 += self.segment_s;
                let after = if t1 >= duration_s {
                    t1 = duration_s;
                    0.0
                } else {
                    ((d - profile.distance_at_s(t1)) * n_f / d).max(0.0)
                };
                let n = ceil(remaining) as i64 - ceil(after) as i64;
                if n > 0 || t1 >= duration_s {
                    break (after, n.max(0) as u32);
                }
            };
            let n_step = n_step.min(n_total - done);
            if n_step == 0 {
                break;
            }
            self.segments += 1;
            // The previous segment's unexecuted partial step is run in this one.
            let dt = t1 - t_plan + dt_remainder;
            let per_step_s = dt / (remaining - after);
            dt_remainder = (ceil(after) - after) * per_step_s;
            let cycles = ceil(per_step_s * self.f_cpu_hz).max(1.0) as u64;
            let level = self.amass_level(cycles);
            let period_s = (cycles >> level) as f64 / self.f_cpu_hz;
            let isr_count = u64::from(n_step) << level;
            let increment: PerAxis<u64> = block
                .steps
                .map(|s| u64::from(s) << (MAX_AMASS_LEVEL - level));
            // Each axis' next stepping interrupt in closed form (the counter passes the
            // event count after m = ⌊(N·8 − counter) / increment⌋ + 1 more interrupts), so the
            // loop runs once per step, not once per interrupt.
            let mut next = [u64::MAX; AXIS_COUNT];
            for i in 0..AXIS_COUNT {
                if let Some(m) = (event_count - counter[i]).checked_div(increment[i]) {
                    next[i] = m;
                }
            }
            let mut base = [0u64; AXIS_COUNT];
            loop {
                let j = next.iter().copied().min().unwrap_or(u64::MAX);
                if j >= isr_count {
                    break;
                }
                // Decided in interrupt j, output at the start of interrupt j + 1.
                let t = t_real + (j + 1) as f64 * period_s;
                let tick = (floor(t * self.timer_hz) as u64).max(self.last_tick);
                for i in 0..AXIS_COUNT {
                    if next[i] != j {
                        continue;
                    }
                    counter[i] = counter[i] + (j + 1 - base[i]) * increment[i] - event_count;
                    base[i] = j + 1;
                    next[i] = j + 1 + (event_count - counter[i]) / increment[i];
                    sink.step(StepEvent {
                        tick: Ticks(tick),
                        ..templates[i]
                    });
                    self.last_tick = tick;
                    self.steps_total[i] += 1;
                    self.position_steps[i] += if block.negative[i] { -1 } else { 1 };
                }
            }
            for i in 0..AXIS_COUNT {
                counter[i] += (isr_count - base[i]) * increment[i];
            }
            t_real += isr_count as f64 * period_s;
            done += n_step;
            remaining = ceil(after);
            t_plan = t1;
        }
    }
}

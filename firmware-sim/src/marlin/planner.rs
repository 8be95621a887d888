//! Marlin's look-ahead queue (`BLOCK_BUFFER_SIZE` blocks) and its recalculation.
//!
//! As Marlin 2.1.x `Planner::recalculate()`: every block keeps its maximum entry speed (its
//! junction, [`super::junction`]) and a minimum one (the minimum planner speed,
//! `½·a / steps_per_mm`). After each push:
//! 1. Reverse pass, newest to oldest modifiable block: `entry² = min(max_entry², next² + 2·a·d)`
//!    and not below the block's minimum, where `next²` is the following block's entry, or for
//!    the newest block the *safe exit speed*: its own minimum planner speed squared (Marlin
//!    ends a queue there, not at 0).
//! 2. Forward pass, oldest to newest: `entry²ᵢ₊₁ ≤ entry²ᵢ + 2·aᵢ·dᵢ`.
//!
//! The oldest block is modifiable only while nothing before it was handed to the stepper
//! (Marlin's first-block delay: at the start of a program or after the queue ran empty);
//! afterwards its entry is the exit the stepper was promised. A block leaves when the queue is
//! full or flushed; its exit is its successor's entry, or its own safe exit speed when it is
//! the last one.

use crate::kinematics::PerAxis;
use crate::math::sqrt;
use gcode::MoveKind;
use heapless::Deque;

/// A block in Marlin's queue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarlinBlock {
    pub line: u32,
    /// Machine position at the start and end, mm (the step grid's positions).
    pub start_mm: PerAxis<f64>,
    pub end_mm: PerAxis<f64>,
    /// Axis displacement per mm of `distance_mm`.
    pub unit: PerAxis<f64>,
    /// Marlin's `millimeters`: XYZ length, or |E| when no XYZ axis has
    /// `MIN_STEPS_PER_SEGMENT` steps.
    pub distance_mm: f64,
    pub kind: MoveKind,
    pub clamped: bool,
    pub offset_mm: PerAxis<f64>,
    /// Steps per axis (unsigned) and direction (`true` for negative).
    pub steps: PerAxis<u32>,
    pub negative: PerAxis<bool>,
    /// Steps of the axis with the most (`step_event_count`).
    pub step_event_count: u32,
    pub nominal_mm_s: f64,
    pub accel_mm_s2: f64,
    pub max_entry_v2: f64,
    /// Minimum planner speed squared, mm²/s².
    pub min_v2: f64,
    pub entry_v2: f64,
}

/// A block leaving the queue with its entry and exit speeds, mm/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadyMarlinBlock {
    pub block: MarlinBlock,
    pub entry_mm_s: f64,
    pub exit_mm_s: f64,
}

/// The look-ahead queue of capacity `N`.
#[derive(Debug)]
pub struct MarlinPlanner<const N: usize> {
    queue: Deque<MarlinBlock, N>,
    /// The oldest block's entry is promised to the stepper.
    front_fixed: bool,
}

impl<const N: usize> Default for MarlinPlanner<N> {
    fn default() -> Self {
        MarlinPlanner::new()
    }
}

impl<const N: usize> MarlinPlanner<N> {
    pub const fn new() -> MarlinPlanner<N> {
        MarlinPlanner {
            queue: Deque::new(),
            front_fixed: false,
        }
    }

    /// Blocks waiting (Marlin's `nonbusy_movesplanned()`).
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }

    /// Add a block (its `max_entry_v2` and `min_v2` set); returns the oldest block when the
    /// queue was full.
    pub fn push(&mut self, mut block: MarlinBlock) -> Option<ReadyMarlinBlock> {
        let ready = if self.queue.is_full() {
            self.pop()
        } else {
            None
        };
        block.entry_v2 = block.min_v2;
        // Cannot fail: a slot was freed above when the queue was full.
        let _ = self.queue.push_back(block);
        self.recalculate();
        ready
    }

    /// The oldest block, during a flush.
    pub fn pop_flush(&mut self) -> Option<ReadyMarlinBlock> {
        self.pop()
    }

    fn pop(&mut self) -> Option<ReadyMarlinBlock> {
        let block = self.queue.pop_front()?;
        let exit_v2 = self.queue.front().map_or(block.min_v2, |b| b.entry_v2);
        self.front_fixed = !self.queue.is_empty();
        Some(ReadyMarlinBlock {
            block,
            entry_mm_s: sqrt(block.entry_v2),
            exit_mm_s: sqrt(exit_v2),
        })
    }

    fn recalculate(&mut self) {
        let (a, b) = self.queue.as_mut_slices();
        let split = a.len();
        let len = split + b.len();
        macro_rules! at {
            ($i:expr) => {
                if $i < split {
                    &mut a[$i]
                } else {
                    &mut b[$i - split]
                }
            };
        }
        let first_modifiable = usize::from(self.front_fixed);
        let mut next_v2 = at!(len - 1).min_v2;
        for i in (first_modifiable..len).rev() {
            let blk = at!(i);
            let reachable = next_v2 + 2.0 * blk.accel_mm_s2 * blk.distance_mm;
            blk.entry_v2 = blk.max_entry_v2.min(reachable).max(blk.min_v2);
            next_v2 = blk.entry_v2;
        }
        let mut prev = *at!(0);
        for i in 1..len {
            let blk = at!(i);
            let reachable = prev.entry_v2 + 2.0 * prev.accel_mm_s2 * prev.distance_mm;
            if blk.entry_v2 > reachable {
                blk.entry_v2 = reachable;
            }
            prev = *blk;
        }
    }
}

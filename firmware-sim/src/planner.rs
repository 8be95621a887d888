//! Look-ahead planner over a fixed-capacity block queue (`heapless::Deque`, 16 by default).
//!
//! Each queued block carries its nominal (clamped) speed `v_nom`, acceleration `a`, length `d`,
//! the largest entry speed its junction allows (`max_entry`, from [`crate::junction`]) and its
//! planned entry speed. Speeds are kept squared (mm²/s²), so no pass takes a square root.
//!
//! Invariants, after every [`Planner::push`] (as grbl states them above its
//! `planner_recalculate()`):
//! 1. The last queued block ends at rest: whatever comes next, the machine can stop in time.
//! 2. Backward pass (last to second): `entry²ᵢ = min(max_entry²ᵢ, entry²ᵢ₊₁ + 2·aᵢ·dᵢ)`, with
//!    `entry²` of the block after the last taken as 0 — every block can decelerate to the next.
//! 3. Forward pass (first to last): `entry²ᵢ₊₁ ≤ entry²ᵢ + 2·aᵢ·dᵢ` — every block can reach
//!    its successor's entry by accelerating.
//! 4. The first block's entry is fixed: it equals the exit of the block already handed to the
//!    step generator. Adding a block only relaxes constraint 1 (the old last block may now exit
//!    above zero), so entries never need to drop below what was promised; the fixed entry
//!    stays feasible.
//! 5. A block leaves the queue (to the step generator) when the queue is full or flushed; its
//!    exit speed is then the planned entry of its successor, which becomes the new fixed entry.

use crate::kinematics::PerAxis;
use crate::math::sqrt;
use gcode::MoveKind;
use heapless::Deque;

/// A block waiting in the planner queue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QueuedBlock {
    pub line: u32,
    pub start_mm: PerAxis<f64>,
    pub end_mm: PerAxis<f64>,
    pub unit: PerAxis<f64>,
    pub distance_mm: f64,
    pub kind: MoveKind,
    pub clamped: bool,
    pub offset_mm: PerAxis<f64>,
    /// Speed limit of this block after feed override and axis clamping, mm/s.
    pub nominal_mm_s: f64,
    /// Ramp acceleration of this block, mm/s².
    pub accel_mm_s2: f64,
    /// Largest entry speed squared (junction, both nominal speeds), mm²/s².
    pub max_entry_v2: f64,
    /// Planned entry speed squared, mm²/s².
    pub entry_v2: f64,
}

/// A block leaving the planner with its final entry and exit speeds, mm/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadyBlock {
    pub block: QueuedBlock,
    pub entry_mm_s: f64,
    pub exit_mm_s: f64,
}

/// The look-ahead queue of capacity `N`.
#[derive(Debug)]
pub struct Planner<const N: usize> {
    queue: Deque<QueuedBlock, N>,
    /// Direction and nominal speed of the most recently added block, for the next junction.
    last: Option<(PerAxis<f64>, f64)>,
}

impl<const N: usize> Default for Planner<N> {
    fn default() -> Self {
        Planner::new()
    }
}

impl<const N: usize> Planner<N> {
    pub const fn new() -> Planner<N> {
        Planner {
            queue: Deque::new(),
            last: None,
        }
    }

    /// Number of queued blocks.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }

    /// Add a block whose `max_entry_v2` is already set from its junction (see
    /// [`Planner::last_direction`]); returns the oldest block when the queue was full.
    pub fn push(&mut self, mut block: QueuedBlock) -> Option<ReadyBlock> {
        let ready = if self.queue.is_full() {
            self.pop_front()
        } else {
            None
        };
        if self.queue.is_empty() {
            block.max_entry_v2 = 0.0;
        }
        block.entry_v2 = block.max_entry_v2;
        self.last = Some((block.unit, block.nominal_mm_s));
        // Cannot fail: a slot was freed above when the queue was full.
        let _ = self.queue.push_back(block);
        self.recalculate();
        ready
    }

    /// Direction and nominal speed of the last block added since the last flush.
    pub fn last_direction(&self) -> Option<(PerAxis<f64>, f64)> {
        self.last
    }

    /// Take the oldest block during a flush (the last one ends at rest); `None` when empty.
    /// After a flush the next block starts from rest.
    pub fn pop_flush(&mut self) -> Option<ReadyBlock> {
        let r = self.pop_front();
        if self.queue.is_empty() {
            self.last = None;
        }
        r
    }

    fn pop_front(&mut self) -> Option<ReadyBlock> {
        let block = self.queue.pop_front()?;
        let exit_v2 = self.queue.front().map_or(0.0, |b| b.entry_v2);
        Some(ReadyBlock {
            block,
            entry_mm_s: sqrt(block.entry_v2),
            exit_mm_s: sqrt(exit_v2),
        })
    }

    /// Backward then forward pass (invariants 2 and 3 above).
    fn recalculate(&mut self) {
        let (a, b) = self.queue.as_mut_slices();
        let len = a.len() + b.len();
        let split = a.len();
        macro_rules! at {
            ($i:expr) => {
                if $i < split {
                    &mut a[$i]
                } else {
                    &mut b[$i - split]
                }
            };
        }
        let mut next_entry_v2 = 0.0;
        for i in (1..len).rev() {
            let blk = at!(i);
            let reachable = next_entry_v2 + 2.0 * blk.accel_mm_s2 * blk.distance_mm;
            blk.entry_v2 = blk.max_entry_v2.min(reachable);
            next_entry_v2 = blk.entry_v2;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn block(d: f64, v: f64, max_entry: f64) -> QueuedBlock {
        QueuedBlock {
            line: 1,
            start_mm: [0.0; 4],
            end_mm: [d, 0.0, 0.0, 0.0],
            unit: [1.0, 0.0, 0.0, 0.0],
            distance_mm: d,
            kind: MoveKind::Travel,
            clamped: false,
            offset_mm: [0.0; 4],
            nominal_mm_s: v,
            accel_mm_s2: 100.0,
            max_entry_v2: max_entry * max_entry,
            entry_v2: 0.0,
        }
    }

    #[test]
    fn straight_line_of_blocks_speeds_up_and_stops() {
        let mut p: Planner<4> = Planner::new();
        let mut out = Vec::new();
        for _ in 0..10 {
            if let Some(r) = p.push(block(1.0, 100.0, 100.0)) {
                out.push(r);
            }
        }
        while let Some(r) = p.pop_flush() {
            out.push(r);
        }
        assert_eq!(out.len(), 10);
        assert_eq!(out[0].entry_mm_s, 0.0);
        assert_eq!(out[9].exit_mm_s, 0.0);
        for w in out.windows(2) {
            assert_eq!(w[0].exit_mm_s, w[1].entry_mm_s);
        }
        // Accelerating from rest at 100 mm/s² over 1 mm blocks: v² = 2·100·k after k blocks.
        assert!((out[1].entry_mm_s - 200f64.sqrt()).abs() < 1e-9);
        // And the last block's entry lets it stop within 1 mm.
        assert!(out[9].entry_mm_s <= 200f64.sqrt() + 1e-9);
    }
}

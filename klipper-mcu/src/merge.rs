//! Time-ordered merge of the steps of all steppers, in bounded memory.
//!
//! The stream holds each stepper's steps in time order, but steppers interleave by *request
//! clock*, not by step time: one `queue_step` may cover a second of steps while the next
//! message, for another stepper, starts earlier. Klipper's serial queue keeps the stream
//! ordered by request clock to within `CLOCK_DIFF_MAX` (3·2²⁸ ticks), so once the largest
//! request clock seen is `running`, every message still to come has request clock
//! ≥ `running − CLOCK_DIFF_MAX`, and its steps are no earlier than that. A stepper's later
//! steps also come after its current clock (the last step queued). So no step still to come
//! is earlier than
//!
//! ```text
//!   threshold = min over steppers s of max(running − CLOCK_DIFF_MAX, clock_s)
//! ```
//!
//! and every buffered step with clock < threshold is final. The merge keeps, per stepper, a
//! queue of decoded [`StepRun`]s (compressed, not expanded), emits the earliest step
//! (ties by stepper rank: x, y, z, extruder, …) while it is below the threshold, and reads
//! more of the stream otherwise. Memory is bounded by the messages of one `CLOCK_DIFF_MAX`
//! window (16 s at 50 MHz), independent of the stream length. Should a stream break the
//! ordering bound, the first step that arrives behind an emitted one is reported as
//! [`DecodeErrorKind::OutOfOrder`], never emitted out of order.
//!
//! Emission runs in bursts: after choosing the lane with the earliest step, the merge
//! computes the earliest competing (clock, rank) once and emits from that lane without
//! rescanning until it reaches it.

use std::collections::VecDeque;
use std::io::BufRead;

use crate::clock::CLOCK_DIFF_MAX;
use crate::error::{DecodeError, DecodeErrorKind};
use crate::step_decoder::StepDecoder;
use crate::step_run::{StepEvent, StepRun, StepRunIter};

#[derive(Debug)]
struct Lane {
    rank: u32,
    cursor: StepRunIter,
    /// Clock of the cursor's next step; `u64::MAX` when the lane is empty.
    next_clock: u64,
    queue: VecDeque<StepRun>,
}

impl Lane {
    fn refill(&mut self) {
        loop {
            if let Some(c) = self.cursor.peek_clock() {
                self.next_clock = c;
                return;
            }
            match self.queue.pop_front() {
                Some(run) => self.cursor = run.steps(),
                None => {
                    self.next_clock = u64::MAX;
                    return;
                }
            }
        }
    }
}

/// Buffering figures of a merge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MergeStats {
    /// Step runs buffered right now.
    pub buffered_runs: usize,
    /// Most step runs ever buffered at once (the memory bound in practice).
    pub max_buffered_runs: usize,
}

/// All steps of a stream in time order (ties by stepper rank), as an iterator of
/// `Result<StepEvent, DecodeError>`; it stops after the first error.
#[derive(Debug)]
pub struct TimeOrderedSteps<'d, R> {
    decoder: StepDecoder<'d, R>,
    lanes: Vec<Lane>,
    /// Lane index by oid.
    lane_of: Vec<Option<usize>>,
    threshold: u64,
    eof: bool,
    done: bool,
    last: (u64, u32),
    burst: Option<(usize, u64, u32)>,
    stats: MergeStats,
}

impl<'d, R: BufRead> TimeOrderedSteps<'d, R> {
    pub fn new(decoder: StepDecoder<'d, R>) -> Self {
        TimeOrderedSteps {
            decoder,
            lanes: Vec::new(),
            lane_of: Vec::new(),
            threshold: 0,
            eof: false,
            done: false,
            last: (0, 0),
            burst: None,
            stats: MergeStats::default(),
        }
    }

    /// The underlying decoder (stepper names, totals, counters).
    pub fn decoder(&self) -> &StepDecoder<'d, R> {
        &self.decoder
    }

    pub fn into_decoder(self) -> StepDecoder<'d, R> {
        self.decoder
    }

    /// Klipper's name of stepper `oid`, if the printer.cfg gave one.
    pub fn stepper_name(&self, oid: u8) -> Option<&str> {
        self.decoder.stepper(oid)?.name()
    }

    pub fn stats(&self) -> MergeStats {
        self.stats
    }

    /// Reads one more run; `Ok(false)` at the end of the stream.
    fn pull(&mut self) -> Result<bool, DecodeError> {
        self.burst = None;
        let Some(run) = self.decoder.next_run()? else {
            self.eof = true;
            self.threshold = u64::MAX;
            return Ok(false);
        };
        let oid = run.oid;
        let slot = usize::from(oid);
        if self.lane_of.len() <= slot {
            self.lane_of.resize(slot + 1, None);
        }
        let lane = match self.lane_of[slot] {
            Some(l) => l,
            None => {
                let rank = self.decoder.stepper(oid).map_or(u32::MAX, |s| s.rank());
                self.lanes.push(Lane {
                    rank,
                    cursor: StepRun { count: 0, ..run }.steps(),
                    next_clock: u64::MAX,
                    queue: VecDeque::new(),
                });
                self.lane_of[slot] = Some(self.lanes.len() - 1);
                self.lanes.len() - 1
            }
        };
        let l = &mut self.lanes[lane];
        if (run.first_clock(), l.rank) < self.last {
            return Err(DecodeError::new(
                self.decoder.block_offset(),
                DecodeErrorKind::OutOfOrder { oid, clock: run.first_clock(), emitted: self.last.0 },
            ));
        }
        l.queue.push_back(run);
        if l.next_clock == u64::MAX {
            l.refill();
        }
        self.stats.buffered_runs += 1;
        self.stats.max_buffered_runs = self.stats.max_buffered_runs.max(self.stats.buffered_runs);
        let floor = self.decoder.running_clock().saturating_sub(CLOCK_DIFF_MAX);
        self.threshold = self.decoder.steppers().map(|s| s.clock().max(floor)).min().unwrap_or(floor);
        Ok(true)
    }

    /// Chooses the lane with the earliest (clock, rank) and the limit up to which it may
    /// emit without rescanning.
    fn start_burst(&mut self) -> Option<(usize, u64, u32)> {
        let mut best: Option<usize> = None;
        for (i, l) in self.lanes.iter().enumerate() {
            if l.next_clock != u64::MAX
                && best.map_or(true, |b| (l.next_clock, l.rank) < (self.lanes[b].next_clock, self.lanes[b].rank))
            {
                best = Some(i);
            }
        }
        let b = best?;
        let mut limit = (self.threshold, 0u32);
        for (i, l) in self.lanes.iter().enumerate() {
            if i != b && l.next_clock != u64::MAX && (l.next_clock, l.rank) < limit {
                limit = (l.next_clock, l.rank);
            }
        }
        Some((b, limit.0, limit.1))
    }
}

impl<R: BufRead> Iterator for TimeOrderedSteps<'_, R> {
    type Item = Result<StepEvent, DecodeError>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some((b, limit_clock, limit_rank)) = self.burst {
                let l = &mut self.lanes[b];
                if l.next_clock != u64::MAX && (l.next_clock, l.rank) < (limit_clock, limit_rank) {
                    let ev = l.cursor.next().expect("lane has a next step");
                    if l.cursor.remaining() == 0 {
                        self.stats.buffered_runs -= 1;
                        l.refill();
                    } else {
                        l.next_clock = l.cursor.peek_clock().unwrap_or(u64::MAX);
                    }
                    self.last = (ev.clock, l.rank);
                    return Some(Ok(ev));
                }
                self.burst = None;
            }
            if self.done {
                return None;
            }
            match self.start_burst() {
                Some(burst) if self.eof || self.lanes[burst.0].next_clock < self.threshold => {
                    self.burst = Some(burst);
                }
                _ if self.eof => {
                    self.done = true;
                    return None;
                }
                _ => {
                    if let Err(e) = self.pull() {
                        self.done = true;
                        self.eof = true;
                        self.lanes.clear();
                        return Some(Err(e));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_stream::{Stream, TINY_DICT};
    use crate::{Dictionary, StepperMap};

    fn merged(bytes: &[u8]) -> Vec<(u8, u64)> {
        let dict = Dictionary::from_bytes(TINY_DICT.as_bytes()).unwrap();
        let d = StepDecoder::new(bytes, &dict, StepperMap::default()).unwrap();
        TimeOrderedSteps::new(d).map(|e| e.map(|e| (e.oid, e.clock)).unwrap()).collect()
    }

    #[test]
    fn interleaved_steppers_come_out_in_time_order_with_ties_by_rank() {
        let mut s = Stream::default();
        s.config(0, 0).config(1, 3);
        // oid 0: a long run first (100, 200, …, 1000); oid 1 later in the stream but earlier
        // in time, with a tie at 500.
        s.queue_step(0, 100, 10, 0).queue_step(1, 50, 2, 400).queue_step(1, 300, 1, 0);
        let got = merged(&s.finish());
        let mut want: Vec<(u8, u64)> = (1..=10).map(|k| (0, 100 * k)).collect();
        want.extend([(1, 50), (1, 500), (1, 800)]);
        want.sort_by_key(|&(oid, c)| (c, oid));
        assert_eq!(got, want);
    }

    #[test]
    fn a_step_behind_the_emitted_ones_is_an_error() {
        let mut s = Stream::default();
        s.config(0, 0).config(1, 3);
        // oid 0 runs 20 s ahead (beyond CLOCK_DIFF_MAX), then oid 1 sends a step at clock 10.
        s.queue_step(0, 1_000_000_000, 1, 0).queue_step(0, 1_000_000_000, 1, 0);
        s.queue_step(0, 100, 1, 0).queue_step(1, 10, 1, 0);
        let dict = Dictionary::from_bytes(TINY_DICT.as_bytes()).unwrap();
        let bytes = s.finish();
        let d = StepDecoder::new(&bytes[..], &dict, StepperMap::default()).unwrap();
        let out: Vec<_> = TimeOrderedSteps::new(d).collect();
        let err = out.last().unwrap().as_ref().unwrap_err();
        assert!(matches!(err.kind, DecodeErrorKind::OutOfOrder { oid: 1, clock: 10, .. }), "{err}");
    }
}

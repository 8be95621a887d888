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

/// Lanes are compared by one `u64` key, `clock << 16 | rank16`, so that choosing the
/// earliest step is a branch-free minimum; clocks must stay below 2⁴⁸ (65 days at 50 MHz).
const KEY_SHIFT: u32 = 16;
const MAX_KEY_CLOCK: u64 = 1 << (64 - KEY_SHIFT);

/// The 16-bit tie rank: named steppers by their rank, unnamed ones after them by oid.
fn rank16(rank: u32, oid: u8) -> u64 {
    if rank < 0xFF00 {
        u64::from(rank)
    } else {
        0xFF00 | u64::from(oid)
    }
}

#[derive(Debug)]
struct Lane {
    rank16: u64,
    cursor: StepRunIter,
    queue: VecDeque<StepRun>,
}

impl Lane {
    /// The key of the lane's next step, taking the next run when the current one is done;
    /// `u64::MAX` when the lane is empty.
    fn refill(&mut self) -> u64 {
        loop {
            if let Some(c) = self.cursor.peek_clock() {
                return (c << KEY_SHIFT) | self.rank16;
            }
            match self.queue.pop_front() {
                Some(run) => self.cursor = run.steps(),
                None => return u64::MAX,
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
    /// Key of each lane's next step (`u64::MAX`: empty), parallel to `lanes`.
    keys: Vec<u64>,
    /// Lane index by oid.
    lane_of: Vec<Option<usize>>,
    /// Keys below this are final (`threshold << 16`; `u64::MAX` at the end of the stream).
    threshold_key: u64,
    eof: bool,
    done: bool,
    last_key: u64,
    /// The lane being emitted from and the key it may emit up to (exclusive).
    burst: Option<(usize, u64)>,
    stats: MergeStats,
}

impl<'d, R: BufRead> TimeOrderedSteps<'d, R> {
    pub fn new(decoder: StepDecoder<'d, R>) -> Self {
        TimeOrderedSteps {
            decoder,
            lanes: Vec::new(),
            keys: Vec::new(),
            lane_of: Vec::new(),
            threshold_key: 0,
            eof: false,
            done: false,
            last_key: 0,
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
            self.threshold_key = u64::MAX;
            return Ok(false);
        };
        let oid = run.oid;
        let offset = self.decoder.block_offset();
        if run.last_clock() >= MAX_KEY_CLOCK {
            return Err(DecodeError::new(
                offset,
                DecodeErrorKind::ClockTooLarge {
                    oid,
                    clock: run.last_clock(),
                },
            ));
        }
        let slot = usize::from(oid);
        if self.lane_of.len() <= slot {
            self.lane_of.resize(slot + 1, None);
        }
        let lane = match self.lane_of[slot] {
            Some(l) => l,
            None => {
                let rank = self.decoder.stepper(oid).map_or(u32::MAX, |s| s.rank());
                self.lanes.push(Lane {
                    rank16: rank16(rank, oid),
                    cursor: StepRun { count: 0, ..run }.steps(),
                    queue: VecDeque::new(),
                });
                self.keys.push(u64::MAX);
                self.lane_of[slot] = Some(self.lanes.len() - 1);
                self.lanes.len() - 1
            }
        };
        let l = &mut self.lanes[lane];
        let first_key = (run.first_clock() << KEY_SHIFT) | l.rank16;
        if first_key < self.last_key {
            return Err(DecodeError::new(
                offset,
                DecodeErrorKind::OutOfOrder {
                    oid,
                    clock: run.first_clock(),
                    emitted: self.last_key >> KEY_SHIFT,
                },
            ));
        }
        l.queue.push_back(run);
        if self.keys[lane] == u64::MAX {
            self.keys[lane] = l.refill();
        }
        self.stats.buffered_runs += 1;
        self.stats.max_buffered_runs = self.stats.max_buffered_runs.max(self.stats.buffered_runs);
        let floor = self.decoder.running_clock().saturating_sub(CLOCK_DIFF_MAX);
        let threshold = self
            .decoder
            .steppers()
            .map(|s| s.clock().max(floor))
            .min()
            .unwrap_or(floor);
        self.threshold_key = threshold.min(MAX_KEY_CLOCK - 1) << KEY_SHIFT;
        Ok(true)
    }
}

impl<R: BufRead> TimeOrderedSteps<'_, R> {
    /// Sets up the next burst, reading more of the stream as needed; `Ok(false)` when every
    /// step has been emitted.
    fn select(&mut self) -> Result<bool, DecodeError> {
        loop {
            if self.done {
                return Ok(false);
            }
            // Earliest and second-earliest key, branch-free selects.
            let (mut best, mut best_lane, mut second) = (u64::MAX, 0, u64::MAX);
            for (i, &k) in self.keys.iter().enumerate() {
                let lt = k < best;
                second = if lt { best } else { second.min(k) };
                best_lane = if lt { i } else { best_lane };
                best = if lt { k } else { best };
            }
            if best < self.threshold_key {
                self.burst = Some((best_lane, second.min(self.threshold_key)));
                return Ok(true);
            } else if self.eof {
                self.done = true;
                return Ok(false);
            } else if let Err(e) = self.pull() {
                self.done = true;
                self.eof = true;
                self.lanes.clear();
                self.keys.clear();
                return Err(e);
            }
        }
    }

    /// Calls `f` for every remaining step in time order: the same sequence as the iterator,
    /// with each burst of one stepper emitted in a tight loop (faster than `next`).
    pub fn try_for_each_step(&mut self, mut f: impl FnMut(StepEvent)) -> Result<(), DecodeError> {
        loop {
            if let Some((b, limit)) = self.burst.take() {
                let l = &mut self.lanes[b];
                let mut key = self.keys[b];
                let mut last = self.last_key;
                while key < limit {
                    let Some(ev) = l.cursor.next() else { break };
                    f(ev);
                    last = key;
                    key = if l.cursor.remaining() == 0 {
                        self.stats.buffered_runs -= 1;
                        l.refill()
                    } else {
                        (l.cursor.peek_clock().unwrap_or(0) << KEY_SHIFT) | l.rank16
                    };
                }
                self.keys[b] = key;
                self.last_key = last;
            }
            if !self.select()? {
                return Ok(());
            }
        }
    }
}

impl<R: BufRead> Iterator for TimeOrderedSteps<'_, R> {
    type Item = Result<StepEvent, DecodeError>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some((b, limit)) = self.burst {
                let key = self.keys[b];
                if key < limit {
                    let l = &mut self.lanes[b];
                    let ev = l.cursor.next()?;
                    self.keys[b] = if l.cursor.remaining() == 0 {
                        self.stats.buffered_runs -= 1;
                        l.refill()
                    } else {
                        (l.cursor.peek_clock().unwrap_or(0) << KEY_SHIFT) | l.rank16
                    };
                    self.last_key = key;
                    return Some(Ok(ev));
                }
                self.burst = None;
            }
            match self.select() {
                Ok(true) => {}
                Ok(false) => return None,
                Err(e) => return Some(Err(e)),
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
        TimeOrderedSteps::new(d)
            .map(|e| e.map(|e| (e.oid, e.clock)).unwrap())
            .collect()
    }

    #[test]
    fn interleaved_steppers_come_out_in_time_order_with_ties_by_rank() {
        let mut s = Stream::default();
        s.config(0, 0).config(1, 3);
        // oid 0: a long run first (100, 200, …, 1000); oid 1 later in the stream but earlier
        // in time, with a tie at 500.
        s.queue_step(0, 100, 10, 0)
            .queue_step(1, 50, 2, 400)
            .queue_step(1, 300, 1, 0);
        let got = merged(&s.finish());
        let mut want: Vec<(u8, u64)> = (1..=10).map(|k| (0, 100 * k)).collect();
        want.extend([(1, 50), (1, 500), (1, 800)]);
        want.sort_by_key(|&(oid, c)| (c, oid));
        assert_eq!(got, want);
    }

    #[test]
    fn for_each_gives_the_iterator_sequence() {
        let mut s = Stream::default();
        s.config(0, 0).config(1, 3).config(2, 6);
        for k in 0..50 {
            s.queue_step(k % 3, 37 + 13 * k, 1 + k % 7, k % 5 - 2);
        }
        let bytes = s.finish();
        let dict = Dictionary::from_bytes(TINY_DICT.as_bytes()).unwrap();
        let d = StepDecoder::new(&bytes[..], &dict, StepperMap::default()).unwrap();
        let mut got = Vec::new();
        TimeOrderedSteps::new(d)
            .try_for_each_step(|e| got.push((e.oid, e.clock)))
            .unwrap();
        assert_eq!(got, merged(&bytes));
        assert!(got.windows(2).all(|w| (w[0].1, w[0].0) < (w[1].1, w[1].0)));
    }

    #[test]
    fn a_step_behind_the_emitted_ones_is_an_error() {
        let mut s = Stream::default();
        s.config(0, 0).config(1, 3);
        // oid 0 runs 20 s ahead (beyond CLOCK_DIFF_MAX), then oid 1 sends a step at clock 10.
        s.queue_step(0, 1_000_000_000, 1, 0)
            .queue_step(0, 1_000_000_000, 1, 0);
        s.queue_step(0, 100, 1, 0).queue_step(1, 10, 1, 0);
        let dict = Dictionary::from_bytes(TINY_DICT.as_bytes()).unwrap();
        let bytes = s.finish();
        let d = StepDecoder::new(&bytes[..], &dict, StepperMap::default()).unwrap();
        let out: Vec<_> = TimeOrderedSteps::new(d).collect();
        let err = out.last().unwrap().as_ref().unwrap_err();
        assert!(
            matches!(
                err.kind,
                DecodeErrorKind::OutOfOrder {
                    oid: 1,
                    clock: 10,
                    ..
                }
            ),
            "{err}"
        );
    }
}

//! The timed motion queue (Klipper's `trapq.c`): every phase of every planned move as a
//! segment of constant acceleration on an absolute print-time axis, contiguous in time.
//!
//! Each segment moves the toolhead (X, Y, Z and the extruder E) along `axes_r` by
//! `d(σ) = start_v·σ + ½·accel·σ²` for σ in [0, duration]. Gaps between moves (dwells, the
//! wait before the first move) are filled with holding segments, so the position at any time
//! since the queue was reset is found in exactly one segment, and after the last segment the
//! toolhead holds its end position. Segments are numbered by an absolute counter; the step
//! generators keep the numbers they still need and the queue frees the ones before.
//!
//! Capacity: `N` segments. The caller frees (after generating steps) before pushing; a push
//! into a full queue drops the oldest segment and counts an overflow.

/// One phase of a move (or a hold).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub start_s: f64,
    pub duration_s: f64,
    pub start_mm: [f64; 4],
    pub axes_r: [f64; 4],
    pub start_v_mm_s: f64,
    /// Signed: positive while accelerating, negative while decelerating, mm/s².
    pub accel_mm_s2: f64,
    /// G-code line of the move (0 for a hold).
    pub line: u32,
}

impl Segment {
    /// A segment that keeps the toolhead at `position_mm` from `start_s` for `duration_s`.
    pub fn hold(start_s: f64, duration_s: f64, position_mm: [f64; 4]) -> Segment {
        Segment {
            start_s,
            duration_s,
            start_mm: position_mm,
            axes_r: [0.0; 4],
            start_v_mm_s: 0.0,
            accel_mm_s2: 0.0,
            line: 0,
        }
    }

    #[inline(always)]
    pub fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }

    /// Distance along the segment σ seconds after its start, mm.
    #[inline(always)]
    pub fn distance_mm(&self, sigma_s: f64) -> f64 {
        (self.start_v_mm_s + 0.5 * self.accel_mm_s2 * sigma_s) * sigma_s
    }

    /// Position at the end, mm.
    pub fn end_mm(&self) -> [f64; 4] {
        let d = self.distance_mm(self.duration_s);
        let mut p = self.start_mm;
        for (pi, r) in p.iter_mut().zip(self.axes_r) {
            *pi += r * d;
        }
        p
    }
}

/// Start of the holding segment a reset queue begins with, s (long before any move).
const EARLY_S: f64 = -1.0e6;

/// A ring of `N` segments.
#[derive(Debug)]
pub struct Trapq<const N: usize> {
    segments: [Segment; N],
    /// Absolute number of the oldest kept segment.
    first: u64,
    /// Absolute number of the next segment to be pushed.
    next: u64,
    pub overflows: u64,
}

impl<const N: usize> Trapq<N> {
    /// A queue holding the toolhead at `position_mm` until time `at_s`.
    pub fn new(position_mm: [f64; 4], at_s: f64) -> Self {
        let hold = Segment::hold(EARLY_S, at_s - EARLY_S, position_mm);
        let mut q = Trapq {
            segments: [hold; N],
            first: 0,
            next: 0,
            overflows: 0,
        };
        q.reset(position_mm, at_s);
        q
    }

    /// Forget every segment; the toolhead holds `position_mm` until `at_s` and after.
    pub fn reset(&mut self, position_mm: [f64; 4], at_s: f64) {
        let base = self.next;
        self.first = base;
        self.next = base;
        self.push_raw(Segment::hold(EARLY_S, at_s - EARLY_S, position_mm));
    }

    fn push_raw(&mut self, s: Segment) {
        if self.next - self.first == N as u64 {
            self.first += 1;
            self.overflows += 1;
        }
        self.segments[(self.next % N as u64) as usize] = s;
        self.next += 1;
    }

    /// Whether a push now would need room.
    pub fn is_full(&self) -> bool {
        self.next - self.first >= N as u64 - 1
    }

    /// Append a segment; a gap since the last one is filled by a hold.
    pub fn push(&mut self, s: Segment) {
        if s.duration_s <= 0.0 {
            return;
        }
        let last = self.last();
        let last_end = last.end_s();
        if s.start_s > last_end {
            self.push_raw(Segment::hold(last_end, s.start_s - last_end, last.end_mm()));
        }
        self.push_raw(s);
    }

    /// Number of the last segment.
    #[inline(always)]
    pub fn last_index(&self) -> u64 {
        self.next - 1
    }

    /// Number of the oldest kept segment.
    #[inline(always)]
    pub fn first_index(&self) -> u64 {
        self.first
    }

    pub fn last(&self) -> &Segment {
        self.get(self.next - 1)
    }

    /// Segment number `index` (must be kept).
    #[inline(always)]
    pub fn get(&self, index: u64) -> &Segment {
        &self.segments[(index % N as u64) as usize]
    }

    /// Free every segment before number `index`.
    pub fn free_before(&mut self, index: u64) {
        self.first = self.first.max(index.min(self.next - 1));
    }
}

//! Pacing: run simulated time F times as fast as the wall clock, and account for lateness.
//!
//! Pacing only decides *when* a sample is computed, never *what* it is: the plant's inputs come
//! from firmware ticks, so a paced run gives the same output, bit for bit, as a free one.

use std::time::{Duration, Instant};

/// A sample is late when it is computed more than this after its due wall-clock instant.
const LATE_THRESHOLD: Duration = Duration::from_millis(2);

/// Lateness statistics of a paced run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PacingStats {
    /// Samples computed later than their due instant (by more than 2 ms).
    pub late_samples: u64,
    /// Worst lateness seen, s.
    pub worst_lateness_s: f64,
}

/// Holds simulated time to `pace` × wall time.
#[derive(Debug)]
pub struct Pacer {
    pace: Option<f64>,
    start: Instant,
    stats: PacingStats,
}

impl Pacer {
    /// `pace = None` runs as fast as possible; `Some(1.0)` is real time.
    pub fn new(pace: Option<f64>) -> Self {
        Self {
            pace,
            start: Instant::now(),
            stats: PacingStats::default(),
        }
    }

    /// Wait until simulated instant `t_s` is due, then record whether it came late.
    pub fn wait_for(&mut self, t_s: f64) {
        let Some(pace) = self.pace else { return };
        let due = self.start + Duration::from_secs_f64((t_s / pace).max(0.0));
        let now = Instant::now();
        if now < due {
            std::thread::sleep(due - now);
        } else {
            let late = now - due;
            if late > LATE_THRESHOLD {
                self.stats.late_samples += 1;
            }
            self.stats.worst_lateness_s = self.stats.worst_lateness_s.max(late.as_secs_f64());
        }
    }

    pub fn stats(&self) -> PacingStats {
        self.stats
    }
}

//! The worst places of a run: the top K source lines by head contour error.
//!
//! One entry per G-code line (the worst sample on it), so that one bad corner does not fill the
//! whole list. Insertion is O(K) per sample with K fixed, memory is K entries.

use serde::Serialize;

use super::point::Point;
use super::stages::{Budget, Stages};

/// One place where the head strayed furthest from the commanded path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstPlace {
    /// 1-based G-code source line of the move being executed.
    pub line: u32,
    pub layer: u32,
    pub feature: String,
    /// Simulated time of the worst sample on this line, s.
    pub t_s: f64,
    /// Z at the end of the executing move, mm.
    pub z_mm: f64,
    /// Head position, mm.
    pub head: Point,
    /// Nearest commanded point to the head, mm.
    pub commanded: Point,
    /// |head contour error|, mm (the ranking key).
    pub head_abs_mm: f64,
    /// Signed contour error of each stage at that sample, mm (left positive).
    pub contour_error_mm: Stages<f64>,
    /// Across-path component of each budget term at that sample, mm; the four add up to
    /// `contour_error_mm.head`.
    pub budget_normal_mm: Budget<f64>,
    /// Head's lag behind the planned position along the path, mm, and as time, ms.
    pub along_path_lag_mm: f64,
    pub along_path_lag_ms: Option<f64>,
    /// Planned speed, mm/s.
    pub speed_mm_s: f64,
}

/// Keeps the K worst lines seen so far.
#[derive(Debug, Clone)]
pub struct WorstPlaces {
    capacity: usize,
    entries: Vec<WorstPlace>,
}

impl WorstPlaces {
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity,
            entries: Vec::with_capacity(capacity),
        }
    }

    /// Smallest key that would enter the list now (0 until it is full).
    pub fn threshold_mm(&self) -> f64 {
        if self.entries.len() < self.capacity {
            0.0
        } else {
            self.entries
                .iter()
                .map(|e| e.head_abs_mm)
                .fold(f64::INFINITY, f64::min)
        }
    }

    /// Offers a candidate; `make` builds the entry only if it enters the list.
    pub fn offer(&mut self, line: u32, head_abs_mm: f64, make: impl FnOnce() -> WorstPlace) {
        if self.capacity == 0 || !head_abs_mm.is_finite() {
            return;
        }
        if let Some(e) = self.entries.iter_mut().find(|e| e.line == line) {
            if head_abs_mm > e.head_abs_mm {
                *e = make();
            }
            return;
        }
        if self.entries.len() < self.capacity {
            self.entries.push(make());
            return;
        }
        let (pos, min) = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| (i, e.head_abs_mm))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        if head_abs_mm > min {
            self.entries[pos] = make();
        }
    }

    /// The entries, worst first.
    pub fn into_sorted(mut self) -> Vec<WorstPlace> {
        self.entries
            .sort_by(|a, b| b.head_abs_mm.total_cmp(&a.head_abs_mm));
        self.entries
    }
}

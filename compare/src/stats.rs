//! Streaming statistics of one quantity (max, RMS, p95, p99, signed range) in flat memory.

use serde::Serialize;

use super::histogram::LogHistogram;

/// Histogram bins per octave of the whole-file groups (0.54 % relative on quantiles).
pub const FINE_BINS_PER_OCTAVE: u32 = 64;
/// Resolution per feature type (2.2 %).
pub const FEATURE_BINS_PER_OCTAVE: u32 = 16;
/// Resolution per layer (4.4 %), coarse because a print has hundreds of layers.
pub const LAYER_BINS_PER_OCTAVE: u32 = 8;

/// Accumulates one signed quantity; `max`, `p95`, `p99` are of its magnitude.
#[derive(Debug, Clone, PartialEq)]
pub struct Accumulator {
    count: u64,
    sum: f64,
    sum_sq: f64,
    min_signed: f64,
    max_signed: f64,
    max_abs: f64,
    histogram: LogHistogram,
}

/// Summary of an [`Accumulator`]; every value is `null` (None) when `count` is 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Metrics {
    /// Number of samples.
    pub count: u64,
    /// Largest magnitude, mm (exact).
    pub max: Option<f64>,
    /// Root mean square, mm (exact).
    pub rms: Option<f64>,
    /// 95th percentile of the magnitude, mm (to the histogram's resolution).
    pub p95: Option<f64>,
    /// 99th percentile of the magnitude, mm (to the histogram's resolution).
    pub p99: Option<f64>,
    /// Signed mean, mm (for contour errors: positive = left of travel on average).
    pub mean: Option<f64>,
    /// Most negative signed value, mm.
    pub min_signed: Option<f64>,
    /// Most positive signed value, mm.
    pub max_signed: Option<f64>,
}

impl Accumulator {
    pub fn new(bins_per_octave: u32) -> Self {
        Self {
            count: 0,
            sum: 0.0,
            sum_sq: 0.0,
            min_signed: f64::INFINITY,
            max_signed: f64::NEG_INFINITY,
            max_abs: 0.0,
            histogram: LogHistogram::new(bins_per_octave),
        }
    }

    pub fn add(&mut self, value: f64) {
        if !value.is_finite() {
            return;
        }
        self.count += 1;
        self.sum += value;
        self.sum_sq += value * value;
        self.min_signed = self.min_signed.min(value);
        self.max_signed = self.max_signed.max(value);
        self.max_abs = self.max_abs.max(value.abs());
        self.histogram.add(value);
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// Adds everything `other` accumulated (same resolution).
    pub fn merge(&mut self, other: &Accumulator) {
        self.count += other.count;
        self.sum += other.sum;
        self.sum_sq += other.sum_sq;
        self.min_signed = self.min_signed.min(other.min_signed);
        self.max_signed = self.max_signed.max(other.max_signed);
        self.max_abs = self.max_abs.max(other.max_abs);
        self.histogram.merge(&other.histogram);
    }

    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }

    /// Relative resolution of the quantiles.
    pub fn quantile_resolution(&self) -> f64 {
        self.histogram.relative_resolution()
    }

    pub fn metrics(&self) -> Metrics {
        if self.count == 0 {
            return Metrics {
                count: 0,
                max: None,
                rms: None,
                p95: None,
                p99: None,
                mean: None,
                min_signed: None,
                max_signed: None,
            };
        }
        let n = self.count as f64;
        Metrics {
            count: self.count,
            max: Some(self.max_abs),
            rms: Some((self.sum_sq / n).sqrt()),
            p95: self.histogram.quantile(0.95),
            p99: self.histogram.quantile(0.99),
            mean: Some(self.sum / n),
            min_signed: Some(self.min_signed),
            max_signed: Some(self.max_signed),
        }
    }
}

//! Fixed-size log-binned histogram of non-negative values, for streaming quantiles.
//!
//! Bins are geometric: `bins_per_decade` bins per factor of ten between [`MIN_MM`] and
//! [`MAX_MM`], plus one bin below (values down to 0) and one above. A quantile is reported as
//! the geometric centre of the bin holding its rank, clamped to the observed min and max, so
//! its relative error is at most `10^(1/(2·bins_per_decade)) − 1` (0.58 % at 200 bins per
//! decade) for values inside the range; values below [`MIN_MM`] read as at most [`MIN_MM`].

/// Smallest value resolved, mm (1 nm).
pub const MIN_MM: f64 = 1e-6;
/// Largest value resolved, mm (1 m); larger values land in the overflow bin.
pub const MAX_MM: f64 = 1e3;
const DECADES: f64 = 9.0;

/// Counts of values in geometric bins; memory fixed at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHistogram {
    bins_per_decade: u32,
    /// `counts[0]`: below MIN_MM; `counts[last]`: at or above MAX_MM.
    counts: Vec<u64>,
    total: u64,
    min: f64,
    max: f64,
}

impl LogHistogram {
    pub fn new(bins_per_decade: u32) -> Self {
        let bins_per_decade = bins_per_decade.max(1);
        let inner = (DECADES * f64::from(bins_per_decade)).round() as usize;
        Self {
            bins_per_decade,
            counts: vec![0; inner + 2],
            total: 0,
            min: f64::INFINITY,
            max: 0.0,
        }
    }

    /// Worst-case relative error of a quantile inside the resolved range.
    pub fn relative_resolution(&self) -> f64 {
        10f64.powf(0.5 / f64::from(self.bins_per_decade)) - 1.0
    }

    pub fn bins_per_decade(&self) -> u32 {
        self.bins_per_decade
    }

    pub fn count(&self) -> u64 {
        self.total
    }

    /// Adds one value; negative values count by magnitude, NaN is ignored.
    pub fn add(&mut self, value: f64) {
        if value.is_nan() {
            return;
        }
        let v = value.abs();
        let bin = self.bin_of(v);
        self.counts[bin] += 1;
        self.total += 1;
        self.min = self.min.min(v);
        self.max = self.max.max(v);
    }

    fn bin_of(&self, v: f64) -> usize {
        let last = self.counts.len() - 1;
        if v < MIN_MM {
            0
        } else if v >= MAX_MM {
            last
        } else {
            let k = ((v / MIN_MM).log10() * f64::from(self.bins_per_decade)).floor() as usize;
            (1 + k).min(last - 1)
        }
    }

    /// Representative value of a bin: its geometric centre (or the range ends outside it).
    fn bin_value(&self, bin: usize) -> f64 {
        let last = self.counts.len() - 1;
        if bin == 0 {
            MIN_MM
        } else if bin == last {
            self.max
        } else {
            let k = (bin - 1) as f64 + 0.5;
            MIN_MM * 10f64.powf(k / f64::from(self.bins_per_decade))
        }
    }

    /// Nearest-rank quantile `q` in [0, 1]: the smallest value with at least `q·n` values at or
    /// below it, to the bin resolution; `None` when empty.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.total == 0 {
            return None;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (bin, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return Some(self.bin_value(bin).clamp(self.min, self.max));
            }
        }
        Some(self.max)
    }
}

//! Fixed-size log-binned histogram of non-negative values, for streaming quantiles.
//!
//! Bins are geometric with `bins_per_octave` bins per factor of two between [`MIN_MM`] (2⁻²⁰ mm,
//! about 1 nm) and [`MAX_MM`] (2¹⁰ mm), plus one bin below (values down to 0) and one above. A
//! value's bin comes from its binary exponent and a table lookup on its mantissa (no logarithm
//! per value), corrected against the exact bin edges, so binning is exact. A quantile is reported
//! as the geometric centre of the bin holding its rank, clamped to the observed min and max:
//! its relative error is at most `2^(1/(2·bins_per_octave)) − 1` (0.54 % at 64 bins per octave)
//! for values inside the range; values below [`MIN_MM`] read as at most [`MIN_MM`].

/// Smallest value resolved, mm (2⁻²⁰ mm ≈ 0.95 nm).
pub const MIN_MM: f64 = 1.0 / 1_048_576.0;
/// Largest value resolved, mm (2¹⁰ mm); larger values land in the overflow bin.
pub const MAX_MM: f64 = 1024.0;
const MIN_EXPONENT: i64 = -20;
const OCTAVES: usize = 30;
/// Mantissa cells of the first-guess table (top 8 mantissa bits).
const GUESS_CELLS: usize = 256;

/// Counts of values in geometric bins; memory fixed at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHistogram {
    bins_per_octave: usize,
    /// `counts[0]`: below MIN_MM; `counts[last]`: at or above MAX_MM.
    counts: Vec<u64>,
    /// `edges[j] = 2^(j / bins_per_octave)`, j = 0..=bins_per_octave: edges within an octave.
    edges: Vec<f64>,
    /// Bin within the octave of the lowest mantissa in each of the 256 cells.
    guess: Vec<u16>,
    total: u64,
    min: f64,
    max: f64,
}

impl LogHistogram {
    /// `bins_per_octave` is clamped to 1..=256 (at most one bin edge per guess cell).
    pub fn new(bins_per_octave: u32) -> Self {
        let bpo = (bins_per_octave as usize).clamp(1, GUESS_CELLS);
        let edges: Vec<f64> = (0..=bpo)
            .map(|j| 2f64.powf(j as f64 / bpo as f64))
            .collect();
        let guess = (0..GUESS_CELLS)
            .map(|t| {
                let m = 1.0 + t as f64 / GUESS_CELLS as f64;
                let j = (m.log2() * bpo as f64).floor() as usize;
                // Guard against rounding in log2: step to the exact edge.
                let j = j.min(bpo - 1);
                let j = if m < edges[j] { j.saturating_sub(1) } else { j };
                j as u16
            })
            .collect();
        Self {
            bins_per_octave: bpo,
            counts: vec![0; OCTAVES * bpo + 2],
            edges,
            guess,
            total: 0,
            min: f64::INFINITY,
            max: 0.0,
        }
    }

    /// Worst-case relative error of a quantile inside the resolved range.
    pub fn relative_resolution(&self) -> f64 {
        2f64.powf(0.5 / self.bins_per_octave as f64) - 1.0
    }

    pub fn bins_per_octave(&self) -> usize {
        self.bins_per_octave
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

    /// Adds all values counted by `other` (same `bins_per_octave`, else nothing happens).
    pub fn merge(&mut self, other: &LogHistogram) {
        if other.bins_per_octave != self.bins_per_octave {
            return;
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.total += other.total;
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    fn bin_of(&self, v: f64) -> usize {
        let last = self.counts.len() - 1;
        if v < MIN_MM {
            return 0;
        }
        if v >= MAX_MM {
            return last;
        }
        // v = 2^e · m with m in [1, 2) (v is normal here).
        let bits = v.to_bits();
        let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
        let m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
        let cell = ((bits >> 44) & 0xff) as usize;
        let mut j = usize::from(self.guess[cell]);
        while j + 1 < self.bins_per_octave && m >= self.edges[j + 1] {
            j += 1;
        }
        let octave = (e - MIN_EXPONENT) as usize;
        1 + octave * self.bins_per_octave + j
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
            MIN_MM * 2f64.powf(k / self.bins_per_octave as f64)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The table lookup puts every value between its bin's exact edges.
    #[test]
    fn binning_is_exact() {
        for bpo in [1u32, 8, 16, 64, 256] {
            let h = LogHistogram::new(bpo);
            let mut x = 0x1234_5678_u64;
            for _ in 0..100_000 {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                let v = MIN_MM * 2f64.powf(u * OCTAVES as f64);
                let bin = h.bin_of(v);
                let k = (bin - 1) as f64;
                let lo = MIN_MM * 2f64.powf(k / f64::from(bpo));
                let hi = MIN_MM * 2f64.powf((k + 1.0) / f64::from(bpo));
                assert!(
                    lo * (1.0 - 1e-12) <= v && v < hi * (1.0 + 1e-12),
                    "{bpo} {v} {lo} {hi}"
                );
            }
            assert_eq!(h.bin_of(0.0), 0);
            assert_eq!(h.bin_of(MAX_MM), h.counts.len() - 1);
            assert_eq!(h.bin_of(MIN_MM), 1);
        }
    }
}

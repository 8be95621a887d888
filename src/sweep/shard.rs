//! `--shard i/n`: the i-th (1-based) of n interleaved shards of the case list.
//!
//! Case k belongs to shard (k mod n) + 1, so every shard gets a mix of cheap and expensive
//! cases whatever the parameter order; the shards together hold every case exactly once.

use super::SweepCase;

/// One shard of n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parse `i/n` with 1 ≤ i ≤ n.
    pub fn parse(text: &str) -> crate::Result<Self> {
        let (i, n) = text.split_once('/').ok_or_else(|| {
            crate::Error::invalid(
                "sweep",
                format!("--shard wants I/N (1-based), got '{text}'"),
            )
        })?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| crate::Error::invalid("sweep", format!("--shard '{text}': bad I")))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| crate::Error::invalid("sweep", format!("--shard '{text}': bad N")))?;
        if !(count >= 1 && (1..=count).contains(&index)) {
            return Err(crate::Error::invalid(
                "sweep",
                format!("--shard '{text}': need 1 ≤ I ≤ N"),
            ));
        };
        Ok(Shard { index, count })
    }

    /// True if case number `k` (0-based) is in this shard.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    /// Case indices of this shard of a sweep of `total` cases, in order.
    pub fn indices(&self, total: u64) -> impl Iterator<Item = u64> {
        let step = self.count as u64;
        (self.index as u64 - 1..total).step_by(step as usize)
    }

    /// Number of cases of this shard of a sweep of `total` cases.
    pub fn len(&self, total: u64) -> u64 {
        let first = self.index as u64 - 1;
        if total <= first {
            0
        } else {
            (total - first).div_ceil(self.count as u64)
        }
    }

    /// The cases of this shard, in case order.
    pub fn select(&self, cases: &[SweepCase]) -> Vec<SweepCase> {
        cases
            .iter()
            .filter(|c| self.contains(c.index))
            .cloned()
            .collect()
    }
}

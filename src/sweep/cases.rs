//! The case list of a sweep: files × each `--set` key's values × speeds, in a fixed order.

use std::path::PathBuf;

/// A swept machine parameter: a profile key (`beams.diameter_mm`) and its values as typed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Parameter {
    pub key: String,
    pub values: Vec<String>,
}

impl Parameter {
    /// Parse `key=v1,v2,...`.
    pub fn parse(text: &str) -> crate::Result<Self> {
        let (key, values) = text.split_once('=').ok_or_else(|| {
            crate::Error::invalid("sweep", format!("--set wants KEY=V1,V2,..., got '{text}'"))
        })?;
        let key = key.trim();
        if key.is_empty() {
            return Err(crate::Error::invalid(
                "sweep",
                format!("--set '{text}': empty key"),
            ));
        };
        let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
        if !(values.iter().all(|v| !v.is_empty())) {
            return Err(crate::Error::invalid(
                "sweep",
                format!("--set '{text}': empty value in the list"),
            ));
        };
        Ok(Parameter {
            key: key.to_string(),
            values,
        })
    }
}

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    pub files: Vec<PathBuf>,
    pub parameters: Vec<Parameter>,
    /// Deposition feeds, mm/s; empty = the file's own feeds.
    pub speeds_mm_s: Vec<f64>,
    pub machine: String,
    pub ideal: bool,
}

/// One case: a file, one value per swept key, and a speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCase {
    /// Position in the full (unsharded) case list, from 0.
    pub index: usize,
    pub file: PathBuf,
    /// (key, value) in the order of the `--set` options.
    pub overrides: Vec<(String, String)>,
    pub speed_mm_s: Option<f64>,
}

impl SweepCase {
    /// `key=value` strings as `stepflex run --set` takes them.
    pub fn set_args(&self) -> Vec<String> {
        self.overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }
}

/// Most cases one run (one shard) may hold: a case takes at least a tenth of a second, so a
/// million is already days of work; larger sweeps are split with `--shard`.
pub const MAX_CASES_PER_RUN: u64 = 1_000_000;

/// Number of cases of the full (unsharded) sweep, `None` if it does not fit in 64 bits.
pub fn case_count(spec: &SweepSpec) -> Option<u64> {
    let speeds = spec.speeds_mm_s.len().max(1) as u64;
    let mut n = (spec.files.len() as u64).checked_mul(speeds)?;
    for p in &spec.parameters {
        n = n.checked_mul(p.values.len() as u64)?;
    }
    Some(n)
}

/// Case number `index` of the full sweep, computed from the index alone (mixed radix: file
/// outermost, then each `--set` key in the order given, then speed innermost), so that a
/// shard of a huge sweep never expands the whole product. `index` must be below
/// [`case_count`].
pub fn case_at(spec: &SweepSpec, index: u64) -> SweepCase {
    let speeds = spec.speeds_mm_s.len().max(1) as u64;
    let mut rest = index;
    let speed_mm_s = spec.speeds_mm_s.get((rest % speeds) as usize).copied();
    rest /= speeds;
    let mut overrides = Vec::with_capacity(spec.parameters.len());
    for p in spec.parameters.iter().rev() {
        let n = p.values.len() as u64;
        overrides.push((p.key.clone(), p.values[(rest % n) as usize].clone()));
        rest /= n;
    }
    overrides.reverse();
    SweepCase {
        index: index as usize,
        file: spec.files[rest as usize].clone(),
        overrides,
        speed_mm_s,
    }
}

/// Expand the cartesian product. Order: file (outermost), then each `--set` key in the order
/// given (earlier keys vary slower), then speed (innermost). The order, and so every case
/// index, depends only on the command line.
pub fn expand(spec: &SweepSpec) -> Vec<SweepCase> {
    let n = case_count(spec).unwrap_or(0);
    (0..n).map(|k| case_at(spec, k)).collect()
}

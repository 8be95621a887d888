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

/// Expand the cartesian product. Order: file (outermost), then each `--set` key in the order
/// given (earlier keys vary slower), then speed (innermost). The order, and so every case
/// index, depends only on the command line.
pub fn expand(spec: &SweepSpec) -> Vec<SweepCase> {
    let speeds: Vec<Option<f64>> = if spec.speeds_mm_s.is_empty() {
        vec![None]
    } else {
        spec.speeds_mm_s.iter().map(|s| Some(*s)).collect()
    };
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for p in &spec.parameters {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                p.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((p.key.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    let mut out = Vec::new();
    for file in &spec.files {
        for combo in &combos {
            for speed in &speeds {
                out.push(SweepCase {
                    index: out.len(),
                    file: file.clone(),
                    overrides: combo.clone(),
                    speed_mm_s: *speed,
                });
            }
        }
    }
    out
}

//! A run summary as dotted numeric columns (`contour_error_mm.deposition.head.max`).
//!
//! Numbers become columns; strings, booleans and arrays (worst places, histograms) are left
//! out; null is left out (an empty cell in the CSV). Wall-clock quantities differ between two
//! runs of the same case and go to the timing file instead: see [`is_timing`].

use serde_json::Value;

/// Columns that depend on the wall clock, not on the case: `wall_s`, `realtime_factor`,
/// `steps_per_s` and everything under `pacing.`.
pub fn is_timing(column: &str) -> bool {
    matches!(column, "wall_s" | "realtime_factor" | "steps_per_s") || column.starts_with("pacing.")
}

/// Every numeric leaf of `value` as (dotted path, number), in document order.
pub fn numeric_leaves(value: &Value) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    walk(value, String::new(), &mut out);
    out
}

fn walk(value: &Value, prefix: String, out: &mut Vec<(String, f64)>) {
    match value {
        Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix, x));
            }
        }
        Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                walk(v, key, out);
            }
        }
        Value::Null | Value::Bool(_) | Value::String(_) | Value::Array(_) => {}
    }
}

/// A number as a CSV cell: Rust's shortest text that reads back to the same f64.
pub fn cell(x: f64) -> String {
    format!("{x}")
}

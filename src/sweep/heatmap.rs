//! Heat map of one metric over two parameter columns of a sweep table (Fig. 8 style).

use report::heatmap::HeatMap;

use super::table::{SweepTable, CASE_COLUMN};

/// Default metric of the heat map.
pub const DEFAULT_METRIC: &str = "contour_error_mm.deposition.head.max";

fn column_cells(table: &SweepTable, column: &str) -> crate::Result<Vec<String>> {
    if column == CASE_COLUMN {
        return Ok(table.rows.iter().map(|r| r.case.to_string()).collect());
    }
    if let Some(k) = table.params.iter().position(|p| p == column) {
        return Ok(table.rows.iter().map(|r| r.params[k].clone()).collect());
    }
    Err(crate::Error::invalid(
        "sweep",
        format!(
            "no parameter column '{column}' (columns: {})",
            table.params.join(", ")
        ),
    ))
}

/// Distinct values in order of first appearance (case order follows the command line).
fn distinct(cells: &[String]) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for c in cells {
        if !v.contains(c) {
            v.push(c.clone());
        }
    }
    v
}

/// Heat map of `metric` with `x` along the columns and `y` along the rows; where other
/// parameters vary too, each cell shows the maximum over them (and the title says so).
pub fn heatmap(table: &SweepTable, x: &str, y: &str, metric: &str) -> crate::Result<HeatMap> {
    if !(table.metrics.iter().any(|m| m == metric)) {
        return Err(crate::Error::invalid(
            "sweep",
            format!("no metric column '{metric}'"),
        ));
    };
    let xs = column_cells(table, x)?;
    let ys = column_cells(table, y)?;
    let (cols, rows) = (distinct(&xs), distinct(&ys));
    let mut values = vec![vec![f64::NAN; cols.len()]; rows.len()];
    let mut per_cell = vec![vec![0usize; cols.len()]; rows.len()];
    for (k, r) in table.rows.iter().enumerate() {
        let (Some(c), Some(rr)) = (
            cols.iter().position(|v| *v == xs[k]),
            rows.iter().position(|v| *v == ys[k]),
        ) else {
            continue;
        };
        if let Some(v) = r.metrics.get(metric).and_then(|s| s.parse::<f64>().ok()) {
            let cur = &mut values[rr][c];
            *cur = if cur.is_nan() { v } else { cur.max(v) };
            per_cell[rr][c] += 1;
        }
    }
    let pooled = per_cell.iter().flatten().any(|n| *n > 1);
    Ok(HeatMap {
        title: format!(
            "{metric} — {y} against {x}{}",
            if pooled {
                " — max over the other parameters"
            } else {
                ""
            }
        ),
        x_label: x.to_string(),
        y_label: y.to_string(),
        columns: cols,
        rows,
        values,
        unit: metric_unit(metric).to_string(),
    })
}

/// Unit from the metric's name (`_mm`, `_um`, `_s` in any path segment).
fn metric_unit(metric: &str) -> &'static str {
    for seg in metric.split('.') {
        for (suffix, unit) in [("_mm", "mm"), ("_um", "µm"), ("_mm_s", "mm/s"), ("_s", "s")] {
            if seg.ends_with(suffix) {
                return unit;
            }
        }
    }
    ""
}

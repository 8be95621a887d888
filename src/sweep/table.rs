//! The sweep CSV: `case`, the case parameters (`file`, each `--set` key, `speed_mm_s`), then
//! metric columns in sorted order; rows in case order. Shard CSVs merge into the same table.

use std::collections::{BTreeMap, BTreeSet};

/// Name of the case index column (first column).
pub const CASE_COLUMN: &str = "case";
/// Last parameter column: columns after it are metrics.
pub const SPEED_COLUMN: &str = "speed_mm_s";

/// One row: the case index, its parameter cells, and its metric cells by column.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub case: usize,
    /// Cells of [`SweepTable::params`], in order.
    pub params: Vec<String>,
    pub metrics: BTreeMap<String, String>,
}

/// A sweep table.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Parameter columns: `file`, the `--set` keys, `speed_mm_s` (always last).
    pub params: Vec<String>,
    /// Metric columns, sorted.
    pub metrics: Vec<String>,
    /// Rows sorted by case.
    pub rows: Vec<Row>,
}

/// Quote a CSV field when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Split one CSV line (RFC 4180 quoting, no embedded line breaks).
fn split_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            ('"', false) if cur.is_empty() => quoted = true,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

impl SweepTable {
    /// Build from rows; the metric columns are the sorted union over the rows.
    pub fn new(params: Vec<String>, mut rows: Vec<Row>) -> Self {
        rows.sort_by_key(|r| r.case);
        let metrics: BTreeSet<String> = rows
            .iter()
            .flat_map(|r| r.metrics.keys().cloned())
            .collect();
        SweepTable {
            params,
            metrics: metrics.into_iter().collect(),
            rows,
        }
    }

    /// The CSV text.
    pub fn to_csv(&self) -> String {
        let mut header = vec![CASE_COLUMN.to_string()];
        header.extend(self.params.iter().cloned());
        header.extend(self.metrics.iter().cloned());
        let mut s = header
            .iter()
            .map(|h| field(h))
            .collect::<Vec<_>>()
            .join(",");
        s.push('\n');
        for r in &self.rows {
            let mut cells = vec![r.case.to_string()];
            cells.extend(r.params.iter().map(|p| field(p)));
            cells.extend(
                self.metrics
                    .iter()
                    .map(|m| field(r.metrics.get(m).map_or("", String::as_str))),
            );
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Read a CSV written by [`SweepTable::to_csv`].
    pub fn parse(text: &str) -> crate::Result<Self> {
        let mut lines = text.lines().filter(|l| !l.is_empty());
        let header = split_line(
            lines
                .next()
                .ok_or_else(|| crate::Error::invalid("sweep", "empty CSV".to_string()))?,
        );
        if header.first().map(String::as_str) != Some(CASE_COLUMN) {
            return Err(crate::Error::invalid(
                "sweep",
                format!("not a sweep CSV: the first column must be '{CASE_COLUMN}'"),
            ));
        };
        let speed = header
            .iter()
            .position(|h| h == SPEED_COLUMN)
            .ok_or_else(|| {
                crate::Error::invalid(
                    "sweep",
                    format!("not a sweep CSV: no '{SPEED_COLUMN}' column"),
                )
            })?;
        let params = header[1..=speed].to_vec();
        let metrics = header[speed + 1..].to_vec();
        let mut rows = Vec::new();
        for (n, line) in lines.enumerate() {
            let cells = split_line(line);
            if cells.len() != header.len() {
                return Err(crate::Error::invalid(
                    "sweep",
                    format!(
                        "row {}: {} cells for {} columns",
                        n + 1,
                        cells.len(),
                        header.len()
                    ),
                ));
            };
            let case = cells[0].parse().map_err(|_| {
                crate::Error::invalid(
                    "sweep",
                    format!("row {}: bad case index '{}'", n + 1, cells[0]),
                )
            })?;
            let metric_cells = metrics
                .iter()
                .zip(&cells[speed + 1..])
                .filter(|(_, v)| !v.is_empty())
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect();
            rows.push(Row {
                case,
                params: cells[1..=speed].to_vec(),
                metrics: metric_cells,
            });
        }
        Ok(SweepTable::new(params, rows))
    }

    /// Join shard tables into the table of the whole sweep: same parameter columns, every
    /// case 0..N exactly once.
    pub fn merge(tables: Vec<SweepTable>) -> crate::Result<Self> {
        let mut tables = tables.into_iter();
        let first = tables
            .next()
            .ok_or_else(|| crate::Error::invalid("sweep", "nothing to merge".to_string()))?;
        let params = first.params.clone();
        let mut rows = first.rows;
        for t in tables {
            if t.params != params {
                return Err(crate::Error::invalid(
                    "sweep",
                    format!(
                        "shards of different sweeps: parameter columns {:?} and {:?}",
                        params, t.params
                    ),
                ));
            };
            rows.extend(t.rows);
        }
        let merged = SweepTable::new(params, rows);
        for (k, r) in merged.rows.iter().enumerate() {
            if r.case != k {
                return Err(crate::Error::invalid(
                    "sweep",
                    format!(
                        "{} case {} (each case 0..{} must appear once)",
                        if r.case < k { "duplicate" } else { "missing" },
                        if r.case < k { r.case } else { k },
                        merged.rows.len()
                    ),
                ));
            };
        }
        Ok(merged)
    }
}

//! `summary.json`: the comparison summary as one JSON document with a stable schema.
//!
//! Field names are those of [`ComparisonSummary`] and are documented in
//! `docs/summary-schema.md`; a change that renames or removes a field bumps
//! [`SCHEMA_VERSION`]. Callers add their own top-level sections (`input`, `machine`, `run`)
//! through `extra`; they cannot replace a comparison section.

use serde_json::{Map, Value};

use compare::ComparisonSummary;

use super::error::ReportError;

/// Identifies the document type.
pub const SCHEMA: &str = "stepflex.summary";
/// Version of the field layout.
pub const SCHEMA_VERSION: u32 = 1;

/// The document as a JSON value: `schema`, `schema_version`, the comparison sections, then the
/// `extra` sections whose names are not already taken.
pub fn summary_value(
    summary: &ComparisonSummary,
    extra: &Map<String, Value>,
) -> Result<Value, ReportError> {
    let mut doc = Map::new();
    doc.insert("schema".into(), Value::from(SCHEMA));
    doc.insert("schema_version".into(), Value::from(SCHEMA_VERSION));
    if let Value::Object(sections) = serde_json::to_value(summary)? {
        doc.extend(sections);
    }
    for (k, v) in extra {
        doc.entry(k.clone()).or_insert_with(|| v.clone());
    }
    Ok(Value::Object(doc))
}

/// The document as pretty-printed JSON text with a final newline.
pub fn summary_json(
    summary: &ComparisonSummary,
    extra: &Map<String, Value>,
) -> Result<String, ReportError> {
    let mut s = serde_json::to_string_pretty(&summary_value(summary, extra)?)?;
    s.push('\n');
    Ok(s)
}

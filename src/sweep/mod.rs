//! Design sweeps: cases from parameter lists, run in parallel through the full pipeline.
//!
//! [`cases`] expands files × `--set` lists × speeds into a deterministic case list,
//! [`shard`] picks one shard of it, [`run`] executes cases through [`crate::Simulation`] on a
//! rayon pool, [`flatten`] turns each summary into dotted numeric columns, [`table`] writes,
//! reads and merges the CSV, [`heatmap`] draws two parameters against one metric.

pub mod cases;
pub mod flatten;
pub mod heatmap;
pub mod run;
pub mod shard;
pub mod table;

pub use cases::{case_at, case_count, expand, Parameter, SweepCase, SweepSpec, MAX_CASES_PER_RUN};
pub use shard::Shard;
pub use table::SweepTable;

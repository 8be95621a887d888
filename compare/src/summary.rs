//! The result of a comparison: every statistic, with the field names `summary.json` uses.

use serde::Serialize;

use super::radial::RadialDeviation;
use super::stages::{Budget, Stages};
use super::stats::Metrics;
use super::worst::WorstPlace;

/// Contour error statistics of each stage, by kind of motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContourErrors {
    /// Samples with the deposition flag set.
    pub deposition: Stages<Metrics>,
    /// Samples without it (travel, retract, prime, dwell).
    pub travel: Stages<Metrics>,
    /// All samples.
    pub all: Stages<Metrics>,
}

/// Contour error statistics of one slicer feature type (deposition samples).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeatureErrors {
    /// The slicer's `;TYPE:` name, empty when untagged.
    pub feature: String,
    pub contour_error_mm: Stages<Metrics>,
}

/// Contour error statistics of one layer (deposition samples).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayerErrors {
    /// 0-based layer (the file's own number when it has layer markers, else from Z).
    pub layer: u32,
    /// Z of the layer's first deposition move, mm.
    pub z_mm: Option<f64>,
    pub contour_error_mm: Stages<Metrics>,
}

/// How many samples went where.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SampleCounts {
    pub total: u64,
    pub deposition: u64,
    pub travel: u64,
    /// Samples with no commanded piece of XY extent in their window (not in any statistic).
    pub unmatched: u64,
}

/// Resolution and search settings behind the numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Method {
    /// Worst-case relative error of p95/p99 in `contour_error_mm` and `budget_*`.
    pub quantile_relative_resolution: f64,
    /// The same for `by_feature`.
    pub feature_quantile_relative_resolution: f64,
    /// The same for `by_layer`.
    pub layer_quantile_relative_resolution: f64,
    /// Values below this are not resolved by the quantiles, mm.
    pub histogram_min_mm: f64,
    /// Pieces searched before the executing one.
    pub window_behind: usize,
    /// Pieces searched after the executing one.
    pub window_ahead: usize,
    /// True when the samples carried the commanded point (otherwise the planner term is
    /// measured from the planned position's nearest commanded point).
    pub commanded_from_samples: bool,
}

/// Everything [`crate::Comparison::finish`] measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonSummary {
    /// Signed distance to the commanded path, left of travel positive; max/p95/p99 of |e|.
    pub contour_error_mm: ContourErrors,
    /// Magnitudes: |stage difference| per budget term over deposition samples (they include
    /// the lag along the path; they do not add up to the contour error).
    pub budget_mm: Budget<Metrics>,
    /// Magnitudes over travel samples.
    pub budget_travel_mm: Budget<Metrics>,
    /// The budget as it adds up: signed across-path component (left of travel positive) per
    /// term, deposition samples; per sample the four add up to the head's contour error.
    pub budget_normal_mm: Budget<Metrics>,
    /// Head's lag behind the planned position along the path, mm (deposition samples).
    pub along_path_lag_mm: Metrics,
    /// The same lag as time (lag / planned speed), ms, samples at ≥ 1 mm/s.
    pub along_path_lag_ms: Metrics,
    pub by_feature: Vec<FeatureErrors>,
    pub by_layer: Vec<LayerErrors>,
    /// Samples of layers beyond the table's cap (`ComparisonOptions::max_layers`), which have
    /// no row in `by_layer` (0 for real prints).
    pub samples_beyond_layer_cap: u64,
    /// Worst source lines by |head contour error| on deposition, worst first.
    pub worst_places: Vec<WorstPlace>,
    /// Present when the program is a circle (or a circle was given).
    pub radial_deviation_mm: Option<RadialDeviation>,
    pub samples: SampleCounts,
    /// Moves pushed.
    pub pieces: u64,
    /// Time of the first and last sample, s.
    pub t_first_s: Option<f64>,
    pub t_last_s: Option<f64>,
    pub method: Method,
}

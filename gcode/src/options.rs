//! How to read a file: strict or lenient, default E mode, limits and tolerances.

/// What to do with an erroneous line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strictness {
    /// Stop at the first error.
    Strict,
    /// Skip the offending line, count it and keep the first examples (slicer files).
    #[default]
    Lenient,
}

/// E axis mode assumed until the file states M82 (absolute) or M83 (relative).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EMode {
    /// Absolute E, as Marlin and Klipper start up.
    #[default]
    Absolute,
    Relative,
}

/// How the two terms of the arc radius tolerance combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ArcToleranceRule {
    /// `arc_radius_tolerance_mm + arc_radius_tolerance_ratio · radius`.
    #[default]
    Sum,
    /// Beyond the tolerance only when *both* are exceeded: `max(mm, ratio · radius)`
    /// (grbl's error 33: radii differ by more than 0.5 mm and 0.1 %).
    Both,
}

/// Reading options. `Options::default()` is what slicer files need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    pub strictness: Strictness,
    /// E mode for files that never state M82/M83.
    pub default_e_mode: EMode,
    /// Longest line accepted, bytes (excluding the line end); longer lines are an error.
    pub max_line_bytes: usize,
    /// Arc radius tolerance: the I/J radius at the start and the end may differ by
    /// `arc_radius_tolerance_mm + arc_radius_tolerance_ratio · radius`; an R arc may have a chord
    /// longer than 2|R| by as much (it is then taken as a half circle).
    pub arc_radius_tolerance_mm: f64,
    pub arc_radius_tolerance_ratio: f64,
    pub arc_tolerance_rule: ArcToleranceRule,
    /// An I/J arc whose radii differ beyond the tolerance is an error
    /// ([`ErrorCode::ArcRadiusMismatch`](crate::ErrorCode)) in strict mode always, and in
    /// lenient mode when this is set (a grbl dialect); otherwise lenient mode keeps the arc as
    /// Marlin draws it, with a warning.
    pub arc_radius_mismatch_error: bool,
    /// Largest magnitude accepted for an axis or parameter value: lengths and feeds are
    /// compared in mm and mm/min, after G20's inch conversion; other values as written.
    pub max_value: f64,
    /// How many examples of errors and of warnings the reader keeps for the report.
    pub max_examples: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            strictness: Strictness::Lenient,
            default_e_mode: EMode::Absolute,
            max_line_bytes: 64 * 1024,
            arc_radius_tolerance_mm: 0.05,
            arc_radius_tolerance_ratio: 0.001,
            arc_tolerance_rule: ArcToleranceRule::Sum,
            arc_radius_mismatch_error: false,
            max_value: 1.0e9,
            max_examples: 10,
        }
    }
}

impl Options {
    /// Default options in strict mode.
    pub fn strict() -> Self {
        Options {
            strictness: Strictness::Strict,
            ..Options::default()
        }
    }
}

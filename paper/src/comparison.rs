//! Our value for each number the paper quotes, per model and start-up.

use plant::StartUp;

use super::grid::{Model, Support, SPEEDS_MM_S};
use super::quoted::{self, Quoted};
use super::results::{Metric, Results};

const K297: Support = Support::Spring { k_n_per_m: 297e3 };

/// How a quoted result compares with ours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A value: the ratio ours / paper is the comparison.
    Value,
    /// An upper bound ("below"): ours must be below it.
    UpperBound,
    /// A lower bound ("more than"): ours must be above it.
    LowerBound,
}

/// One quoted result next to ours.
#[derive(Debug, Clone)]
pub struct Row {
    pub quoted: Quoted,
    pub kind: Kind,
    pub model: Model,
    pub start: StartUp,
    /// Ours over the whole run and over turns 2–10, in the unit of `quoted`.
    pub ours: [f64; 2],
    /// How ours was obtained.
    pub how: &'static str,
}

impl Row {
    /// ours / paper for each metric.
    pub fn ratio(&self) -> [f64; 2] {
        self.ours.map(|o| o / self.quoted.value)
    }

    /// Verdict for each metric: "holds"/"fails" for bounds, the ratio for values.
    pub fn verdict(&self) -> [String; 2] {
        self.ours.map(|o| {
            let ratio = o / self.quoted.value;
            match self.kind {
                Kind::Value => format!("ratio {ratio:.2}"),
                Kind::UpperBound => {
                    format!(
                        "{} (ratio {ratio:.3})",
                        if o < self.quoted.value {
                            "holds"
                        } else {
                            "fails"
                        }
                    )
                }
                Kind::LowerBound => {
                    format!(
                        "{} (ratio {ratio:.1})",
                        if o > self.quoted.value {
                            "holds"
                        } else {
                            "fails"
                        }
                    )
                }
            }
        })
    }
}

/// The quoted results, for one model and start-up; `None` if a needed case is missing.
pub fn rows(results: &Results, model: Model, start: StartUp) -> Option<Vec<Row>> {
    let dev = |s: Support, d: f64, v: f64| -> Option<[f64; 2]> {
        let r = results.get(model, start, s, d, v)?;
        Some(Metric::BOTH.map(|m| m.of_um(r)))
    };
    let max_over_speeds = |s: Support, d: f64| -> Option<[f64; 2]> {
        let mut m = [0.0f64; 2];
        for v in SPEEDS_MM_S {
            let x = dev(s, d, v)?;
            m = [m[0].max(x[0]), m[1].max(x[1])];
        }
        Some(m)
    };
    let peaks = results
        .get(model, start, Support::Rigid, 5.0, 10.0)?
        .circle
        .peaks_per_revolution
        * 10.0;
    let rigid10 = max_over_speeds(Support::Rigid, 10.0)?;
    let row = |quoted, kind, ours, how| Row {
        quoted,
        kind,
        model,
        start,
        ours,
        how,
    };
    Some(vec![
        row(
            quoted::RIGID_D5_V10_MAX_UM,
            Kind::Value,
            dev(Support::Rigid, 5.0, 10.0)?,
            "max abs(eq. 14), rigid, Ø5 mm, 10 mm/s",
        ),
        row(
            quoted::TWENTY_PEAKS,
            Kind::Value,
            [peaks, peaks],
            "peaks per revolution over turns 2–10 × 10 (rigid, Ø5 mm, 10 mm/s)",
        ),
        row(
            quoted::RIGID_D10_BOUND_UM,
            Kind::UpperBound,
            rigid10,
            "largest max abs(eq. 14) over 5–50 mm/s, rigid, Ø10 mm",
        ),
        row(
            quoted::FORTY_TIMES,
            Kind::LowerBound,
            rigid10.map(|d| quoted::LEADSCREW_PRECISION_UM.value / d),
            "150 µm / largest max abs(eq. 14) over 5–50 mm/s, rigid, Ø10 mm",
        ),
        row(
            quoted::FLEX_D5_V10_MAX_UM,
            Kind::Value,
            dev(K297, 5.0, 10.0)?,
            "max abs(eq. 14), 297 kN/m, Ø5 mm, 10 mm/s",
        ),
        row(
            quoted::FLEX_D10_V50_BOUND_UM,
            Kind::UpperBound,
            dev(K297, 10.0, 50.0)?,
            "max abs(eq. 14), 297 kN/m, Ø10 mm, 50 mm/s",
        ),
    ])
}

//! The paper's quoted numbers (Okabe, COBEM 2011, section 3) that our model reproduces,
//! asserted with stated tolerances, for the paper's one-element model and a refined mesh.
//!
//! Reproduced: the Ø10 mm rigid bound (< 3.6 µm up to 50 mm/s), hence "more than forty times"
//! below the 150 µm leadscrew precision; the 297 kN/m bound (< 0.4 µm at 50 mm/s); twenty
//! peaks over ten circles; the rigid Ø5 mm, 10 mm/s maximum (0.17 µm) to the same order of
//! magnitude only (within a factor of 3). Not reproduced (and not asserted): 0.019 µm for
//! 297 kN/m, Ø5 mm (ours is about 3.5× larger; see paper.md).

use plant::StartUp;
use stepflex::paper::comparison::{rows, Kind};
use stepflex::paper::grid::{run_cases, Case, Model, Support, SPEEDS_MM_S};
use stepflex::paper::quoted;
use stepflex::paper::results::{Metric, Results};

/// Peaks per revolution accepted as two: ±0.1 (±1 peak over ten circles).
const PEAKS_TOLERANCE: f64 = 0.1;
/// "Same order of magnitude": ours within a factor of 3 of the paper's value.
const ORDER_FACTOR: f64 = 3.0;

fn case(model: Model, support: Support, diameter_mm: f64, speed_mm_s: f64) -> Case {
    Case {
        model,
        start: StartUp::Abrupt,
        support,
        diameter_mm,
        speed_mm_s,
        turns: 10.0,
    }
}

fn quoted_cases(model: Model) -> Vec<Case> {
    let k297 = Support::Spring { k_n_per_m: 297e3 };
    let mut v = vec![
        case(model, Support::Rigid, 5.0, 10.0),
        case(model, k297, 5.0, 10.0),
        case(model, k297, 10.0, 50.0),
    ];
    v.extend(SPEEDS_MM_S.map(|s| case(model, Support::Rigid, 10.0, s)));
    v
}

fn check_model(model: Model) {
    let results = Results {
        cases: run_cases(&quoted_cases(model)).expect("cases run"),
    };
    let rows = rows(&results, model, StartUp::Abrupt).expect("all quoted cases present");
    for row in &rows {
        for (k, metric) in Metric::BOTH.iter().enumerate() {
            let ours = row.ours[k];
            let what = format!(
                "{} ({}, {})",
                row.quoted.name,
                model.label(),
                metric.label()
            );
            assert!(ours.is_finite() && ours > 0.0, "{what}: {ours}");
            match row.kind {
                Kind::UpperBound => assert!(
                    ours < row.quoted.value,
                    "{what}: {ours} not below {}",
                    row.quoted.value
                ),
                Kind::LowerBound => assert!(
                    ours > row.quoted.value,
                    "{what}: {ours} not above {}",
                    row.quoted.value
                ),
                Kind::Value => {}
            }
        }
    }
    let find = |name: &str| rows.iter().find(|r| r.quoted.name == name).expect("row");
    let peaks = find(quoted::TWENTY_PEAKS.name);
    assert!(
        (peaks.ours[1] - 20.0).abs() <= 10.0 * PEAKS_TOLERANCE,
        "{}: {} peaks over ten circles",
        model.label(),
        peaks.ours[1]
    );
    let rigid5 = find(quoted::RIGID_D5_V10_MAX_UM.name);
    let ratio = rigid5.ours[1] / quoted::RIGID_D5_V10_MAX_UM.value;
    assert!(
        (1.0 / ORDER_FACTOR..=ORDER_FACTOR).contains(&ratio),
        "{}: rigid Ø5 mm 10 mm/s ours/paper = {ratio}",
        model.label()
    );
}

#[test]
fn paper_model_reproduces_the_quoted_bounds_and_peaks() {
    check_model(Model::Paper);
}

#[test]
fn refined_model_reproduces_the_quoted_bounds_and_peaks() {
    // N = 8: what the convergence check of `stepflex paper` picks (see paper.md).
    check_model(Model::Refined { elements: 8 });
}

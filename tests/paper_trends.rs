//! The paper's trend claims that hold in our model are asserted on the full Fig. 8 grid
//! (paper model, both start-ups, three turns: the maxima settle after the first turn).
//! The claims that do not hold (flexible support lowers the deviation; stiffer can be worse;
//! Fig. 7A peak position) are asserted to be reported as not holding, so a change of physics
//! that flips them shows up here.

use plant::StartUp;
use stepflex::paper::grid::{fig8_cases, run_cases, Model};
use stepflex::paper::results::{Metric, Results};
use stepflex::paper::trends::check;

const HOLDING: [&str; 8] = [
    "two_peaks_per_revolution",
    "rigid_rises_with_speed",
    "rigid_falls_with_diameter",
    "k2970_smaller_diameter_raises_less",
    "k297_larger_diameter_can_raise",
    "k29_7_d10_lowest",
    "k29_7_raises_everywhere",
    "fig7b_peaks_left_right",
];
const NOT_HOLDING: [&str; 2] = ["flexible_lowers_deviation", "stiffer_can_be_less_precise"];

#[test]
fn trends_of_the_paper_model() {
    let starts = [StartUp::Abrupt, StartUp::Ramp];
    let results = Results {
        cases: run_cases(&fig8_cases(&[Model::Paper], &starts, 3.0)).expect("grid runs"),
    };
    for start in starts {
        for metric in Metric::BOTH {
            let checks = check(&results, Model::Paper, start, metric).expect("complete grid");
            for id in HOLDING {
                let c = checks.iter().find(|c| c.id == id).expect("claim checked");
                assert!(
                    c.holds,
                    "{id} ({start:?}, {}): {}",
                    metric.label(),
                    c.detail
                );
            }
            for id in NOT_HOLDING {
                let c = checks.iter().find(|c| c.id == id).expect("claim checked");
                assert!(
                    !c.holds,
                    "{id} ({start:?}, {}) now holds: {}",
                    metric.label(),
                    c.detail
                );
            }
        }
    }
}

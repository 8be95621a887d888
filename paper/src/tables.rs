//! CSV outputs of `stepflex paper`: `fig8.csv` and the decimated Fig. 4/6 time series.

use std::fmt::Write as _;

use super::figures::{deviation_series_um, SeriesFigure};
use super::grid::start_label;
use super::results::Results;

/// Header of `fig8.csv` (fixed by issue 7).
pub const FIG8_HEADER: &str =
    "model,start,support,diameter_mm,speed_mm_s,max_deviation_um,max_deviation_after_first_turn_um";

/// `fig8.csv`: one row per case, in the grid's order.
pub fn fig8_csv(results: &Results) -> String {
    let mut s = String::from(FIG8_HEADER);
    s.push('\n');
    for r in &results.cases {
        let c = &r.case;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.6e},{:.6e}",
            c.model.label(),
            start_label(c.start),
            c.support.label(),
            c.diameter_mm,
            c.speed_mm_s,
            r.max_um(),
            r.max_after_first_turn_um()
        );
    }
    s
}

/// A Fig. 4/6 time series in long form, every model and start-up present:
/// `model,start,support,diameter_mm,speed_mm_s,t_s,deviation_um`.
pub fn series_csv(fig: &SeriesFigure, results: &Results) -> String {
    let mut s = String::from("model,start,support,diameter_mm,speed_mm_s,t_s,deviation_um\n");
    for model in results.models() {
        for start in results.starts() {
            for (d, v) in fig.curves {
                let Some(r) = results.get(model, start, fig.support, d, v) else {
                    continue;
                };
                for (t, dev) in deviation_series_um(r) {
                    let _ = writeln!(
                        s,
                        "{},{},{},{d},{v},{t:.6},{dev:.6e}",
                        model.label(),
                        start_label(start),
                        fig.support.label()
                    );
                }
            }
        }
    }
    s
}

//! `budget.svg`: the error budget as bars, max and RMS of each term, on a log scale.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use compare::{Budget, Metrics};

use super::error::{plot_err, ReportError};
use super::theme::{self, fmt_sig, text};
use super::ReportOptions;

const PLOT: &str = "budget.svg";
const LABELS: [&str; 4] = ["planner", "quantisation", "actuator", "structure"];
const DEFINITIONS: &str = "planner = planned − commanded,  quantisation = stepped − planned,  \
                           actuator = nut − stepped,  structure = head − nut";

/// Renders `budget.svg` from the budget magnitudes (deposition samples).
pub fn render(budget: &Budget<Metrics>, opts: &ReportOptions) -> Result<String, ReportError> {
    let err = plot_err(PLOT);
    let terms = budget.named();
    let values: Vec<(f64, f64)> = terms
        .iter()
        .map(|(_, m)| (m.max.unwrap_or(0.0), m.rms.unwrap_or(0.0)))
        .collect();
    let positive = values
        .iter()
        .flat_map(|(a, b)| [*a, *b])
        .filter(|v| *v > 0.0);
    let lo = positive.clone().fold(f64::INFINITY, f64::min);
    let hi = positive.fold(0.0, f64::max);
    let (y_lo, y_hi) = if hi > 0.0 {
        (
            10f64.powf((lo / 2.0).log10().floor()),
            10f64.powf((hi * 3.0).log10().ceil()),
        )
    } else {
        (1e-6, 1.0)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&theme::WHITE).map_err(&err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}error budget by stage (deposition)", opts.title_prefix()),
                theme::font(18),
            )
            .margin(14)
            .x_label_area_size(56)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5f64..3.5f64, (y_lo..y_hi).log_scale())
            .map_err(&err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(4)
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && (0.0..4.0).contains(&i) {
                    LABELS[i as usize].to_owned()
                } else {
                    String::new()
                }
            })
            .x_desc(DEFINITIONS)
            .y_desc("stage difference |Δ| (mm)")
            .y_label_formatter(&|v| fmt_sig(*v, 1))
            .label_style(text(12))
            .axis_desc_style(text(13))
            .light_line_style(theme::LIGHT_GREY.mix(0.3))
            .bold_line_style(theme::LIGHT_GREY.mix(0.9))
            .draw()
            .map_err(&err)?;
        let mut labelled = false;
        for (i, ((max, rms), colour)) in values.iter().zip(theme::STAGE_COLOURS).enumerate() {
            let x = i as f64;
            let bars = [
                (x - 0.36, x - 0.02, *max, colour.filled(), "max"),
                (x + 0.02, x + 0.36, *rms, colour.mix(0.45).filled(), "RMS"),
            ];
            for (x0, x1, v, style, _) in bars {
                if v > y_lo {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x0, y_lo), (x1, v)],
                            style,
                        )))
                        .map_err(&err)?;
                }
                let label_y = v.max(y_lo) * 1.12;
                chart
                    .draw_series(std::iter::once(Text::new(
                        fmt_sig(v, 3),
                        (0.5 * (x0 + x1), label_y),
                        text(11).pos(Pos::new(HPos::Center, VPos::Bottom)),
                    )))
                    .map_err(&err)?;
            }
            if !labelled {
                labelled = true;
                let max_style = theme::GREY.filled();
                let rms_style = theme::GREY.mix(0.45).filled();
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                    .map_err(&err)?
                    .label("max")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], max_style));
                chart
                    .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                    .map_err(&err)?
                    .label("RMS")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], rms_style));
            }
        }
        theme::draw_legend(&mut chart, 0.9, 12).map_err(&err)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

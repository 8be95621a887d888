//! `budget.svg`: the error budget across the path, as an engineer reads it.
//!
//! For each term (planner, quantisation, actuator, structure) three bars in µm: its signed
//! across-path component at the worst instant (the four add up to the head's signed contour
//! error there, drawn as a fifth bar), and the max and RMS of its across-path component over
//! all deposition samples. The magnitudes (|stage difference|, along-path lag included) are in
//! the report's table, not here, because they do not add up.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use compare::ComparisonSummary;

use super::error::{plot_err, ReportError};
use super::theme::{self, text};
use super::ReportOptions;

const PLOT: &str = "budget.svg";
const LABELS: [&str; 5] = ["planner", "quantisation", "actuator", "structure", "= head"];
const DEFINITIONS: &str = "planner = planned − commanded,  quantisation = stepped − planned,  \
                           actuator = nut − stepped,  structure = head − nut  (across the path)";

/// Renders `budget.svg` from the across-path budget (deposition samples).
pub fn render(s: &ComparisonSummary, opts: &ReportOptions) -> Result<String, ReportError> {
    let err = plot_err(PLOT);
    let worst = s.worst_places.first();
    let at_worst_um: Vec<Option<f64>> = match worst {
        Some(w) => {
            let b = w.budget_normal_mm;
            [
                b.planner,
                b.quantisation,
                b.actuator,
                b.structure,
                w.contour_error_mm.head,
            ]
            .iter()
            .map(|v| Some(v * 1e3))
            .collect()
        }
        None => vec![None; 5],
    };
    let stats_um: Vec<(f64, f64)> = s
        .budget_normal_mm
        .named()
        .iter()
        .map(|(_, m)| (m.max.unwrap_or(0.0) * 1e3, m.rms.unwrap_or(0.0) * 1e3))
        .collect();
    let extent = at_worst_um
        .iter()
        .flatten()
        .map(|v| v.abs())
        .chain(stats_um.iter().map(|(m, _)| *m))
        .fold(0.0, f64::max);
    let extent = if extent > 0.0 { extent * 1.2 } else { 1.0 };
    let caption = match worst {
        Some(w) => format!(
            "{}error budget across the path (µm) — worst instant t = {:.3} s, line {}, layer {}",
            opts.title_prefix(),
            w.t_s,
            w.line,
            w.layer
        ),
        None => format!("{}error budget across the path (µm)", opts.title_prefix()),
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&theme::WHITE).map_err(&err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, theme::font(16))
            .margin(14)
            .x_label_area_size(56)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5f64..4.5f64, -extent..extent)
            .map_err(&err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(5)
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && (0.0..5.0).contains(&i) {
                    LABELS[i as usize].to_owned()
                } else {
                    String::new()
                }
            })
            .x_desc(DEFINITIONS)
            .y_desc("across-path component (µm, left of travel positive)")
            .label_style(text(12))
            .axis_desc_style(text(13))
            .light_line_style(theme::LIGHT_GREY.mix(0.3))
            .bold_line_style(theme::LIGHT_GREY.mix(0.9))
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 0.0), (4.5, 0.0)],
                theme::GREY.stroke_width(1),
            ))
            .map_err(&err)?;
        let head_colour = theme::STAGE_COLOURS[3];
        for (i, at_worst) in at_worst_um.iter().enumerate() {
            let x = i as f64;
            let colour = if i < 4 {
                theme::STAGE_COLOURS[i]
            } else {
                head_colour
            };
            let mut bars = vec![(x - 0.38, x - 0.14, *at_worst, colour.filled())];
            if let Some((max, rms)) = stats_um.get(i) {
                bars.push((x - 0.12, x + 0.12, Some(*max), colour.mix(0.55).filled()));
                bars.push((x + 0.14, x + 0.38, Some(*rms), colour.mix(0.25).filled()));
            }
            for (x0, x1, v, style) in bars {
                let Some(v) = v else { continue };
                chart
                    .draw_series(std::iter::once(Rectangle::new([(x0, 0.0), (x1, v)], style)))
                    .map_err(&err)?;
                let (y, vpos) = if v >= 0.0 {
                    (v + extent * 0.01, VPos::Bottom)
                } else {
                    (v - extent * 0.01, VPos::Top)
                };
                let label = if v.abs() < 1e-3 {
                    "<res".to_owned()
                } else {
                    format!("{v:.2}")
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        label,
                        (0.5 * (x0 + x1), y),
                        text(10).pos(Pos::new(HPos::Center, vpos)),
                    )))
                    .map_err(&err)?;
            }
        }
        for (name, style) in [
            (
                "at the worst instant (signed; adds up)",
                theme::GREY.filled(),
            ),
            (
                "max |component| over deposition",
                theme::GREY.mix(0.55).filled(),
            ),
            ("RMS over deposition", theme::GREY.mix(0.25).filled()),
        ] {
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(&err)?
                .label(name)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], style));
        }
        theme::draw_legend(&mut chart, 0.9, 12).map_err(&err)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

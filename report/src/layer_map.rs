//! Per-layer maps: a layer's deposition path coloured by |head contour error|, with a colour
//! scale shared by all maps of the report, and the worst places of the run that lie on the
//! layer ringed and numbered with their rank in the report's worst-places table (so a 22 µm
//! spot is found even when it is one pixel of colour).

use plotters::prelude::*;

use compare::{LayerTrace, Point, WorstPlace};

use super::colour_scale::{colour, quantise};
use super::deviation_plot::unit_for;
use super::error::{plot_err, ReportError};
use super::frame::Bounds;
use super::path_plot::vertex_runs;
use super::theme::{self, fmt_tick, text};
use super::thin::thin;
use super::ReportOptions;

const PLOT: &str = "layer map";
const WIDTH_PX: u32 = 900;
const BAR_PX: u32 = 120;
const LEVELS: u32 = 32;

/// File name of a layer's map.
pub fn file_name(layer: u32) -> String {
    format!("layer-{layer:04}.svg")
}

/// Runs of consecutive deposition samples with the same quantised colour level.
fn coloured_runs(layer: &LayerTrace, scale_max_mm: f64) -> Vec<(f64, Vec<Point>)> {
    let mut runs: Vec<(f64, Vec<Point>)> = Vec::new();
    let mut prev: Option<(Point, f64)> = None;
    for s in layer.samples.items() {
        if !s.depositing {
            prev = None;
            continue;
        }
        let e = s.head_error_mm.abs();
        if let Some((p0, e0)) = prev {
            let level = quantise(0.5 * (e + e0) / scale_max_mm, LEVELS);
            match runs.last_mut() {
                Some((l, pts)) if *l == level && pts.last() == Some(&p0) => {
                    pts.push(s.positions.head)
                }
                _ => runs.push((level, vec![p0, s.positions.head])),
            }
        }
        prev = Some((s.positions.head, e));
    }
    runs
}

/// Renders one layer's map; `scale_max_mm` is the top of the colour scale, `z_mm` the layer's
/// height, `worst` the run's worst places (worst first; those on this layer are marked).
pub fn render(
    layer: &LayerTrace,
    scale_max_mm: f64,
    z_mm: Option<f64>,
    worst: &[WorstPlace],
    opts: &ReportOptions,
) -> Result<String, ReportError> {
    let err = plot_err(PLOT);
    let scale_max_mm = if scale_max_mm > 0.0 {
        scale_max_mm
    } else {
        1e-3
    };
    let (unit, k) = unit_for(scale_max_mm);
    let commanded = vertex_runs(layer.vertices.items());
    // The deposition path sets the frame (a travel from home in the same layer would shrink
    // the part to a corner); a layer of travel only falls back to all vertices.
    let deposition = layer
        .vertices
        .items()
        .iter()
        .filter(|v| v.kind == compare::PieceKind::Deposition)
        .map(|v| v.point);
    let bounds = Bounds::of(deposition)
        .or_else(|| Bounds::of(layer.vertices.items().iter().map(|v| v.point)))
        .unwrap_or(Bounds {
            min: Point::new(0.0, 0.0),
            max: Point::new(1.0, 1.0),
        })
        .padded(0.04);
    let map_w = f64::from(WIDTH_PX - BAR_PX - 90);
    let aspect = (bounds.height_mm() / bounds.width_mm().max(1e-9)).clamp(0.45, 1.2);
    let height_px = (map_w * aspect) as u32 + 110;
    let (xr, yr) = bounds.equal_aspect(map_w, f64::from(height_px - 110));
    let (xr_span_mm, xr_end_mm) = (xr.end - xr.start, xr.end);
    let step_mm = bounds.extent_mm() / 3000.0;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH_PX, height_px)).into_drawing_area();
        root.fill(&theme::WHITE).map_err(&err)?;
        let root = root
            .titled(
                &format!(
                    "{}layer {}{}: |head contour error|, max {} {unit}; ◯ n: worst place n",
                    // The file name only: the maps' title has little room.
                    std::path::Path::new(&opts.title)
                        .file_name()
                        .map_or(String::new(), |n| format!("{}: ", n.to_string_lossy())),
                    layer.layer,
                    z_mm.map_or(String::new(), |z| format!(" (Z {z:.2} mm)")),
                    theme::fmt_sig(layer.head_max_abs_mm * k, 3)
                ),
                theme::font(18),
            )
            .map_err(&err)?;
        let (map_area, bar_area) = root.split_horizontally(WIDTH_PX - BAR_PX);
        let mut chart = ChartBuilder::on(&map_area)
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(62)
            .build_cartesian_2d(xr, yr)
            .map_err(&err)?;
        theme::draw_xy_mesh(&mut chart, 0.3).map_err(&err)?;
        for (_, pts) in commanded
            .iter()
            .filter(|(kind, _)| *kind == compare::PieceKind::Deposition)
        {
            let pts = thin(pts, step_mm);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.x_mm, p.y_mm)),
                    theme::LIGHT_GREY.stroke_width(7),
                ))
                .map_err(&err)?;
        }
        for (level, pts) in coloured_runs(layer, scale_max_mm) {
            let pts = thin(&pts, step_mm);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.x_mm, p.y_mm)),
                    colour(level).stroke_width(3),
                ))
                .map_err(&err)?;
        }
        // Worst places on this layer, ringed; places closer than a ring's size share one
        // label ("1, 6, 10").
        let mm_per_px = (xr_span_mm / map_w).max(1e-9);
        let mut marks: Vec<(Point, Vec<usize>)> = Vec::new();
        for (rank, w) in worst
            .iter()
            .enumerate()
            .filter(|(_, w)| w.layer == layer.layer)
        {
            match marks
                .iter_mut()
                .find(|(p, _)| p.distance_mm(w.head) < 16.0 * mm_per_px)
            {
                Some((_, ranks)) => ranks.push(rank + 1),
                None => marks.push((w.head, vec![rank + 1])),
            }
        }
        for (at, ranks) in &marks {
            let at = (at.x_mm, at.y_mm);
            chart
                .draw_series(std::iter::once(Circle::new(
                    at,
                    9,
                    theme::BLACK.stroke_width(2),
                )))
                .map_err(&err)?;
            let label = ranks
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ");
            // Labels near the right edge go to the left of their ring.
            let left = at.0 > xr_end_mm - 80.0 * mm_per_px;
            let (dx, hpos) = if left {
                (-11.0, plotters::style::text_anchor::HPos::Right)
            } else {
                (11.0, plotters::style::text_anchor::HPos::Left)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (at.0 + dx * mm_per_px, at.1 + 9.0 * mm_per_px),
                    text(13).pos(plotters::style::text_anchor::Pos::new(
                        hpos,
                        plotters::style::text_anchor::VPos::Bottom,
                    )),
                )))
                .map_err(&err)?;
        }
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(12)
            .margin_bottom(54)
            .margin_left(8)
            .margin_right(8)
            .right_y_label_area_size(62)
            .build_cartesian_2d(0f64..1f64, 0f64..scale_max_mm * k)
            .map_err(&err)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(format!("|head contour error| ({unit})"))
            .label_style(text(11))
            .axis_desc_style(text(12))
            .y_label_formatter(&|v| fmt_tick(*v))
            .draw()
            .map_err(&err)?;
        let n = 64;
        bar.draw_series((0..n).map(|i| {
            let (v0, v1) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
            Rectangle::new(
                [(0.0, v0 * scale_max_mm * k), (1.0, v1 * scale_max_mm * k)],
                colour(0.5 * (v0 + v1)).filled(),
            )
        }))
        .map_err(&err)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

//! `path.svg`: commanded path and simulated path with the deviation amplified (the paper's
//! Figs. 5 and 7), equal axes in mm, for the worst layer.

use plotters::prelude::*;

use compare::{LayerTrace, PathVertex, PieceKind, PlotData, Point, TracePoint};

use super::error::{plot_err, ReportError};
use super::frame::Bounds;
use super::theme::{self, pow10_label};
use super::thin::thin;
use super::{PathDeviation, ReportOptions};

const PLOT: &str = "path.svg";
const WIDTH_PX: u32 = 900;

/// The deviation vector drawn for a sample.
fn deviation(p: &TracePoint, which: PathDeviation) -> Point {
    match which {
        PathDeviation::Total => p.positions.head.minus(p.commanded),
        PathDeviation::Structure => p.positions.head.minus(p.positions.nut),
    }
}

/// The amplification used: the caller's, or the power of ten that makes the largest drawn
/// deviation about 0.5–5 % of the layer's extent (at least 1, at most 10⁶): larger, a long
/// print's corner spikes cover the layer.
pub fn amplification(layer: &LayerTrace, opts: &ReportOptions) -> f64 {
    if let Some(a) = opts.amplification {
        return a;
    }
    let max_dev = layer
        .samples
        .items()
        .iter()
        .filter(|p| p.depositing)
        .map(|p| deviation(p, opts.path_deviation).norm_mm())
        .fold(0.0, f64::max);
    let extent =
        Bounds::of(layer.vertices.items().iter().map(|v| v.point)).map_or(1.0, |b| b.extent_mm());
    if max_dev <= 0.0 {
        return 1.0;
    }
    let k = (0.05 * extent / max_dev).log10().floor().clamp(0.0, 6.0);
    10f64.powf(k)
}

/// Runs of vertices of one kind, each a polyline.
pub(crate) fn vertex_runs(vertices: &[PathVertex]) -> Vec<(PieceKind, Vec<Point>)> {
    let mut runs: Vec<(PieceKind, Vec<Point>)> = Vec::new();
    let mut last: Option<Point> = None;
    for v in vertices {
        match runs.last_mut() {
            Some((kind, pts)) if !v.pen_up && *kind == v.kind => pts.push(v.point),
            _ => {
                let mut pts = Vec::new();
                if let (false, Some(l)) = (v.pen_up, last) {
                    pts.push(l);
                }
                pts.push(v.point);
                runs.push((v.kind, pts));
            }
        }
        last = Some(v.point);
    }
    runs
}

/// Consecutive deposition samples mapped through `f`, split where deposition stops.
pub(crate) fn deposition_runs(
    samples: &[TracePoint],
    f: impl Fn(&TracePoint) -> Point,
) -> Vec<Vec<Point>> {
    let mut runs: Vec<Vec<Point>> = Vec::new();
    let mut open = false;
    for p in samples {
        if !p.depositing {
            open = false;
            continue;
        }
        if !open {
            runs.push(Vec::new());
            open = true;
        }
        if let Some(r) = runs.last_mut() {
            r.push(f(p));
        }
    }
    runs
}

fn pt(p: &Point) -> (f64, f64) {
    (p.x_mm, p.y_mm)
}

/// Renders `path.svg` for the worst kept layer (an empty frame when there is none).
pub fn render(data: &PlotData, opts: &ReportOptions) -> Result<String, ReportError> {
    let err = plot_err(PLOT);
    let mut svg = String::new();
    let layer = data.layers.first();
    let vertices = layer.map_or(&[][..], |l| l.vertices.items());
    let samples = layer.map_or(&[][..], |l| l.samples.items());
    let gain = layer.map_or(1.0, |l| amplification(l, opts));
    let amplified = |p: &TracePoint| {
        p.commanded
            .plus(deviation(p, opts.path_deviation).scale(gain))
    };
    let commanded_runs = vertex_runs(vertices);
    let head_runs = deposition_runs(samples, amplified);
    let bounds = Bounds::of(
        vertices
            .iter()
            .map(|v| v.point)
            .chain(head_runs.iter().flatten().copied()),
    )
    .unwrap_or(Bounds {
        min: Point::new(0.0, 0.0),
        max: Point::new(1.0, 1.0),
    })
    .padded(0.04);
    // Head room for the legend above the path.
    let bounds = Bounds {
        max: Point::new(bounds.max.x_mm, bounds.max.y_mm + 0.12 * bounds.extent_mm()),
        ..bounds
    };
    let aspect = (bounds.height_mm() / bounds.width_mm().max(1e-9)).clamp(0.45, 1.2);
    let height_px = (f64::from(WIDTH_PX - 110) * aspect) as u32 + 120;
    let (xr, yr) = bounds.equal_aspect(f64::from(WIDTH_PX - 110), f64::from(height_px - 120));
    let step_mm = bounds.extent_mm() / 3000.0;
    let k = gain.log10().round() as i32;
    let gain_label = if (10f64.powi(k) - gain).abs() < 1e-9 * gain {
        pow10_label(k)
    } else {
        theme::fmt_sig(gain, 3)
    };
    let what = match opts.path_deviation {
        PathDeviation::Total => "head − commanded",
        PathDeviation::Structure => "head − nut",
    };
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH_PX, height_px)).into_drawing_area();
        root.fill(&theme::WHITE).map_err(&err)?;
        let title = match layer {
            Some(l) => format!(
                "{}layer {}: commanded and simulated path",
                opts.title_prefix(),
                l.layer
            ),
            None => format!(
                "{}commanded and simulated path (no samples)",
                opts.title_prefix()
            ),
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, theme::font(18))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(62)
            .build_cartesian_2d(xr, yr)
            .map_err(&err)?;
        theme::draw_xy_mesh(&mut chart, 0.4).map_err(&err)?;
        let mut labelled = [false; 2];
        for (kind, pts) in &commanded_runs {
            let pts = thin(pts, step_mm);
            let (style, label, slot) = match kind {
                PieceKind::Deposition => {
                    (theme::BLACK.stroke_width(2), "commanded (deposition)", 0)
                }
                PieceKind::Travel => (theme::GREY.stroke_width(1), "commanded (travel)", 1),
            };
            let series = chart
                .draw_series(LineSeries::new(pts.iter().map(pt), style))
                .map_err(&err)?;
            if !labelled[slot] {
                labelled[slot] = true;
                series
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
            }
        }
        let head_style = theme::STAGE_COLOURS[3].stroke_width(2);
        for (i, run) in head_runs.iter().enumerate() {
            let run = thin(run, step_mm);
            let series = chart
                .draw_series(LineSeries::new(run.iter().map(pt), head_style))
                .map_err(&err)?;
            if i == 0 {
                series
                    .label(format!("simulated head, {what} ×{gain_label}"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], head_style));
            }
        }
        theme::draw_legend(&mut chart, 0.9, 12).map_err(&err)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

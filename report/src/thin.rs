//! Thinning of polylines for drawing: drops points closer than a step to the last one kept.

use compare::Point;

/// Keeps the first and last point and every point at least `min_step_mm` from the previous
/// kept one; a polyline thinned at a fraction of a pixel looks the same and weighs less.
pub fn thin(points: &[Point], min_step_mm: f64) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::with_capacity(points.len().min(4096));
    for (i, p) in points.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(last) => i + 1 == points.len() || last.distance_mm(*p) >= min_step_mm,
        };
        if keep {
            out.push(*p);
        }
    }
    out
}

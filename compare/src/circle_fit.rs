//! Streaming algebraic circle fit (Kåsa, 1976) through points, in O(1) memory.
//!
//! Minimises Σ (x² + y² + D·x + E·y + F)² over D, E, F, a linear 3 × 3 least-squares problem
//! whose normal equations need only running sums; the centre is (−D/2, −E/2) and the radius
//! √(D²/4 + E²/4 − F). Coordinates are taken relative to the first point for conditioning.
//! Exact for points on a circle; through G-code vertices rounded to 0.1 µm and spread over half
//! a turn or more, the centre is good to a fraction of that rounding.

use super::point::Point;
use super::radial::Circle;

/// Running sums of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CircleFit {
    origin: Option<Point>,
    n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
    sxz: f64,
    syz: f64,
    sz: f64,
}

impl CircleFit {
    pub fn add(&mut self, p: Point) {
        let o = *self.origin.get_or_insert(p);
        let (x, y) = (p.x_mm - o.x_mm, p.y_mm - o.y_mm);
        let z = x * x + y * y;
        self.n += 1.0;
        self.sx += x;
        self.sy += y;
        self.sxx += x * x;
        self.syy += y * y;
        self.sxy += x * y;
        self.sxz += x * z;
        self.syz += y * z;
        self.sz += z;
    }

    pub fn count(&self) -> usize {
        self.n as usize
    }

    /// The best-fit circle, `None` with fewer than three non-collinear points.
    pub fn circle(&self) -> Option<Circle> {
        let o = self.origin?;
        let a = [
            [self.sxx, self.sxy, self.sx],
            [self.sxy, self.syy, self.sy],
            [self.sx, self.sy, self.n],
        ];
        let b = [-self.sxz, -self.syz, -self.sz];
        let [d, e, f] = solve3(a, b)?;
        let r2 = 0.25 * (d * d + e * e) - f;
        if !(r2.is_finite() && r2 > 0.0) {
            return None;
        }
        Some(Circle {
            center: Point::new(o.x_mm - 0.5 * d, o.y_mm - 0.5 * e),
            radius_mm: r2.sqrt(),
        })
    }
}

/// Cramer's rule on a 3 × 3 system; `None` when (nearly) singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let scale: f64 = a.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if d.abs() <= 1e-14 * scale.powi(3) || d == 0.0 {
        return None;
    }
    let mut out = [0.0; 3];
    for (col, o) in out.iter_mut().enumerate() {
        let mut m = a;
        for (row, r) in m.iter_mut().enumerate() {
            r[col] = b[row];
        }
        *o = det(m) / d;
    }
    Some(out)
}

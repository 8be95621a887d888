//! A point or vector in the XY plane, millimetres.

use serde::Serialize;

/// A point (or a displacement) in the machine's XY plane, mm.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Point {
    pub x_mm: f64,
    pub y_mm: f64,
}

impl Point {
    pub const fn new(x_mm: f64, y_mm: f64) -> Self {
        Self { x_mm, y_mm }
    }

    pub fn plus(self, o: Point) -> Point {
        Point::new(self.x_mm + o.x_mm, self.y_mm + o.y_mm)
    }

    pub fn minus(self, o: Point) -> Point {
        Point::new(self.x_mm - o.x_mm, self.y_mm - o.y_mm)
    }

    pub fn scale(self, k: f64) -> Point {
        Point::new(self.x_mm * k, self.y_mm * k)
    }

    pub fn dot(self, o: Point) -> f64 {
        self.x_mm * o.x_mm + self.y_mm * o.y_mm
    }

    /// z component of the cross product `self × o`: positive when `o` is to the left of `self`.
    pub fn cross(self, o: Point) -> f64 {
        self.x_mm * o.y_mm - self.y_mm * o.x_mm
    }

    /// Length; plain √(x² + y²), several times faster than `hypot` and exact enough for
    /// machine coordinates (no overflow or underflow near millimetre scales).
    pub fn norm_mm(self) -> f64 {
        (self.x_mm * self.x_mm + self.y_mm * self.y_mm).sqrt()
    }

    pub fn distance_mm(self, o: Point) -> f64 {
        self.minus(o).norm_mm()
    }

    /// Unit vector in the same direction, or zero for a (near) zero vector.
    pub fn unit(self) -> Point {
        let n = self.norm_mm();
        if n > 0.0 {
            self.scale(1.0 / n)
        } else {
            Point::default()
        }
    }

    /// The vector turned 90° counter-clockwise (the left normal of a direction of travel).
    pub fn left_normal(self) -> Point {
        Point::new(-self.y_mm, self.x_mm)
    }
}

impl From<[f64; 2]> for Point {
    fn from(v: [f64; 2]) -> Self {
        Point::new(v[0], v[1])
    }
}

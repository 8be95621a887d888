//! Plot frames: data bounds, padding and equal-aspect axis ranges for XY maps.

use std::ops::Range;

use compare::Point;

/// Axis-aligned bounds of points, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Point,
    pub max: Point,
}

impl Bounds {
    /// Bounds of the points, `None` when there are none.
    pub fn of(points: impl IntoIterator<Item = Point>) -> Option<Bounds> {
        let mut it = points
            .into_iter()
            .filter(|p| p.x_mm.is_finite() && p.y_mm.is_finite());
        let first = it.next()?;
        Some(it.fold(
            Bounds {
                min: first,
                max: first,
            },
            |b, p| Bounds {
                min: Point::new(b.min.x_mm.min(p.x_mm), b.min.y_mm.min(p.y_mm)),
                max: Point::new(b.max.x_mm.max(p.x_mm), b.max.y_mm.max(p.y_mm)),
            },
        ))
    }

    pub fn width_mm(&self) -> f64 {
        self.max.x_mm - self.min.x_mm
    }

    pub fn height_mm(&self) -> f64 {
        self.max.y_mm - self.min.y_mm
    }

    /// Larger side, at least 1 µm.
    pub fn extent_mm(&self) -> f64 {
        self.width_mm().max(self.height_mm()).max(1e-3)
    }

    /// Grown by `fraction` of the extent on every side.
    pub fn padded(&self, fraction: f64) -> Bounds {
        let pad = fraction * self.extent_mm();
        Bounds {
            min: Point::new(self.min.x_mm - pad, self.min.y_mm - pad),
            max: Point::new(self.max.x_mm + pad, self.max.y_mm + pad),
        }
    }

    /// Axis ranges that show the bounds with one mm per pixel in x and y alike, for a
    /// plotting area of `w_px` × `h_px`.
    pub fn equal_aspect(&self, w_px: f64, h_px: f64) -> (Range<f64>, Range<f64>) {
        let (w, h) = (self.width_mm().max(1e-6), self.height_mm().max(1e-6));
        let scale = (w / w_px).max(h / h_px);
        let (cx, cy) = (
            0.5 * (self.min.x_mm + self.max.x_mm),
            0.5 * (self.min.y_mm + self.max.y_mm),
        );
        let (hw, hh) = (0.5 * scale * w_px, 0.5 * scale * h_px);
        (cx - hw..cx + hw, cy - hh..cy + hh)
    }
}

/// Symmetric-safe range around values, padded by 5 % (a flat series gets ±1 unit of its size).
pub fn value_range(min: f64, max: f64) -> Range<f64> {
    if !(min.is_finite() && max.is_finite()) {
        return -1.0..1.0;
    }
    let span = max - min;
    if span <= 0.0 && max.abs() < 1e-12 {
        return -1.0..1.0;
    }
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        max.abs() * 0.1
    };
    min - pad..max + pad
}

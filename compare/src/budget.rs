//! The error budget of one sample: time-synchronous differences between consecutive stages.
//!
//! For a sample at time t the four terms are the vectors planned − commanded, stepped − planned,
//! nut − stepped and head − nut, all at the same t; they sum to head − commanded. Each is
//! reported two ways:
//! - `magnitude_mm`: the Euclidean length of the vector (never negative);
//! - `normal_mm`: its component across the path (signed, positive to the left of travel), the
//!   figure an engineer reads: measured from the head's nearest commanded point `F` along the
//!   head's contour direction `n = (head − F) / e_head` (`e_head` the head's signed contour
//!   error; where `F` lies inside a piece `n` is the path's left normal, at a corner vertex it
//!   points from the vertex to the head). The four components telescope:
//!   `Σ (stage_k − stage_{k−1})·n = (head − F)·n = |head − F|² / e_head = e_head`, so they add
//!   up exactly to the head's signed contour error, corners included.
//! - along the path: the component along `t`, `n` turned −90° (the direction of travel), of
//!   planned − head, is the head's lag behind the firmware's trajectory; divided by the
//!   planned speed it is a time lag.
//!
//! For the magnitudes, when the sample carries no commanded point, the planned position's
//! nearest point on the commanded path stands in for it, so the planner magnitude is then the
//! planned contour error as a vector (chords, corner rounding), without the along-path lag.

use super::point::Point;
use super::stages::Budget;

/// The budget vectors of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleBudget {
    pub vectors: Budget<Point>,
}

impl SampleBudget {
    pub fn new(commanded: Point, planned: Point, stepped: Point, nut: Point, head: Point) -> Self {
        SampleBudget {
            vectors: Budget {
                planner: planned.minus(commanded),
                quantisation: stepped.minus(planned),
                actuator: nut.minus(stepped),
                structure: head.minus(nut),
            },
        }
    }

    /// Lengths of the four vectors, mm.
    pub fn magnitude_mm(&self) -> Budget<f64> {
        self.vectors.map(|v| v.norm_mm())
    }

    /// Components along the unit `normal`, mm (signed).
    pub fn normal_mm(&self, normal: Point) -> Budget<f64> {
        self.vectors.map(|v| v.dot(normal))
    }
}

/// The across-path direction at the head: `(head − foot) / e_head` (unit, pointing to the
/// side `e_head` counts positive), or `path_normal` when the head is on the path.
pub fn across_direction(
    head: Point,
    foot: Point,
    head_signed_mm: f64,
    path_normal: Point,
) -> Point {
    if head_signed_mm.abs() > 1e-12 {
        head.minus(foot).scale(1.0 / head_signed_mm)
    } else {
        path_normal
    }
}

/// The direction of travel whose left normal is `across`.
pub fn along_direction(across: Point) -> Point {
    Point::new(across.y_mm, -across.x_mm)
}

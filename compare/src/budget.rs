//! The error budget of one sample: time-synchronous differences between consecutive stages.
//!
//! For a sample at time t the four terms are the vectors planned − commanded, stepped − planned,
//! nut − stepped and head − nut, all at the same t; they sum to head − commanded. Each is
//! reported two ways:
//! - `magnitude_mm`: the Euclidean length of the vector (never negative);
//! - `normal_mm`: its component along the commanded path's left normal at the head's nearest
//!   commanded point (signed, positive to the left of travel). The four normal components add
//!   up to the head's normal offset from the commanded point.
//!
//! When the sample carries no commanded point, the planned position's nearest point on the
//! commanded path stands in for it, so the planner term is then the planned contour error as a
//! vector (chords, corner rounding), without the along-path lag or lead.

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

//! Radial deviation for circle programs (the paper's eq. 14): distance from the circle's
//! centre minus its radius, `δr = √((x − x_c)² + (y − y_c)²) − R`, positive outside.
//!
//! The circle is either given by the caller or recognised from the deposition pieces as they
//! are pushed: arcs sharing one centre and radius, or chords whose end points all lie on one
//! circle (fitted through the first three distinct vertices) and which each subtend at most
//! [`MAX_CHORD_ANGLE_RAD`], so a rectangle (whose corners are concyclic) is not a circle. A
//! later deposition piece off that circle rejects it. Only deposition samples are counted, and
//! only from the moment a circle is known (a chord program needs three vertices first).

use serde::Serialize;

use super::piece::{Piece, PieceKind, PieceShape};
use super::point::Point;
use super::stages::Stages;
use super::stats::{Accumulator, Metrics, FINE_BINS_PER_DECADE};

/// Largest angle one chord may subtend for a program of lines to count as a circle (30°).
pub const MAX_CHORD_ANGLE_RAD: f64 = std::f64::consts::PI / 6.0;

/// How the circle was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CircleSource {
    /// Passed by the caller.
    Given,
    /// Recognised from G2/G3 arcs around one centre.
    Arcs,
    /// Recognised from chord vertices on one circle.
    Chords,
}

/// A commanded circle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Circle {
    pub center: Point,
    pub radius_mm: f64,
}

/// Radial deviation statistics of a circle program.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadialDeviation {
    pub center: Point,
    pub radius_mm: f64,
    pub source: CircleSource,
    /// δr per stage over deposition samples, mm (signed: positive outside the circle).
    pub stages: Stages<Metrics>,
}

#[derive(Debug, Clone, PartialEq)]
enum State {
    /// Deposition vertices seen so far (up to three distinct), no circle yet.
    Collecting(Vec<Point>),
    Known(Circle, CircleSource),
    Rejected,
}

/// Recognises the circle and accumulates δr.
#[derive(Debug, Clone)]
pub struct RadialTracker {
    state: State,
    fixed: bool,
    stages: Stages<Accumulator>,
}

impl RadialTracker {
    /// Recognise the circle from the program.
    pub fn detect() -> Self {
        Self::with_state(State::Collecting(Vec::new()), false)
    }

    /// Use this circle and never reject it.
    pub fn given(circle: Circle) -> Self {
        Self::with_state(State::Known(circle, CircleSource::Given), true)
    }

    /// Use this centre; the radius is taken from the first deposition vertex.
    pub fn given_center(center: Point) -> Self {
        Self::with_state(State::Collecting(vec![center]), true)
    }

    fn with_state(state: State, fixed: bool) -> Self {
        Self {
            state,
            fixed,
            stages: Stages::from_fn(|| Accumulator::new(FINE_BINS_PER_DECADE)),
        }
    }

    fn tolerance_mm(radius_mm: f64) -> f64 {
        5e-3 + 1e-4 * radius_mm
    }

    /// Takes a commanded piece into account (travel pieces are ignored).
    pub fn push_piece(&mut self, piece: &Piece) {
        if piece.kind != PieceKind::Deposition || piece.is_degenerate() {
            return;
        }
        let state = std::mem::replace(&mut self.state, State::Rejected);
        self.state = match state {
            State::Rejected => State::Rejected,
            State::Known(circle, source) => {
                if source == CircleSource::Given || on_circle(piece, circle) {
                    State::Known(circle, source)
                } else {
                    State::Rejected
                }
            }
            State::Collecting(points) if self.fixed => {
                // points[0] is the given centre.
                let center = points[0];
                let circle = Circle {
                    center,
                    radius_mm: piece.start().distance_mm(center),
                };
                State::Known(circle, CircleSource::Given)
            }
            State::Collecting(mut points) => match piece.shape {
                PieceShape::Arc {
                    center, radius_mm, ..
                } if points.is_empty() => {
                    let circle = Circle {
                        center,
                        radius_mm: radius_mm.abs(),
                    };
                    State::Known(circle, CircleSource::Arcs)
                }
                PieceShape::Arc { .. } => State::Rejected,
                PieceShape::Line { from, to } => {
                    for p in [from, to] {
                        if points.iter().all(|q| q.distance_mm(p) > 1e-6) {
                            points.push(p);
                        }
                    }
                    if points.len() >= 3 {
                        match circumcircle(points[0], points[1], points[2]) {
                            Some(c)
                                if chord_ok(points[0], points[1], c) && chord_ok(from, to, c) =>
                            {
                                State::Known(c, CircleSource::Chords)
                            }
                            _ => State::Rejected,
                        }
                    } else {
                        State::Collecting(points)
                    }
                }
            },
        };
    }

    /// The circle in use, if any.
    pub fn circle(&self) -> Option<Circle> {
        match self.state {
            State::Known(c, _) => Some(c),
            _ => None,
        }
    }

    /// Adds the radial deviation of one deposition sample's stage positions.
    pub fn push_sample(&mut self, positions: &Stages<Point>) {
        if let Some(c) = self.circle() {
            let dr = positions.map(|p| p.distance_mm(c.center) - c.radius_mm);
            self.stages.zip_mut(&dr, |acc, v| acc.add(*v));
        }
    }

    pub fn finish(&self) -> Option<RadialDeviation> {
        match self.state {
            State::Known(circle, source) => Some(RadialDeviation {
                center: circle.center,
                radius_mm: circle.radius_mm,
                source,
                stages: self.stages.map(Accumulator::metrics),
            }),
            _ => None,
        }
    }
}

fn on_circle(piece: &Piece, c: Circle) -> bool {
    let tol = RadialTracker::tolerance_mm(c.radius_mm);
    match piece.shape {
        PieceShape::Arc {
            center, radius_mm, ..
        } => center.distance_mm(c.center) <= tol && (radius_mm.abs() - c.radius_mm).abs() <= tol,
        PieceShape::Line { from, to } => chord_ok(from, to, c),
    }
}

fn chord_ok(from: Point, to: Point, c: Circle) -> bool {
    let tol = RadialTracker::tolerance_mm(c.radius_mm);
    let on = |p: Point| (p.distance_mm(c.center) - c.radius_mm).abs() <= tol;
    let half_angle = (from.distance_mm(to) / (2.0 * c.radius_mm))
        .clamp(0.0, 1.0)
        .asin();
    on(from) && on(to) && 2.0 * half_angle <= MAX_CHORD_ANGLE_RAD + 1e-9
}

/// Circle through three points, `None` when they are (nearly) collinear.
fn circumcircle(a: Point, b: Point, c: Point) -> Option<Circle> {
    let ab = b.minus(a);
    let ac = c.minus(a);
    let d = 2.0 * ab.cross(ac);
    if d.abs() < 1e-12 * (ab.dot(ab) + ac.dot(ac)).max(1e-30) {
        return None;
    }
    let ab2 = ab.dot(ab);
    let ac2 = ac.dot(ac);
    let ux = (ac.y_mm * ab2 - ab.y_mm * ac2) / d;
    let uy = (ab.x_mm * ac2 - ac.x_mm * ab2) / d;
    let center = a.plus(Point::new(ux, uy));
    Some(Circle {
        center,
        radius_mm: center.distance_mm(a),
    })
}

//! Radial deviation for circle programs (the paper's eq. 14): distance from the circle's
//! centre minus its radius, `δr = √((x − x_c)² + (y − y_c)²) − R`, positive outside.
//!
//! The circle is either given by the caller or recognised from the deposition pieces as they
//! are pushed: arcs sharing one centre and radius, or chords whose end points all lie on one
//! circle and which each subtend at most [`MAX_CHORD_ANGLE_RAD`], so a rectangle (whose
//! corners are concyclic) is not a circle. For chords the circle is a least-squares fit
//! ([`super::circle_fit`]) through the vertices of the first half turn; deposition samples
//! arriving meanwhile are held back (up to 200 000) and measured once the circle is known. A
//! later deposition piece off the circle rejects it. Only deposition samples are counted.

use serde::Serialize;

use super::circle_fit::CircleFit;
use super::piece::{Piece, PieceKind, PieceShape};
use super::point::Point;
use super::stages::Stages;
use super::stats::{Accumulator, Metrics, FINE_BINS_PER_OCTAVE};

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
    /// Deposition samples before the circle was known that could not be held back.
    pub unmeasured_samples: u64,
    /// δr per stage over deposition samples, mm (signed: positive outside the circle).
    pub stages: Stages<Metrics>,
}

/// Chords a circle program may take to cover half a turn (kept to be checked then).
const MAX_PENDING_CHORDS: usize = 1024;
/// Deposition samples held back until the circle is known (then measured against it).
const MAX_PENDING_SAMPLES: usize = 200_000;

#[derive(Debug, Clone, PartialEq)]
enum State {
    /// Chord vertices being fitted until they cover half a turn of the fitted circle.
    Collecting {
        fit: CircleFit,
        chords: Vec<(Point, Point)>,
        length_mm: f64,
    },
    /// The caller gave the centre; the radius comes from the first deposition vertex.
    CenterGiven(Point),
    Known(Circle, CircleSource),
    Rejected,
}

/// Recognises the circle and accumulates δr.
#[derive(Debug, Clone)]
pub struct RadialTracker {
    state: State,
    stages: Stages<Accumulator>,
    /// Deposition samples seen before the circle was known (chord programs).
    pending: Vec<Stages<Point>>,
    /// Samples that could not be held back (not counted).
    dropped_samples: u64,
}

impl RadialTracker {
    /// Recognise the circle from the program.
    pub fn detect() -> Self {
        Self::with_state(State::Collecting {
            fit: CircleFit::default(),
            chords: Vec::new(),
            length_mm: 0.0,
        })
    }

    /// Use this circle and never reject it.
    pub fn given(circle: Circle) -> Self {
        Self::with_state(State::Known(circle, CircleSource::Given))
    }

    /// Use this centre; the radius is taken from the first deposition vertex.
    pub fn given_center(center: Point) -> Self {
        Self::with_state(State::CenterGiven(center))
    }

    fn with_state(state: State) -> Self {
        Self {
            state,
            stages: Stages::from_fn(|| Accumulator::new(FINE_BINS_PER_OCTAVE)),
            pending: Vec::new(),
            dropped_samples: 0,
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
            State::CenterGiven(center) => {
                let circle = Circle {
                    center,
                    radius_mm: piece.start().distance_mm(center),
                };
                State::Known(circle, CircleSource::Given)
            }
            State::Collecting {
                mut fit,
                mut chords,
                mut length_mm,
            } => match piece.shape {
                PieceShape::Arc {
                    center, radius_mm, ..
                } if fit.count() == 0 => {
                    let circle = Circle {
                        center,
                        radius_mm: radius_mm.abs(),
                    };
                    State::Known(circle, CircleSource::Arcs)
                }
                PieceShape::Arc { .. } => State::Rejected,
                PieceShape::Line { from, to } => {
                    if fit.count() == 0 {
                        fit.add(from);
                    }
                    fit.add(to);
                    chords.push((from, to));
                    length_mm += from.distance_mm(to);
                    match fit.circle() {
                        // Half a turn covered: the fit is final if all its chords agree. (No
                        // verdict before: a fit through a few rounded vertices is too rough.)
                        Some(c) if length_mm >= std::f64::consts::PI * c.radius_mm => {
                            if chords.iter().all(|(a, b)| chord_ok(*a, *b, c)) {
                                State::Known(c, CircleSource::Chords)
                            } else {
                                State::Rejected
                            }
                        }
                        _ if chords.len() >= MAX_PENDING_CHORDS => State::Rejected,
                        _ => State::Collecting {
                            fit,
                            chords,
                            length_mm,
                        },
                    }
                }
            },
        };
        if let State::Known(..) = self.state {
            let pending = std::mem::take(&mut self.pending);
            pending.iter().for_each(|p| self.push_sample(p));
        } else if self.state == State::Rejected {
            self.pending = Vec::new();
        }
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
        match (&self.state, self.circle()) {
            (_, Some(c)) => {
                let dr = positions.map(|p| p.distance_mm(c.center) - c.radius_mm);
                self.stages.zip_mut(&dr, |acc, v| acc.add(*v));
            }
            (State::Collecting { .. } | State::CenterGiven(_), None) => {
                if self.pending.len() < MAX_PENDING_SAMPLES {
                    self.pending.push(*positions);
                } else {
                    self.dropped_samples += 1;
                }
            }
            _ => {}
        }
    }

    pub fn finish(&self) -> Option<RadialDeviation> {
        match self.state {
            State::Known(circle, source) => Some(RadialDeviation {
                center: circle.center,
                radius_mm: circle.radius_mm,
                source,
                unmeasured_samples: self.dropped_samples,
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

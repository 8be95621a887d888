//! One piece of the commanded path: a line or a true arc from a G-code move, with its tags.

use gcode::{Feature, Geometry, Move, MoveKind};

use super::point::Point;

/// Below this length (mm) a piece has no usable direction (Z-only moves, retracts, primes).
pub const DEGENERATE_LENGTH_MM: f64 = 1e-9;

/// Whether the piece lays down material.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PieceKind {
    /// `MoveKind::Deposition`: extruding while moving in XY.
    Deposition,
    /// Everything else (travel, retract, prime): no material on this piece.
    Travel,
}

impl From<MoveKind> for PieceKind {
    fn from(kind: MoveKind) -> Self {
        match kind {
            MoveKind::Deposition => PieceKind::Deposition,
            MoveKind::Travel | MoveKind::Retract | MoveKind::Prime => PieceKind::Travel,
        }
    }
}

/// The XY geometry of a piece, exactly as commanded (arcs are not cut into chords).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PieceShape {
    Line {
        from: Point,
        to: Point,
    },
    /// Circle arc of constant radius (the radius at the start point, as G-code defines it).
    Arc {
        center: Point,
        radius_mm: f64,
        start_angle_rad: f64,
        /// Signed: positive counter-clockwise; |sweep| may exceed 2π (several turns).
        sweep_rad: f64,
    },
}

/// Where on a piece its nearest point to a query lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootAt {
    Start,
    Interior,
    End,
}

/// The nearest point of one piece to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// Nearest point on the piece.
    pub point: Point,
    /// Unit direction of travel at `point`.
    pub tangent: Point,
    /// Unsigned distance from the query to `point`, mm.
    pub distance_mm: f64,
    pub at: FootAt,
}

/// A commanded piece with the tags the statistics are grouped by.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Position in the stream of pushed moves (0 for the first `push_move`).
    pub index: u64,
    pub shape: PieceShape,
    pub kind: PieceKind,
    pub feature: Feature,
    pub layer: u32,
    /// Z at the move's end, mm.
    pub z_mm: f64,
    /// E at the move's end, mm (the program's E value).
    pub e_mm: f64,
    /// 1-based G-code source line.
    pub line: u32,
    /// XY path length, mm (computed once: the search tests it for every sample).
    pub length_mm: f64,
    /// End points, computed once (the search compares against them for every sample).
    start_mm: Point,
    end_mm: Point,
}

impl Piece {
    /// The piece of a G-code move (the comparison is in XY; the end Z and E are kept as tags).
    pub fn from_move(index: u64, mv: &Move, line: u32) -> Self {
        let from = Point::new(mv.from.x_mm, mv.from.y_mm);
        let to = Point::new(mv.to.x_mm, mv.to.y_mm);
        let shape = match mv.geometry {
            Geometry::Line => PieceShape::Line { from, to },
            Geometry::Arc {
                center_x_mm,
                center_y_mm,
                radius_mm,
                sweep_rad,
                ..
            } => {
                let center = Point::new(center_x_mm, center_y_mm);
                let r = from.minus(center);
                PieceShape::Arc {
                    center,
                    radius_mm,
                    start_angle_rad: r.y_mm.atan2(r.x_mm),
                    sweep_rad,
                }
            }
        };
        let mut piece = Piece {
            index,
            length_mm: shape_length_mm(&shape),
            start_mm: from,
            end_mm: to,
            shape,
            kind: mv.kind.into(),
            feature: mv.feature,
            layer: mv.layer,
            z_mm: mv.to.z_mm,
            e_mm: mv.to.e_mm,
            line,
        };
        // The arc's own end points (on its radius), not the G-code's, which may differ by the
        // radius tolerance.
        piece.start_mm = piece.point_at(0.0);
        piece.end_mm = piece.point_at(1.0);
        piece
    }

    /// True when the piece has no XY extent (no direction, no side).
    pub fn is_degenerate(&self) -> bool {
        self.length_mm < DEGENERATE_LENGTH_MM
    }

    /// Point at arc-length fraction `u` in [0, 1].
    pub fn point_at(&self, u: f64) -> Point {
        match self.shape {
            PieceShape::Line { from, to } => from.plus(to.minus(from).scale(u)),
            PieceShape::Arc {
                center,
                radius_mm,
                start_angle_rad,
                sweep_rad,
            } => {
                let a = start_angle_rad + sweep_rad * u;
                center.plus(Point::new(a.cos(), a.sin()).scale(radius_mm))
            }
        }
    }

    /// Unit direction of travel at arc-length fraction `u`.
    pub fn tangent_at(&self, u: f64) -> Point {
        match self.shape {
            PieceShape::Line { from, to } => to.minus(from).unit(),
            PieceShape::Arc {
                start_angle_rad,
                sweep_rad,
                ..
            } => {
                let a = start_angle_rad + sweep_rad * u;
                let radial = Point::new(a.cos(), a.sin());
                if sweep_rad >= 0.0 {
                    radial.left_normal()
                } else {
                    radial.left_normal().scale(-1.0)
                }
            }
        }
    }

    pub fn start(&self) -> Point {
        self.start_mm
    }

    pub fn end(&self) -> Point {
        self.end_mm
    }

    /// Nearest point of this piece to `p` and where it lies, without trigonometry: the search
    /// calls this for every piece in its window and every stage of every sample.
    ///
    /// On an arc the nearest interior point is the centre plus the radius along the query's
    /// direction, `c + R·r/|r|`; it is the foot when that direction lies within the swept
    /// angle, which cross products with the start and end radii decide. Otherwise the nearer
    /// end point is.
    pub fn nearest_point(&self, p: Point) -> (Point, FootAt) {
        match self.shape {
            PieceShape::Line { .. } => {
                let (u, at) = self.foot_fraction(p);
                (self.point_at(u), at)
            }
            PieceShape::Arc {
                center,
                radius_mm,
                sweep_rad,
                ..
            } => {
                let r = p.minus(center);
                let r_norm = r.norm_mm();
                if r_norm == 0.0 || sweep_rad == 0.0 {
                    return (self.start_mm, FootAt::Start);
                }
                let inside = sweep_rad.abs() >= std::f64::consts::TAU || {
                    // Counter-clockwise from `a` to `b` over `sweep` (≤ 2π).
                    let (a, b) = if sweep_rad > 0.0 {
                        (self.start_mm.minus(center), self.end_mm.minus(center))
                    } else {
                        (self.end_mm.minus(center), self.start_mm.minus(center))
                    };
                    let after_a = a.cross(r) >= 0.0;
                    let before_b = r.cross(b) >= 0.0;
                    if sweep_rad.abs() <= std::f64::consts::PI {
                        after_a && before_b
                    } else {
                        after_a || before_b
                    }
                };
                if inside {
                    (center.plus(r.scale(radius_mm / r_norm)), FootAt::Interior)
                } else if p.distance_mm(self.start_mm) <= p.distance_mm(self.end_mm) {
                    (self.start_mm, FootAt::Start)
                } else {
                    (self.end_mm, FootAt::End)
                }
            }
        }
    }

    /// Unit direction of travel at a point of the piece (found by [`Piece::nearest_point`]).
    pub fn tangent_at_point(&self, point: Point) -> Point {
        match self.shape {
            PieceShape::Line { from, to } => to.minus(from).unit(),
            PieceShape::Arc {
                center, sweep_rad, ..
            } => {
                let radial = point.minus(center).unit();
                if sweep_rad >= 0.0 {
                    radial.left_normal()
                } else {
                    radial.left_normal().scale(-1.0)
                }
            }
        }
    }

    /// Nearest point of this piece to `p`.
    pub fn foot(&self, p: Point) -> Foot {
        let (u, at) = self.foot_fraction(p);
        let point = self.point_at(u);
        Foot {
            point,
            tangent: self.tangent_at(u),
            distance_mm: p.distance_mm(point),
            at,
        }
    }

    /// Arc-length fraction of the nearest point to `p`, and where it lies.
    pub fn foot_fraction(&self, p: Point) -> (f64, FootAt) {
        match self.shape {
            PieceShape::Line { from, to } => {
                let d = to.minus(from);
                let len2 = d.dot(d);
                let u = if len2 > 0.0 {
                    p.minus(from).dot(d) / len2
                } else {
                    0.0
                };
                clamp_fraction(u)
            }
            PieceShape::Arc {
                center,
                start_angle_rad,
                sweep_rad,
                ..
            } => {
                let r = p.minus(center);
                if r.norm_mm() == 0.0 || sweep_rad == 0.0 {
                    (0.0, FootAt::Start)
                } else {
                    // Angle travelled from the start to the query's direction, in [0, 2π).
                    let phi = r.y_mm.atan2(r.x_mm);
                    let raw = if sweep_rad > 0.0 {
                        phi - start_angle_rad
                    } else {
                        start_angle_rad - phi
                    };
                    let travelled = raw.rem_euclid(std::f64::consts::TAU);
                    let total = sweep_rad.abs();
                    if travelled <= total {
                        (travelled / total, FootAt::Interior)
                    } else {
                        // Outside the swept angle: the nearer end point.
                        let ds = p.distance_mm(self.start());
                        let de = p.distance_mm(self.end());
                        if ds <= de {
                            (0.0, FootAt::Start)
                        } else {
                            (1.0, FootAt::End)
                        }
                    }
                }
            }
        }
    }
}

fn clamp_fraction(u: f64) -> (f64, FootAt) {
    if u <= 0.0 {
        (0.0, FootAt::Start)
    } else if u >= 1.0 {
        (1.0, FootAt::End)
    } else {
        (u, FootAt::Interior)
    }
}

fn shape_length_mm(shape: &PieceShape) -> f64 {
    match *shape {
        PieceShape::Line { from, to } => from.distance_mm(to),
        PieceShape::Arc {
            radius_mm,
            sweep_rad,
            ..
        } => radius_mm.abs() * sweep_rad.abs(),
    }
}

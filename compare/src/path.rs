//! The commanded path as a streaming window of pieces, and the signed contour distance to it.
//!
//! Pieces are pushed in program order as the G-code is read and dropped once the executing
//! piece is more than `behind` pieces past them, so memory stays flat. A query searches only the
//! pieces from `current - behind` to `current + ahead` (O(behind + ahead) = O(1) per sample).
//!
//! Sign convention: the contour distance is positive when the point lies to the LEFT of the
//! direction of travel. Where the nearest point is a shared vertex of two consecutive pieces
//! (the query is outside a corner), the side is taken against the bisector of the two
//! tangents, the 2-D analogue of an angle-weighted pseudo-normal, so the sign stays consistent
//! around sharp corners.

use std::collections::VecDeque;

use super::piece::{Foot, FootAt, Piece};
use super::point::Point;

/// Two piece ends closer than this (mm) are one vertex for the side decision at a corner.
const VERTEX_JOIN_MM: f64 = 1e-6;

/// The nearest point of the commanded path to a query, with its side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContourFoot {
    /// Signed contour distance, mm: positive to the left of the direction of travel.
    pub signed_mm: f64,
    /// Nearest point on the commanded path.
    pub point: Point,
    /// Unit left normal of the path at `point` (the direction in which `signed_mm` is counted).
    pub normal: Point,
    /// Index of the piece the nearest point lies on.
    pub piece_index: u64,
}

/// A piece's nearest point while the search runs (squared distance, no tangent yet).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    at: FootAt,
    point: Point,
    d2_mm2: f64,
}

/// Streaming window over the commanded pieces.
#[derive(Debug, Clone)]
pub struct CommandedPath {
    pieces: VecDeque<Piece>,
    behind: u64,
    ahead: u64,
}

impl CommandedPath {
    /// A window that searches `behind` pieces before and `ahead` pieces after the current one.
    pub fn new(behind: usize, ahead: usize) -> Self {
        Self {
            pieces: VecDeque::new(),
            behind: behind as u64,
            ahead: ahead as u64,
        }
    }

    /// Appends a piece; its index must follow the last one pushed.
    pub fn push(&mut self, piece: Piece) {
        debug_assert!(self
            .pieces
            .back()
            .is_none_or(|last| last.index + 1 == piece.index));
        self.pieces.push_back(piece);
    }

    /// Number of pieces held (bounded by the window plus what the producer pushed ahead).
    pub fn len(&self) -> usize {
        self.pieces.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    /// The piece with this index, if it is still held.
    pub fn get(&self, index: u64) -> Option<&Piece> {
        let front = self.pieces.front()?.index;
        let pos = index.checked_sub(front)?;
        self.pieces.get(usize::try_from(pos).ok()?)
    }

    /// Drops the pieces the window can no longer reach once `current` is executing.
    pub fn advance_to(&mut self, current: u64) {
        let keep_from = current.saturating_sub(self.behind);
        while self.pieces.front().is_some_and(|p| p.index < keep_from) {
            self.pieces.pop_front();
        }
    }

    /// Signed distance from `p` to the nearest commanded point among the pieces near `current`;
    /// `None` when the window holds no piece with XY extent.
    pub fn nearest(&self, p: Point, current: u64) -> Option<ContourFoot> {
        let lo = current.saturating_sub(self.behind);
        let hi = current.saturating_add(self.ahead);
        // Candidates by squared distance only; the tangent is computed for the winner.
        let mut best: Option<(&Piece, Candidate)> = None;
        for piece in self
            .pieces
            .iter()
            .filter(|pc| pc.index >= lo && pc.index <= hi && !pc.is_degenerate())
        {
            let (point, at) = piece.nearest_point(p);
            let d = p.minus(point);
            let foot = Candidate {
                at,
                point,
                d2_mm2: d.dot(d),
            };
            // Ties (a shared vertex, the two ends of a closed loop) go to the piece nearest in
            // the program to the executing one.
            let better = best.is_none_or(|(bp, b)| {
                let tie_mm2 = 1e-12 * (1.0 + b.d2_mm2);
                foot.d2_mm2 < b.d2_mm2 - tie_mm2
                    || (foot.d2_mm2 <= b.d2_mm2 + tie_mm2
                        && piece.index.abs_diff(current) < bp.index.abs_diff(current))
            });
            if better {
                best = Some((piece, foot));
            }
        }
        let (piece, c) = best?;
        let foot = Foot {
            point: c.point,
            tangent: piece.tangent_at_point(c.point),
            distance_mm: c.d2_mm2.sqrt(),
            at: c.at,
        };
        let tangent = self.side_tangent(piece, &foot, lo, hi);
        let normal = tangent.left_normal();
        let side = normal.dot(p.minus(foot.point));
        let signed_mm = if side < 0.0 {
            -foot.distance_mm
        } else {
            foot.distance_mm
        };
        Some(ContourFoot {
            signed_mm,
            point: foot.point,
            normal,
            piece_index: piece.index,
        })
    }

    /// The direction against which the side is decided: the piece's own tangent, or at a
    /// vertex shared with the neighbouring piece, the bisector of both tangents.
    fn side_tangent(&self, piece: &Piece, foot: &Foot, lo: u64, hi: u64) -> Point {
        let neighbour = match foot.at {
            FootAt::Interior => None,
            FootAt::End => self
                .next_with_extent(piece.index, hi)
                .filter(|n| n.start().distance_mm(foot.point) < VERTEX_JOIN_MM)
                .map(|n| n.tangent_at(0.0)),
            FootAt::Start => self
                .previous_with_extent(piece.index, lo)
                .filter(|n| n.end().distance_mm(foot.point) < VERTEX_JOIN_MM)
                .map(|n| n.tangent_at(1.0)),
        };
        match neighbour {
            Some(t) => {
                let bisector = foot.tangent.plus(t);
                if bisector.norm_mm() > 1e-9 {
                    bisector.unit()
                } else {
                    foot.tangent
                }
            }
            None => foot.tangent,
        }
    }

    fn next_with_extent(&self, index: u64, hi: u64) -> Option<&Piece> {
        (index + 1..=hi)
            .map_while(|i| self.get(i))
            .find(|p| !p.is_degenerate())
    }

    fn previous_with_extent(&self, index: u64, lo: u64) -> Option<&Piece> {
        (lo..index)
            .rev()
            .map_while(|i| self.get(i))
            .find(|p| !p.is_degenerate())
    }
}

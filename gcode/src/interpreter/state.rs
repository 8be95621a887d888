//! The modal state carried from line to line, and the slicer annotations in force.

use crate::annotation::{parse_annotation, Annotation};
use crate::command::{Feature, Position};
use crate::options::EMode;

use super::{Interpreter, MM_PER_INCH};

/// Evidence for the E-mode warning on files that never state M82/M83.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct EModeEvidence {
    /// Extruding-or-retracting XY moves seen under assumed absolute E.
    pub(super) xy_e_moves: u32,
    /// Of those, moves whose E went backwards (a relative file read as absolute does this on
    /// about every other move; a real absolute file only on wipes).
    pub(super) backward_moves: u32,
    /// Moves under assumed relative E whose E step is far too big for their length.
    pub(super) huge_steps: u32,
    pub(super) warned: bool,
}

/// The modal state carried from line to line (`Copy`: each line works on a copy, which is
/// kept only when the line has no error).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct State {
    pub(super) position: Position,
    pub(super) inches: bool,
    pub(super) relative_xyz: bool,
    /// M82/M83 as stated by the file, `None` until then.
    pub(super) e_mode: Option<EMode>,
    pub(super) feed_mm_s: Option<f64>,
    /// Motion mode for lines of bare axis words: 0, 1, 2 or 3.
    pub(super) motion: Option<u8>,
    pub(super) tool: u32,
    /// Units of the moves made so far, `None` before the first move.
    pub(super) moves_in_inches: Option<bool>,
    pub(super) evidence: EModeEvidence,
    pub(super) z_layers: ZLayers,
}

/// Layers from Z in a file without any layer marker (kept in [`State`] because move lines
/// change it): the first deposition opens layer 0 at its end Z; a deposition move ending more
/// than [`crate::LAYER_Z_RISE_MM`] above the current layer's Z opens the next layer.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ZLayers {
    pub(super) layer: u32,
    /// Z of the current layer, `None` before the first deposition.
    z_mm: Option<f64>,
}

impl ZLayers {
    pub(super) fn observe_deposition(&mut self, z_mm: f64) {
        if !z_mm.is_finite() {
            return;
        }
        match self.z_mm {
            None => self.z_mm = Some(z_mm),
            Some(z0) if z_mm > z0 + crate::command::LAYER_Z_RISE_MM => {
                self.layer = self.layer.saturating_add(1);
                self.z_mm = Some(z_mm);
            }
            Some(_) => {}
        }
    }
}

/// Slicer annotations in force, kept apart from [`State`] because they change only on
/// comment lines (and so need no copy per line).
#[derive(Debug, Clone, Default)]
pub(super) struct Tags {
    pub(super) feature: Feature,
    pub(super) layer: u32,
    pub(super) layer_marker_seen: bool,
    /// Unnumbered markers seen (`;LAYER_CHANGE`, or `;Z:` in a file with no other marker).
    unnumbered_markers: u32,
    /// The slicer's whole-print time estimate, s (the first one the file states).
    pub(super) time_estimate_s: Option<f64>,
}

impl Tags {
    /// Applies a slicer annotation found in a `;` comment.
    pub(super) fn apply(&mut self, comment: &[u8]) {
        match parse_annotation(comment) {
            Some(Annotation::Feature(name)) => {
                self.feature = Feature::from_bytes_lossy(name);
            }
            Some(Annotation::LayerChange(Some(n))) => {
                self.layer = n;
                self.layer_marker_seen = true;
            }
            Some(Annotation::LayerChange(None)) => {
                self.count_unnumbered_marker();
                self.layer_marker_seen = true;
            }
            Some(Annotation::LayerHeight) if !self.layer_marker_seen => {
                self.count_unnumbered_marker();
            }
            Some(Annotation::TimeEstimate(seconds)) => {
                self.time_estimate_s.get_or_insert(seconds);
            }
            _ => {}
        }
    }

    fn count_unnumbered_marker(&mut self) {
        self.layer = self.unnumbered_markers;
        self.unnumbered_markers = self.unnumbered_markers.saturating_add(1);
    }

    /// True once any marker set the layer (then Z does not).
    pub(super) fn marked(&self) -> bool {
        self.layer_marker_seen || self.unnumbered_markers > 0
    }
}

impl Interpreter {
    /// Mm per program unit.
    pub(super) fn unit(st: &State) -> f64 {
        if st.inches {
            MM_PER_INCH
        } else {
            1.0
        }
    }
}

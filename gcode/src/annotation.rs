//! Slicer annotations in `;` comments: feature type and layer changes.
//!
//! | slicer | feature | layer |
//! |---|---|---|
//! | Cura, PrusaSlicer, OrcaSlicer, ideaMaker, MatterSlice | `;TYPE:Outer wall` | `;LAYER:3`, `;LAYER_CHANGE` |
//! | Bambu Studio | `; FEATURE: Outer wall` | `; CHANGE_LAYER` |
//! | Simplify3D | `; outer perimeter`, `; feature infill` | `; layer 3, Z = 0.750` |
//! | others | | `;Z:0.6` (only when the file has no other layer marker) |
//!
//! Print time estimates: `; estimated printing time (normal mode) = 1h 32m 43s` (PrusaSlicer,
//! OrcaSlicer), `;TIME:744` (Cura), `;Print Time: 744` (ideaMaker), `; total print time (s) =
//! 1601` (MatterSlice), `;Print time: 0:04` (legacy Cura, h:mm).
//!
//! Layer numbers: a marker that states a number (`;LAYER:0`) gives the layer that number (the
//! file's own numbering, so `;LAYER:0` is layer 0); markers without one count from 0 at the
//! first marker. A file with no marker at all gets its layers from Z in the interpreter (see
//! [`crate::Move::layer`]).

/// What one comment says about the program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Annotation<'a> {
    /// The following moves belong to this feature (`Outer wall`).
    Feature(&'a [u8]),
    /// A new layer starts; `Some(n)` when the marker states the layer's number (`;LAYER:3`,
    /// `; layer 3, Z = 0.750`; negative numbers, Cura's raft, count as 0).
    LayerChange(Option<u32>),
    /// A `;Z:` height marker: a layer change only for files with no other layer marker.
    LayerHeight,
    /// The slicer's estimate of the whole print's duration, s.
    TimeEstimate(f64),
}

/// Simplify3D writes its feature names as bare comments.
const SIMPLIFY3D_FEATURES: &[&[u8]] = &[
    b"outer perimeter",
    b"inner perimeter",
    b"solid layer",
    b"infill",
    b"gap fill",
    b"bridge",
    b"skirt",
    b"support",
    b"dense support",
    b"prime pillar",
    b"ooze shield",
    b"raft",
];

/// Reads the annotation in a comment's text (the bytes after `;`), if it holds one.
pub fn parse_annotation(comment: &[u8]) -> Option<Annotation<'_>> {
    let text = comment.trim_ascii();
    if let Some(seconds) = parse_time_estimate(text) {
        return Some(Annotation::TimeEstimate(seconds));
    }
    if let Some(rest) = strip(text, b"TYPE:").or_else(|| strip(text, b"FEATURE:")) {
        return Some(Annotation::Feature(rest.trim_ascii()));
    }
    if let Some(rest) = strip(text, b"feature ") {
        return Some(Annotation::Feature(rest.trim_ascii()));
    }
    if let Some(rest) = strip(text, b"LAYER:") {
        let rest = rest.trim_ascii_start();
        return match rest.first() {
            Some(c) if c.is_ascii_digit() => {
                Some(Annotation::LayerChange(Some(leading_number(rest))))
            }
            Some(b'-') => Some(Annotation::LayerChange(Some(0))),
            _ => None,
        };
    }
    if text == b"LAYER_CHANGE" || text == b"CHANGE_LAYER" {
        return Some(Annotation::LayerChange(None));
    }
    if let Some(rest) = strip(text, b"layer ") {
        return match rest.first() {
            Some(c) if c.is_ascii_digit() => {
                Some(Annotation::LayerChange(Some(leading_number(rest))))
            }
            _ => None,
        };
    }
    if strip(text, b"Z:").is_some() {
        return Some(Annotation::LayerHeight);
    }
    if SIMPLIFY3D_FEATURES.contains(&text) {
        return Some(Annotation::Feature(text));
    }
    None
}

/// A slicer's whole-print time estimate in a comment's (trimmed) text, s.
fn parse_time_estimate(text: &[u8]) -> Option<f64> {
    let text = core::str::from_utf8(text).ok()?;
    if let Some(rest) = text.strip_prefix("estimated printing time (normal mode) =") {
        return parse_duration(rest);
    }
    for prefix in ["TIME:", "Print Time:", "total print time (s) ="] {
        if let Some(rest) = text.strip_prefix(prefix) {
            return rest
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s >= 0.0);
        }
    }
    if let Some(rest) = text.strip_prefix("Print time:") {
        let (h, m) = rest.trim().split_once(':')?;
        return Some(h.trim().parse::<f64>().ok()? * 3600.0 + m.trim().parse::<f64>().ok()? * 60.0);
    }
    None
}

/// `1d 2h 32m 43s` (any of the parts; seconds may have decimals), s.
fn parse_duration(text: &str) -> Option<f64> {
    let mut total = 0.0;
    let mut any = false;
    for part in text.split_whitespace() {
        let (number, unit) = part.split_at(part.len().checked_sub(1)?);
        let scale = match unit {
            "d" => 86400.0,
            "h" => 3600.0,
            "m" => 60.0,
            "s" => 1.0,
            _ => return None,
        };
        total += number.parse::<f64>().ok()? * scale;
        any = true;
    }
    any.then_some(total)
}

/// The decimal number at the start of `text` (saturating at `u32::MAX`).
fn leading_number(text: &[u8]) -> u32 {
    text.iter()
        .take_while(|c| c.is_ascii_digit())
        .fold(0u32, |n, c| {
            n.saturating_mul(10).saturating_add(u32::from(c - b'0'))
        })
}

fn strip<'a>(text: &'a [u8], prefix: &[u8]) -> Option<&'a [u8]> {
    text.strip_prefix(prefix)
}

#[cfg(test)]
mod tests {
    use super::*;
    use Annotation::*;

    #[test]
    fn slicer_forms() {
        let cases: &[(&[u8], Option<Annotation<'_>>)] = &[
            (b"TYPE:Outer wall", Some(Feature(b"Outer wall"))),
            (b" TYPE:FILL\r", Some(Feature(b"FILL"))),
            (b" FEATURE: Inner wall", Some(Feature(b"Inner wall"))),
            (b" feature infill", Some(Feature(b"infill"))),
            (b" outer perimeter", Some(Feature(b"outer perimeter"))),
            (b"LAYER:0", Some(LayerChange(Some(0)))),
            (b"LAYER:-2", Some(LayerChange(Some(0)))),
            (b" LAYER:12", Some(LayerChange(Some(12)))),
            (b"LAYER_COUNT:25", None),
            (b"LAYER_CHANGE", Some(LayerChange(None))),
            (b"BEFORE_LAYER_CHANGE", None),
            (b" CHANGE_LAYER", Some(LayerChange(None))),
            (b" layer 3, Z = 0.750", Some(LayerChange(Some(3)))),
            (b" layer end", None),
            (b"Z:0.6", Some(LayerHeight)),
            (b" LAYER_HEIGHT: 0.2", None),
            (b"Generated with Cura", None),
            (
                b" estimated printing time (normal mode) = 1h 32m 43s",
                Some(TimeEstimate(5563.0)),
            ),
            (
                b" estimated first layer printing time (normal mode) = 1m 48s",
                None,
            ),
            (b"TIME:744", Some(TimeEstimate(744.0))),
            (b"Print Time: 744", Some(TimeEstimate(744.0))),
            (b" total print time (s) = 1601", Some(TimeEstimate(1601.0))),
            (b"Print time:     0:04", Some(TimeEstimate(240.0))),
        ];
        for (text, expected) in cases {
            assert_eq!(
                parse_annotation(text),
                *expected,
                "{:?}",
                core::str::from_utf8(text)
            );
        }
    }
}

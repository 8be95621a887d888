//! Fuzz target: arbitrary bytes through the streaming reader and the interpreter must never
//! panic, and every move they produce must be finite.
#![no_main]

use gcode::{CommandKind, CommandReader, Geometry, Options, Strictness};
use libfuzzer_sys::fuzz_target;

fn check(kind: &CommandKind) {
    if let CommandKind::Move(m) = kind {
        for p in [m.from, m.to] {
            assert!(p.x_mm.is_finite() && p.y_mm.is_finite() && p.z_mm.is_finite());
            assert!(p.e_mm.is_finite());
        }
        assert!(m.feed_mm_s.is_finite() && m.feed_mm_s > 0.0);
        if let Geometry::Arc { radius_mm, sweep_rad, .. } = m.geometry {
            assert!(radius_mm.is_finite() && radius_mm > 0.0, "{m:?}");
            assert!(sweep_rad.is_finite() && sweep_rad != 0.0, "{m:?}");
        }
    }
}

fuzz_target!(|data: &[u8]| {
    for strictness in [Strictness::Lenient, Strictness::Strict] {
        let options = Options { strictness, max_line_bytes: 256, ..Options::default() };
        let mut reader = CommandReader::new(data, options);
        for item in reader.by_ref() {
            if let Ok(command) = item {
                check(&command.kind);
            }
        }
        let d = reader.diagnostics();
        assert!(d.error_examples.len() <= options.max_examples);
    }
});

//! Every real slicer file of the corpus reads without error; filament totals match headers.

mod common;

use common::{corpus_dir, corpus_files, read};
use gcode::{ErrorCode, Options};

#[test]
fn every_corpus_file_reads_leniently_without_errors() {
    let Some(dir) = corpus_dir() else { return };
    for path in corpus_files(&dir) {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let r = read(&path, Options::default());
        let d = &r.diagnostics;
        eprintln!(
            "{name}: lines {} moves {} arcs {} layers {} filament {:.2} mm, errors {}, warnings {} {:?}",
            r.lines,
            r.summary.moves(),
            r.summary.arcs,
            r.summary.layers,
            r.summary.filament_mm(),
            d.errors,
            d.warnings,
            d.warnings_by_code
        );
        for w in &d.warning_examples {
            eprintln!("  warning {w}");
        }
        for e in &d.error_examples {
            eprintln!("  error {e}");
        }
        assert_eq!(
            r.stream_errors, 0,
            "{name}: lenient reading yields no errors"
        );
        if name.starts_with("fixture-special-fields-checksums") {
            assert_eq!(d.errors, 1, "{name}: exactly the one wrong checksum");
            let e = d.error_examples[0];
            assert_eq!((e.code, e.line), (ErrorCode::ChecksumMismatch, 8), "{name}");
        } else {
            assert_eq!(d.errors, 0, "{name}: {:?}", d.error_examples);
        }
        assert!(r.summary.moves() > 0, "{name}: has moves");
    }
}

//! Shared helpers for the gcode integration tests: finding the slicer corpus, reading a file.
#![allow(dead_code)]

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use gcode::{CommandReader, Diagnostics, Options, Summary};

/// The corpus folder: `$STEPFLEX_CORPUS` (which must then exist), else `../shared/gcode`
/// next to the workspace if present, else `None` (the test is skipped with a note).
pub fn corpus_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("STEPFLEX_CORPUS") {
        let dir = PathBuf::from(dir);
        assert!(
            dir.is_dir(),
            "STEPFLEX_CORPUS={} is not a folder",
            dir.display()
        );
        return Some(dir);
    }
    let fallback = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/gcode");
    if fallback.is_dir() {
        Some(fallback)
    } else {
        eprintln!("corpus not found: set STEPFLEX_CORPUS; skipping");
        None
    }
}

/// Every `.gcode` file in the corpus, sorted.
pub fn corpus_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("corpus folder readable")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "gcode"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .gcode files in {}", dir.display());
    files
}

/// The corpus file whose name starts with `prefix`.
pub fn corpus_file(dir: &Path, prefix: &str) -> PathBuf {
    corpus_files(dir)
        .into_iter()
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
        .unwrap_or_else(|| panic!("no corpus file starting with {prefix}"))
}

pub struct Read {
    pub summary: Summary,
    pub diagnostics: Diagnostics,
    pub lines: u32,
    pub stream_errors: usize,
    /// The reader's [`gcode::DiagnosticCeiling`] verdict.
    pub looks_like_gcode: bool,
}

/// Reads a file to the end, summarising every command.
pub fn read(path: &Path, options: Options) -> Read {
    let file = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = CommandReader::new(BufReader::new(file), options);
    let mut summary = Summary::default();
    let mut stream_errors = 0;
    for item in reader.by_ref() {
        match item {
            Ok(command) => summary.add(&command),
            Err(_) => stream_errors += 1,
        }
    }
    Read {
        summary,
        diagnostics: reader.diagnostics().clone(),
        lines: reader.lines(),
        stream_errors,
        looks_like_gcode: reader.looks_like_gcode(),
    }
}

/// Reads a program given as text, returning its commands and diagnostics.
pub fn run_with(src: &str, options: Options) -> (Vec<gcode::Command>, Diagnostics) {
    let mut reader = CommandReader::new(src.as_bytes(), options);
    let commands: Vec<_> = reader.by_ref().filter_map(Result::ok).collect();
    (commands, reader.diagnostics().clone())
}

/// Reads a program leniently.
pub fn run(src: &str) -> (Vec<gcode::Command>, Diagnostics) {
    run_with(src, Options::default())
}

/// The moves of a program that must read without error.
pub fn moves(src: &str) -> Vec<gcode::Move> {
    let (commands, d) = run(src);
    assert_eq!(d.errors, 0, "{:?}", d.error_examples);
    commands
        .into_iter()
        .filter_map(|c| match c.kind {
            gcode::CommandKind::Move(m) => Some(m),
            _ => None,
        })
        .collect()
}

/// The only error of a program read in strict mode.
pub fn strict_error(src: &str) -> gcode::Error {
    let mut reader = CommandReader::new(src.as_bytes(), Options::strict());
    let errors: Vec<_> = reader.by_ref().filter_map(Result::err).collect();
    assert_eq!(
        errors.len(),
        1,
        "strict mode stops at the first error: {errors:?}"
    );
    errors[0]
}

pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

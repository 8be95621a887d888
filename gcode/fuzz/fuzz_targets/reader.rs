//! Fuzz target: the streaming `CommandReader` over a whole arbitrary file, read through a
//! `BufReader` of a small, input-chosen capacity (so that lines straddle buffer refills and
//! take the reader's slow path) and straight from memory; both must give the same commands,
//! errors, diagnostics, code counts and line/byte counts, and never panic.
#![no_main]

use std::io::BufReader;

use gcode::{CommandReader, Options, Strictness};
use libfuzzer_sys::fuzz_target;

/// Everything a read produces, as text (Debug, so that `-0.0` and `0.0` differ).
fn read<R: std::io::BufRead>(input: R, options: Options) -> Vec<String> {
    let mut reader = CommandReader::new(input, options);
    let mut out: Vec<String> = reader.by_ref().map(|item| format!("{item:?}")).collect();
    let d = reader.diagnostics();
    assert!(d.error_examples.len() <= options.max_examples);
    assert!(d.warning_examples.len() <= options.max_examples);
    assert!(u64::from(d.errors_in_first_lines) <= d.errors);
    out.push(format!("{:?} {:?} {:?}", d.errors, d.warnings, d.errors_by_code));
    out.push(format!("{:?} {:?}", d.error_examples, d.warning_examples));
    out.push(format!("{:?} {}", reader.code_counts().to_map(), reader.code_counts().total()));
    out.push(format!("{} {} {}", reader.lines(), reader.bytes(), reader.looks_like_gcode()));
    out
}

fuzz_target!(|data: &[u8]| {
    let Some((&first, file)) = data.split_first() else { return };
    let capacity = 1 + usize::from(first % 64);
    for strictness in [Strictness::Lenient, Strictness::Strict] {
        let options = Options { strictness, max_line_bytes: 96, ..Options::default() };
        let direct = read(file, options);
        let buffered = read(BufReader::with_capacity(capacity, file), options);
        assert_eq!(direct, buffered, "capacity {capacity}");
    }
});

//! Parse + interpret throughput (bytes/s) over the real slicer corpus, from memory.
//!
//! The corpus is found as the tests find it (`$STEPFLEX_CORPUS`, else `../shared/gcode`);
//! each file is read into memory first so that only the tokenizer, interpreter and reader
//! (line splitting, diagnostics, code counts) are measured. Run: `cargo bench -p gcode`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gcode::{CommandReader, Options};

fn corpus() -> Vec<PathBuf> {
    let dir = match std::env::var_os("STEPFLEX_CORPUS") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/gcode"),
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("corpus {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "gcode"))
        .collect();
    files.sort();
    files
}

/// Reads every command; returns a checksum so the work cannot be optimised away.
fn interpret(bytes: &[u8]) -> usize {
    let mut reader = CommandReader::new(bytes, Options::default());
    let mut n = 0;
    for command in reader.by_ref().flatten() {
        n += command.line as usize;
    }
    n + reader.diagnostics().warnings as usize
}

fn parse(c: &mut Criterion) {
    let mut group = c.benchmark_group("parse+interpret");
    for path in corpus() {
        let bytes = std::fs::read(&path).unwrap();
        if bytes.len() < 100_000 {
            continue; // the tiny fixtures measure only set-up
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        group.bench_function(name, |b| b.iter(|| interpret(black_box(&bytes))));
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = parse
}
criterion_main!(benches);

//! The Klipper dialect from G-code text to every step, counted: the PrusaSlicer and OrcaSlicer
//! arc-fitted files on the reference p00125 config (0.0125 mm X/Y steps, 50 MHz clock).
//! Klipper's own batch mode takes 1.47 s of CPU for the PrusaSlicer file and 7.0 s for the
//! OrcaSlicer file on the same configuration (issue 12).
//!
//! Corpus from `$STEPFLEX_CORPUS`, else `../shared/gcode` next to the workspace.

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use firmware_sim::{CountingSink, KlipperConfig, KlipperFirmware};

fn inputs() -> Vec<(String, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let corpus = std::env::var("STEPFLEX_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("../shared/gcode"));
    [
        "prusaslicer-2.7.4-screw-arcfit.gcode",
        "orcaslicer-2.3.0b2-arcfit.gcode",
    ]
    .iter()
    .filter_map(|n| {
        std::fs::read(corpus.join(n))
            .ok()
            .map(|b| (n.to_string(), b))
    })
    .collect()
}

/// `cfg/printer-p00125.cfg`: Klipper's defaults plus max_extrude_only_distance 1000 and
/// max_extrude_cross_section 50.
fn config() -> KlipperConfig {
    let mut c = KlipperConfig::cartesian_default();
    c.extruder.max_extrude_only_distance_mm = 1000.0;
    c.extruder.max_extrude_cross_section_mm2 = Some(50.0);
    c
}

/// One full run; returns the steps emitted.
fn run(text: &[u8], fw: &mut KlipperFirmware) -> u64 {
    *fw = KlipperFirmware::new(config());
    let mut sink = CountingSink::default();
    for command in gcode::CommandReader::new(text, gcode::Options::default()).flatten() {
        if fw.process(&command, &mut sink).is_err() {
            break;
        }
    }
    fw.finish(&mut sink);
    sink.steps.iter().sum()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("klipper_text_to_steps");
    group.sample_size(10);
    let mut fw: Box<KlipperFirmware> = Box::new(KlipperFirmware::new(config()));
    for (name, text) in inputs() {
        let steps = run(&text, &mut fw);
        group.throughput(Throughput::Elements(steps));
        group.bench_with_input(BenchmarkId::new("p00125", &name), &text, |b, text| {
            b.iter(|| run(text, &mut fw))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

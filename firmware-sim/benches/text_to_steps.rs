//! G-code text → interpreted commands → planned blocks → every step event individually
//! timed, for the two arc-fitted corpus files Klipper was timed on, at 0.150 mm and 0.0125 mm
//! (80 steps/mm) per X/Y step. Klipper's host in batch mode: about 2.7 s of CPU for
//! `prusaslicer-2.7.4-screw-arcfit.gcode` (4.3 M XY steps) and 8 s for
//! `orcaslicer-2.3.0b2-arcfit.gcode` (118 M XY steps) at 80 steps/mm.
//!
//! Corpus from `$STEPFLEX_CORPUS`, else `../shared/gcode` next to the workspace; without it the
//! example programs are used.

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use firmware_sim::{CountingSink, Firmware, MachineConfig, TravelLimitPolicy};

fn inputs() -> Vec<(String, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let corpus = std::env::var("STEPFLEX_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("../shared/gcode"));
    let named = [
        "prusaslicer-2.7.4-screw-arcfit.gcode",
        "orcaslicer-2.3.0b2-arcfit.gcode",
    ];
    let mut out: Vec<(String, Vec<u8>)> = named
        .iter()
        .filter_map(|n| {
            std::fs::read(corpus.join(n))
                .ok()
                .map(|b| (n.to_string(), b))
        })
        .collect();
    if out.is_empty() {
        for n in ["circle.gcode", "rectangle.gcode"] {
            if let Ok(b) = std::fs::read(root.join("examples/gcode").join(n)) {
                out.push((n.to_string(), b));
            }
        }
    }
    out
}

fn config(step_mm: f64) -> MachineConfig {
    let mut c = MachineConfig::modern_cartesian();
    c.axes[0].step_mm = step_mm;
    c.axes[1].step_mm = step_mm;
    c.travel_limit_policy = TravelLimitPolicy::Off;
    c
}

/// One full run; returns the steps emitted.
fn run(text: &[u8], config: &MachineConfig) -> u64 {
    let reader = gcode::CommandReader::new(text, gcode::Options::default());
    let mut fw: Firmware = Firmware::new(*config);
    let mut sink = CountingSink::default();
    for command in reader.flatten() {
        if fw.process(&command, &mut sink).is_err() {
            break;
        }
    }
    fw.finish(&mut sink);
    sink.steps.iter().sum()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("text_to_steps");
    group.sample_size(10);
    for (name, text) in inputs() {
        for (label, step_mm) in [("0.150mm", 0.150), ("0.0125mm", 0.0125)] {
            let cfg = config(step_mm);
            let steps = run(&text, &cfg);
            group.throughput(Throughput::Elements(steps));
            group.bench_with_input(BenchmarkId::new(label, &name), &text, |b, text| {
                b.iter(|| run(text, &cfg))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

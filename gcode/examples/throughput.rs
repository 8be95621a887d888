//! Parse + interpret throughput of one file, from memory: `cargo run --release -p gcode
//! --example throughput -- FILE [ITERATIONS]`. Prints bytes, iterations and wall-clock MB/s;
//! run it under `perf stat -e task-clock` for CPU-time figures on a loaded machine.

use std::time::Instant;

use gcode::{CommandReader, Options};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: throughput FILE [ITERATIONS]");
    let iterations: u32 = args.next().map_or(20, |n| n.parse().expect("ITERATIONS"));
    let bytes = std::fs::read(&path).expect("readable file");
    let start = Instant::now();
    let mut commands = 0u64;
    for _ in 0..iterations {
        let reader = CommandReader::new(&bytes[..], Options::default());
        commands += reader.flatten().count() as u64;
    }
    let seconds = start.elapsed().as_secs_f64();
    let total = bytes.len() as f64 * f64::from(iterations);
    println!(
        "{path}: {} bytes x {iterations}, {commands} commands, {:.1} MB/s wall",
        bytes.len(),
        total / seconds / 1e6
    );
}

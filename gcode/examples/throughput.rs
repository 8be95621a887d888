//! Parse + interpret throughput of one file, from memory: `cargo run --release -p gcode
//! --example throughput -- FILE [ITERATIONS] [reader|interpret|tokenize]` (the stage measured:
//! the whole `CommandReader`, the interpreter on pre-split lines, or the tokenizer alone). Prints bytes, iterations and wall-clock MB/s;
//! run it under `perf stat -e task-clock` for CPU-time figures on a loaded machine.

use std::time::Instant;

use gcode::{tokenize, CommandReader, Interpreter, LineOutput, Options, Words};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: throughput FILE [ITERATIONS]");
    let iterations: u32 = args.next().map_or(20, |n| n.parse().expect("ITERATIONS"));
    let stage = args.next().unwrap_or_else(|| "reader".to_owned());
    let bytes = std::fs::read(&path).expect("readable file");
    let start = Instant::now();
    let mut commands = 0u64;
    for _ in 0..iterations {
        match stage.as_str() {
            "reader" => {
                let reader = CommandReader::new(&bytes[..], Options::default());
                commands += reader.flatten().count() as u64;
            }
            "interpret" => {
                let mut interp = Interpreter::new(Options::default());
                let mut out = LineOutput::default();
                for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
                    if interp.interpret_line(line, i as u32 + 1, &mut out).is_ok() {
                        commands += out.commands.len() as u64;
                    }
                }
            }
            "tokenize" => {
                let mut words = Words::new();
                for line in bytes.split(|&b| b == b'\n') {
                    if tokenize(line, &mut words).is_ok() {
                        commands += words.len() as u64;
                    }
                }
            }
            other => panic!("unknown stage {other}"),
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let total = bytes.len() as f64 * f64::from(iterations);
    println!(
        "{path}: {} bytes x {iterations}, {commands} commands, {:.1} MB/s wall",
        bytes.len(),
        total / seconds / 1e6
    );
}

//! Runs the paper's Fig. 8 grid (4 beam diameters × 4 speeds × 4 supports, ten turns each) and
//! prints the maximum deviation of each case and the total wall time, on one thread and then
//! spread over the available cores (std threads, one case per task).
//!
//! `cargo run --release -p plant --example paper_grid [abrupt|ramp] [elements_per_beam]`

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use plant::{circle_experiment, CircleSpec, MechanismSpec, StartUp};

fn main() -> Result<(), plant::PlantError> {
    let args: Vec<String> = std::env::args().collect();
    let start_up = match args.get(1).map(String::as_str) {
        Some("ramp") => StartUp::Ramp,
        _ => StartUp::Abrupt,
    };
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let diameters_m = [0.005, 0.010, 0.015, 0.020];
    let speeds_m_s = [0.005, 0.010, 0.020, 0.050];
    let supports: [(&str, Option<f64>); 4] = [
        ("rigid", None),
        ("2970 kN/m", Some(2970e3)),
        ("297 kN/m", Some(297e3)),
        ("29.7 kN/m", Some(29.7e3)),
    ];
    let t0 = Instant::now();
    let mut steps = 0usize;
    println!("start-up {start_up:?}, {n} element(s) per beam; max |deviation| all / after first turn, µm; peaks/rev");
    for (name, k) in supports {
        println!("support {name}");
        for d in diameters_m {
            let mut line = format!("  Ø{:>2} mm:", d * 1e3);
            for v in speeds_m_s {
                let mech = match k {
                    None => MechanismSpec::paper_rigid(d),
                    Some(k) => MechanismSpec::paper_flexible(d, k),
                }
                .with_elements_per_beam(n);
                let mut spec = CircleSpec::paper(mech, v);
                spec.start_up = start_up;
                let r = circle_experiment(&spec)?;
                steps += r.time_s.len() - 1;
                line += &format!(
                    "  {:>3} mm/s {:>9.5} /{:>9.5} ({:.1})",
                    v * 1e3,
                    r.max_abs_deviation_m * 1e6,
                    r.max_abs_deviation_after_first_turn_m * 1e6,
                    r.peaks_per_revolution
                );
            }
            println!("{line}");
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "64 cases, {steps} steps, wall {wall:.3} s on one thread ({:.2} µs/step)",
        wall / steps as f64 * 1e6
    );

    // The same grid over all cores.
    let cases: Vec<(MechanismSpec, f64)> = supports
        .iter()
        .flat_map(|(_, k)| diameters_m.iter().map(move |&d| (*k, d)))
        .map(|(k, d)| {
            match k {
                None => MechanismSpec::paper_rigid(d),
                Some(k) => MechanismSpec::paper_flexible(d, k),
            }
            .with_elements_per_beam(n)
        })
        .flat_map(|m| speeds_m_s.iter().map(move |&v| (m, v)))
        .collect();
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let next = AtomicUsize::new(0);
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(m, v)) = cases.get(i) else { break };
                let mut spec = CircleSpec::paper(m, v);
                spec.start_up = start_up;
                circle_experiment(&spec).expect("grid case");
            });
        }
    });
    println!(
        "64 cases on {threads} threads: wall {:.3} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

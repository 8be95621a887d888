//! Issue 12, whole files: the three slicer files of `reference.json` (`files`) at the p00125
//! and p015 configs; per-stepper step totals within 0.01 % of Klipper's and the print time
//! within 0.1 %. About 140 M steps in all; run it in release (`cargo test -p firmware-sim
//! --release --test klipper_corpus`), where it takes well under a minute of CPU.

mod klipper;

use firmware_sim::CountingSink;
use klipper::*;

#[test]
fn klipper_slicer_files_match_klipper_totals_and_print_time() {
    let Some(dir) = data_dir("STEPFLEX_KLIPPER", "../shared/klipper") else {
        return;
    };
    let Some(corpus) = data_dir("STEPFLEX_CORPUS", "../shared/gcode") else {
        return;
    };
    let reference = reference(&dir);
    let mut failures = Vec::new();
    for (file, runs) in reference["files"].as_object().unwrap() {
        let path = corpus.join(format!("{file}.gcode"));
        let text = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for (cfg, r) in runs.as_object().unwrap() {
            let name = format!("{file}.{cfg}");
            if std::env::var("KLIPPER_ONLY").is_ok_and(|f| !name.contains(&f)) {
                continue;
            }
            let config = reference_config(&dir, cfg);
            let t = std::time::Instant::now();
            let (sink, stats, k) =
                run_klipper(text.clone(), config, f64::INFINITY, CountingSink::default());
            let pt = r["print_time_s"].as_f64().unwrap();
            println!(
                "{name}: print time {:.3} s (Klipper {pt:.3}), {:.2} s wall, {:?}",
                stats.print_time_s,
                t.elapsed().as_secs_f64(),
                k
            );
            if ((stats.print_time_s - pt) / pt).abs() > 0.001 {
                failures.push(format!(
                    "{name}: print time {:.3} vs {pt:.3}",
                    stats.print_time_s
                ));
            }
            for (i, s) in STEPPERS.iter().enumerate() {
                let total = r["steps"][s]["total"].as_u64().unwrap();
                let net = r["steps"][s]["net"].as_i64().unwrap();
                let ours = sink.steps[i];
                let rel = (ours as f64 - total as f64).abs() / (total as f64).max(1.0);
                println!(
                    "  {s:<9} total {ours:>9} Klipper {total:>9} ({:+.5} %)  net {:>7} Klipper {net:>7}",
                    100.0 * (ours as f64 - total as f64) / (total as f64).max(1.0),
                    sink.net_steps[i]
                );
                if rel > 0.0001 {
                    failures.push(format!("{name} {s}: total {ours} vs {total}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

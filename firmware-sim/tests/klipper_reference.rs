//! Issue 12: the Klipper dialect reproduces Klipper's steps. For every synthetic program ×
//! config in the reference folder (`$STEPFLEX_KLIPPER`, see `klipper/mod.rs` for how it is
//! found) and the first 2000 moves of the PrusaSlicer file, this checks against Klipper's own
//! trace: per-stepper totals within 2 steps, every paired step in the same direction, and,
//! after removing one constant offset per run, 99.9 % of steps within 30 µs of Klipper's and
//! none beyond 100 µs; and the print time within 0.1 %.
//!
//! Pairing: Klipper's n-th step of a stepper is paired with ours by walking both sequences in
//! order; where the directions disagree, a step immediately undone on one side is the
//! step+dir+step pair stepcompress's SDS filter drops, and it is skipped on that side (see
//! `compare_stepper`). The offset is the median error of the run: stepcompress emits each step
//! up to 25 µs early and never late, so Klipper's times sit slightly before ours.

mod klipper;

use klipper::*;

struct Run {
    name: String,
    failures: Vec<String>,
}

fn check_run(
    name: &str,
    ours: &StepRecorder,
    theirs: &[Vec<Step>; 4],
    print_time: Option<(f64, f64)>,
) -> Run {
    let mut failures = Vec::new();
    let comps: Vec<StepperComparison> = (0..4)
        .map(|i| compare_stepper(&ours.steps[i], &theirs[i]))
        .collect();
    let offset = median_offset(&comps.iter().collect::<Vec<_>>());
    println!("{name}: offset {:.2} µs", offset as f64 / 50.0);
    for (i, c) in comps.iter().enumerate() {
        let t = timing(c, offset, 50e6);
        println!(
            "  {:<9} ours {:>8} klipper {:>8} paired {:>8} sds-only-ours {:>4} sds-only-klipper {:>4} dir-mismatch {:>4} within30 {:.5} >100µs {:>5} worst {:>9.2} µs at line {}",
            STEPPERS[i], c.ours, c.theirs, c.paired, c.pairs_only_ours, c.pairs_only_theirs,
            c.direction_mismatches, t.within_30us, t.beyond_100us, t.worst_us, t.worst_line
        );
        if (c.ours as i64 - c.theirs as i64).abs() > 2 {
            failures.push(format!(
                "{name} {}: total {} vs {}",
                STEPPERS[i], c.ours, c.theirs
            ));
        }
        if c.direction_mismatches > 0 {
            failures.push(format!(
                "{name} {}: {} direction mismatches",
                STEPPERS[i], c.direction_mismatches
            ));
        }
        if t.within_30us < 0.999 || t.beyond_100us > 0 {
            failures.push(format!(
                "{name} {}: {:.4} % within 30 µs, {} beyond 100 µs, worst {:.1} µs at line {}",
                STEPPERS[i],
                100.0 * t.within_30us,
                t.beyond_100us,
                t.worst_us,
                t.worst_line
            ));
        }
    }
    if ours.order_violations > 0 {
        failures.push(format!(
            "{name}: {} steps out of tick order",
            ours.order_violations
        ));
    }
    if let Some((ours_s, theirs_s)) = print_time {
        println!("  print time {ours_s:.4} s, Klipper {theirs_s:.3} s");
        if ((ours_s - theirs_s) / theirs_s).abs() > 0.001 {
            failures.push(format!(
                "{name}: print time {ours_s:.4} s vs {theirs_s:.3} s"
            ));
        }
    }
    Run {
        name: name.to_string(),
        failures,
    }
}

fn filter_matches(name: &str) -> bool {
    std::env::var("KLIPPER_ONLY").map_or(true, |f| name.contains(&f))
}

#[test]
fn klipper_synthetic_programs_match_klipper_step_by_step() {
    let Some(dir) = data_dir("STEPFLEX_KLIPPER", "../shared/klipper") else {
        return;
    };
    let reference = reference(&dir);
    let mut runs = Vec::new();
    for program in ["corners", "arcs", "limits", "extrude"] {
        for cfg in ["p00125", "p00125-shaper", "corexy-p00125"] {
            let name = format!("{program}.{cfg}");
            if !filter_matches(&name) {
                continue;
            }
            let r = &reference["programs"][program][cfg];
            let config = reference_config(&dir, cfg);
            let text = std::fs::read(dir.join(format!("programs/{program}.gcode"))).unwrap();
            let theirs = read_trace(&dir.join(r["trace"].as_str().unwrap()), u64::MAX);
            let (ours, stats, _) =
                run_klipper(text, config, f64::INFINITY, StepRecorder::default());
            let pt = r["print_time_s"].as_f64().unwrap();
            runs.push(check_run(
                &name,
                &ours,
                &theirs,
                Some((stats.print_time_s, pt)),
            ));
        }
    }
    let failures: Vec<String> = runs.iter().flat_map(|r| r.failures.clone()).collect();
    println!("{} runs, {} failures", runs.len(), failures.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn klipper_prusaslicer_first_2000_moves_match_klipper_step_by_step() {
    let Some(dir) = data_dir("STEPFLEX_KLIPPER", "../shared/klipper") else {
        return;
    };
    let Some(corpus) = data_dir("STEPFLEX_CORPUS", "../shared/gcode") else {
        return;
    };
    if !filter_matches("prusaslicer") {
        return;
    }
    let reference = reference(&dir);
    let f = &reference["files"]["prusaslicer-2.7.4-screw-arcfit"]["p00125"]["first2000moves"];
    let cut = f["cut_clock"].as_u64().unwrap();
    let cut_s = cut as f64 / 50e6;
    let theirs = read_trace(&dir.join(f["trace"].as_str().unwrap()), cut);
    let text = std::fs::read(corpus.join("prusaslicer-2.7.4-screw-arcfit.gcode")).unwrap();
    let config = reference_config(&dir, "p00125");
    let (mut ours, _, _) = run_klipper(text, config, cut_s + 5.0, StepRecorder::default());
    for s in ours.steps.iter_mut() {
        s.retain(|s| s.tick <= cut);
    }
    let run = check_run("prusaslicer first 2000 moves", &ours, &theirs, None);
    assert!(
        run.failures.is_empty(),
        "{}: {}",
        run.name,
        run.failures.join("\n")
    );
}

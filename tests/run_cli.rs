//! End-to-end tests of `stepflex run` (issue 5): the full pipeline on the default machine.

mod common;
use common::{example, run_json, stepflex, temp_dir, with_stdin};
use std::path::{Path, PathBuf};

fn f(v: &serde_json::Value, path: &str) -> f64 {
    let mut node = v;
    for key in path.split('.') {
        node = &node[key];
    }
    node.as_f64()
        .unwrap_or_else(|| panic!("{path} is not a number: {node}"))
}

/// Per-axis bound of |nut − planned| for a second-order nut following steps of length Δ:
/// the stepped position is within Δ/2 of the plan, and after each step the nut overshoots the
/// new stepped position by at most M_p·Δ, M_p = exp(−ζπ/√(1−ζ²)); the ringing of earlier steps
/// has decayed by exp(−ζω·T) at the step interval T ≥ 1/(max step rate).
fn nut_bound_per_axis_mm(step_mm: f64, zeta: f64, f_n_hz: f64, max_rate_hz: f64) -> f64 {
    let overshoot = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    let residual = (-zeta * 2.0 * std::f64::consts::PI * f_n_hz / max_rate_hz).exp();
    step_mm * (0.5 + overshoot * (1.0 + residual))
}

#[test]
fn circle_on_the_default_machine_keeps_every_step_and_is_bounded_by_quantisation() {
    let s = run_json(&[example("circle.gcode").to_str().unwrap(), "-q"]);
    // Backpressure, never loss.
    assert_eq!(s["steps_sent"], s["steps_received"]);
    let total: u64 = ["x", "y", "z", "e"]
        .iter()
        .map(|a| s["steps"][a].as_u64().unwrap())
        .sum();
    assert_eq!(s["steps_sent"].as_u64().unwrap(), total);
    // Net X/Y steps of ten circles plus the travel from home: 160/0.15 and 150/0.15 out, and the
    // circles return to the start, so at least that many steps were made.
    assert!(s["steps"]["x"].as_u64().unwrap() >= 1066 + 10 * 266);
    // Print time (constant-speed firmware): 10 turns of 20π mm and the 219.3 mm travel from
    // home at 10 mm/s, plus the Z moves (0.2 mm down, 4.8 mm up) at F300 = 5 mm/s.
    let print_time_s = f(&s, "print_time_s");
    let z_s = (0.2 + 4.8) / 5.0;
    let expected = (10.0 * 20.0 * std::f64::consts::PI + (160f64.hypot(150.0))) / 10.0 + z_s;
    assert!(
        (print_time_s - expected).abs() < 0.01,
        "print time {print_time_s} s vs {expected} s"
    );

    // The stepped path is within half a step (per axis) of the plan, plus one tick of motion.
    let half_step_vector_mm = 0.075 * 2f64.sqrt() + 10.0e-6;
    let quantisation = f(&s, "budget_mm.quantisation.max");
    assert!(
        quantisation <= half_step_vector_mm,
        "stepped − planned = {quantisation} mm exceeds half a step"
    );
    assert!(
        quantisation > 0.05,
        "150 µm steps must show: {quantisation}"
    );

    // With quantisation the head's contour error is dominated by the steps and bounded by them.
    let head = f(&s, "contour_error_mm.deposition.head.max");
    let bound = nut_bound_per_axis_mm(0.150, 0.15, 230.0, 66.7) * 2f64.sqrt();
    assert!(
        head <= bound,
        "head contour error {head} mm above the bound {bound} mm"
    );
    assert!(
        head > 0.075,
        "head contour error {head} mm should show the steps"
    );
    let structure = f(&s, "budget_mm.structure.max");
    assert!(
        structure < 0.01 * head,
        "structure {structure} mm is not small beside the steps"
    );
    // The real-time factor is reported and positive.
    assert!(f(&s, "realtime_factor") > 0.0);
}

#[test]
fn rectangle_runs_end_to_end() {
    let s = run_json(&[example("rectangle.gcode").to_str().unwrap(), "-q"]);
    assert_eq!(s["steps_sent"], s["steps_received"]);
    // Three loops of 120 mm at 10 mm/s, the travel to (130, 140) from home, Z moves at 5 mm/s.
    let expected = (3.0 * 120.0 + 130f64.hypot(140.0)) / 10.0 + (0.2 + 4.8) / 5.0;
    let t = f(&s, "print_time_s");
    assert!((t - expected).abs() < 1e-6, "print time {t} vs {expected}");
    assert_eq!(s["moves"].as_u64().unwrap(), 2 + 12 + 1);
}

fn short_program(dir: &Path) -> PathBuf {
    let path = dir.join("short.gcode");
    std::fs::write(
        &path,
        "G21\nG90\nM83\nG28\nG1 X6 Y3 F600\nG1 X9 Y9 E0.2\nG1 X3 Y12 E0.2\nG4 P200\nG1 X6 Y6 F600\n",
    )
    .unwrap();
    path
}

fn without_wall_fields(mut v: serde_json::Value) -> serde_json::Value {
    let obj = v.as_object_mut().unwrap();
    for key in [
        "wall_s",
        "realtime_factor",
        "steps_per_s",
        "pacing",
        "input",
    ] {
        obj.remove(key);
    }
    v
}

#[test]
fn paced_run_takes_real_time_and_gives_identical_output() {
    let dir = temp_dir("pace");
    let program = short_program(&dir);
    let free_dir = dir.join("free");
    let paced_dir = dir.join("paced");
    let free = run_json(&[
        program.to_str().unwrap(),
        "-q",
        "--out",
        free_dir.to_str().unwrap(),
    ]);
    let paced = run_json(&[
        program.to_str().unwrap(),
        "-q",
        "--pace",
        "1",
        "--out",
        paced_dir.to_str().unwrap(),
    ]);
    let simulated_s = f(&paced, "simulated_s");
    let wall_s = f(&paced, "wall_s");
    assert!(simulated_s > 2.0, "program too short: {simulated_s} s");
    assert!(
        (wall_s - simulated_s).abs() <= 0.1 * simulated_s,
        "paced wall time {wall_s} s vs simulated {simulated_s} s"
    );
    assert!(
        f(&free, "wall_s") < 0.5 * simulated_s,
        "free run is not faster"
    );
    // Bit-identical results: the trace byte for byte, the summary but for wall-clock fields.
    let trace_free = std::fs::read(free_dir.join("trace.csv")).unwrap();
    let trace_paced = std::fs::read(paced_dir.join("trace.csv")).unwrap();
    assert!(trace_free.len() > 1000);
    assert!(trace_free == trace_paced, "paced and free traces differ");
    assert_eq!(without_wall_fields(free), without_wall_fields(paced));
}

fn assert_clean_failure(args: &[&str], out_dir: &Path, needle: &str) {
    let out = stepflex().arg("run").args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    assert!(
        lines[0].contains(needle),
        "{args:?}: '{}' lacks '{needle}'",
        lines[0]
    );
    let left: Vec<_> = std::fs::read_dir(out_dir.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(left.is_empty(), "staging left behind: {left:?}");
    assert!(
        !out_dir.exists() || std::fs::read_dir(out_dir).unwrap().next().is_none(),
        "{args:?} wrote into {}",
        out_dir.display()
    );
}

#[test]
fn bad_input_exits_2_with_one_line_and_writes_nothing() {
    let dir = temp_dir("bad");
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let malformed = dir.join("malformed.gcode");
    std::fs::write(&malformed, "G21\nG1 X10 F600\nG1 X1.2.3\nG1 X20\n").unwrap();
    let circle = example("circle.gcode");
    let circle = circle.to_str().unwrap();
    assert_clean_failure(
        &[malformed.to_str().unwrap(), "--strict", "--out", out_s],
        &out,
        "malformed.gcode",
    );
    assert_clean_failure(
        &["/no/such/file.gcode", "--out", out_s],
        &out,
        "/no/such/file.gcode",
    );
    assert_clean_failure(
        &[circle, "--machine", "no-such-machine", "--out", out_s],
        &out,
        "no-such-machine",
    );
    assert_clean_failure(
        &[circle, "--set", "beams.diameter_mm=-3", "--out", out_s],
        &out,
        "beams.diameter_mm",
    );
    assert_clean_failure(
        &[circle, "--set", "beams.colour=3", "--out", out_s],
        &out,
        "beams.colour",
    );
    // A move outside the travel range stops the run naming the line (soft limits).
    let outside = dir.join("outside.gcode");
    std::fs::write(&outside, "G21\nG90\nG28\nG1 X500 F600\n").unwrap();
    assert_clean_failure(&[outside.to_str().unwrap(), "--out", out_s], &out, "line 4");
}

#[test]
fn stdin_is_read_with_a_dash() {
    let out = with_stdin(
        &["run", "-", "--json", "-q", "--ideal"],
        b"G21\nG90\nG28\nG1 X3 Y3 F600\n",
    );
    assert!(out.status.success());
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["steps"]["x"].as_u64().unwrap(), 20);
    assert_eq!(s["steps"]["y"].as_u64().unwrap(), 20);
}

#[test]
fn a_nut_ringing_past_the_beam_end_is_held_there_and_counted() {
    // Back to X0 (the end of the central beam in the default frame): the nut overshoots the
    // last step by M_p·Δ and would leave the beam; the run goes on, the samples are counted.
    let dir = temp_dir("clamp");
    let program = dir.join("home.gcode");
    std::fs::write(&program, "G21\nG90\nG28\nG1 X0.6 F600\nG1 X0\nG4 P100\n").unwrap();
    let out = stepflex()
        .args(["run", program.to_str().unwrap(), "--json", "-q"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(s["contact_clamped_samples"].as_u64().unwrap() > 0);
    assert!(String::from_utf8_lossy(&out.stderr).contains("beyond a beam end"));
}

#[test]
fn homing_without_travel_puts_the_nut_where_the_firmware_says() {
    // G28 mid-program: the firmware's position becomes 0 without travel; the nuts must follow,
    // or the stepped path would sit 30 mm away from the plan for the rest of the run.
    let dir = temp_dir("home");
    let program = dir.join("rehome.gcode");
    std::fs::write(
        &program,
        "G21\nG90\nM83\nG28\nG1 X30 Y20 F600\nG28\nG1 X10 Y5 E0.5 F600\nG1 X20 Y5 E0.5\n",
    )
    .unwrap();
    let s = run_json(&[program.to_str().unwrap(), "-q"]);
    assert_eq!(
        s["homing_jumps"].as_u64().unwrap(),
        2,
        "X and Y re-homed once"
    );
    let q = f(&s, "budget_mm.quantisation.max");
    assert!(q <= 0.075 * 2f64.sqrt() + 1e-5, "stepped − planned {q} mm");
    assert!(f(&s, "contour_error_mm.deposition.head.max") < 0.3);
}

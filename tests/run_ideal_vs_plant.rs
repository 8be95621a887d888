//! `--ideal` co-simulation against the plant alone on the same planned trajectory (issue 5).
//!
//! The reference is computed on one thread with no channel: the firmware's planned blocks are
//! recorded, sampled on the same time grid, and pushed into `plant::Simulator` directly. The
//! co-simulation (threads, batches, horizons) must give the same structural deviation.

use std::io::BufReader;
use std::path::Path;

use firmware_sim::{Firmware, RecordingSink};
use stepflex::cosim::PlannedTrajectory;

fn structural_deviation_reference_mm(program: &Path, dt_s: f64) -> f64 {
    let profile = stepflex::machine::load("fabathome-model1", &[]).unwrap();
    let mut fw: Box<Firmware> = Box::new(Firmware::new(profile.firmware_config()));
    let mut sink = RecordingSink::default();
    let file = std::fs::File::open(program).unwrap();
    for cmd in gcode::CommandReader::new(BufReader::new(file), gcode::Options::default()) {
        fw.process(&cmd.unwrap(), &mut sink).unwrap();
    }
    let stats = fw.finish(&mut sink);
    let mut plan = PlannedTrajectory::new(0.0, 0.0);
    for b in &sink.blocks {
        plan.push(*b);
    }
    let spec = profile.mechanism_spec();
    let mut sim =
        plant::Simulator::new(&spec, dt_s, &plant::LeadscrewState::at_rest(0.0, 0.0)).unwrap();
    let (mut vx_prev, mut vy_prev) = (0.0, 0.0);
    let mut worst_mm: f64 = 0.0;
    let end_s = stats.print_time_s + 0.05;
    let mut k = 1u64;
    loop {
        let t_s = k as f64 * dt_s;
        if t_s > end_s {
            break;
        }
        let p = plan.state_at(t_s);
        let depositing = plan
            .current(t_s)
            .is_some_and(|b| b.deposits() && t_s < b.end_s());
        let (vx, vy) = (p.vx_mm_s * 1e-3, p.vy_mm_s * 1e-3);
        let out = sim
            .step(&plant::LeadscrewState {
                x_m: p.x_mm * 1e-3,
                vx_m_s: vx,
                ax_m_s2: (vx - vx_prev) / dt_s,
                y_m: p.y_mm * 1e-3,
                vy_m_s: vy,
                ay_m_s2: (vy - vy_prev) / dt_s,
            })
            .unwrap();
        (vx_prev, vy_prev) = (vx, vy);
        if depositing {
            let d_mm = out.head_deformation_x_m.hypot(out.head_deformation_y_m) * 1e3;
            worst_mm = worst_mm.max(d_mm);
        }
        k += 1;
    }
    worst_mm
}

#[test]
fn ideal_cosimulation_matches_the_plant_alone_within_1_percent() {
    let program = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/gcode/circle.gcode");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stepflex"))
        .args(["run", program.to_str().unwrap(), "--ideal", "--json", "-q"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let dt_s = s["dt_s"].as_f64().unwrap();
    let cosim_mm = s["budget_mm"]["structure"]["max"].as_f64().unwrap();
    let reference_mm = structural_deviation_reference_mm(&program, dt_s);
    assert!(reference_mm > 1e-6, "reference deviation {reference_mm} mm");
    let ratio = cosim_mm / reference_mm;
    eprintln!("structure max: co-simulation {cosim_mm:.6e} mm, plant alone {reference_mm:.6e} mm, ratio {ratio:.6}");
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "co-simulation {cosim_mm} mm vs plant alone {reference_mm} mm (ratio {ratio})"
    );
    // With ideal nuts nothing is quantised.
    assert_eq!(s["budget_mm"]["quantisation"]["max"].as_f64().unwrap(), 0.0);
}

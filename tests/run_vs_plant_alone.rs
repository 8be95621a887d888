//! The co-simulation against the plant alone on the same inputs (issues 5 and 6).
//!
//! The reference is computed on one thread with no channel: the firmware's planned blocks and
//! steps are recorded, turned into nut motion (the plan itself with `--ideal`, the actuator
//! model fed with the recorded steps otherwise), sampled on the same time grid and pushed into
//! `plant::Simulator` directly. The co-simulation (threads, batches, horizons) must give the
//! same structural deviation, so that the budget's structure share is the plant-only result.

mod common;
use common::{example, run_json};

use std::io::BufReader;
use std::path::Path;

use firmware_sim::{Firmware, RecordingSink};
use plant::actuator::StepperActuator;
use stepflex::cosim::PlannedTrajectory;

fn structural_deviation_reference_mm(program: &Path, dt_s: f64, ideal: bool) -> f64 {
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
    let (params_x, params_y) = profile.actuator_params();
    let mut nut_x = StepperActuator::new(params_x, 0.0, 0.0);
    let mut nut_y = StepperActuator::new(params_y, 0.0, 0.0);
    let timer_hz = profile.firmware_config().timer_hz;
    let mut steps = sink.steps.iter().peekable();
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
        // Steps strictly before the sample instant have moved the nuts.
        while let Some(step) = steps.next_if(|s| s.tick.as_seconds(timer_hz) < t_s) {
            let positive = step.direction == firmware_sim::Direction::Positive;
            match step.axis.index() {
                0 => nut_x.step(step.tick.as_seconds(timer_hz), positive),
                1 => nut_y.step(step.tick.as_seconds(timer_hz), positive),
                _ => {}
            }
        }
        let (x_m, vx, y_m, vy) = if ideal {
            (
                p.x_mm * 1e-3,
                p.vx_mm_s * 1e-3,
                p.y_mm * 1e-3,
                p.vy_mm_s * 1e-3,
            )
        } else {
            let (nx, ny) = (nut_x.state_at(t_s), nut_y.state_at(t_s));
            (
                nx.position_m,
                nx.velocity_m_s,
                ny.position_m,
                ny.velocity_m_s,
            )
        };
        let depositing = plan
            .current(t_s)
            .is_some_and(|b| b.deposits() && t_s < b.end_s());
        let out = sim
            .step(&plant::LeadscrewState {
                x_m,
                vx_m_s: vx,
                ax_m_s2: (vx - vx_prev) / dt_s,
                y_m,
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
    let program = example("circle.gcode");
    let s = run_json(&[program.to_str().unwrap(), "--ideal", "-q"]);
    let dt_s = s["dt_s"].as_f64().unwrap();
    let cosim_mm = s["budget_mm"]["structure"]["max"].as_f64().unwrap();
    let reference_mm = structural_deviation_reference_mm(&program, dt_s, true);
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

#[test]
fn rectangle_budget_is_quantisation_and_corners_and_its_structure_share_is_the_plant_alone() {
    let program = example("rectangle.gcode");
    let s = run_json(&[program.to_str().unwrap(), "-q"]);
    let b = &s["budget_mm"];
    let term = |name: &str, stat: &str| b[name][stat].as_f64().unwrap();
    // Straight lines on a constant-speed firmware: the plan is the commanded path exactly.
    assert!(
        term("planner", "max") < 1e-9,
        "planner term {}",
        term("planner", "max")
    );
    // Quantisation dominates: up to half a step per axis.
    let q = term("quantisation", "max");
    assert!(
        q > 0.05 && q <= 0.075 * 2f64.sqrt() + 1e-5,
        "quantisation {q}"
    );
    // The structure is two orders of magnitude below the steps.
    assert!(term("structure", "max") < 0.01 * q);
    // The worst places of the head's contour error are the corners (sharp corners at constant
    // speed: the nut rings after the speed jump).
    let corners = [
        (130.0, 140.0),
        (170.0, 140.0),
        (170.0, 160.0),
        (130.0, 160.0),
    ];
    let worst = s["worst_places"].as_array().unwrap();
    assert!(!worst.is_empty());
    let near_corner = |w: &serde_json::Value| {
        let (x, y) = (
            w["head"]["x_mm"].as_f64().unwrap(),
            w["head"]["y_mm"].as_f64().unwrap(),
        );
        corners.iter().any(|&(cx, cy)| (x - cx).hypot(y - cy) < 0.5)
    };
    assert!(
        near_corner(&worst[0]),
        "worst place {} is not at a corner",
        worst[0]
    );
    // The structure's share equals the plant alone driven by the same steps.
    let dt_s = s["dt_s"].as_f64().unwrap();
    let reference_mm = structural_deviation_reference_mm(&program, dt_s, false);
    let cosim_mm = term("structure", "max");
    let ratio = cosim_mm / reference_mm;
    eprintln!("rectangle structure max: co-simulation {cosim_mm:.6e} mm, plant alone {reference_mm:.6e} mm, ratio {ratio:.6}");
    assert!((ratio - 1.0).abs() < 0.01, "ratio {ratio}");
}

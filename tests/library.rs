//! The library facade against the command line: the same machine and program give the same
//! numbers through `stepflex::Simulation` as through `stepflex run`, and `run` and `steps`
//! plan a machine identically (they share one driver loop and one machine loader).

mod common;
use common::{example, json_of, run_json};

use stepflex::{firmware_only, Input, Machine, NutModel, Simulation};

/// `examples/library.rs` and the crate docs show this run: the facade's head contour error
/// equals the one `stepflex run --json` reports, bit for bit.
#[test]
fn facade_equals_the_cli_on_the_circle() {
    let circle = example("circle.gcode");
    let machine = Machine::preset("fabathome-model1")
        .unwrap()
        .with("beams.diameter_mm", "5")
        .unwrap();
    let run = Simulation::new(&machine)
        .nut_model(NutModel::Stepped)
        .run_file(&circle)
        .unwrap();
    let ours = run
        .summary()
        .comparison
        .contour_error_mm
        .deposition
        .head
        .max;
    let cli = run_json(&[circle.to_str().unwrap(), "--set", "beams.diameter_mm=5"]);
    let theirs = cli["contour_error_mm"]["deposition"]["head"]["max"].as_f64();
    assert!(ours.is_some());
    assert_eq!(ours, theirs);
    assert_eq!(run.summary().steps_sent, run.summary().steps_received);
}

/// Every preset plans every example program identically in `run` (rigid structure, ideal
/// nuts: the plant does not change the plan), in `steps` and in `firmware_only`.
#[test]
fn run_and_steps_plan_every_preset_identically() {
    for preset in stepflex::machine::preset_names() {
        for program in ["rectangle.gcode", "circle-chords.gcode"] {
            let path = example(program);
            let file = path.to_str().unwrap();
            let steps = json_of("steps", &[file, "--machine", preset]);
            let what = format!("{preset} {program}");
            let machine = Machine::preset(preset).unwrap();
            let run = run_json(&[file, "--machine", preset, "--ideal", "--rigid-structure"]);
            assert_eq!(run["print_time_s"], steps["print_time_s"], "{what}");
            for axis in ["x", "y", "z", "e"] {
                assert_eq!(run["steps"][axis], steps["steps"][axis], "{what} {axis}");
            }
            // The klipper dialect's firmware needs more stack than a test thread's 2 MiB
            // (the run's firmware thread has 32 MiB).
            let lib = std::thread::Builder::new()
                .stack_size(64 << 20)
                .spawn(move || {
                    let mut sink = firmware_sim::CountingSink::default();
                    firmware_only(
                        &machine,
                        Input::open(&path).unwrap(),
                        gcode::Options::default(),
                        &mut sink,
                    )
                    .unwrap()
                })
                .unwrap()
                .join()
                .unwrap();
            assert_eq!(
                Some(lib.stats.print_time_s),
                steps["print_time_s"].as_f64(),
                "{what}"
            );
        }
    }
}

/// A preset name that only the firmware crate used to know is refused by both subcommands
/// alike (one preset table).
#[test]
fn run_and_steps_accept_the_same_machines() {
    let rect = example("rectangle.gcode");
    for sub in ["run", "steps"] {
        let out = common::stepflex()
            .args([
                sub,
                rect.to_str().unwrap(),
                "--machine",
                "fabathome-model1-accelerated",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{sub}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("unknown machine"), "{sub}: {err}");
    }
}

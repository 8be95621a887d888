//! Importing what users already have: a Marlin `M503` report, and a Klipper `printer.cfg`
//! with `[include]`, several Z motors and `pressure_advance`.

mod common;
use common::{example, stepflex, temp_dir};
use stepflex::machine::{self, StepDefinition};
use stepflex::Machine;

/// What an Ender-3 V2 on Marlin 2.0.x answers to M503 (the motion lines).
const M503: &str = "\
echo:; Linear Units:
echo:  G21 ; (mm)
echo:; Steps per unit:
echo: M92 X80.00 Y80.00 Z400.00 E93.00
echo:; Maximum feedrates (units/s):
echo:  M203 X500.00 Y500.00 Z5.00 E25.00
echo:; Maximum Acceleration (units/s2):
echo:  M201 X500.00 Y500.00 Z100.00 E1000.00
echo:; Acceleration (units/s2) (P<print-accel> R<retract-accel> T<travel-accel>):
echo:  M204 P500.00 R500.00 T1000.00
echo:; Advanced (B<min_segment_time_us> S<min_feedrate> T<min_travel_feedrate> J<junc_dev>):
echo:  M205 B20000.00 S0.00 T0.00 J0.08
echo:; Home offset:
echo:  M206 X0.00 Y0.00 Z0.00
echo:; Linear Advance:
echo:  M900 K0.05
ok
";

/// The same machine written as a TOML profile.
const EQUIVALENT_TOML: &str = r#"
base = "modern-cartesian"
name = "ender"
[axes.x]
steps_per_mm = 80.0
max_velocity_mm_s = 500.0
max_accel_mm_s2 = 500.0
max_step_rate_hz = 100000.0
min_mm = 0.0
max_mm = 300.0
[axes.y]
steps_per_mm = 80.0
max_velocity_mm_s = 500.0
max_accel_mm_s2 = 500.0
max_step_rate_hz = 100000.0
min_mm = 0.0
max_mm = 300.0
[axes.z]
steps_per_mm = 400.0
max_velocity_mm_s = 5.0
max_accel_mm_s2 = 100.0
max_step_rate_hz = 20000.0
min_mm = 0.0
max_mm = 200.0
[axes.e]
steps_per_mm = 93.0
max_velocity_mm_s = 25.0
max_accel_mm_s2 = 1000.0
max_step_rate_hz = 50000.0
min_mm = -inf
max_mm = inf
[firmware]
acceleration = 500.0
junction_deviation_mm = 0.08
retract_accel_mm_s2 = 500.0
travel_accel_mm_s2 = 1000.0
min_segment_time_us = 20000
"#;

#[test]
fn an_m503_report_gives_the_same_machine_as_the_equivalent_toml() {
    let dir = temp_dir("m503");
    for name in ["ender.m503", "ender.txt"] {
        let path = dir.join(name);
        std::fs::write(&path, M503).unwrap();
        let m = Machine::load(path.to_str().unwrap()).unwrap();
        let toml = dir.join("equivalent.toml");
        std::fs::write(&toml, EQUIVALENT_TOML).unwrap();
        let mut expected = machine::load(toml.to_str().unwrap(), &[]).unwrap();
        expected.description = m.profile().description.clone();
        assert_eq!(m.profile(), &expected, "{name}");
        assert_eq!(m.profile().axes.x.steps, StepDefinition::StepsPerMm(80.0));
        let r = m.m503_report().unwrap();
        // M204 R/T and M205 B/S/T land in the Marlin keys; linear advance is only reported.
        assert_eq!(r.reported, ["M900 K0.05"]);
        assert_eq!(
            m.firmware_config().axes,
            Machine::load(toml.to_str().unwrap())
                .unwrap()
                .firmware_config()
                .axes
        );
    }
    // A bad number names its line.
    let bad = dir.join("bad.m503");
    std::fs::write(&bad, "echo: M92 X80 Yabc\n").unwrap();
    let err = Machine::load(bad.to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 1") && err.contains("Yabc"), "{err}");
    // Run with it: the settings not simulated are reported.
    let path = dir.join("ender.m503");
    let out = stepflex()
        .args(["steps", example("rectangle.gcode").to_str().unwrap()])
        .args(["--machine", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("M900 K0.05") && err.contains("not simulated"),
        "{err}"
    );
}

const PRINTER_CFG: &str = "\
[include motion.cfg]
[extruder]
rotation_distance: 22.6789511
gear_ratio: 50:17
microsteps: 16
nozzle_diameter: 0.4
filament_diameter: 1.75
pressure_advance: 0.045
[heater_bed]
heater_pin: PA1
";

fn motion_cfg(z1_rotation: f64) -> String {
    format!(
        "[printer]\nkinematics: cartesian\nmax_velocity: 300\nmax_accel: 3000\n\
         [stepper_x]\nrotation_distance: 40\nmicrosteps: 16\nposition_max: 235\n\
         [stepper_y]\nrotation_distance: 40\nmicrosteps: 16\nposition_max: 235\n\
         [stepper_z]\nrotation_distance: 8\nmicrosteps: 16\nposition_max: 250\n\
         [stepper_z1]\nrotation_distance: {z1_rotation}\nmicrosteps: 16\n"
    )
}

#[test]
fn printer_cfg_with_include_several_z_motors_and_pressure_advance() {
    let dir = temp_dir("printer-cfg");
    std::fs::write(dir.join("printer.cfg"), PRINTER_CFG).unwrap();
    std::fs::write(dir.join("motion.cfg"), motion_cfg(8.0)).unwrap();
    let cfg = dir.join("printer.cfg");
    let m = Machine::load(cfg.to_str().unwrap()).unwrap();
    let k = m.printer_cfg().unwrap();
    assert_eq!(k.extra_z_steppers, ["stepper_z1"]);
    assert_eq!(k.pressure_advance_s, 0.045);
    assert_eq!(k.ignored_sections, ["heater_bed"]);
    assert_eq!(m.profile().axes.z.step_mm, 8.0 / 3200.0);
    let out = stepflex()
        .args(["steps", example("rectangle.gcode").to_str().unwrap()])
        .args(["--machine", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("pressure_advance 0.045 s read, not simulated") && err.contains("stepper_z1"),
        "{err}"
    );
    // A Z motor that steps differently from stepper_z is refused by name.
    std::fs::write(dir.join("motion.cfg"), motion_cfg(4.0)).unwrap();
    let err = Machine::load(cfg.to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(err.contains("[stepper_z1]"), "{err}");
}

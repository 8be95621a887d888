//! The printer.cfg reader on files: includes (relative, wildcards, missing, recursive) and the
//! reference configs.

mod common;

use std::path::PathBuf;

use klipper_mcu::{ConfigError, Dictionary, PrinterConfig, StepperMap};

/// A fresh folder under the system temp dir for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("klipper-mcu-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("sub")).unwrap();
    d
}

#[test]
fn includes_are_read_in_place_relative_to_the_including_file() {
    let d = scratch("include");
    std::fs::write(
        d.join("printer.cfg"),
        "[printer]\nmax_accel: 1000\n[include sub/steppers.cfg]\n[printer]\nmax_velocity: 300\n",
    )
    .unwrap();
    std::fs::write(
        d.join("sub/steppers.cfg"),
        "[include macro*.cfg]\n[stepper_x]\nstep_pin: gpio0\n[printer]\nmax_accel: 2000\n",
    )
    .unwrap();
    std::fs::write(d.join("sub/macro1.cfg"), "[gcode_macro A]\ngcode:\n  G28\n").unwrap();
    std::fs::write(
        d.join("sub/macro2.cfg"),
        "[gcode_macro A]\ndescription: second\n",
    )
    .unwrap();
    let c = PrinterConfig::from_path(d.join("printer.cfg")).unwrap();
    assert_eq!(
        c.get_f64("printer", "max_accel").unwrap(),
        2000.0,
        "the include comes after the first value"
    );
    assert_eq!(c.get_f64("printer", "max_velocity").unwrap(), 300.0);
    assert_eq!(c.get_str("stepper_x", "step_pin").unwrap(), "gpio0");
    assert_eq!(c.get_str("gcode_macro A", "gcode").unwrap(), "\nG28");
    assert_eq!(c.get_str("gcode_macro A", "description").unwrap(), "second");
    assert_eq!(c.files().len(), 4);
    // An error in an included file names that file.
    std::fs::write(d.join("sub/macro2.cfg"), "[gcode_macro A]\nrate: x\n").unwrap();
    let c = PrinterConfig::from_path(d.join("printer.cfg")).unwrap();
    let e = c.get_f64("gcode_macro A", "rate").unwrap_err().to_string();
    assert!(e.contains("macro2.cfg:2"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn missing_and_recursive_includes_are_errors() {
    let d = scratch("badinclude");
    std::fs::write(d.join("a.cfg"), "[include nothere.cfg]\n").unwrap();
    assert!(matches!(
        PrinterConfig::from_path(d.join("a.cfg")),
        Err(ConfigError::IncludeNotFound { line: 1, .. })
    ));
    std::fs::write(d.join("b.cfg"), "[include none*.cfg]\n[x]\na: 1\n").unwrap();
    assert!(
        PrinterConfig::from_path(d.join("b.cfg")).is_ok(),
        "a wildcard may match nothing"
    );
    std::fs::write(d.join("c.cfg"), "[x]\n[include sub/d.cfg]\n").unwrap();
    std::fs::write(d.join("sub/d.cfg"), "[include ../c.cfg]\n").unwrap();
    assert!(matches!(
        PrinterConfig::from_path(d.join("c.cfg")),
        Err(ConfigError::RecursiveInclude { .. })
    ));
    assert!(matches!(
        PrinterConfig::from_path(d.join("zzz.cfg")),
        Err(ConfigError::Io { .. })
    ));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_reference_configs() {
    let Some(dir) = common::klipper_dir() else {
        return;
    };
    let dict = Dictionary::from_path(dir.join("klipper.dict")).unwrap();
    for (cfg, rd_x) in [
        ("p00125", 40.0),
        ("p015", 30.0),
        ("p00125-shaper", 40.0),
        ("corexy-p00125", 40.0),
    ] {
        let c = PrinterConfig::from_path(dir.join(format!("cfg/printer-{cfg}.cfg"))).unwrap();
        assert_eq!(
            c.get_f64("stepper_x", "rotation_distance").unwrap(),
            rd_x,
            "{cfg}"
        );
        assert_eq!(c.get_f64("extruder", "rotation_distance").unwrap(), 33.5);
        assert_eq!(c.get_f64("printer", "max_accel").unwrap(), 3000.0);
        assert!(c.get_bool("force_move", "enable_force_move").unwrap());
        assert_eq!(
            c.get_str("gcode_macro G28", "gcode").unwrap(),
            "\nSET_KINEMATIC_POSITION X=0 Y=0 Z=0"
        );
        let m = StepperMap::from_config(&c, &dict).unwrap();
        let names: Vec<(&str, i64, u32)> = m
            .specs()
            .iter()
            .map(|s| (s.name.as_str(), s.step_pin_value, s.rank))
            .collect();
        assert_eq!(
            names,
            [
                ("stepper_x", 0, 0),
                ("stepper_y", 3, 1),
                ("stepper_z", 6, 2),
                ("extruder", 9, 3)
            ],
            "{cfg}"
        );
    }
}

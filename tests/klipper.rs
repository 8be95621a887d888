//! Klipper through the command line, against real Klipper output:
//! - `stepflex steps --machine printer.cfg` (the klipper dialect on the reference configs,
//!   read by stepflex's printer.cfg reader) gives Klipper's step totals within 2 steps per
//!   stepper and its print time within 0.1 % for every program × config;
//! - `stepflex steps --klipper-serial` (Klipper's own MCU stream decoded) gives exactly the
//!   per-stepper totals and nets of `reference.json` for every reference serial, and a
//!   corrupted copy is exit 2 naming the byte offset.
//!
//! The data is `$STEPFLEX_KLIPPER` (a missing folder is then a failure), else
//! `../shared/klipper` next to the workspace (skipped with a message when absent).

mod common;
use common::{klipper_dir, stepflex, temp_dir};

use std::path::PathBuf;

/// (serial, config, expected steps) of every run in reference.json that has a serial file.
fn runs(dir: &std::path::Path) -> Vec<(PathBuf, PathBuf, serde_json::Value)> {
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap())
            .unwrap();
    let mut out = Vec::new();
    for group in ["programs", "files"] {
        for (_, configs) in reference[group].as_object().unwrap() {
            for (cfg, run) in configs.as_object().unwrap() {
                if let Some(serial) = run["serial"].as_str() {
                    out.push((
                        dir.join(serial),
                        dir.join(format!("cfg/printer-{cfg}.cfg")),
                        run["steps"].clone(),
                    ));
                }
            }
        }
    }
    out
}

#[test]
fn every_reference_serial_gives_klippers_totals() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let runs = runs(&dir);
    assert_eq!(
        runs.len(),
        13,
        "12 programs × configs and the PrusaSlicer file"
    );
    for (serial, cfg, expected) in &runs {
        let out = stepflex()
            .args(["steps", "--json", "--klipper-serial"])
            .arg(serial)
            .arg("--klipper-dict")
            .arg(dir.join("klipper.dict"))
            .arg("--machine")
            .arg(cfg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            serial.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for t in v["steps"].as_array().unwrap() {
            let name = t["stepper"].as_str().unwrap();
            assert_eq!(
                t["total"],
                expected[name]["total"],
                "{} {name}",
                serial.display()
            );
            assert_eq!(
                t["net"],
                expected[name]["net"],
                "{} {name}",
                serial.display()
            );
        }
        assert_eq!(v["steps"].as_array().unwrap().len(), 4);
        assert_eq!(v["clock_hz"].as_f64(), Some(50e6));
    }
}

#[test]
fn a_corrupt_serial_is_exit_2_with_its_offset() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let tmp = temp_dir("klipper-corrupt");
    let mut bytes = std::fs::read(dir.join("serial/extrude.p00125.serial")).unwrap();
    let at = bytes.len() / 2;
    bytes[at] ^= 0x01;
    let bad = tmp.join("bad.serial");
    std::fs::write(&bad, &bytes).unwrap();
    let csv = tmp.join("steps.csv");
    let out = stepflex()
        .args(["steps", "--klipper-serial"])
        .arg(&bad)
        .arg("--klipper-dict")
        .arg(dir.join("klipper.dict"))
        .arg("--machine")
        .arg(dir.join("cfg/printer-p00125.cfg"))
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("offset"), "{err}");
    assert!(!csv.exists(), "no half-written CSV");
    assert_ne!(out.status.code(), Some(101));
}

#[test]
fn printer_cfg_machines_plan_like_klipper() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap())
            .unwrap();
    let axis_of = [
        ("stepper_x", "x"),
        ("stepper_y", "y"),
        ("stepper_z", "z"),
        ("extruder", "e"),
    ];
    let mut checked = 0;
    for (program, configs) in reference["programs"].as_object().unwrap() {
        for (cfg, run) in configs.as_object().unwrap() {
            let out = stepflex()
                .args(["steps", "--json"])
                .arg(dir.join(format!("programs/{program}.gcode")))
                .arg("--machine")
                .arg(dir.join(format!("cfg/printer-{cfg}.cfg")))
                .output()
                .unwrap();
            let what = format!("{program} on {cfg}");
            assert!(
                out.status.success(),
                "{what}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            for (stepper, axis) in axis_of {
                let ours = v["steps"][axis].as_i64().unwrap();
                let theirs = run["steps"][stepper]["total"].as_i64().unwrap();
                assert!(
                    (ours - theirs).abs() <= 2,
                    "{what} {stepper}: {ours} vs Klipper {theirs}"
                );
            }
            let ours = v["print_time_s"].as_f64().unwrap();
            let theirs = run["print_time_s"].as_f64().unwrap();
            assert!(
                (ours / theirs - 1.0).abs() < 1e-3,
                "{what}: print time {ours} vs Klipper {theirs}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

//! `stepflex run FILE --klipper-serial OUT.serial`: the plant driven by Klipper's own steps.
//!
//! For each synthetic program on the plain and the input-shaper configs, the steps that
//! reached the plant are exactly Klipper's (the per-stepper totals of `reference.json`), every
//! step sent was received, the summary names the stream and its dictionary version, and the
//! klipper dialect's own steps, compared with Klipper's over the whole run, agree in totals
//! (within 2 steps, as the dialect's reference test allows) and never differ in position by
//! more than 2 steps. A corrupt stream mid-run is exit 2 naming its offset, with no output
//! directory left behind; a machine that is not a printer.cfg is refused.
//!
//! The data is `$STEPFLEX_KLIPPER` (a missing folder is then a failure), else
//! `../shared/klipper` next to the workspace (skipped with a message when absent).

mod common;
use common::{klipper_dir, stepflex, temp_dir};

use std::path::Path;

fn reference(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap()).unwrap()
}

fn run_serial(dir: &Path, program: &str, cfg: &str, extra: &[&str]) -> std::process::Output {
    stepflex()
        .arg("run")
        .arg(dir.join(format!("programs/{program}.gcode")))
        .arg("--machine")
        .arg(dir.join(format!("cfg/printer-{cfg}.cfg")))
        .arg("--klipper-serial")
        .arg(dir.join(format!("serial/{program}.{cfg}.serial")))
        .arg("--klipper-dict")
        .arg(dir.join("klipper.dict"))
        .args(["--quiet", "--rigid-structure"])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn the_plant_gets_exactly_klippers_steps() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let reference = reference(&dir);
    for program in ["corners", "arcs", "limits", "extrude"] {
        for cfg in ["p00125", "p00125-shaper"] {
            let out = run_serial(&dir, program, cfg, &["--json"]);
            assert!(
                out.status.success(),
                "{program}.{cfg}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let expected = &reference["programs"][program][cfg]["steps"];
            let src = &v["step_source"];
            assert_eq!(src["source"], "klipper-serial", "{program}.{cfg}");
            assert_eq!(src["dictionary_version"], "?-20261216_153044-vm");
            assert_eq!(v["steps_sent"], v["steps_received"]);
            let mut sum = 0;
            for (axis, name) in ["x", "y", "z", "e"].into_iter().zip([
                "stepper_x",
                "stepper_y",
                "stepper_z",
                "extruder",
            ]) {
                let total = expected[name]["total"].as_u64().unwrap();
                assert_eq!(
                    v["steps"][axis].as_u64(),
                    Some(total),
                    "{program}.{cfg} {name}"
                );
                sum += total;
                let a = src["agreement"]["steppers"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|a| a["stepper"] == name)
                    .unwrap();
                assert_eq!(a["klipper_steps"].as_u64(), Some(total));
                assert_eq!(a["klipper_net"], expected[name]["net"]);
                let dialect = a["dialect_steps"].as_u64().unwrap();
                assert!(
                    dialect.abs_diff(total) <= 2,
                    "{program}.{cfg} {name}: dialect {dialect} vs Klipper {total}"
                );
                let d = a["max_position_difference_steps"].as_u64().unwrap();
                assert!(
                    d <= 2,
                    "{program}.{cfg} {name}: positions differ by {d} steps"
                );
            }
            assert_eq!(v["steps_sent"].as_u64(), Some(sum));
        }
    }
}

#[test]
fn a_stream_corrupt_mid_run_is_exit_2_and_leaves_no_output() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let tmp = temp_dir("klipper-run-corrupt");
    let mut bytes = std::fs::read(dir.join("serial/corners.p00125.serial")).unwrap();
    let at = bytes.len() * 2 / 3;
    bytes[at] ^= 0x10;
    let bad = tmp.join("bad.serial");
    std::fs::write(&bad, &bytes).unwrap();
    let out_dir = tmp.join("out");
    let out = stepflex()
        .arg("run")
        .arg(dir.join("programs/corners.gcode"))
        .arg("--machine")
        .arg(dir.join("cfg/printer-p00125.cfg"))
        .arg("--klipper-serial")
        .arg(&bad)
        .arg("--klipper-dict")
        .arg(dir.join("klipper.dict"))
        .args(["--quiet", "--rigid-structure", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("offset") && err.contains("bad.serial"),
        "{err}"
    );
    assert!(!out_dir.exists(), "no half-written output directory");
}

#[test]
fn klippers_steps_need_the_printer_cfg() {
    let Some(dir) = klipper_dir() else {
        return;
    };
    let out = stepflex()
        .arg("run")
        .arg(dir.join("programs/corners.gcode"))
        .args(["--machine", "modern-cartesian", "--klipper-serial"])
        .arg(dir.join("serial/corners.p00125.serial"))
        .arg("--klipper-dict")
        .arg(dir.join("klipper.dict"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("printer.cfg"), "{err}");
}

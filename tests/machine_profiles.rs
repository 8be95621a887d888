//! Machine profiles in printer people's words: `base` inheritance, steps from
//! `rotation_distance`/`steps_per_mm`, kinematics, per-axis actuators, the presets of real
//! printers and `machine show`'s round trip.

mod common;
use common::{example, stepflex, temp_dir};
use stepflex::machine::{self, Kinematics, MachineProfile, StepDefinition};
use stepflex::Machine;

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// A three-line profile is the base preset with the lines it changes.
#[test]
fn three_line_profile_with_base_loads() {
    let dir = temp_dir("three-line");
    let path = write(
        &dir,
        "mine.toml",
        "base = \"ender3v2-klipper\"\nname = \"my-ender\"\nfirmware.acceleration = 2000\n",
    );
    let mine = machine::load(&path, &[]).unwrap();
    let mut expected = machine::load("ender3v2-klipper", &[]).unwrap();
    expected.name = "my-ender".into();
    expected.firmware.acceleration = machine::Acceleration::Value(2000.0);
    // Retract and travel accelerations that no file in the chain sets follow `acceleration`.
    expected.firmware.retract_accel_mm_s2 = 2000.0;
    expected.firmware.travel_accel_mm_s2 = 2000.0;
    assert_eq!(mine, expected);
    // The old complaint: a partial profile without a base still names the missing key.
    let partial = write(&dir, "partial.toml", "name = \"x\"\n");
    let err = machine::load(&partial, &[]).unwrap_err().to_string();
    assert!(err.contains("missing field"), "{err}");
}

/// A base may be another file, relative to the inheriting one; a chain resolves in order.
#[test]
fn base_files_chain_relative_to_the_profile() {
    let dir = temp_dir("base-chain");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    write(
        &dir,
        "sub/parent.toml",
        "base = \"modern-cartesian\"\nname = \"parent\"\n[axes.x]\nmax_mm = 250.0\n",
    );
    let child = write(
        &dir,
        "child.toml",
        "base = \"sub/parent.toml\"\nname = \"child\"\n[axes.y]\nmax_mm = 260.0\n",
    );
    let p = machine::load(&child, &[]).unwrap();
    assert_eq!(
        (p.name.as_str(), p.axes.x.max_mm, p.axes.y.max_mm),
        ("child", 250.0, 260.0)
    );
    let cycle = write(&dir, "cycle.toml", "base = \"cycle.toml\"\n");
    let err = machine::load(&cycle, &[]).unwrap_err().to_string();
    assert!(err.contains("inherits itself"), "{err}");
    let missing = write(&dir, "missing.toml", "base = \"no-such\"\n");
    let err = machine::load(&missing, &[]).unwrap_err().to_string();
    assert!(
        err.contains("no-such") && err.contains("fabathome-model1"),
        "{err}"
    );
}

/// Unknown keys in a profile with a base are still errors, located in the file.
#[test]
fn unknown_key_with_base_names_line_and_column() {
    let dir = temp_dir("unknown-key");
    let path = write(
        &dir,
        "typo.toml",
        "base = \"ender3v2-marlin\"\n[head]\n  colour = 3\n",
    );
    let err = machine::load(&path, &[]).unwrap_err().to_string();
    assert!(
        err.contains("colour") && err.contains("line 3, column 3"),
        "{err}"
    );
}

/// Klipper's relation step = rotation_distance / (full_steps · microsteps · gear_ratio) and
/// Marlin's step = 1/steps_per_mm give the step lengths of the equivalent `step_mm`.
#[test]
fn step_definitions_give_the_closed_form_step_length() {
    let k = machine::load("ender3v2-klipper", &[]).unwrap();
    assert_eq!(k.axes.x.step_mm, 40.0 / (200.0 * 16.0));
    assert_eq!(k.axes.z.step_mm, 8.0 / (200.0 * 16.0));
    let m = machine::load("ender3v2-marlin", &[]).unwrap();
    assert_eq!(m.axes.x.step_mm, 1.0 / 80.0);
    assert_eq!(m.axes.e.step_mm, 1.0 / 93.0);
    let v = machine::load("voron24", &[]).unwrap();
    assert_eq!(v.axes.z.step_mm, 40.0 / (200.0 * 32.0 * 5.0));
    assert_eq!(v.kinematics, Kinematics::CoreXy);
    assert!(matches!(v.axes.z.steps, StepDefinition::Rotation { .. }));
}

/// A profile in `rotation_distance` words and one in `step_mm` words plan the same steps.
#[test]
fn rotation_distance_profile_gives_the_same_step_counts_as_step_mm() {
    let dir = temp_dir("rotation-steps");
    let rotation = write(
        &dir,
        "rotation.toml",
        "base = \"modern-cartesian\"\n\
         [axes.x]\nrotation_distance_mm = 40.0\nmicrosteps = 16\n\
         [axes.y]\nrotation_distance = 32.0\nmicrosteps = 16\nfull_steps_per_rotation = 400\n\
         [axes.z]\nsteps_per_mm = 400.0\n",
    );
    let plain = write(
        &dir,
        "plain.toml",
        "base = \"modern-cartesian\"\n\
         [axes.x]\nstep_mm = 0.0125\n[axes.y]\nstep_mm = 0.005\n[axes.z]\nstep_mm = 0.0025\n",
    );
    let a = machine::load(&rotation, &[]).unwrap();
    let b = machine::load(&plain, &[]).unwrap();
    assert_eq!(a.firmware_config().axes, b.firmware_config().axes);
    let prog = example("circle.gcode");
    let steps = |m: &str| {
        let v = common::json_of("steps", &[prog.to_str().unwrap(), "--machine", m]);
        ["x", "y", "z", "e"].map(|k| v["steps"][k].as_u64().unwrap())
    };
    let (sa, sb) = (steps(&rotation), steps(&plain));
    assert_eq!(sa, sb);
    assert!(sa[0] > 0 && sa[1] > 0, "{sa:?}");
}

/// Exactly one way per axis; the drive keys go together.
#[test]
fn step_length_is_given_exactly_one_way() {
    let dir = temp_dir("one-way");
    for (name, axis, what) in [
        (
            "two.toml",
            "step_mm = 0.01\nsteps_per_mm = 100.0\n",
            "exactly one way",
        ),
        ("micro.toml", "step_mm = 0.01\nmicrosteps = 16\n", "go with"),
        (
            "nomicro.toml",
            "rotation_distance_mm = 40.0\n",
            "needs `microsteps`",
        ),
        ("neg.toml", "steps_per_mm = -80.0\n", "positive"),
        (
            "gear.toml",
            "rotation_distance_mm = 40.0\nmicrosteps = 16\ngear_ratio = \"5\"\n",
            "gear_ratio",
        ),
    ] {
        let text = format!(
            "base = \"modern-cartesian\"\n[axes.x]\n{axis}max_velocity_mm_s = 300.0\n\
             max_step_rate_hz = 100000.0\nmax_accel_mm_s2 = 3000.0\nmin_mm = 0.0\nmax_mm = 300.0\n"
        );
        // The base's step_mm is replaced by whatever the file states.
        let path = write(&dir, name, &text);
        let err = machine::load(&path, &[]).unwrap_err().to_string();
        assert!(err.contains(what), "{name}: {err}");
    }
}

/// `[actuator.x]` / `[actuator.y]` override the shared `[actuator]` key by key, and reach the
/// plant's actuators.
#[test]
fn per_axis_actuators() {
    let dir = temp_dir("actuators");
    let path = write(
        &dir,
        "act.toml",
        "base = \"modern-cartesian\"\n[actuator.y]\nnatural_frequency_hz = 80.0\n",
    );
    let p = machine::load(&path, &[]).unwrap();
    assert_eq!(p.actuator.x.natural_frequency_hz, 230.0);
    assert_eq!(p.actuator.y.natural_frequency_hz, 80.0);
    assert_eq!(p.actuator.y.damping_ratio, 0.15);
    let (ax, ay) = p.actuator_params();
    assert_eq!(
        (ax.natural_frequency_hz, ay.natural_frequency_hz),
        (230.0, 80.0)
    );
    let back = MachineProfile::from_toml(&p.to_toml()).unwrap();
    assert_eq!(back, p);
    // --set reaches a per-axis key.
    let q = machine::load(&path, &["actuator.x.damping_ratio=0.3".into()]).unwrap();
    assert_eq!(
        (q.actuator.x.damping_ratio, q.actuator.y.damping_ratio),
        (0.3, 0.15)
    );
}

/// CoreXY is a Klipper-dialect property; the stepflex firmware refuses it by name.
#[test]
fn corexy_needs_the_klipper_dialect() {
    let err = machine::load("voron24", &["firmware.dialect=stepflex".into()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("kinematics") && err.contains("klipper"),
        "{err}"
    );
    let m = Machine::preset("voron24").unwrap();
    match m.dialect_config() {
        firmware_sim::DialectConfig::Klipper(k) => {
            assert_eq!(
                k.kinematics,
                firmware_sim::klipper::KlipperKinematics::CoreXy
            )
        }
        other => panic!("{other:?}"),
    }
}

/// `machine show` prints every preset resolved, commented, and reads back to the same profile.
#[test]
fn machine_show_round_trips_with_comments() {
    for name in machine::preset_names() {
        let out = stepflex().args(["machine", "show", name]).output().unwrap();
        assert!(out.status.success(), "{name}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains("\n# "), "{name}: no comments");
        assert!(!text.contains("base ="), "{name}: not resolved");
        let back = MachineProfile::from_toml(&text).unwrap();
        assert_eq!(back, machine::load(name, &[]).unwrap(), "{name}");
    }
}

/// `machine list` names each real-printer preset with a description and its source.
#[test]
fn machine_list_shows_real_printers_with_sources() {
    let out = stepflex().args(["machine", "list"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    for (name, source) in [
        ("ender3v2-marlin", "Ender-3 V2/Configuration.h"),
        ("ender3v2-klipper", "printer-creality-ender3-v2-2020.cfg"),
        ("prusa-mk3s", "MK3S"),
        ("voron24", "Voron2_Octopus_Config.cfg"),
        ("fabathome-model1", "COBEM 2011"),
    ] {
        // An entry is its name line and the indented lines under it.
        let mut lines = text
            .lines()
            .skip_while(|l| l.split(' ').next() != Some(name));
        let head = lines
            .next()
            .unwrap_or_else(|| panic!("{name} not listed:\n{text}"));
        let body: Vec<&str> = lines.take_while(|l| l.starts_with(' ')).collect();
        let entry = format!("{head}\n{}", body.join("\n"));
        assert!(body.len() >= 2 && entry.contains(source), "{name}: {entry}");
    }
}

/// A CoreXY machine runs through the plant: motors A = x + y and B = x − y each drive an
/// actuator and the carriage is x = (a + b)/2, y = (a − b)/2. Each motor is within half a step
/// of its plan, so the stepped carriage is within (½ + ½)/2 = ½ step per axis, √2/2 step in
/// the plane; unmapped motor positions would be off by the other axis's whole travel.
#[test]
fn corexy_runs_with_motors_mapped_back_to_the_carriage() {
    let rect = example("rectangle.gcode");
    let v = common::run_json(&[
        rect.to_str().unwrap(),
        "--machine",
        "voron24",
        "--rigid-structure",
        "-q",
    ]);
    let step_mm = 40.0 / (200.0 * 32.0);
    let q = v["comparison"]["budget_mm"]["quantisation"]["max"]
        .as_f64()
        .or_else(|| v["budget_mm"]["quantisation"]["max"].as_f64())
        .unwrap_or_else(|| panic!("no quantisation budget in {v}"));
    assert!(
        q <= step_mm * std::f64::consts::FRAC_1_SQRT_2 + 1e-9,
        "{q} mm vs step {step_mm}"
    );
    assert_eq!(v["contact_clamped_samples"], 0);
    let steps = common::json_of("steps", &[rect.to_str().unwrap(), "--machine", "voron24"]);
    assert_eq!(v["steps"], steps["steps"]);
}

/// `--set` may restate an axis's step length another way than the profile wrote it.
#[test]
fn set_restates_the_step_length_another_way() {
    let p = machine::load("ender3v2-klipper", &["axes.x.step_mm=0.01".into()]).unwrap();
    assert_eq!(p.axes.x.step_mm, 0.01);
    assert_eq!(p.axes.x.steps, StepDefinition::StepMm);
    let p = machine::load("ender3v2-marlin", &["axes.y.steps_per_mm=100".into()]).unwrap();
    assert_eq!(p.axes.y.step_mm, 0.01);
    let err = machine::load(
        "ender3v2-marlin",
        &["axes.x.rotation_distance_mm=40".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("microsteps"), "{err}");
}

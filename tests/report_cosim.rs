//! The comparison and reports on real co-simulation runs of the example programs on the
//! default machine (`fabathome-model1`).
//!
//! Set `STEPFLEX_REPORT_DIR` to keep the reports for viewing.

use std::path::PathBuf;

use stepflex::report::{self, ReportOptions};
use stepflex::{Machine, NutModel, Run, Simulation, StructureModel};

/// Settings of one test run (the CLI's flags that these tests vary).
#[derive(Debug, Clone)]
struct Args {
    file: PathBuf,
    set: Vec<String>,
    ideal: bool,
    rigid_structure: bool,
    speed: Option<f64>,
}

fn args(file: &str) -> Args {
    Args {
        file: PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("examples/gcode")
            .join(file),
        set: Vec::new(),
        ideal: false,
        rigid_structure: false,
        speed: None,
    }
}

fn run(a: &Args) -> Run {
    let machine = Machine::load_with(stepflex::machine::DEFAULT_PRESET, &a.set).unwrap();
    Simulation::new(&machine)
        .nut_model(if a.ideal {
            NutModel::Ideal
        } else {
            NutModel::Stepped
        })
        .structure(if a.rigid_structure {
            StructureModel::Rigid
        } else {
            StructureModel::Flexible
        })
        .deposition_feed_mm_s(a.speed)
        .run_file(&a.file)
        .unwrap()
}

fn keep(name: &str, r: &Run, opts: &ReportOptions) {
    let Some(dir) = std::env::var_os("STEPFLEX_REPORT_DIR") else {
        let rendered = report::render_all(&r.comparison().summary, &r.comparison().plot_data, opts);
        assert!(rendered.is_ok());
        return;
    };
    let dir = PathBuf::from(dir).join(name);
    report::write_all(
        &dir,
        &r.comparison().summary,
        &r.comparison().plot_data,
        opts,
    )
    .unwrap();
}

/// fabathome-model1 runs segments at constant speed without acceleration ramps, so the
/// planner follows the commanded rectangle exactly; the steps of 0.150 mm put the stepped
/// position within half a step per axis of it; the worst places are at the corners, where the
/// nut overshoots after the step that turns the corner; the structure adds tenths of a
/// micrometre. The plant-only run (`--ideal`: nuts follow the planned trajectory) has no
/// quantisation or actuator term, and a smaller structure term than the stepped run, whose steps
/// excite the structure (both printed; no equality is asserted).
#[test]
fn rectangle_on_the_default_machine() {
    let r = run(&args("rectangle.gcode"));
    let s = &r.comparison().summary;
    let b = &s.budget_mm;
    let half_step_mm = 0.150 / 2.0;
    assert!(b.planner.max.unwrap() < 1e-9, "{:?}", b.planner);
    let q = b.quantisation.max.unwrap();
    assert!(
        q <= half_step_mm * 2f64.sqrt() + 1e-9 && q > 0.5 * half_step_mm,
        "{q}"
    );
    let structure_rms = b.structure.rms.unwrap();
    assert!(
        structure_rms < 0.05 * b.quantisation.rms.unwrap(),
        "{structure_rms}"
    );
    // Unmatched: samples before the first XY move (homing, the Z move), never deposition.
    assert!(
        s.samples.deposition > 0 && s.samples.unmatched < s.samples.travel,
        "{:?}",
        s.samples
    );
    assert!(s.worst_places.len() >= 4);
    let corners = [
        (130.0, 140.0),
        (170.0, 140.0),
        (170.0, 160.0),
        (130.0, 160.0),
    ];
    for w in &s.worst_places[..4] {
        let near = corners
            .iter()
            .map(|(x, y)| (w.head.x_mm - x).hypot(w.head.y_mm - y))
            .fold(f64::INFINITY, f64::min);
        assert!(near < 0.5, "worst place off the corners: {w:?}");
    }

    let ideal = run(&Args {
        ideal: true,
        ..args("rectangle.gcode")
    });
    let bi = &ideal.comparison().summary.budget_mm;
    assert!(bi.quantisation.max.unwrap() < 1e-9 && bi.actuator.max.unwrap() < 1e-9);
    let structure_ideal_rms = bi.structure.rms.unwrap();
    eprintln!(
        "structure RMS: stepped run {structure_rms:.3e} mm, plant-only {structure_ideal_rms:.3e} mm; \
         max {:.3e} / {:.3e} mm",
        b.structure.max.unwrap(),
        bi.structure.max.unwrap()
    );
    for w in &s.worst_places {
        eprintln!(
            "worst line {} at ({:.3}, {:.3}): {:.4} mm",
            w.line, w.head.x_mm, w.head.y_mm, w.head_abs_mm
        );
    }
    keep(
        "rectangle",
        &r,
        &ReportOptions {
            title: "rectangle.gcode".into(),
            ..Default::default()
        },
    );
    keep(
        "rectangle-structure",
        &ideal,
        &ReportOptions {
            title: "rectangle.gcode, plant only".into(),
            path_deviation: stepflex::report::PathDeviation::Structure,
            ..Default::default()
        },
    );
}

/// The paper's circle (R = 10 mm about (150, 150)): as G2 arcs the firmware cuts chords within
/// its 0.002 mm arc tolerance, so the planned radial deviation (eq. 14) stays in
/// [−0.002, 0] mm; as 5° chords in the file, the planned path is those chords and its deepest
/// point is their sagitta R(1 − cos 2.5°) = 9.52 µm. Steps of 0.150 mm keep the stepped
/// position within half a step per axis of the planned one.
#[test]
fn circle_on_the_default_machine() {
    let sagitta_mm = 10.0 * (1.0 - 2.5f64.to_radians().cos());
    for (file, source) in [("circle.gcode", "Arcs"), ("circle-chords.gcode", "Chords")] {
        let r = run(&args(file));
        let s = &r.comparison().summary;
        let radial = s.radial_deviation_mm.as_ref().expect("a circle program");
        assert_eq!(format!("{:?}", radial.source), source);
        assert!(
            radial
                .center
                .distance_mm(stepflex::compare::Point::new(150.0, 150.0))
                < 1e-4
        );
        assert!((radial.radius_mm - 10.0).abs() < 1e-4);
        let planned = radial.stages.planned;
        let deepest = planned.min_signed.unwrap();
        match source {
            "Arcs" => assert!((-0.002 - 1e-6..0.0).contains(&deepest), "{deepest}"),
            _ => assert!(
                (deepest + sagitta_mm).abs() < 1e-4,
                "{deepest} vs {sagitta_mm}"
            ),
        }
        assert!(planned.max_signed.unwrap() < 1e-4);
        let stepped = radial.stages.stepped.max.unwrap();
        assert!(stepped <= 0.075 * 2f64.sqrt() + 0.002 + 1e-6, "{stepped}");
        assert_eq!(radial.stages.head.count, s.samples.deposition);
        let name = file.trim_end_matches(".gcode");
        keep(
            name,
            &r,
            &ReportOptions {
                title: file.into(),
                ..Default::default()
            },
        );
        keep(
            &format!("{name}-structure"),
            &r,
            &ReportOptions {
                title: format!("{file}, structure"),
                path_deviation: stepflex::report::PathDeviation::Structure,
                ..Default::default()
            },
        );
    }
}

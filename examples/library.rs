//! stepflex as a library: the paper's circle on the default machine with 5 mm beams.
//!
//! `cargo run --release --example library` prints the head's contour error on deposition,
//! the same figure `stepflex run examples/gcode/circle.gcode --set beams.diameter_mm=5 --json`
//! reports as `contour_error_mm.deposition.head.max`, and writes the report to
//! `out/library-circle`.

fn main() -> Result<(), stepflex::Error> {
    let machine = stepflex::Machine::preset("fabathome-model1")?.with("beams.diameter_mm", "5")?;
    let run = stepflex::Simulation::new(&machine)
        .nut_model(stepflex::NutModel::Stepped)
        .run_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/gcode/circle.gcode"
        ))?;
    let head = &run.summary().comparison.contour_error_mm.deposition.head;
    match head.max {
        Some(max_mm) => println!("head contour error on deposition: max {max_mm} mm"),
        None => println!("no deposition samples"),
    }
    let dir = run.write_report("out/library-circle")?;
    println!("report in {}", dir.display());
    Ok(())
}

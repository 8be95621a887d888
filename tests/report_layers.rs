//! Layers in the report (issue 18): a file without layer markers (the Slic3r-PE benchy) gets
//! its layers from Z, and the layer table gives each layer's Z; a file with `;LAYER:N` keeps
//! its numbers.

mod common;
use common::corpus_dir;

use std::io::BufReader;

use stepflex::compare::{Comparison, ComparisonOptions, Point, Sample};

/// The layer table of a comparison fed with every move of `file` and one sample on each
/// move's end point, 10 µm to the left of the path (no simulation: the layer bookkeeping).
fn layer_table(prefix: &str) -> Option<Vec<(u32, Option<f64>)>> {
    let dir = corpus_dir()?;
    let path = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
        .unwrap();
    let reader = gcode::CommandReader::new(
        BufReader::new(std::fs::File::open(path).unwrap()),
        gcode::Options::default(),
    );
    let mut cmp = Comparison::new(ComparisonOptions::default());
    for (k, c) in reader.filter_map(Result::ok).enumerate() {
        let gcode::CommandKind::Move(m) = c.kind else {
            continue;
        };
        let idx = cmp.push_move(&m, c.line);
        let (dx, dy) = (m.to.x_mm - m.from.x_mm, m.to.y_mm - m.from.y_mm);
        let len = dx.hypot(dy);
        if m.kind != gcode::MoveKind::Deposition
            || len < 1e-3
            || m.geometry != gcode::Geometry::Line
        {
            continue;
        }
        let mid = Point::new(
            0.5 * (m.from.x_mm + m.to.x_mm) - 0.01 * dy / len,
            0.5 * (m.from.y_mm + m.to.y_mm) + 0.01 * dx / len,
        );
        cmp.push_sample(&Sample {
            t_s: k as f64,
            commanded: None,
            planned: mid,
            stepped: mid,
            nut: mid,
            head: mid,
            move_index: idx,
            line: c.line,
            depositing: true,
        });
    }
    let s = cmp.finish().summary;
    Some(s.by_layer.iter().map(|l| (l.layer, l.z_mm)).collect())
}

#[test]
fn the_benchy_without_layer_tags_has_a_layer_per_height_with_its_z() {
    let Some(layers) = layer_table("slic3r-pe-1.33.3") else {
        return;
    };
    // 48 mm at 0.2 mm: 240 layers, numbered 0.. with Z = 0.2 · (layer + 1).
    assert_eq!(layers.len(), 240, "{} layers", layers.len());
    for (k, (layer, z_mm)) in layers.iter().enumerate() {
        assert_eq!(*layer, k as u32);
        let z = z_mm.expect("every layer has a Z");
        assert!(
            (z - 0.2 * (k as f64 + 1.0)).abs() < 1e-6,
            "layer {layer} at Z {z}"
        );
    }
}

#[test]
fn a_file_with_layer_numbers_keeps_them_and_gets_their_z() {
    let Some(layers) = layer_table("prusaslicer-2.7.4") else {
        return;
    };
    assert_eq!(layers[0].0, 0, "the first layer is layer 0");
    assert!(layers.iter().all(|(_, z)| z.is_some()));
    let z: Vec<f64> = layers.iter().map(|l| l.1.unwrap()).collect();
    assert!(z.windows(2).all(|w| w[1] > w[0]), "Z rises with the layer");
}

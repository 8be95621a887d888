//! Every real slicer file of the corpus reads without error; filament totals match headers.

mod common;

use common::{corpus_dir, corpus_file, corpus_files, read};
use gcode::{ErrorCode, Options};

#[test]
fn every_corpus_file_reads_leniently_without_errors() {
    let Some(dir) = corpus_dir() else { return };
    for path in corpus_files(&dir) {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let r = read(&path, Options::default());
        let d = &r.diagnostics;
        eprintln!(
            "{name}: lines {} moves {} arcs {} layers {} filament {:.2} mm, errors {}, warnings {} {:?}",
            r.lines,
            r.summary.moves(),
            r.summary.arcs,
            r.summary.layers,
            r.summary.filament_mm(),
            d.errors,
            d.warnings,
            d.warnings_by_code
        );
        for w in &d.warning_examples {
            eprintln!("  warning {w}");
        }
        for e in &d.error_examples {
            eprintln!("  error {e}");
        }
        assert_eq!(
            r.stream_errors, 0,
            "{name}: lenient reading yields no errors"
        );
        if name.starts_with("fixture-special-fields-checksums") {
            assert_eq!(d.errors, 1, "{name}: exactly the one wrong checksum");
            let e = d.error_examples[0];
            assert_eq!((e.code, e.line), (ErrorCode::ChecksumMismatch, 8), "{name}");
        } else {
            assert_eq!(d.errors, 0, "{name}: {:?}", d.error_examples);
        }
        assert!(r.summary.moves() > 0, "{name}: has moves");
        assert!(r.looks_like_gcode, "{name}: below the diagnostic ceiling");
    }
}

/// Net E over the file in lenient mode.
fn filament_mm(prefix: &str) -> Option<f64> {
    let dir = corpus_dir()?;
    let r = read(&corpus_file(&dir, prefix), Options::default());
    assert_eq!(r.diagnostics.errors, 0);
    Some(r.summary.filament_mm())
}

#[test]
fn filament_totals_match_the_slicer_headers() {
    // (file prefix, header value in mm, the header line it comes from)
    let cases = [
        ("cura-5.9.1-marlin", 1677.14, ";Filament used: 1.67714m"),
        (
            "prusaslicer-2.7.4-screw-arcfit",
            1706.22,
            "; filament used [mm] = 1706.22",
        ),
        (
            "orcaslicer-2.3.0b2-arcfit",
            32105.52,
            "; filament used [mm] = 0.00, 32105.52",
        ),
        ("matterslice-2.22.04", 2470.1, "; filament used = 2470.1"),
        (
            "slic3r-pe-1.33.3-benchy-arcwelder",
            4913.4,
            "; filament used = 4913.4mm",
        ),
    ];
    for (prefix, header_mm, source) in cases {
        let Some(computed) = filament_mm(prefix) else {
            return;
        };
        let deviation = (computed - header_mm).abs() / header_mm;
        eprintln!(
            "{prefix}: computed {computed:.2} mm, header {header_mm} mm ({source}), {:.3} %",
            deviation * 100.0
        );
        assert!(deviation < 0.005, "{prefix}: {computed} vs {header_mm}");
    }
}

#[test]
fn filament_totals_that_differ_from_their_headers_are_pinned() {
    // Bambu Studio 2.3.1 writes "; total filament length [mm] : 325.49". The net E is
    // 433.69 mm: 219.51 mm of it comes before the first `; CHANGE_LAYER` (start code: purge
    // line, flushing, nozzle wipe, all `M83` relative E), 214.18 mm after. The header leaves
    // out (most of) the start code's extrusion; the interpreter counts every move.
    if let Some(bambu) = filament_mm("bambustudio-2.3.1") {
        assert!((bambu - 433.69).abs() < 0.01, "bambu {bambu}");
    }
    // Simplify3D 4.0.1 writes "Filament length: 1732.2 mm" for this dual-extruder print. The
    // net E over both tools is 1760.25 mm (+1.6 %): 38.0 mm are the start code's purges per
    // tool (`G92 E-25` then `G1 E0`, unretractions), before `; layer 1`; the layers and end
    // code alone give 1722.25 mm (−0.6 %).
    if let Some(s3d) = filament_mm("simplify3d-4.0.1") {
        assert!((s3d - 1760.25).abs() < 0.01, "s3d {s3d}");
    }
}

#[test]
fn checksum_fixture_passes_good_checksums_and_reports_the_wrong_one() {
    let Some(dir) = corpus_dir() else { return };
    let path = corpus_file(&dir, "fixture-special-fields-checksums");
    let r = read(&path, Options::default());
    assert_eq!(r.lines, 8);
    assert_eq!(r.diagnostics.errors, 1);
    let e = r.diagnostics.error_examples[0];
    assert_eq!(
        (e.code, e.line, e.column),
        (ErrorCode::ChecksumMismatch, 8, 16)
    );
    // Strict mode stops there.
    let file = std::fs::File::open(&path).unwrap();
    let mut reader = gcode::CommandReader::new(std::io::BufReader::new(file), Options::strict());
    let results: Vec<_> = reader.by_ref().collect();
    assert_eq!(results.iter().filter(|r| r.is_err()).count(), 1);
    assert!(results.last().unwrap().is_err());
    assert_eq!(reader.lines(), 8);
    // Lines 3..7 carry correct checksums and produced their commands (T0, G92, G28, G1).
    let ok_lines: Vec<u32> = results
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .map(|c| c.line)
        .collect();
    assert_eq!(ok_lines, [3, 4, 5, 7]);
}

/// Layer index and end Z of every deposition move of a corpus file.
fn deposition_layers(prefix: &str) -> Option<Vec<(u32, f64)>> {
    let dir = corpus_dir()?;
    let file = std::fs::File::open(corpus_file(&dir, prefix)).unwrap();
    let reader = gcode::CommandReader::new(std::io::BufReader::new(file), Options::default());
    Some(
        reader
            .filter_map(Result::ok)
            .filter_map(|c| match c.kind {
                gcode::CommandKind::Move(m) if m.kind == gcode::MoveKind::Deposition => {
                    Some((m.layer, m.to.z_mm))
                }
                _ => None,
            })
            .collect(),
    )
}

#[test]
fn a_file_without_layer_markers_gets_its_layers_from_z() {
    // Slic3r 1.33.3-prusa3d writes no layer comments: the 48 mm benchy is printed at distinct
    // deposition heights 0.2, 0.4, ... each once, so layer k is the k-th distinct Z.
    let Some(moves) = deposition_layers("slic3r-pe-1.33.3") else {
        return;
    };
    let mut heights: Vec<f64> = moves.iter().map(|m| m.1).collect();
    heights.sort_by(f64::total_cmp);
    heights.dedup();
    assert!(heights.len() > 200, "{} heights", heights.len());
    for (layer, z_mm) in &moves {
        let k = heights.iter().position(|h| h == z_mm).unwrap() as u32;
        assert_eq!(*layer, k, "deposition at Z {z_mm}");
    }
    assert!(
        (heights[0] - 0.2).abs() < 1e-9,
        "first layer Z {}",
        heights[0]
    );
}

#[test]
fn a_file_with_numbered_markers_keeps_its_numbers() {
    // Cura writes `;LAYER:0` before the first layer: the first deposition is layer 0, the
    // last one the file's last `;LAYER:` number.
    let Some(moves) = deposition_layers("cura-5.9.1") else {
        return;
    };
    let dir = corpus_dir().unwrap();
    let text = std::fs::read_to_string(corpus_file(&dir, "cura-5.9.1")).unwrap();
    let last: u32 = text
        .lines()
        .filter_map(|l| l.strip_prefix(";LAYER:"))
        .filter_map(|n| n.trim().parse().ok())
        .max()
        .unwrap();
    assert_eq!(moves.first().unwrap().0, 0);
    assert_eq!(moves.last().unwrap().0, last);
}

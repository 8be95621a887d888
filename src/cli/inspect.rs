//! `stepflex inspect FILE [--json]`: what a G-code file holds.
//!
//! Reads the file once, streaming (constant memory), and prints lines, commands by code and
//! kind, moves by kind, arcs, layers, feature types, the bounding box of deposition moves,
//! path lengths by kind, the filament used (net E), feeds, and warnings and errors with their
//! lines. Exit code 0 when the file was read (even with warnings or lenient-mode errors), 2
//! when it could not be (missing file, I/O error, `--strict` and a G-code error).
//!
//! # JSON fields (`--json`, one object)
//! | field | meaning |
//! |---|---|
//! | `file`, `bytes`, `lines` | input path (`-` for stdin), bytes and lines read |
//! | `commands` | command codes on all lines (`G1`, `M104`, `G90`, `SET_VELOCITY_LIMIT`...) |
//! | `commands_by_code` | `{ "G1": n, ... }` |
//! | `commands_by_kind` | interpreted commands: `move`, `dwell`, `set_position`, `home`, `limits`, `feed_override`, `flow_override`, `tool_change`, `non_motion` |
//! | `moves`, `moves_by_kind` | all G0–G3 moves; `{deposition, travel, retract, prime}` |
//! | `rapid_moves` | G0 moves |
//! | `arcs`, `helical_arcs`, `full_circle_arcs` | G2/G3 moves, of which with Z motion, of which ≥ one turn |
//! | `layers` | layers marked by the slicer (0 when unmarked) |
//! | `features` | `[{name, moves, length_mm, e_mm}]` per slicer feature tag (`""` untagged) |
//! | `deposition_bounds_mm` | `{min: [x, y, z], max: [x, y, z]}` of deposition moves, or null |
//! | `path_length_mm` | `{deposition, travel, retract, prime, total}` along the commanded path |
//! | `filament_mm` | net E over the file, mm (follows M82/M83/G91/G92 and tool changes) |
//! | `filament_by_tool_mm` | `{ "0": mm, ... }` |
//! | `tool_changes` | T commands |
//! | `feed_mm_s` | `{min, max}` over moves, or null |
//! | `e_mode` | `absolute`, `relative` (as last stated by M82/M83) or `unstated` |
//! | `errors`, `warnings` | counts |
//! | `errors_by_code`, `warnings_by_code` | `{ "checksum_mismatch": n, ... }` (stable codes) |
//! | `error_examples`, `warning_examples` | first ones: `[{line, column, code, message}]` |
use std::io::{self, BufRead, Write};
use std::{path::PathBuf, process::ExitCode};

use clap::Args;
use gcode::{CommandReader, EMode, Options, Summary};

use super::common::{gcode_options, ReadArgs};
use serde_json::{json, Value};

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// G-code file to read (`-` for standard input).
    pub file: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub read: ReadArgs,
}

/// What one read of the file gathered.
struct Inspection {
    summary: Summary,
    diagnostics: gcode::Diagnostics,
    codes: std::collections::BTreeMap<gcode::reader::CodeKey, u64>,
    commands: u64,
    lines: u32,
    bytes: u64,
    e_mode: Option<EMode>,
}

pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let name = args.file.display().to_string();
    let input = stepflex::Input::open(&args.file)?.into_reader();
    let options = gcode_options(&args.read);
    let inspection = inspect(input, options, &name)?;
    let stdout = io::stdout();
    let mut out = stdout.lock();
    if args.json {
        let value = to_json(&name, &inspection);
        serde_json::to_writer_pretty(&mut out, &value)?;
        writeln!(out)?;
    } else {
        write_text(&mut out, &name, &inspection)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn inspect(input: Box<dyn BufRead>, options: Options, name: &str) -> anyhow::Result<Inspection> {
    let mut reader = CommandReader::new(input, options);
    let mut summary = Summary::default();
    while let Some(item) = reader.next() {
        match item {
            Ok(command) => summary.add(&command),
            Err(e) if e.code == gcode::ErrorCode::Io => {
                let io = reader
                    .take_io_error()
                    .unwrap_or_else(|| io::Error::other(e.to_string()));
                return Err(stepflex::Error::io("cannot read", name, io).into());
            }
            // Only strict mode returns G-code errors; lenient mode records them.
            Err(e) => {
                return Err(stepflex::Error::Gcode {
                    source_name: name.to_string(),
                    error: e,
                }
                .into())
            }
        }
    }
    if !reader.looks_like_gcode() {
        return Err(stepflex::firmware_run::not_gcode(&reader, name).into());
    }
    Ok(Inspection {
        summary,
        diagnostics: reader.diagnostics().clone(),
        codes: reader.code_counts().to_map(),
        commands: reader.code_counts().total(),
        lines: reader.lines(),
        bytes: reader.bytes(),
        e_mode: reader.interpreter().stated_e_mode(),
    })
}

fn e_mode_name(mode: Option<EMode>) -> &'static str {
    match mode {
        Some(EMode::Absolute) => "absolute",
        Some(EMode::Relative) => "relative",
        None => "unstated",
    }
}

fn to_json(name: &str, i: &Inspection) -> Value {
    let s = &i.summary;
    let d = &i.diagnostics;
    let by_code: serde_json::Map<String, Value> = i
        .codes
        .iter()
        .map(|(k, n)| (k.to_string(), json!(n)))
        .collect();
    let features: Vec<Value> = s
        .features
        .iter()
        .map(|(name, t)| json!({"name": name, "moves": t.moves, "length_mm": t.length_mm, "e_mm": t.e_mm}))
        .collect();
    let tools: serde_json::Map<String, Value> = s
        .filament_by_tool_mm
        .iter()
        .map(|(t, e)| (t.to_string(), json!(e)))
        .collect();
    let bounds = s
        .deposition_bounds
        .map(|b| json!({"min": b.min, "max": b.max}));
    let feed = match (s.feed_min_mm_s, s.feed_max_mm_s) {
        (Some(min), Some(max)) => json!({"min": min, "max": max}),
        _ => Value::Null,
    };
    let total_length =
        s.deposition.length_mm + s.travel.length_mm + s.retract.length_mm + s.prime.length_mm;
    json!({
        "file": name,
        "bytes": i.bytes,
        "lines": i.lines,
        "commands": i.commands,
        "commands_by_code": by_code,
        "commands_by_kind": s.commands_by_kind,
        "moves": s.moves(),
        "moves_by_kind": {
            "deposition": s.deposition.moves,
            "travel": s.travel.moves,
            "retract": s.retract.moves,
            "prime": s.prime.moves,
        },
        "rapid_moves": s.rapid_moves,
        "arcs": s.arcs,
        "helical_arcs": s.helical_arcs,
        "full_circle_arcs": s.full_circle_arcs,
        "layers": s.layers,
        "features": features,
        "deposition_bounds_mm": bounds,
        "path_length_mm": {
            "deposition": s.deposition.length_mm,
            "travel": s.travel.length_mm,
            "retract": s.retract.length_mm,
            "prime": s.prime.length_mm,
            "total": total_length,
        },
        "filament_mm": s.filament_mm(),
        "filament_by_tool_mm": tools,
        "tool_changes": s.tool_changes,
        "feed_mm_s": feed,
        "e_mode": e_mode_name(i.e_mode),
        "errors": d.errors,
        "warnings": d.warnings,
        "errors_by_code": d.errors_by_code.iter().map(|(c, n)| (c.name().to_owned(), json!(n))).collect::<serde_json::Map<_, _>>(),
        "warnings_by_code": d.warnings_by_code.iter().map(|(c, n)| (c.name().to_owned(), json!(n))).collect::<serde_json::Map<_, _>>(),
        "error_examples": d.error_examples.iter().map(|e| json!({
            "line": e.line, "column": e.column, "code": e.code.name(), "message": e.to_string(),
        })).collect::<Vec<_>>(),
        "warning_examples": d.warning_examples.iter().map(|w| json!({
            "line": w.line, "column": w.column, "code": w.code.name(), "message": w.to_string(),
        })).collect::<Vec<_>>(),
    })
}

fn write_text(out: &mut impl Write, name: &str, i: &Inspection) -> io::Result<()> {
    let s = &i.summary;
    let d = &i.diagnostics;
    writeln!(out, "file        {name}")?;
    writeln!(out, "lines       {} ({} bytes)", i.lines, i.bytes)?;
    let mut codes: Vec<_> = i.codes.iter().collect();
    codes.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
    let listed: Vec<String> = codes
        .iter()
        .take(12)
        .map(|(k, n)| format!("{} {n}", gcode::display_escaped(&k.to_string())))
        .collect();
    let more = if codes.len() > 12 {
        format!(", … ({} codes)", codes.len())
    } else {
        String::new()
    };
    writeln!(
        out,
        "commands    {}: {}{more}",
        i.commands,
        listed.join(", ")
    )?;
    let kinds: Vec<String> = s
        .commands_by_kind
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    writeln!(out, "  by kind   {}", kinds.join(", "))?;
    writeln!(
        out,
        "moves       {}: deposition {}, travel {}, retract {}, prime {} (G0 {})",
        s.moves(),
        s.deposition.moves,
        s.travel.moves,
        s.retract.moves,
        s.prime.moves,
        s.rapid_moves
    )?;
    writeln!(
        out,
        "arcs        {} (helical {}, full circles {})",
        s.arcs, s.helical_arcs, s.full_circle_arcs
    )?;
    writeln!(out, "layers      {}", s.layers)?;
    if s.features.keys().any(|k| !k.is_empty()) {
        writeln!(out, "features")?;
        for (name, t) in &s.features {
            // Names come from the file: control characters are escaped, never sent raw.
            let name = if name.is_empty() {
                "(untagged)".to_string()
            } else {
                gcode::display_escaped(name).to_string()
            };
            writeln!(
                out,
                "  {name:<24} {:>8} moves {:>12.1} mm {:>10.2} mm E",
                t.moves, t.length_mm, t.e_mm
            )?;
        }
        let beyond = &s.feature_names_beyond_cap;
        if beyond.names > 0 {
            writeln!(
                out,
                "  … and {}{} more feature names ({} moves), beyond the first {}",
                beyond.names,
                if beyond.saturated { "+" } else { "" },
                s.features_beyond_cap.moves,
                gcode::MAX_NAMES
            )?;
        }
    }
    match s.deposition_bounds {
        Some(b) => writeln!(
            out,
            "bounds      deposition X {:.3}..{:.3}  Y {:.3}..{:.3}  Z {:.3}..{:.3} mm",
            b.min[0], b.max[0], b.min[1], b.max[1], b.min[2], b.max[2]
        )?,
        None => writeln!(out, "bounds      no deposition moves")?,
    }
    writeln!(
        out,
        "length      deposition {:.1} mm, travel {:.1} mm, retract {:.1} mm, prime {:.1} mm",
        s.deposition.length_mm, s.travel.length_mm, s.retract.length_mm, s.prime.length_mm
    )?;
    let tools: Vec<String> = s
        .filament_by_tool_mm
        .iter()
        .map(|(t, e)| format!("T{t} {e:.2} mm"))
        .collect();
    writeln!(
        out,
        "filament    {:.2} mm net E ({}); E mode {}; tool changes {}",
        s.filament_mm(),
        tools.join(", "),
        e_mode_name(i.e_mode),
        s.tool_changes
    )?;
    match (s.feed_min_mm_s, s.feed_max_mm_s) {
        (Some(min), Some(max)) => writeln!(out, "feed        {min:.3}..{max:.3} mm/s")?,
        _ => writeln!(out, "feed        no moves")?,
    }
    let by_code = |m: Vec<(&'static str, u64)>| -> String {
        m.iter()
            .map(|(c, n)| format!("{c} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    writeln!(
        out,
        "warnings    {} {}",
        d.warnings,
        by_code(
            d.warnings_by_code
                .iter()
                .map(|(c, n)| (c.name(), *n))
                .collect()
        )
    )?;
    for w in &d.warning_examples {
        writeln!(out, "  {name}: {w}")?;
    }
    writeln!(
        out,
        "errors      {} {}",
        d.errors,
        by_code(
            d.errors_by_code
                .iter()
                .map(|(c, n)| (c.name(), *n))
                .collect()
        )
    )?;
    for e in &d.error_examples {
        writeln!(out, "  {name}: {e}")?;
    }
    Ok(())
}

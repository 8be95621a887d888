//! `trace.csv` (issue 18): the documented columns, fixed resolution, the worst sample of every
//! stage at any `--trace-hz`, and the streaming gzip form.

mod common;
use common::{example, run_json, temp_dir};
use std::io::Read;
use std::path::Path;

const STAGES: [&str; 4] = ["planned", "stepped", "nut", "head"];

struct Trace {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Trace {
    fn parse(text: &str) -> Trace {
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        // The example's feature names hold no comma: a plain split is the CSV split.
        let rows = lines
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        Trace { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// Largest |value| of a column over deposition rows.
    fn max_abs_on_deposition(&self, name: &str) -> f64 {
        let (c, d) = (self.col(name), self.col("depositing"));
        self.rows
            .iter()
            .filter(|r| r[d] == "1")
            .filter_map(|r| r[c].parse::<f64>().ok())
            .fold(0.0, |m, v| m.max(v.abs()))
    }
}

fn run_to(dir: &Path, machine: &str, extra: &[&str]) -> serde_json::Value {
    let file = example("rectangle.gcode");
    let mut args = vec![
        file.to_str().unwrap(),
        "--machine",
        machine,
        "-q",
        "--force",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run_json(&args)
}

#[test]
fn the_worst_sample_of_every_stage_is_a_row_at_any_trace_rate() {
    for (machine, hz) in [
        ("modern-cartesian", "0.5"),
        ("modern-cartesian", "7"),
        ("modern-cartesian", "50"),
        ("fabathome-model1", "3"),
    ] {
        let dir = temp_dir(&format!("trace-hz-{machine}-{hz}"));
        let s = run_to(&dir, machine, &["--trace-hz", hz]);
        let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        let trace = Trace::parse(&text);
        for column in [
            "t_s",
            "line",
            "layer",
            "feature",
            "depositing",
            "z_mm",
            "e_mm",
            "speed_mm_s",
            "commanded_x_mm",
            "commanded_y_mm",
            "head_x_mm",
            "head_y_mm",
        ] {
            trace.col(column);
        }
        for row in &trace.rows {
            assert_eq!(row.len(), trace.header.len(), "{row:?}");
        }
        for stage in STAGES {
            let summary_um = s["contour_error_mm"]["deposition"][stage]["max"]
                .as_f64()
                .unwrap()
                * 1e3;
            let trace_um = trace.max_abs_on_deposition(&format!("error_{stage}_um"));
            // Rounded to 0.1 µm in the trace.
            assert!(
                (trace_um - summary_um).abs() <= 0.05 + 1e-9,
                "{machine} at {hz} Hz, {stage}: trace max {trace_um} µm vs summary {summary_um} µm"
            );
        }
        // Fixed resolution: at most 6 decimals for time, 4 for positions, 1 for errors.
        let decimals = |v: &str| v.split_once('.').map_or(0, |(_, d)| d.len());
        let (t, hx, eh) = (
            trace.col("t_s"),
            trace.col("head_x_mm"),
            trace.col("error_head_um"),
        );
        for row in &trace.rows {
            assert!(decimals(&row[t]) <= 6 && decimals(&row[hx]) <= 4 && decimals(&row[eh]) <= 1);
        }
        // Layer numbers are the file's (`;LAYER:0`), and the feature its tag.
        let (l, f, d) = (
            trace.col("layer"),
            trace.col("feature"),
            trace.col("depositing"),
        );
        assert!(trace
            .rows
            .iter()
            .filter(|r| r[d] == "1")
            .all(|r| r[l] == "0" && r[f] == "Outer wall"));
        // Time order.
        let times: Vec<f64> = trace.rows.iter().map(|r| r[t].parse().unwrap()).collect();
        assert!(times.windows(2).all(|w| w[0] < w[1]), "{machine} {hz}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn a_gzip_trace_holds_the_same_rows() {
    let plain = temp_dir("trace-plain");
    let gz = temp_dir("trace-gz");
    run_to(&plain, "fabathome-model1", &[]);
    run_to(&gz, "fabathome-model1", &["--trace-format", "csv.gz"]);
    assert!(!gz.join("trace.csv").exists());
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(gz.join("trace.csv.gz")).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    assert_eq!(
        text,
        std::fs::read_to_string(plain.join("trace.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_dir_all(&gz);
}

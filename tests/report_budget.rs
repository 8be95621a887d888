//! The error budget as an engineer reads it (issue 18): across-path components that add up to
//! the head's signed contour error at the worst instant, in the terminal and in the JSON; the
//! along-path lag as its own figure; the magnitudes named as such.

mod common;
use common::{example, run_json, stepflex};

fn sum_of_terms(b: &serde_json::Value) -> f64 {
    ["planner", "quantisation", "actuator", "structure"]
        .iter()
        .map(|t| b[t].as_f64().unwrap())
        .sum()
}

/// The numbers of a "planner +a + quantisation -b + actuator +c + structure +d = head +e"
/// line, µm ("< resolution" counts as 0).
fn terms_of_line(line: &str) -> Vec<f64> {
    let names = ["planner", "quantisation", "actuator", "structure", "head"];
    names
        .iter()
        .map(|name| {
            let at = line.find(&format!("{name} ")).unwrap() + name.len() + 1;
            let rest = &line[at..];
            if rest.starts_with("< resolution") {
                return 0.0;
            }
            let token = rest.split_whitespace().next().unwrap();
            token
                .parse::<f64>()
                .unwrap_or_else(|_| panic!("{token} in {line}"))
        })
        .collect()
}

#[test]
fn budget_components_add_up_to_the_head_error_at_the_worst_instant() {
    for machine in ["fabathome-model1", "modern-cartesian"] {
        let file = example("rectangle.gcode");
        let s = run_json(&[file.to_str().unwrap(), "--machine", machine, "-q"]);
        let worst = &s["worst_places"][0];
        let head = worst["contour_error_mm"]["head"].as_f64().unwrap();
        let sum = sum_of_terms(&worst["budget_normal_mm"]);
        assert!(
            head.abs() > 1e-6,
            "{machine}: a measurable worst error {head}"
        );
        assert!(
            (sum - head).abs() <= 0.01 * head.abs(),
            "{machine}: components sum {sum} vs head {head}"
        );
        // The along-path lag is its own figure, in mm and ms.
        assert!(
            s["along_path_lag_mm"]["max"].as_f64().is_some(),
            "{machine}"
        );
        assert!(
            s["along_path_lag_ms"]["max"].as_f64().is_some(),
            "{machine}"
        );

        // The terminal prints the same components, in µm, and they add up too.
        let out = stepflex()
            .args(["run", file.to_str().unwrap(), "--machine", machine, "-q"])
            .output()
            .unwrap();
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            text.contains("budget across the path at the worst instant"),
            "{text}"
        );
        assert!(text.contains("budget magnitudes"), "{text}");
        assert!(text.contains("along-path lag"), "{text}");
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with("planner ") && l.contains("= head"))
            .unwrap_or_else(|| panic!("no budget sum line in\n{text}"));
        let terms = terms_of_line(line);
        assert_eq!(terms.len(), 5, "{line}: {terms:?}");
        let printed_sum: f64 = terms[..4].iter().sum();
        let printed_head = terms[4];
        assert!(
            (printed_head - head * 1e3).abs() < 1e-3,
            "{machine}: printed head {printed_head} µm vs JSON {head} mm"
        );
        // Each term is rounded to 0.001 µm: the printed sum is within 1 % (and 4 nm).
        assert!(
            (printed_sum - printed_head).abs() <= (0.01 * printed_head.abs()).max(0.004),
            "{machine}: {line}"
        );
        // One time format in human output: no bare seconds with four decimals.
        assert!(text.contains("print time 0h "), "{text}");
    }
}

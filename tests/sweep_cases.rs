//! Sweep case lists, shards and the CSV table, without running the pipeline.

use std::collections::BTreeMap;
use std::path::PathBuf;

use stepflex::sweep::flatten::{is_timing, numeric_leaves};
use stepflex::sweep::table::Row;
use stepflex::sweep::{expand, Parameter, Shard, SweepSpec, SweepTable};

fn spec() -> SweepSpec {
    SweepSpec {
        files: vec![PathBuf::from("a.gcode"), PathBuf::from("b,c.gcode")],
        parameters: vec![
            Parameter::parse("beams.diameter_mm=5,10,15").expect("parse"),
            Parameter::parse("support.k_n_per_m=rigid,297e3").expect("parse"),
        ],
        speeds_mm_s: vec![5.0, 50.0],
        machine: "fabathome-model1".into(),
        ideal: true,
    }
}

#[test]
fn cases_are_the_cartesian_product_in_a_fixed_order() {
    let cases = expand(&spec());
    assert_eq!(cases.len(), 2 * 3 * 2 * 2);
    assert!(cases.iter().enumerate().all(|(k, c)| c.index == k));
    // Speed varies fastest, then the last --set key, then the first, then the file.
    assert_eq!(cases[1].speed_mm_s, Some(50.0));
    assert_eq!(
        cases[2].set_args(),
        ["beams.diameter_mm=5", "support.k_n_per_m=297e3"]
    );
    assert_eq!(
        cases[4].set_args(),
        ["beams.diameter_mm=10", "support.k_n_per_m=rigid"]
    );
    assert_eq!(cases[12].file, PathBuf::from("b,c.gcode"));
    assert_eq!(expand(&spec()), cases, "deterministic");
}

#[test]
fn shards_partition_the_cases() {
    let cases = expand(&spec());
    let mut seen = vec![0; cases.len()];
    for i in 1..=5 {
        for c in Shard::parse(&format!("{i}/5"))
            .expect("shard")
            .select(&cases)
        {
            seen[c.index] += 1;
        }
    }
    assert!(seen.iter().all(|n| *n == 1));
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    assert!(Parameter::parse("beams.diameter_mm").is_err());
    assert!(Parameter::parse("beams.diameter_mm=5,,10").is_err());
}

#[test]
fn table_round_trips_and_merge_rejects_duplicates() {
    let row = |case: usize, file: &str, m: &[(&str, &str)]| Row {
        case,
        params: vec![file.into(), "5".into(), "10".into()],
        metrics: m
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect::<BTreeMap<_, _>>(),
    };
    let params = vec![
        "file".to_string(),
        "beams.diameter_mm".into(),
        "speed_mm_s".into(),
    ];
    let t = SweepTable::new(
        params.clone(),
        vec![
            row(1, "b,\"c\".gcode", &[("z", "2")]),
            row(0, "a.gcode", &[("a.b", "0.5"), ("z", "1")]),
        ],
    );
    assert_eq!(t.metrics, ["a.b", "z"]);
    let csv = t.to_csv();
    assert!(csv.starts_with("case,file,beams.diameter_mm,speed_mm_s,a.b,z\n0,a.gcode,5,10,0.5,1\n"));
    assert_eq!(SweepTable::parse(&csv).expect("parse"), t);
    let dup = SweepTable::merge(vec![t.clone(), t.clone()]);
    assert!(dup.is_err());
}

#[test]
fn flatten_keeps_numbers_and_names_timing() {
    let v = serde_json::json!({"a": {"b": 1.5, "c": "x", "d": [1, 2], "e": null}, "wall_s": 3, "pacing": {"late_samples": 0}});
    let leaves = numeric_leaves(&v);
    let keys: Vec<&str> = leaves.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(keys, ["a.b", "pacing.late_samples", "wall_s"]);
    assert!(is_timing("wall_s") && is_timing("pacing.late_samples") && !is_timing("a.b"));
}

/// Cases are computed from their index (no expansion of the whole product): equal to the
/// expanded list, and a shard of a sweep of 10⁸ cases is found without holding the others.
#[test]
fn cases_are_computed_from_their_index() {
    use stepflex::sweep::{case_at, case_count};
    let s = spec();
    let all = expand(&s);
    assert_eq!(case_count(&s), Some(all.len() as u64));
    for (k, c) in all.iter().enumerate() {
        assert_eq!(&case_at(&s, k as u64), c);
    }
    let values: Vec<String> = (0..100).map(|v| v.to_string()).collect();
    let huge = SweepSpec {
        files: vec!["a.gcode".into()],
        parameters: [
            "beams.diameter_mm",
            "support.k_n_per_m",
            "head.mass_kg",
            "damping.beta_s",
        ]
        .iter()
        .map(|k| Parameter {
            key: k.to_string(),
            values: values.clone(),
        })
        .collect(),
        speeds_mm_s: Vec::new(),
        machine: "fabathome-model1".into(),
        ideal: true,
    };
    let total = case_count(&huge).unwrap();
    assert_eq!(total, 100_000_000);
    let shard = Shard::parse("7/1000000").unwrap();
    assert_eq!(shard.len(total), 100);
    let picked: Vec<u64> = shard.indices(total).collect();
    assert_eq!(picked.len(), 100);
    assert!(picked.iter().all(|k| shard.contains(*k as usize)));
    let last = case_at(&huge, total - 1);
    assert!(last.overrides.iter().all(|(_, v)| v == "99"));
}
